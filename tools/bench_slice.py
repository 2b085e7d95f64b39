#!/usr/bin/env python3
"""Slice benchmark: samrvis's vtkSAMRSlice against the slice routes of VTK 9.1.

For every shared data set (../shared/data) and two planes through the domain centre, one
normal to z and one with normal (1, 2, 3), the routes

  samrvis cell        vtkSAMRSlice, cell data                        -> vtkPolyData
  samrvis point       vtkSAMRCellToPoint + vtkSAMRSlice, point data  -> vtkPolyData
  vtkAMRSliceFilter   VTK's AMR slice (axis-aligned planes only)     -> vtkOverlappingAMR (2-D)
  vtkAMRCutPlane      VTK's AMR cut plane                            -> vtkMultiBlockDataSet
  cutter cell         vtkCutter on every block, vtkAppendPolyData    -> vtkPolyData
  cutter point        vtkCellDataToPointData + vtkCutter per block   -> vtkPolyData

are timed (best of --repeat runs after one warm-up, time.perf_counter, filters built anew
for every run) and their outputs measured:

* polygons: output cells (pixels for vtkAMRSliceFilter, triangles for vtkCutter);
* output bytes: GetActualMemorySize() * 1024 of the output data object;
* area: the summed area of the output cells, and "unblanked", the area of those not flagged
  REFINEDCELL or HIDDENCELL in a vtkGhostType cell array (what a blanking-aware renderer
  draws); both minus the analytic area of plane ∩ domain (Sutherland–Hodgman clipping of the
  plane against every level-0 box) is the area covered more than once (negative: a gap);
* jumps (point-data routes): the largest difference of the interpolated values where the
  output meets itself, relative to the value range of the output: "coincident" between
  points at the same position (coordinates rounded to 1e-9 of the domain size), "+ T" also
  at T-junctions, where a point lies inside an edge of another polygon (value compared with
  the linear interpolation along that edge, which is what a renderer shows there).

Every route gets the same in-memory hierarchy, read with all levels and reduced to the
benchmarked cell array and vtkGhostType. A plane that would run through a cell face (or,
when oblique, a lattice vertex) of some level is moved by 1e-3 of the finest spacing along
its normal, for every route alike. vtkCutter writes double-precision points, like samrvis,
so that coincident points compare exactly.

Each (data set, plane, route) runs in a child process (this script with --child), so that
a crash or an assertion abort of a filter is reported as such, and no route profits from
another's caches. The Markdown section for docs/benchmarks.md goes to stdout, progress to
stderr.

Run from the repository root:

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 tools/bench_slice.py
"""

import argparse
import bisect
import datetime
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

DEFAULT_DATA = pathlib.Path(__file__).resolve().parents[1] / ".." / "shared" / "data"

# key: (label, path below the data folder, cell array)
DATASETS = {
    "enzo": ("Enzo moving7 DD0010", "enzo_moving7/DD0010/moving7_0010.hierarchy", "Density"),
    "amrex": ("AMReX advection plt00030", "amrex_advection_amrcore_3d/plt00030", "phi"),
    "chombo": ("Chombo 3-D", "chombo3d/chombo3d_v1.1.vthb", "phi"),
    "synthetic": (
        "VTK HierarchicalBox (synthetic)",
        "vtk_hierarchicalbox_synthetic/HierarchicalBoxDataset.v1.1.vthb",
        "TestX",
    ),
}

# key: (label, normal)
PLANES = {
    "z": ("z = centre", (0.0, 0.0, 1.0)),
    "oblique": ("n = (1,2,3)", (1.0, 2.0, 3.0)),
}

