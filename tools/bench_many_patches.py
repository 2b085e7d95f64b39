"""Many patches through the VTK classes (issue 19's cost probe): level 0 one patch of R cells,
level 1 (ratio 2) one 2³ patch per coarse cell — R level-1 patches — against the same cells in
few patches (level 1 one patch per coarse z-slab of 16³-cell tiles). Times per route on the
same vtkOverlappingAMR: vtkSAMRDecomposition, vtkSAMRContour (Faces and Smooth),
vtkSAMRCellToPoint and a 256² vtkSAMRVolumeMapper.RenderImage, and the time per cell of the
many-patch case over the few-patch one.

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a /usr/bin/python3 tools/bench_many_patches.py [NX NY NZ]
"""

import sys
import time

import numpy as np
from vtkmodules.util import numpy_support as ns
from vtkmodules.vtkCommonDataModel import vtkAMRBox, vtkOverlappingAMR, vtkPiecewiseFunction, vtkUniformGrid
from vtkmodules.vtkRenderingCore import vtkCamera, vtkColorTransferFunction, vtkVolume, vtkVolumeProperty

import samrvis


def field(x, y, z):
    return 1.0 + np.sin(6 * x) * np.cos(5 * y) + z


def grid(level, lo, hi, h):
    g = vtkUniformGrid()
    g.SetOrigin([h * c for c in lo])
    g.SetSpacing(h, h, h)
    g.SetDimensions([b - a + 2 for a, b in zip(lo, hi)])
    n = [b - a + 1 for a, b in zip(lo, hi)]
    zc, yc, xc = np.meshgrid(*[(np.arange(lo[a], hi[a] + 1) + 0.5) * h for a in (2, 1, 0)], indexing="ij")
    a = ns.numpy_to_vtk(field(xc, yc, zc).ravel(), deep=1)
    a.SetName("f")
    g.GetCellData().AddArray(a)
    return g


def hierarchy(root, fine_boxes):
    """Level 0 one patch of `root` cells over [0, root·h0]; level 1 the given boxes."""
    amr = vtkOverlappingAMR()
    amr.Initialize(2, [1, len(fine_boxes)])
    amr.SetOrigin([0.0, 0.0, 0.0])
    amr.SetGridDescription(8)
    h0 = 1.0 / max(root)
    for level, boxes in enumerate([[((0, 0, 0), tuple(r - 1 for r in root))], fine_boxes]):
        h = h0 / 2**level
        amr.SetSpacing(level, [h] * 3)
        amr.SetRefinementRatio(level, 2)
        for i, (lo, hi) in enumerate(boxes):
            amr.SetAMRBox(level, i, vtkAMRBox(lo, hi))
            amr.SetDataSet(level, i, grid(level, lo, hi, h))
    return amr


def timed(f):
    t = time.perf_counter()
    out = f()
    return time.perf_counter() - t, out


def routes(amr):
    out = {}

    def run(flt, name):
        flt.SetInputData(amr)
        t, _ = timed(flt.Update)
        out[name] = t

    run(samrvis.vtkSAMRDecomposition(), "decomposition")
    for mode in ("Faces", "Smooth"):
        c = samrvis.vtkSAMRContour()
        c.SetInputArrayToProcess(0, 0, 0, 1, "f")
        c.SetValue(0, 1.2)
        getattr(c, f"SetModeTo{mode}")()
        run(c, f"contour {mode.lower()}")
    c2p = samrvis.vtkSAMRCellToPoint()
    c2p.SetInputArrayToProcess(0, 0, 0, 1, "f")
    run(c2p, "cell to point")
    colour = vtkColorTransferFunction()
    colour.AddRGBPoint(0.0, 0.1, 0.2, 0.9)
    colour.AddRGBPoint(3.0, 1.0, 0.8, 0.1)
    op = vtkPiecewiseFunction()
    op.AddPoint(0.0, 0.0)
    op.AddPoint(3.0, 0.5)
    prop = vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(op)
    prop.SetScalarOpacityUnitDistance(0.1)
    mapper = samrvis.vtkSAMRVolumeMapper()
    mapper.SetInputDataObject(amr)
    mapper.SelectScalarArray("f")
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    cam = vtkCamera()
    cam.SetPosition(2.5, 1.8, 1.6)
    cam.SetFocalPoint(0.5, 0.5, 0.4)
    cam.SetViewUp(0, 0, 1)
    img = __import__("vtkmodules.vtkCommonDataModel", fromlist=["vtkImageData"]).vtkImageData()
    t, ok = timed(lambda: mapper.RenderImage(cam, vol, 256, 256, img))
    assert ok
    out["render 256² (first frame)"] = t
    return out


def main():
    root = tuple(int(a) for a in sys.argv[1:4]) if len(sys.argv) >= 4 else (50, 50, 40)
    n = root[0] * root[1] * root[2]
    many = [((2 * i, 2 * j, 2 * k), (2 * i + 1, 2 * j + 1, 2 * k + 1))
            for k in range(root[2]) for j in range(root[1]) for i in range(root[0])]
    few = []
    for k in range(0, 2 * root[2], 16):
        for j in range(0, 2 * root[1], 16):
            for i in range(0, 2 * root[0], 16):
                few.append(((i, j, k), (min(i + 15, 2 * root[0] - 1), min(j + 15, 2 * root[1] - 1),
                                        min(k + 15, 2 * root[2] - 1))))
    cells = n + 8 * n
    results = {}
    for name, boxes in (("few", few), ("many", many)):
        t, amr = timed(lambda: hierarchy(root, boxes))
        print(f"{name}: {len(boxes) + 1} patches, {cells} cells, built in Python in {t:.1f} s", flush=True)
        results[name] = routes(amr)
    print(f"\n| route | {len(few) + 1} patches | {n + 1} patches | ratio |")
    print("|---|---|---|---|")
    for k in results["few"]:
        a, b = results["few"][k], results["many"][k]
        print(f"| {k} | {a:.2f} s | {b:.2f} s | {b / a:.1f}× |")


if __name__ == "__main__":
    main()
