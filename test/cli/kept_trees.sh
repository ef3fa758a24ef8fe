#!/bin/sh
# test/cli/kept_trees.sh: the trees one process keeps across --frames (docs/rendering.md,
# "Kept across renders"): a camera moving over still geometry builds the world BSP and the BVH
# once, geometry that moves builds them every frame, and each frame is the same bytes as the
# frame rendered alone; `utah info --visibility bsp` prints the world tree of a hand-solved
# scene (a triangle in z = 0 cut by one in x = 0.5: the root, and the cut one's three pieces
# on its two sides: 3 nodes, 4 polygons, 1 split, depth 2).
. test/cli_lib.sh
cat >"$T/two.nff" <<'EOF'
v
from 3 2 6
at 0 0 0
up 0 1 0
angle 40
hither 0.1
resolution 48 32
l 3 4 5
f 0.9 0.5 0.2 0.7 0.3 20 0 1
p 3
-1 -1 0
1 -1 0
0 1 0
p 3
0.5 0 -1
0.5 1 -1
0.5 0.5 1
EOF
printf 'size 48 32\ninclude two.nff\ncamera from (3 + clock) 2 6 at 0 0 0 up 0 1 0\n' \
  >"$T/still.utah"
printf 'size 48 32\nrotate y (20 * clock)\ninclude two.nff\n' >"$T/moving.utah"

expect_exit 0 "$UTAH" info "$T/two.nff" --visibility bsp
expect_out "bsp: world tree of 3 nodes, 4 polygons after 1 splits, depth 2"
expect_exit 0 "$UTAH" info "$T/two.nff"
if grep -q "^bsp:" "$T/out"; then echo "FAIL: info printed the tree unasked"; fails=$((fails + 1)); fi

# count WHAT N: the last command's stdout holds N lines with WHAT
count() {
  got=$(grep -cF -- "$1" "$T/out")
  if [ "$got" -ne "$2" ]; then
    echo "FAIL: $got frames with '$1', expected $2:"; cat "$T/out"; fails=$((fails + 1))
  fi
}
# frames KEY SCENE OPTS...: frames 1-3 in one process, then frame 3 alone: the same bytes
frames() {
  key=$1 sc=$2; shift 2
  expect_exit 0 "$UTAH" render "$T/$sc.utah" --frames 1-3 -o "$T/$sc-$key-%d.ppm" --stats \
    --quiet "$@"
  cp "$T/out" "$T/stats"
  expect_exit 0 "$UTAH" render "$T/$sc.utah" --frames 1-3 --frame 3 -o "$T/one-%d.ppm" --quiet "$@"
  if ! cmp -s "$T/$sc-$key-3.ppm" "$T/one-3.ppm"; then
    echo "FAIL: $sc $key: frame 3 of the sequence differs from frame 3 alone"; fails=$((fails + 1))
  fi
  cp "$T/stats" "$T/out"
}
frames bsp still --visibility bsp
count '"bsp_tree":"built"' 1
count '"bsp_tree":"reused"' 2
frames bsp moving --visibility bsp
count '"bsp_tree":"built"' 3
frames ray still --mode ray
count '"bvh":"built"' 1
count '"bvh":"reused"' 2
frames ray moving --mode ray
count '"bvh":"built"' 3
# the frames differ: the camera or the geometry moved
for sc in still moving; do
  if cmp -s "$T/$sc-bsp-1.ppm" "$T/$sc-bsp-3.ppm"; then
    echo "FAIL: $sc: frames 1 and 3 are the same"; fails=$((fails + 1))
  fi
done
finish
