#!/bin/sh
# test/run.sh: the runner behind `make check`.  Runs every unit/hard-case binary given as
# arguments (cmocka; each test case counts), the source checks (tools/layers.sh,
# tools/sizes.sh; each counts) and the CLI tests test/cli/*.sh (each counts; exit 77 =
# skipped with the reason on its last line; the static-link example among them), several at
# once through test/run_one.sh, and prints their results in that order.
# Ends with one summary line: "check: N passed, N failed, N skipped".
# Environment (from the Makefile): BUILD, STAGE, CC, SANFLAGS, HAVE_CMOCKA, FEATURES, PKG_CONFIG.
set -u
pass=0; fail=0; skip=0
failed=""
log_dir="$BUILD/test-logs"
mkdir -p "$log_dir"
UT_TEST_TMP=$(mktemp -d "${TMPDIR:-/tmp}/utah-check.XXXXXX")
export UT_TEST_TMP
trap 'rm -rf "$UT_TEST_TMP"' EXIT
export UTAH="$BUILD/utah"
export UT_SHARED="${UT_SHARED:-../shared}"
# OpenCL program caches (utah's binary cache and PoCL's kernel cache) start empty for every
# run and never touch the user's ~/.cache.  UT_CHECK_POCL_CACHE=DIR keeps PoCL's compiled
# kernels in DIR across runs instead (CI's several builds compile the same kernels; utah's
# own cache, whose misses and hits the tests check, still starts empty).
export XDG_CACHE_HOME="$UT_TEST_TMP/cache"
export POCL_CACHE_DIR="${UT_CHECK_POCL_CACHE:-$UT_TEST_TMP/cache/pocl}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
# LeakSanitizer: the OpenCL driver (PoCL and the LLVM it compiles kernels with) keeps
# allocations to process exit; utah's own allocations are still checked (test/lsan.supp).
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$(pwd)/test/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

if [ "${HAVE_CMOCKA:-}" != "yes" ]; then
  echo "SKIP: unit tests: cmocka not found (neither by pkg-config nor as cmocka.h and -lcmocka; apt-get install libcmocka-dev)"
  skip=$((skip + 1))
fi

# Every test first, CHECK_JOBS at a time (default: the number of CPUs; the tests are
# independent: each has its own temporary directory), then the results in a fixed order.
jobs=${CHECK_JOBS:-$(nproc 2>/dev/null || echo 1)}
list="$log_dir/tests.list"
: >"$list"
for t in "$@"; do echo "unit $t $log_dir/$(basename "$t").log" >>"$list"; done
for t in tools/layers.sh tools/sizes.sh; do
  echo "tool $t $log_dir/tools-$(basename "$t" .sh).log" >>"$list"
done
for t in test/cli/*.sh; do
  [ -f "$t" ] && echo "cli $t $log_dir/cli-$(basename "$t" .sh).log" >>"$list"
done
while read -r kind t out; do rm -f "$out" "$out.rc" "$out.note"; done <"$list"
xargs -P "$jobs" -L 1 sh test/run_one.sh <"$list"

while read -r kind t out; do
  rc=$(cat "$out.rc" 2>/dev/null || echo 99)
  [ -f "$out.note" ] && cat "$out.note"
  case $kind in
  unit)
    name=$(basename "$t")
    p=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$out" | tail -1)
    f=$(sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' "$out" | tail -1)
    s=$(sed -n 's/^\[  SKIPPED \] \([0-9]*\) test.*/\1/p' "$out" | tail -1)
    p=${p:-0}; f=${f:-0}; s=${s:-0}
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi   # crashed or sanitizer abort
    pass=$((pass + p)); fail=$((fail + f)); skip=$((skip + s))
    if [ "$f" -ne 0 ]; then
      failed="$failed $name"
      echo "FAIL: $name ($f failed; log $out)"
      grep -E '^\[  (ERROR|FAILED)|^(ERROR|==[0-9]+==|.*runtime error)' "$out" | head -20
    else
      echo "ok:   $name ($p passed${s:+, $s skipped})"
    fi
    grep '^SKIP:' "$out" | sed "s/^/      $name: /" ;;
  tool)
    name=tools/$(basename "$t" .sh)
    if [ "$rc" -eq 0 ]; then pass=$((pass + 1)); echo "ok:   $name"
    else fail=$((fail + 1)); failed="$failed $name"; echo "FAIL: $name (log $out)"; tail -15 "$out"
    fi ;;
  cli)
    name=cli/$(basename "$t" .sh)
    if [ "$rc" -eq 0 ]; then pass=$((pass + 1)); echo "ok:   $name"
    elif [ "$rc" -eq 77 ]; then skip=$((skip + 1)); echo "SKIP: $name: $(tail -1 "$out")"
    else fail=$((fail + 1)); failed="$failed $name"; echo "FAIL: $name (log $out)"; tail -15 "$out"
    fi ;;
  esac
done <"$list"

echo "check: $pass passed, $fail failed, $skip skipped"
[ $fail -eq 0 ]
