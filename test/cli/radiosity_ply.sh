# utah solve SCENE -o OUT.ply (docs/radiosity.md, "Display and output"): the element mesh with
# the vertex radiances B / pi as float colours (the light's, about 18, are read back: float
# PLY colours may exceed 1); a .utah file with the
# scene's size, background and camera that includes the PLY in the unlit mode draws the image
# --mode radiosity draws (RMSE at most 1e-6: the colours are the same floats), with the
# rasterizer and with --aa area.  Skips without OpenEXR (the radiances exceed 1).
. test/cli_lib.sh
has_feature exr || { echo "SKIP: the radiances exceed 1 and this build has no OpenEXR"; exit 77; }
o="-W 64 -H 64 --max-edge 140"
expect_exit 0 "$UTAH" solve scenes/cornell.utah --max-edge 140 -o "$T/s.ply"
grep -q "^property float red" "$T/s.ply" ||
  { echo "FAIL: the PLY has no float vertex colours"; fails=$((fails + 1)); }
{ echo "size 64 64"; echo "background 0 0 0"; grep '^camera' scenes/cornell.utah
  echo "render mode unlit"; echo "include s.ply"; } > "$T/w.utah"
for aa in "--aa samples" "--aa area"; do
  expect_exit 0 "$UTAH" render scenes/cornell.utah --mode radiosity $o $aa -o "$T/r.exr"
  expect_exit 0 "$UTAH" render "$T/w.utah" $aa -o "$T/p.exr"
  expect_exit 0 "$UTAH" diff "$T/r.exr" "$T/p.exr" --max-rmse 1e-6
done
expect_exit 2 "$UTAH" solve scenes/cornell.utah -o "$T/x.obj"
expect_no_file "$T/x.obj"
finish
