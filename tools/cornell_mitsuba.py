#!/usr/bin/env python3
"""The Cornell box path-traced in Mitsuba 3: the independent reference for --mode radiosity.

Builds scenes/cornell.utah's scene from ../shared/data/cornell_box.json and the RGB of
tools/cornell_rgb.py (and checks that the .utah file holds the same triangles and
materials): every published quad as the same two triangles, the light lowered 0.5 mm,
diffuse BSDFs of the reflectances, an area emitter of radiance emit / pi on the light quad
(front side only), a pinhole camera from (278, 273, -800) along +z, full fov
2 atan(12.5 / 35) = 39.3076 degrees, box pixel filter, black background.  The image holds
linear radiance, as a radiosity render's B / pi.  Mitsuba's `path` integrator with
max_depth 64 and Russian roulette from depth 64 on (so never before the last bounce).

  cornell_mitsuba.py render --spp N [--threads T] [--size S] -o OUT.exr
  cornell_mitsuba.py curve --ref REF.exr --ref-noise S --spp 16,64,... [--threads T]
                           [--tsv OUT.tsv]
`render` renders two independent halves of N spp (seeds 0 and 1) and writes their mean; it
prints the mean's own relative noise S = sqrt(mean (A - B)^2 / 4) / mean(image).  `curve`
renders each spp once (seeds 100, 101, ...), timing mi.render alone (wall and process CPU
seconds), and prints the relative RMSE against REF and that RMSE with REF's noise S taken
out (tools/cornell_walls.py's definitions).
  cornell_mitsuba.py time-to --tsv CURVE.tsv [--target 0.02] [--column cpu_s|wall_s]
prints the seconds Mitsuba needs for the noise-free relative RMSE target (no Mitsuba needed).
Needs `pip install mitsuba` (variant scalar_rgb).
"""
import argparse
import importlib.util
import json
import math
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
FOV_DEG = 39.3076
LIGHT_DROP_MM = 0.5


