"""Isosurface benchmark: samrvis' vtkSAMRContour against VTK 9.1's per-block route
(vtkCellDataToPointData + vtkContourFilter on every block of the vtkOverlappingAMR), on the
shared datasets, in the same run. Reports time (best of REPEAT rounds after a warm-up; each
round runs every route of a data set once, so load from other work on this shared machine hits
all routes alike), triangles, and
open edges away from the domain boundary after merging coincident points (cracks), and the
"marching cubes reference": VTK's per-block triangles whose centroid lies in a cell not
covered by a finer level, i.e. plain marching cubes on the leaf cells (what the triangle
overhead of the crack-free routes is measured against), and plain marching cubes on the leaf
cells of samrvis's own resampling without and with the merge across cells (the thesis'
"standard MC" and "standard CC", references of the Smooth route before and after reduction).
Three more routes keep their
pipeline across calls, as ParaView does while the isovalue moves: samrvis's vtkSAMRContour
(Faces, and Smooth) keeps its converted input (and resampling), VTK's route keeps each
block's vtkCellDataToPointData output; each call alternates between the 0.45 and 0.55
quantiles.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 tools/bench_contour.py

With RAYON_NUM_THREADS=1 every samrvis route runs on one core (VTK's always does);
BENCH_CASES=Chombo,AMReX runs only the named data sets.
"""

import itertools
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))

from vtkmodules.vtkCommonCore import vtkIdList  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkDataObject  # noqa: E402

import samrvis  # noqa: E402
from samrvis.cli import open_reader  # noqa: E402
from test_contour import edge_report, quantile, vtk_per_block  # noqa: E402
from test_slice import domain_bounds  # noqa: E402

