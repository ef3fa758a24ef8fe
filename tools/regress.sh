#!/bin/sh
# tools/regress.sh: the image regression check.  Runs a fixed list of cases (renders in every
# mode, number path, engine, visibility method, filter, framebuffer format and hardware
# model, into both float and 8-bit targets at one and two threads; meshes; `utah info`) with
# two builds of the CLI and compares what they write byte for byte: images (PNG files by
# their pixels, through `utah diff --max-rmse 0`: the deflate stream is the writer's choice),
# meshes, the `utah info` text and the --stats counters with the host timings taken out.
#
# usage: tools/regress.sh [--allow-missing] [--traversal-free] DIR CLI_A CLI_B
#        tools/regress.sh --list
#   DIR            scratch folder (DIR/a and DIR/b hold each build's outputs)
#   --allow-missing  a case that one build refuses with exit 3 (a feature it lacks), or whose
#                  `utah info` plan it cannot run, is skipped instead of counted as a
#                  difference (builds with other FEATURES)
#   --traversal-free  the ray tracer's traversal counters (accel_node_tests, tests_*) are
#                  left out of the --stats comparison, everything else (images, ray counts)
#                  compared as always: for a change to how the traversal counts (ray packets
#                  count per lane: docs/rendering.md, "Ray packets"), against a base that
#                  counts the other way
# Prints one line per differing case and a summary "regress: N same, N differ, N skipped";
# exits 1 when any case differs.  Cases that need ../shared/data are skipped without it.
# `make regress` builds REGRESS_BASE (default HEAD) beside the working tree and runs this.
set -u
allow_missing=0
traversal_free=0
one=0
if [ "${1:-}" = "--allow-missing" ]; then allow_missing=1; shift; fi
if [ "${1:-}" = "--traversal-free" ]; then traversal_free=1; shift; fi
# internal: --one DIR CLI_A CLI_B N renders case N (a line of DIR/cases) with both CLIs
if [ "${1:-}" = "--one" ]; then one=1; shift; fi

SHARED=${UT_SHARED:-../shared}/data
W="-W 96 -H 72"

