"""vtkSAMRContour from Python: one watertight surface across levels, where VTK 9.1's
per-block route (vtkCellDataToPointData + vtkContourFilter on each block) leaves cracks.

Run by ctest (see tests/CMakeLists.txt).
"""

import pytest

from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkFiltersCore import vtkAppendPolyData, vtkCellDataToPointData, vtkContourFilter

import samrvis

from test_decomposition import scale_in_place
from test_slice import domain_bounds


def edge_report(poly, bounds):
    """(open edges away from the domain boundary, edges used by > 2 triangles, edges traversed
    twice in one direction) after merging exactly coincident points."""
    pts = poly.GetPoints()
    key = {}
    merged = []
    on_boundary = []
    span = max(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4])
    for i in range(poly.GetNumberOfPoints()):
        x = pts.GetPoint(i)
        merged.append(key.setdefault(x, len(key)))
        on_boundary.append(any(abs(x[a] - bounds[2 * a + s]) < 1e-9 * span for a in range(3) for s in (0, 1)))
    boundary = [False] * len(key)
    for i, m in enumerate(merged):
        boundary[m] = boundary[m] or on_boundary[i]
    directed = {}
    from vtkmodules.vtkCommonCore import vtkIdList

    ids = vtkIdList()
    polys = poly.GetPolys()
    polys.InitTraversal()
    while polys.GetNextCell(ids):
        t = [merged[ids.GetId(k)] for k in range(ids.GetNumberOfIds())]
        for k in range(len(t)):
            e = (t[k], t[(k + 1) % len(t)])
            directed[e] = directed.get(e, 0) + 1
    undirected = {}
    for (a, b), n in directed.items():
        undirected[(min(a, b), max(a, b))] = undirected.get((min(a, b), max(a, b)), 0) + n
    open_edges = sum(1 for (a, b), n in undirected.items() if n == 1 and not (boundary[a] and boundary[b]))
    over = sum(1 for n in undirected.values() if n > 2)
    same_dir = sum(1 for n in directed.values() if n > 1)
    return open_edges, over, same_dir


def quantile(amr, name, q):
    vals = []
    for l in range(amr.GetNumberOfLevels()):
        for i in range(amr.GetNumberOfDataSets(l)):
            a = amr.GetDataSet(l, i).GetCellData().GetArray(name)
            vals += [a.GetComponent(k, 0) for k in range(a.GetNumberOfTuples())]
    vals.sort()
    return vals[int(q * (len(vals) - 1))]


def median(amr, name):
    return quantile(amr, name, 0.5)


def vtk_per_block(amr, name, iso):
    """VTK 9.1's route: point data per block, vtkContourFilter per block, appended."""
    append = vtkAppendPolyData()
    for l in range(amr.GetNumberOfLevels()):
        for i in range(amr.GetNumberOfDataSets(l)):
            c2p = vtkCellDataToPointData()
            c2p.SetInputData(amr.GetDataSet(l, i))
            c2p.Update()
            cf = vtkContourFilter()
            cf.SetInputConnection(c2p.GetOutputPort())
            cf.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, name)
            cf.SetValue(0, iso)
            cf.Update()
            append.AddInputData(cf.GetOutput())
    append.Update()
    return append.GetOutput()


@pytest.mark.parametrize("smooth", [False, True], ids=["faces", "smooth"])
def test_contour_is_watertight(dataset, smooth):
    name, arrays = dataset.name, dataset.arrays
    reader = dataset.reader()
    reader.Update()
    amr = reader.GetOutputDataObject(0)
    field = arrays[0]
    iso = median(amr, field)
    contour = samrvis.vtkSAMRContour()
    contour.SetInputConnection(reader.GetOutputPort())
    contour.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, field)
    contour.SetValue(0, iso)
    if smooth:
        contour.SetModeToSmooth()
    contour.Update()
    out = contour.GetOutput()
    assert out.GetNumberOfCells() > 0
    assert out.GetCellData().GetArray("level").GetNumberOfTuples() == out.GetNumberOfCells()
    assert out.GetPointData().GetNormals().GetNumberOfTuples() == out.GetNumberOfPoints()
    # Triangles come in 32-bit storage (ids below 2³¹), half the bytes of vtkIdType arrays.
    assert not out.GetPolys().IsStorage64Bit()
    assert edge_report(out, domain_bounds(amr)) == (0, 0, 0)
    if smooth:
        # The reduction only re-triangulates split cells: fewer triangles, still watertight.
        reduced = out.GetNumberOfCells()
        contour.ReductionOff()
        contour.Update()
        unreduced = contour.GetOutput()
        assert unreduced.GetNumberOfCells() >= reduced
        assert edge_report(unreduced, domain_bounds(amr)) == (0, 0, 0)


def test_vtk_route_cracks_where_samrvis_does_not(datasets):
    reader, amr = datasets["amrex"].read()  # AMReX: 3 levels, many boxes
    iso = median(amr, "phi")
    b = domain_bounds(amr)
    cracked = edge_report(vtk_per_block(amr, "phi", iso), b)[0]
    contour = samrvis.vtkSAMRContour()
    contour.SetInputConnection(reader.GetOutputPort())
    contour.SetValue(0, iso)
    contour.SetModeToSmooth()
    contour.Update()
    assert cracked > 0
    assert edge_report(contour.GetOutput(), b)[0] == 0