# key: (label, produces point data, axis-aligned planes only)
ROUTES = {
    "samrvis_cell": ("samrvis vtkSAMRSlice (cell)", False, False),
    "vtk_amrslice": ("vtkAMRSliceFilter (cell)", False, True),
    "vtk_amrcutplane": ("vtkAMRCutPlane (cell)", False, False),
    "cutter_cell": ("vtkCutter per block (cell)", False, False),
    "samrvis_point": ("samrvis vtkSAMRCellToPoint + vtkSAMRSlice (point)", True, False),
    "cutter_point": ("vtkCellDataToPointData + vtkCutter per block (point)", True, False),
}

GHOST = "vtkGhostType"
HIDDEN_FLAGS = 8 | 32  # vtkDataSetAttributes::REFINEDCELL | HIDDENCELL
CHILD_TIMEOUT_S = 900


def _vtk():
    import vtkmodules.all as vtk

    return vtk


# --------------------------------------------------------------------------- geometry


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unit(a):
    n = math.sqrt(dot(a, a))
    return tuple(x / n for x in a)


def polygon_area(pts):
    """Area of a planar polygon given as a list of 3-D points (vector area)."""
    s = [0.0, 0.0, 0.0]
    p0 = pts[0]
    for k in range(1, len(pts) - 1):
        a = [pts[k][i] - p0[i] for i in range(3)]
        b = [pts[k + 1][i] - p0[i] for i in range(3)]
        c = cross(a, b)
        s = [s[i] + c[i] for i in range(3)]
    return 0.5 * math.sqrt(dot(s, s))


def clip_polygon(poly, axis, value, keep_below):
    """Sutherland–Hodgman: the part of `poly` with x_axis <= value (or >= value)."""
    sign = 1.0 if keep_below else -1.0
    out = []
    for k, p in enumerate(poly):
        q = poly[(k + 1) % len(poly)]
        dp, dq = sign * (value - p[axis]), sign * (value - q[axis])
        if dp >= 0:
            out.append(p)
        if (dp >= 0) != (dq >= 0):
            t = dp / (dp - dq)
            out.append(tuple(p[i] + t * (q[i] - p[i]) for i in range(3)))
    return out


def plane_box_area(origin, normal, lo, hi):
    """Area of plane ∩ box [lo, hi]: a big square of the plane clipped by the 6 faces."""
    n = unit(normal)
    e1 = (1.0, 0.0, 0.0) if abs(n[0]) < 0.9 else (0.0, 1.0, 0.0)
    e1 = unit(tuple(e1[i] - dot(e1, n) * n[i] for i in range(3)))
    e2 = cross(n, e1)
    r = 4.0 * math.sqrt(sum((hi[i] - lo[i]) ** 2 for i in range(3))) + 4.0 * math.sqrt(
        sum((origin[i] - 0.5 * (lo[i] + hi[i])) ** 2 for i in range(3))
    )
    poly = [
        tuple(origin[i] + r * (s * e1[i] + t * e2[i]) for i in range(3))
        for s, t in ((-1, -1), (1, -1), (1, 1), (-1, 1))
    ]
    for axis in range(3):
        poly = clip_polygon(poly, axis, hi[axis], keep_below=True)
        if len(poly) < 3:
            return 0.0
        poly = clip_polygon(poly, axis, lo[axis], keep_below=False)
        if len(poly) < 3:
            return 0.0
    return polygon_area(poly)


# --------------------------------------------------------------------------- the input


def level0_boxes(amr):
    """Physical bounds (lo, hi) of the level-0 boxes, from the AMR meta data."""
    out = []
    for i in range(amr.GetNumberOfDataSets(0)):
        bb = [0.0] * 6
        amr.GetBounds(0, i, bb)
        out.append(((bb[0], bb[2], bb[4]), (bb[1], bb[3], bb[5])))
    return out


def blocks(amr):
    for level in range(amr.GetNumberOfLevels()):
        for i in range(amr.GetNumberOfDataSets(level)):
            grid = amr.GetDataSet(level, i)
            if grid is not None:
                yield grid


