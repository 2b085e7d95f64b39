#!/usr/bin/env python3
"""Volume-rendering benchmark: samrvis's vtkSAMRVolumeMapper against VTK 9.1's resample route.

For every shared data set (../shared/data) one view (vtkRenderer.ResetCamera on the domain
bounds, Azimuth 30, Elevation 20), one transfer function (a vtkColorTransferFunction ramp
from blue to yellow and a vtkPiecewiseFunction opacity ramp 0 -> 1 over the range; scalar
opacity unit distance = domain diagonal / 20; trilinear interpolation) and a 512 x 512 image,
the routes

  samrvis fixed       vtkSAMRVolumeMapper.RenderImage, fixed steps (default sample distance)
  samrvis adaptive    the same with Adaptive on (default tolerance 3e-3)
  samrvis LOD 1 px    the same as fixed with LODPixelThreshold 1
  samrvis 2x-8x step  the same as fixed with 2, 4 and 8 times the default sample distance (the
                      first-image comparison at equal error picks, per data set, the fastest
                      samrvis route whose error is no larger than VTK's)
  reference           samrvis fixed with SampleDistance = 1/4 of the default
                      (the full-resolution reference image)
  VTK N^3             vtkAMRResampleFilter to N^3 samples (point data, TransferToNodes on),
                      then vtkFixedPointVolumeRayCastMapper in an offscreen 512^2
                      vtkRenderWindow (N = 128, 256)
  flat                samrvis on a one-level, one-block vtkOverlappingAMR made of the
                      vtkAMRResampleFilter output with TransferToNodes off (cell data) on
                      the finest level's grid over the domain: the issue's "flat uniform
                      raycaster of your own on the finest-level grid", at the same sample
                      distance as the hierarchy's finest level (half its spacing); axes
                      with more than FLAT_CAP finest cells (Enzo: 2048) are capped there
  cost                samrvis fixed and flat in one process, their frames interleaved
                      (COST_ROUNDS rounds, the best frame of each): the cost-per-sample
                      comparison without the noise of measuring in two processes

are measured:

* time to first image: for samrvis the first RenderImage call on a fresh mapper (hierarchy
  conversion, kd-tree build and the frame); for VTK the resample plus the first
  vtkRenderWindow.Render; reading the file is not timed for either; the best of
  FIRST_REPEAT fresh pipelines (for VTK at N <= FIRST_REPEAT_MAX_N; 256³ runs once);
* time per frame: the best of 3 further frames of the same view;
* field evaluations of the frame (samrvis: GetLastEvaluations) and time per evaluation;
* image error against the reference: RMSE over R, G, B (0..255, composited over black) and
  PSNR = 20 log10(255 / RMSE); samrvis images are composited from their straight alpha,
  VTK's grabbed with vtkWindowToImageFilter from a black background;
* samrvis's memory (GetLastHierarchyBytes, GetLastAccelerationBytes, GetLastResampledBytes):
  the rendered array as converted, the acceleration structures kept across frames (kd trees,
  vertex tables) and the cached C0 resampling of cell data rendered with linear
  interpolation; also the input vtkOverlappingAMR's GetActualMemorySize (all arrays read);
* peak memory: resource.getrusage(RUSAGE_SELF).ru_maxrss of the route's process, in MiB
  (including the Python interpreter, VTK and the hierarchy as read), and the same just after
  reading, so that the route's own share shows. Linux carries the forking parent's peak
  into the child's ru_maxrss across exec, so the parent keeps small (the children's console
  output goes to a file) and the child cross-checks with VmHWM of /proc/self/status.

vtkFixedPointVolumeRayCastMapper gets AutoAdjustSampleDistances off and a sample distance of
half the resampled grid spacing, the same rule samrvis uses by default for level 0 (its own
default, 1 world unit with automatic adjustment, would sample the unit-sized domains a few
times per ray).

Every (data set, route) runs in a child process (this script with --child), so that peaks
of memory do not mix, a crash of a filter is reported as such, and no route profits from
another's caches. The child writes its numbers as JSON and its image as raw RGB bytes into a
scratch folder; the parent compares the images and prints the Markdown section for
docs/benchmarks.md on stdout (progress on stderr); --append also appends it to that file.

Run from the repository root:

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a /usr/bin/python3 tools/bench_render.py
"""

import argparse
import datetime
import json
import math
import os
import pathlib
import re
import resource
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT_DATA = ROOT / ".." / "shared" / "data"
DOC = ROOT / "docs" / "benchmarks.md"

