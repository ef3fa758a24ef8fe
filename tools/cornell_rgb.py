#!/usr/bin/env python3
"""Reduce the Cornell box's measured spectra to utah's linear RGB (docs/cornell.md).

Reads the reflectance spectra (white, green, red; 400..700 nm in 4 nm steps) and the light's
emission spectrum (400, 500, 600, 700 nm, taken as spectral radiance, linearly interpolated
onto the 4 nm grid) from cornell_box.json and prints the .utah material lines that
scenes/cornell.utah holds, byte for byte (test/cli/cornell_rgb.sh compares them).

Reduction, for a spectrum S(l) on the grid, with the trapezoidal rule over 400..700 nm:
  XYZ(S) = integral S(l) cmf(l) dl / integral ybar(l) dl       (CIE 1931 2-degree observer)
  rgb(S) = M_sRGB . M_Bradford(E -> D65) . XYZ(S)
  RGB(S) = rgb(S) / rgb(1)   per channel (1 = the flat spectrum of value 1 on the grid)
so the equal-energy spectrum is RGB (1, 1, 1): the RGB system has linear sRGB primaries and
equal-energy white.  A reflectance is the reflected spectrum under equal energy, RGB(R); the
light's exitance is pi * RGB(L) (a Lambertian emitter of radiance L).

Usage: tools/cornell_rgb.py [cornell_box.json]   (default test/data/cornell_box.json, the copy
of ../shared/data/cornell_box.json)
Standard library only.
"""
import json
import math
import os
import sys

# CIE 1931 2-degree colour-matching functions xbar, ybar, zbar at the JSON's wavelengths:
# every fourth row of the CIE's 1 nm table (CIE 015:2004 Table T.4; CVRL's ciexyz31_1.csv,
# cvrl.org), copied as published.
CMF = [
    (400, 0.01431, 0.000396, 0.06785001),
    (404, 0.02074801, 0.0005722187, 0.09854048),
    (408, 0.03388092, 0.00094116, 0.1613035),
    (412, 0.0550226, 0.001530752, 0.2626114),
    (416, 0.08695811, 0.0024548, 0.4162091),
    (420, 0.13438, 0.004, 0.6456),
    (424, 0.198611, 0.00654616, 0.959439),
    (428, 0.2587773, 0.00976768, 1.2581233),
    (432, 0.3048965, 0.01358272, 1.4948035),
    (436, 0.3343513, 0.01800736, 1.6564048),
    (440, 0.34828, 0.023, 1.74706),
    (444, 0.349287, 0.02835125, 1.7804334),
    (448, 0.3418088, 0.03452112, 1.7791982),
    (452, 0.3300411, 0.041768, 1.764039),
    (456, 0.3140251, 0.05024368, 1.7335595),
    (460, 0.2908, 0.06, 1.6692),
    (464, 0.2604227, 0.07091109, 1.564528),
    (468, 0.2184072, 0.0836668, 1.3898799),
    (472, 0.1733273, 0.09904584, 1.1878243),
    (476, 0.1321786, 0.117532, 0.9941976),
    (480, 0.09564, 0.13902, 0.8129501),
    (484, 0.06458099, 0.1627177, 0.6521049),
    (488, 0.04115088, 0.1912735, 0.5203376),
    (492, 0.0241444, 0.2267345, 0.4161836),
    (496, 0.01216179, 0.2701849, 0.3348578),
    (500, 0.0049, 0.323, 0.272),
    (504, 0.002236293, 0.3892875, 0.2234533),
    (508, 0.00517484, 0.4633944, 0.1792254),
    (512, 0.01553588, 0.544512, 0.1383758),
    (516, 0.03481485, 0.6293456, 0.1039048),
    (520, 0.06327, 0.71, 0.07824999),
    (524, 0.09945645, 0.7778368, 0.06078835),
    (528, 0.1423679, 0.8363068, 0.04775276),
    (532, 0.18914, 0.8849624, 0.03693564),
    (536, 0.2383209, 0.9237348, 0.02771181),
    (540, 0.2904, 0.954, 0.0203),
    (544, 0.3454828, 0.9760225, 0.01458461),
    (548, 0.4033784, 0.9903128, 0.01037792),
    (552, 0.464336, 0.9980983, 0.0073816),
    (556, 0.5282959, 0.9998567, 0.0053036),
    (560, 0.5945, 0.995, 0.0039),
    (564, 0.6615697, 0.9827241, 0.0029348),
    (568, 0.7288284, 0.9638568, 0.0023094),
    (572, 0.7948256, 0.9384992, 0.0019482),
    (576, 0.8579325, 0.9070064, 0.001766267),
    (580, 0.9163, 0.87, 0.001650001),
    (584, 0.9672179, 0.8275813, 0.001458533),
    (588, 1.0090892, 0.781192, 0.001205),
    (592, 1.040986, 0.7324224, 0.0010494),
    (596, 1.0597944, 0.6822192, 0.00096864),
    (600, 1.0622, 0.631, 0.0008),
    (604, 1.0509768, 0.5796379, 0.00064544),
    (608, 1.0226662, 0.5283528, 0.0004354),
    (612, 0.9793314, 0.4780304, 0.00028316),
    (616, 0.923194, 0.42908, 0.0002295467),
    (620, 0.8544499, 0.381, 0.00019),
    (624, 0.772954, 0.3328176, 0.0001168533),
    (628, 0.6856022, 0.2865936, 0.000065),
    (632, 0.6011138, 0.2448896, 0.00003948),
    (636, 0.5225995, 0.2081616, 0.00002765333),
    (640, 0.4479, 0.175, 0.00002),
    (644, 0.3775333, 0.1451259, 0.00001213333),
    (648, 0.3130192, 0.1187792, 0.0000032),
    (652, 0.2561184, 0.09618864, 0.0),
    (656, 0.2070971, 0.07712064, 0.0),
    (660, 0.1649, 0.061, 0.0),
    (664, 0.1291467, 0.04754965, 0.0),
    (668, 0.09969044, 0.03656384, 0.0),
    (672, 0.07680428, 0.02807664, 0.0),
    (676, 0.05980685, 0.02180077, 0.0),
    (680, 0.04677, 0.017, 0.0),
    (684, 0.03540461, 0.01283478, 0.0),
    (688, 0.02634484, 0.009533311, 0.0),
    (692, 0.01959988, 0.007085424, 0.0),
    (696, 0.01479064, 0.005343059, 0.0),
    (700, 0.01135916, 0.004102, 0.0),
]

