#!/usr/bin/env python3
"""bench/volume_peer.py: the peers of bench_volume, driven by it.

  volume_peer.py render RAW JSON OUT   VTK's vtkFixedPointVolumeRayCastMapper, offscreen
  volume_peer.py render RAW JSON OUT serve   the same, then paired: after its line and
                                       "ready", each "render" on stdin is answered with
                                       "render MS" (one Render call timed); "quit" ends it
  volume_peer.py mc RAW JSON           vtkFlyingEdges3D (sequential SMP) and scikit-image
                                       marching_cubes (not when JSON's "skimage" is false)

RAW holds the voxels, x fastest; JSON names dims, dtype ("f32" or "u16", native byte order),
spacing, reps and, for render, the image size, the camera (from, at, up, vertical angle),
the transfer function points [s, r, g, b, a] (a: opacity per world unit), the material
(ka, kd, ks, shine), the directional lights (travel direction, colour), the step and the
renderer's thread count (0: VTK's default).
render writes the image to OUT as f32 RGB, row 0 the top; each tool prints one line
"NAME ms MEDIAN MIN MAX tris COUNT" (tris -1 for the renderer), or "NAME skipped: REASON".
Only the render or extract calls are timed (a warm-up call first, then the median)."""
import json
import statistics
import sys
import time


def load(raw, cfg):
    import numpy as np
    dt = {"f32": "=f4", "u16": "=u2"}[cfg["dtype"]]
    nx, ny, nz = cfg["dims"]
    return np.fromfile(raw, dtype=dt).reshape(nz, ny, nx)


def image_data(vol, cfg):
    import vtk
    from vtk.util import numpy_support
    nz, ny, nx = vol.shape
    img = vtk.vtkImageData()
    img.SetDimensions(nx, ny, nz)
    img.SetSpacing(*cfg["spacing"])
    img.SetOrigin(*cfg.get("origin", [0, 0, 0]))
    arr = numpy_support.numpy_to_vtk(vol.ravel(), deep=True)
    arr.SetName("v")
    img.GetPointData().SetScalars(arr)
    return img


def timed(fn, reps, cpu=None):
    """Wall ms median, min, max of reps calls after a warm-up; the calling thread's CPU ms
    of each call into cpu when given."""
    fn()
    t = []
    for _ in range(max(reps, 1)):
        t0 = time.perf_counter()
        c0 = time.thread_time()
        fn()
        if cpu is not None:
            cpu.append((time.thread_time() - c0) * 1e3)
        t.append((time.perf_counter() - t0) * 1e3)
    return "%.3f %.3f %.3f" % (statistics.median(t), min(t), max(t))


def serve(rw):
    """The paired mode: one timed Render call per "render" request until "quit"."""
    print("ready")
    sys.stdout.flush()
    for req in sys.stdin:
        if req.strip() != "render":
            break
        t0 = time.perf_counter()
        rw.Render()
        print("render %.3f" % ((time.perf_counter() - t0) * 1e3))
        sys.stdout.flush()


