# Determinism: every sample scene in every mode (and the fixed, reference, painter and BSP
# paths) renders the same bytes, and exits the same way, at 1, 2 and 7 threads.
. test/cli_lib.sh
n=0
for s in scenes/*.utah scenes/*.nff scenes/*.tri scenes/*.obj scenes/*.bpt; do
  for m in wire hidden flat gouraud phong ray "flat --path fixed" "phong --path ref" \
           "flat --visibility painter" "flat --visibility bsp" "gouraud --ss 2" \
           "volume" "volume --volume iso --interp tricubic"; do
    # painter and BSP order tens of thousands of overlapping tessellated faces in seconds
    # to minutes here (rings, quadrics): their determinism is checked on the other scenes
    case "$s:$m" in
      *rings-s1.nff:*visibility*|*quadric.utah:*visibility*) continue ;;
    esac
    base=$T/$(basename "$s" | tr . _)_$(echo "$m" | tr ' -' '__')
    ref_rc=
    for t in 1 2 7; do
      # shellcheck disable=SC2086
      "$UTAH" render "$s" -o "$base.$t.ppm" -W 48 -H 40 --mode $m --threads $t --quiet \
        2>"$base.$t.err"
      rc=$?
      if [ -z "$ref_rc" ]; then ref_rc=$rc; continue; fi
      if [ "$rc" -ne "$ref_rc" ]; then
        echo "FAIL: $s --mode $m: exit $ref_rc at 1 thread, $rc at $t"; fails=$((fails + 1))
      elif [ "$rc" -eq 0 ] && ! cmp -s "$base.1.ppm" "$base.$t.ppm"; then
        echo "FAIL: $s --mode $m: 1 and $t threads give different bytes"; fails=$((fails + 1))
      elif [ "$rc" -ne 0 ] && ! cmp -s "$base.1.err" "$base.$t.err"; then
        echo "FAIL: $s --mode $m: 1 and $t threads give different messages"
        fails=$((fails + 1))
      fi
      n=$((n + 1))
    done
  done
done
[ "$n" -ge 300 ] || { echo "FAIL: only $n comparisons"; fails=$((fails + 1)); }
finish
