#!/bin/sh
# test/cli/report.sh: tools/report.sh (make report) on a CSV as make bench writes it (RFC 4180:
# quoted names with commas and doubled quotes).  Every suite gets its section, table rows and a
# bar plot, the suites with error figures a speed-against-error plot too; every plot is a PNG
# file; a CSV that is not make bench's is refused and leaves nothing behind.  Skipped without
# gnuplot (apt-get install gnuplot-nox).
. test/cli_lib.sh
command -v gnuplot >/dev/null 2>&1 || { echo "gnuplot not found (apt-get install gnuplot-nox)"; exit 77; }
cat >"$T/b.csv" <<'CSV'
suite,row,median_ms,min_ms,max_ms,reps,throughput,unit,error,error_unit
"raster: teapot, 1024^2","fixed gouraud, C 1T",94.5,90.5,97.9,5,1.06,Mtri/s,0.5,/255
"raster: teapot, 1024^2","ref ""exact""",350,340.3,365.7,5,0.28,Mtri/s,0,/255
io,png write 1024^2,12.3,11,14.2,5,80.1,MB/s,-1,
io,ppm write 1024^2,0.8,0.7,1.2,5,900.1,MB/s,-1,
ray,spd balls,1500,1400,1600,5,0.1,Mray/s,0.002,rmse
CSV
R=$T/rep/r.md
expect_exit 0 sh tools/report.sh "$T/b.csv" "$R"
for s in "## raster: teapot, 1024^2" "## io" "## ray" "| fixed gouraud, C 1T | 94.5 |" \
         "| ref 'exact' | 350 |" "| png write 1024^2 | 12.3 | 11 | 14.2 | - |"; do
  grep -qF -- "$s" "$R" || { echo "FAIL: $R lacks '$s'"; fails=$((fails + 1)); }
done
# bars for 3 suites, speed against error for 2
n=$(grep -c '^!\[' "$R")
[ "$n" -eq 5 ] || { echo "FAIL: $n plots in the page, expected 5"; fails=$((fails + 1)); }
for i in 1 2 3 4 5; do
  sig=$(head -c 8 "$T/rep/r-$i.png" | od -An -tx1 | tr -d ' \n')
  [ "$sig" = "89504e470d0a1a0a" ] || { echo "FAIL: r-$i.png is not a PNG"; fails=$((fails + 1)); }
  grep -qF "(r-$i.png)" "$R" || { echo "FAIL: the page does not show r-$i.png"; fails=$((fails + 1)); }
done
printf 'a,b\n1,2\n' >"$T/bad.csv"
expect_exit 1 sh tools/report.sh "$T/bad.csv" "$T/rep2/r.md"
expect_err "expected the header of make bench's CSV"
expect_no_file "$T/rep2/r.md"
ls -a "$T/rep" | grep -q '^\.report' && { echo "FAIL: a temporary left"; fails=$((fails + 1)); }
finish
