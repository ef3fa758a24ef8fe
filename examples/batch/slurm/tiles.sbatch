#!/bin/sh
# examples/batch/slurm/tiles.sbatch: one region of a large frame per array task; task i of
# TX x TY tiles renders column i % TX, row i / TX (docs/batch.md, "Slurm").  submit-tiles.sh
# submits it with the stitch job that depends on it.
# SCENE, PARTS (a folder), W, H, TX, TY are required; UTAH, EXT (png, exr or ppm; default
# png) and ARGS are optional.  Each task writes PARTS/tileI.EXT and its PARTS/tileI.EXT.region.
#SBATCH --job-name=utah-tiles
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=utah-tiles-%A_%a.log
set -eu
: "${SCENE:?}" "${PARTS:?}" "${W:?}" "${H:?}" "${TX:?}" "${TY:?}"
UTAH=${UTAH:-utah}
i=$SLURM_ARRAY_TASK_ID
cx=$((i % TX)); cy=$((i / TX))
x0=$((cx * W / TX)); x1=$(((cx + 1) * W / TX))
y0=$((cy * H / TY)); y1=$(((cy + 1) * H / TY))
mkdir -p "$PARTS"
# shellcheck disable=SC2086
exec "$UTAH" render "$SCENE" -W "$W" -H "$H" --region "$x0,$y0,$x1,$y1" \
  -o "$PARTS/tile$i.${EXT:-png}" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet ${ARGS:-}
