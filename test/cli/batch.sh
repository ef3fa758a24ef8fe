#!/bin/sh
# test/cli/batch.sh: the batch side of utah render (docs/batch.md).  Expressions in .utah
# numbers against values worked out by hand (through `utah info`'s bounds), errors at their
# column; --frames in one process against --frame per process (the same bytes), frames that
# move; --region parts stitched against the full render, byte for byte, with supersampling
# filters, blurs, both raster paths, 16-bit framebuffers and in ray mode (from the sidecars,
# and from the files' own metadata alone); stitch refusing missing, overlapping and
# mismatched parts; --deps and -MD read by make, which re-renders exactly when an input
# changes; bad ranges and names.
. test/cli_lib.sh
S=$T/s
mkdir -p "$S"
if has_feature png; then X=png; else X=ppm; fi

# ---- expressions: bounds of spheres placed by them (radius 1 unless said) ----
cat >"$S/e.utah" <<'EOF'
sphere 0 0 0 lerp(1, 3, clock)
sphere (1 + 2 * 3 - -4 / 2) (sqrt(16) * cos(pi)) 0 1
sphere 0 ( 2 * (frame - 1) ) 0 1
EOF
# frame 2 of 0-4: clock 0.5, radius 2; centres (9, -4, 0) and (0, 2, 0)
expect_exit 0 "$UTAH" info "$S/e.utah" --frames 0-4 --frame 2
expect_out "bounds: -2 -5 -2 .. 10 3 2"
expect_out "animated: clock 0.5, frame 2"
# frame 4 of 0-4: clock 1, radius 3; the third sphere at y = 6
expect_exit 0 "$UTAH" info "$S/e.utah" --frames 0-4 --frame 4
expect_out "bounds: -3 -5 -3 .. 10 7 3"
# no --frames: clock 0, frame 0
expect_exit 0 "$UTAH" info "$S/e.utah"
expect_out "bounds: -1 -5 -1 .. 10 1 1"
# errors: FILE:LINE:COLUMN
printf 'sphere 0 0 0 1\nsphere 0 0 0 (1 + foo)\n' >"$S/bad1.utah"
expect_exit 1 "$UTAH" info "$S/bad1.utah"
expect_err "bad1.utah:2:19: expected clock, frame, pi, sin, cos, sqrt, lerp or a number, found 'foo'"
printf 'sphere 0 0 0 2/(clock*0)\n' >"$S/bad2.utah"
expect_exit 1 "$UTAH" info "$S/bad2.utah"
expect_err "bad2.utah:1:15: expected a division by a non-zero number"
printf 'sphere 0 0 0 (1+2\n' >"$S/bad3.utah"
expect_exit 1 "$UTAH" info "$S/bad3.utah"
expect_err "bad3.utah:1:18: expected ')', found the end of the expression"
printf 'sphere 0 0 0 sqrt(0-1)\n' >"$S/bad4.utah"
expect_exit 1 "$UTAH" info "$S/bad4.utah"
expect_err "bad4.utah:1:14: expected sqrt of a number >= 0"
printf 'sphere 0 0 0 1**2\n' >"$S/bad5.utah"
expect_exit 1 "$UTAH" info "$S/bad5.utah"
expect_err "bad5.utah:1:16: expected a number, a name or '(', found '*'"

# ---- frames: one process, or one per frame: the same bytes; frames that move ----
A=scenes/teapot_turn.utah
expect_exit 0 "$UTAH" render $A -W 96 -H 72 --frames 1-7/3 -o "$S/seq%03d.$X"
for f in 001 004 007; do
  [ -f "$S/seq$f.$X" ] || { echo "FAIL: frame $f not written"; fails=$((fails + 1)); }
done
[ -e "$S/seq002.$X" ] && { echo "FAIL: frame 2 written with STEP 3"; fails=$((fails + 1)); }
for f in 1 4 7; do
  n=$(printf %03d $f)
  expect_exit 0 "$UTAH" render $A -W 96 -H 72 --frames 1-7 --frame $f -o "$S/one$n.$X"
  cmp -s "$S/seq$n.$X" "$S/one$n.$X" || { echo "FAIL: frame $f differs"; fails=$((fails + 1)); }