# The cases, one per line: an id, a tab, the CLI arguments; @ stands for the output path
# without its extension.
cases() {
  raster_scenes="demo cube spot tube vase building quadric curves"
  for s in $raster_scenes; do
    for m in wire hidden unlit flat gouraud phong; do
      echo "$s-$m	render scenes/$s.utah -o @.ppm $W --mode $m"
      echo "$s-$m-t1-8	render scenes/$s.utah -o @.ppm $W --mode $m --threads 1 --target rgba8"
      echo "$s-$m-8	render scenes/$s.utah -o @.ppm $W --mode $m --target rgba8"
    done
    echo "$s-hidden-zbuffer	render scenes/$s.utah -o @.ppm $W --mode hidden --lines zbuffer"
    echo "$s-info	info scenes/$s.utah"
  done
  # vector output: Appel's visible segments and the wireframe as SVG text
  echo "cube-hidden-svg	render scenes/cube.utah -o @.svg $W --mode hidden --depth-cue"
  echo "demo-hidden-svg	render scenes/demo.utah -o @.svg $W --mode hidden --tess 4"
  echo "demo-wire-svg	render scenes/demo.utah -o @.svg $W --mode wire --tess 4"
  echo "no-svg-flat	render scenes/demo.utah -o @.svg $W --mode flat"
  echo "cube-tri	render scenes/cube.tri -o @.ppm $W --mode gouraud"
  echo "obj-spot	render scenes/spot_triangulated.obj -o @.ppm $W --mode phong --target rgba8"
  # the fixed-point path
  for m in unlit flat gouraud phong; do
    for b in 4 8; do
      echo "demo-fixed-$m-s$b	render scenes/demo.utah -o @.ppm $W --mode $m --path fixed --subpixel-bits $b"
    done
    for z in 16 32; do
      echo "cube-fixed-$m-z$z	render scenes/cube.utah -o @.ppm $W --mode $m --path fixed --zbits $z --target rgba8"
    done
    echo "demo-fixed-$m-ss3	render scenes/demo.utah -o @.ppm $W --mode $m --path fixed --ss 3 --filter tent3"
    echo "demo-fixed-$m-t1	render scenes/demo.utah -o @.ppm $W --mode $m --path fixed --threads 1 --target rgba8"
    echo "demo-ref-$m	render scenes/demo.utah -o @.ppm -W 48 -H 36 --mode $m --path ref"
    echo "demo-ref-$m-ss5	render scenes/demo.utah -o @.ppm -W 48 -H 36 --mode $m --path ref --ss 5 --filter tent5"
  done
  # supersampling and filters
  for ss in 2 3 5; do
    for f in box tent3 tent5 blur3; do
      echo "demo-ss$ss-$f	render scenes/demo.utah -o @.ppm $W --mode gouraud --ss $ss --filter $f"
      echo "spot-ss$ss-$f-8	render scenes/spot.utah -o @.ppm $W --ss $ss --filter $f --target rgba8"
    done
  done
  echo "demo-tent3-8	render scenes/demo.utah -o @.ppm $W --mode phong --filter tent3 --target rgba8"
  echo "demo-blur3-8	render scenes/demo.utah -o @.ppm $W --mode phong --filter blur3 --target rgba8"
  # framebuffer formats, dither and the hardware models
  for fb in rgb555 rgb565; do
    echo "demo-$fb	render scenes/demo.utah -o @.ppm $W --mode gouraud --fb $fb"
    echo "demo-$fb-d-8	render scenes/demo.utah -o @.ppm $W --mode gouraud --fb $fb --dither --target rgba8"
  done
  for hw in tms34020 sgi-gtx i860; do
    for m in flat gouraud; do
      echo "demo-hw-$hw-$m	render scenes/demo.utah -o @.ppm $W --mode $m --hw $hw"
      echo "cube-hw-$hw-$m-8	render scenes/cube.utah -o @.ppm $W --mode $m --hw $hw --ss 2 --target rgba8"
    done
  done
  echo "demo-hw-tms-fixed	render scenes/demo.utah -o @.ppm $W --mode gouraud --path fixed --hw tms34020"
  for r in tms34020 sgi-gtx i860 vram; do
    echo "hw-$r	hw $r"
  done
  echo "hw-vram-size	hw vram -W 1024 -H 768 --bpp 16"
  # visibility by drawing order
  for v in painter bsp; do
    x=""
    [ "$v" = bsp ] && x=" --bsp-space screen"
    for s in demo cube building; do
      echo "$s-$v	render scenes/$s.utah -o @.ppm $W --mode gouraud --visibility $v$x"
    done
    echo "demo-$v-wire	render scenes/demo.utah -o @.ppm $W --mode wire --visibility $v$x"
    echo "demo-$v-fixed	render scenes/demo.utah -o @.ppm $W --mode flat --path fixed --visibility $v$x"
  done
  echo "demo-bsp-h1	render scenes/demo.utah -o @.ppm $W --mode flat --visibility bsp --bsp-heuristic 1 --bsp-space screen"
  # the world-space BSP tree
  for s in demo cube building; do
    echo "$s-bsp-world	render scenes/$s.utah -o @.ppm $W --mode gouraud --visibility bsp --bsp-space world"
  done
  echo "demo-bsp-world-phong	render scenes/demo.utah -o @.ppm $W --mode phong --visibility bsp --bsp-space world"
  echo "demo-bsp-world-fixed	render scenes/demo.utah -o @.ppm $W --mode flat --path fixed --visibility bsp --bsp-space world"
  # visibility without a depth buffer, and exact area coverage
  for v in scanline warnock; do
    for s in demo cube building; do
      echo "$s-$v	render scenes/$s.utah -o @.ppm $W --mode gouraud --visibility $v"
    done
    echo "demo-$v-ss2	render scenes/demo.utah -o @.ppm $W --mode phong --ss 2 --visibility $v"
  done
  echo "demo-aa-area	render scenes/demo.utah -o @.ppm $W --mode flat --aa area"
  echo "demo-aa-area-gouraud	render scenes/demo.utah -o @.ppm $W --mode gouraud --aa area"
  # lighting models, interpolation, lines, transforms, tessellation, views
  for l in hw2 phong-reflect; do
    echo "demo-$l	render scenes/demo.utah -o @.ppm $W --mode phong --lighting $l"
    echo "demo-$l-g8	render scenes/demo.utah -o @.ppm $W --mode gouraud --lighting $l --target rgba8"
    echo "demo-$l-fixed	render scenes/demo.utah -o @.ppm $W --mode phong --lighting $l --path fixed"
  done
  echo "demo-persp	render scenes/demo.utah -o @.ppm $W --mode gouraud --perspective-color"
  echo "spot-persp	render scenes/spot.utah -o @.ppm $W --mode gouraud --perspective-color --target rgba8"
  echo "demo-cue	render scenes/demo.utah -o @.ppm $W --mode hidden --lines zbuffer --depth-cue --line-offset 2"
  echo "demo-cue-appel	render scenes/demo.utah -o @.ppm $W --mode hidden --depth-cue"
  echo "curves-cue	render scenes/curves.utah -o @.ppm $W --mode wire --depth-cue --tol 0.01"
  echo "demo-xf	render scenes/demo.utah -o @.ppm $W --rotate y:30 --translate 0.5,0,0 --scale 1.2 --shear 0.1,0,0,0,0,0"
  echo "demo-tess4	render scenes/demo.utah -o @.ppm $W --mode gouraud --tess 4"
  echo "demo-tol	render scenes/demo.utah -o @.ppm $W --mode gouraud --tol 0.01"
  echo "demo-object	render scenes/demo.utah -o @.ppm $W --view object"
  echo "demo-big	render scenes/demo.utah -o @.ppm -W 700 -H 500 --mode gouraud --target rgba8"
  echo "demo-big-t1	render scenes/demo.utah -o @.ppm -W 700 -H 500 --mode phong --threads 1 --target rgba8"
  echo "demo-srgb	render scenes/demo.utah -o @.ppm $W --srgb"
  echo "demo-rgbx	render scenes/demo.utah -o @.rgbx $W"
  # float outputs
  echo "demo-exr	render scenes/demo.utah -o @.exr $W --mode phong --exr-float"
  echo "demo-exr-fixed	render scenes/demo.utah -o @.exr $W --mode gouraud --path fixed --exr-float"
  echo "demo-exr-ref	render scenes/demo.utah -o @.exr -W 48 -H 36 --mode phong --path ref --exr-float"
  echo "demo-png16	render scenes/demo.utah -o @.png $W --mode gouraud --png16"
  # ray tracing
  for s in demo cube quadric spot tube; do
    echo "$s-ray	render scenes/$s.utah -o @.ppm $W --mode ray"
  done
  for s in teapot-s1 balls-s1 mount-s1 rings-s1; do
    for a in bvh grid none; do
      echo "$s-ray-$a	render scenes/$s.nff -o @.ppm -W 64 -H 64 --mode ray --accel $a"
    done
    echo "$s-ray-spd	render scenes/$s.nff -o @.ppm -W 64 -H 64 --mode ray --spd"
    echo "$s-ray-info	info scenes/$s.nff --mode ray"
  done
  echo "balls-ray-d2-ss3	render scenes/balls-s1.nff -o @.ppm -W 64 -H 64 --mode ray --depth 2 --ss 3 --filter tent3"
  echo "teapot-ray-t1	render scenes/teapot-s1.nff -o @.ppm -W 64 -H 64 --mode ray --threads 1 --target rgba8"
  echo "balls-ray-exr	render scenes/balls-s1.nff -o @.exr -W 64 -H 64 --mode ray --exr-float"
  echo "balls-ray-fb	render scenes/balls-s1.nff -o @.ppm -W 64 -H 64 --mode ray --fb rgb565 --dither"
  echo "teapot-raster	render scenes/teapot-s1.nff -o @.ppm -W 64 -H 64 --mode phong"
  for s in gears-s1 jacks-s1 lattice-s1 shells-s1 sombrero-s1 tetra-s1 tree-s1; do
    echo "shared-$s	render $SHARED/nff/$s.nff -o @.ppm -W 48 -H 48 --mode ray"
  done
  # the OpenCL engine
  for m in unlit flat gouraud phong; do
    echo "cl-demo-$m	render scenes/demo.utah -o @.ppm $W --mode $m --engine cl"
    echo "cl-demo-$m-8	render scenes/demo.utah -o @.ppm $W --mode $m --engine cl --target rgba8"
    echo "cl-demo-fixed-$m	render scenes/demo.utah -o @.ppm $W --mode $m --engine cl --path fixed"
  done
  echo "cl-demo-ss3	render scenes/demo.utah -o @.ppm $W --mode gouraud --engine cl --ss 3 --filter tent3"
  echo "cl-demo-fixed-ss2	render scenes/demo.utah -o @.ppm $W --mode phong --engine cl --path fixed --ss 2"
  echo "cl-demo-exr	render scenes/demo.utah -o @.exr $W --mode phong --engine cl --exr-float"
  echo "cl-demo-fixed-exr	render scenes/demo.utah -o @.exr $W --mode gouraud --engine cl --path fixed --exr-float"
  echo "cl-demo-reflect	render scenes/demo.utah -o @.ppm $W --mode phong --engine cl --lighting phong-reflect --target rgba8"
  echo "cl-demo-hw2-fixed	render scenes/demo.utah -o @.ppm $W --mode phong --engine cl --lighting hw2 --path fixed"
  for s in teapot-s1 balls-s1 mount-s1 rings-s1; do
    echo "cl-$s-ray	render scenes/$s.nff -o @.ppm -W 64 -H 64 --mode ray --engine cl"
    echo "cl-$s-ray-spd	render scenes/$s.nff -o @.ppm -W 64 -H 64 --mode ray --engine cl --spd"
  done
  echo "cl-quadric-ray	render scenes/quadric.utah -o @.ppm $W --mode ray --engine cl"
  echo "cl-balls-ray-ss3	render scenes/balls-s1.nff -o @.ppm -W 64 -H 64 --mode ray --engine cl --ss 3 --filter tent3"
  echo "cl-info	info scenes/demo.utah --engine cl --mode phong"
  # refusals: the same message and exit status
  echo "no-ref-wire	render scenes/demo.utah -o @.ppm $W --mode wire --path ref"
  echo "no-fixed-sgi	render scenes/demo.utah -o @.ppm $W --mode flat --path fixed --hw sgi-gtx"
  echo "no-cl-wire	render scenes/demo.utah -o @.ppm $W --mode wire --engine cl"
  echo "no-hidden-bsp	render scenes/demo.utah -o @.ppm $W --mode hidden --visibility bsp"
  echo "no-ray-hw	render scenes/demo.utah -o @.ppm $W --mode ray --hw i860"
  # meshes
  echo "mesh-demo	mesh scenes/demo.utah -o @.obj --tess 3"
  echo "mesh-demo-tol	mesh scenes/demo.utah -o @.obj --tol 0.02 --stats"
  echo "mesh-vase	mesh scenes/vase.utah -o @.obj"
  # volumes
  for m in composite mip minip average iso splat; do
    echo "ml-volume-$m	render scenes/marschner-lobb.utah -o @.ppm -W 64 -H 64 --volume $m"
  done
  echo "ml-volume-tricubic	render scenes/marschner-lobb.utah -o @.ppm -W 64 -H 64 --interp tricubic --sobel"
  echo "ml-volume-ref	render scenes/marschner-lobb.utah -o @.exr -W 32 -H 32 --path ref --exr-float"
  echo "ml-volume-info	info scenes/marschner-lobb.utah"
  echo "mesh-ml	mesh scenes/marschner-lobb.utah -o @.obj --iso 0.5"
  echo "mesh-quadric	mesh scenes/quadric.utah -o @.obj"
}

