#!/bin/bash
# The video, once every frame task succeeded:
#   array=$(sbatch --parsable --array=1-240%16 sequence-array.sbatch)
#   sbatch --dependency=afterok:$array encode.sbatch
# Same environment as sequence-array.sbatch; SUNSHIFT_VIDEO is the file (default frames.mp4).
#SBATCH --job-name=sunshift-encode
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=logs/sunshift-encode-%j.log
set -euo pipefail
: "${SUNSHIFT_OUTPUT:?}" "${SUNSHIFT_FRAMES:?}"
exec "${SUNSHIFT:-sunshift}" encode "$SUNSHIFT_OUTPUT" "${SUNSHIFT_VIDEO:-frames.mp4}" --frames "$SUNSHIFT_FRAMES" \
    --fps "${SUNSHIFT_FPS:-24}"