DATA = os.environ.get("SAMRVIS_DATA_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
CASES = [
    ("Enzo", "enzo_moving7/DD0010/moving7_0010.hierarchy", "Density"),
    ("AMReX", "amrex_advection_amrcore_3d/plt00030", "phi"),
    ("Chombo", "chombo3d/chombo3d_v1.1.vthb", "phi"),
    ("synthetic", "vtk_hierarchicalbox_synthetic/HierarchicalBoxDataset.v1.1.vthb", "TestX"),
]


REPEAT = 9


def best_of_interleaved(routes, n=REPEAT):
    """Per route (label, f): the least time of n rounds, each calling every route once after
    one warm-up call each, and the output of its last call."""
    out = {label: f() for label, f in routes}
    best = {label: float("inf") for label, _ in routes}
    for _ in range(n):
        for label, f in routes:
            t = time.perf_counter()
            out[label] = f()
            best[label] = min(best[label], time.perf_counter() - t)
    return best, out


def leaf_mc_triangles(amr, field, iso):
    """Triangles of VTK's per-block contour whose centroid is outside every finer block."""
    total = 0
    levels = amr.GetNumberOfLevels()
    for l in range(levels):
        finer = []
        if l + 1 < levels:
            finer = [amr.GetDataSet(l + 1, j).GetBounds() for j in range(amr.GetNumberOfDataSets(l + 1))
                     if amr.GetDataSet(l + 1, j) is not None]
        for i in range(amr.GetNumberOfDataSets(l)):
            block = amr.GetDataSet(l, i)
            if block is None:
                continue
            bb = block.GetBounds()
            near = [f for f in finer if all(f[2 * a] <= bb[2 * a + 1] and bb[2 * a] <= f[2 * a + 1] for a in range(3))]
            poly = vtk_per_block_single(block, field, iso)
            pts = poly.GetPoints()
            ids = vtkIdList()
            polys = poly.GetPolys()
            polys.InitTraversal()
            while polys.GetNextCell(ids):
                c = [sum(pts.GetPoint(ids.GetId(k))[a] for k in range(3)) / 3.0 for a in range(3)]
                if not any(all(f[2 * a] < c[a] < f[2 * a + 1] for a in range(3)) for f in near):
                    total += 1
    return total


def samrvis_leaf_mc_triangles(reader, field, iso):
    """Plain marching cubes on the leaf cells of samrvis's own vertex resampling of `field`
    (vtkSAMRCellToPoint), without and with the merge across cells (compact cubes): every
    kd leaf block contoured alone as a one-block hierarchy with vtkSAMRContour, so that no
    cell is split (cracks at level boundaries, as in the thesis' "standard MC" and "standard
    CC" of Fig. 5.16). The references of the Smooth route's overhead before and after
    reduction."""
    from vtkmodules.vtkCommonCore import vtkDoubleArray
    from vtkmodules.vtkCommonDataModel import vtkAMRBox, vtkOverlappingAMR, vtkUniformGrid

    c2p = samrvis.vtkSAMRCellToPoint()
    c2p.SetInputConnection(reader.GetOutputPort())
    c2p.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, field)
    dec = samrvis.vtkSAMRDecomposition()
    dec.SetInputConnection(c2p.GetOutputPort())
    dec.Update()
    vamr, blocks = c2p.GetOutputDataObject(0), dec.GetOutput()
    level, patch = (blocks.GetCellData().GetArray(n) for n in ("level", "patch_id"))
    counts = [0, 0]
    for k in range(blocks.GetNumberOfCells() // 6):
        l, i = int(level.GetValue(6 * k)), int(patch.GetValue(6 * k))
        pts = [blocks.GetPoint(8 * k + j) for j in range(8)]
        lo = [min(p[a] for p in pts) for a in range(3)]
        hi = [max(p[a] for p in pts) for a in range(3)]
        g = vamr.GetDataSet(l, i)
        h, o, dims = g.GetSpacing(), g.GetOrigin(), g.GetDimensions()
        i0 = [round((lo[a] - o[a]) / h[a]) for a in range(3)]
        n = [round((hi[a] - lo[a]) / h[a]) for a in range(3)]  # cells per axis
        src = g.GetPointData().GetArray(field)
        vals = vtkDoubleArray()
        vals.SetName(field)
        vals.SetNumberOfValues((n[0] + 1) * (n[1] + 1) * (n[2] + 1))
        m = 0
        for z in range(i0[2], i0[2] + n[2] + 1):
            for y in range(i0[1], i0[1] + n[1] + 1):
                row = (z * dims[1] + y) * dims[0]
                for x in range(i0[0], i0[0] + n[0] + 1):
                    vals.SetValue(m, src.GetValue(row + x))
                    m += 1
        one = vtkOverlappingAMR()
        one.Initialize(1, [1])
        one.SetOrigin(lo)
        one.SetGridDescription(8)  # VTK_XYZ_GRID
        one.SetSpacing(0, h)
        one.SetRefinementRatio(0, 2)
        one.SetAMRBox(0, 0, vtkAMRBox((0, 0, 0), tuple(x - 1 for x in n)))
        grid = vtkUniformGrid()
        grid.SetOrigin(lo)
        grid.SetSpacing(h)
        grid.SetDimensions([x + 1 for x in n])
        grid.GetPointData().AddArray(vals)
        one.SetDataSet(0, 0, grid)
        for r, reduce in enumerate((False, True)):
            c = samrvis.vtkSAMRContour()
            c.SetInputData(one)
            c.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, field)
            c.SetValue(0, iso)
            c.SetReduction(reduce)
            c.Update()
            counts[r] += c.GetOutput().GetNumberOfCells()
    return counts


def vtk_per_block_single(block, field, iso):
    from vtkmodules.vtkFiltersCore import vtkCellDataToPointData, vtkContourFilter

    c2p = vtkCellDataToPointData()
    c2p.SetInputData(block)
    cf = vtkContourFilter()
    cf.SetInputConnection(c2p.GetOutputPort())
    cf.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, field)
    cf.SetValue(0, iso)
    cf.Update()
    return cf.GetOutput()


def samrvis_route(reader, field, iso, mode):
    def run():
        src = reader
        assoc = vtkDataObject.FIELD_ASSOCIATION_CELLS
        if mode == "point data":
            c2p = samrvis.vtkSAMRCellToPoint()
            c2p.SetInputConnection(reader.GetOutputPort())
            c2p.SetInputArrayToProcess(0, 0, 0, assoc, field)
            src, assoc = c2p, vtkDataObject.FIELD_ASSOCIATION_POINTS
        c = samrvis.vtkSAMRContour()
        c.SetInputConnection(src.GetOutputPort())
        c.SetInputArrayToProcess(0, 0, 0, assoc, field)
        c.SetValue(0, iso)
        if mode.startswith("smooth"):
            c.SetModeToSmooth()
        c.SetReduction(mode != "smooth, no reduction")
        c.Update()
        return c.GetOutput()

    return run