if [ "${1:-}" = "--list" ]; then cases; exit 0; fi
if [ $# -ne $((3 + one)) ]; then
  echo "usage: tools/regress.sh [--allow-missing] [--traversal-free] DIR CLI_A CLI_B | --list" >&2
  exit 2
fi
dir=$1; cli_a=$2; cli_b=$3
if [ $one -eq 0 ]; then
  rm -rf "$dir/a" "$dir/b" "$dir/cache-a" "$dir/cache-b"
  mkdir -p "$dir/a" "$dir/b" "$dir/cache-a" "$dir/cache-b"
fi

# One case with CLI $1 into folder $2 (its variables are rc_*, out, id and stats): the outputs, the exit status, stdout with the host
# timings and the output folder taken out, stderr with the folder taken out.
run_case() {
  rc_cli=$1 out=$2 id=$3
  shift 3
  rc_args=$(echo "$*" | sed "s|@|$out/$id|g")
  stats=""
  case "$1" in render) stats="--stats --quiet" ;; esac
  # each build with OpenCL program caches (utah's and PoCL's) of its own, empty at the start
  # shellcheck disable=SC2086
  XDG_CACHE_HOME="$out/../cache-$(basename "$out")" \
  POCL_CACHE_DIR="$out/../cache-$(basename "$out")/pocl" \
    "$rc_cli" $rc_args $stats >"$out/$id.stdout" 2>"$out/$id.stderr" </dev/null
  echo $? >"$out/$id.rc"
  # not compared: host timings (every *_ms field), the OpenCL cache's state, the kept trees' state
  # (built or reused), memory figures, and the corner
  # cache's hits (with several threads they depend on which worker drew which chunk)
  sed -e "s|$out/||g" \
      -e 's/"[a-z_]*_ms":[0-9.e+-]*,\{0,1\}//g' \
      -e 's/"cl_cache":"[a-z]*",//g' -e 's/"bytes_allocated":[0-9]*,//g' \
      -e 's/"\(bsp_tree\|bvh\)":"[a-z]*",//g' \
      -e 's/"memory_\(peak\|budget\)_mib":[0-9.e+-]*,//g' \
      -e 's/"corners_reused":[0-9]*,//g' \
      -e 's/ in [0-9.]* ms//g' -e 's/[0-9.]* ms (/ms (/g' \
      -e "$traversal_sed" \
      "$out/$id.stdout" >"$out/$id.out"
  sed -e "s|$out/||g" "$out/$id.stderr" >"$out/$id.err"
  rm -f "$out/$id.stdout" "$out/$id.stderr"
}