def load_tool(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(HERE, name + ".py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def fmt(v):
    s = "%.1f" % v
    return s[:-2] if s.endswith(".0") else s


def triangles(data):
    """{material: [triangle, ...]}, each triangle three (x, y, z), as cornell.utah holds."""
    out = {}
    for name, surf in data["geometry"].items():
        for q in surf["quads"]:
            if name == "light":
                q = [[p[0], p[1] - LIGHT_DROP_MM, p[2]] for p in q]
            for t in ((0, 1, 2), (0, 2, 3)):
                out.setdefault(surf["material"], []).append([q[i] for i in t])
    return out


def check_utah(path, tris, mat_lines):
    """The .utah scene must hold exactly these materials and triangles (as text)."""
    want_t = sorted((m, " ".join(" ".join(fmt(c) for c in p) for p in t))
                    for m, ts in tris.items() for t in ts)
    got_t, got_m, cur = [], [], None
    with open(path) as f:
        for line in f:
            w = line.split()
            if w[:1] == ["use"]:
                cur = w[1]
            elif w[:1] == ["triangle"]:
                got_t.append((cur, " ".join(" ".join(w[1 + 3 * i: 4 + 3 * i]) for i in range(3))))
            elif w[:1] == ["material"]:
                got_m.append(line.strip())
    if sorted(got_t) != want_t or got_m != mat_lines:
        sys.exit("cornell_mitsuba: %s does not hold the JSON's triangles and cornell_rgb.py's "
                 "materials" % path)


def parse_materials(lines):
    mats = {}
    for line in lines:
        w = line.split()
        m = {"rho": [float(v) for v in w[3:6]]}
        if "emit" in w:
            k = w.index("emit")
            m["emit"] = [float(v) for v in w[k + 1: k + 4]]
        mats[w[1]] = m
    return mats


def write_obj(path, tris):
    with open(path, "w") as f:
        for t in tris:
            for p in t:
                f.write("v %r %r %r\n" % tuple(float(c) for c in p))
        for k in range(len(tris)):
            f.write("f %d %d %d\n" % (3 * k + 1, 3 * k + 2, 3 * k + 3))


def scene_dict(mi, tmp, tris, mats, size):
    d = {"type": "scene",
         "integrator": {"type": "path", "max_depth": 64, "rr_depth": 64},
         "sensor": {"type": "perspective", "fov": FOV_DEG, "fov_axis": "y",
                    "near_clip": 10.0, "far_clip": 1e5,
                    "to_world": mi.ScalarTransform4f().look_at(
                        origin=[278, 273, -800], target=[278, 273, 0], up=[0, 1, 0]),
                    "sampler": {"type": "independent", "sample_count": 1},
                    "film": {"type": "hdrfilm", "width": size, "height": size,
                             "rfilter": {"type": "box"}, "pixel_format": "rgb"}}}
    for name, ts in tris.items():
        obj = os.path.join(tmp, name + ".obj")
        write_obj(obj, ts)
        m = mats[name]
        shape = {"type": "obj", "filename": obj, "face_normals": True,
                 "bsdf": {"type": "diffuse",
                          "reflectance": {"type": "rgb", "value": m["rho"]}}}
        if "emit" in m:
            shape["emitter"] = {"type": "area", "radiance": {
                "type": "rgb", "value": [e / math.pi for e in m["emit"]]}}
        d[name] = shape
    return d


def build(size):
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    with open(os.path.join(ROOT, "test", "data", "cornell_box.json")) as f:
        data = json.load(f)
    lines = load_tool("cornell_rgb").material_lines(data)
    tris = triangles(data)
    check_utah(os.path.join(ROOT, "scenes", "cornell.utah"), tris, lines)
    with tempfile.TemporaryDirectory() as tmp:
        scene = mi.load_dict(scene_dict(mi, tmp, tris, parse_materials(lines), size))
    return mi, scene


def render(mi, scene, spp, seed):
    """(pixels, wall seconds, CPU seconds of the process) of one mi.render."""
    t0, c0 = time.perf_counter(), time.process_time()
    img = mi.render(scene, spp=spp, seed=seed)
    secs, cpu = time.perf_counter() - t0, time.process_time() - c0
    return list(mi.TensorXf(img).array), secs, cpu


def time_to(path, target, column="cpu_s"):
    """Seconds (of column) for Mitsuba's noise-free error to fall to target, from a curve
    TSV: log-log interpolation between the rows that bracket it; past the last row,
    extrapolation at the path tracer's rate e ~ t^(-1/2) from that row."""
    with open(path) as f:
        lines = [ln.split("\t") for ln in f.read().splitlines() if ln and ln[0] != "#"]
    k_t, k_e = lines[0].index(column), lines[0].index("rel_rmse_denoised")
    pts = [(float(r[k_t]), float(r[k_e])) for r in lines[1:]]
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if e0 >= target >= e1 and e1 > 0 and e0 > e1:
            u = math.log(e0 / target) / math.log(e0 / e1)
            return t0 * (t1 / t0) ** u
    if pts[0][1] <= target:
        return pts[0][0]
    t, e = pts[-1]
    return t * (e / target) ** 2


def main():
    if sys.argv[1:2] == ["time-to"]:
        ap = argparse.ArgumentParser(prog="cornell_mitsuba.py time-to")
        ap.add_argument("--tsv", required=True)
        ap.add_argument("--target", type=float, default=0.02)
        ap.add_argument("--column", default="cpu_s", choices=("cpu_s", "wall_s"))
        a = ap.parse_args(sys.argv[2:])
        print("%.1f" % time_to(a.tsv, a.target, a.column))
        return
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=("render", "curve"))
    ap.add_argument("--spp", required=True)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("-o", dest="out")
    ap.add_argument("--ref")
    ap.add_argument("--ref-noise", type=float, default=0.0)
    ap.add_argument("--tsv")
    a = ap.parse_args()
    import drjit as dr
    dr.set_thread_count(a.threads)
    mi, scene = build(a.size)
    exr = load_tool("cornell_exr")
    if a.what == "render":
        half = int(a.spp) // 2
        pa, sa, _ = render(mi, scene, half, 0)
        pb, sb, _ = render(mi, scene, half, 1)
        px = [0.5 * (x + y) for x, y in zip(pa, pb)]
        # The mean of two independent halves: its own noise is Var(A - B) / 4 per value.
        sigma = math.sqrt(sum((x - y) ** 2 for x, y in zip(pa, pb)) / (4.0 * len(px)))
        exr.write_exr(a.out, a.size, a.size, px)
        print("mitsuba %s scalar_rgb: %d spp (2 x %d, seeds 0 and 1), %d thread(s), %.1f s, "
              "relative noise %.5f -> %s" % (mi.__version__, 2 * half, half, a.threads,
                                               sa + sb, sigma / (sum(px) / len(px)), a.out))
        return
    walls = load_tool("cornell_walls")
    w, h, ref = exr.read_exr(a.ref)
    rows = ["spp\tthreads\twall_s\tcpu_s\trel_rmse\trel_rmse_denoised"]
    for k, spp in enumerate(int(s) for s in a.spp.split(",")):
        px, secs, cpu = render(mi, scene, spp, 100 + k)
        e = walls.rel_rmse(px, ref)
        rows.append("%d\t%d\t%.3f\t%.3f\t%.5f\t%.5f" % (spp, a.threads, secs, cpu, e,
                                                      walls.denoised(e, a.ref_noise)))
        print(rows[-1], flush=True)
    if a.tsv:
        with open(a.tsv, "w") as f:
            f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