done
cmp -s "$S/seq001.$X" "$S/seq004.$X" && { echo "FAIL: frames 1 and 4 are the same"; fails=$((fails + 1)); }
# ray mode: the camera flight, in one process or alone
expect_exit 0 "$UTAH" render scenes/balls_fly.utah -W 32 -H 32 --frames 1-3 -o "$S/fly%d.$X"
expect_exit 0 "$UTAH" render scenes/balls_fly.utah -W 32 -H 32 --frames 1-3 --frame 3 -o "$S/fly.$X"
cmp -s "$S/fly3.$X" "$S/fly.$X" || { echo "FAIL: ray frame 3 differs"; fails=$((fails + 1)); }
cmp -s "$S/fly1.$X" "$S/fly3.$X" && { echo "FAIL: the camera did not move"; fails=$((fails + 1)); }
# a block of the sequence in one process (--frame N-M): the same frames again
expect_exit 0 "$UTAH" render $A -W 96 -H 72 --frames 1-7 --frame 4-7 -o "$S/blk%03d.$X"
cmp -s "$S/blk004.$X" "$S/one004.$X" && cmp -s "$S/blk007.$X" "$S/one007.$X" ||
  { echo "FAIL: --frame 4-7 differs"; fails=$((fails + 1)); }
[ -e "$S/blk005.$X" ] && [ ! -e "$S/blk003.$X" ] || { echo "FAIL: --frame 4-7 frames"; fails=$((fails + 1)); }
expect_exit 2 "$UTAH" render $A --frames 1-7 --frame 6-4 -o "$S/r%d.$X"
# a scene without clock or frame: every frame the same image as a single render
expect_exit 0 "$UTAH" render scenes/cube.utah -W 40 -H 30 --frames 0-2 -o "$S/still%d.$X"
expect_exit 0 "$UTAH" render scenes/cube.utah -W 40 -H 30 -o "$S/still.$X"
for f in 0 1 2; do
  cmp -s "$S/still$f.$X" "$S/still.$X" || { echo "FAIL: still frame $f"; fails=$((fails + 1)); }
done
# bad usage: reversed, empty or malformed ranges, %d missing or doubled, --frame outside
expect_exit 2 "$UTAH" render $A --frames 5-3 -o "$S/r%d.$X"
expect_err "is reversed"
for r in "" 1- -3 1-5/0 a-b 1-5/x; do
  expect_exit 2 "$UTAH" render $A --frames "$r" -o "$S/r%d.$X"
done
expect_exit 2 "$UTAH" render $A --frames 1-3 -o "$S/nofield.$X"
expect_err "needs %d (or %04d) in the output name"
expect_no_file "$S/nofield.$X"
expect_exit 2 "$UTAH" render $A --frames 1-3 -o "$S/two%d%d.$X"
expect_exit 2 "$UTAH" render $A --frames 1-3 --frame 9 -o "$S/x.$X"
ls "$S"/r* >/dev/null 2>&1 && { echo "FAIL: a bad range wrote frames"; fails=$((fails + 1)); }

# a frame that fails stops the sequence, naming it; the frames before it stay whole
printf 'camera from 0 0 5 at 0 0 0\nsphere 0 0 0 (1/(2-frame))\n' >"$S/fail.utah"
expect_exit 1 "$UTAH" render "$S/fail.utah" -W 16 -H 16 --frames 0-3 -o "$S/fail%d.ppm"
expect_err "fail.utah:2:16: expected a division by a non-zero number"
expect_err "stopped at frame 2 (clock 0.666667); the frames before it are written"
[ -f "$S/fail0.ppm" ] && [ -f "$S/fail1.ppm" ] || { echo "FAIL: frames 0, 1 missing"; fails=$((fails + 1)); }
expect_no_file "$S/fail2.ppm"
expect_no_file "$S/fail3.ppm"

