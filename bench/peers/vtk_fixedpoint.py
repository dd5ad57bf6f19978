#!/usr/bin/python3
"""vtk_fixedpoint.py -- umbra beside VTK's CPU ray caster, in one run.

Renders bench scene B1 (soft blobs over a floor plate, 256^3 uint8) and B4
(the bonsai CT, ../shared/data/bonsai/bonsai.vti) with umbra and with
vtkFixedPointVolumeRayCastMapper (Debian's python3-vtk9) at the same
settings, times both in the same run and prints the umbra/VTK time ratios,
then compares the two images.

    /usr/bin/python3 bench/peers/vtk_fixedpoint.py               # B1 and B4
    /usr/bin/python3 bench/peers/vtk_fixedpoint.py --scenes B1 --runs 9 --out /tmp/peer

What both renderers get (see bench/README.md, "VTK peer"):
  - the same voxels: `umbra_bench --dump DIR` writes B1's volume (b1.raw),
    its transfer function (b1_tf.json, ParaView colour-map JSON) and the
    render options with the camera and light umbra derives from them
    (b1_camera.json); VTK reads b1.raw, umbra renders the same volume (the
    bench generates it with the same code; the CLI reads b1.raw);
  - 512x512, orthographic, view direction, view-up and parallel scale of
    the bench's camera (elevation 30, half the bounding-box diagonal);
  - sample distance 0.5 x the smallest spacing (VTK: SetSampleDistance,
    AutoAdjustSampleDistances off, ImageSampleDistance 1), opacity unit
    distance = the smallest spacing, trilinear interpolation;
  - the same colour and opacity points (RGB interpolation);
  - phong, ambient/diffuse/specular/power 0.2/0.8/0.3/32, one directional
    light of intensity 1 at umbra's default direction (45 degrees above the
    view direction, fixed in the scene), one-sided lighting, no shadows;
  - the same thread count (mapper.SetNumberOfThreads and
    vtkMultiThreader.SetGlobalMaximumNumberOfThreads).

Timing: render only, umbra and VTK alternating (--rounds, default 3) so
that both see the same machine. umbra: the bench's own B1 / B4 "none" row
(`umbra_bench --scenes B1 --threads N --runs R`: a fresh renderer, one
warm-up, median wall time of umbra_render over R renders); the reported
figure is the median of the rounds' medians. Also, as a cross-check,
`umbra render DUMP/b1.raw --raw ... --stats` run R times on the dumped files
(each a fresh process: ms_render of a cold renderer, without set-up); its
image must be byte-identical to the bench row's. VTK: one pipeline per
scene, one warm-up render (it computes the gradients, which VTK then keeps),
then R timed renWin.Render() calls per round: the median over all of them
of the mapper's own GetTimeToDraw() (the ratio uses it) and of the wall time
of Render().

Images (in --out): SCENE_umbra.png (umbra's sRGB PNG), SCENE_vtk.png (VTK's
framebuffer as it is: VTK composites the TF colours and writes no gamma, so
its bytes are linear values), SCENE_vtk_srgb.png (those sRGB-encoded, to
compare with umbra's PNG), SCENE_umbra_linear.png (umbra's linear values
written like VTK's), SCENE_diff.png (0.5 + 2 (VTK - umbra), linear) and
SCENE_side_by_side.png (umbra | VTK | diff). The relative RMSE is
RMS(VTK - umbra) / RMS(umbra) over all pixels and channels, on linear values
(umbra's PFM clamped to [0,1], VTK's bytes / 255) and on sRGB-encoded ones.

Without python3-vtk9 (or numpy) it prints a skip message and exits 0.
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DEBIAN_PYTHON = "/usr/bin/python3"


def skip(msg):
    print("vtk_fixedpoint.py: skipped: " + msg)
    sys.exit(0)


# ------------------------------------------------------------ imports

try:
    import numpy as np
    from vtkmodules.util import numpy_support
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (OpenGL overrides)
    import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401
    from vtkmodules.vtkCommonCore import vtkMultiThreader, vtkVersion
    from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
    from vtkmodules.vtkIOImage import vtkPNGWriter
    from vtkmodules.vtkIOXML import vtkXMLImageDataReader
    from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkLight, vtkRenderer,
                                             vtkRenderWindow, vtkVolume, vtkVolumeProperty,
                                             vtkWindowToImageFilter)
    from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
except ImportError as e:
    # The pyenv python3 first on PATH has no VTK: try Debian's once.
    if (os.path.realpath(sys.executable) != os.path.realpath(DEBIAN_PYTHON) and os.path.exists(DEBIAN_PYTHON)
            and not os.environ.get("UMBRA_PEER_REEXEC")):
        os.environ["UMBRA_PEER_REEXEC"] = "1"
        os.execv(DEBIAN_PYTHON, [DEBIAN_PYTHON] + sys.argv)
    skip("python3-vtk9 / python3-numpy are not importable (%s); "
         "install them with: apt-get install -y python3-vtk9 python3-numpy xvfb, "
         "and run with /usr/bin/python3" % e)


# ----------------------------------------------------- display probe

PROBE = r"""
import vtkmodules.vtkRenderingOpenGL2
from vtkmodules.vtkRenderingCore import vtkRenderWindow, vtkRenderer
w = vtkRenderWindow(); w.SetOffScreenRendering(1); w.AddRenderer(vtkRenderer()); w.SetSize(16, 16)
w.Render()
print("ok")
"""


def ensure_display():
    """Offscreen rendering first; under Xvfb (xvfb-run) only if that fails."""
    if os.environ.get("UMBRA_PEER_XVFB"):
        return "xvfb-run"
    try:
        p = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=120)
        if p.returncode == 0 and "ok" in p.stdout:
            return "offscreen (%s)" % (os.environ.get("DISPLAY") and "DISPLAY=" + os.environ["DISPLAY"] or "no X")
    except subprocess.TimeoutExpired:
        pass
    xvfb = shutil.which("xvfb-run")
    if not xvfb:
        skip("offscreen rendering failed (no X display) and xvfb-run is not installed (apt-get install -y xvfb)")
    os.environ["UMBRA_PEER_XVFB"] = "1"
    os.execv(xvfb, [xvfb, "-a", "-s", "-screen 0 1280x1024x24", sys.executable] + sys.argv)


# --------------------------------------------------------- utilities

def loadavg():
    try:
        return "%.2f %.2f %.2f" % os.getloadavg()
    except OSError:
        return "?"


def uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "load average: " + loadavg()


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def run(cmd, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        sys.exit("vtk_fixedpoint.py: failed (%d): %s\n%s%s" % (p.returncode, " ".join(cmd), p.stdout, p.stderr))
    return p.stdout


def rad(d):
    return d * np.pi / 180.0


def umbra_camera(dims, spacing, origin, azimuth, elevation, light_elevation=45.0, light_azimuth=0.0):
    """umbra's default orthographic camera (src/camera.c, docs/NOTES.md):
    from -y looking +y with +z up, tilted by elevation about the right axis,
    turned by azimuth about +z; parallel scale = half the bounding-box
    diagonal (the box spans the voxel centres); eye 2 radii before the
    centre. Light: from the direction towards the viewer rotated up by
    light_elevation and right by light_azimuth."""
    ext = np.array([(d - 1) * s for d, s in zip(dims, spacing)], float)
    centre = np.array(origin, float) + 0.5 * ext
    radius = float(np.sqrt(np.sum(0.25 * ext * ext))) or 1.0
    el, az = rad(elevation), rad(azimuth)
    ca, sa = np.cos(az), np.sin(az)

    def turn(v):
        return np.array([ca * v[0] - sa * v[1], sa * v[0] + ca * v[1], v[2]])

    f = turn([0, np.cos(el), -np.sin(el)])
    up = turn([0, np.sin(el), np.cos(el)])
    right = turn([1, 0, 0])
    le, la = rad(light_elevation), rad(light_azimuth)
    l = np.cos(le) * (-np.cos(la) * f + np.sin(la) * right) + np.sin(le) * up
    l /= np.linalg.norm(l)
    return {"view_dir": f, "up": up, "right": right, "focal_point": centre, "radius": radius,
            "parallel_scale": radius, "light_dir": l}


def read_pfm(path):
    with open(path, "rb") as f:
        if f.readline().strip() != b"PF":
            raise ValueError("%s is not an RGB PFM" % path)
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4", count=w * h * 3)
    return data.reshape(h, w, 3)[::-1].astype(np.float64)      # rows bottom-up in the file


def srgb(x):
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def write_png(path, rgb01):
    """rgb01: HxWx3 in [0,1], row 0 the top; written as 8-bit values as they are."""
    a = np.ascontiguousarray((np.clip(rgb01, 0, 1) * 255 + 0.5).astype(np.uint8)[::-1])
    h, w, _ = a.shape
    im = vtkImageData()
    im.SetDimensions(w, h, 1)
    arr = numpy_support.numpy_to_vtk(a.reshape(-1, 3), deep=1)
    arr.SetName("rgb")
    im.GetPointData().SetScalars(arr)
    wr = vtkPNGWriter()
    wr.SetFileName(path)
    wr.SetInputData(im)
    wr.Write()


# ------------------------------------------------------------ umbra

def find_build(args):
    build = args.build or os.environ.get("BUILD_DIR") or os.path.join(ROOT, "build-bench")
    bench = os.path.join(build, "bench", "umbra_bench")
    tool = os.path.join(build, "umbra")
    if not args.no_build:
        run(["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release"])
        run(["cmake", "--build", build, "-j%d" % args.jobs, "--target", "umbra_bench", "umbra_tool"])
    for p in (bench, tool):
        if not os.access(p, os.X_OK):
            sys.exit("vtk_fixedpoint.py: %s is missing (build it, or drop --no-build)" % p)
    return bench, tool


ROW = re.compile(r"^(B\d)\s+(\S+)\s+(\d+)\s+(\d+)x(\d+)\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s+(\d+)\s")


def umbra_bench_row(bench, scene, threads, runs, size, data_dir, png_dir):
    """The bench's own row (scene B1 or B4, method none): median, min, cpu%."""
    cmd = [bench, "--scenes", scene, "--threads", str(threads), "--runs", str(runs), "--size", size,
           "--png", png_dir]
    if data_dir:
        cmd += ["--data", data_dir]
    out = run(cmd)
    for line in out.splitlines():
        if line.startswith(scene + " skipped"):
            return None, line
        m = ROW.match(line)
        if m and m.group(1) == scene and m.group(2) == "none":
            return {"median": float(m.group(7)), "min": float(m.group(8)), "cpu": int(m.group(9)),
                    "threads": int(m.group(3))}, line
    sys.exit("vtk_fixedpoint.py: no '%s none' row in the output of %s:\n%s" % (scene, " ".join(cmd), out))


