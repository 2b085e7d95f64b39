"""Checks what examples/samr_contour_render wrote: a watertight surface (no boundary or
non-manifold edges away from the domain boundary) and a picture that is not blank.

    /usr/bin/python3 tools/check_example_outputs.py SURFACE.vtp PICTURE.png XMIN XMAX YMIN YMAX ZMIN ZMAX
"""

import sys

from vtkmodules.vtkFiltersCore import vtkFeatureEdges
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def main(surface, picture, *bounds):
    b = [float(v) for v in bounds]
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(surface)
    reader.Update()
    poly = reader.GetOutput()
    if poly.GetNumberOfCells() == 0:
        sys.exit(f"{surface}: no triangles")
    edges = vtkFeatureEdges()
    edges.SetInputData(poly)
    edges.BoundaryEdgesOn()
    edges.NonManifoldEdgesOn()
    edges.FeatureEdgesOff()
    edges.ManifoldEdgesOff()
    edges.Update()
    out = edges.GetOutput()
    span = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])

    def on_boundary(p):
        return any(abs(p[a] - b[2 * a + s]) < 1e-9 * span for a in range(3) for s in (0, 1))

    cracks = 0
    for i in range(out.GetNumberOfCells()):
        ids = out.GetCell(i).GetPointIds()
        pts = [out.GetPoint(ids.GetId(k)) for k in range(ids.GetNumberOfIds())]
        if not all(on_boundary(p) for p in pts):
            cracks += 1
    if cracks:
        sys.exit(f"{surface}: {cracks} open or non-manifold edges inside the domain")
    png = vtkPNGReader()
    png.SetFileName(picture)
    png.Update()
    scalars = png.GetOutput().GetPointData().GetScalars()
    n = scalars.GetNumberOfComponents()
    coloured = sum(1 for i in range(scalars.GetNumberOfTuples())
                   if (n < 4 or scalars.GetComponent(i, 3) > 0)
                   and any(scalars.GetComponent(i, c) != scalars.GetComponent(0, c) for c in range(min(n, 3))))
    if coloured < scalars.GetNumberOfTuples() // 100:
        sys.exit(f"{picture}: blank ({coloured} coloured pixels)")
    print(f"{surface}: {poly.GetNumberOfCells()} triangles, watertight; {picture}: {coloured} coloured pixels")


if __name__ == "__main__":
    main(*sys.argv[1:])
