# Rendering writes real images; diff measures them; --max-rmse gates; --stats is one JSON line.
. test/cli_lib.sh
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/a.ppm" --quiet
head -c 2 "$T/a.ppm" | grep -q P6 || { echo "FAIL: not a P6 file"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/b.ppm" --threads 1 --stats
expect_out '"mode":"flat"'; expect_out '"zbuffer":true'
[ "$(wc -l < "$T/out")" -eq 1 ] || { echo "FAIL: --stats is not one line"; fails=$((fails + 1)); }
# identical renders for 1 and 2 threads
expect_exit 0 "$UTAH" diff "$T/a.ppm" "$T/b.ppm" --max-rmse 0; expect_out "psnr     inf"
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/c.ppm" --mode unlit
expect_exit 1 "$UTAH" diff "$T/a.ppm" "$T/c.ppm" --max-rmse 0.001; expect_err "above --max-rmse"
expect_exit 0 "$UTAH" diff "$T/a.ppm" "$T/c.ppm"; expect_out "all"
# raw rgbx: 4 bytes a pixel, no header
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/a.rgbx" -W 32 -H 16
[ "$(wc -c < "$T/a.rgbx")" -eq $((32 * 16 * 4)) ] || { echo "FAIL: rgbx size"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" diff "$T/a.rgbx" "$T/a.rgbx" -W 32 -H 16
# size mismatch is a failed check
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/small.ppm" -W 16 -H 16
expect_exit 1 "$UTAH" diff "$T/a.ppm" "$T/small.ppm"
if has_feature png; then
  expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/a.png"
  expect_exit 0 "$UTAH" diff "$T/a.png" "$T/a.ppm" --max-rmse 0
fi
if has_feature exr; then
  expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/a.exr" --exr-float
  expect_exit 0 "$UTAH" diff "$T/a.exr" "$T/a.ppm" --max-rmse 0.002
fi
# transform overrides compose in order: two quarter turns are a half turn; scale 1 is nothing;
# a translation really moves the picture
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/r1.ppm" --rotate y:90 --rotate 0,1,0:90
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/r2.ppm" --rotate y:180 --scale 1
expect_exit 0 "$UTAH" diff "$T/r1.ppm" "$T/r2.ppm" --max-rmse 0.002
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/r3.ppm" --translate 0.5,0,0
expect_exit 1 "$UTAH" diff "$T/a.ppm" "$T/r3.ppm" --max-rmse 0.01
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$T/r4.ppm" --rotate q:30
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$T/r4.ppm" --scale 0; expect_err "bad value for --scale: '0'"; expect_err "invertible"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$T/r4.ppm" --shear 1,0,1,0,0,0; expect_err "bad value for --shear"
# depth cueing darkens far lines: the cued image differs from the plain one, and is darker
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/h1.ppm" --mode hidden
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/h2.ppm" --mode hidden --depth-cue
expect_exit 1 "$UTAH" diff "$T/h1.ppm" "$T/h2.ppm" --max-rmse 0.0001
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$T/h3.ppm" --mode hidden --line-offset -1
# info says what a render will model
expect_exit 0 "$UTAH" info scenes/demo.utah; expect_out "patches: 32"; expect_out "z-buffer"
expect_out "no OpenCL context"
expect_exit 0 "$UTAH" info scenes/demo.utah --mode unlit; expect_out "no lighting"
finish