def umbra_cli(tool, vol_args, tf, cam, threads, runs, out_pfm):
    """`umbra render` R times (cold renderer each): median ms_render and ms_total."""
    cmd = [tool, "render"] + vol_args + [
        "--tf", tf, "--view", "%.17g,%.17g" % (cam["azimuth"], cam["elevation"]),
        "--size", "%dx%d" % (cam["width"], cam["height"]), "--step", "%.17g" % cam["step"],
        "--shading", "phong", "--shadows", "none", "--threads", str(threads), "--stats", "--quiet",
        "-o", out_pfm]
    ms, tot = [], []
    for _ in range(runs):
        st = None
        for line in run(cmd).splitlines():
            if line.startswith("{"):
                st = json.loads(line)
        if st is None:
            sys.exit("vtk_fixedpoint.py: no --stats line from " + " ".join(cmd))
        ms.append(st["ms_render"])
        tot.append(st["ms_total"])
    run(cmd[:-1] + [out_pfm[:-4] + ".png"])
    return statistics.median(ms), statistics.median(tot), " ".join(cmd)


# -------------------------------------------------------------- VTK

def vtk_volume_raw(path, dims, spacing, origin):
    a = np.fromfile(path, dtype=np.uint8)
    if a.size != dims[0] * dims[1] * dims[2]:
        sys.exit("vtk_fixedpoint.py: %s holds %d bytes, not %dx%dx%d" % (path, a.size, *dims))
    im = vtkImageData()
    im.SetDimensions(*dims)
    im.SetSpacing(*spacing)
    im.SetOrigin(*origin)
    arr = numpy_support.numpy_to_vtk(a, deep=1, array_type=numpy_support.get_vtk_array_type(np.uint8))
    arr.SetName("scalars")
    im.GetPointData().SetScalars(arr)            # x fastest, as umbra's raw
    return im


