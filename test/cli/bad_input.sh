# Bad input: each case gives FILE:LINE (where a line exists), exit 1 (2 for bad usage),
# and writes no output file.
. test/cli_lib.sh
o="$T/o.ppm"
expect_exit 1 "$UTAH" render "$T/missing.tri" -o "$o";   expect_err "missing.tri: cannot open"; expect_no_file "$o"
mkdir "$T/dir.tri"
expect_exit 1 "$UTAH" render "$T/dir.tri" -o "$o";       expect_err "is a directory"; expect_no_file "$o"
: > "$T/empty.tri"
expect_exit 1 "$UTAH" render "$T/empty.tri" -o "$o";     expect_err "empty.tri:"; expect_no_file "$o"
printf 'Triangle 255 0 0 0 0 255\n0 0 0 0 0 1\n1 0 0 0 0 1\n' > "$T/trunc.tri"
expect_exit 1 "$UTAH" render "$T/trunc.tri" -o "$o";     expect_err "trunc.tri:"; expect_no_file "$o"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n' > "$T/range.obj"
expect_exit 1 "$UTAH" render "$T/range.obj" -o "$o";     expect_err "range.obj:4:"; expect_no_file "$o"
printf 'size 10 10\n\nwibble 3\n' > "$T/kw.utah"
expect_exit 1 "$UTAH" render "$T/kw.utah" -o "$o";       expect_err "kw.utah:3: expected a statement"; expect_no_file "$o"
printf 'sphere 0 0 0 NaN\n' > "$T/nan.utah"
expect_exit 1 "$UTAH" render "$T/nan.utah" -o "$o";      expect_err "nan.utah:1:"; expect_no_file "$o"
# bad usage: exit 2
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$T/o.xyz"; expect_err "unknown output extension"; expect_no_file "$T/o.xyz"
expect_exit 2 "$UTAH" render scenes/cube.utah;              expect_err "needs -o"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --ss 0; expect_err "--ss"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --mode sideways; expect_err "--mode"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --range 230:32; expect_err "--range"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --range 32; expect_err "--range"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --filter tent7; expect_err "blur3"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --aa area --ss 3; expect_err "drop --ss"
expect_exit 3 "$UTAH" render scenes/cube.utah -o "$o" --aa area --mode phong; expect_err "unlit, flat or gouraud"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --aa area --mode hidden --lines zbuffer; expect_err "lines appel"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --aa exact; expect_err "samples area"
expect_exit 3 "$UTAH" render scenes/cube.utah -o "$o" --visibility scanline --mode wire; expect_err "--visibility zbuffer"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --visibility zigzag; expect_err "scanline warnock"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --frobnicate
expect_exit 2 "$UTAH" nosuchcommand
# unwritable output: a missing directory
expect_exit 1 "$UTAH" render scenes/cube.utah -o "$T/nodir/o.ppm"; expect_err "cannot write"; expect_no_file "$T/nodir/o.ppm"
# a failed render never clobbers an existing file
echo keep > "$T/keep.ppm"
expect_exit 1 "$UTAH" render "$T/kw.utah" -o "$T/keep.ppm"
[ "$(cat "$T/keep.ppm")" = keep ] || { echo "FAIL: existing output clobbered"; fails=$((fails + 1)); }
# inside a scene file: an include or texture the readers do not take, an empty scene, a
# camera, hole or modelling statement that cannot be, a number beyond float range: bad input
printf 'sphere 0 0 0 1\ninclude part.xyz\n' > "$T/inc.utah"
expect_exit 1 "$UTAH" render "$T/inc.utah" -o "$o"; expect_err "inc.utah:2: expected a scene file"; expect_err "found 'part.xyz'"; expect_no_file "$o"
printf 'sphere 0 0 0 1\ntexture t pic.xyz\n' > "$T/tex.utah"
expect_exit 1 "$UTAH" render "$T/tex.utah" -o "$o"; expect_err "tex.utah:2: expected a readable texture image"; expect_no_file "$o"
printf '# nothing here\n' > "$T/empty.utah"
expect_exit 1 "$UTAH" render "$T/empty.utah" -o "$o"; expect_err "empty.utah: expected at least one object"; expect_no_file "$o"
grep -q -- '--view' "$T/err" && { echo "FAIL: the empty-scene message cites --view"; fails=$((fails + 1)); }
printf 'sphere 0 0 0 1\n\ncamera from 1 1 1 at 1 1 1\n' > "$T/cam.utah"
expect_exit 1 "$UTAH" render "$T/cam.utah" -o "$o"; expect_err "cam.utah:3: expected a camera 'at' apart from 'from', found both 1 1 1"
printf 'sphere 0 0 0 1\ncamera from 0 0 5 at 0 0 0 angle 200\n' > "$T/cam.utah"
expect_exit 1 "$UTAH" render "$T/cam.utah" -o "$o"; expect_err "cam.utah:2: expected a camera angle in (0, 180) degrees, found 200"
printf 'extrude 1 0 0 4 0 4 4 0 4 hole 5 5 6 5 6 6\n' > "$T/hole.utah"
expect_exit 1 "$UTAH" render "$T/hole.utah" -o "$o"; expect_err "hole.utah:1: expected hole 1 inside the outline, found"
printf 'revolve 8 0 0 0 0\n' > "$T/rev.utah"
expect_exit 1 "$UTAH" render "$T/rev.utah" -o "$o"; expect_err "rev.utah:1: expected a profile"
printf 'triangle 1e39 0 0 1 0 0 0 1 0\n' > "$T/big.utah"
expect_exit 1 "$UTAH" render "$T/big.utah" -o "$o"; expect_err "big.utah:1: expected 9 numbers after 'triangle', found 1e+39 (beyond float range)"
# include cycles are named once as a cycle; too deep a chain gives one compact line
printf 'sphere 0 0 0 1\ninclude b.utah\n' > "$T/a.utah"; printf '\n\ninclude a.utah\n' > "$T/b.utah"
expect_exit 1 "$UTAH" render "$T/a.utah" -o "$o"; expect_err "b.utah:3: include cycle: $T/a.utah -> $T/b.utah -> $T/a.utah"
[ "$(grep -c 'included from' "$T/err")" -eq 0 ] || { echo "FAIL: cycle message repeats the chain"; fails=$((fails + 1)); }
i=0; while [ $i -lt 20 ]; do printf 'include d%d.utah\n' $((i + 1)) > "$T/d$i.utah"; i=$((i + 1)); done
printf 'sphere 0 0 0 1\n' > "$T/d20.utah"
expect_exit 1 "$UTAH" render "$T/d0.utah" -o "$o"; expect_err "d16.utah:1: expected includes nested at most 16 deep, found 17"
[ "$(wc -l < "$T/err")" -eq 1 ] && ! grep -q 'included from' "$T/err" || { echo "FAIL: depth message not one line"; cat "$T/err"; fails=$((fails + 1)); }
# more bad usage: an extra argument, raw RGBx without its size
expect_exit 2 "$UTAH" render scenes/cube.utah extra.utah -o "$o"; expect_err "unexpected extra argument 'extra.utah'"; expect_no_file "$o"
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/a.rgbx" -W 8 -H 8
expect_exit 2 "$UTAH" diff "$T/a.rgbx" "$T/a.rgbx"; expect_err "give its size with -W N -H N"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --scale 0; expect_err "bad value for --scale"; expect_no_file "$o"
# what a build cannot do: exit 3 with a message (wire lines are not on the OpenCL kernels)
expect_exit 3 "$UTAH" render scenes/cube.utah -o "$o" --engine cl --mode wire; expect_err "engine cl"; expect_no_file "$o"
finish
