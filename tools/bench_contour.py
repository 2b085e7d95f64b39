"""Isosurface benchmark: samrvis' vtkSAMRContour against VTK 9.1's per-block route
(vtkCellDataToPointData + vtkContourFilter on every block of the vtkOverlappingAMR), on the
shared datasets, in the same run. Reports time (best of 3 after a warm-up), triangles, and
open edges away from the domain boundary after merging coincident points (cracks).

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 tools/bench_contour.py
"""

import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))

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


def best_of(f, n=3):
    f()
    best, out = float("inf"), None
    for _ in range(n):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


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
        if mode == "smooth":
            c.SetModeToSmooth()
        c.Update()
        return c.GetOutput()

    return run


def main():
    rows = []
    for name, rel, field in CASES:
        path = os.path.join(DATA, rel)
        if not os.path.exists(path):
            print(f"skipping {name}: {path} missing", file=sys.stderr)
            continue
        reader = open_reader(path)
        amr = reader.GetOutputDataObject(0)
        iso = quantile(amr, field, 0.5)
        b = domain_bounds(amr)
        routes = [(f"samrvis {m}", samrvis_route(reader, field, iso, m)) for m in ("faces", "smooth", "point data")]
        routes.append(("VTK per block (CellDataToPointData + ContourFilter)", lambda: vtk_per_block(amr, field, iso)))
        for label, f in routes:
            t, poly = best_of(f)
            tris = poly.GetNumberOfCells()
            open_edges, over, _ = edge_report(poly, b)
            rows.append((name, f"{iso:.4g}", label, t * 1e3, tris, open_edges, over))
    print("| dataset | iso | route | ms | triangles | open edges | edges in > 2 triangles |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.1f} | {r[4]} | {r[5]} | {r[6]} |")


if __name__ == "__main__":
    main()
