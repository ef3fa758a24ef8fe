#!/usr/bin/env python3
"""Compare a Cornell box render with the path-traced reference (docs/cornell.md).

  cornell_walls.py RENDER.exr REF.exr [--ref-noise S] [--max-rel-rmse X] [--max-wall-rel W]

Prints the relative RMSE e = sqrt(mean over pixels and R, G, B of (a - r)^2) / mean(r), the
same with the reference's own relative noise S taken out, sqrt(max(0, e^2 - S^2)), and the
mean radiance (R G B) of both images over a pixel rectangle inside each wall (at the image's
size, scaled from the 256 x 256 rectangles below) with each wall's relative difference
|sum(a) - sum(r)| / sum(r) of its R + G + B means; exit 1 when the noise-free figure is above
X or a wall's difference above W, 2 for bad usage.  Standard library only.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cornell_exr  # noqa: E402

# x0, y0, x1, y1 (half-open, 256 x 256 pixels, row 0 the top), each well inside one surface
# as scenes/cornell.utah's camera sees it, clear of the blocks and of the light quad.
WALLS = [
    ("left (red)", (8, 60, 36, 180)),
    ("right (green)", (222, 60, 248, 180)),
    ("back", (80, 60, 176, 100)),
    ("ceiling", (60, 6, 100, 24)),
    ("floor", (40, 232, 110, 250)),
    ("light", (112, 33, 144, 38)),
]


def rel_rmse(a, r):
    if len(a) != len(r):
        raise ValueError("the images differ in size")
    sse = sum((x - y) * (x - y) for x, y in zip(a, r))
    mean = sum(r) / len(r)
    return math.sqrt(sse / len(r)) / mean


def denoised(e, ref_noise):
    """The relative RMSE against the noise-free image: e^2 = truth error^2 + ref_noise^2 for a
    reference whose noise is independent of the render (clamped at 0)."""
    return math.sqrt(max(0.0, e * e - ref_noise * ref_noise))


def wall_mean(px, w, h, rect):
    x0, y0, x1, y1 = (int(round(v * s / 256.0)) for v, s in zip(rect, (w, h, w, h)))
    acc, n = [0.0, 0.0, 0.0], 0
    for y in range(y0, y1):
        for x in range(x0, x1):
            k = 3 * (w * y + x)
            for c in range(3):
                acc[c] += px[k + c]
            n += 1
    return [v / n for v in acc]


def take_number(args, flag):
    """The number after flag in args (both removed), None when flag is absent."""
    if flag not in args:
        return None
    k = args.index(flag)
    try:
        v = float(args[k + 1])
    except (IndexError, ValueError):
        raise SystemExit("cornell_walls: %s needs a number" % flag)
    del args[k:k + 2]
    return v


def main(argv):
    args = list(argv)
    try:
        limit = take_number(args, "--max-rel-rmse")
        noise = take_number(args, "--ref-noise") or 0.0
        wall_limit = take_number(args, "--max-wall-rel")
    except SystemExit as e:
        print(e, file=sys.stderr)
        return 2
    if len(args) != 2:
        print("usage: cornell_walls.py RENDER.exr REF.exr [--ref-noise S] [--max-rel-rmse X] "
              "[--max-wall-rel W]", file=sys.stderr)
        return 2
    wa, ha, a = cornell_exr.read_exr(args[0])
    wr, hr, r = cornell_exr.read_exr(args[1])
    if (wa, ha) != (wr, hr):
        print("cornell_walls: %s is %d x %d, %s is %d x %d"
              % (args[0], wa, ha, args[1], wr, hr), file=sys.stderr)
        return 1
    e = rel_rmse(a, r)
    d = denoised(e, noise)
    print("relative rmse %.5f (reference noise %.5f taken out: %.5f)" % (e, noise, d))
    print("%-14s %-26s %-26s %s" % ("wall", "render R G B", "reference R G B", "rel diff"))
    worst = 0.0
    for name, rect in WALLS:
        ma, mr = wall_mean(a, wa, ha, rect), wall_mean(r, wr, hr, rect)
        rel = abs(sum(ma) - sum(mr)) / sum(mr) if sum(mr) > 0 else (0.0 if sum(ma) == 0
                                                                     else math.inf)
        worst = max(worst, rel)
        print("%-14s %-26s %-26s %.4f" % (name, " ".join("%.4f" % v for v in ma),
                                          " ".join("%.4f" % v for v in mr), rel))
    if limit is not None and d > limit:
        return 1
    return 1 if wall_limit is not None and worst > wall_limit else 0

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
