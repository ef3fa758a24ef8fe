# The command line's conventions: getopt_long forms (--opt=value, -W640, --), --help for
# every command (which only helps), the allowed values listed on a bad value (and each of
# them accepted), JSON escaping of paths in --stats, -W alone keeping the scene's aspect,
# utah hw refusing options its report ignores, the progress line ending at 100 % on its own
# line, and the warnings for input that cannot be honoured and for frames that draw nothing.
. test/cli_lib.sh
o="$T/o.ppm"
# --opt=value and -W640 read as --opt value and -W 640
expect_exit 0 "$UTAH" render scenes/cube.utah --mode=phong -W64 -H48 -o "$o" --stats --quiet
expect_out '"width":64,"height":48,"mode":"phong"'
expect_exit 2 "$UTAH" render scenes/cube.utah --stats=yes -o "$o"; expect_err "takes no value"
# -- ends the options: an operand may start with '-'
printf 'triangle 0 0 0 1 0 0 0 1 0\n' > "$T/-tri.utah"
u=$(cd "$(dirname "$UTAH")" && pwd)/$(basename "$UTAH")
(cd "$T" && "$u" render -o o2.ppm --quiet -- -tri.utah) > "$T/out" 2> "$T/err" ||
  { echo "FAIL: '--' did not end the options"; cat "$T/err"; fails=$((fails + 1)); }
# --help: every command, on stdout, exit 0, and nothing else happens
for c in render info diff mesh hw bench; do
  expect_exit 0 "$UTAH" "$c" --help; expect_out "usage: utah $c"
done
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/help.ppm" --help; expect_no_file "$T/help.ppm"
expect_exit 0 "$UTAH" bench --help
[ "$(wc -l < "$T/out")" -lt 10 ] || { echo "FAIL: bench --help printed more than help"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" --help; expect_out "COMMAND --help"
# a bad value lists the allowed ones, and every listed one is accepted
for opt in --mode --visibility --view --path --filter --fb --hw --lighting --accel --engine \
           --target; do
  expect_exit 2 "$UTAH" info scenes/cube.utah "$opt" bogus; expect_err "expected one of:"
  vals=$(sed -n 's/.*expected one of: \(.*\))$/\1/p' "$T/err")
  [ -n "$vals" ] || { echo "FAIL: $opt lists no values"; fails=$((fails + 1)); }
  for v in $vals; do
    "$UTAH" info scenes/cube.utah "$opt" "$v" > "$T/out" 2> "$T/err"
    rc=$?
    # exit 3: the value is known but this build lacks the feature (cl without OpenCL)
    if [ $rc -ne 0 ] && [ $rc -ne 3 ]; then
      echo "FAIL: $opt $v (listed as allowed) exited $rc"; cat "$T/err"; fails=$((fails + 1))
    fi
  done
done
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --crease 200; expect_err "0..180"
# --stats escapes the paths it prints
d="$T/we\"ird\\dir"
mkdir -p "$d"
printf 'triangle 0 0 0 1 0 0 0 1 0\n' > "$d/c.utah"
expect_exit 0 "$UTAH" render "$d/c.utah" -o "$d/o.ppm" --stats --quiet
expect_out "\"scene\":\"$T/we\\\"ird\\\\dir/c.utah\""
# -W alone keeps the scene's aspect (demo.utah is 640 x 480)
expect_exit 0 "$UTAH" render scenes/demo.utah -W 320 -o "$o" --stats --quiet
expect_out '"width":320,"height":240'
expect_exit 0 "$UTAH" render scenes/demo.utah -H 120 -o "$o" --stats --quiet
expect_out '"width":160,"height":120'
# utah hw: options change the vram figures, and the other reports refuse them
expect_exit 0 "$UTAH" hw vram; cp "$T/out" "$T/vram_default"
expect_exit 0 "$UTAH" hw vram -W 1280 -H 1024 --bpp=16
cmp -s "$T/out" "$T/vram_default" && { echo "FAIL: hw vram options changed nothing"; fails=$((fails + 1)); }
expect_exit 2 "$UTAH" hw tms34020 -W 1024 -H 768 --bpp 16; expect_err "takes no options"
# the progress line reaches 100 % and ends its line before the next message
expect_exit 0 "$UTAH" render scenes/demo.utah -o "$o" --progress
tr '\r' '\n' < "$T/err" | grep -q "rendering 100%" || { echo "FAIL: progress never reached 100%"; cat "$T/err"; fails=$((fails + 1)); }
grep -q "^utah: wrote" "$T/err" || { echo "FAIL: 'wrote' does not start its own line"; cat "$T/err"; fails=$((fails + 1)); }
# a frame that draws nothing says why: a flat triangle edge-on to the object view
printf 'triangle 0 0 0 1 0 0 0 0 1\n' > "$T/edge.utah"
expect_exit 0 "$UTAH" render "$T/edge.utah" -o "$o"; expect_err "warning:"; expect_err "edge-on"
expect_exit 0 "$UTAH" render "$T/edge.utah" -o "$o" --quiet
[ -s "$T/err" ] && { echo "FAIL: --quiet printed"; cat "$T/err"; fails=$((fails + 1)); }
printf 'camera from 0 0 5 at 0 0 10\ntriangle 0 0 0 1 0 0 0 1 0\n' > "$T/behind.utah"
expect_exit 0 "$UTAH" render "$T/behind.utah" -o "$o"; expect_err "outside the view volume"
# curves alone: a filled mode refuses them (exit 3, saying to use wire or hidden), utah mesh
# has no surface to write; wire draws them
rm -f "$o"
expect_exit 3 "$UTAH" render scenes/curves.utah -o "$o" --mode flat; expect_err "only curves"
expect_no_file "$o"
expect_exit 0 "$UTAH" render scenes/curves.utah -o "$o" --mode wire
expect_exit 1 "$UTAH" mesh scenes/curves.utah -o "$T/c.obj"; expect_err "no surface"
expect_no_file "$T/c.obj"
rm -f "$o"
# input that cannot be honoured is a warning naming it
printf 'mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > "$T/m.obj"
expect_exit 0 "$UTAH" render "$T/m.obj" -o "$o"; expect_err "m.obj:1: material library not read"
# --alpha: an RGBA PNG whose alpha is the coverage (the object view's sphere: opaque centre,
# transparent corner); without it the corner is the opaque background
if has_feature png && has_feature exr; then
  printf 'sphere 0 0 0 1\n' > "$T/s.utah"
  expect_exit 0 "$UTAH" render "$T/s.utah" -W 32 -H 32 --alpha -o "$T/a.png" --quiet
  expect_exit 0 "$UTAH" render "$T/s.utah" -W 32 -H 32 --alpha -o "$T/a.exr" --quiet
  expect_exit 0 "$UTAH" render "$T/s.utah" -W 32 -H 32 -o "$T/o.png" --quiet
  # alpha-aware difference: the transparent corner differs from the opaque one
  expect_exit 1 "$UTAH" diff "$T/a.png" "$T/o.png" --max-rmse 0.01
  expect_exit 0 "$UTAH" diff "$T/a.png" "$T/a.exr" --max-rmse 0.2
fi
# formats read through assimp: exit 3 naming the package when this build lacks it
if ! has_feature assimp; then
  printf '{}' > "$T/x.gltf"
  expect_exit 3 "$UTAH" render "$T/x.gltf" -o "$o"; expect_err "libassimp-dev"
fi
finish