traversal_sed='s/^\(\)$//'
if [ $traversal_free -eq 1 ]; then
  traversal_sed='s/"\(accel_node_tests\|tests_[a-z]*\)":[0-9]*,\{0,1\}//g'
fi
tab=$(printf '\t')
if [ $one -eq 1 ]; then
  sed -n "$4p" "$dir/cases" | {
    IFS="$tab" read -r id args
    case "$args" in *"$SHARED"*) [ -d "$SHARED" ] || exit 0 ;; esac
    # shellcheck disable=SC2086
    run_case "$cli_a" "$dir/a" "$id" $args
    # shellcheck disable=SC2086
    run_case "$cli_b" "$dir/b" "$id" $args
  }
  exit 0
fi
# Every case rendered first, REGRESS_JOBS at a time (default: the number of CPUs), then
# compared in the list's order.
same=0; differ=0; skipped=0
cases >"$dir/cases"
flags=""
[ $allow_missing -eq 1 ] && flags="$flags --allow-missing"
[ $traversal_free -eq 1 ] && flags="$flags --traversal-free"
# shellcheck disable=SC2086
seq 1 "$(wc -l <"$dir/cases")" |
  xargs -P "${REGRESS_JOBS:-$(nproc 2>/dev/null || echo 1)}" -I{} \
    sh "$0" $flags --one "$dir" "$cli_a" "$cli_b" {}
