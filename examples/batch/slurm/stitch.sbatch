#!/bin/sh
# examples/batch/slurm/stitch.sbatch: the parts tiles.sbatch wrote, assembled into OUT once
# every tile task has succeeded (submit-tiles.sh gives it --dependency=afterok on the array).
# PARTS and OUT are required; UTAH and EXT optional.  utah stitch exits 1, naming the parts,
# when one is missing, overlaps another or does not match its region.
#SBATCH --job-name=utah-stitch
#SBATCH --ntasks=1
#SBATCH --output=utah-stitch-%j.log
set -eu
: "${PARTS:?}" "${OUT:?}"
exec "${UTAH:-utah}" stitch "$OUT" "$PARTS"/tile*."${EXT:-png}"
