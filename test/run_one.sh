#!/bin/sh
# test/run_one.sh KIND TEST LOG: runs one test of `make check` for test/run.sh (which runs
# several at once), its output into LOG and its exit status into LOG.rc.  KIND: unit (a cmocka
# binary), tool (a source check script) or cli (a test/cli script).
set -u
kind=$1; t=$2; out=$3
case $kind in
  unit)
    "$t" >"$out" 2>&1
    rc=$?
    # LeakSanitizer's stop-the-world tracer sometimes dies ("Tracer caught signal 11") while
    # the OpenCL driver's worker threads are still up at exit: an infrastructure failure, not
    # a leak report and not a failed test.  Run such a binary once more, saying so.
    if [ $rc -ne 0 ] && grep -q 'LeakSanitizer has encountered a fatal error' "$out" &&
       ! grep -q 'detected memory leaks' "$out" && ! grep -q '^\[  FAILED  \]' "$out"; then
      echo "note: $(basename "$t"): LeakSanitizer's tracer failed at exit; running it again" \
        >"$out.note"
      "$t" >"$out" 2>&1
      rc=$?
    fi ;;
  *) sh "$t" >"$out" 2>&1; rc=$? ;;
esac
echo $rc >"$out.rc"