SIZE = 512
# Most cells per axis of the flat route's grid (Enzo's finest level is 2048³).
FLAT_CAP = 128
REPEAT = 7
# Rounds of the interleaved cost-per-sample route (one frame of each pipeline per round).
COST_ROUNDS = 15
# Fresh pipelines per first-image measurement (the best counts): samrvis always, VTK for
# N <= FIRST_REPEAT_MAX_N (a 256³ resample takes 20-30 s; its ratios are in the hundreds).
FIRST_REPEAT = 3
FIRST_REPEAT_MAX_N = 128
CHILD_TIMEOUT_S = 900
AZIMUTH, ELEVATION = 30.0, 20.0

# key: (label, path below the data folder, array, transfer-function range or None: the
# array's range over all blocks)
DATASETS = {
    "enzo": ("Enzo moving7 DD0010", "enzo_moving7/DD0010/moving7_0010.hierarchy", "Temperature",
             (100.0, 10000.0)),
    "amrex": ("AMReX advection plt00030", "amrex_advection_amrcore_3d/plt00030", "phi", None),
    "chombo": ("Chombo 3-D", "chombo3d/chombo3d_v1.1.vthb", "phi", None),
    "synthetic": ("VTK HierarchicalBox (synthetic)",
                  "vtk_hierarchicalbox_synthetic/HierarchicalBoxDataset.v1.1.vthb", "TestX", None),
}

# key: label. The reference comes first: the others are compared with it.
ROUTES = {
    "reference": "samrvis reference (¼ sample distance)",
    "samrvis_fixed": "samrvis fixed",
    "samrvis_adaptive": "samrvis adaptive",
    "samrvis_lod": "samrvis fixed, LOD 1 px",
    "samrvis_step2": "samrvis fixed, 2× sample distance",
    "samrvis_step4": "samrvis fixed, 4× sample distance",
    "samrvis_step8": "samrvis fixed, 8× sample distance",
    "vtk_128": "VTK resample 128³ + FixedPoint",
    "vtk_256": "VTK resample 256³ + FixedPoint",
    "flat": "samrvis flat (finest-level grid, one level)",
    "cost": "samrvis fixed and flat in one process, frames interleaved",
}


def _vtk():
    import vtkmodules.all as vtk

    return vtk


# --------------------------------------------------------------------------- scene


def load(data, key):
    """The reader (all levels, all arrays), its hierarchy, the array and its TF range."""
    from samrvis import cli
    _, rel, array, tf_range = DATASETS[key]
    reader = cli.open_reader(str(pathlib.Path(data) / rel))
    amr = reader.GetOutputDataObject(0)
    if tf_range is None:
        tf_range = cli._array_range(amr, array)
    return reader, amr, array, tf_range


def domain_bounds(amr):
    b = [0.0] * 6
    amr.GetBounds(b)
    return b


def volume_property(bounds, tf_range):
    vtk = _vtk()
    lo, hi = tf_range
    colour = vtk.vtkColorTransferFunction()
    colour.AddRGBPoint(lo, 0.1, 0.2, 1.0)
    colour.AddRGBPoint(hi, 1.0, 0.9, 0.1)
    opacity = vtk.vtkPiecewiseFunction()
    opacity.AddPoint(lo, 0.0)
    opacity.AddPoint(hi, 1.0)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetInterpolationTypeToLinear()
    diag = math.sqrt(sum((bounds[2 * a + 1] - bounds[2 * a]) ** 2 for a in range(3)))
    prop.SetScalarOpacityUnitDistance(diag / 20.0)
    return prop


def setup_renderer(volume, bounds):
    """A black renderer holding `volume`, looking at `bounds` the benchmark's way."""
    vtk = _vtk()
    ren = vtk.vtkRenderer()
    ren.SetBackground(0.0, 0.0, 0.0)
    ren.AddVolume(volume)
    ren.ResetCamera(bounds)
    cam = ren.GetActiveCamera()
    cam.Azimuth(AZIMUTH)
    cam.Elevation(ELEVATION)
    cam.OrthogonalizeViewUp()
    ren.ResetCameraClippingRange(bounds)
    return ren


