#!/bin/sh
# test/run.sh: the runner behind `make check`.  Runs every unit/hard-case binary given as
# arguments (cmocka; each test case counts), the source checks (tools/layers.sh,
# tools/sizes.sh; each counts), then the CLI tests test/cli/*.sh (each counts; exit 77 =
# skipped with the reason on its last line), then the static-link example.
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
# run and never touch the user's ~/.cache.
export XDG_CACHE_HOME="$UT_TEST_TMP/cache"
export POCL_CACHE_DIR="$UT_TEST_TMP/cache/pocl"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
# LeakSanitizer: the OpenCL driver (PoCL and the LLVM it compiles kernels with) keeps
# allocations to process exit; utah's own allocations are still checked (test/lsan.supp).
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$(pwd)/test/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

if [ "${HAVE_CMOCKA:-}" != "yes" ]; then
  echo "SKIP: unit tests: cmocka not found (neither by pkg-config nor as cmocka.h and -lcmocka; apt-get install libcmocka-dev)"
  skip=$((skip + 1))
fi

for t in "$@"; do
  name=$(basename "$t")
  out="$log_dir/$name.log"
  "$t" >"$out" 2>&1
  rc=$?
  # LeakSanitizer's stop-the-world tracer sometimes dies ("Tracer caught signal 11") while
  # the OpenCL driver's worker threads are still up at exit: an infrastructure failure, not
  # a leak report and not a failed test.  Run such a binary once more, saying so.
  if [ $rc -ne 0 ] && grep -q 'LeakSanitizer has encountered a fatal error' "$out" &&
     ! grep -q 'detected memory leaks' "$out" && ! grep -q '^\[  FAILED  \]' "$out"; then
    echo "note: $name: LeakSanitizer's tracer failed at exit; running it again"
    "$t" >"$out" 2>&1
    rc=$?
  fi
  p=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$out" | tail -1)
  f=$(sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' "$out" | tail -1)
  s=$(sed -n 's/^\[  SKIPPED \] \([0-9]*\) test.*/\1/p' "$out" | tail -1)
  p=${p:-0}; f=${f:-0}; s=${s:-0}
  if [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi   # crashed or sanitizer abort
  pass=$((pass + p)); fail=$((fail + f)); skip=$((skip + s))
  if [ "$f" -ne 0 ]; then
    failed="$failed $name"
    echo "FAIL: $name ($f failed; log $out)"
    grep -E '^\[  (ERROR|FAILED)|^(ERROR|==[0-9]+==|.*runtime error)' "$out" | head -20
  else
    echo "ok:   $name ($p passed${s:+, $s skipped})"
  fi
  grep '^SKIP:' "$out" | sed "s/^/      $name: /"
done

# source checks: the include layers and the size rule
for t in tools/layers.sh tools/sizes.sh; do
  name=$(basename "$t" .sh)
  out="$log_dir/tools-$name.log"
  if sh "$t" >"$out" 2>&1; then pass=$((pass + 1)); echo "ok:   tools/$name"
  else fail=$((fail + 1)); failed="$failed tools/$name"; echo "FAIL: tools/$name (log $out)"; tail -15 "$out"
  fi
done

for t in test/cli/*.sh; do
  [ -f "$t" ] || continue
  name=$(basename "$t" .sh)
  out="$log_dir/cli-$name.log"
  sh "$t" >"$out" 2>&1
  rc=$?
  if [ $rc -eq 0 ]; then pass=$((pass + 1)); echo "ok:   cli/$name"
  elif [ $rc -eq 77 ]; then skip=$((skip + 1)); echo "SKIP: cli/$name: $(tail -1 "$out")"
  else fail=$((fail + 1)); failed="$failed cli/$name"; echo "FAIL: cli/$name (log $out)"; tail -15 "$out"
  fi
done

echo "check: $pass passed, $fail failed, $skip skipped"
[ $fail -eq 0 ]
