# utah render --mode radiosity and utah solve (docs/radiosity.md): --stats reports the solve;
# a solved .utah renders without solving to the image --mode radiosity draws; bad materials
# exit 1 with FILE:LINE or the material's name and leave no file; bad usage exits 2; options
# the radiosity display cannot honour exit 3.
. test/cli_lib.sh
box="$T/box.utah"
printf 'size 48 48\n%s\ninclude %s\n' \
  'camera from 0.5 0.5 0.5 at 0.5 0.5 0 angle 90' "$PWD/test/data/radiosity_box.utah" > "$box"
expect_exit 0 "$UTAH" render "$box" --mode radiosity -o "$T/a.ppm" --max-edge 0.25 --stats
expect_out '"mode":"radiosity"'; expect_out '"radiosity":{'; expect_out '"elements":96'
expect_out '"converged":true'; expect_out '"patches":6'
expect_exit 0 "$UTAH" solve "$box" -o "$T/s.utah" --max-edge 0.25 --stats
expect_out '"elements":96'; expect_out '"balance":'
grep -q '^mesh ' "$T/s.utah" || { echo "FAIL: no mesh statement"; fails=$((fails + 1)); }
expect_exit 0 "$UTAH" solve "$box" -o "$T/sub.utah" --max-edge 0.25 --patch-edge 0.5 --stats
expect_out '"elements":96'; expect_out '"patches":24'
expect_exit 0 "$UTAH" render "$T/s.utah" -o "$T/b.ppm"
expect_exit 0 "$UTAH" diff "$T/a.ppm" "$T/b.ppm" --max-rmse 0.002
# progressive and the hemicube agree with the default to a few per cent
expect_exit 0 "$UTAH" render "$box" --mode radiosity -o "$T/p.ppm" --max-edge 0.25 \
  --solver progressive --form-factors hemicube --ff-res 32
expect_exit 0 "$UTAH" diff "$T/a.ppm" "$T/p.ppm" --max-rmse 0.03
# bad input: exit 1, the place named, nothing written
printf 'material a\nmaterial b emit 1 -1 0\ntriangle 0 0 0 1 0 0 0 1 0\n' > "$T/bad1.utah"
expect_exit 1 "$UTAH" solve "$T/bad1.utah" -o "$T/x.utah"
expect_err "bad1.utah:2:"; expect_no_file "$T/x.utah"
printf 'material b reflectance 0.5 1 0.5\ntriangle 0 0 0 1 0 0 0 1 0\n' > "$T/bad2.utah"
expect_exit 1 "$UTAH" render "$T/bad2.utah" --mode radiosity -o "$T/x.ppm"
expect_err "bad2.utah:1:"; expect_no_file "$T/x.ppm"
printf 'material c color 1 1 1 kd 1\ntriangle 0 0 0 1 0 0 0 1 0\n' > "$T/bad3.utah"
expect_exit 1 "$UTAH" render "$T/bad3.utah" --mode radiosity -o "$T/x.ppm"
expect_err "material 'c'"; expect_no_file "$T/x.ppm"
printf 'sphere 0 0 0 1\n' > "$T/bad4.utah"
expect_exit 1 "$UTAH" solve "$T/bad4.utah" -o "$T/x.utah"
expect_err "no mesh triangles"; expect_no_file "$T/x.utah"
printf 'mesh 3 1\n0 0 0 1 1 1\n1 0 0 1 1 1\n0 1 0 1 -1 1\n0 1 2\n' > "$T/bad5.utah"
expect_exit 1 "$UTAH" render "$T/bad5.utah" -o "$T/x.ppm"
expect_err "bad5.utah:4:"
# usage
expect_exit 2 "$UTAH" solve "$box" -o "$T/x.png"
expect_exit 2 "$UTAH" render "$box" --mode radiosity --form-factors fast -o "$T/x.ppm"
expect_exit 2 "$UTAH" render "$box" --mode radiosity --ff-res 33 -o "$T/x.ppm"
expect_exit 2 "$UTAH" render "$box" --mode radiosity --patch-edge 0 -o "$T/x.ppm"
expect_exit 2 "$UTAH" render "$box" --mode radiosity --patch-edge 0.5 --form-factors hemicube \
  -o "$T/x.ppm"
expect_err "patch_edge"
expect_no_file "$T/x.ppm"
expect_exit 3 "$UTAH" render "$box" --mode radiosity --path fixed -o "$T/x.ppm"
expect_err "float path"; expect_no_file "$T/x.ppm"
finish
