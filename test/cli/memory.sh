# The memory budget: every job too large for --max-memory stops with exit 1, a message that
# gives the need and the budget in MiB, and no output file; it stops before it allocates
# (the process stays small), and the same job runs under a budget that fits.
. test/cli_lib.sh
over() {      # over WHAT CMD...: exit 1, the budget message, no output, small peak memory
  what=$1; shift
  expect_exit 1 /usr/bin/env "$@"
  expect_err "MiB"; expect_err "memory budget of 64 MiB"; expect_err "$what"
  expect_no_file "$T/o.ppm"
}
B="--max-memory 64M"
over "30000 x 30000 image" "$UTAH" render scenes/cube.utah -o "$T/o.ppm" -W 30000 -H 30000 $B
over "65536 x 16384 image" "$UTAH" render scenes/cube.utah -o "$T/o.ppm" -W 65536 -H 16384 $B
over "the tessellation needs" "$UTAH" render scenes/teapot.bpt -o "$T/o.ppm" --tess 1024 $B
# a big texture: refused from its size before any texel is converted
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/big.ppm" -W 2500 -H 2500 --quiet
sed "s|spot_texture.png|$T/big.ppm|; s|include spot_triangulated.obj|include $(pwd)/scenes/spot_triangulated.obj|" \
  scenes/spot.utah > "$T/tex.utah"
over "2500 x 2500 texture" "$UTAH" render "$T/tex.utah" -o "$T/o.ppm" $B
expect_exit 0 "$UTAH" render "$T/tex.utah" -o "$T/o.ppm" -W 32 -H 32 --max-memory 1G
rm -f "$T/o.ppm"
# utah diff of images larger than the budget
expect_exit 1 "$UTAH" diff "$T/big.ppm" "$T/big.ppm" --max-memory 16M
expect_err "big.ppm"; expect_err "memory budget of 16 MiB"
# a PNG whose pixels would not fit: refused from its header, before any row is decoded
if has_feature png; then
  expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/big.png" -W 2500 -H 2500 --quiet
  expect_exit 1 "$UTAH" diff "$T/big.png" "$T/big.png" --max-memory 16M
  expect_err "a 2500 x 2500 image of 4-byte pixels needs 24 MiB"; expect_err "budget of 16 MiB"
fi
# one face line of 300000 corners: the reader's and triangulator's arrays are budgeted
awk 'BEGIN { n = 300000; for (i = 0; i < n; i++) printf "v %.6f %.6f 0\n", cos(6.2831853 * i / n), sin(6.2831853 * i / n);
             printf "f"; for (i = 1; i <= n; i++) printf " %d", i; printf "\n" }' > "$T/face.obj"
expect_exit 1 "$UTAH" render "$T/face.obj" -o "$T/o.ppm" --max-memory 8M
expect_err "memory budget of 8 MiB"; expect_no_file "$T/o.ppm"
expect_exit 0 "$UTAH" render "$T/face.obj" -o "$T/o.ppm" -W 32 -H 32 --max-memory 1G
# --stats reports the peak and the budget
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/s.ppm" --stats --max-memory 300M
expect_out '"memory_budget_mib":300'; expect_out '"memory_peak_mib":'
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/s.ppm" --max-memory none
# sizes: K, M, G, T (powers of 1024), none; under 1 MiB, zero and junk are bad usage
for bad in 0 512K 12Q -5M abc ""; do
  expect_exit 2 "$UTAH" render scenes/cube.utah -o "$T/s.ppm" --max-memory "$bad"
  expect_err "--max-memory"
done
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/s.ppm" --max-memory 1.5G
finish
