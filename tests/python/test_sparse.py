"""vtkSAMRSparseVolume: sparse uniform volumes turned into AMR hierarchies (thesis 4.4) whose
finest blocks enclose the relevant voxels, rendered by vtkSAMRVolumeMapper like the full grid.

Run by ctest (see tests/CMakeLists.txt).
"""

import math

import numpy as np
import pytest

from vtkmodules.util import numpy_support as ns
from vtkmodules.vtkCommonCore import vtkFloatArray, vtkUnsignedCharArray
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkOverlappingAMR, vtkPiecewiseFunction
from vtkmodules.vtkFiltersCore import vtkResampleToImage
from vtkmodules.vtkRenderingCore import vtkCamera, vtkColorTransferFunction, vtkVolume, vtkVolumeProperty

import samrvis
from samrvis.volumes import image_of, vessel_tree


def ramp(lo=0.0, hi=1.0):
    """Opacity 0 up to a third of [lo, hi], then a ramp to 0.6."""
    op = vtkPiecewiseFunction()
    op.AddPoint(lo, 0.0)
    op.AddPoint(lo + (hi - lo) / 3, 0.0)
    op.AddPoint(hi, 0.6)
    return op


def sparse_filter(img, opacity=None, unit=1.0 / 64, **settings):
    s = samrvis.vtkSAMRSparseVolume()
    s.SetInputData(img)
    if opacity is not None:
        s.SetScalarOpacity(opacity)
    s.SetScalarOpacityUnitDistance(unit)
    for k, v in settings.items():
        getattr(s, "Set" + k)(*(v if isinstance(v, tuple) else (v,)))
    return s


def finest_boxes(amr):
    """The finest level's AMR boxes as (lo, hi) cell index triples."""
    fine = amr.GetNumberOfLevels() - 1
    out = []
    for i in range(amr.GetNumberOfDataSets(fine)):
        lo, hi = [0] * 3, [0] * 3
        amr.GetAMRBox(fine, i).GetDimensions(lo, hi)
        out.append((np.array(lo), np.array(hi)))
    return out


def render(source, field, opacity, unit, size=96):
    colour = vtkColorTransferFunction()
    colour.AddRGBPoint(0.0, 0.2, 0.3, 0.9)
    colour.AddRGBPoint(1.0, 1.0, 0.8, 0.2)
    prop = vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(unit)
    mapper = samrvis.vtkSAMRVolumeMapper()
    mapper.SetInputConnection(source.GetOutputPort())
    mapper.SelectScalarArray(field)
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    cam = vtkCamera()
    cam.SetPosition(2.3, 1.7, 1.4)
    cam.SetFocalPoint(0.5, 0.5, 0.5)
    cam.SetViewUp(0, 0, 1)
    cam.SetViewAngle(30)
    out = vtkImageData()
    assert mapper.RenderImage(cam, vol, size, size, out)
    rgba = ns.vtk_to_numpy(out.GetPointData().GetScalars()).astype(float) / 255.0
    # Premultiplied, as composited: straight colour is noise where alpha is near 0.
    rgba[:, :3] *= rgba[:, 3:]
    return rgba


def psnr(a, b):
    mse = float(((a - b) ** 2).mean())
    return math.inf if mse == 0 else 10 * math.log10(1.0 / mse)


def test_vessel_tree_cover_is_complete_and_renders_like_the_full_grid():
    v = vessel_tree(97)
    img = image_of(v)
    op = ramp()
    s = sparse_filter(img, op)
    s.Update()
    amr = s.GetOutput()
    assert isinstance(amr, vtkOverlappingAMR) and amr.GetNumberOfLevels() >= 2
    assert s.GetRelevantCells() > 0
    assert s.GetEnclosedRelevantCells() == s.GetRelevantCells()
    assert s.GetCoveredCells() < 0.3 * s.GetVolumeCells()
    assert s.GetHierarchyBytes() < s.GetVolumeBytes() / 2
    # Independently of the filter's counts: every clearly opaque voxel (alpha > 0.05) is a
    # vertex of a finest-level box.
    opaque = np.argwhere(v > 1 / 3 + 0.05 * (2 / 3) / 0.6)[:, ::-1]  # x, y, z
    boxes = finest_boxes(amr)
    assert s.GetNumberOfBricks() == len(boxes) > 0
    inside = np.zeros(len(opaque), bool)
    for lo, hi in boxes:
        inside |= np.all((opaque >= lo) & (opaque <= hi + 1), axis=1)
    assert inside.all(), f"{(~inside).sum()} opaque voxels outside the bricks"
    # The finest level holds the voxels themselves.
    fine = amr.GetNumberOfLevels() - 1
    grid = amr.GetDataSet(fine, 0)
    lo, hi = boxes[0]
    got = ns.vtk_to_numpy(grid.GetPointData().GetArray("density")).reshape(hi[2] - lo[2] + 2, hi[1] - lo[1] + 2, -1)
    np.testing.assert_array_equal(got, v[lo[2]:hi[2] + 2, lo[1]:hi[1] + 2, lo[0]:hi[0] + 2])
    # The same picture as the full grid.
    full = sparse_filter(img, op, NumberOfLevels=1)
    a, b = render(s, "density", op, 1.0 / 64), render(full, "density", op, 1.0 / 64)
    assert b[:, 3].max() > 0.2, "the tree must be visible"
    assert psnr(a, b) >= 50.0


