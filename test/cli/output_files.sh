# Output files: any legal name works (251 and 255 bytes: the temporary's name is shortened to
# fit NAME_MAX), a replaced file keeps its permission bits and a new one gets 0666 less the
# umask, a file that is not writable is refused (exit 1, naming it and --force) unless
# --force, and SIGINT, SIGTERM or SIGHUP during a long write leave no temporary file and the
# old file intact, the process dying by the signal (exit status 128 + N).
. test/cli_lib.sh
S=scenes/cube.utah
perm() { ls -ln "$1" | cut -c1-10; }
no_temp() {
  if ls -a "$T" | grep -q '\.tmp-'; then
    echo "FAIL: $1: temporary file left:"; ls -a "$T"; fails=$((fails + 1))
  fi
}
# long names: 251 and 255 bytes (255 is NAME_MAX on Linux's file systems)
n251=$(printf '%0247d.ppm' 0); n255=$(printf '%0251d.ppm' 0)
[ ${#n251} -eq 251 ] && [ ${#n255} -eq 255 ] || { echo "FAIL: name lengths"; fails=$((fails + 1)); }
for n in "$n251" "$n255"; do
  expect_exit 0 "$UTAH" render $S -o "$T/$n" -W 8 -H 8
  head -c 2 "$T/$n" | grep -q P6 || { echo "FAIL: ${#n}-byte name: no P6 file"; fails=$((fails + 1)); }
  expect_exit 0 "$UTAH" render $S -o "$T/$n" -W 8 -H 8     # replacing it works too
  rm -f "$T/$n"
done
no_temp "long names"
# modes: new files 0666 & ~umask; a replaced file keeps its bits
(umask 027; "$UTAH" render $S -o "$T/new.ppm" -W 8 -H 8)
[ "$(perm "$T/new.ppm")" = "-rw-r-----" ] || { echo "FAIL: new file mode $(perm "$T/new.ppm")"; fails=$((fails + 1)); }
chmod 600 "$T/new.ppm"
expect_exit 0 "$UTAH" render $S -o "$T/new.ppm" -W 8 -H 8
[ "$(perm "$T/new.ppm")" = "-rw-------" ] || { echo "FAIL: 0600 became $(perm "$T/new.ppm")"; fails=$((fails + 1)); }
chmod 751 "$T/new.ppm"
expect_exit 0 "$UTAH" render $S -o "$T/new.ppm" -W 8 -H 8
[ "$(perm "$T/new.ppm")" = "-rwxr-x--x" ] || { echo "FAIL: 0751 became $(perm "$T/new.ppm")"; fails=$((fails + 1)); }
# read-only files (no write bit for anyone, so the rule holds for root too): refused, then
# replaced with --force, keeping the mode
echo keep > "$T/ro.ppm"; chmod 444 "$T/ro.ppm"
expect_exit 1 "$UTAH" render $S -o "$T/ro.ppm" -W 8 -H 8
expect_err "$T/ro.ppm: not replaced"; expect_err "--force replaces it"
[ "$(cat "$T/ro.ppm")" = keep ] || { echo "FAIL: read-only file replaced"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" render $S -o "$T/ro.ppm" -W 8 -H 8 --force
head -c 2 "$T/ro.ppm" | grep -q P6 || { echo "FAIL: --force did not replace"; fails=$((fails + 1)); }
[ "$(perm "$T/ro.ppm")" = "-r--r--r--" ] || { echo "FAIL: forced file mode $(perm "$T/ro.ppm")"; fails=$((fails + 1)); }
echo keep > "$T/ro.obj"; chmod 400 "$T/ro.obj"
expect_exit 1 "$UTAH" mesh scenes/vase.utah -o "$T/ro.obj"; expect_err "--force replaces it"
[ "$(cat "$T/ro.obj")" = keep ] || { echo "FAIL: read-only OBJ replaced"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" mesh scenes/vase.utah -o "$T/ro.obj" --force
grep -q '^f ' "$T/ro.obj" || { echo "FAIL: mesh --force did not replace"; fails=$((fails + 1)); }
no_temp "modes"
# signals during a long write (a 4000 x 4000 image: about a second of encoding).  A
# non-interactive shell starts background jobs with SIGINT ignored, which utah (rightly)
# keeps; perl restores the default action before exec.
if has_feature png; then big=big.png; else big=big.ppm; fi
interrupt() {   # SIGNAL NUMBER [launcher...]
  sig=$1; num=$2; shift 2
  echo old > "$T/$big"
  "$@" "$UTAH" render $S -o "$T/$big" -W 4000 -H 4000 --quiet 2>"$T/err" &
  pid=$!
  i=0
  while [ $i -lt 6000 ] && ! ls -a "$T" | grep -q '\.tmp-'; do sleep 0.005; i=$((i + 1)); done
  kill -"$sig" $pid
  wait $pid
  rc=$?
  [ $rc -eq $((128 + num)) ] || { echo "FAIL: SIG$sig: exit $rc, expected $((128 + num))"; cat "$T/err"; fails=$((fails + 1)); }
  [ "$(cat "$T/$big")" = old ] || { echo "FAIL: SIG$sig: old file replaced"; fails=$((fails + 1)); }
  no_temp "SIG$sig"
}
interrupt TERM 15
# SIGHUP too may come ignored (make check under nohup): through perl, its default action
if command -v perl >/dev/null 2>&1; then
  interrupt HUP 1 perl -e '$SIG{HUP} = "DEFAULT"; exec @ARGV or die "exec: $!"'
  interrupt INT 2 perl -e '$SIG{INT} = "DEFAULT"; exec @ARGV or die "exec: $!"'
else
  interrupt HUP 1
  echo "note: no perl to start a background job with SIGINT's default action: SIGINT not tested"
fi
finish
