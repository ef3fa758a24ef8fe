# The radiosity material fields of .utah: emit below zero and reflectance outside [0, 1) are
# bad input (exit 1) at FILE:LINE, and nothing is written; scenes/cornell.utah reads.
. test/cli_lib.sh
o="$T/o.ppm"
printf 'sphere 0 0 0 1\nmaterial lamp emit 1 -0.5 2\n' > "$T/emit.utah"
expect_exit 1 "$UTAH" render "$T/emit.utah" -o "$o"
expect_err "emit.utah:2: expected emit (3 numbers) >= 0, found 1 -0.5 2"; expect_no_file "$o"
printf 'material wall reflectance 0.5 1 0.5\nsphere 0 0 0 1\n' > "$T/refl.utah"
expect_exit 1 "$UTAH" render "$T/refl.utah" -o "$o"
expect_err "refl.utah:1: expected a reflectance in [0, 1), found 0.5 1 0.5"; expect_no_file "$o"
printf '\nmaterial wall reflectance -0.1 0.2 0.3\nsphere 0 0 0 1\n' > "$T/neg.utah"
expect_exit 1 "$UTAH" render "$T/neg.utah" -o "$o"
expect_err "neg.utah:2: expected a reflectance in [0, 1), found -0.1 0.2 0.3"; expect_no_file "$o"
printf 'material wall reflectance 0.5 0.5\nsphere 0 0 0 1\n' > "$T/short.utah"
expect_exit 1 "$UTAH" render "$T/short.utah" -o "$o"
expect_err "short.utah:1:"; expect_no_file "$o"
expect_exit 0 "$UTAH" info scenes/cornell.utah
finish
