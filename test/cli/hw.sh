# utah hw: each model's headline figures beside the seed figures; utah render --hw: the cycle
# report of the frame on stderr and as the "hw" object of --stats; --fb / --dither renders.
. test/cli_lib.sh
expect_exit 0 "$UTAH" hw vram -W 1280 -H 1024 --bpp 32 --hz 60
expect_out "access time a refresh needs"; expect_out "12.7"; expect_out "100-200"
grep "access time a refresh needs" "$T/out" | grep -q " 12.7" || {
  echo "FAIL: vram does not print 12.7 ns"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" hw tms34020; expect_out "160"; expect_out "PIXBLT"
expect_exit 0 "$UTAH" hw sgi-gtx; expect_out "quads/s"
expect_exit 0 "$UTAH" hw i860; expect_out "vector transformations"
expect_exit 2 "$UTAH" hw vax; expect_err "unknown report"
expect_exit 2 "$UTAH" hw vram --bpp x
expect_exit 2 "$UTAH" hw vram --bpp 64; expect_err "out of range"   # a bad flag value, as --bpp x
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/g.ppm" -W 80 -H 60 --hw sgi-gtx --progress
expect_err "sgi-gtx: "; expect_err "engine pixels"; expect_err "imbalance"
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/t.ppm" -W 80 -H 60 --hw tms34020 --stats \
  --quiet --fb rgb555
expect_out '"hw":{"machine":"tms34020","bpp":16'; expect_out '"block_writes":'
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/d.ppm" -W 80 -H 60 --fb rgb565 --dither
expect_exit 0 "$UTAH" render scenes/cube.utah -o "$T/a.ppm" -W 80 -H 60
expect_exit 0 "$UTAH" diff "$T/a.ppm" "$T/d.ppm" --max-rmse 0.02
expect_exit 1 "$UTAH" diff "$T/a.ppm" "$T/t.ppm" --max-rmse 0
# the report does not depend on the thread count
for h in tms34020 sgi-gtx i860; do
  a=$("$UTAH" render scenes/cube.utah -o "$T/x.ppm" -W 80 -H 60 --hw $h --stats --quiet --threads 1)
  b=$("$UTAH" render scenes/cube.utah -o "$T/x.ppm" -W 80 -H 60 --hw $h --stats --quiet --threads 3)
  [ "$(echo "$a" | grep -o '"hw":{[^}]*}')" = "$(echo "$b" | grep -o '"hw":{[^}]*}')" ] || {
    echo "FAIL: $h report differs between 1 and 3 threads"; fails=$((fails + 1)); }
done
expect_exit 3 "$UTAH" render scenes/cube.utah -o "$T/r.ppm" --mode ray --hw i860
finish
