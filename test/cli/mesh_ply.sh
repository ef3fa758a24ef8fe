# utah mesh -o OUT.ply: the teapot's patches as binary little-endian PLY, read back by utah
# itself with as many triangles and vertices as the OBJ of the same tessellation holds.
. test/cli_lib.sh
expect_exit 0 "$UTAH" mesh scenes/teapot.bpt -o "$T/t.obj" --tess 4
expect_exit 0 "$UTAH" mesh scenes/teapot.bpt -o "$T/t.ply" --tess 4
head -c 60 "$T/t.ply" | grep -q 'format binary_little_endian 1.0' ||
  { echo "FAIL: not binary little-endian PLY"; fails=$((fails + 1)); }
nv=$(grep -c '^v ' "$T/t.obj"); nf=$(grep -c '^f ' "$T/t.obj")
grep -a -q "^element vertex $nv\$" "$T/t.ply" && grep -a -q "^element face $nf\$" "$T/t.ply" ||
  { echo "FAIL: PLY counts differ from the OBJ's ($nv vertices, $nf faces)"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" info "$T/t.ply"; expect_out "$nf"
expect_exit 0 "$UTAH" render "$T/t.ply" -o "$T/p.ppm" -W 32 -H 32
expect_exit 0 "$UTAH" render "$T/t.obj" -o "$T/o.ppm" -W 32 -H 32
expect_exit 0 "$UTAH" diff "$T/p.ppm" "$T/o.ppm" --max-rmse 0
expect_exit 2 "$UTAH" mesh scenes/teapot.bpt -o "$T/x.stl"; expect_err ".obj or .ply"
expect_no_file "$T/x.stl"
finish
