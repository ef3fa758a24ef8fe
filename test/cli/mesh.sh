# utah mesh: the teapot's patches to an OBJ with normals; --stats gives the triangle count and
# the error (below --tol); the OBJ reads back with the same triangles and is watertight as an
# indexed mesh (no edge used more than twice, few open edges: the teapot's genuine boundaries);
# bad usage exits 2, bad input 1, and no partial file is left.
. test/cli_lib.sh
expect_exit 0 "$UTAH" mesh scenes/teapot.bpt -o "$T/t.obj" --tol 0.01 --stats
expect_out '"triangles":'; expect_out '"max_error":'
tris=$(sed -n 's/.*"triangles":\([0-9]*\).*/\1/p' "$T/out")
err=$(sed -n 's/.*"max_error":\([0-9.e+-]*\).*/\1/p' "$T/out")
awk -v e="$err" 'BEGIN { exit !(e > 0 && e <= 0.01) }' || { echo "FAIL: max_error $err"; fails=$((fails + 1)); }
[ "$(grep -c '^f ' "$T/t.obj")" -eq "$tris" ] || { echo "FAIL: face count"; fails=$((fails + 1)); }
grep -q '^vn ' "$T/t.obj" || { echo "FAIL: no normals"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" info "$T/t.obj"; expect_out "$tris"
awk '/^f / { for (i = 2; i <= 4; i++) { split($i, a, "/"); v[i] = a[1] }
             for (i = 2; i <= 4; i++) { j = i == 4 ? 2 : i + 1
               k = v[i] < v[j] ? v[i] " " v[j] : v[j] " " v[i]; n[k]++ } }
     END { for (k in n) { e++; if (n[k] == 1) b++; if (n[k] > 2) bad++ }
           if (bad || b > e / 50) { print "edges", e, "open", b, "over-used", bad; exit 1 } }' \
  "$T/t.obj" || { echo "FAIL: not watertight"; fails=$((fails + 1)); }
# uniform
expect_exit 0 "$UTAH" mesh scenes/teapot.bpt -o "$T/u.obj" --tess 4 --stats
expect_out '"triangles":992'
# a tolerance below float resolution is clamped with a warning
printf 'bspatch 0 0 0 1 0 0 2 0 0 3 0 0 0 1 0 1 1 0 2 1 0 3 1 0 0 2 0 1 2 0 2 2 0 3 2 0 0 3 0 1 3 0 2 3 0 3 3 0\n' > "$T/flat.utah"
expect_exit 0 "$UTAH" mesh "$T/flat.utah" -o "$T/f.obj" --tol 1e-15
expect_err "clamped"
# usage and input errors
expect_exit 2 "$UTAH" mesh scenes/teapot.bpt
expect_exit 2 "$UTAH" mesh scenes/teapot.bpt -o "$T/x.png"
expect_exit 2 "$UTAH" mesh scenes/teapot.bpt -o "$T/x.obj" --tess 4 --tol 0.1
expect_exit 1 "$UTAH" mesh "$T/missing.bpt" -o "$T/y.obj"
expect_no_file "$T/y.obj"
finish
