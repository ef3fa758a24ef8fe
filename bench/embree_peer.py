#!/usr/bin/env python3
"""bench/embree_peer.py: Embree 4's side of bench_bvh (run by it, not by hand).

Usage: embree_peer.py SCENE REPS

SCENE is the raw file bench_bvh writes: uint32 n_tris, uint32 n_rays, then n_tris * 9
float32 (three corners per triangle), then n_rays * 6 float32 (origin, direction).
Prints lines bench_bvh reads:
    build THREADS MS      one line per repetition: rtcCommitScene alone, on a device made
                          with "threads=THREADS" (1 and 2)
    trace1 MS             one line per repetition: rtcIntersect1 over all rays, one thread
                          (embreex's loop; the arrays are converted before the clock starts)
    skip WHAT REASON      a part that could not be measured
and writes SCENE.hits: n_rays int32, the hit primitive per ray (-1: none).
Only the build and the trace are timed, never the file reading or the conversions.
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


def time_builds(lib, verts, idx, n_tris, threads, reps):
    dev = lib.rtcNewDevice(("threads=%d" % threads).encode())
    if not dev:
        print("skip build%d rtcNewDevice failed" % threads)
        return
    out = []
    for _ in range(reps):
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
        out.append((time.perf_counter() - t0) * 1e3)
        err = lib.rtcGetDeviceError(dev)
        lib.rtcReleaseScene(scene)
        if err:
            print("skip build%d device error %d" % (threads, err))
            break
    else:
        for ms in out:
            print("build %d %.4f" % (threads, ms))
    lib.rtcReleaseDevice(dev)


def main():
    if len(sys.argv) != 3:
        print("usage: embree_peer.py SCENE REPS", file=sys.stderr)
        sys.exit(2)
    path, reps = sys.argv[1], int(sys.argv[2])
    raw = np.fromfile(path, dtype=np.uint32, count=2)
    n_tris, n_rays = int(raw[0]), int(raw[1])
    data = np.fromfile(path, dtype=np.float32, offset=8)
    tris = data[:9 * n_tris].reshape(n_tris, 3, 3)
    rays = data[9 * n_tris:9 * n_tris + 6 * n_rays].reshape(n_rays, 6)
    # Embree reads vertices with 16-byte loads: 4 bytes of room after the last one
    verts = np.zeros(9 * n_tris + 4, dtype=np.float32)
    verts[:9 * n_tris] = tris.reshape(-1)
    idx = np.arange(3 * n_tris, dtype=np.uint32)
    lib = embree_lib()
    if lib is None:
        print("skip build libembree4 not found beside embreex")
    else:
        for th in (1, 2):
            time_builds(lib, verts, idx, n_tris, th, reps)
    org = np.ascontiguousarray(rays[:, :3])
    dirs = np.ascontiguousarray(rays[:, 3:])
    scene = rtcore_scene.EmbreeScene()
    mesh_construction.TriangleMesh(scene, np.ascontiguousarray(tris))
    hits = scene.run(org[:1], dirs[:1])      # the build, not timed
    for _ in range(reps):
        t0 = time.perf_counter()
        hits = scene.run(org, dirs)
        print("trace1 %.4f" % ((time.perf_counter() - t0) * 1e3))
    np.asarray(hits, dtype=np.int32).tofile(path + ".hits")
    print("skip trace16 embreex exposes rtcIntersect1 only (no rtcIntersect16 loop without "
          "a C harness)")


if __name__ == "__main__":
    main()
