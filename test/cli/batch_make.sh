#!/bin/sh
# test/cli/batch_make.sh: examples/batch/Makefile on a small sequence with make -j2 (in a copy
# of the scenes it renders).  Each frame it made is the same bytes as utah render --frames
# in one process; stats.csv holds one row per render; the contact sheet has the size its
# layout asks for; a second make renders nothing; after an include changes, make renders
# exactly the images that read it; where ffmpeg is installed (CI installs it), the MP4
# preview is a valid MP4 of the frames (ffprobe: codec, size, frame count).
. test/cli_lib.sh
command -v make >/dev/null 2>&1 || { echo "make is not installed"; exit 77; }
D=$T/scenes
O=$T/batch
mkdir -p "$D"
cp scenes/teapot_turn.utah scenes/demo.utah scenes/teapot.bpt scenes/cube.utah scenes/cube.tri "$D"
U=$(pwd)/$UTAH
run_make() {
  make -C examples/batch -s -j2 UTAH="$U" SCENES="$D" OUT="$O" EXT=ppm FRAMES=1-5 W=40 H=30 \
    COLS=3 STILLS="demo cube" MP4= "$@"
}
run_make >"$T/out" 2>"$T/err" || { echo "FAIL: make"; cat "$T/err"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" render "$D/teapot_turn.utah" -W 40 -H 30 --frames 1-5 -o "$T/seq%04d.ppm"
for n in 1 2 3 4 5; do
  f=$(printf %04d $n)
  cmp -s "$O/anim/f$f.ppm" "$T/seq$f.ppm" || { echo "FAIL: frame $n differs"; fails=$((fails + 1)); }
done
rows=$(wc -l <"$O/stats.csv")
[ "$rows" -eq 8 ] || { echo "FAIL: stats.csv has $rows lines, expected 1 + 7"; fails=$((fails + 1)); }
grep -q "^scene,output,frame," "$O/stats.csv" || { echo "FAIL: stats.csv header"; fails=$((fails + 1)); }
grep -q "/anim/f0003.ppm,3,40,30," "$O/stats.csv" || { echo "FAIL: stats.csv frame row"; cat "$O/stats.csv"; fails=$((fails + 1)); }
# 5 frames in 3 columns: 2 rows of 40 x 30 cells
[ "$(head -c 11 "$O/sheet.ppm" | tr '\n' ' ')" = "P6 120 60 2" ] ||
  { echo "FAIL: the sheet's header: $(head -c 11 "$O/sheet.ppm" | od -c | head -2)"; fails=$((fails + 1)); }
# nothing to do a second time
run_make -q || { echo "FAIL: not up to date after a build"; fails=$((fails + 1)); }
# the teapot changes: the frames and the demo still are remade, the cube is not
sleep 1
touch "$D/teapot.bpt"
run_make -n >"$T/plan" 2>&1
grep -q "demo.utah" "$T/plan" || { echo "FAIL: demo not remade"; cat "$T/plan"; fails=$((fails + 1)); }
[ "$(grep -c "teapot_turn.utah" "$T/plan")" -eq 5 ] || { echo "FAIL: frames not all remade"; cat "$T/plan"; fails=$((fails + 1)); }
grep -q "cube.utah" "$T/plan" && { echo "FAIL: cube remade"; fails=$((fails + 1)); }
# another sequence: every frame is remade (the clock changes), the stills are not
run_make FRAMES=1-6 -n >"$T/plan" 2>&1
[ "$(grep -c "teapot_turn.utah" "$T/plan")" -eq 6 ] || { echo "FAIL: FRAMES=1-6 remakes $(grep -c "teapot_turn.utah" "$T/plan") frames"; cat "$T/plan"; fails=$((fails + 1)); }
grep -q "cube.utah" "$T/plan" && { echo "FAIL: cube remade for FRAMES"; fails=$((fails + 1)); }
# the animated preview, where ffmpeg is installed
if command -v ffmpeg >/dev/null 2>&1; then
  run_make MP4="$O/anim.mp4" "$O/anim.mp4" >"$T/out" 2>"$T/err" ||
    { echo "FAIL: make anim.mp4"; cat "$T/err"; fails=$((fails + 1)); }
  # an MP4 container holding one 40 x 30 H.264 stream of the 5 frames, as ffprobe reads it
  got=$(ffprobe -v error -select_streams v:0 -count_frames -show_entries \
    format=format_name:stream=codec_name,width,height,nb_read_frames -of csv=p=0 \
    "$O/anim.mp4" 2>&1 | tr '\n' ' ')
  case "$got" in
    'h264,40,30,5 "mov,mp4,m4a,3gp,3g2,mj2" ') ;;
    *) echo "FAIL: anim.mp4: ffprobe reads '$got', expected h264,40,30,5 in an MP4"
       fails=$((fails + 1)) ;;
  esac
else
  echo "note: ffmpeg not installed: the MP4 preview is not made"
fi
finish
