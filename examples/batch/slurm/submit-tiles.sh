#!/bin/sh
# examples/batch/slurm/submit-tiles.sh: render SCENE at W x H as TX x TY tiles, one Slurm
# array task each, then stitch them into OUT in a job that starts only when every tile task
# succeeded.  Prints the two job ids.  Usage (from a folder on the shared file system):
#   submit-tiles.sh SCENE W H TX TY PARTS OUT [sbatch options...]
# UTAH, EXT and ARGS pass through to the jobs.
set -eu
[ $# -ge 7 ] || { echo "usage: $0 SCENE W H TX TY PARTS OUT [sbatch options...]" >&2; exit 2; }
SCENE=$1 W=$2 H=$3 TX=$4 TY=$5 PARTS=$6 OUT=$7
shift 7
here=$(dirname "$0")
export SCENE W H TX TY PARTS OUT
tiles=$(sbatch --parsable --export=ALL --array=0-$((TX * TY - 1)) "$@" "$here/tiles.sbatch")
tiles=${tiles%%;*}
stitch=$(sbatch --parsable --export=ALL --dependency=afterok:"$tiles" --kill-on-invalid-dep=yes \
  "$@" "$here/stitch.sbatch")
echo "$tiles ${stitch%%;*}"
