# -o OUT.svg: the line modes as vectors.  The cube from its camera shows 3 faces: hidden
# mode keeps their 9 outline edges and 3 diagonals (12 lines), wire all 18 edges; the text
# is the same on every run; a filled mode or --lines zbuffer is a usage error (exit 2)
# naming the modes that write SVG, and leaves an existing file alone.
. test/cli_lib.sh
count() { grep -c '<line ' "$1"; }
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/h.svg" --mode hidden
head -n 1 "$T/h.svg" | grep -q '^<?xml' || { echo "FAIL: not XML"; fails=$((fails + 1)); }
tail -n 1 "$T/h.svg" | grep -q '^</svg>$' || { echo "FAIL: no </svg>"; fails=$((fails + 1)); }
[ "$(count "$T/h.svg")" -eq 12 ] || { echo "FAIL: hidden cube: $(count "$T/h.svg") lines, expected 12"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/w.svg" --mode wire
[ "$(count "$T/w.svg")" -eq 18 ] || { echo "FAIL: wire cube: $(count "$T/w.svg") lines, expected 18"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/h2.svg" --mode hidden --threads 1
cmp -s "$T/h.svg" "$T/h2.svg" || { echo "FAIL: SVG text differs between runs"; fails=$((fails + 1)); }
# a still scene's frames: each written, each the same text
expect_exit 0 "$UTAH" render scenes/cube.utah --frames 0-1 -o "$T/s%d.svg" --mode hidden
cmp -s "$T/s0.svg" "$T/h.svg" && cmp -s "$T/s1.svg" "$T/h.svg" || { echo "FAIL: SVG frames"; fails=$((fails + 1)); }
# depth cue: the same lines, dimmer with distance, never below a quarter of the colour
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/c.svg" --mode hidden --depth-cue
[ "$(count "$T/c.svg")" -eq 12 ] || { echo "FAIL: cued cube lines"; fails=$((fails + 1)); }
a=$(sed -n 's/.*stroke="rgb(\([0-9,]*\))".*/\1/p' "$T/h.svg" | sort -u | wc -l)
b=$(sed -n 's/.*stroke="rgb(\([0-9,]*\))".*/\1/p' "$T/c.svg" | sort -u | wc -l)
[ "$b" -gt "$a" ] || { echo "FAIL: --depth-cue gives $b stroke colours, plain $a"; fails=$((fails + 1)); }
# refusals: nothing written, an existing file untouched
echo keep >"$T/f.svg"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$T/f.svg" --mode flat
expect_err "SVG output is for --mode wire and --mode hidden"
[ "$(cat "$T/f.svg")" = keep ] || { echo "FAIL: refused SVG clobbered the file"; fails=$((fails + 1)); }
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$T/z.svg" --mode hidden --lines zbuffer
expect_err "with --lines appel"; expect_no_file "$T/z.svg"
expect_exit 2 "$UTAH" render scenes/cube.utah -o "$T/z.ppm" --mode hidden --lines painter
expect_err "expected one of: appel zbuffer"
finish
