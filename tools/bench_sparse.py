"""Sparse volumes → AMR hierarchies (thesis 4.4) against octrees, and the render time of a
sparse volume through its hierarchy against VTK 9.1's volume mappers on the same image.

Part 1, covers (the quantities of the thesis' tables 4.2–4.6): on three volumes of different
character, the AMR cover (vtkSAMRSparseVolume, defaults: factor 2, efficiency 0.85, minimal
extent 8) and octrees (leaf 8, 16, 32; fill 1, 0.75, 0.5): bricks, % of the volume covered,
non-relevant cells covered (% of the volume) and the hierarchy's samples against the volume.
Part 2, rendering (`--render N`, default 512): a vessel tree of N³ voxels at 512² pixels:
samrvis through the sparse hierarchy, samrvis on the full grid (one block), and VTK's
vtkFixedPointVolumeRayCastMapper and vtkSmartVolumeMapper (Mesa, no GPU here) on the same
vtkImageData and transfer function; time of a second frame, and PSNR of each image against
samrvis' full-grid image (premultiplied RGBA).

    PYTHONPATH=build/lib/python3/dist-packages xvfb-run -a /usr/bin/python3 tools/bench_sparse.py
"""

import argparse
import math
import os
import time

import numpy as np
from vtkmodules.util import numpy_support as ns
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
from vtkmodules.vtkFiltersCore import vtkResampleToImage
from vtkmodules.vtkIOAMR import vtkAMReXGridReader
from vtkmodules.vtkRenderingCore import (
    vtkColorTransferFunction,
    vtkRenderer,
    vtkRenderWindow,
    vtkVolume,
    vtkVolumeProperty,
    vtkWindowToImageFilter,
)
from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401
import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401
from vtkmodules.vtkRenderingVolumeOpenGL2 import vtkSmartVolumeMapper

import samrvis
from samrvis.volumes import image_of, vessel_tree