def samrvis_new_isovalue(reader, field, isos, smooth):
    """One vtkSAMRContour kept across calls, as in ParaView when the isovalue moves: each call
    sets the next of `isos` and updates (the converted input, and for Smooth its resampling,
    are kept)."""
    c = samrvis.vtkSAMRContour()
    c.SetInputConnection(reader.GetOutputPort())
    c.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, field)
    if smooth:
        c.SetModeToSmooth()
    values = itertools.cycle(isos)

    def run():
        c.SetValue(0, next(values))
        c.Update()
        return c.GetOutput()

    return run


def vtk_new_isovalue(amr, field, isos):
    """VTK's route with its pipeline kept across calls: vtkCellDataToPointData per block runs
    once, each call moves every block's vtkContourFilter to the next of `isos`."""
    from vtkmodules.vtkFiltersCore import vtkAppendPolyData, vtkCellDataToPointData, vtkContourFilter

    append = vtkAppendPolyData()
    contours = []
    for l in range(amr.GetNumberOfLevels()):
        for i in range(amr.GetNumberOfDataSets(l)):
            block = amr.GetDataSet(l, i)
            if block is None:
                continue
            c2p = vtkCellDataToPointData()
            c2p.SetInputData(block)
            cf = vtkContourFilter()
            cf.SetInputConnection(c2p.GetOutputPort())
            cf.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, field)
            append.AddInputConnection(cf.GetOutputPort())
            contours.append(cf)
    values = itertools.cycle(isos)

    def run():
        iso = next(values)
        for cf in contours:
            cf.SetValue(0, iso)
        append.Update()
        return append.GetOutput()

    return run


def main():
    rows = []
    only = os.environ.get("BENCH_CASES")
    for name, rel, field in CASES:
        if only and name not in only.split(","):
            continue
        path = os.path.join(DATA, rel)
        if not os.path.exists(path):
            print(f"skipping {name}: {path} missing", file=sys.stderr)
            continue
        reader = open_reader(path)
        amr = reader.GetOutputDataObject(0)
        iso = quantile(amr, field, 0.5)
        b = domain_bounds(amr)
        routes = [(f"samrvis {m}", samrvis_route(reader, field, iso, m)) for m in ("faces", "smooth", "smooth, no reduction", "point data")]
        routes.append(("VTK per block (CellDataToPointData + ContourFilter)", lambda: vtk_per_block(amr, field, iso)))
        # A moving isovalue: alternating between two distinct values next to the median.
        isos = [quantile(amr, field, 0.45), quantile(amr, field, 0.55)]
        if isos[0] == isos[1]:
            isos[1] = isos[0] + 1e-6 * max(abs(isos[0]), 1e-30)
        routes.append(("samrvis faces, new isovalue (kept filter)", samrvis_new_isovalue(reader, field, isos, False)))
        routes.append(("samrvis smooth, new isovalue (kept filter)", samrvis_new_isovalue(reader, field, isos, True)))
        routes.append(("VTK per block, new isovalue (kept pipeline)", vtk_new_isovalue(amr, field, isos)))
        best, polys = best_of_interleaved(routes)
        for label, _ in routes:
            t, poly = best[label], polys[label]
            tris = poly.GetNumberOfCells()
            open_edges, over, _ = edge_report(poly, b)
            rows.append((name, f"{iso:.4g}", label, f"{t * 1e3:.1f}", tris, open_edges, over))
        rows.append((name, f"{iso:.4g}", "marching cubes reference (VTK's triangles in uncovered cells)",
                     "", leaf_mc_triangles(amr, field, iso), "", ""))
        plain, compact = samrvis_leaf_mc_triangles(reader, field, iso)
        rows.append((name, f"{iso:.4g}", "marching cubes on the leaf cells of samrvis's resampling (cracked)",
                     "", plain, "", ""))
        rows.append((name, f"{iso:.4g}", "the same, merged across cells (compact cubes; cracked)",
                     "", compact, "", ""))
    print("| dataset | iso | route | ms | triangles | open edges | edges in > 2 triangles |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(str(x) for x in r) + " |")


if __name__ == "__main__":
    main()