def rgba_over_black(image):
    """RGB bytes of a straight-alpha RGBA vtkImageData composited over black."""
    rgba = bytes(memoryview(image.GetPointData().GetScalars()))
    out = bytearray(len(rgba) // 4 * 3)
    r, g, b, a = rgba[0::4], rgba[1::4], rgba[2::4], rgba[3::4]
    out[0::3] = bytes((c * w + 127) // 255 for c, w in zip(r, a))
    out[1::3] = bytes((c * w + 127) // 255 for c, w in zip(g, a))
    out[2::3] = bytes((c * w + 127) // 255 for c, w in zip(b, a))
    return bytes(out)


def maxrss_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def vmhwm_mib():
    """Peak resident set of this address space (/proc/self/status VmHWM), or None."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def resample(amr, samples, to_nodes):
    """vtkAMRResampleFilter of `amr` to samples = (nx, ny, nz) points over the domain:
    (grid, seconds)."""
    vtk = _vtk()
    b = domain_bounds(amr)
    flt = vtk.vtkAMRResampleFilter()
    flt.SetInputData(amr)
    flt.SetNumberOfSamples(*samples)
    flt.SetMin(b[0], b[2], b[4])
    flt.SetMax(b[1], b[3], b[5])
    flt.SetDemandDrivenMode(0)
    flt.SetTransferToNodes(1 if to_nodes else 0)
    t0 = time.perf_counter()
    flt.Update()
    seconds = time.perf_counter() - t0
    out = flt.GetOutput()
    grid = out.GetBlock(0) if out is not None and out.GetNumberOfBlocks() > 0 else None
    if grid is None:
        raise RuntimeError("vtkAMRResampleFilter produced no block 0")
    return grid, seconds


# --------------------------------------------------------------------------- routes


def samrvis_pipeline(ctx, amr_input, configure):
    """A fresh vtkSAMRVolumeMapper on `amr_input` (an algorithm), set up by `configure`, and a
    function rendering one frame of the benchmark's view into the returned vtkImageData."""
    import samrvis

    vtk = _vtk()
    mapper = samrvis.vtkSAMRVolumeMapper()
    mapper.SetInputConnection(amr_input.GetOutputPort())
    mapper.SelectScalarArray(ctx["array"])
    configure(mapper)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(volume_property(ctx["bounds"], ctx["tf_range"]))
    ren = setup_renderer(volume, ctx["bounds"])
    cam = ren.GetActiveCamera()
    image = vtk.vtkImageData()

    def frame():
        if not mapper.RenderImage(cam, volume, SIZE, SIZE, image):
            raise RuntimeError("RenderImage failed")
        return image

    return mapper, frame


def producer_of(amr):
    vtk = _vtk()
    producer = vtk.vtkTrivialProducer()
    producer.SetOutput(amr)
    return producer


def run_samrvis(ctx, amr_input, configure):
    """Fresh vtkSAMRVolumeMapper on `amr_input` (a reader port or a data object); the first
    image is the best of FIRST_REPEAT fresh mappers, the frames those of the last."""
    vtk = _vtk()
    if not isinstance(amr_input, vtk.vtkAlgorithm):
        amr_input = producer_of(amr_input)
    first = math.inf
    for _ in range(FIRST_REPEAT):
        mapper, frame = samrvis_pipeline(ctx, amr_input, configure)
        t0 = time.perf_counter()
        image = frame()
        first = min(first, time.perf_counter() - t0)
    frames = []
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        frame()
        frames.append(time.perf_counter() - t0)
    return {
        "first": first,
        "frame": min(frames),
        "evaluations": int(mapper.GetLastEvaluations()),
        "sample_distance": mapper.GetSampleDistance(),
        "hierarchy_bytes": int(mapper.GetLastHierarchyBytes()),
        "acceleration_bytes": int(mapper.GetLastAccelerationBytes()),
        "resampled_bytes": int(mapper.GetLastResampledBytes()),
    }, rgba_over_black(image)


def route_samrvis(ctx, kind):
    h = [0.0] * 3
    ctx["amr"].GetSpacing(0, h)
    default_step = 0.5 * min(h)

    def configure(m):
        if kind == "reference":
            m.SetSampleDistance(0.25 * default_step)
        elif kind == "samrvis_adaptive":
            m.SetAdaptive(True)
        elif kind == "samrvis_lod":
            m.SetLODPixelThreshold(1.0)
        elif kind.startswith("samrvis_step"):
            m.SetSampleDistance(float(kind[len("samrvis_step"):]) * default_step)

    return run_samrvis(ctx, ctx["reader"], configure)


def route_vtk(ctx, n):
    """The best of FIRST_REPEAT (N <= FIRST_REPEAT_MAX_N) or one fresh resample + mapper."""
    best = None
    for _ in range(FIRST_REPEAT if n <= FIRST_REPEAT_MAX_N else 1):
        result, rgb = route_vtk_once(ctx, n)
        if best is None or result["first"] < best[0]["first"]:
            best = (result, rgb)
    return best


def route_vtk_once(ctx, n):
    vtk = _vtk()
    grid, t_resample = resample(ctx["amr"], (n, n, n), to_nodes=True)
    array = ctx["array"]
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(grid)
    if grid.GetPointData().GetArray(array) is not None:
        mapper.SetScalarModeToUsePointFieldData()
        data = "point"
    else:
        mapper.SetScalarModeToUseCellFieldData()
        data = "cell"
    mapper.SelectScalarArray(array)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetSampleDistance(0.5 * min(grid.GetSpacing()))
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(volume_property(ctx["bounds"], ctx["tf_range"]))
    ren = setup_renderer(volume, ctx["bounds"])
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(SIZE, SIZE)
    win.AddRenderer(ren)
    t0 = time.perf_counter()
    win.Render()
    first_render = time.perf_counter() - t0
    frames = []
    for _ in range(REPEAT):
        win.Modified()
        t0 = time.perf_counter()
        win.Render()
        frames.append(time.perf_counter() - t0)
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()
    grab.Update()
    rgb = bytes(memoryview(grab.GetOutput().GetPointData().GetScalars()))
    return {
        "first": t_resample + first_render,
        "resample": t_resample,
        "frame": min(frames),
        "dims": list(grid.GetDimensions()),
        "data": data,
    }, rgb


def finest_cells(amr, cap):
    """Cells per axis of the finest level's grid over the domain, each at most `cap`."""
    b = domain_bounds(amr)
    h = [0.0] * 3
    amr.GetSpacing(amr.GetNumberOfLevels() - 1, h)
    return [min(cap, max(1, round((b[2 * a + 1] - b[2 * a]) / h[a]))) for a in range(3)]


def flat_input(ctx):
    """The hierarchy resampled to its finest level's grid (cell data; at most FLAT_CAP cells
    per axis) as a one-level vtkOverlappingAMR, with the resample's time, grid dimensions and
    data association."""
    vtk = _vtk()
    cells = finest_cells(ctx["amr"], FLAT_CAP)
    grid, t_resample = resample(ctx["amr"], [c + 1 for c in cells], to_nodes=False)
    array = ctx["array"]
    src = grid.GetCellData().GetArray(array)
    where = "cell"
    if src is None:
        src = grid.GetPointData().GetArray(array)
        where = "point"
    if src is None:
        raise RuntimeError(f"resampled grid has no array {array}")
    # Only the benchmarked array: no vtkGhostType blanking from the resampler.
    clean = vtk.vtkUniformGrid()
    clean.SetOrigin(grid.GetOrigin())
    clean.SetSpacing(grid.GetSpacing())
    clean.SetDimensions(grid.GetDimensions())
    (clean.GetCellData() if where == "cell" else clean.GetPointData()).AddArray(src)
    dims = grid.GetDimensions()
    hi = [d - 2 for d in dims]  # last cell index
    flat = vtk.vtkOverlappingAMR()
    flat.Initialize(1, [1])
    flat.SetOrigin(grid.GetOrigin())
    flat.SetSpacing(0, grid.GetSpacing())
    flat.SetGridDescription(vtk.VTK_XYZ_GRID)
    flat.SetAMRBox(0, 0, vtk.vtkAMRBox([0, 0, 0], hi))
    flat.SetDataSet(0, 0, clean)
    return flat, t_resample, list(dims), where


def route_flat(ctx):
    """samrvis on the one-level vtkOverlappingAMR of flat_input."""
    flat, t_resample, dims, where = flat_input(ctx)
    result, rgb = run_samrvis(ctx, flat, lambda m: None)
    result.update({"resample": t_resample, "dims": dims, "data": where})
    return result, rgb


def route_cost(ctx):
    """The cost per sample of the hierarchy (fixed steps) and of the flat level in one process:
    COST_ROUNDS rounds, each rendering one frame of either, the best frame of each counting,
    so that load from other work on the machine hits both alike (the separate routes run in
    different processes at different moments)."""
    flat, t_resample, dims, where = flat_input(ctx)
    pipes = [samrvis_pipeline(ctx, ctx["reader"], lambda m: None),
             samrvis_pipeline(ctx, producer_of(flat), lambda m: None)]
    t0 = time.perf_counter()
    image = pipes[0][1]()
    first = time.perf_counter() - t0
    pipes[1][1]()
    best = [math.inf, math.inf]
    for _ in range(COST_ROUNDS):
        for k, (_, frame) in enumerate(pipes):
            t0 = time.perf_counter()
            frame()
            best[k] = min(best[k], time.perf_counter() - t0)
    (mapper, _), (flat_mapper, _) = pipes
    return {
        "first": first,
        "frame": best[0],
        "evaluations": int(mapper.GetLastEvaluations()),
        "flat_frame": best[1],
        "flat_evaluations": int(flat_mapper.GetLastEvaluations()),
        "resample": t_resample, "dims": dims, "data": where,
    }, rgba_over_black(image)


def child(args):
    """One (data set, route): writes <scratch>/<dataset>_<route>.json and .rgb."""
    reader, amr, array, tf_range = load(args.data, args.dataset)
    ctx = {"reader": reader, "amr": amr, "array": array, "tf_range": tf_range,
           "bounds": domain_bounds(amr)}
    rss_read = maxrss_mib()
    route = args.route
    if route.startswith("vtk_"):
        result, rgb = route_vtk(ctx, int(route.split("_")[1]))
    elif route == "flat":
        result, rgb = route_flat(ctx)
    elif route == "cost":
        result, rgb = route_cost(ctx)
    else:
        result, rgb = route_samrvis(ctx, route)
    result.update({"input_bytes": 1024 * amr.GetActualMemorySize(), "rss_read": rss_read, "rss_peak": maxrss_mib(), "hwm_peak": vmhwm_mib(), "tf_range": list(tf_range),
                   "levels": amr.GetNumberOfLevels(),
                   "blocks": sum(amr.GetNumberOfDataSets(l) for l in range(amr.GetNumberOfLevels()))})
    stem = pathlib.Path(args.scratch) / f"{args.dataset}_{route}"
    stem.with_suffix(".rgb").write_bytes(rgb)
    stem.with_suffix(".json").write_text(json.dumps(result))


# --------------------------------------------------------------------------- report


def run_child(args, dataset, route):
    cmd = [sys.executable, os.path.abspath(__file__), "--child", dataset, route,
           "--data", str(args.data), "--scratch", args.scratch]
    stem = pathlib.Path(args.scratch) / f"{dataset}_{route}"
    # The console output goes to a file, not into this process: vtkAMRResampleFilter with
    # TransferToNodes off prints a warning per cell (tens of MB), and this process's peak
    # memory must stay small (Linux carries it into the child's ru_maxrss across exec).
    log_path = stem.with_suffix(".log")
    try:
        with open(log_path, "w") as log:
            p = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, timeout=CHILD_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return {"failed": f"timed out after {CHILD_TIMEOUT_S} s"}, None
    stats, warnings, last = {}, {}, ""
    with open(log_path, errors="replace") as log:
        for line in log:
            line = line.strip()
            if not line:
                continue
            last = line
            if line.startswith("WARNING"):
                warnings[line] = warnings.get(line, 0) + 1
            m = re.search(r"Number Of Failed Points:\s*(\d+)", line)
            if m:
                stats["failed_points"] = int(m.group(1))
            m = re.search(r"Requested Max Level = (\d+)", line)
            if m:
                stats["resample_max_level"] = int(m.group(1))
    log_path.unlink()
    if p.returncode != 0 or not stem.with_suffix(".json").exists():
        why = (f"crashed ({signal.Signals(-p.returncode).name})" if p.returncode < 0
               else f"failed (exit {p.returncode})")
        return {"failed": why, "stderr": last[:200]}, None
    result = json.loads(stem.with_suffix(".json").read_text())
    result.update(stats)
    result["warnings"] = warnings
    return result, stem.with_suffix(".rgb").read_bytes()


def image_error(rgb, ref):
    """(RMSE over R, G, B in 0..255, PSNR in dB) of `rgb` against `ref`."""
    if ref is None or rgb is None or len(rgb) != len(ref):
        return None
    sq = sum((a - b) * (a - b) for a, b in zip(rgb, ref))
    rmse = math.sqrt(sq / len(ref))
    psnr = math.inf if rmse == 0 else 20.0 * math.log10(255.0 / rmse)
    return rmse, psnr


def fmt_s(x):
    return f"{x:.3g}"


def fmt_int(x):
    return f"{x:,}".replace(",", " ")


def report(args, results):
    """The Markdown section and the list of targets."""
    shown = {k: v for k, v in DATASETS.items() if k in args.datasets}
    out = []
    cmd = ("PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a "
           "/usr/bin/python3 tools/bench_render.py")
    out.append("## Volume rendering\n")
    out.append(f"Command (from the repository root; {datetime.date.today().isoformat()}):\n")
    out.append(f"    {cmd}\n")
    out.append(
        "2-core machine shared with other work: times ±30%. Software OpenGL (Mesa under xvfb), "
        "no GPU. One view per data set (ResetCamera on the domain bounds, azimuth 30, "
        "elevation 20), 512 × 512, the same transfer function for every route (colour ramp "
        "blue → yellow, opacity ramp 0 → 1 over the range, trilinear interpolation, scalar "
        "opacity unit distance = domain diagonal / 20). Every route runs in its own process; "
        "reading is not timed. First image: samrvis = first RenderImage on a fresh mapper "
        "(conversion + kd build + frame); VTK = vtkAMRResampleFilter + first Render of a "
        "vtkFixedPointVolumeRayCastMapper (sample distance half the grid spacing, automatic "
        f"adjustment off); both the best of {FIRST_REPEAT} fresh pipelines (VTK at N ≤ "
        f"{FIRST_REPEAT_MAX_N}; 256³ once). Frame: best of {REPEAT} further frames. "
        "Error: RMSE over R, G, B "
        "(0..255, over black) against the samrvis reference (fixed steps at ¼ of the default "
        "sample distance), and PSNR. Peak: ru_maxrss of the route's process (interpreter, "
        "VTK and the hierarchy as read included; checked against /proc VmHWM, noted where they "
        "differ by > 5 %); after read: the same before the route ran. "
        "samrvis runs on both cores, VTK's ray caster multithreaded too, the resample "
        "serially.\n")
    out.append("| data set | route | first image (s) | frame (s) | evaluations | ns / evaluation "
               "| RMSE | PSNR (dB) | peak MiB | after read MiB | notes |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for ds, (ds_label, _, array, _) in shown.items():
        ref = results.get((ds, "reference"), ({}, None))[1]
        for route, label in ROUTES.items():
            r, rgb = results.get((ds, route), ({"failed": "not run"}, None))
            name = f"{ds_label} `{array}`"
            if "failed" in r:
                why = r["failed"] + (f": `{r['stderr']}`" if r.get("stderr") else "")
                out.append(f"| {name} | {label} | {why} |" + " |" * 8)
                continue
            err = image_error(rgb, ref) if route != "reference" else None
            evals = r.get("evaluations")
            notes = []
            if "resample" in r:
                notes.append(f"resample {fmt_s(r['resample'])} s, grid of {'×'.join(map(str, r['dims']))} "
                             f"points, {r['data']} data")
            if "failed_points" in r:
                notes.append(f"{fmt_int(r['failed_points'])} failed points")
            hwm = r.get("hwm_peak")
            if hwm is not None and abs(hwm - r["rss_peak"]) > 0.05 * hwm:
                notes.append(f"VmHWM {hwm:.0f} MiB")
            for text, count in r.get("warnings", {}).items():
                notes.append(f"{fmt_int(count)} × “{text}”")
            if "resample_max_level" in r:
                notes.append(f"resampler's max level {r['resample_max_level']} "
                             f"(hierarchy: {r['levels']} levels)")
            out.append(
                f"| {name} | {label} | {fmt_s(r['first'])} | {fmt_s(r['frame'])} "
                f"| {fmt_int(evals) if evals else '—'} "
                f"| {fmt_s(1e9 * r['frame'] / evals) if evals else '—'} "
                f"| {'—' if err is None else f'{err[0]:.2f}'} "
                f"| {'—' if err is None else ('∞' if math.isinf(err[1]) else f'{err[1]:.1f}')} "
                f"| {r['rss_peak']:.0f} | {r['rss_read']:.0f} | {'; '.join(notes)} |")
    out.append("")

    # Adaptive against fixed.
    out.append("Adaptive integration against fixed steps (evaluations of the frame; a negative "
               "reduction means more evaluations than fixed steps):\n")
    out.append("| data set | fixed | adaptive | reduction | fixed frame (s) | adaptive frame (s) |")
    out.append("|---|---|---|---|---|---|")
    for ds, (ds_label, _, array, _) in shown.items():
        f = results.get((ds, "samrvis_fixed"), ({}, None))[0]
        a = results.get((ds, "samrvis_adaptive"), ({}, None))[0]
        if "evaluations" not in f or "evaluations" not in a:
            out.append(f"| {ds_label} `{array}` | n/a | | | | |")
            continue
        red = 100.0 * (1.0 - a["evaluations"] / f["evaluations"])
        out.append(f"| {ds_label} `{array}` | {fmt_int(f['evaluations'])} | {fmt_int(a['evaluations'])} "
                   f"| {red:+.1f} % | {fmt_s(f['frame'])} | {fmt_s(a['frame'])} |")
    out.append("")

    # Memory of samrvis's own structures.
    out.append("samrvis's memory after the fixed-step frame (bytes; the acceleration structures "
               "are the kd trees and the render cache's vertex tables, kept across frames; the "
               "resampling is the cached C0 vertex field for linear interpolation of cell data, "
               "a second representation of the field rather than an index; per frame a LOD cut "
               "of one byte per kd node and the per-level transfer tables come and go):\n")
    out.append("| data set | rendered array | input vtkOverlappingAMR (all arrays read) "
               "| acceleration structures | ÷ array | ÷ input | C0 resampling | ÷ array |")
    out.append("|---|---|---|---|---|---|---|---|")
    accel = []
    for ds, (ds_label, _, array, _) in shown.items():
        f = results.get((ds, "samrvis_fixed"), ({}, None))[0]
        if not f.get("hierarchy_bytes"):
            out.append(f"| {ds_label} `{array}` | n/a |" + " |" * 6)
            continue
        hb, ab, rb, ib = (f["hierarchy_bytes"], f["acceleration_bytes"], f["resampled_bytes"],
                          f["input_bytes"])
        accel.append((ds_label, ab / hb, ab / ib))
        out.append(f"| {ds_label} `{array}` | {fmt_int(hb)} | {fmt_int(ib)} | {fmt_int(ab)} "
                   f"| {ab / hb:.3f} | {ab / ib:.3f} | {fmt_int(rb)} | {rb / hb:.2f} |")
    out.append("")

    # First image at equal or better error: every samrvis route against every VTK N.
    out.append("Time to first image at equal or better error (per data set and VTK N: the "
               "fastest samrvis route, by first image, whose RMSE against the reference is no "
               "larger than VTK's):\n")
    out.append("| data set | VTK route | VTK first image (s) | VTK RMSE | samrvis route "
               "| first image (s) | RMSE | speed-up |")
    out.append("|---|---|---|---|---|---|---|---|")
    equal_error = []
    for ds, (ds_label, _, array, _) in shown.items():
        ref = results.get((ds, "reference"), ({}, None))[1]
        for n in (128, 256):
            v, vrgb = results.get((ds, f"vtk_{n}"), ({}, None))
            ev = image_error(vrgb, ref)
            if "first" not in v or ev is None:
                continue
            best = None
            for route in ROUTES:
                if not route.startswith("samrvis_"):
                    continue
                s_, srgb = results.get((ds, route), ({}, None))
                es = image_error(srgb, ref)
                if "first" in s_ and es is not None and es[0] <= ev[0]:
                    if best is None or s_["first"] < best[1]["first"]:
                        best = (route, s_, es)
            if best is None:
                out.append(f"| {ds_label} `{array}` | {ROUTES[f'vtk_{n}']} | {fmt_s(v['first'])} "
                           f"| {ev[0]:.2f} | none with error ≤ VTK's | | | |")
                continue
            speed = v["first"] / best[1]["first"]
            equal_error.append((ds_label, n, speed))
            out.append(f"| {ds_label} `{array}` | {ROUTES[f'vtk_{n}']} | {fmt_s(v['first'])} "
                       f"| {ev[0]:.2f} | {ROUTES[best[0]]} | {fmt_s(best[1]['first'])} "
                       f"| {best[2][0]:.2f} | {speed:.1f}× |")
    out.append("")

    # Cost per sample: hierarchy against flat.
    out.append("Cost per sample, hierarchy against one flat level (samrvis fixed steps on the "
               "hierarchy; samrvis fixed steps on a one-level vtkOverlappingAMR built from "
               f"vtkAMRResampleFilter to the finest level's grid, at most {FLAT_CAP} cells per "
               "axis, with TransferToNodes off; grids in the notes above). From the interleaved "
               f"route where it ran (best of {COST_ROUNDS} frames of each, alternating, in one "
               "process), else from the fixed and flat routes' own processes:\n")
    out.append("| data set | hierarchy ns / sample | flat ns / sample | ratio |")
    out.append("|---|---|---|---|")
    ratios = []
    for ds, (ds_label, _, array, _) in shown.items():
        c = results.get((ds, "cost"), ({}, None))[0]
        if c.get("evaluations") and c.get("flat_evaluations"):
            # One process, frames interleaved: the steadier measurement.
            f = {"frame": c["frame"], "evaluations": c["evaluations"]}
            u = {"frame": c["flat_frame"], "evaluations": c["flat_evaluations"]}
        else:
            f = results.get((ds, "samrvis_fixed"), ({}, None))[0]
            u = results.get((ds, "flat"), ({}, None))[0]
        if not f.get("evaluations") or not u.get("evaluations"):
            out.append(f"| {ds_label} `{array}` | n/a | | |")
            continue
        cf = f["frame"] / f["evaluations"]
        cu = u["frame"] / u["evaluations"]
        ratios.append((ds_label, cf / cu))
        out.append(f"| {ds_label} `{array}` | {fmt_s(1e9 * cf)} | {fmt_s(1e9 * cu)} | {cf / cu:.2f} |")
    out.append("")

    # Targets.
    out.append("Targets:\n")
    frames = [(DATASETS[ds][0], r[0]["frame"]) for (ds, route), r in results.items()
              if route == "samrvis_fixed" and "frame" in r[0]]
    worst = max(frames, key=lambda x: x[1]) if frames else None
    met = worst is not None and worst[1] <= 0.25
    out.append(f"* 512² full-fidelity frame (samrvis fixed, default steps) ≤ 0.25 s: "
               + ("n/a (the samrvis_fixed route did not run)" if worst is None else
                  f"{'met' if met else 'not met'} (slowest {fmt_s(worst[1])} s, {worst[0]})") + ".")
    if equal_error:
        # Per data set the least favourable VTK N (the fastest VTK route).
        parts, all_ok = [], True
        for ds_label in dict.fromkeys(x[0] for x in equal_error):
            worst = min((x for x in equal_error if x[0] == ds_label), key=lambda x: x[2])
            all_ok &= worst[2] >= 50.0
            parts.append(f"{ds_label}: {worst[2]:.1f}× vs VTK {worst[1]}³")
        out.append(f"* Time to first image ≥ 50× better than VTK at equal or better error: "
                   f"{'met' if all_ok else 'not met'} ({'; '.join(parts)}).")
    else:
        out.append("* Time to first image ≥ 50× better than VTK at equal or better error: n/a.")
    if accel:
        ok = all(x[1] <= 0.3 for x in accel)
        out.append(f"* Acceleration structures ≤ 0.3× the hierarchy's bytes: {'met' if ok else 'not met'} "
                   "against the rendered array ("
                   + "; ".join(f"{l}: {x:.3f}" for l, x, _ in accel) + "); against the input "
                   "vtkOverlappingAMR: " + "; ".join(f"{l}: {y:.3f}" for l, _, y in accel) + ".")
    if ratios:
        ok = all(x[1] <= 1.5 for x in ratios)
        out.append(f"* Cost per sample ≤ 1.5× flat: {'met' if ok else 'not met'} ("
                   + "; ".join(f"{l}: {x:.2f}" for l, x in ratios) + ").")
    else:
        out.append("* Cost per sample ≤ 1.5× flat: n/a.")
    out.append("")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=pathlib.Path, default=DEFAULT_DATA.resolve())
    ap.add_argument("--datasets", nargs="*", choices=list(DATASETS), default=list(DATASETS))
    ap.add_argument("--routes", nargs="*", choices=list(ROUTES), default=list(ROUTES))
    ap.add_argument("--append", action="store_true", help=f"append the section to {DOC}")
    ap.add_argument("--child", nargs=2, metavar=("DATASET", "ROUTE"), help=argparse.SUPPRESS)
    ap.add_argument("--scratch", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        args.dataset, args.route = args.child
        child(args)
        return 0
    with tempfile.TemporaryDirectory(prefix="bench_render_") as scratch:
        args.scratch = scratch
        results = {}
        for ds in args.datasets:
            for route in args.routes:
                t0 = time.perf_counter()
                results[(ds, route)] = run_child(args, ds, route)
                r = results[(ds, route)][0]
                print(f"{ds} {route}: {r.get('failed') or 'ok'} "
                      f"({time.perf_counter() - t0:.1f} s)", file=sys.stderr, flush=True)
        text = report(args, results)
    print(text)
    if args.append:
        with open(DOC, "a") as f:
            f.write("\n" + text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