def load(data_dir, key):
    """The data set `key` with all levels read, every block stripped (in place) of all
    arrays but the benchmarked cell array and vtkGhostType."""
    from samrvis.cli import open_reader

    _, rel, array = DATASETS[key]
    reader = open_reader(str(data_dir / rel))
    amr = reader.GetOutputDataObject(0)
    for grid in blocks(amr):
        if grid.GetCellData().GetArray(array) is None:
            raise RuntimeError(f"{rel}: a block has no cell array {array}")
        for attrs in (grid.GetCellData(), grid.GetPointData()):
            for name in [attrs.GetArrayName(k) for k in range(attrs.GetNumberOfArrays())]:
                if name not in (array, GHOST):
                    attrs.RemoveArray(name)
    return reader, amr, array


def bench_plane(amr, normal):
    """(origin, nudged) of the plane with `normal` through the domain centre, moved by 1e-3 of
    the finest spacing along the normal if the centre lies on a cell face of some level along
    every axis where the normal is non-zero (for an axis-aligned plane: the plane is a face
    plane; oblique: the centre is a lattice vertex)."""
    boxes = level0_boxes(amr)
    lo = [min(b[0][a] for b in boxes) for a in range(3)]
    hi = [max(b[1][a] for b in boxes) for a in range(3)]
    centre = [0.5 * (lo[a] + hi[a]) for a in range(3)]
    origin0 = [0.0] * 3
    amr.GetOrigin(0, 0, origin0)
    spacings = []
    for level in range(amr.GetNumberOfLevels()):
        h = [0.0] * 3
        amr.GetSpacing(level, h)
        spacings.append(h)

    def on_face(a, h):
        f = (centre[a] - origin0[a]) / h[a]
        return abs(f - round(f)) < 1e-4  # meta data spacings may carry ~6 digits only

    nudge = any(
        all(on_face(a, h) for a in range(3) if normal[a] != 0.0) for h in spacings
    )
    if not nudge:
        return centre, False
    eps = 1e-3 * min(spacings[-1])
    n = unit(normal)
    return [centre[a] + eps * n[a] for a in range(3)], True


def exact_area(amr, origin, normal):
    """Area of plane ∩ domain: the sum over the (disjoint) level-0 boxes."""
    return sum(plane_box_area(origin, normal, lo, hi) for lo, hi in level0_boxes(amr))


# --------------------------------------------------------------------------- the routes


class Errors:
    """Collects the ErrorEvents of the algorithms it watches."""

    def __init__(self):
        vtk = _vtk()
        self.messages = []

        @vtk.calldata_type(vtk.VTK_STRING)
        def on_error(_obj, _event, message):
            # "ERROR: In <file>, line <n>\n<class> (<address>): <reason>"
            lines = str(message).strip().splitlines()
            self.messages.append(lines[1] if len(lines) > 1 else lines[0])

        self._callback = on_error

    def watch(self, algorithm):
        algorithm.AddObserver("ErrorEvent", self._callback)
        algorithm.GetExecutive().AddObserver("ErrorEvent", self._callback)
        return algorithm


def route_samrvis(ctx, errors, point_data):
    import samrvis

    vtk = _vtk()
    cells = vtk.vtkDataObject.FIELD_ASSOCIATION_CELLS
    points = vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS
    cut = errors.watch(samrvis.vtkSAMRSlice())
    if point_data:
        c2p = errors.watch(samrvis.vtkSAMRCellToPoint())
        c2p.SetInputData(ctx["amr"])
        c2p.SetInputArrayToProcess(0, 0, 0, cells, ctx["array"])
        cut.SetInputConnection(c2p.GetOutputPort())
        cut.SetInputArrayToProcess(0, 0, 0, points, ctx["array"])
    else:
        cut.SetInputData(ctx["amr"])
        cut.SetInputArrayToProcess(0, 0, 0, cells, ctx["array"])
    cut.UseDomainCentreOff()
    cut.SetOrigin(*ctx["origin"])
    cut.SetNormal(*ctx["normal"])
    cut.Update()
    return cut.GetOutput()


