# --mode radiosity --aa area (docs/radiosity.md, "Display"): each pixel is the exact area
# integral of the Gouraud-shaded solution, which box-filtered supersampling approaches as ss
# grows (the light's edges, 150 times brighter than the walls, quantize to about 1 / ss of a
# pixel): on the Cornell box at 64 x 64 the RMSE to --ss 16 is at most 0.03 and below the
# RMSE to --ss 4; utah solve's .utah drawn with --aa area is the same image to the written
# digits.  Skips without OpenEXR (the radiances exceed 1).
. test/cli_lib.sh
has_feature exr || { echo "SKIP: the radiances exceed 1 and this build has no OpenEXR"; exit 77; }
o="-W 64 -H 64 --max-edge 140"
rmse() { awk '$1 == "all" { print $2 }' "$T/out"; }
expect_exit 0 "$UTAH" render scenes/cornell.utah --mode radiosity $o --aa area -o "$T/a.exr"
expect_exit 0 "$UTAH" render scenes/cornell.utah --mode radiosity $o --ss 16 --filter box \
  -o "$T/s16.exr"
expect_exit 0 "$UTAH" render scenes/cornell.utah --mode radiosity $o --ss 4 --filter box \
  -o "$T/s4.exr"
expect_exit 0 "$UTAH" diff "$T/a.exr" "$T/s16.exr" --max-rmse 0.03
e16=$(rmse)
"$UTAH" diff "$T/a.exr" "$T/s4.exr" >"$T/out" 2>&1
e4=$(rmse)
awk -v a="$e16" -v b="$e4" 'BEGIN { exit !(a > 0 && b > 0 && a < b) }' ||
  { echo "FAIL: --aa area to --ss 16: $e16, to --ss 4: $e4 (expected below)"
    fails=$((fails + 1)); }
expect_exit 0 "$UTAH" solve scenes/cornell.utah --max-edge 140 -o "$T/s.utah"
expect_exit 0 "$UTAH" render "$T/s.utah" -W 64 -H 64 --aa area -o "$T/b.exr"
expect_exit 0 "$UTAH" diff "$T/a.exr" "$T/b.exr" --max-rmse 0.002
finish
