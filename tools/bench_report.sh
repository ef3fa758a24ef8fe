#!/bin/sh
# tools/bench_report.sh: `make bench-report`: every bench program's tables (what `make bench`
# prints) into the dated report REPORT (docs/bench/YYYY-MM-DD.md), headed by the machine, the
# compiler, the commit and the features that produced them, then docs/bench/README.md, the
# index of the reports (newest first), rewritten.  The report is written to a temporary file
# and renamed when every program has finished: a failed run leaves the old report.
#
# usage: tools/bench_report.sh REPORT CLI BENCH_PROGRAM... (BENCH_ARGS from the environment)
#        tools/bench_report.sh --index DIR   (only rewrite DIR/README.md: after make report)
set -eu
index() {   # DIR/README.md: the dated reports and plot pages, newest first
  {
    echo "# Benchmark reports"
    echo
    echo "Each report holds the tables of one \`make bench-report\` run, with the machine it ran"
    echo "on; the plot pages (\`make report\`) draw one run's tables; newest first."
    echo
    for r in $(ls "$1" | grep -E '^[0-9]{4}-[0-9]{2}-[0-9]{2}(-plots)?\.md$' | sort -r); do
      case $r in
        *-plots.md) echo "- [${r%.md}]($r): plots; $(sed -n 's/^- machine: //p' "$1/$r" | head -1)" ;;
        *) echo "- [${r%.md}]($r): $(sed -n 's/^- machine: //p' "$1/$r" | head -1)" ;;
      esac
    done
  } >"$1/README.md.tmp"
  mv "$1/README.md.tmp" "$1/README.md"
}
if [ "$1" = "--index" ]; then
  index "$2"
  exit 0
fi
report=$1; cli=$2; shift 2
dir=$(dirname "$report")
mkdir -p "$dir"
tmp="$report.tmp.$$"
trap 'rm -f "$tmp"' EXIT
cpu=$(sed -n 's/^model name[ \t]*: //p' /proc/cpuinfo 2>/dev/null | head -1)
flags=$(sed -n 's/^flags[ \t]*: //p' /proc/cpuinfo 2>/dev/null | head -1)
simd=""
for f in sse2 avx2 avx512f; do
  case " $flags " in *" $f "*) simd="$simd $f" ;; esac
done
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
if [ -n "$(git status --porcelain --untracked-files=no 2>/dev/null)" ]; then
  commit="$commit (with uncommitted changes)"
fi
{
  echo "# Benchmark report, $(date +%Y-%m-%d)"
  echo
  echo "Produced by \`make bench-report\` (tools/bench_report.sh): the tables of every"
  echo "bench program, medians over repeated runs, with their errors against the references."
  echo
  echo "- machine: ${cpu:-unknown CPU}, $(nproc 2>/dev/null || echo '?') cores,${simd:- no SIMD flags read}"
  echo "- compiler: $(${CC:-cc} --version 2>/dev/null | head -1)"
  echo "- commit: $commit"
  echo "- build: $("$cli" --version)"
  echo "- arguments: ${BENCH_ARGS:-none}"
  for b in "$@"; do
    echo
    echo "## $(basename "$b")"
    echo
    echo '```'
    # shellcheck disable=SC2086
    "$b" ${BENCH_ARGS:-} 2>&1 | grep -v ' warnings\{0,1\} generated\.$'
    echo '```'
  done
} >"$tmp"
mv "$tmp" "$report"
trap - EXIT
index "$dir"
echo "bench-report: wrote $report"
