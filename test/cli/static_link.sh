# The link checks: examples/render_min.c, using only utah.h, built against the installed
# libutah.a through `pkg-config --static --libs utah` (installed by `make check` into $STAGE);
# without pkg-config, through the flags utah.pc writes out (Cflags, Libs, Libs.private), as a
# Makefile without pkg-config would use them.  Then the shared library: its soname, its
# exports (the public ut_ API only), and the example linked against it and run.
. test/cli_lib.sh
PC="${PKG_CONFIG:-pkg-config}"
pc="$STAGE/lib/pkgconfig/utah.pc"
if $PC --version >/dev/null 2>&1; then
  flags=$(PKG_CONFIG_PATH="$STAGE/lib/pkgconfig" $PC --static --cflags --libs utah) || {
    echo "FAIL: pkg-config cannot read $pc"; exit 1; }
else
  [ -f "$pc" ] || { echo "FAIL: no $pc"; exit 1; }
  if grep -q '^Requires.private: *[^ ]' "$pc"; then
    echo "FAIL: $pc requires other packages, which only pkg-config can resolve"; exit 1
  fi
  prefix=$(sed -n 's/^prefix=//p' "$pc")
  flags=$(sed -n 's/^\(Cflags\|Libs\|Libs.private\): *//p' "$pc" | \
          sed -e "s|\${includedir}|$prefix/include|g" -e "s|\${libdir}|$prefix/lib|g" | tr '\n' ' ')
fi
echo "flags: $flags"
case "$flags" in *"$STAGE/lib"*) ;; *) echo "FAIL: flags do not point at the stage"; exit 1;; esac
# the shared library's soname and links, checked before -lutah is pinned to the archive
so="$STAGE/lib/libutah.so"
[ -L "$so" ] && [ -L "$so.0" ] && [ -f "$(readlink -f "$so")" ] ||
  { echo "FAIL: no libutah.so -> libutah.so.0 -> libutah.so.VERSION in $STAGE/lib"; fails=$((fails + 1)); }
if command -v objdump >/dev/null 2>&1; then
  objdump -p "$so" | grep -q 'SONAME *libutah\.so\.0$' ||
    { echo "FAIL: libutah.so has no soname libutah.so.0"; fails=$((fails + 1)); }
fi
if command -v nm >/dev/null 2>&1; then     # only the public API is exported
  nm -D --defined-only "$so" | awk '{ print $3 }' | grep -q '^ut__' &&
    { echo "FAIL: libutah.so exports internal ut__ symbols"; fails=$((fails + 1)); }
  nm -D --defined-only "$so" | awk '{ print $3 }' | grep -Eq '^ut_render(@|$)' ||
    { echo "FAIL: libutah.so does not export ut_render"; fails=$((fails + 1)); }
fi
${CC:-cc} -std=c99 -Wall -Wextra -pedantic -Werror ${SANFLAGS:-} examples/render_min.c $flags \
  -Wl,-rpath,"$STAGE/lib" -o "$T/render_min_so" || { echo "FAIL: example does not build against libutah.so"; exit 1; }
expect_exit 0 "$T/render_min_so" "$T/min_so.ppm"
if command -v ldd >/dev/null 2>&1; then
  ldd "$T/render_min_so" | grep -q "libutah\.so\.0 => $STAGE/lib" ||
    { echo "FAIL: the shared example does not load libutah.so.0 from the stage"; ldd "$T/render_min_so"; fails=$((fails + 1)); }
fi
# from here on, static: -lutah names the archive
flags=$(echo " $flags " | sed "s| -lutah | $STAGE/lib/libutah.a |")
# -std=c99 -pedantic: the header is plain C99; and it also compiles as C++.
${CC:-cc} -std=c99 -Wall -Wextra -pedantic -Werror ${SANFLAGS:-} examples/render_min.c $flags \
  -o "$T/render_min" || { echo "FAIL: example does not build"; exit 1; }
expect_exit 0 "$T/render_min" "$T/min.ppm"
cat "$T/out"
[ -s "$T/min.ppm" ] || { echo "FAIL: no image written"; fails=$((fails + 1)); }
# the README's library example compiles and renders a scene as it says
awk '/^## Library example/ { f = 1 } f && /^```c/ { c = 1; next } c && /^```/ { exit } c' \
  README.md > "$T/readme.c"
[ -s "$T/readme.c" ] || { echo "FAIL: no C example in README.md"; fails=$((fails + 1)); }
${CC:-cc} -std=c99 -Wall -Wextra -pedantic -Werror ${SANFLAGS:-} "$T/readme.c" $flags \
  -o "$T/readme" || { echo "FAIL: the README example does not build"; fails=$((fails + 1)); }
expect_exit 0 "$T/readme" scenes/cube.utah "$T/readme.ppm"
[ -s "$T/readme.ppm" ] || { echo "FAIL: the README example wrote nothing"; fails=$((fails + 1)); }
expect_exit 1 "$T/readme" "$T/missing.tri" "$T/never.ppm"; expect_err "missing.tri"
if command -v c++ >/dev/null 2>&1; then
  printf '#include <utah.h>\nint main() { ut_context *c = 0; return ut_context_create(0, &c) == UT_OK ? (ut_context_destroy(c), 0) : 1; }\n' > "$T/cxx.cpp"
  c++ -Wall -Wextra -pedantic -Werror ${SANFLAGS:-} "$T/cxx.cpp" $flags -o "$T/cxx" || { echo "FAIL: header is not valid C++"; fails=$((fails + 1)); }
  expect_exit 0 "$T/cxx"
fi
finish
