#!/bin/sh
# examples/batch/slurm/frames.sbatch: one frame of an animation per array task
# (docs/batch.md, "Slurm").  Submit from the folder the job should run in (a shared file
# system), e.g.
#   sbatch --array=1-48 --export=ALL,SCENE=scenes/teapot_turn.utah,OUT=out/f%04d.png \
#          examples/batch/slurm/frames.sbatch
# SCENE, OUT (with %d or %04d for the frame number) are required; UTAH (default: utah on
# PATH), FRAMES (the sequence the clock runs over; default the array's range), BLOCK (frames
# per task: task T renders frames A + T*BLOCK .. A + T*BLOCK + BLOCK - 1 of FRAMES=A-B, in one
# process; then --array=0-N) and ARGS (more utah render options) are optional.  A task
# re-run (sbatch --array=17,30 ..., with FRAMES given) writes the same bytes; an output is
# written to a temporary and renamed, so a killed task leaves none.
#SBATCH --job-name=utah-frames
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=utah-frames-%A_%a.log
set -eu
: "${SCENE:?set SCENE}" "${OUT:?set OUT}"
UTAH=${UTAH:-utah}
FRAMES=${FRAMES:-$SLURM_ARRAY_TASK_MIN-$SLURM_ARRAY_TASK_MAX}
sel=$SLURM_ARRAY_TASK_ID
if [ -n "${BLOCK:-}" ]; then
  a=${FRAMES%%-*}; b=${FRAMES#*-}; b=${b%%/*}
  first=$((a + SLURM_ARRAY_TASK_ID * BLOCK)); last=$((first + BLOCK - 1))
  [ "$last" -le "$b" ] || last=$b
  [ "$first" -le "$b" ] || exit 0          # past the end of the sequence: nothing to do
  sel=$first-$last
fi
mkdir -p "$(dirname "$OUT")"
# shellcheck disable=SC2086  # ARGS is a list of options
exec "$UTAH" render "$SCENE" --frames "$FRAMES" --frame "$sel" -o "$OUT" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet ${ARGS:-}