def vtk_volume_vti(path):
    r = vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    im = r.GetOutput()
    if im.GetNumberOfPoints() == 0:
        sys.exit("vtk_fixedpoint.py: VTK read nothing from " + path)
    return im


class VtkScene:
    """One VTK pipeline: the volume through vtkFixedPointVolumeRayCastMapper
    with umbra's settings, in an offscreen render window."""

    def __init__(self, image, tf, cam, threads):
        dims, spacing = image.GetDimensions(), image.GetSpacing()
        minsp = min(spacing)
        self.threads = threads

        ctf = vtkColorTransferFunction()
        ctf.SetColorSpaceToRGB()
        pts = tf["RGBPoints"]
        for i in range(0, len(pts), 4):
            ctf.AddRGBPoint(pts[i], pts[i + 1], pts[i + 2], pts[i + 3])
        otf = vtkPiecewiseFunction()
        pts = tf["Points"]
        for i in range(0, len(pts), 4):
            otf.AddPoint(pts[i], pts[i + 1], pts[i + 2], pts[i + 3])

        prop = vtkVolumeProperty()
        prop.SetColor(ctf)
        prop.SetScalarOpacity(otf)
        prop.SetScalarOpacityUnitDistance(minsp)         # umbra's d_ref: the smallest spacing
        prop.SetInterpolationTypeToLinear()
        prop.ShadeOn()
        prop.SetAmbient(cam["ambient"])
        prop.SetDiffuse(cam["diffuse"])
        prop.SetSpecular(cam["specular"])
        prop.SetSpecularPower(cam["shininess"])

        vtkMultiThreader.SetGlobalMaximumNumberOfThreads(threads)
        mapper = self.mapper = vtkFixedPointVolumeRayCastMapper()
        mapper.SetInputData(image)
        mapper.SetBlendModeToComposite()
        mapper.AutoAdjustSampleDistancesOff()
        mapper.LockSampleDistanceToInputSpacingOff()
        mapper.SetSampleDistance(cam["step"] * minsp)
        mapper.SetInteractiveSampleDistance(cam["step"] * minsp)
        mapper.SetImageSampleDistance(1.0)
        mapper.IntermixIntersectingGeometryOff()       # nothing else in the scene
        mapper.SetNumberOfThreads(threads)

        volume = vtkVolume()
        volume.SetMapper(mapper)
        volume.SetProperty(prop)

        ren = vtkRenderer()
        ren.SetBackground(0, 0, 0)
        ren.AutomaticLightCreationOff()
        ren.TwoSidedLightingOff()                       # umbra: one-sided phong by default
        ren.AddVolume(volume)
        c = self.camera = umbra_camera(dims, spacing, image.GetOrigin(), cam["azimuth"], cam["elevation"])
        light = vtkLight()
        light.SetLightTypeToSceneLight()                # fixed in the world: umbra's light of this view
        light.SetPositional(0)
        light.SetFocalPoint(*c["focal_point"])
        light.SetPosition(*(c["focal_point"] + c["light_dir"] * 4 * c["radius"]))
        light.SetIntensity(cam["light_intensity"])
        light.SetColor(*cam["light_color"])             # diffuse and specular colour
        light.SetAmbientColor(*cam["light_color"])      # default 0,0,0: VTK would drop the ambient term
        ren.AddLight(light)

        camera = ren.GetActiveCamera()
        camera.ParallelProjectionOn()
        camera.SetFocalPoint(*c["focal_point"])
        camera.SetPosition(*(c["focal_point"] - c["view_dir"] * 2 * c["radius"]))
        camera.SetViewUp(*c["up"])
        camera.SetParallelScale(c["parallel_scale"])
        ren.ResetCameraClippingRange()

        win = self.win = vtkRenderWindow()
        win.SetOffScreenRendering(1)
        win.SetMultiSamples(0)
        win.SetSize(cam["width"], cam["height"])
        win.AddRenderer(ren)
        t = time.perf_counter()
        win.Render()                                    # warm-up: computes the gradients
        self.first_ms = (time.perf_counter() - t) * 1e3

    def time(self, runs):
        """runs timed renders: lists of Render() wall ms and mapper TimeToDraw ms, and cpu%."""
        wall, draw = [], []
        cpu0, t0 = os.times(), time.perf_counter()
        for _ in range(runs):
            t = time.perf_counter()
            self.win.Render()
            wall.append((time.perf_counter() - t) * 1e3)
            draw.append(self.mapper.GetTimeToDraw() * 1e3)
        t1, cpu1 = time.perf_counter(), os.times()
        cpu = 100 * ((cpu1.user - cpu0.user) + (cpu1.system - cpu0.system)) / ((t1 - t0) * self.threads)
        return wall, draw, cpu

    def grab(self, png_path):
        """The last frame: written as VTK's PNG, returned as HxWx3 in [0,1], row 0 the top."""
        w2i = vtkWindowToImageFilter()
        w2i.SetInput(self.win)
        w2i.SetInputBufferTypeToRGB()
        w2i.ReadFrontBufferOff()
        w2i.Update()
        out = w2i.GetOutput()
        w, h, _ = out.GetDimensions()
        rgb = numpy_support.vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, 3)[::-1] / 255.0
        wr = vtkPNGWriter()
        wr.SetFileName(png_path)
        wr.SetInputConnection(w2i.GetOutputPort())
        wr.Write()
        return rgb

    def close(self):
        self.win.Finalize()


