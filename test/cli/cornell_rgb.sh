# tools/cornell_rgb.py: its material lines are scenes/cornell.utah's, byte for byte, and its
# reduction maps flat spectra to grey exactly (equal-energy white: reflectance 0.5 -> 0.5,
# radiance 1 -> exitance pi).  Skips without python3.
. test/cli_lib.sh
json=test/data/cornell_box.json
command -v python3 >/dev/null 2>&1 || { echo "SKIP: python3 is not installed"; exit 77; }
python3 tools/cornell_rgb.py "$json" > "$T/got" 2>"$T/err" ||
  { cat "$T/err"; fails=$((fails + 1)); }
grep '^material' scenes/cornell.utah > "$T/want"
cmp -s "$T/got" "$T/want" || { echo "FAIL: cornell_rgb.py differs from scenes/cornell.utah:";
                               diff "$T/got" "$T/want"; fails=$((fails + 1)); }
python3 - "$json" "$T/flat.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for k in ("white", "green", "red"):
    d["reflectance_spectra"][k] = [0.5] * len(d["reflectance_spectra"]["wavelength_nm"])
d["light"]["emission_spectrum"]["value"] = [1.0] * 4
json.dump(d, open(sys.argv[2], "w"))
PY
python3 tools/cornell_rgb.py "$T/flat.json" > "$T/flat" 2>"$T/err" ||
  { cat "$T/err"; fails=$((fails + 1)); }
cat > "$T/flat_want" <<'TXT'
material white reflectance 0.50000 0.50000 0.50000
material green reflectance 0.50000 0.50000 0.50000
material red reflectance 0.50000 0.50000 0.50000
material light reflectance 0.50000 0.50000 0.50000 emit 3.14159 3.14159 3.14159
TXT
cmp -s "$T/flat" "$T/flat_want" || { echo "FAIL: flat spectra are not grey:"; cat "$T/flat";
                                     fails=$((fails + 1)); }
finish
