#!/bin/sh
# tools/sizes.sh: the size rule of the sources: no file under src/, kernels/, include/, tools/,
# test/, bench/ or examples/ over 800 lines, no line over 100 columns, and no C function (a
# body from a "{" in column 0 to its "}") over 120 lines unless the comment above it says
# why, with "(long: REASON)".  Prints each breach and exits 1 if there is one; run by make
# check (test/run.sh).
set -u
cd "$(dirname "$0")/.." || exit 2
status=0
files=$(find src kernels include tools test bench examples -type f \
          \( -name '*.c' -o -name '*.h' -o -name '*.cl' \) | sort)
for f in $files; do
  n=$(wc -l <"$f")
  if [ "$n" -gt 800 ]; then
    echo "sizes: $f: $n lines (at most 800)"
    status=1
  fi
done
long=$(awk 'length > 100 { printf "sizes: %s:%d: %d columns (at most 100)\n", FILENAME, FNR, \
                               length }' $files)
if [ -n "$long" ]; then
  echo "$long"
  status=1
fi
# functions: awk remembers the last comment block before a body
out=$(awk '
  FNR == 1 { comment = ""; inbody = 0 }
  /^\/\*/ { comment = "" ; incomment = 1 }
  incomment { comment = comment $0 "\n"; if ($0 ~ /\*\//) incomment = 0; next }
  /^{/ && !inbody { inbody = 1; start = FNR; head = prev; why = comment; next }
  /^}/ && inbody {
      inbody = 0
      len = FNR - start - 1
      if (len > 120 && why !~ /\(long: /)
          printf "sizes: %s:%d: %s: %d lines (at most 120, or a \"(long: ...)\" comment)\n", \
                 FILENAME, start, head, len
      comment = ""
      next
  }
  !inbody && $0 !~ /^[ \t]*$/ { if ($0 !~ /\)$/ && $0 !~ /,$/ && $0 !~ /^[a-z].*\($/) comment = "" }
  { prev = $0 }
' $(echo "$files" | grep -E '\.(c|h|cl)$'))
if [ -n "$out" ]; then
  echo "$out"
  status=1
fi
exit $status