def test_octree_covers_the_same_cells_with_more_bricks():
    img = image_of(vessel_tree(129, seed=5))
    amr = sparse_filter(img, ramp())
    amr.Update()
    oct = sparse_filter(img, ramp())
    oct.SetMethodToOctree()
    oct.SetOctreeLeafSize(8)
    oct.Update()
    assert oct.GetOutput().GetNumberOfLevels() == 2
    assert oct.GetEnclosedRelevantCells() == oct.GetRelevantCells() == amr.GetRelevantCells()
    assert amr.GetNumberOfBricks() < oct.GetNumberOfBricks()
    for lo, hi in finest_boxes(oct.GetOutput()):
        assert np.all(lo % 8 == 0) and np.all((hi + 1) % 8 == 0)


def test_a_new_opacity_function_matches_a_fresh_filter():
    img = image_of(vessel_tree(65, seed=2))
    op = ramp()
    s = sparse_filter(img, op)
    s.Update()
    first = s.GetNumberOfBricks(), s.GetCoveredCells()
    op.AddPoint(0.2, 0.5)  # modifies the function: the filter re-executes
    s.Update()
    fresh = sparse_filter(img, op)
    fresh.Update()
    again = s.GetNumberOfBricks(), s.GetCoveredCells()
    assert again == (fresh.GetNumberOfBricks(), fresh.GetCoveredCells())
    assert again != first


def test_labels_of_a_segmented_cell_image():
    labels = np.zeros((40, 48, 56), np.uint8)
    labels[5:15, 10:30, 20:40] = 2
    labels[30:38, 0:8, 0:8] = 1
    img = vtkImageData()
    img.SetDimensions(57, 49, 41)
    a = vtkUnsignedCharArray()
    a.SetName("label")
    a.SetNumberOfValues(labels.size)
    for i, x in enumerate(labels.ravel()):
        a.SetValue(i, int(x))
    img.GetCellData().SetScalars(a)
    s = samrvis.vtkSAMRSparseVolume()
    s.SetInputData(img)
    s.AddLabel(2)
    s.SetNumberOfLevels(3)
    s.Update()
    assert s.GetRelevantCells() == s.GetEnclosedRelevantCells() == 10 * 20 * 20
    amr = s.GetOutput()
    for lo, hi in finest_boxes(amr):
        assert not (hi[0] < 8 and hi[1] < 8 and lo[2] >= 30)  # label 1 is left coarse
    grid = amr.GetDataSet(amr.GetNumberOfLevels() - 1, 0)
    assert grid.GetCellData().GetArray("label") is not None


def test_cell_data_of_the_shared_simulation_resampled_to_its_finest_level(datasets):
    reader, amr = datasets["amrex"].read()
    resample = vtkResampleToImage()
    resample.SetInputConnection(reader.GetOutputPort())
    resample.SetSamplingDimensions(97, 97, 97)
    resample.Update()
    img = resample.GetOutput()
    lo, hi = img.GetPointData().GetArray("phi").GetRange()
    op = vtkPiecewiseFunction()
    op.AddPoint(lo, 0.0)
    op.AddPoint(lo + 0.5 * (hi - lo), 0.0)
    op.AddPoint(hi, 0.8)
    b = img.GetBounds()
    unit = (b[1] - b[0]) / 20
    s = samrvis.vtkSAMRSparseVolume()
    s.SetInputConnection(resample.GetOutputPort())
    s.SetInputArrayToProcess(0, 0, 0, 0, "phi")
    s.SetScalarOpacity(op)
    s.SetScalarOpacityUnitDistance(unit)
    s.Update()
    assert 0 < s.GetRelevantCells() == s.GetEnclosedRelevantCells()
    assert s.GetCoveredCells() < s.GetVolumeCells()


def test_all_transparent_gives_the_root_and_a_blank_picture():
    img = image_of(vessel_tree(65))
    op = vtkPiecewiseFunction()
    op.AddPoint(0.0, 0.0)
    op.AddPoint(1.0, 0.0)
    s = sparse_filter(img, op)
    s.Update()
    assert s.GetOutput().GetNumberOfLevels() == 1
    assert s.GetNumberOfBricks() == 0 and s.GetRelevantCells() == 0
    assert render(s, "density", op, 1.0 / 64)[:, 3].max() == 0.0


def failure(flt):
    """The error text of a failed update (captured through VTK's output window)."""
    from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow

    win = vtkStringOutputWindow()
    old = vtkOutputWindow.GetInstance()
    vtkOutputWindow.SetInstance(win)
    try:
        flt.Update()
    finally:
        vtkOutputWindow.SetInstance(old)
    return win.GetOutput()


def test_bad_input_is_a_named_error():
    two_d = image_of(np.ones((1, 20, 20), np.float32))
    assert "3-D volume" in failure(sparse_filter(two_d, ramp()))
    vec = vtkImageData()
    vec.SetDimensions(9, 9, 9)
    a = vtkFloatArray()
    a.SetName("v")
    a.SetNumberOfComponents(3)
    a.SetNumberOfTuples(729)
    a.Fill(0.5)
    vec.GetPointData().SetScalars(a)
    assert "3 components" in failure(sparse_filter(vec, ramp()))
    values = np.full((9, 9, 9), 0.5, np.float32)
    values[4, 4, 4] = np.nan
    assert "not finite" in failure(sparse_filter(image_of(values), ramp()))
    ok = image_of(np.full((9, 9, 9), 0.5, np.float32))
    assert "no relevance criterion" in failure(sparse_filter(ok))
    named = sparse_filter(ok, ramp())
    named.SetInputArrayToProcess(0, 0, 0, 0, "nothing")
    assert "no array 'nothing'" in failure(named)
    assert "threshold" in failure(sparse_filter(ok, ramp(), OpacityThreshold=1.5))
    octree = sparse_filter(ok, ramp(), OctreeLeafSize=12)
    octree.SetMethodToOctree()
    assert "power of two" in failure(octree)
    for flt in (sparse_filter(two_d, ramp()),):
        flt.Update()
        assert flt.GetOutput().GetNumberOfLevels() == 0
