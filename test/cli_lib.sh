# test/cli_lib.sh: helpers for the CLI tests (sourced).  $UTAH is the binary under test.
set -u
T=$(mktemp -d "${UT_TEST_TMP:-/tmp}/cli.XXXXXX")
fails=0
# expect_exit CODE CMD... : run CMD, check its exit status; stderr goes to $T/err
expect_exit() {
  want=$1; shift
  "$@" >"$T/out" 2>"$T/err"
  got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL: '$*' exited $got, expected $want"; cat "$T/err"; fails=$((fails + 1))
  fi
}
# expect_err TEXT : the last command's stderr contains TEXT
expect_err() {
  if ! grep -qF -- "$1" "$T/err"; then
    echo "FAIL: stderr lacks '$1':"; cat "$T/err"; fails=$((fails + 1))
  fi
}
expect_out() {
  if ! grep -qF -- "$1" "$T/out"; then
    echo "FAIL: stdout lacks '$1':"; cat "$T/out"; fails=$((fails + 1))
  fi
}
expect_no_file() {
  if [ -e "$1" ]; then echo "FAIL: $1 exists"; fails=$((fails + 1)); fi
  # no temporary left beside it either
  d=$(dirname "$1"); b=$(basename "$1")
  if ls -a "$d" 2>/dev/null | grep -q "^\.$b\.tmp"; then echo "FAIL: temp file left in $d"; fails=$((fails + 1)); fi
}
has_feature() { "$UTAH" --version | grep -q " $1"; }
finish() { rm -rf "$T"; [ "$fails" -eq 0 ]; exit $?; }
