#!/bin/bash
# The chunked variant: N tasks, task K renders chunk K/N of the frames (contiguous, sizes
# within one of each other), whatever the frame numbers are.
#
#   sbatch --array=1-8 sequence-chunks.sbatch        # 8 chunks
# Same environment as sequence-array.sbatch.
#SBATCH --job-name=sunshift-chunks
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#SBATCH --output=logs/sunshift-%A_%a.log
set -euo pipefail
: "${SUNSHIFT_INPUT:?}" "${SUNSHIFT_OUTPUT:?}" "${SUNSHIFT_FRAMES:?}"
# shellcheck disable=SC2086
exec "${SUNSHIFT:-sunshift}" sequence "$SUNSHIFT_INPUT" --frames "$SUNSHIFT_FRAMES" -o "$SUNSHIFT_OUTPUT" \
    --chunk "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --resume ${SUNSHIFT_ARGS:-}
