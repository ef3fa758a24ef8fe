# With no optional library (FEATURES=), the core still builds and renders, the build says
# which features are off, and asking for one gives exit 3 naming the package to install
# (a gzip NRRD volume among them: zlib comes with libpng).
. test/cli_lib.sh
nb="$BUILD/nofeat"
${MAKE:-make} --no-print-directory BUILD="$nb" FEATURES= OPT=-O0 all > "$T/build.log" 2>&1 || {
  echo "FAIL: FEATURES= build failed"; tail -20 "$T/build.log"; exit 1; }
for f in png exr cl; do
  grep -q "feature $f is OFF" "$T/build.log" || { echo "FAIL: no OFF line for $f"; fails=$((fails + 1)); }
done
U="$nb/utah"
expect_exit 0 "$U" render scenes/cube.utah -o "$T/a.ppm"
expect_exit 3 "$U" render scenes/cube.utah -o "$T/a.png"; expect_err "libpng-dev"; expect_no_file "$T/a.png"
expect_exit 3 "$U" render scenes/cube.utah -o "$T/a.exr"; expect_err "libopenexr-dev"; expect_no_file "$T/a.exr"
expect_exit 3 "$U" render scenes/cube.utah -o "$T/b.ppm" --engine cl; expect_err "ocl-icd-opencl-dev"
# volumes: raw data reads, gzip needs zlib (with libpng)
printf 'NRRD0005\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n12345678' > "$T/r.nrrd"
expect_exit 0 "$U" info "$T/r.nrrd"; expect_out "range 49 .. 56"
printf 'NRRD0005\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n' > "$T/g.nrrd"
printf '12345678' | gzip -c >> "$T/g.nrrd"
expect_exit 3 "$U" info "$T/g.nrrd"; expect_err "libpng-dev"
# the fallback image equals the full build's
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/b.ppm"
expect_exit 0 "$U" diff "$T/a.ppm" "$T/b.ppm" --max-rmse 0
finish