def test_several_values_and_errors(datasets):
    reader, amr = datasets["chombo"].read()
    lo, mid, hi = (quantile(amr, "phi", q) for q in (0.25, 0.5, 0.75))
    contour = samrvis.vtkSAMRContour()
    contour.SetInputConnection(reader.GetOutputPort())
    contour.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "phi")
    contour.Update()
    assert contour.GetOutput().GetNumberOfCells() == 0  # no values: empty, like vtkContourFilter
    contour.SetValue(0, mid)
    contour.Update()
    one = contour.GetOutput().GetNumberOfCells()
    contour.GenerateValues(3, lo, hi)
    contour.Update()
    assert contour.GetOutput().GetNumberOfCells() > one > 0
    from test_decomposition import run

    contour.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "no such array")
    ok, err = run(contour)
    assert not ok and "no such array" in err


def points_of(poly):
    return [poly.GetPoint(i) for i in range(poly.GetNumberOfPoints())]


def triangles_of(poly):
    conn = poly.GetPolys().GetConnectivityArray()
    return [conn.GetValue(i) for i in range(conn.GetNumberOfValues())]


@pytest.mark.parametrize("smooth", [False, True], ids=["faces", "smooth"])
def test_new_values_reuse_the_converted_input_and_input_changes_do_not(smooth, datasets):
    # The filter keeps its converted input (for Smooth its resampling, and the core's block
    # ranges and unit vertices) across executions while the input is unchanged: new values
    # must give what a fresh filter gives, and a modified input must be converted again.
    _, amr = datasets["chombo"].read()  # changed in place below; the reader is not rerun
    lo, mid, hi = (quantile(amr, "phi", q) for q in (0.3, 0.45, 0.6))

    def filt():
        c = samrvis.vtkSAMRContour()
        c.SetInputData(amr)
        c.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "phi")
        if smooth:
            c.SetModeToSmooth()
        return c

    kept = filt()
    for iso in (lo, mid, lo, hi):
        kept.SetValue(0, iso)
        kept.Update()
        fresh = filt()
        fresh.SetValue(0, iso)
        fresh.Update()
        assert kept.GetOutput().GetNumberOfCells() > 0
        assert points_of(kept.GetOutput()) == points_of(fresh.GetOutput())
        assert triangles_of(kept.GetOutput()) == triangles_of(fresh.GetOutput())
    # Doubling the field and the value gives the same surface, if the filter sees the change.
    before = points_of(kept.GetOutput())
    scale_in_place(amr, "phi", 2.0)
    kept.SetValue(0, 2.0 * hi)
    kept.Update()
    after = points_of(kept.GetOutput())
    assert len(after) == len(before)
    assert all(abs(p[a] - q[a]) < 1e-9 for p, q in zip(after, before) for a in range(3))


def test_a_kept_filter_follows_the_array_asked_for(datasets):
    # Only the array asked for is converted and kept: asking for another must convert again,
    # and give what a fresh filter gives (Enzo: cell arrays Density and Temperature).
    _, amr = datasets["enzo"].read()
    kept = samrvis.vtkSAMRContour()
    kept.SetInputData(amr)
    for name in ("Density", "Temperature", "Density"):
        iso = quantile(amr, name, 0.7)
        kept.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, name)
        kept.SetValue(0, iso)
        kept.Update()
        fresh = samrvis.vtkSAMRContour()
        fresh.SetInputData(amr)
        fresh.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, name)
        fresh.SetValue(0, iso)
        fresh.Update()
        assert kept.GetOutput().GetNumberOfCells() > 0
        assert kept.GetOutput().GetPointData().GetScalars().GetName() == name
        assert points_of(kept.GetOutput()) == points_of(fresh.GetOutput())
        assert triangles_of(kept.GetOutput()) == triangles_of(fresh.GetOutput())
    # No name: the first cell array by name, converted alone, the same as naming it.
    unnamed = samrvis.vtkSAMRContour()
    unnamed.SetInputData(amr)
    unnamed.SetValue(0, quantile(amr, "Dark_Matter_Density", 0.7))
    unnamed.Update()
    kept.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "Dark_Matter_Density")
    kept.SetValue(0, quantile(amr, "Dark_Matter_Density", 0.7))
    kept.Update()
    assert unnamed.GetOutput().GetNumberOfCells() > 0
    assert unnamed.GetOutput().GetPointData().GetScalars().GetName() == "Dark_Matter_Density"
    assert points_of(unnamed.GetOutput()) == points_of(kept.GetOutput())
    assert triangles_of(unnamed.GetOutput()) == triangles_of(kept.GetOutput())


def test_contour_executes_again_only_for_a_new_value(datasets):
    # As vtkContourFilter: setting a value the filter already has (ParaView pushes every
    # property on Apply) must not execute it again; a new value, or more values, must.
    reader, amr = datasets["chombo"].read()
    lo, hi = (quantile(amr, "phi", q) for q in (0.3, 0.6))
    c = samrvis.vtkSAMRContour()
    c.SetInputConnection(reader.GetOutputPort())
    c.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "phi")
    runs = []
    c.AddObserver(vtkCommand.StartEvent, lambda *_: runs.append(1))
    c.SetValue(0, lo)
    c.Update()
    assert len(runs) == 1
    c.SetValue(0, lo)
    c.SetNumberOfContours(1)
    c.Update()
    assert len(runs) == 1
    c.SetValue(0, hi)
    c.Update()
    assert len(runs) == 2
    c.SetValue(1, lo)
    c.Update()
    assert len(runs) == 3
    assert c.GetNumberOfContours() == 2
    c.GenerateValues(3, lo, hi)
    c.Update()
    assert len(runs) == 4