def route_vtk_amrslice(ctx, errors):
    vtk = _vtk()
    amr = ctx["amr"]
    axis = [a for a in range(3) if ctx["normal"][a] != 0.0]
    assert len(axis) == 1, "vtkAMRSliceFilter cuts axis-aligned planes only"
    axis = axis[0]
    lo = [0.0] * 3
    amr.GetMin(lo)
    f = errors.watch(vtk.vtkAMRSliceFilter())
    f.SetInputData(amr)
    f.SetNormal((vtk.vtkAMRSliceFilter.X_NORMAL, vtk.vtkAMRSliceFilter.Y_NORMAL,
                 vtk.vtkAMRSliceFilter.Z_NORMAL)[axis])
    f.SetOffsetFromOrigin(ctx["origin"][axis] - lo[axis])
    f.SetMaxResolution(amr.GetNumberOfLevels() - 1)
    f.Update()
    return f.GetOutput()


def route_vtk_amrcutplane(ctx, errors):
    vtk = _vtk()
    f = errors.watch(vtk.vtkAMRCutPlane())
    f.SetInputData(ctx["amr"])
    f.SetCenter(*ctx["origin"])
    f.SetNormal(*ctx["normal"])
    f.SetLevelOfResolution(ctx["amr"].GetNumberOfLevels() - 1)
    f.Update()
    return f.GetOutput()


def route_cutter(ctx, errors, point_data):
    """The naive route: vtkCutter (defaults, but double-precision points) on every block of
    every level, optionally after vtkCellDataToPointData (defaults) on the block."""
    vtk = _vtk()
    plane = vtk.vtkPlane()
    plane.SetOrigin(*ctx["origin"])
    plane.SetNormal(*ctx["normal"])
    append = errors.watch(vtk.vtkAppendPolyData())
    for grid in blocks(ctx["amr"]):
        cutter = errors.watch(vtk.vtkCutter())
        cutter.SetCutFunction(plane)
        cutter.SetOutputPointsPrecision(vtk.vtkAlgorithm.DOUBLE_PRECISION)
        if point_data:
            c2p = errors.watch(vtk.vtkCellDataToPointData())
            c2p.SetInputData(grid)
            cutter.SetInputConnection(c2p.GetOutputPort())
        else:
            cutter.SetInputData(grid)
        cutter.Update()
        append.AddInputData(cutter.GetOutput())
    append.Update()
    return append.GetOutput()


RUNNERS = {
    "samrvis_cell": lambda ctx, e: route_samrvis(ctx, e, point_data=False),
    "samrvis_point": lambda ctx, e: route_samrvis(ctx, e, point_data=True),
    "vtk_amrslice": route_vtk_amrslice,
    "vtk_amrcutplane": route_vtk_amrcutplane,
    "cutter_cell": lambda ctx, e: route_cutter(ctx, e, point_data=False),
    "cutter_point": lambda ctx, e: route_cutter(ctx, e, point_data=True),
}


# --------------------------------------------------------------------------- measuring


def leaves(obj):
    """The data sets of a data object: itself, or the leaves of a composite."""
    if not obj.IsA("vtkCompositeDataSet"):
        return [obj]
    out = []
    it = obj.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        out.append(it.GetCurrentDataObject())
        it.GoToNextItem()
    return out


def hidden_flags(ds):
    ghosts = ds.GetCellData().GetArray(GHOST)
    if ghosts is None or ghosts.GetNumberOfTuples() == 0:
        return None
    return [int(g) & HIDDEN_FLAGS for g in memoryview(ghosts).tolist()]


def grid_cells(grid):
    """(number of cells, area of each cell) of a 2-D uniform grid (a vtkAMRSliceFilter
    block: its cells are pixels)."""
    dims, h = grid.GetDimensions(), grid.GetSpacing()
    area = 1.0
    for a in range(3):
        if dims[a] > 1:
            area *= h[a]
    return grid.GetNumberOfCells(), area