# ------------------------------------------------------- comparison

def compare(u_lin, v_lin, outdir, name):
    """Both images as linear composite values over black in [0,1] (umbra's PFM
    clamped; VTK's 8-bit framebuffer / 255: VTK composites the TF colours as
    they are and writes no gamma, so its bytes are linear values)."""
    u = np.clip(u_lin, 0, 1)
    v = v_lin
    d = v - u
    rel_lin = float(np.sqrt(np.mean(d * d)) / np.sqrt(np.mean(u * u)))
    us, vs = srgb(u), srgb(v)
    ds = vs - us
    rel_srgb = float(np.sqrt(np.mean(ds * ds)) / np.sqrt(np.mean(us * us)))
    cover_u = np.max(u, axis=2) > 2 / 255
    cover_v = np.max(v, axis=2) > 2 / 255
    both = cover_u & cover_v
    lum = lambda x: x @ np.array([0.2126, 0.7152, 0.0722])
    stats = {
        "rel_rmse_linear": rel_lin, "rel_rmse_srgb": rel_srgb,
        "mean_umbra": float(u.mean()), "mean_vtk": float(v.mean()),
        "lum_ratio_vtk_over_umbra_on_common_pixels": float(lum(v)[both].mean() / max(lum(u)[both].mean(), 1e-12)),
        "pixels_covered_umbra": int(cover_u.sum()), "pixels_covered_vtk": int(cover_v.sum()),
        "pixels_covered_by_one_only": int((cover_u ^ cover_v).sum()),
        "frac_pixels_maxdiff_over_0.1": float((np.max(np.abs(d), axis=2) > 0.1).mean()),
    }
    write_png(os.path.join(outdir, "%s_umbra.png" % name), us)            # umbra's own look (sRGB)
    write_png(os.path.join(outdir, "%s_vtk_srgb.png" % name), vs)         # VTK's values, sRGB-encoded
    write_png(os.path.join(outdir, "%s_umbra_linear.png" % name), u)      # umbra's values, written like VTK's
    diff = np.clip(0.5 + 2 * d, 0, 1)                                      # grey 0.5 = equal; brighter: VTK brighter
    write_png(os.path.join(outdir, "%s_diff.png" % name), diff)
    gap = np.zeros((u.shape[0], 8, 3))
    write_png(os.path.join(outdir, "%s_side_by_side.png" % name),
              np.concatenate([us, gap, vs, gap, diff], axis=1))           # umbra | VTK (both sRGB) | diff
    return stats


