#!/usr/bin/env python3
"""bench/embree_peer.py: Embree 4's side of bench_bvh (run by it, not by hand).

Usage: embree_peer.py SCENE serve

SCENE is the raw file bench_bvh writes: uint32 n_tris, uint32 n_rays, then n_tris * 9
float32 (three corners per triangle), then n_rays * 6 float32 (origin, direction).
bench_bvh pairs its runs with this peer's (its own build or trace, then the peer's, a moment
apart): the peer prints "ready", then answers each request line on standard input at once,
until "quit" or the end of the input:
    build THREADS         -> "build THREADS MS": one rtcCommitScene alone, on a device made
                             with "threads=THREADS" (1 or 2)
    trace                 -> "trace1 MS": rtcIntersect1 over all rays, one thread (embreex's
                             loop; the arrays are converted before the clock starts)
or "skip WHAT REASON" where a part cannot be measured ("skip all ..." instead of "ready"
when embreex is missing).  At the end it writes SCENE.hits: n_rays int32, the hit primitive
per ray (-1: none) of the last trace.  Only the build and the trace are timed, never the
file reading or the conversions.
"""
import ctypes
import glob
import os
import sys
import time

try:
    import numpy as np
    import embreex
    from embreex import rtcore_scene, mesh_construction
except ImportError as e:
    print("skip all embreex not importable (%s): pip install --user embreex" % e)
    sys.exit(0)

RTC_GEOMETRY_TYPE_TRIANGLE = 0
RTC_BUFFER_TYPE_INDEX = 0
RTC_BUFFER_TYPE_VERTEX = 1
RTC_FORMAT_UINT3 = 0x5003
RTC_FORMAT_FLOAT3 = 0x9003


def embree_lib():
    """The libembree4 that embreex ships (its wheel's .libs folder), through ctypes."""
    here = os.path.dirname(embreex.__file__)
    libs = glob.glob(os.path.join(here, "..", "embreex.libs", "libembree4*.so*"))
    libs += glob.glob(os.path.join(here, "libembree4*.so*"))
    if not libs:
        return None
    lib = ctypes.CDLL(libs[0])
    vp = ctypes.c_void_p
    lib.rtcNewDevice.restype = vp
    lib.rtcNewDevice.argtypes = [ctypes.c_char_p]
    lib.rtcNewScene.restype = vp
    lib.rtcNewScene.argtypes = [vp]
    lib.rtcNewGeometry.restype = vp
    lib.rtcNewGeometry.argtypes = [vp, ctypes.c_int]
    lib.rtcSetSharedGeometryBuffer.argtypes = [vp, ctypes.c_int, ctypes.c_uint, ctypes.c_int,
                                               vp, ctypes.c_size_t, ctypes.c_size_t,
                                               ctypes.c_size_t]
    lib.rtcCommitGeometry.argtypes = [vp]
    lib.rtcAttachGeometry.restype = ctypes.c_uint
    lib.rtcAttachGeometry.argtypes = [vp, vp]
    lib.rtcReleaseGeometry.argtypes = [vp]
    lib.rtcCommitScene.argtypes = [vp]
    lib.rtcReleaseScene.argtypes = [vp]
    lib.rtcReleaseDevice.argtypes = [vp]
    lib.rtcGetDeviceError.restype = ctypes.c_int
    lib.rtcGetDeviceError.argtypes = [vp]
    return lib


def build_once(lib, dev, verts, idx, n_tris):
    """One scene of the triangles committed on dev: its rtcCommitScene ms, or the device's
    error code as a negative number."""
    scene = lib.rtcNewScene(dev)
    geom = lib.rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE)
    lib.rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                   verts.ctypes.data, 0, 12, 3 * n_tris)
    lib.rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                   idx.ctypes.data, 0, 12, n_tris)
    lib.rtcCommitGeometry(geom)
    lib.rtcAttachGeometry(scene, geom)
    lib.rtcReleaseGeometry(geom)
    t0 = time.perf_counter()
    lib.rtcCommitScene(scene)
    ms = (time.perf_counter() - t0) * 1e3
    err = lib.rtcGetDeviceError(dev)
    lib.rtcReleaseScene(scene)
    return -float(err) if err else ms


class Tracer:
    """embreex's scene of the triangles (built once, untimed) and the rays as it takes them."""

    def __init__(self, tris, rays):
        self.org = np.ascontiguousarray(rays[:, :3])
        self.dirs = np.ascontiguousarray(rays[:, 3:])
        self.scene = rtcore_scene.EmbreeScene()
        mesh_construction.TriangleMesh(self.scene, np.ascontiguousarray(tris))
        self.hits = self.scene.run(self.org[:1], self.dirs[:1])      # the build, not timed

    def trace(self):
        t0 = time.perf_counter()
        self.hits = self.scene.run(self.org, self.dirs)
        return (time.perf_counter() - t0) * 1e3


def serve(lib, verts, idx, n_tris, tris, rays):
    """Each request answered as soon as it is read; returns the tracer (None: no trace)."""
    devs = {}
    tracer = None
    print("ready", flush=True)
    for line in sys.stdin:
        w = line.split()
        if len(w) == 2 and w[0] == "build" and w[1] in ("1", "2"):
            th = int(w[1])
            if lib is None:
                print("skip build libembree4 not found beside embreex", flush=True)
                continue
            if th not in devs:
                devs[th] = lib.rtcNewDevice(("threads=%d" % th).encode())
            if not devs[th]:
                print("skip build%d rtcNewDevice failed" % th, flush=True)
                continue
            ms = build_once(lib, devs[th], verts, idx, n_tris)
            if ms < 0:
                print("skip build%d device error %d" % (th, -ms), flush=True)
            else:
                print("build %d %.4f" % (th, ms), flush=True)
        elif w == ["trace"]:
            if tracer is None:
                tracer = Tracer(tris, rays)
            print("trace1 %.4f" % tracer.trace(), flush=True)
        elif w == ["quit"]:
            break
        else:
            print("skip request %r not understood" % line.strip(), flush=True)
    for dev in devs.values():
        if dev:
            lib.rtcReleaseDevice(dev)
    return tracer


def main():
    if len(sys.argv) != 3 or sys.argv[2] != "serve":
        print("usage: embree_peer.py SCENE serve", file=sys.stderr)
        sys.exit(2)
    path = sys.argv[1]
    raw = np.fromfile(path, dtype=np.uint32, count=2)
    n_tris, n_rays = int(raw[0]), int(raw[1])
    data = np.fromfile(path, dtype=np.float32, offset=8)
    tris = data[:9 * n_tris].reshape(n_tris, 3, 3)
    rays = data[9 * n_tris:9 * n_tris + 6 * n_rays].reshape(n_rays, 6)
    # Embree reads vertices with 16-byte loads: 4 bytes of room after the last one
    verts = np.zeros(9 * n_tris + 4, dtype=np.float32)
    verts[:9 * n_tris] = tris.reshape(-1)
    idx = np.arange(3 * n_tris, dtype=np.uint32)
    tracer = serve(embree_lib(), verts, idx, n_tris, tris, rays)
    if tracer is not None:
        np.asarray(tracer.hits, dtype=np.int32).tofile(path + ".hits")


if __name__ == "__main__":
    main()
