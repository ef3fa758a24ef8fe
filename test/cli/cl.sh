# --engine cl from the CLI: the device list, renders identical to --engine cpu (fixed path
# byte for byte, float path within 1/255), --stats naming the device and the cache, and a
# clean exit 3 with a reason where the kernels do not go.  Skipped (77) without a device.
. test/cli_lib.sh
if ! has_feature cl; then echo "SKIP: utah built without OpenCL (FEATURES lacks cl)"; exit 77; fi
if ! "$UTAH" info --devices >"$T/dev" 2>"$T/deverr"; then
  echo "SKIP: no OpenCL device: $(cat "$T/deverr")"; exit 77
fi
grep -q "^0: " "$T/dev" || { echo "FAIL: no device 0 in info --devices"; fails=$((fails + 1)); }
for m in flat gouraud phong; do
  expect_exit 0 "$UTAH" render scenes/demo.utah -o "$T/c.ppm" --path fixed --mode $m -W 160 -H 120
  expect_exit 0 "$UTAH" render scenes/demo.utah -o "$T/g.ppm" --path fixed --mode $m -W 160 -H 120 --engine cl --stats
  expect_out '"engine":"'; expect_out '"cl_kernel_ms":'; expect_out '"opencl":true'
  cmp -s "$T/c.ppm" "$T/g.ppm" || { echo "FAIL: fixed $m differs between engines"; fails=$((fails + 1)); }
  expect_exit 0 "$UTAH" render scenes/demo.utah -o "$T/c.ppm" --mode $m -W 160 -H 120 --ss 2
  expect_exit 0 "$UTAH" render scenes/demo.utah -o "$T/g.ppm" --mode $m -W 160 -H 120 --ss 2 --engine cl --cl-device 0
  expect_exit 0 "$UTAH" diff "$T/c.ppm" "$T/g.ppm" --max-rmse 0.002
done
# the engine that ran is named; cpu renders create no OpenCL context
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/a.ppm" --stats
expect_out '"engine":"cpu"'; expect_out '"opencl":false'
# the second render of a process-fresh context loads the cached binary
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/a.ppm" --engine cl --stats
expect_out '"cl_cache":"hit"'
expect_exit 0 env UTAH_CL_CACHE=0 "$UTAH" render scenes/cube.utah -o "$T/a.ppm" --engine cl --stats
expect_out '"cl_cache":"unused"'
# where the kernels do not go: exit 3 with the reason, nothing written
expect_exit 3 "$UTAH" render scenes/cube.utah -o "$T/w.ppm" --engine cl --mode wire
expect_err "wire and hidden"; expect_no_file "$T/w.ppm"
expect_exit 3 "$UTAH" render scenes/spot.utah -o "$T/t.ppm" --engine cl
expect_err "textures"; expect_no_file "$T/t.ppm"
expect_exit 1 "$UTAH" render scenes/cube.utah -o "$T/d.ppm" --engine cl --cl-device 63
expect_err "--cl-device 63"; expect_no_file "$T/d.ppm"
expect_exit 1 env UTAH_CL_DEVICE=nope "$UTAH" render scenes/cube.utah -o "$T/d.ppm" --engine cl
expect_err "UTAH_CL_DEVICE=nope"
# no platform at all (the ICD loader pointed at an empty vendor directory): exit 3, the
# package named, nothing written, never a silent CPU fallback
mkdir -p "$T/noicd"
expect_exit 3 env OCL_ICD_VENDORS="$T/noicd" "$UTAH" render scenes/cube.utah -o "$T/n.ppm" --engine cl
expect_err "pocl-opencl-icd"; expect_no_file "$T/n.ppm"
expect_exit 3 env OCL_ICD_VENDORS="$T/noicd" "$UTAH" render scenes/balls-s1.nff -o "$T/n.ppm" --engine cl -W 32 -H 32
expect_err "no OpenCL platform"; expect_no_file "$T/n.ppm"
expect_exit 3 env OCL_ICD_VENDORS="$T/noicd" "$UTAH" info --devices
expect_err "no OpenCL platform"
finish
