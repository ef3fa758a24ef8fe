#!/bin/sh
# tools/layers.sh: the library's folders form layers, and an #include may only reach down:
#   core  <  scene geom  <  io shade  <  raster ray hw cl volume radiosity  <  render
# (kernels/ counts as cl).  Reads every #include "..." of src/*/* and kernels/*, and fails
# when a file includes a header of a higher layer, or when the folders of one layer include
# each other in a cycle.  The public headers (include/utah*) are open to every layer.
# Run by `make check`; prints the folder graph with -v.
set -u
cd "$(dirname "$0")/.." || exit 2
verbose=0
[ "${1:-}" = "-v" ] && verbose=1

rank() {
  case "$1" in
    core) echo 0 ;;
    scene|geom) echo 1 ;;
    io|shade) echo 2 ;;
    raster|ray|hw|cl|kernels|volume|radiosity) echo 3 ;;
    render) echo 4 ;;
    *) echo 9 ;;
  esac
}

edges=$(mktemp "${TMPDIR:-/tmp}/utah-layers.XXXXXX")
trap 'rm -f "$edges"' EXIT
for f in src/*/*.c src/*/*.h kernels/*.cl kernels/*.h; do
  [ -f "$f" ] || continue
  from=$(basename "$(dirname "$f")")
  sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f" |
  while read -r inc; do
    case "$inc" in
      utah.h|utah/*) continue ;;
      ../src/*/*) to=$(echo "$inc" | cut -d/ -f3) ;;
      ../*/*) to=$(echo "$inc" | cut -d/ -f2) ;;
      */*) to=$(echo "$inc" | cut -d/ -f1) ;;
      *) to=$from ;;
    esac
    [ "$to" = "$from" ] || echo "$from $to $f $inc"
  done
done >"$edges"

bad=0
while read -r from to file inc; do
  rf=$(rank "$from"); rt=$(rank "$to")
  if [ "$rf" = 9 ] || [ "$rt" = 9 ]; then
    echo "layers: $file includes \"$inc\": folder '$([ "$rf" = 9 ] && echo "$from" || echo "$to")' has no layer (tools/layers.sh)"
    bad=1
  elif [ "$rt" -gt "$rf" ]; then
    echo "layers: $file includes \"$inc\": $from (layer $rf) may not include $to (layer $rt)"
    bad=1
  fi
done <"$edges"

# cycles among folders (of one layer; the check above rules out the rest)
if ! awk '{ print $1, $2 }' "$edges" | sort -u | tsort >/dev/null 2>"$edges.tsort"; then
  echo "layers: the folders include each other in a cycle:"
  sed 's/^/  /' "$edges.tsort"
  bad=1
fi
rm -f "$edges.tsort"

if [ $verbose -eq 1 ]; then
  awk '{ print $1 " -> " $2 }' "$edges" | sort | uniq -c
fi
[ $bad -eq 0 ] && echo "layers: ok ($(awk '{ print $1, $2 }' "$edges" | sort -u | wc -l) folder edges)"
exit $bad