def polygons(poly):
    """Point lists of the polygons of `poly` (ids) and the points (tuples)."""
    polys = poly.GetPolys()
    offsets = memoryview(polys.GetOffsetsArray()).tolist()
    conn = memoryview(polys.GetConnectivityArray()).tolist()
    pts = poly.GetPoints()
    coords = [tuple(p) for p in memoryview(pts.GetData()).tolist()] if pts else []
    cells = [conn[offsets[k]:offsets[k + 1]] for k in range(len(offsets) - 1)]
    return cells, coords


def measure(out, ctx, point_data):
    """Cell count, bytes, areas and (point data) jumps of a route's output."""
    res = {"cells": 0, "bytes": out.GetActualMemorySize() * 1024, "area": 0.0, "unblanked": 0.0}
    all_pts, all_vals, all_cells = [], [], []
    for ds in leaves(out):
        if ds is None:
            continue
        flags = hidden_flags(ds)
        if ds.IsA("vtkImageData"):
            n, a = grid_cells(ds)
            res["cells"] += n
            res["area"] += n * a
            res["unblanked"] += a * (n if flags is None else sum(1 for f in flags if not f))
            continue
        if ds.GetNumberOfCells() != ds.GetNumberOfPolys():
            res.setdefault("non_polygons", 0)
            res["non_polygons"] += ds.GetNumberOfCells() - ds.GetNumberOfPolys()
        cells, coords = polygons(ds)
        res["cells"] += len(cells)
        for k, c in enumerate(cells):
            a = polygon_area([coords[i] for i in c])
            res["area"] += a
            if flags is None or not flags[k]:
                res["unblanked"] += a
        if point_data:
            arr = ds.GetPointData().GetArray(ctx["array"])
            if arr is None:
                raise RuntimeError(f"no point array {ctx['array']} in the output")
            base = len(all_pts)
            all_pts += coords
            all_vals += memoryview(arr).tolist()
            all_cells += [[base + i for i in c] for c in cells]
    if point_data:
        res.update(jumps(all_pts, all_vals, all_cells, ctx))
    return res


def jumps(pts, vals, cells, ctx):
    """Largest value differences where the output meets itself, relative to its value range.

    coincident: max − min of the values of the points at one position (coordinates
    quantised to 1e-9 of the domain size); T: a point strictly inside an edge of another
    polygon against the linear interpolation along that edge. The edges of cut-cell
    polygons lie on lattice faces x_a = c, so they and the points are bucketed by
    (a, c) lines, and each line is swept in its own parameter."""
    if not pts:
        return {"jump_coincident": None, "jump_t": None}
    lo, hi = min(vals), max(vals)
    vrange = (hi - lo) or 1.0
    q = 1e-9 * ctx["extent"]

    def key(x):
        return round(x / q)

    groups = {}
    for i, p in enumerate(pts):
        groups.setdefault((key(p[0]), key(p[1]), key(p[2])), []).append(vals[i])
    coincident = max(max(g) - min(g) for g in groups.values())

    # Per axis a the direction of the lines plane ∩ {x_a = c}, and the coordinate u along
    # which they are parametrised; no lines for the axis of an axis-aligned plane.
    n = ctx["normal"]
    line_axes = {}
    for a in range(3):
        e = [0.0, 0.0, 0.0]
        e[a] = 1.0
        d = cross(n, e)
        if math.sqrt(dot(d, d)) > 1e-12 * math.sqrt(dot(n, n)):
            line_axes[a] = max((b for b in range(3) if b != a), key=lambda b: abs(d[b]))
    on_line = {}
    for i, p in enumerate(pts):
        for a, u in line_axes.items():
            on_line.setdefault((a, key(p[a])), []).append((p[u], i))
    for lst in on_line.values():
        lst.sort()
    t_jump = 0.0
    for c in cells:
        for k in range(len(c)):
            i, j = c[k], c[(k + 1) % len(c)]
            p, r = pts[i], pts[j]
            for a, u in line_axes.items():
                if key(p[a]) != key(r[a]) or abs(r[u] - p[u]) <= q:
                    continue  # the edge is not on a lattice face normal to a
                lst = on_line.get((a, key(p[a])), [])
                u0, u1 = sorted((p[u], r[u]))
                start = bisect.bisect_right(lst, (u0 + q, math.inf))
                for uu, m in lst[start:]:
                    if uu >= u1 - q:
                        break
                    t = (uu - p[u]) / (r[u] - p[u])
                    t_jump = max(t_jump, abs(vals[m] - (vals[i] + t * (vals[j] - vals[i]))))
    return {"jump_coincident": coincident / vrange, "jump_t": max(coincident, t_jump) / vrange}


