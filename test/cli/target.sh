# The render target the CLI picks: 8-bit outputs (PNG, PPM, RGBx) render into RGBA8 (a
# one-thread render then draws immediately, as --stats says); --png16, --srgb, --alpha,
# --range, 16-bit framebuffers and EXR into RGBAF32; and the RGBA8 route writes the bytes the
# float route writes, for every mode, number path, visibility method, filter, dither, machine
# model, the ray tracer, exact area coverage and a region (oracle: --target rgbaf32, the float
# image quantized by the writer), and for .rgbx and .png as for .ppm.
. test/cli_lib.sh
n=0
W="-W 40 -H 30"
for c in "demo.utah --mode wire" "demo.utah --mode hidden --depth-cue" "demo.utah --mode unlit" \
         "demo.utah --mode flat" "demo.utah --mode gouraud" "demo.utah --mode phong" \
         "demo.utah --mode gouraud --threads 2" "demo.utah --mode phong --path fixed" \
         "demo.utah --mode gouraud --path ref" "demo.utah --mode gouraud --ss 2 --filter tent3" \
         "demo.utah --mode phong --filter blur3" "cube.utah --mode gouraud --dither" \
         "cube.utah --mode flat --hw tms34020" "cube.utah --mode flat --visibility painter" \
         "cube.utah --mode flat --visibility bsp" "cube.utah --mode gouraud --visibility scanline" \
         "cube.utah --mode gouraud --aa area" "demo.utah --mode ray" "spot.utah --mode phong" \
         "demo.utah --mode flat --region 5,4,30,20"; do
  exts=ppm
  case "$c" in *"mode gouraud" | *"mode phong") exts="ppm rgbx png" ;; esac
  # spot.utah's texture is a PNG
  case "$c" in spot.utah*) has_feature png || continue ;; esac
  for ext in $exts; do
    [ "$ext" = png ] && ! has_feature png && continue
    base=$T/$(echo "$c" | tr ' .:,-' '_____')
    # shellcheck disable=SC2086
    set -- render scenes/$c -o "$base.a.$ext" $W --threads 1 --quiet
    "$UTAH" "$@" >/dev/null 2>"$T/err"; rc_a=$?
    # shellcheck disable=SC2086
    "$UTAH" render scenes/$c -o "$base.b.$ext" $W --threads 1 --quiet --target rgbaf32 \
      >/dev/null 2>>"$T/err"; rc_b=$?
    if [ "$rc_a" -ne 0 ] || [ "$rc_b" -ne 0 ]; then
      echo "FAIL: $c .$ext: exit $rc_a (rgba8), $rc_b (rgbaf32)"; cat "$T/err"
      fails=$((fails + 1))
    elif ! cmp -s "$base.a.$ext" "$base.b.$ext"; then
      echo "FAIL: $c .$ext: the RGBA8 and float targets write different bytes"
      fails=$((fails + 1))
    fi
    n=$((n + 1))
  done
done
# which target: the plan says whether the frame drew immediately (RGBA8 at one thread)
immediate() {   # immediate OUT [options]: prints true or false
  o=$1; shift
  "$UTAH" render scenes/demo.utah -o "$o" $W --mode gouraud --threads 1 --stats --quiet "$@" |
    sed -n 's/.*"immediate":\([a-z]*\).*/\1/p'
}
[ "$(immediate "$T/i.ppm")" = true ] || { echo "FAIL: .ppm not through RGBA8"; fails=$((fails + 1)); }
[ "$(immediate "$T/i.ppm" --srgb)" = false ] ||
  { echo "FAIL: .ppm --srgb did not render through floats"; fails=$((fails + 1)); }
if has_feature png; then
  [ "$(immediate "$T/i.png")" = true ] || { echo "FAIL: .png not through RGBA8"; fails=$((fails + 1)); }
  for o in --png16 --alpha "--fb rgb555"; do
    # shellcheck disable=SC2086
    [ "$(immediate "$T/i.png" $o)" = false ] ||
      { echo "FAIL: .png $o did not render through floats"; fails=$((fails + 1)); }
  done
fi
if has_feature exr; then
  [ "$(immediate "$T/i.exr")" = false ] || { echo "FAIL: .exr not through floats"; fails=$((fails + 1)); }
fi
echo "target: $n renders compared"
finish