# ---- regions: four parts stitched == the full render, byte for byte ----
tiles() {   # tiles NAME EXT W H OPTIONS...: full render, 4 uneven parts, stitch, compare
  name=$1; x=$2; w=$3; h=$4; shift 4
  expect_exit 0 "$UTAH" render scenes/demo.utah -W $w -H $h "$@" -o "$S/$name-full.$x"
  i=0
  for r in 0,0,37,29 37,0,$w,29 0,29,37,$h 37,29,$w,$h; do
    expect_exit 0 "$UTAH" render scenes/demo.utah -W $w -H $h "$@" --region $r \
      -o "$S/$name-p$i.$x"
    i=$((i + 1))
  done
  alpha=$(echo "$*" | grep -oE -- '--(alpha|png16|exr-float)' | tr '\n' ' ')
  expect_exit 0 "$UTAH" stitch "$S/$name-st.$x" "$S/$name-p0.$x" "$S/$name-p1.$x" \
    "$S/$name-p2.$x" "$S/$name-p3.$x" $alpha
  cmp -s "$S/$name-st.$x" "$S/$name-full.$x" || { echo "FAIL: $name stitched differs"; fails=$((fails + 1)); }
}
tiles plain $X 80 60
tiles tent $X 80 60 --ss 3 --filter tent3
tiles ray $X 80 60 --mode ray --ss 2
tiles phong ppm 80 60 --mode phong --ss 2 --filter tent5
tiles rgbx rgbx 80 60 --mode gouraud   # raw parts: placed (and sized) by their sidecars
tiles raytent $X 80 60 --mode ray --ss 2 --filter tent5 --alpha
tiles spd $X 80 60 --mode ray --spd --filter tent3
tiles dither $X 80 60 --mode ray --fb rgb565 --dither
# the raster scissor: fixed path with supersample tents, a whole-pixel blur, lines, dither
tiles fixed $X 80 60 --path fixed --ss 3 --filter tent3
tiles blur $X 80 60 --mode gouraud --filter blur5
tiles wire $X 80 60 --mode wire --ss 2
tiles fb555 $X 80 60 --mode gouraud --fb rgb555 --dither
if has_feature png; then tiles png16 png 80 60 --png16 --ss 2; fi
if has_feature exr; then
  tiles exr exr 80 60 --mode ray
  tiles exrf exr 80 60 --exr-float --ss 2 --filter tent3
fi
# the reference path's Z-buffer draws only the region (its blur grown by its reach)
tiles ref $X 80 60 --path ref --mode phong --ss 2 --filter tent3
tiles refblur $X 80 60 --path ref --filter blur3
# the OpenCL engine: the Z-buffer kernels and the ray kernel draw only the region
if has_feature cl && "$UTAH" info --devices >/dev/null 2>&1; then
  tiles clz $X 80 60 --engine cl --mode phong
  tiles clfix $X 80 60 --engine cl --path fixed --ss 2 --filter tent3
  tiles clray $X 80 60 --engine cl --mode ray --ss 2 --filter tent5
  expect_exit 0 "$UTAH" render scenes/demo.utah -W 80 -H 60 --mode ray --engine cl \
    --region 10,5,30,20 -o "$S/clrays.$X" --stats
  expect_out '"rays_eye":300,'   # 20 x 15 pixels, one ray each
fi
# ray mode traces only the region's eye rays
expect_exit 0 "$UTAH" render scenes/demo.utah -W 80 -H 60 --mode ray --ss 2 --region 10,5,30,20 \
  -o "$S/rays.$X" --stats
expect_out '"rays_eye":1200,'   # 20 x 15 pixels, 2 x 2 rays each
grep -q "^region 37 29 80 60" "$S/plain-p3.$X.region" || { echo "FAIL: sidecar"; fails=$((fails + 1)); }
# stitch refuses: a missing part, an overlap, a part of the wrong size, another frame's part
expect_exit 1 "$UTAH" stitch "$S/st.$X" "$S/plain-p0.$X" "$S/plain-p1.$X" "$S/plain-p2.$X"
expect_err "missing"
expect_exit 1 "$UTAH" stitch "$S/st.$X" "$S/plain-p0.$X" "$S/plain-p0.$X" "$S/plain-p1.$X" \
  "$S/plain-p2.$X" "$S/plain-p3.$X"
expect_err "plain-p0.$X (0,0,37,29) and $S/plain-p0.$X (0,0,37,29) overlap"
# a part whose file metadata and sidecar disagree
cp "$S/plain-p1.$X" "$S/wrong.$X"; cp "$S/plain-p0.$X.region" "$S/wrong.$X.region"
expect_exit 1 "$UTAH" stitch "$S/st.$X" "$S/wrong.$X" "$S/plain-p1.$X" "$S/plain-p2.$X" \
  "$S/plain-p3.$X"
expect_err "wrong.$X: its metadata puts it at (37, 0) of a 80 x 60 frame, but $S/wrong.$X.region at (0, 0) of a 80 x 60 one"
# a file without metadata of the wrong size for its sidecar
expect_exit 0 "$UTAH" render scenes/demo.utah -W 43 -H 29 -o "$S/size.$X"
cp "$S/plain-p0.$X.region" "$S/size.$X.region"
expect_exit 1 "$UTAH" stitch "$S/st.$X" "$S/size.$X" "$S/plain-p1.$X" "$S/plain-p2.$X" \
  "$S/plain-p3.$X"