def child(args):
    """One (data set, plane, route): prints a JSON line with its numbers."""
    _, amr, array = load(args.data, args.dataset)
    normal = PLANES[args.plane][1]
    origin, nudged = bench_plane(amr, normal)
    boxes = level0_boxes(amr)
    extent = max(max(b[1][a] for b in boxes) - min(b[0][a] for b in boxes) for a in range(3))
    ctx = {"amr": amr, "array": array, "origin": origin, "normal": normal, "extent": extent}
    point_data = ROUTES[args.route][1]
    result = {"origin": origin, "nudged": nudged, "exact": exact_area(amr, origin, normal)}
    errors = Errors()
    run = RUNNERS[args.route]
    out = run(ctx, errors)  # warm-up
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        out = run(ctx, errors)
        times.append(time.perf_counter() - t0)
    result["time"] = min(times)
    if errors.messages:
        result["error"] = errors.messages[0]  # the first: later ones are its consequences
    result.update(measure(out, ctx, point_data))
    print(json.dumps(result))


# --------------------------------------------------------------------------- report


def run_child(args, dataset, plane, route):
    cmd = [sys.executable, os.path.abspath(__file__), "--child", dataset, plane, route,
           "--repeat", str(args.repeat), "--data", str(args.data)]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=CHILD_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return {"failed": f"timed out after {CHILD_TIMEOUT_S} s"}
    if p.returncode != 0:
        why = (f"crashed ({signal.Signals(-p.returncode).name})" if p.returncode < 0
               else f"failed (exit {p.returncode})")
        tail = [line for line in p.stderr.strip().splitlines() if line.strip()]
        return {"failed": why, "stderr": tail[-1][:200] if tail else ""}
    return json.loads(p.stdout.strip().splitlines()[-1])


def fmt_area(x):
    return f"{x:.6g}"


def fmt_excess(x, exact):
    if abs(x) <= 1e-9 * max(exact, 1e-300):
        return "0"
    return f"{x:+.4g} ({100.0 * x / exact:+.1f} %)"


def fmt_jump(x):
    if x is None:
        return "—"
    return "0" if x == 0.0 else f"{x:.2e}"


def table_row(ds_label, plane_label, route_label, r):
    if "failed" in r:
        why = r["failed"] + (f": `{r['stderr']}`" if r.get("stderr") else "")
        return f"| {ds_label} | {plane_label} | {route_label} | {why} |" + " |" * 8
    exact = r["exact"]
    point = "jump_coincident" in r
    cells = f"{r['cells']:,}".replace(",", " ")
    if r.get("error"):
        cells += f" (error: {r['error'][:80]})"
    return (
        f"| {ds_label} | {plane_label} | {route_label} | {1e3 * r['time']:.3g} | {cells} "
        f"| {r['bytes'] / 1024:.0f} | {fmt_area(r['area'])} | {fmt_area(exact)} "
        f"| {fmt_excess(r['area'] - exact, exact)} | {fmt_excess(r['unblanked'] - exact, exact)} "
        f"| {fmt_jump(r.get('jump_coincident')) if point else '—'} "
        f"| {fmt_jump(r.get('jump_t')) if point else '—'} |"
    )


