# --mode volume and the volume readers from the command line: utah info's volume line, a
# render of a synthetic field in each method, --transfer files, bad input (truncated data,
# dims of 0) exiting 1 with the place and no output, bad usage exiting 2, gzip NRRD without
# zlib exiting 3, and the CThead scene when ../shared/data has it (skipped otherwise).
. test/cli_lib.sh
printf 'size 32 32\nfield marschner-lobb 21\ntransfer 0 0 0 0 0\ntransfer 1 1 1 1 0.5\n' > "$T/ml.utah"
expect_exit 0 "$UTAH" info "$T/ml.utah"
expect_out "volume 0: dims 21 x 21 x 21, type f32"; expect_out "bytes 37044"
for m in composite mip minip average iso splat; do
  expect_exit 0 "$UTAH" render "$T/ml.utah" -o "$T/$m.ppm" --mode volume --volume $m
done
expect_exit 0 "$UTAH" render "$T/ml.utah" -o "$T/st.ppm" --mode volume --stats
expect_out '"volume_method":"composite"'; expect_out '"volume_samples":'
expect_exit 0 "$UTAH" info "$T/ml.utah" --mode volume --volume mip --step 0.25
expect_out "volume: mip, trilinear reconstruction, samples 0.25 voxel apart"
expect_exit 0 "$UTAH" render "$T/ml.utah" -o "$T/t1.ppm" --mode volume --threads 1 --interp tricubic
expect_exit 0 "$UTAH" render "$T/ml.utah" -o "$T/t2.ppm" --mode volume --threads 2 --interp tricubic
cmp -s "$T/t1.ppm" "$T/t2.ppm" || { echo "FAIL: thread counts differ"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" render "$T/ml.utah" -o "$T/so.ppm" --mode volume --sobel --gradient-opacity
cmp -s "$T/so.ppm" "$T/t1.ppm" && { echo "FAIL: --sobel changes nothing"; fails=$((fails + 1)); }
printf '# a file of points\ntransfer 0 1 0 0 0\ntransfer 1 1 0 0 1\n' > "$T/red.tf"
expect_exit 0 "$UTAH" render "$T/ml.utah" -o "$T/red.ppm" --mode volume --transfer "$T/red.tf"
printf 'transfer 0 1 0 0\n' > "$T/bad.tf"
expect_exit 1 "$UTAH" render "$T/ml.utah" -o "$T/bad.ppm" --mode volume --transfer "$T/bad.tf"
expect_err "bad.tf:1: expected"; expect_no_file "$T/bad.ppm"
# bad input: truncated raw data, dims of 0
printf 'NRRD0005\ntype: short\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n0123456789' > "$T/t.nrrd"
expect_exit 1 "$UTAH" render "$T/t.nrrd" -o "$T/t.ppm" --mode volume
expect_err "t.nrrd: byte 62: expected 128 bytes"; expect_no_file "$T/t.ppm"
printf 'volume x.raw dims 4 0 4 type u8\n' > "$T/z.utah"
expect_exit 1 "$UTAH" info "$T/z.utah"; expect_err "z.utah:1: expected a volume dimension"
# --engine cl: the kernel where OpenCL is built in and a platform answers (else exit 3 with
# the library's message); splatting stays on the C engine
if has_feature cl; then
  "$UTAH" render "$T/ml.utah" -o "$T/cl.ppm" --mode volume --engine cl 2>"$T/cl.err"
  rc=$?
  if [ $rc -eq 0 ]; then
    expect_exit 0 "$UTAH" render "$T/ml.utah" -o "$T/cpu.ppm" --mode volume
    expect_exit 0 "$UTAH" diff "$T/cpu.ppm" "$T/cl.ppm" --max-rmse 0.004
  elif [ $rc -ne 3 ]; then
    echo "FAIL: --engine cl --mode volume: exit $rc"; cat "$T/cl.err"; fails=$((fails + 1))
  fi
  expect_exit 3 "$UTAH" render "$T/ml.utah" -o "$T/sp.ppm" --mode volume --engine cl \
    --volume splat
  expect_err "--volume splat runs on --engine cpu"; expect_no_file "$T/sp.ppm"
else
  expect_exit 3 "$UTAH" render "$T/ml.utah" -o "$T/cl.ppm" --mode volume --engine cl
  expect_err "needs OpenCL"; expect_no_file "$T/cl.ppm"
fi
expect_exit 3 "$UTAH" render "$T/ml.utah" -o "$T/ss.ppm" --mode volume --ss 2
# bad usage
expect_exit 2 "$UTAH" render "$T/ml.utah" -o "$T/u.ppm" --mode volume --volume max
expect_exit 2 "$UTAH" render "$T/ml.utah" -o "$T/u.ppm" --mode volume --step 0
expect_exit 2 "$UTAH" render "$T/ml.utah" -o "$T/u.ppm" --mode volume --interp cubic
# gzip NRRD: read with zlib (comes with libpng), else exit 3
printf 'NRRD0005\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n' > "$T/g.nrrd"
printf '\001\002\003\004\005\006\007\010' | gzip -c >> "$T/g.nrrd"
if has_feature png; then
  expect_exit 0 "$UTAH" info "$T/g.nrrd"; expect_out "range 1 .. 8"
else
  expect_exit 3 "$UTAH" info "$T/g.nrrd"; expect_err "zlib"
fi
# marching cubes: a closed sphere (Euler characteristic 2: V - F/2 = 2), no surface -> 1
printf 'field sphere 17 radius 0.7\n' > "$T/s.utah"
expect_exit 0 "$UTAH" mesh "$T/s.utah" --iso 0 -o "$T/s.obj" --stats
expect_out '"triangles":1160'; expect_out '"vertices":582'
[ "$(grep -c '^f ' "$T/s.obj")" -eq 1160 ] || { echo "FAIL: face count"; fails=$((fails + 1)); }
# the plain Lorensen-Cline table: a sphere has no ambiguous face, so the same triangles
expect_exit 0 "$UTAH" mesh "$T/s.utah" --iso 0 -o "$T/l.obj" --mc lorensen --stats
expect_out '"triangles":1160'
expect_exit 2 "$UTAH" mesh "$T/s.utah" --iso 0 -o "$T/x.obj" --mc cubes
expect_err "expected one of: decider lorensen"; expect_no_file "$T/x.obj"
# the trilinear normals: the same vertices and triangles, other normals; a bad value -> 2
expect_exit 0 "$UTAH" mesh "$T/s.utah" --iso 0 -o "$T/t.obj" --mc-normals trilinear
grep -v '^vn ' "$T/s.obj" > "$T/s.nov"; grep -v '^vn ' "$T/t.obj" > "$T/t.nov"
cmp -s "$T/s.nov" "$T/t.nov" || { echo "FAIL: --mc-normals moved vertices"; fails=$((fails + 1)); }
grep '^vn ' "$T/s.obj" > "$T/s.vn"; grep '^vn ' "$T/t.obj" > "$T/t.vn"
[ -s "$T/s.vn" ] && ! cmp -s "$T/s.vn" "$T/t.vn" ||
  { echo "FAIL: --mc-normals trilinear kept the normals"; fails=$((fails + 1)); }
expect_exit 2 "$UTAH" mesh "$T/s.utah" --iso 0 -o "$T/x.obj" --mc-normals sobel
expect_err "expected one of: voxel trilinear"; expect_no_file "$T/x.obj"
expect_exit 1 "$UTAH" mesh "$T/s.utah" --iso 5 -o "$T/n.obj"
expect_err "no surface at the isovalue 5"; expect_no_file "$T/n.obj"
# the CThead sample scene
if [ -f "$UT_SHARED/data/cthead_256x256x113_uint16_be.raw" ]; then
  expect_exit 0 "$UTAH" info scenes/cthead.utah
  expect_out "dims 256 x 256 x 113, type u16, range 0 .. 3272, spacing 1 1 2"
  expect_exit 0 "$UTAH" render scenes/cthead.utah -o "$T/ct.ppm" -W 64
else
  echo "note: CThead not in $UT_SHARED/data: its part is skipped"
fi
finish