# XYZ -> linear sRGB (IEC 61966-2-1:1999, D65 white).
M_SRGB = [[3.2406, -1.5372, -0.4986],
          [-0.9689, 1.8758, 0.0415],
          [0.0557, -0.2040, 1.0570]]
# Bradford cone response (Lam 1985) and the two white points (Y = 1).
M_BRADFORD = [[0.8951, 0.2664, -0.1614],
              [-0.7502, 1.7135, 0.0367],
              [0.0389, -0.0685, 1.0296]]
WHITE_E = (1.0, 1.0, 1.0)
WHITE_D65 = (0.95047, 1.0, 1.08883)


def mat_vec(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat_inv(m):
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    adj = [[e * i - f * h, c * h - b * i, b * f - c * e],
           [f * g - d * i, a * i - c * g, c * d - a * f],
           [d * h - e * g, b * g - a * h, a * e - b * d]]
    return [[x / det for x in row] for row in adj]


def xyz_to_rgb_matrix():
    """M_sRGB . Bradford(E -> D65): equal energy maps to the sRGB white (1, 1, 1)."""
    src = mat_vec(M_BRADFORD, WHITE_E)
    dst = mat_vec(M_BRADFORD, WHITE_D65)
    scale = [[dst[i] / src[i] if i == j else 0.0 for j in range(3)] for i in range(3)]
    adapt = mat_mul(mat_inv(M_BRADFORD), mat_mul(scale, M_BRADFORD))
    return mat_mul(M_SRGB, adapt)


def trapezoid(values, step):
    return step * (sum(values) - 0.5 * (values[0] + values[-1]))


def interpolate(xs, ys, x):
    """Piecewise-linear S(x) through the points (xs, ys); x within [xs[0], xs[-1]]."""
    for k in range(len(xs) - 1):
        if xs[k] <= x <= xs[k + 1]:
            t = (x - xs[k]) / (xs[k + 1] - xs[k])
            return ys[k] + t * (ys[k + 1] - ys[k])
    raise ValueError("wavelength %g outside the light's spectrum" % x)


class Reducer:
    def __init__(self, wavelengths):
        grid = [row[0] for row in CMF]
        if [float(w) for w in wavelengths] != [float(w) for w in grid]:
            sys.exit("cornell_rgb: the JSON's wavelengths are not the 400..700 nm, 4 nm grid")
        self.step = grid[1] - grid[0]
        self.cmf = [[row[k] for row in CMF] for k in (1, 2, 3)]
        self.ynorm = trapezoid(self.cmf[1], self.step)
        self.m = xyz_to_rgb_matrix()
        self.white = self.rgb_raw([1.0] * len(grid))

    def rgb_raw(self, s):
        xyz = [trapezoid([a * b for a, b in zip(s, c)], self.step) / self.ynorm
               for c in self.cmf]
        return mat_vec(self.m, xyz)

    def rgb(self, s):
        return [v / w for v, w in zip(self.rgb_raw(s), self.white)]


def material_lines(data):
    spectra = data["reflectance_spectra"]
    red = Reducer(spectra["wavelength_nm"])
    refl = {name: red.rgb(spectra[name]) for name in ("white", "green", "red")}
    light = data["light"]["emission_spectrum"]
    radiance = [interpolate(light["wavelength_nm"], light["value"], row[0]) for row in CMF]
    exitance = [math.pi * v for v in red.rgb(radiance)]
    fmt = "%.5f %.5f %.5f"
    lines = ["material %s reflectance %s" % (name, fmt % tuple(refl[name]))
             for name in ("white", "green", "red")]
    lines.append("material light reflectance %s emit %s"
                 % (fmt % tuple(refl["white"]), fmt % tuple(exitance)))
    return lines


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        here, "..", "test", "data", "cornell_box.json")
    with open(path) as f:
        data = json.load(f)
    print("\n".join(material_lines(data)))


if __name__ == "__main__":
    main()
