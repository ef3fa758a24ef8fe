# The Cornell box by --mode radiosity against the path-traced reference of Mitsuba 3
# (test/data/cornell_ref_256.exr, tools/cornell_mitsuba.py; docs/cornell.md) at the CI
# settings of docs/radiosity.md ("Accuracy"): 256 x 256, --aa area (each pixel's exact area
# average, as the reference's), substructured: 199 patches (--patch-edge 140) over elements
# of --max-edge 70, one adaptive pass (--adapt 0.03), 1144 elements, --samples 4.  Those
# measure a noise-free relative RMSE of 0.049 and per-wall mean differences up to 0.025
# (the green wall); the test asserts at most 0.06 and 0.04 (tools/cornell_walls.py).
# Skips, saying why, while --mode radiosity is not built, without OpenEXR, or without python3.
. test/cli_lib.sh
ref=test/data/cornell_ref_256.exr
noise=$(sed -n 's/^relative_noise \([0-9.]*\)$/\1/p' test/data/cornell_ref_256.txt)
has_feature exr || { echo "SKIP: the reference is EXR and this build has no OpenEXR"; exit 77; }
command -v python3 >/dev/null 2>&1 || { echo "SKIP: python3 is not installed"; exit 77; }
"$UTAH" render scenes/cornell.utah --mode radiosity --aa area --max-edge 70 --samples 4 \
  --patch-edge 140 --adapt 0.03 --adapt-levels 1 -o "$T/r.exr" \
  >"$T/out" 2>"$T/err"
rc=$?
if [ $rc -eq 2 ] && grep -q "unknown value for --mode: 'radiosity'" "$T/err"; then
  echo "SKIP: --mode radiosity is not built in this tree"; exit 77
fi
[ $rc -eq 0 ] ||
  { echo "FAIL: the radiosity render exited $rc"; cat "$T/err"; fails=$((fails + 1)); }
if [ $rc -eq 0 ]; then
  python3 tools/cornell_walls.py "$T/r.exr" "$ref" --ref-noise "$noise" --max-rel-rmse 0.06 \
    --max-wall-rel 0.04 ||
    { echo "FAIL: the radiosity Cornell box is not within 6% RMSE (4% per wall) of the" \
      "reference"
      fails=$((fails + 1)); }
fi
finish
