# tools/cornell_walls.py against utah diff (OpenEXR's decoder): on a ZIP-compressed EXR that
# utah writes, its relative RMSE times the reference's mean (a flat grey image of mean 0.5)
# is the RMSE over R, G, B that utah diff reports; an image against itself is 0, and the
# noise correction takes S out in quadrature; a flat image twice as bright differs by 1 on
# every wall, which --max-wall-rel 0.99 refuses and 1.01 accepts.  Skips without OpenEXR or python3.
. test/cli_lib.sh
has_feature exr || { echo "SKIP: this build has no OpenEXR"; exit 77; }
command -v python3 >/dev/null 2>&1 || { echo "SKIP: python3 is not installed"; exit 77; }
printf 'size 64 48\nbackground 0.25 0.5 0.75\ncamera from 0 0 5 at 0 0 0\nsphere 0 30 0 1\n' \
  > "$T/flat.utah"
expect_exit 0 "$UTAH" render "$T/flat.utah" -o "$T/flat.exr"
expect_exit 0 "$UTAH" render scenes/cornell.utah --mode ray -W 64 -H 48 -o "$T/box.exr"
expect_exit 0 "$UTAH" diff "$T/box.exr" "$T/flat.exr"
abs=$(awk '$1 == "R" || $1 == "G" || $1 == "B" { s += $2 * $2 }
           END { printf "%.6f", sqrt(s / 3) }' "$T/out")
python3 tools/cornell_walls.py "$T/box.exr" "$T/flat.exr" > "$T/walls" 2>"$T/err" ||
  { cat "$T/err"; fails=$((fails + 1)); }
rel=$(sed -n 's/^relative rmse \([0-9.]*\) .*/\1/p' "$T/walls")
awk -v a="$abs" -v r="$rel" 'BEGIN { exit !(a > 0.1 && (r * 0.5 - a) ^ 2 < 1e-10) }' ||
  { echo "FAIL: relative rmse $rel x 0.5 is not utah diff's $abs"; fails=$((fails + 1)); }
grep -q '^back .* 0.2500 0.5000 0.7500 *[0-9.]*$' "$T/walls" ||
  { echo "FAIL: the flat image's wall mean:"; cat "$T/walls"; fails=$((fails + 1)); }
python3 tools/cornell_walls.py "$T/box.exr" "$T/box.exr" --max-rel-rmse 0 > "$T/walls" ||
  { echo "FAIL: an image against itself"; fails=$((fails + 1)); }
grep -q '^relative rmse 0.00000 ' "$T/walls" || { cat "$T/walls"; fails=$((fails + 1)); }
python3 tools/cornell_walls.py "$T/box.exr" "$T/flat.exr" --ref-noise 0.1 > "$T/walls"
d=$(sed -n 's/.*taken out: \([0-9.]*\)).*/\1/p' "$T/walls")
awk -v r="$rel" -v d="$d" 'BEGIN { exit !((d - sqrt(r * r - 0.01)) ^ 2 < 1e-9) }' ||
  { echo "FAIL: noise taken out: $d from $rel"; fails=$((fails + 1)); }
expect_exit 1 python3 tools/cornell_walls.py "$T/box.exr" "$T/flat.exr" --max-rel-rmse 0.01
expect_exit 2 python3 tools/cornell_walls.py "$T/box.exr"
printf 'size 64 48\nbackground 0.5 1 1.5\ncamera from 0 0 5 at 0 0 0\nsphere 0 30 0 1\n' \
  > "$T/flat2.utah"
expect_exit 0 "$UTAH" render "$T/flat2.utah" -o "$T/flat2.exr"
python3 tools/cornell_walls.py "$T/flat2.exr" "$T/flat.exr" --max-wall-rel 1.01 > "$T/walls" ||
  { echo "FAIL: walls twice as bright refused at 1.01"; fails=$((fails + 1)); }
[ "$(grep -c ' 1\.0000$' "$T/walls")" -eq 6 ] ||
  { echo "FAIL: walls twice as bright:"; cat "$T/walls"; fails=$((fails + 1)); }
expect_exit 1 python3 tools/cornell_walls.py "$T/flat2.exr" "$T/flat.exr" --max-wall-rel 0.99
finish
