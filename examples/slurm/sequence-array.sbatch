#!/bin/bash
# A sunshift time-lapse as a Slurm job array: one array task = one frame, or one block of
# frames with an array step. Frames are independent and deterministic, written atomically,
# and --resume skips the ones already complete, so a task retried after a node died (or the
# whole array resubmitted) renders only what is missing.
#
#   export SUNSHIFT_INPUT=photo.jpg SUNSHIFT_OUTPUT=frames/f.####.png SUNSHIFT_FRAMES=1-240
#   export SUNSHIFT_ARGS="--key 1:35,-20 --key 240:-2,10 --clouds keep"
#   mkdir -p frames logs
#   sbatch --array=1-240%16 sequence-array.sbatch    # a frame a task, at most 16 at once
#   sbatch --array=1-240:10 sequence-array.sbatch    # ten frames a task (short frames: the
#                                                    # scheduler costs about 1 s a task)
# The array's IDs must be the frame numbers (task ID t with step s renders t .. t+s-1 of
# SUNSHIFT_FRAMES). Threads: SLURM_CPUS_PER_TASK (sunshift reads it).
#SBATCH --job-name=sunshift-frames
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#SBATCH --output=logs/sunshift-%A_%a.log
set -euo pipefail
: "${SUNSHIFT_INPUT:?}" "${SUNSHIFT_OUTPUT:?}" "${SUNSHIFT_FRAMES:?}"
# shellcheck disable=SC2086  # SUNSHIFT_ARGS is a list of flags
exec "${SUNSHIFT:-sunshift}" sequence "$SUNSHIFT_INPUT" --frames "$SUNSHIFT_FRAMES" -o "$SUNSHIFT_OUTPUT" \
    --resume ${SUNSHIFT_ARGS:-}
