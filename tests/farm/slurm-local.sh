#!/usr/bin/env bash
# A private Slurm cluster on this one machine for the farm tests: munged, slurmctld and NODES
# slurmd daemons started by hand (no systemd), every file under $FARM, stopped by PID.
#   FARM=/tmp/dir NODES=2 PORT=16817 slurm-local.sh up     # until every node is idle
#   FARM=/tmp/dir slurm-local.sh down
# Clients need SLURM_CONF=$FARM/slurm.conf. Debian 12 packages: slurm-wlm, munge.
#
# What this must avoid on a machine like CI's (seen when the recipe was tried here):
#  - munged refuses a socket under a folder that is not o+x (mktemp's 0700, /root): FARM is
#    made 0755 and should live under /tmp; the key is 0400.
#  - cgroup process tracking fails inside this kind of VM and drains the node: linuxproc and
#    task/none (so nothing pins CPUs: sunshift takes its threads from SLURM_CPUS_PER_TASK).
#  - two clusters on one port: each test passes its own PORT (slurmd i listens on PORT+i).
#  - a stopped daemon stays a zombie while PID 1 is not an init: "alive" reads /proc state.
#  - batch_sched_delay's default 3 s per scheduling wave: set to 0.
set -euo pipefail
FARM=${FARM:?set FARM to a folder under /tmp}
NODES=${NODES:-1}
PORT=${PORT:-16817}
export SLURM_CONF=$FARM/slurm.conf
socket=$FARM/munge/socket

configure() {
    local cpus mem i
    cpus=$(nproc)
    [ "$NODES" -gt 1 ] && cpus=1
    mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / NODES / 2 ))
    {
        echo "ClusterName=sunshift"
        echo "SlurmctldHost=localhost"
        echo "SlurmctldPort=$PORT"
        echo "SlurmdPort=$((PORT + 1))"
        echo "SlurmUser=root"
        echo "SlurmdUser=root"
        echo "AuthType=auth/munge"
        echo "CredType=cred/munge"
        echo "AuthInfo=socket=$socket"
        echo "StateSaveLocation=$FARM/state"
        echo "SlurmdSpoolDir=$FARM/spool/%n"
        echo "SlurmctldPidFile=$FARM/slurmctld.pid"
        echo "SlurmdPidFile=$FARM/slurmd-%n.pid"
        echo "SlurmctldLogFile=$FARM/log/slurmctld.log"
        echo "SlurmdLogFile=$FARM/log/slurmd-%n.log"
        echo "MailProg=/bin/true"
        echo "ProctrackType=proctrack/linuxproc"
        echo "TaskPlugin=task/none"
        echo "JobAcctGatherType=jobacct_gather/none"
        echo "AccountingStorageType=accounting_storage/none"
        echo "JobCompType=jobcomp/filetxt"
        echo "JobCompLoc=$FARM/log/jobcomp.txt"
        echo "MpiDefault=none"
        echo "SwitchType=switch/none"
        echo "SchedulerType=sched/backfill"
        echo "SchedulerParameters=batch_sched_delay=0"
        echo "SelectType=select/cons_tres"
        echo "SelectTypeParameters=CR_CPU"
        echo "ReturnToService=2"
        echo "MinJobAge=600"
        echo "PartitionName=batch Nodes=ALL Default=YES MaxTime=INFINITE State=UP"
        for i in $(seq 1 "$NODES"); do
            echo "NodeName=node$i NodeHostname=localhost NodeAddr=127.0.0.1 Port=$((PORT + i)) CPUs=$cpus RealMemory=$mem State=UNKNOWN"
        done
    } >"$SLURM_CONF"
    for i in $(seq 1 "$NODES"); do mkdir -p "$FARM/spool/node$i"; done
}

up() {
    mkdir -p "$FARM"/{munge,state,spool,log}
    chmod 755 "$FARM" "$FARM/munge"
    [ -s "$FARM/munge/key" ] || dd if=/dev/urandom of="$FARM/munge/key" bs=1024 count=1 status=none
    chmod 400 "$FARM/munge/key"
    munged --key-file="$FARM/munge/key" --socket="$socket" --pid-file="$FARM/munge/pid" \
           --log-file="$FARM/munge/log" --seed-file="$FARM/munge/seed"
    munge -S "$socket" -n | unmunge -S "$socket" >/dev/null
    configure
    slurmctld
    for i in $(seq 1 "$NODES"); do slurmd -N "node$i"; done
    for _ in $(seq 150); do
        [ "$(sinfo -h -N -t idle -o %N 2>/dev/null | sort -u | wc -l)" -eq "$NODES" ] && return 0
        sleep 0.2
    done
    echo "slurm-local: the nodes did not become idle in 30 s" >&2
    sinfo -N -l >&2 || true
    tail -n 20 "$FARM"/log/*.log >&2 || true
    return 1
}

pid_named() {  # pid_named PIDFILE NAME: the PID, if that process is NAME
    [ -s "$1" ] || return 1
    local p
    p=$(cat "$1")
    [ "$(cat "/proc/$p/comm" 2>/dev/null)" = "$2" ] && echo "$p"
}
alive() { [ -r "/proc/$1/stat" ] && [ "$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null)" != Z ]; }
stop() {  # stop PID: wait for it, SIGTERM it after 10 s
    local i
    for i in $(seq 100); do alive "$1" || return 0; sleep 0.1; done
    kill "$1" 2>/dev/null || true
    for i in $(seq 50); do alive "$1" || return 0; sleep 0.1; done
    return 1
}

down() {
    local ctld munged f p pids="" rc=0
    ctld=$(pid_named "$FARM/slurmctld.pid" slurmctld || true)
    for f in "$FARM"/slurmd-*.pid; do p=$(pid_named "$f" slurmd || true); pids="$pids $p"; done
    munged=$(pid_named "$FARM/munge/pid" munged || true)
    [ -n "$ctld" ] && { scontrol shutdown >/dev/null 2>&1 || true; }  # needs munged: before it
    for p in $ctld $pids; do stop "$p" || rc=1; done
    if [ -n "$munged" ]; then kill "$munged" 2>/dev/null || true; stop "$munged" || rc=1; fi
    return "$rc"
}

case "${1:-}" in
    up) up ;;
    down) down ;;
    *) echo "usage: FARM=DIR [NODES=N] [PORT=P] $0 up|down" >&2; exit 2 ;;
esac
