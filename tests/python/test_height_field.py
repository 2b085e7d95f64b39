"""vtkSAMRHeightField from Python: bars for cell data, an edge-manifold C0 triangle mesh for
point data (no T-vertices at level boundaries), on hand-built and shared data."""

import pytest

from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkFiltersCore import vtkCleanPolyData, vtkFeatureEdges

import samrvis

from test_decomposition import make_amr, run, VALID


def non_manifold_edges(poly):
    clean = vtkCleanPolyData()
    clean.SetInputData(poly)
    clean.SetTolerance(0.0)
    clean.PointMergingOn()
    edges = vtkFeatureEdges()
    edges.SetInputConnection(clean.GetOutputPort())
    edges.BoundaryEdgesOff()
    edges.FeatureEdgesOff()
    edges.ManifoldEdgesOff()
    edges.NonManifoldEdgesOn()
    edges.Update()
    return edges.GetOutput().GetNumberOfCells()


def check_mesh(poly, name, axis, position, scale, lo, hi):
    assert poly.GetNumberOfCells() > 0
    polys = poly.GetPolys()
    assert polys.GetNumberOfCells() == poly.GetNumberOfCells()
    assert polys.GetMaxCellSize() == 3
    values = poly.GetPointData().GetArray(name)
    assert values is not None and values.GetNumberOfTuples() == poly.GetNumberOfPoints()
    for p in range(0, poly.GetNumberOfPoints(), max(1, poly.GetNumberOfPoints() // 500)):
        x = poly.GetPoint(p)
        # The filter takes the domain centre from vtkOverlappingAMR::GetBounds, which VTK
        # keeps in float precision for some readers.
        tol = 1e-6 * (hi[axis] - lo[axis])
        assert x[axis] == pytest.approx(position + scale * values.GetValue(p), rel=1e-9, abs=tol)
        for a in range(3):
            if a != axis:
                tol = 1e-6 * (hi[a] - lo[a])  # VTK stores some bounds in float precision
                assert lo[a] - tol <= x[a] <= hi[a] + tol


def test_import():
    f = samrvis.vtkSAMRHeightField()
    assert f.GetAxis() == 2
    assert f.GetScaleFactor() == 1.0
    assert f.GetUseDomainCentre()
    assert f.GetMaxLevel() == -1


def test_hand_built():
    amr = make_amr(VALID)
    lo, hi = (1.0, 2.0, 3.0), (5.0, 6.0, 7.0)
    f = samrvis.vtkSAMRHeightField()
    f.SetInputData(amr)
    f.UseDomainCentreOff()
    f.SetAxis(1)
    f.SetPosition(3.3)  # through level 1
    f.SetScaleFactor(0.01)
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "temperature")
    ok, err = run(f)
    assert ok, err
    check_mesh(f.GetOutput(), "temperature", 1, 3.3, 0.01, lo, hi)
    assert non_manifold_edges(f.GetOutput()) == 0

    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "density")
    ok, err = run(f)
    assert ok, err
    check_mesh(f.GetOutput(), "density", 1, 3.3, 0.01, lo, hi)


def test_a_position_set_places_the_slice_there():
    """UseDomainCentre is on by default, yet SetPosition alone moves the slice; UseDomainCentreOn
    goes back to the centre."""
    amr = make_amr(VALID)
    lo, hi = (1.0, 2.0, 3.0), (5.0, 6.0, 7.0)
    f = samrvis.vtkSAMRHeightField()
    f.SetInputData(amr)
    f.SetAxis(1)
    f.SetScaleFactor(0.01)
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "density")
    f.SetPosition(3.3)
    assert not f.GetUseDomainCentre()
    ok, err = run(f)
    assert ok, err
    check_mesh(f.GetOutput(), "density", 1, 3.3, 0.01, lo, hi)
    f.UseDomainCentreOn()
    ok, err = run(f)
    assert ok, err
    check_mesh(f.GetOutput(), "density", 1, 0.5 * (lo[1] + hi[1]), 0.01, lo, hi)


def test_errors():
    f = samrvis.vtkSAMRHeightField()
    f.SetInputData(make_amr(VALID))
    f.SetAxis(3)
    ok, err = run(f)
    assert not ok and "Axis" in err
    assert f.GetOutput().GetNumberOfCells() == 0
    f.SetAxis(2)
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "nope")
    ok, err = run(f)
    assert not ok and "nope" in err
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "density")
    ok, err = run(f)
    assert ok, err


def test_dataset(dataset):
    name, arrays = dataset.name, dataset.arrays
    reader = dataset.reader()
    reader.Update()
    amr = reader.GetOutputDataObject(0)
    bb = [0.0] * 6
    lo, hi = [float("inf")] * 3, [float("-inf")] * 3
    for i in range(amr.GetNumberOfDataSets(0)):
        amr.GetBounds(0, i, bb)
        lo = [min(lo[a], bb[2 * a]) for a in range(3)]
        hi = [max(hi[a], bb[2 * a + 1]) for a in range(3)]
    centre = 0.5 * (lo[2] + hi[2])

    # Cell data: bars.
    f = samrvis.vtkSAMRHeightField()
    f.SetInputConnection(reader.GetOutputPort())
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, arrays[0])
    ok, err = run(f)
    assert ok, err
    check_mesh(f.GetOutput(), arrays[0], 2, centre, 1.0, lo, hi)

    # Point data (resampled): an edge-manifold triangle mesh.
    c2p = samrvis.vtkSAMRCellToPoint()
    c2p.SetInputConnection(reader.GetOutputPort())
    c2p.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, arrays[0])
    f.SetInputConnection(c2p.GetOutputPort())
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, arrays[0])
    ok, err = run(f)
    assert ok, err
    check_mesh(f.GetOutput(), arrays[0], 2, centre, 1.0, lo, hi)
    assert non_manifold_edges(f.GetOutput()) == 0
