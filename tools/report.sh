#!/bin/sh
# tools/report.sh: `make report`: the CSV of `make bench BENCH_ARGS="--csv F"` as a dated
# Markdown page with plots drawn by gnuplot: per suite, the median time of every row (bars,
# log scale, min..max whiskers) and, where the rows carry an error figure, speed against
# error (one point per row, labelled).  The page and its plots go to a temporary name and
# are renamed when all are drawn.
#
# usage: tools/report.sh CSV REPORT.md   (plots in REPORT's folder, named REPORT-N.png)
# Exit 3 naming the package without gnuplot; exit 1 on a CSV it cannot read.
set -eu
csv=$1; report=$2
command -v gnuplot >/dev/null 2>&1 ||
  { echo "report: gnuplot not found (apt-get install gnuplot-nox)" >&2; exit 3; }
[ -r "$csv" ] || { echo "report: $csv: cannot read" >&2; exit 1; }
head -1 "$csv" | grep -q '^suite,row,median_ms,min_ms,max_ms,reps,throughput,unit,error,' ||
  { echo "report: $csv: expected the header of make bench's CSV" >&2; exit 1; }
dir=$(dirname "$report"); base=$(basename "$report" .md)
mkdir -p "$dir"
work=$(mktemp -d "$dir/.report.XXXXXX")      # beside the report: renamed into place
trap 'rm -rf "$work"' EXIT
# One TSV per suite (suite N: rows "row median min max error error_unit"), fields unquoted
# (RFC 4180: "..." with "" for a quote), and the list of suites.
awk -v out="$work" '
function field(   f, c) {            # the next field of the line held in s
  f = ""
  if (substr(s, 1, 1) == "\"") {
    s = substr(s, 2)
    while (length(s)) {
      c = substr(s, 1, 1); s = substr(s, 2)
      if (c == "\"") { if (substr(s, 1, 1) == "\"") { f = f "\""; s = substr(s, 2) } else break }
      else f = f c
    }
    if (substr(s, 1, 1) == ",") s = substr(s, 2)
    return f
  }
  c = index(s, ",")
  if (c == 0) { f = s; s = ""; return f }
  f = substr(s, 1, c - 1); s = substr(s, c + 1)
  return f
}
NR > 1 {
  s = $0
  for (i = 1; i <= 10; i++) v[i] = field()
  if (!(v[1] in id)) { id[v[1]] = ++n; print v[1] > (out "/suites") }
  gsub(/\t/, " ", v[2])
  gsub(/"/, "\047", v[2])            # gnuplot reads a quote as the start of a string
  printf "%s\t%s\t%s\t%s\t%s\t%s\n", v[2], v[3], v[4], v[5], v[9], v[10] > (out "/" id[v[1]] ".tsv")
}' "$csv"
[ -s "$work/suites" ] || { echo "report: $csv: no rows" >&2; exit 1; }
plots=0
{
  echo "# Benchmark plots, $(date +%Y-%m-%d)"
  echo
  echo "Drawn by \`make report\` (tools/report.sh, gnuplot) from \`$(basename "$csv")\`, the CSV of"
  echo "\`make bench\`: per suite, each row's median time (the whiskers: min and max over the"
  echo "repetitions) and, where rows carry an error figure, speed against error."
  echo
  echo "- machine: $(sed -n 's/^model name[ \t]*: //p' /proc/cpuinfo 2>/dev/null | head -1 |
                 sed 's/^$/unknown CPU/'), $(nproc 2>/dev/null || echo '?') cores"
  echo "- commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
} >"$work/page.md"
n=0
while IFS= read -r suite; do
  n=$((n + 1))
  t=$work/$n.tsv
  rows=$(wc -l <"$t")
  h=$((120 + 22 * rows))
  floor=$(awk -F '\t' 'NR == 1 || $3 < m { m = $3 } END { print (m > 0 ? m : 1e-3) / 2 }' "$t")
  title=$(printf '%s' "$suite" | sed 's/["\\]/ /g')
  plots=$((plots + 1))
  png=$base-$plots.png
  gnuplot <<EOF
set terminal pngcairo size 900,$h font ",9"
set output "$work/$png"
set termoption noenhanced
set datafile separator "\t"
set title "$title"
set logscale x
set xlabel "median ms (log scale)"
set yrange [-1:$rows] reverse
set ytics scale 0
set grid xtics
set style fill solid 0.6
unset key
plot "$t" using ($floor):0:($floor):2:(\$0-0.35):(\$0+0.35):ytic(1) with boxxyerror \
       lc rgb "#4a78b5", \
     "" using 2:0:3:4 with xerrorbars lc rgb "black" pt 0
EOF
  {
    echo
    echo "## $suite"
    echo
    echo "![median time per row]($png)"
  } >>"$work/page.md"
  if awk -F '\t' '$5 >= 0 && $6 != "" { found = 1 } END { exit !found }' "$t"; then
    plots=$((plots + 1))
    png=$base-$plots.png
    unit=$(awk -F '\t' '$5 >= 0 && $6 != "" { print $6; exit }' "$t" | sed 's/["\\]/ /g')
    awk -F '\t' '$5 >= 0 && $6 != ""' "$t" >"$t.err"
    gnuplot <<EOF
set terminal pngcairo size 900,520 font ",9"
set output "$work/$png"
set termoption noenhanced
set datafile separator "\t"
set title "$title: speed against error"
set logscale x
set xlabel "median ms (log scale)"
set ylabel "error ($unit)"
set offsets graph 0, graph 0.3, graph 0.08, graph 0.05    # room for the labels
set grid
unset key
plot "$t.err" using 2:5 with points pt 7 ps 1.2 lc rgb "#b5524a", \
     "" using 2:5:1 with labels offset 0.8,0.6 left font ",8"
EOF
    {
      echo
      echo "![speed against error]($png)"
    } >>"$work/page.md"
  fi
  {
    echo
    echo "| row | median ms | min ms | max ms | error |"
    echo "| --- | ---: | ---: | ---: | ---: |"
    awk -F '\t' '{ gsub(/\|/, "/", $1); e = $5 < 0 ? "-" : $5 " " $6
                  printf "| %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, e }' "$t"
  } >>"$work/page.md"
done <"$work/suites"
i=1
while [ $i -le $plots ]; do
  mv "$work/$base-$i.png" "$dir/$base-$i.png"
  i=$((i + 1))
done
mv "$work/page.md" "$report"
echo "report: wrote $report ($plots plots)"
