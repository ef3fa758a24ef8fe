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
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$o" --frobnicate
expect_exit 2 "$UTAH" nosuchcommand
# unwritable output: a missing directory
expect_exit 1 "$UTAH" render scenes/cube.utah -o "$T/nodir/o.ppm"; expect_err "cannot write"; expect_no_file "$T/nodir/o.ppm"
# a failed render never clobbers an existing file
echo keep > "$T/keep.ppm"
expect_exit 1 "$UTAH" render "$T/kw.utah" -o "$T/keep.ppm"
[ "$(cat "$T/keep.ppm")" = keep ] || { echo "FAIL: existing output clobbered"; fails=$((fails + 1)); }
# what a build cannot do: exit 3 with a message (wire lines are not on the OpenCL kernels)
expect_exit 3 "$UTAH" render scenes/cube.utah -o "$o" --engine cl --mode wire; expect_err "engine cl"; expect_no_file "$o"
finish