while IFS="$tab" read -r id args; do
  case "$args" in *"$SHARED"*) [ -d "$SHARED" ] || { skipped=$((skipped + 1)); continue; } ;; esac
  ra=$(cat "$dir/a/$id.rc"); rb=$(cat "$dir/b/$id.rc")
  if [ "$ra" != "$rb" ] && [ $allow_missing -eq 1 ] && { [ "$ra" = 3 ] || [ "$rb" = 3 ]; }; then
    skipped=$((skipped + 1)); continue
  fi
  if [ "$ra" = 3 ] && [ "$rb" = 3 ] && [ $allow_missing -eq 1 ]; then
    skipped=$((skipped + 1)); continue
  fi
  # `utah info` reports a plan one build cannot run (exit 0, "not supported in this build")
  if [ $allow_missing -eq 1 ] &&
     grep -q '^not supported in this build' "$dir/a/$id.out" "$dir/b/$id.out"; then
    skipped=$((skipped + 1)); continue
  fi
  bad=""
  for fa in "$dir/a/$id".*; do
    f=$(basename "$fa")
    cmp -s "$fa" "$dir/b/$f" && continue
    # a PNG by its pixels: its deflate stream follows the writer's level and filters
    case "$f" in
      *.png) "$cli_b" diff "$fa" "$dir/b/$f" --max-rmse 0 >/dev/null 2>&1 && continue ;;
    esac
    bad="$bad ${f#"$id".}"
  done
  for fb in "$dir/b/$id".*; do
    [ -e "$dir/a/$(basename "$fb")" ] || bad="$bad ${fb##*.}(only b)"
  done
  if [ -n "$bad" ]; then
    differ=$((differ + 1))
    echo "DIFFER: $id:$bad ($args)"
  else
    same=$((same + 1))
  fi
done <"$dir/cases"
echo "regress: $same same, $differ differ, $skipped skipped"
[ $differ -eq 0 ]