def render(raw, cfg, out, paired=False):
    try:
        import numpy as np
        import vtk
        from vtk.util import numpy_support
    except ImportError as e:
        print("vtk-fixed-point skipped: %s" % e)
        return
    vol = load(raw, cfg)
    w, h = cfg["size"]
    ctf = vtk.vtkColorTransferFunction()
    otf = vtk.vtkPiecewiseFunction()
    for s, r, g, b, a in cfg["transfer"]:
        ctf.AddRGBPoint(s, r, g, b)
        otf.AddPoint(s, a)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(cfg["d0"])
    prop.SetInterpolationTypeToLinear()
    mat = cfg["material"]
    prop.ShadeOn()
    prop.SetAmbient(mat[0])
    prop.SetDiffuse(mat[1])
    prop.SetSpecular(mat[2])
    prop.SetSpecularPower(mat[3])
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image_data(vol, cfg))
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetLockSampleDistanceToInputSpacing(0)
    mapper.SetSampleDistance(cfg["step"] * cfg["d0"])
    mapper.SetImageSampleDistance(1.0)
    if cfg.get("threads", 0) > 0:
        mapper.SetNumberOfThreads(cfg["threads"])
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    ren = vtk.vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.AddVolume(volume)
    ren.AutomaticLightCreationOff()
    for d, c in cfg["lights"]:
        light = vtk.vtkLight()
        light.SetLightTypeToSceneLight()
        light.SetPositional(0)
        light.SetFocalPoint(0, 0, 0)
        light.SetPosition(-d[0], -d[1], -d[2])
        light.SetColor(*c)
        ren.AddLight(light)
    cam = ren.GetActiveCamera()
    cam.SetPosition(*cfg["from"])
    cam.SetFocalPoint(*cfg["at"])
    cam.SetViewUp(*cfg["up"])
    cam.SetViewAngle(cfg["angle"])
    ren.ResetCameraClippingRange()
    rw = vtk.vtkRenderWindow()
    rw.SetOffScreenRendering(1)
    rw.SetSize(w, h)
    rw.AddRenderer(ren)
    try:
        ms = timed(rw.Render, cfg["reps"])
    except Exception as e:   # no OpenGL context offscreen
        print("vtk-fixed-point skipped: no offscreen OpenGL context (%s)" % e)
        return
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(rw)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()
    grab.Update()
    px = numpy_support.vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())
    px = px.reshape(h, w, 3)[::-1].astype(np.float32) / 255.0
    px.tofile(out)
    print("vtk-fixed-point ms %s tris -1" % ms)
    if paired:
        serve(rw)


def mc(raw, cfg):
    try:
        import numpy as np  # noqa: F401
    except ImportError as e:
        print("vtkFlyingEdges3D skipped: %s" % e)
        print("skimage skipped: %s" % e)
        return
    vol = load(raw, cfg)
    iso, reps = cfg["iso"], cfg["reps"]
    try:
        import vtk
        smp = vtk.vtkSMPTools()
        smp.SetBackend("Sequential")
        smp.Initialize(1)
        fe = vtk.vtkFlyingEdges3D()
        fe.SetInputData(image_data(vol, cfg))
        fe.SetValue(0, iso)
        fe.ComputeNormalsOn()

        def run():
            fe.Modified()
            fe.Update()
        cpu = []
        ms = timed(run, reps, cpu)
        print("vtkFlyingEdges3D ms %s tris %d cpu %.3f" % (ms, fe.GetOutput().GetNumberOfCells(),
                                                           statistics.median(cpu)))
    except ImportError as e:
        print("vtkFlyingEdges3D skipped: %s" % e)
    if not cfg.get("skimage", True):
        return
    try:
        from skimage import measure
        sp = tuple(cfg["spacing"][::-1])
        res = []

        def run_sk():
            res[:] = [measure.marching_cubes(vol, level=iso, spacing=sp)]
        cpu = []
        ms = timed(run_sk, reps, cpu)
        print("skimage ms %s tris %d cpu %.3f" % (ms, len(res[0][1]), statistics.median(cpu)))
    except ImportError as e:
        print("skimage skipped: %s" % e)


def main():
    if len(sys.argv) < 4:
        sys.stderr.write("usage: volume_peer.py render RAW JSON OUT [serve] | mc RAW JSON\n")
        return 2
    with open(sys.argv[3]) as f:
        cfg = json.load(f)
    if sys.argv[1] == "render" and len(sys.argv) == 5:
        render(sys.argv[2], cfg, sys.argv[4])
    elif sys.argv[1] == "render" and len(sys.argv) == 6 and sys.argv[5] == "serve":
        render(sys.argv[2], cfg, sys.argv[4], True)
    elif sys.argv[1] == "mc":
        mc(sys.argv[2], cfg)
    else:
        sys.stderr.write("usage: volume_peer.py render RAW JSON OUT [serve] | mc RAW JSON\n")
        return 2
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