DATA = os.environ.get("SAMRVIS_DATA_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))


def ramp(lo, hi, start=1 / 3, top=0.6):
    """Opacity 0 up to `start` of [lo, hi], then a ramp to `top`."""
    op = vtkPiecewiseFunction()
    op.AddPoint(lo, 0.0)
    op.AddPoint(lo + start * (hi - lo), 0.0)
    op.AddPoint(hi, top)
    return op


def volumes(n):
    """(name, vtkImageData, opacity, unit distance) of the three test volumes."""
    out = []
    tree = image_of(vessel_tree(n, segments=160, seed=3, radius=n / 80))
    out.append((f"vessel tree {n}³", tree, ramp(0, 1), 1 / 64))
    reader = vtkAMReXGridReader()
    reader.SetFileName(os.path.join(DATA, "amrex_advection_amrcore_3d", "plt00000"))
    reader.SetMaxLevel(100)
    reader.UpdateInformation()
    reader.GetCellDataArraySelection().EnableAllArrays()
    res = vtkResampleToImage()
    res.SetInputConnection(reader.GetOutputPort())
    res.SetSamplingDimensions(257, 257, 9)
    res.Update()
    amrex = vtkImageData()
    amrex.DeepCopy(res.GetOutput())
    amrex.GetPointData().SetActiveScalars("phi")
    lo, hi = amrex.GetPointData().GetArray("phi").GetRange()
    b = amrex.GetBounds()
    out.append(("AMReX phi at its finest level (257×257×9)", amrex, ramp(lo, hi, 0.5, 0.8), (b[1] - b[0]) / 20))
    # A dense one: a smooth random field of which well over 20 % is visible.
    rng = np.random.default_rng(1)
    z, y, x = np.meshgrid(*[np.linspace(0, 1, n // 2)] * 3, indexing="ij")
    f = np.zeros_like(x)
    for _ in range(40):
        c, w = rng.random(3), 0.05 + 0.15 * rng.random()
        f += np.exp(-((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) / (w * w))
    f /= f.max()
    out.append((f"smooth random field {n // 2}³", image_of(f.astype(np.float32)), ramp(0, 1, 0.15, 0.5), 1 / 64))
    return out


def cover(img, opacity, unit, octree=None):
    s = samrvis.vtkSAMRSparseVolume()
    s.SetInputData(img)
    s.SetScalarOpacity(opacity)
    s.SetScalarOpacityUnitDistance(unit)
    if octree:
        s.SetMethodToOctree()
        s.SetOctreeLeafSize(octree[0])
        s.SetOctreeFillRatio(octree[1])
    t = time.perf_counter()
    s.Update()
    return s, time.perf_counter() - t


def row(name, s, seconds):
    cells = s.GetVolumeCells()
    return (f"| {name} | {s.GetNumberOfBricks()} | {100 * s.GetCoveredCells() / cells:.2f} % | "
            f"{100 * (s.GetCoveredCells() - s.GetEnclosedRelevantCells()) / cells:.2f} % | "
            f"{s.GetHierarchyBytes() / s.GetVolumeBytes():.3f} | {seconds:.2f} s |")


def part_covers(n):
    for name, img, opacity, unit in volumes(n):
        amr, t = cover(img, opacity, unit)
        rel = amr.GetRelevantCells() / amr.GetVolumeCells()
        print(f"\n{name}: {100 * rel:.2f} % of the cells relevant\n")
        print("| cover | bricks | volume covered | non-relevant covered | samples / volume | time |")
        print("|---|---|---|---|---|---|")
        print(row("AMR", amr, t))
        octrees = []
        for leaf in (8, 16, 32):
            for fill in (1.0, 0.75, 0.5):
                o, t = cover(img, opacity, unit, (leaf, fill))
                assert o.GetEnclosedRelevantCells() == o.GetRelevantCells()
                print(row(f"octree leaf {leaf}, fill {fill}", o, t))
                octrees.append((f"leaf {leaf}, fill {fill}", o.GetNumberOfBricks(),
                                o.GetCoveredCells() - o.GetEnclosedRelevantCells()))
        bricks, irr = amr.GetNumberOfBricks(), amr.GetCoveredCells() - amr.GetEnclosedRelevantCells()
        # The octrees beside the AMR cover in both directions (the thesis' two criteria).
        tight = [o for o in octrees if o[2] <= irr]
        few = [o for o in octrees if o[1] <= bricks]
        print()
        if not tight:
            print(f"no octree covers as few non-relevant cells as AMR's {irr}")
        if not few:
            print(f"no octree has as few bricks as AMR's {bricks}")
        if tight:
            o = min(tight, key=lambda o: o[1])
            print(f"octrees covering at most AMR's non-relevant cells: fewest bricks {o[1]} ({o[0]}), "
                  f"{o[1] / max(bricks, 1):.1f}× AMR's {bricks}")
        if few:
            o = min(few, key=lambda o: o[2])
            print(f"octrees with at most AMR's {bricks} bricks: fewest non-relevant cells {o[2]} ({o[0]}), "
                  f"{o[2] / max(irr, 1):.1f}× AMR's {irr}")


def frame_window(mapper_volume, size):
    ren = vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.AddVolume(mapper_volume)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(size, size)
    win.AddRenderer(ren)
    return ren, win


def camera_on(ren):
    cam = ren.GetActiveCamera()
    cam.SetPosition(2.3, 1.7, 1.4)
    cam.SetFocalPoint(0.5, 0.5, 0.5)
    cam.SetViewUp(0, 0, 1)
    cam.SetViewAngle(30)
    ren.ResetCameraClippingRange()
    return cam


def grab(win):
    w2i = vtkWindowToImageFilter()
    w2i.SetInput(win)
    w2i.SetInputBufferTypeToRGBA()
    w2i.ReadFrontBufferOff()
    w2i.Update()
    # Rows bottom to top, as RenderImage's vtkImageData; VTK's window holds colour already
    # weighted by opacity over black.
    return ns.vtk_to_numpy(w2i.GetOutput().GetPointData().GetScalars()).astype(float) / 255


def prop_of(opacity, unit):
    colour = vtkColorTransferFunction()
    colour.AddRGBPoint(0.0, 0.2, 0.3, 0.9)
    colour.AddRGBPoint(1.0, 1.0, 0.8, 0.2)
    prop = vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(unit)
    prop.SetInterpolationTypeToLinear()
    return prop


def samrvis_frame(source, prop, size):
    mapper = samrvis.vtkSAMRVolumeMapper()
    mapper.SetInputConnection(source.GetOutputPort())
    mapper.SelectScalarArray("density")
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    ren, _win = frame_window(vol, size)
    cam = camera_on(ren)
    out = vtkImageData()
    times = []
    for _ in range(2):
        t = time.perf_counter()
        assert mapper.RenderImage(cam, vol, size, size, out)
        times.append(time.perf_counter() - t)
    a = ns.vtk_to_numpy(out.GetPointData().GetScalars()).astype(float) / 255
    a[:, :3] *= a[:, 3:]
    return times, a, mapper.GetLastEvaluations()


def vtk_frame(mapper, img, prop, size):
    """Two frames of a VTK mapper at the step samrvis takes on the voxels (half a voxel),
    without the interactive sample-distance adjustment."""
    mapper.SetInputData(img)
    h = min(img.GetSpacing())
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetSampleDistance(h / 2)
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    ren, win = frame_window(vol, size)
    camera_on(ren)
    times = []
    for _ in range(2):
        t = time.perf_counter()
        win.Render()
        times.append(time.perf_counter() - t)
    return times, grab(win)


def save(a, path, size):
    """Premultiplied RGBA rows (bottom to top) as a PNG over black."""
    from vtkmodules.vtkIOImage import vtkPNGWriter

    img = vtkImageData()
    img.SetDimensions(size, size, 1)
    rgb = (np.clip(a[:, :3], 0, 1) * 255 + 0.5).astype(np.uint8)
    arr = ns.numpy_to_vtk(np.ascontiguousarray(rgb).reshape(-1, 3), deep=1)
    img.GetPointData().SetScalars(arr)
    w = vtkPNGWriter()
    w.SetFileName(path)
    w.SetInputData(img)
    w.Write()


def psnr(a, b):
    mse = float(((a - b) ** 2).mean())
    return math.inf if mse == 0 else 10 * math.log10(1 / mse)


def part_render(n, size, pictures=None):
    v = vessel_tree(n, segments=160, seed=3, radius=n / 80)
    img = image_of(v)
    opacity, unit = ramp(0, 1), 1 / 64
    prop = prop_of(opacity, unit)
    sparse = samrvis.vtkSAMRSparseVolume()
    sparse.SetInputData(img)
    sparse.SetScalarOpacity(opacity)
    sparse.SetScalarOpacityUnitDistance(unit)
    t = time.perf_counter()
    sparse.Update()
    build = time.perf_counter() - t
    full = samrvis.vtkSAMRSparseVolume()
    full.SetInputData(img)
    full.SetScalarOpacity(opacity)
    full.SetScalarOpacityUnitDistance(unit)
    full.SetNumberOfLevels(1)
    full.Update()
    print(f"\nvessel tree {n}³ ({100 * sparse.GetRelevantCells() / sparse.GetVolumeCells():.2f} % relevant), "
          f"{size}² frame; sparse hierarchy built in {build:.2f} s: {sparse.GetNumberOfBricks()} bricks\n")
    print("| route | first frame | second frame | field evaluations | PSNR vs samrvis full grid |")
    print("|---|---|---|---|---|")
    (t_full, ref, ev_full) = samrvis_frame(full, prop, size)
    (t_sparse, im, ev_sparse) = samrvis_frame(sparse, prop, size)
    print(f"| samrvis, sparse hierarchy | {t_sparse[0]:.2f} s | {t_sparse[1]:.2f} s | {ev_sparse} | {psnr(im, ref):.1f} dB |")
    print(f"| samrvis, full grid | {t_full[0]:.2f} s | {t_full[1]:.2f} s | {ev_full} | — |")
    shots = {"samrvis_sparse": im, "samrvis_full": ref}
    for name, mapper in (("vtkFixedPointVolumeRayCastMapper", vtkFixedPointVolumeRayCastMapper()),
                         ("vtkSmartVolumeMapper (Mesa)", vtkSmartVolumeMapper())):
        times, a = vtk_frame(mapper, img, prop, size)
        shots[name.split()[0]] = a
        print(f"| {name} | {times[0]:.2f} s | {times[1]:.2f} s | — | {psnr(a, ref):.1f} dB |")
    if pictures:
        os.makedirs(pictures, exist_ok=True)
        for k, a in shots.items():
            save(a, os.path.join(pictures, f"{k}.png"), size)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cover-size", type=int, default=256, help="voxels per axis of the cover volumes")
    p.add_argument("--render", type=int, default=512, help="voxels per axis of the rendered tree")
    p.add_argument("--size", type=int, default=512, help="frame edge in pixels")
    p.add_argument("--skip-covers", action="store_true")
    p.add_argument("--pictures", help="folder to write each route's frame to (PNG)")
    args = p.parse_args()
    if not args.skip_covers:
        part_covers(args.cover_size)
    if args.render:
        part_render(args.render, args.size, args.pictures)


if __name__ == "__main__":
    main()