def parent(args):
    datasets = args.datasets.split(",") if args.datasets else list(DATASETS)
    rows, nudged, planes_run = [], [], set()
    for ds in datasets:
        ds_label, rel, array = DATASETS[ds]
        if not (args.data / rel).exists():
            print(f"skipping {ds}: {args.data / rel} is missing", file=sys.stderr)
            continue
        for plane, (plane_label, normal) in PLANES.items():
            for route, (route_label, _point, axis_only) in ROUTES.items():
                if axis_only and sum(1 for x in normal if x != 0.0) != 1:
                    rows.append(f"| {ds_label} `{array}` | {plane_label} | {route_label} "
                                f"| n/a (axis-aligned planes only) |" + " |" * 8)
                    continue
                print(f"{ds} {plane} {route} ...", file=sys.stderr, flush=True)
                r = run_child(args, ds, plane, route)
                planes_run.add((ds, plane))
                print(f"  {r}", file=sys.stderr, flush=True)
                if r.get("nudged") and (ds, plane) not in nudged:
                    nudged.append((ds, plane))
                rows.append(table_row(f"{ds_label} `{array}`", plane_label, route_label, r))
    header = (
        "| data set | plane | route | time (ms) | polygons | output KiB | area "
        "| plane ∩ domain | area − exact | unblanked − exact | jump, coincident | jump, + T |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    if len(nudged) == len(planes_run):
        notes = "every plane here"
    else:
        notes = ", ".join(f"{DATASETS[d][0]} ({PLANES[p][0]})" for d, p in nudged) or "none"
    print(f"""
## Slices (interpolation issue)

Command (from the repository root; {datetime.date.today().isoformat()}):

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 tools/bench_slice.py

2-core machine, shared with other work: times ±30%. Time: best of {args.repeat} runs after
one warm-up, filters built anew for each run, on the hierarchy in memory (reading is not
timed; every block stripped to the benchmarked cell array and vtkGhostType; vtkAMRSliceFilter
and vtkAMRCutPlane get it by SetInputData, so they request no blocks from the reader).
samrvis runs its Rust core on both cores, the VTK filters run serially.

Columns: polygons = output cells (pixels for vtkAMRSliceFilter, triangles for vtkCutter);
output KiB = GetActualMemorySize() of the output data object; area = summed area of the
output cells; plane ∩ domain = analytic (the plane clipped by the level-0 boxes);
area − exact = area covered twice (negative: gaps); unblanked − exact = the same for the
cells not flagged REFINEDCELL/HIDDENCELL in a vtkGhostType cell array, i.e. what a
blanking-aware renderer draws; jumps (point-data routes) = largest difference of the
interpolated values where the slice meets itself, relative to the output's value range:
between coincident points (coordinates rounded to 1e-9 of the domain size), and "+ T" also
at T-junctions (a point inside an edge of another polygon, against the linear interpolation
along that edge). Planes through the centre of the domain, moved by 1e-3 of the finest
spacing along the normal off cell faces (oblique: off lattice vertices) for: {notes}.
vtkCutter is run with its defaults except double-precision output points.

{header}""")
    for row in rows:
        print(row)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=pathlib.Path, default=DEFAULT_DATA.resolve(),
                    help="the shared data folder (default: ../shared/data)")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per route (default 5)")
    ap.add_argument("--datasets", help=f"comma-separated subset of {','.join(DATASETS)}")
    ap.add_argument("--child", nargs=3, metavar=("DATASET", "PLANE", "ROUTE"),
                    help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        args.dataset, args.plane, args.route = args.child
        child(args)
    else:
        parent(args)


if __name__ == "__main__":
    main()
