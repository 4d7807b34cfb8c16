#!/usr/bin/env bash
# sunshift sequence on a real Slurm cluster (tests/farm/slurm-local.sh): a job array renders a
# short sequence of a small image with examples/slurm/sequence-array.sbatch (and the chunked
# variant), every frame must equal the same frame rendered locally bit for bit, and with
# NODES=2 the tasks must have landed on both nodes. Every wait has a deadline; the daemons
# started are stopped by PID from a trap.
# Usage: slurm_sequence_test.sh SUNSHIFT PHOTO NODES PORT
# Exit 77 (ctest: skipped) without Slurm (scripts/setup installs slurm-wlm and munge).
# With SUNSHIFT_REQUIRE_ALL_TESTS=1 (scripts/test, hence CI, sets it after installing them) a
# missing tool fails the test instead: a skip there would hide that it never ran.
set -euo pipefail
sunshift=$1 photo=$2 nodes=$3 port=$4
here=$(cd "$(dirname "$0")" && pwd)
examples=$(cd "$here/../../examples/slurm" && pwd)
for tool in slurmctld slurmd munged sbatch squeue idiff oiiotool; do
    command -v "$tool" >/dev/null || { echo "slurm test: $tool not installed (run scripts/setup)"; [ "${SUNSHIFT_REQUIRE_ALL_TESTS:-0}" = 1 ] && exit 1; exit 77; }
done
export FARM
FARM=$(mktemp -d /tmp/sunshift-farm.XXXXXX)
export SLURM_CONF=$FARM/slurm.conf NODES=$nodes PORT=$port
ms_since() { echo $(( ($(date +%s%N) - $1) / 1000000 )); }
t0=$(date +%s%N)
cleanup() { bash "$here/slurm-local.sh" down || true; rm -rf "$FARM"; }
trap cleanup EXIT
bash "$here/slurm-local.sh" up
echo "slurm: $nodes node(s) up in $(ms_since "$t0") ms"

work=$FARM/work
mkdir -p "$work/farm" "$work/chunks" "$work/local" "$work/logs"
oiiotool "$photo" --resize 256x0 --nosoftwareattrib -o "$work/small.png"
export SUNSHIFT=$sunshift SUNSHIFT_INPUT=$work/small.png SUNSHIFT_FRAMES=1-8
# A fresh cache folder that every task shares, filled by whichever task misses it first (the
# others wait on its lock and load it: io/file_lock.h), with small tables so that the fill
# takes about a second; --verbose makes each task log what it did with the cache.
"$sunshift" precompute --dump-settings | sed -e 's/"scattering_orders": [0-9]*/"scattering_orders": 2/' \
    -e 's/"scattering_r": [0-9]*/"scattering_r": 8/' -e 's/"scattering_mu": [0-9]*/"scattering_mu": 64/' \
    -e 's/"scattering_mu_s": [0-9]*/"scattering_mu_s": 16/' >"$work/atmosphere.json"
export SUNSHIFT_ARGS="--no-sun --key 1:30,-20 --key 8:-1,10 --atmosphere $work/atmosphere.json --cache-dir $FARM/cache --verbose"

wait_job() {  # wait_job JOB SECONDS
    local deadline=$(( $(date +%s) + $2 ))
    while [ -n "$(squeue -h -j "$1" -o %i 2>/dev/null)" ]; do
        if [ "$(date +%s)" -ge "$deadline" ]; then
            echo "slurm test: job $1 still queued after $2 s" >&2
            squeue >&2 || true; tail -n 20 "$FARM"/log/*.log >&2 || true
            scancel "$1" || true
            return 1
        fi
        sleep 0.2
    done
}
cd "$work"
t1=$(date +%s%N)
job=$(SUNSHIFT_OUTPUT=$work/farm/f.####.png sbatch --parsable --chdir="$work" --cpus-per-task=1 \
      --output="$work/logs/a-%A_%a.log" --array=1-8:2 "$examples/sequence-array.sbatch")
chunks=$(SUNSHIFT_OUTPUT=$work/chunks/f.####.png sbatch --parsable --chdir="$work" --cpus-per-task=1 \
         --output="$work/logs/c-%A_%a.log" --array=1-3 "$examples/sequence-chunks.sbatch")
wait_job "$job" 240
wait_job "$chunks" 240
echo "slurm: array $job (4 tasks of 2 frames) and $chunks (3 chunks) done in $(ms_since "$t1") ms"
completed=$(grep -c " JobState=COMPLETED .* ArrayJobId=$job " "$FARM/log/jobcomp.txt" || true)
[ "$completed" -eq 4 ] || { echo "slurm test: FAILED: $completed of 4 tasks completed"; cat "$work"/logs/*; exit 1; }
completed=$(grep -c " JobState=COMPLETED .* ArrayJobId=$chunks " "$FARM/log/jobcomp.txt" || true)
[ "$completed" -eq 3 ] || { echo "slurm test: FAILED: $completed of 3 chunk tasks completed"; cat "$work"/logs/*; exit 1; }

# Each cache file was computed by one task of the seven (the array's 4 and the chunks' 3 start
# together on an empty folder); every other task loaded it.
for kind in atmosphere cloud-noise; do
    computed=$(cat "$work"/logs/*.log | grep -c "cache: computed $FARM/cache/$kind-" || true)
    loaded=$(cat "$work"/logs/*.log | grep -c "cache: loaded $FARM/cache/$kind-" || true)
    [ "$computed" -eq 1 ] || { echo "slurm test: FAILED: the $kind cache was computed $computed times"; exit 1; }
    [ "$loaded" -eq 6 ] || { echo "slurm test: FAILED: the $kind cache was loaded by $loaded tasks, not 6"; exit 1; }
    waited=$(cat "$work"/logs/*.log | grep -c "cache: loaded $FARM/cache/$kind-.*(filled by another process)" || true)
    echo "slurm: the $kind cache computed by 1 task, loaded by 6 ($waited waited for its lock)"
done

# The same frames on this machine, one process, another thread count.
"$sunshift" sequence "$work/small.png" --frames 1-8 -o "$work/local/f.####.png" --threads 1 $SUNSHIFT_ARGS
for f in $(seq -f %04g 1 8); do
    idiff -q "$work/local/f.$f.png" "$work/farm/f.$f.png" >/dev/null || { echo "slurm test: FAILED: frame $f differs (array)"; exit 1; }
    idiff -q "$work/local/f.$f.png" "$work/chunks/f.$f.png" >/dev/null || { echo "slurm test: FAILED: frame $f differs (chunks)"; exit 1; }
done
echo "slurm: 8 frames from the array and 8 from the chunks equal the local ones bit for bit"
if [ "$nodes" -gt 1 ]; then
    used=$(grep -h -o "NodeList=node[0-9]*" "$FARM/log/jobcomp.txt" | sort -u | wc -l)
    [ "$used" -ge 2 ] || { echo "slurm test: FAILED: all tasks ran on one node"; exit 1; }
    echo "slurm: tasks ran on $used nodes"
fi
echo "slurm test: passed"