# -------------------------------------------------------------- main

def main():
    ap = argparse.ArgumentParser(description="umbra vs VTK vtkFixedPointVolumeRayCastMapper on B1 and B4, same run")
    ap.add_argument("--scenes", default="B1,B4", help="B1, B4 or B1,B4 (default)")
    ap.add_argument("--runs", type=int, default=5, help="timed renders per renderer after one warm-up (>= 5)")
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1, help="threads for both (default: all cores)")
    ap.add_argument("--size", default="512x512", help="image size (default 512x512)")
    ap.add_argument("--out", default=None, help="folder for the dump, the images and results.json "
                    "(default: a new folder under /tmp)")
    ap.add_argument("--build", default=None, help="umbra build folder (default $BUILD_DIR or build-bench)")
    ap.add_argument("--no-build", action="store_true", help="use the build folder as it is")
    ap.add_argument("--jobs", type=int, default=2, help="parallel build jobs (default 2)")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(ROOT), "shared", "data"),
                    help="the shared data folder (for B4's bonsai.vti)")
    ap.add_argument("--rounds", type=int, default=3, help="alternate umbra and VTK this many times (default 3)")
    ap.add_argument("--no-cli", action="store_true", help="skip the umbra CLI timings (the image is still made)")
    args = ap.parse_args()
    if args.runs < 5:
        ap.error("--runs must be at least 5")
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")
    scenes = [s.strip() for s in args.scenes.split(",") if s.strip()]
    for s in scenes:
        if s not in ("B1", "B4"):
            ap.error("unknown scene %s (B1 or B4)" % s)

    display = ensure_display()
    bench, tool = find_build(args)
    out = args.out or "/tmp/umbra-vtk-peer-%d" % os.getpid()
    os.makedirs(out, exist_ok=True)

    print("# umbra vs VTK %s vtkFixedPointVolumeRayCastMapper | CPU: %s | %d cores | threads %d | %s"
          % (vtkVersion.GetVTKVersion(), cpu_model(), os.cpu_count() or 0, args.threads, display))
    print("# start: " + uptime())

    # The exact B1 data and settings, from the bench itself.
    run([bench, "--dump", out, "--size", args.size, "--threads", str(args.threads)])
    with open(os.path.join(out, "b1_camera.json")) as f:
        cam = json.load(f)
    tf_path = os.path.join(out, cam["tf"])
    with open(tf_path) as f:
        tf = json.load(f)[0]
    vinfo = cam["volume"]

    results = []
    for scene in scenes:
        if scene == "B1":
            raw = os.path.join(out, vinfo["file"])
            image = vtk_volume_raw(raw, vinfo["dims"], vinfo["spacing"], vinfo["origin"])
            vol_args = [raw, "--raw", "%d,%d,%d,uint8" % tuple(vinfo["dims"]),
                        "--spacing", "%.17g,%.17g,%.17g" % tuple(vinfo["spacing"]),
                        "--origin", "%.17g,%.17g,%.17g" % tuple(vinfo["origin"])]
        else:
            vti = os.path.join(args.data, "bonsai", "bonsai.vti")
            if not os.path.exists(vti):
                print("B4 skipped: %s does not exist" % vti)
                continue
            image = vtk_volume_vti(vti)
            vol_args = [vti]

        vs = VtkScene(image, tf, cam, args.threads)
        if scene == "B1":      # the script's camera is the one umbra used
            for k in ("view_dir", "up", "focal_point", "parallel_scale", "light_dir"):
                if not np.allclose(vs.camera[k], cam[k], atol=1e-9):
                    sys.exit("vtk_fixedpoint.py: camera mismatch in %s: %s vs %s" % (k, vs.camera[k], cam[k]))
        png_dir = os.path.join(out, "bench-png")
        os.makedirs(png_dir, exist_ok=True)
        # Alternate umbra and VTK, so both see the same machine.
        ub_rows, vt_wall, vt_draw, vt_med_draw, vt_cpu, loads = [], [], [], [], [], [loadavg()]
        for k in range(args.rounds):
            ub, ub_line = umbra_bench_row(bench, scene, args.threads, args.runs, args.size, args.data, png_dir)
            if ub is None:
                break
            ub_rows.append((ub, ub_line.rstrip()))
            loads.append(loadavg())
            wall, draw, cpu = vs.time(args.runs)
            vt_wall += wall
            vt_draw += draw
            vt_med_draw.append(statistics.median(draw))
            vt_cpu.append(cpu)
            loads.append(loadavg())
        if not ub_rows:
            print(ub_line)
            vs.close()
            continue
        v_rgb = vs.grab(os.path.join(out, "%s_vtk.png" % scene.lower()))
        vs.close()
        pfm = os.path.join(out, "%s_umbra.pfm" % scene.lower())
        cli_ms, cli_total, cli_cmd = umbra_cli(tool, vol_args, tf_path, cam, args.threads,
                                               1 if args.no_cli else args.runs, pfm)
        loads.append(loadavg())
        with open(os.path.join(png_dir, "%s_none_t%d.png" % (scene, args.threads)), "rb") as f1, \
                open(pfm[:-4] + ".png", "rb") as f2:
            same = f1.read() == f2.read()
        cmp = compare(read_pfm(pfm), v_rgb, out, scene.lower())
        u_med = statistics.median(r[0]["median"] for r in ub_rows)
        v_draw, v_wall = statistics.median(vt_draw), statistics.median(vt_wall)
        r = {"scene": scene, "threads": args.threads, "runs": args.runs, "rounds": len(ub_rows),
             "umbra_bench_median_ms": u_med,
             "umbra_bench_round_medians_ms": [x[0]["median"] for x in ub_rows],
             "umbra_bench_cpu%": [x[0]["cpu"] for x in ub_rows],
             "umbra_cli_ms_render_median": cli_ms, "umbra_cli_ms_total_median": cli_total,
             "vtk_first_render_ms": vs.first_ms,
             "vtk_render_wall_median_ms": v_wall, "vtk_render_wall_min_ms": min(vt_wall),
             "vtk_time_to_draw_median_ms": v_draw, "vtk_time_to_draw_round_medians_ms": vt_med_draw,
             "vtk_cpu%": vt_cpu, "vtk_threads": vs.mapper.GetNumberOfThreads(),
             "ratio_umbra_over_vtk": u_med / v_draw, "ratio_umbra_over_vtk_wall": u_med / v_wall,
             "loadavg": loads, "umbra_bench_rows": [x[1] for x in ub_rows], "umbra_cli": cli_cmd,
             "umbra_bench_image_equals_cli_image": same, "image": cmp}
        results.append(r)
        print("\n%s  (load average: %s)" % (scene, " | ".join(loads)))
        for (ub, line) in ub_rows:
            print("  umbra_bench row:  " + line)
        print("  umbra CLI on the same input (cold, one render per process): ms_render median %.1f, "
              "ms_total median %.1f; its image %s the bench's"
              % (cli_ms, cli_total, "is byte-identical to" if same else "DIFFERS from"))
        print("  VTK: first render %.0f ms (gradients); Render() median %.1f ms (min %.1f), mapper TimeToDraw "
              "median %.1f ms (per round %s), cpu%% %s, %d threads"
              % (vs.first_ms, v_wall, min(vt_wall), v_draw, ", ".join("%.1f" % x for x in vt_med_draw),
                 "/".join("%.0f" % x for x in vt_cpu), vs.mapper.GetNumberOfThreads()))
        print("  image: relative RMSE %.3f linear, %.3f sRGB; mean umbra %.4f, VTK %.4f; VTK/umbra luminance "
              "on common pixels %.3f; covered by one only %d px; %.1f%% of pixels differ by > 0.1"
              % (cmp["rel_rmse_linear"], cmp["rel_rmse_srgb"], cmp["mean_umbra"], cmp["mean_vtk"],
                 cmp["lum_ratio_vtk_over_umbra_on_common_pixels"], cmp["pixels_covered_by_one_only"],
                 100 * cmp["frac_pixels_maxdiff_over_0.1"]))

    print("\n# end: " + uptime())
    if results:
        print("\n| scene | threads | umbra ms (bench row) | VTK ms (TimeToDraw) | VTK ms (Render()) "
              "| umbra/VTK | umbra CLI ms_render (cold) | rel. RMSE linear | rel. RMSE sRGB |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for r in results:
            print("| %s | %d | %.1f | %.1f | %.1f | %.2f | %.1f | %.3f | %.3f |"
                  % (r["scene"], r["threads"], r["umbra_bench_median_ms"], r["vtk_time_to_draw_median_ms"],
                     r["vtk_render_wall_median_ms"], r["ratio_umbra_over_vtk"], r["umbra_cli_ms_render_median"],
                     r["image"]["rel_rmse_linear"], r["image"]["rel_rmse_srgb"]))
        print("(medians; umbra/VTK = umbra bench-row median / VTK TimeToDraw median, measured alternately in "
              "this run; relative RMSE = RMS(VTK - umbra) / RMS(umbra) over all pixels and channels)")
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump({"cpu": cpu_model(), "vtk": vtkVersion.GetVTKVersion(), "display": display,
                   "results": results}, f, indent=2)
    print("\n# images and results.json in " + out)


if __name__ == "__main__":
    main()
