# utah render --mode ray --radiosity, the two-pass method (docs/radiosity.md): in a matte
# box it draws the image --mode radiosity --perspective-color draws; --stats reports the
# solve; utah info says what it models; bad materials exit 1 and leave no file; options it
# cannot honour (--engine cl, --path fixed, a mode other than ray) exit 3 with a message.
. test/cli_lib.sh
box="$T/box.utah"
printf 'size 48 48\n%s\ninclude %s\n' \
  'camera from 0.45 0.55 0.6 at 0.5 0.5 0 angle 90' "$PWD/test/data/radiosity_box.utah" > "$box"
expect_exit 0 "$UTAH" render "$box" --mode ray --radiosity -o "$T/a.ppm" --max-edge 0.25 \
  --stats
expect_out '"mode":"ray"'; expect_out '"radiosity":{'; expect_out '"elements":96'
expect_exit 0 "$UTAH" render "$box" --mode radiosity --perspective-color -o "$T/b.ppm" \
  --max-edge 0.25
expect_exit 0 "$UTAH" diff "$T/a.ppm" "$T/b.ppm" --max-rmse 0.002
expect_exit 0 "$UTAH" info "$box" --mode ray --radiosity
expect_out "two-pass"
# bad input: exit 1, nothing written
printf 'material b reflectance 0.5 1 0.5\ntriangle 0 0 0 1 0 0 0 1 0\n' > "$T/bad.utah"
expect_exit 1 "$UTAH" render "$T/bad.utah" --mode ray --radiosity -o "$T/x.ppm"
expect_err "bad.utah:1:"; expect_no_file "$T/x.ppm"
# what it cannot honour: exit 3, nothing written
expect_exit 3 "$UTAH" render "$box" --mode ray --radiosity --engine cl -o "$T/x.ppm"
expect_err "engine"; expect_no_file "$T/x.ppm"
expect_exit 3 "$UTAH" render "$box" --mode ray --radiosity --path fixed -o "$T/x.ppm"
expect_err "drop --path"; expect_no_file "$T/x.ppm"
expect_exit 3 "$UTAH" render "$box" --mode flat --radiosity -o "$T/x.ppm"
expect_err "diffuse term of --mode ray"; expect_no_file "$T/x.ppm"
finish
