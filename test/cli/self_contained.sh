# The tests need nothing outside the checkout but the bunny: the unit tests that read shared
# data run with UT_SHARED pointing at an empty folder and skip nothing, and the bunny test
# skips with a reason.
. test/cli_lib.sh
bin=$(dirname "$UTAH")/test/unit
[ -d "$bin" ] || { echo "no unit tests built beside $UTAH (cmocka missing)"; exit 77; }
mkdir "$T/empty"
for t in test_io_readers test_ray test_earclip; do
  UT_SHARED="$T/empty" "$bin/$t" > "$T/out" 2>&1 || { echo "FAIL: $t without ../shared"; cat "$T/out"; fails=$((fails + 1)); }
  if grep -q "SKIP" "$T/out"; then
    echo "FAIL: $t skipped without ../shared:"; grep SKIP "$T/out"; fails=$((fails + 1))
  fi
done
UT_SHARED="$T/empty" "$bin/test_mesh_formats" > "$T/out" 2>&1 || { echo "FAIL: test_mesh_formats"; cat "$T/out"; fails=$((fails + 1)); }
grep -q "SKIP: .*bun_zipper.ply not found" "$T/out" || { echo "FAIL: the bunny test does not say why it skips"; cat "$T/out"; fails=$((fails + 1)); }
finish
