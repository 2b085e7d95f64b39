"""Throughput and memory at the sizes users have (issue 18): every samrvis route and its VTK
9.1 peer on generated 10⁷- and 10⁸-cell hierarchies, each route in a fresh process.

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a /usr/bin/python3 tools/bench_scale.py \
        [--case 26M|10M|100M|26M-r4] [--routes c2p,vtk_c2p,...] [--repeat 2]

The hierarchy (built in memory with numpy, block by block): a root of R³ cells in blocks of
16³, and per level the blocks of the next finer level (ratio 2 or 4) whose centre lies within
a band around the sphere r = 0.3 about the domain centre. The band narrows slowly with the
level and each fine block is kept only if its parent block exists, so the hierarchy is
properly nested and many coarse-fine boundaries of different levels coincide: level jumps
≥ 2 between face neighbours (unrestricted). The field is f = r + 0.02 sin(20x) sin(17y)
sin(13z); cell data at the cell centres, or vertex data at the block vertices (--vertex
routes); the isovalue 0.3 lies in the refined band.

Routes (each `--child ROUTE` is a fresh process: it generates the hierarchy, then times the
route on it, the best of --repeat runs on fresh filters after one run that is not counted):

    c2p           vtkSAMRCellToPoint
    vtk_c2p       vtkCellDataToPointData per block (VTK's route; it ignores the level jumps)
    faces         vtkSAMRContour, Faces (cell data)
    smooth        vtkSAMRContour, Smooth (cell data: resampled, conforming split, reduction)
    vtk_smooth    vtkCellDataToPointData + vtkContourFilter per block, appended
    vertex        vtkSAMRContour on the vertex data
    flying_edges  vtkFlyingEdges3D on one uniform grid of about as many cells (the per-cell
                  reference of the vertex route)
    slice         vtkSAMRSlice through the centre, z normal
    render        vtkSAMRVolumeMapper.RenderImage 512², fixed steps, empty-space skipping off:
                  the best of BENCH_FRAMES (2) frames after the mapper's first
    vtk_resample  vtkAMRResampleFilter to 128³ (the first step of VTK's volume route)

Reported per route: seconds, cells per second (hierarchy cells; the uniform grid's for
flying edges), the output size, and memory: the array's bytes (f64 values: one per cell, or
per block vertex for the vertex route and flying edges' grid), the process' resident
set before the input was built (the interpreter with VTK and samrvis loaded), and its peak
(VmHWM); the peak less the interpreter's, over the array's bytes, is the figure the issue
bounds by 2.5 (the input hierarchy itself is 1×).
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

BLOCK = 16
CASES = {
    # name: (root cells per axis, levels, ratio, band half-width in root cells at level 0)
    "10M": (48, 4, 2, 2.0),  # 11.0 M cells, 2 691 blocks
    "26M": (64, 4, 2, 3.5),  # 26.0 M cells, 6 352 blocks (the size)
    "26M-r4": (32, 3, 4, 2.0),  # 26.6 M cells, 6 496 blocks, ratio 4
    "100M": (96, 4, 2, 8.0),  # 103.7 M cells, 25 328 blocks
}
ROUTES = ["c2p", "vtk_c2p", "faces", "smooth", "vtk_smooth", "vertex", "flying_edges", "slice",
          "render", "vtk_resample"]
# Routes whose peer the ratio is taken against.
PEERS = {"c2p": "vtk_c2p", "smooth": "vtk_smooth", "faces": "vtk_smooth",
         "vertex": "flying_edges"}
ISO = 0.3
# Frames of one mapper after its first, the best of which the render route reports.
FRAMES = int(os.environ.get("BENCH_FRAMES", "2"))


def field(x, y, z):
    import numpy as np

    r = np.sqrt((x - 0.5) ** 2 + (y - 0.5) ** 2 + (z - 0.5) ** 2)
    return r + 0.02 * np.sin(20 * x) * np.sin(17 * y) * np.sin(13 * z)


def layout(case):
    """Per level: spacing and the sorted block origins (in that level's cell indices)."""
    root, levels, ratio, band = CASES[case]
    n0 = root // BLOCK
    out = []
    blocks = {(i, j, k) for i in range(n0) for j in range(n0) for k in range(n0)}
    h = 1.0 / root
    for level in range(levels):
        out.append((h, sorted(blocks, key=lambda b: (b[2], b[1], b[0]))))
        if level + 1 == levels:
            break
        h /= ratio
        width = band / root * (1.0 - 0.12 * level)
        fine = set()
        for (i, j, k) in blocks:
            for d in range(ratio ** 3):
                c = (i * ratio + d % ratio, j * ratio + d // ratio % ratio, k * ratio + d // ratio ** 2)
                centre = [(c[a] + 0.5) * BLOCK * h for a in range(3)]
                r = math.sqrt(sum((x - 0.5) ** 2 for x in centre))
                if abs(r - ISO) < width + 0.87 * BLOCK * h:
                    fine.add(c)
        blocks = fine
    return out, ratio


def hierarchy(case, vertex):
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkAMRBox, vtkOverlappingAMR, vtkUniformGrid

    levels, ratio = layout(case)
    amr = vtkOverlappingAMR()
    amr.Initialize(len(levels), [len(b) for _, b in levels])
    amr.SetOrigin([0.0, 0.0, 0.0])
    samples = (np.arange(BLOCK + 1) if vertex else np.arange(BLOCK) + 0.5)
    for level, (h, blocks) in enumerate(levels):
        amr.SetSpacing(level, [h] * 3)
        amr.SetRefinementRatio(level, ratio)
        for n, b in enumerate(blocks):
            lo = [b[a] * BLOCK for a in range(3)]
            g = vtkUniformGrid()
            g.SetOrigin([lo[a] * h for a in range(3)])
            g.SetSpacing(h, h, h)
            g.SetDimensions(BLOCK + 1, BLOCK + 1, BLOCK + 1)
            zz, yy, xx = np.meshgrid(*[(lo[a] + samples) * h for a in (2, 1, 0)], indexing="ij")
            arr = numpy_to_vtk(field(xx, yy, zz).ravel(), deep=1)
            arr.SetName("f")
            (g.GetPointData() if vertex else g.GetCellData()).SetScalars(arr)
            amr.SetAMRBox(level, n, vtkAMRBox(lo, [x + BLOCK - 1 for x in lo]))
            amr.SetDataSet(level, n, g)
    amr.GenerateParentChildInformation()
    blocks = sum(len(b) for _, b in levels)
    values = blocks * (BLOCK + 1 if vertex else BLOCK) ** 3
    return amr, blocks * BLOCK ** 3, blocks, values


def uniform_grid(cells):
    """A vtkImageData of about `cells` cells over the unit cube with the field as point data."""
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData

    n = round(cells ** (1 / 3))
    h = 1.0 / n
    img = vtkImageData()
    img.SetDimensions(n + 1, n + 1, n + 1)
    img.SetSpacing(h, h, h)
    values = np.empty((n + 1) ** 3)
    c = np.arange(n + 1) * h
    plane = (n + 1) ** 2
    yy, xx = np.meshgrid(c, c, indexing="ij")
    for k in range(n + 1):  # plane by plane: no temporaries of the grid's size
        values[k * plane:(k + 1) * plane] = field(xx, yy, c[k]).ravel()
    arr = numpy_to_vtk(values, deep=0)
    arr.SetName("f")
    img.GetPointData().SetScalars(arr)
    img._keep = values
    return img, n ** 3


def status_kib(key):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    return 0


def source(amr):
    """A producer of `amr`, for the filters' input connections."""
    from vtkmodules.vtkCommonExecutionModel import vtkTrivialProducer

    p = vtkTrivialProducer()
    p.SetOutput(amr)
    return p


def route_function(route, amr, cells):
    """A function running `route` once on fresh filters, returning an output description."""
    from vtkmodules.vtkCommonDataModel import vtkDataObject

    import samrvis

    CELLS, POINTS = vtkDataObject.FIELD_ASSOCIATION_CELLS, vtkDataObject.FIELD_ASSOCIATION_POINTS
    src = source(amr)

    def contour(mode, assoc):
        def run():
            c = samrvis.vtkSAMRContour()
            c.SetInputConnection(src.GetOutputPort())
            c.SetInputArrayToProcess(0, 0, 0, assoc, "f")
            c.SetValue(0, ISO)
            c.SetMode(mode)
            c.Update()
            return f"{c.GetOutput().GetNumberOfCells()} triangles"
        return run

    if route == "c2p":
        def run():
            f = samrvis.vtkSAMRCellToPoint()
            f.SetInputConnection(src.GetOutputPort())
            f.SetInputArrayToProcess(0, 0, 0, CELLS, "f")
            f.Update()
            return f"{f.GetOutputDataObject(0).GetNumberOfPoints()} points"
        return run
    if route == "vtk_c2p":
        from vtkmodules.vtkFiltersCore import vtkCellDataToPointData

        def run():
            f = vtkCellDataToPointData()
            f.SetInputConnection(src.GetOutputPort())
            f.Update()
            return f"{f.GetOutputDataObject(0).GetNumberOfPoints()} points"
        return run
    if route == "faces":
        return contour(samrvis.vtkSAMRContour.FACES, CELLS)
    if route == "smooth":
        return contour(samrvis.vtkSAMRContour.SMOOTH, CELLS)
    if route == "vertex":
        return contour(samrvis.vtkSAMRContour.SMOOTH, POINTS)
    if route == "vtk_smooth":
        from vtkmodules.vtkFiltersCore import vtkAppendPolyData, vtkCellDataToPointData, vtkContourFilter

        def run():
            append = vtkAppendPolyData()
            for level in range(amr.GetNumberOfLevels()):
                for i in range(amr.GetNumberOfDataSets(level)):
                    c2p = vtkCellDataToPointData()
                    c2p.SetInputData(amr.GetDataSet(level, i))
                    cf = vtkContourFilter()
                    cf.SetInputConnection(c2p.GetOutputPort())
                    cf.SetInputArrayToProcess(0, 0, 0, POINTS, "f")
                    cf.SetValue(0, ISO)
                    cf.Update()
                    append.AddInputData(cf.GetOutput())
            append.Update()
            return f"{append.GetOutput().GetNumberOfCells()} triangles"
        return run
    if route == "flying_edges":
        from vtkmodules.vtkFiltersCore import vtkFlyingEdges3D

        img, _ = uniform_grid(cells)

        def run():
            f = vtkFlyingEdges3D()
            f.SetInputData(img)
            f.SetValue(0, ISO)
            f.Update()
            return f"{f.GetOutput().GetNumberOfCells()} triangles"
        return run
    if route == "slice":
        def run():
            s = samrvis.vtkSAMRSlice()
            s.SetInputConnection(src.GetOutputPort())
            s.SetInputArrayToProcess(0, 0, 0, CELLS, "f")
            s.Update()
            return f"{s.GetOutput().GetNumberOfCells()} polygons"
        return run
    if route == "render":
        return render_function(src)
    if route == "vtk_resample":
        from vtkmodules.vtkFiltersAMR import vtkAMRResampleFilter

        def run():
            f = vtkAMRResampleFilter()
            f.SetInputData(amr)
            f.SetNumberOfSamples(128, 128, 128)
            f.SetMin(0, 0, 0)
            f.SetMax(1, 1, 1)
            f.SetDemandDrivenMode(0)
            f.SetTransferToNodes(1)
            f.Update()
            return "128³ samples"
        return run
    raise SystemExit(f"unknown route {route!r} (one of {', '.join(ROUTES)})")


def render_function(src):
    from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
    from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkRenderer, vtkVolume,
                                             vtkVolumeProperty)

    import samrvis

    colour = vtkColorTransferFunction()
    colour.AddRGBPoint(0.0, 1.0, 0.9, 0.1)
    colour.AddRGBPoint(0.9, 0.1, 0.2, 1.0)
    opacity = vtkPiecewiseFunction()
    opacity.AddPoint(0.0, 0.0)
    opacity.AddPoint(0.28, 0.0)
    opacity.AddPoint(0.3, 0.8)
    opacity.AddPoint(0.32, 0.0)
    opacity.AddPoint(0.9, 0.05)
    prop = vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetInterpolationTypeToLinear()
    prop.SetScalarOpacityUnitDistance(0.05)
    state = {}

    def run():
        m = samrvis.vtkSAMRVolumeMapper()
        m.SetInputConnection(src.GetOutputPort())
        m.SelectScalarArray("f")
        m.SetEmptySpaceSkipping(False)
        vol = vtkVolume()
        vol.SetMapper(m)
        vol.SetProperty(prop)
        ren = vtkRenderer()
        ren.AddVolume(vol)
        ren.ResetCamera((0, 1, 0, 1, 0, 1))
        cam = ren.GetActiveCamera()
        cam.Azimuth(30)
        cam.Elevation(20)
        cam.OrthogonalizeViewUp()
        img = vtkImageData()
        # The first frame converts and builds the kd tree; the figure is a frame after it.
        if not m.RenderImage(cam, vol, 512, 512, img):
            raise RuntimeError("RenderImage failed")
        best = math.inf
        for _ in range(FRAMES):
            t = time.perf_counter()
            if not m.RenderImage(cam, vol, 512, 512, img):
                raise RuntimeError("RenderImage failed")
            best = min(best, time.perf_counter() - t)
        state["frame"] = best
        state["evaluations"] = m.GetLastEvaluations()
        return f"{m.GetLastEvaluations()} evaluations"
    run.state = state
    return run


def child(args):
    import numpy  # noqa: F401
    import vtkmodules.all  # noqa: F401

    import samrvis  # noqa: F401

    vertex = args.child in ("vertex",)
    empty = status_kib("VmRSS")  # the interpreter with VTK and samrvis loaded
    t = time.perf_counter()
    amr, cells, blocks, values = hierarchy(args.case, vertex)
    build = time.perf_counter() - t
    run = route_function(args.child, amr, cells)
    base = status_kib("VmRSS")
    out = run()  # warm-up (libraries, caches of the allocator)
    best = math.inf
    for _ in range(args.repeat):
        t = time.perf_counter()
        out = run()
        best = min(best, time.perf_counter() - t)
    state = getattr(run, "state", {})
    if "frame" in state:  # render: the frame after the first, not the conversion
        best = state["frame"]
    if args.child == "flying_edges":
        cells = round(cells ** (1 / 3)) ** 3
        values = (round(cells ** (1 / 3)) + 1) ** 3
    print(json.dumps({
        "route": args.child, "case": args.case, "cells": cells, "blocks": blocks,
        "seconds": best, "build_s": build, "output": out,
        "array_bytes": values * 8, "rss_empty_kib": empty, "rss_base_kib": base, "peak_kib": status_kib("VmHWM"),
        "evaluations": state.get("evaluations"),
        "threads": os.environ.get("RAYON_NUM_THREADS", str(os.cpu_count())),
    }))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--case", default="26M", choices=sorted(CASES))
    p.add_argument("--routes", default=",".join(ROUTES))
    p.add_argument("--repeat", type=int, default=2)
    p.add_argument("--child", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        return child(args)
    results = {}
    for route in args.routes.split(","):
        cmd = [sys.executable, __file__, "--case", args.case, "--repeat", str(args.repeat),
               "--child", route]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print(f"{route}: failed ({r.returncode})\n{r.stderr[-2000:]}", file=sys.stderr)
            continue
        results[route] = json.loads(r.stdout.strip().splitlines()[-1])
        res = results[route]
        # Memory: the peak less the interpreter's own (VTK and samrvis loaded, no data), over
        # the array's bytes; the input hierarchy itself is 1× of it.
        over = (res["peak_kib"] - res["rss_empty_kib"]) * 1024 / res["array_bytes"]
        print(f"{route:13s} {res['seconds']:8.3f} s  {res['cells'] / res['seconds'] / 1e6:8.1f} M cells/s"
              f"  peak {res['peak_kib'] / 1024:7.0f} MiB, {over:.2f}× the array over the interpreter's"
              f" {res['rss_empty_kib'] / 1024:.0f} MiB  {res['output']}", flush=True)
    first = next(iter(results.values()), None)
    if first:
        print(f"\ncase {args.case}: {first['cells'] / 1e6:.1f} M cells in {first['blocks']} blocks "
              f"of {BLOCK}³, {first['threads']} threads")
    for route, peer in PEERS.items():
        if route in results and peer in results:
            a, b = results[route], results[peer]
            if route == "vertex":
                ratio = (a["cells"] / a["seconds"]) / (b["cells"] / b["seconds"])
                print(f"{route} / {peer}: {ratio:.2f}× the cells per second")
            else:
                print(f"{route} / {peer}: {a['seconds'] / b['seconds']:.3f}× the time")
    if "render" in results and results["render"].get("evaluations"):
        r = results["render"]
        print(f"render: {r['evaluations'] / r['seconds'] / 1e6:.0f} M samples/s")


if __name__ == "__main__":
    main()