expect_err "size.$X is 43 x 29, but its region 0,0,37,29 is 37 x 29"
# the place in the file alone (sidecars gone): every format, byte for byte
for name in plain phong png16 exr; do
  x=$(ls "$S/$name-p0".* 2>/dev/null | grep -v '\.region$' | sed 's/.*\.//')
  [ -n "$x" ] || continue
  mkdir -p "$S/meta"
  for i in 0 1 2 3; do cp "$S/$name-p$i.$x" "$S/meta/$name-p$i.$x"; done
  alpha=$(case $name in png16) echo --png16;; esac)
  expect_exit 0 "$UTAH" stitch "$S/meta/$name.$x" "$S/meta/$name-p0.$x" "$S/meta/$name-p1.$x" \
    "$S/meta/$name-p2.$x" "$S/meta/$name-p3.$x" $alpha
  cmp -s "$S/meta/$name.$x" "$S/$name-full.$x" || { echo "FAIL: $name from metadata differs"; fails=$((fails + 1)); }
done
[ -f "$S/meta/phong.ppm" ] || { echo "FAIL: no PPM stitched from metadata"; fails=$((fails + 1)); }
head -2 "$S/phong-p3.ppm" | grep -q "^# utah-region full 80 60 region 37 29 80 60$" ||
  { echo "FAIL: PPM region comment"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" render scenes/demo.utah -W 90 -H 60 --region 0,0,37,29 -o "$S/other.$X"
expect_exit 1 "$UTAH" stitch "$S/st.$X" "$S/other.$X" "$S/plain-p1.$X" "$S/plain-p2.$X" \
  "$S/plain-p3.$X"
expect_err "of a 80 x 60 frame, but"
expect_exit 1 "$UTAH" stitch "$S/st.$X" "$S/plain-full.$X"
expect_err "no region"
expect_no_file "$S/st.$X"
expect_exit 2 "$UTAH" render scenes/demo.utah -W 80 -H 60 --region 0,0,81,10 -o "$S/out.$X"
expect_err "lies outside the 80 x 60 frame"
expect_no_file "$S/out.$X"
for r in 0,0,0,10 5,5,4,9 1,2,3 a,b,c,d; do
  expect_exit 2 "$UTAH" render scenes/demo.utah --region "$r" -o "$S/out.$X"
done

# ---- make dependencies: --deps and -MD, read by make ----
if command -v make >/dev/null 2>&1; then
  M=$T/m
  mkdir -p "$M/parts"
  cp scenes/teapot.bpt "$M/parts/pot.bpt"
  printf 'camera from 0 3 9 at 0 1 0 up 0 1 0 angle 34\nrotate x -90\ninclude parts/pot.bpt\n' \
    >"$M/a.utah"
  cat >"$M/Makefile" <<EOF
all: a.$X b.$X
a.$X: a.utah
	$PWD/$UTAH render a.utah -W 32 -H 24 -o \$@ --deps a.d
b.$X: a.utah
	$PWD/$UTAH render a.utah -W 32 -H 24 -o \$@ -MD
-include a.d b.d
EOF
  (cd "$M" && make -s) >"$T/out" 2>&1 || { echo "FAIL: make"; cat "$T/out"; fails=$((fails + 1)); }
  grep -q "parts/pot.bpt" "$M/a.d" || { echo "FAIL: a.d lacks the include"; cat "$M/a.d"; fails=$((fails + 1)); }
  grep -q "parts/pot.bpt" "$M/b.d" || { echo "FAIL: -MD: b.d lacks the include"; fails=$((fails + 1)); }
  (cd "$M" && make -q) || { echo "FAIL: make -q: not up to date after a build"; fails=$((fails + 1)); }
  sleep 1; touch "$M/parts/pot.bpt"
  (cd "$M" && make -q) && { echo "FAIL: make -q: up to date after the include changed"; fails=$((fails + 1)); }
  (cd "$M" && make -s) >"$T/out" 2>&1 && (cd "$M" && make -q) ||
    { echo "FAIL: make after the include changed"; cat "$T/out"; fails=$((fails + 1)); }
  # a deleted include: make re-renders (and fails on the scene), it does not stop on the rule
  rm "$M/parts/pot.bpt"
  (cd "$M" && make -s) >"$T/out" 2>&1
  grep -q "No rule to make target" "$T/out" && { echo "FAIL: a deleted include stops make"; fails=$((fails + 1)); }
  grep -q "pot.bpt" "$T/out" || { echo "FAIL: the render did not run without its include"; cat "$T/out"; fails=$((fails + 1)); }
else
  echo "note: make not installed: the --deps part is skipped"
fi
finish
