"""vtkSAMRSlice from Python: the slice covers plane ∩ domain exactly once.

Run by ctest (see tests/CMakeLists.txt) or by hand:
    PYTHONPATH=build/lib/python3.11/site-packages /usr/bin/python3 -m pytest tests/python
"""

import itertools
import math

import pytest

from vtkmodules.vtkCommonDataModel import vtkDataObject

import samrvis

from test_decomposition import VALID, make_amr, run, scale_in_place


def polygon_areas(poly):
    """Area of each polygon of `poly` (convex, planar)."""
    pts = poly.GetPoints()
    areas = []
    ids = poly.GetPolys()
    ids.InitTraversal()
    from vtkmodules.vtkCommonCore import vtkIdList

    cell = vtkIdList()
    while ids.GetNextCell(cell):
        p = [pts.GetPoint(cell.GetId(k)) for k in range(cell.GetNumberOfIds())]
        s = [0.0, 0.0, 0.0]
        for k in range(1, len(p) - 1):
            a = [p[k][i] - p[0][i] for i in range(3)]
            b = [p[k + 1][i] - p[0][i] for i in range(3)]
            c = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
            s = [s[i] + c[i] for i in range(3)]
        areas.append(0.5 * math.sqrt(sum(x * x for x in s)))
    return areas


def level0_boxes(amr):
    """Physical bounds (lo, hi) of the level-0 boxes, from the VTK meta data."""
    out = []
    for i in range(amr.GetNumberOfDataSets(0)):
        bb = [0.0] * 6
        amr.GetBounds(0, i, bb)
        out.append(([bb[0], bb[2], bb[4]], [bb[1], bb[3], bb[5]]))
    return out


def domain_bounds(amr):
    """(xmin, xmax, ymin, ymax, zmin, zmax) of the level-0 boxes."""
    boxes = level0_boxes(amr)
    out = []
    for a in range(3):
        out += [min(b[0][a] for b in boxes), max(b[1][a] for b in boxes)]
    return out


def cross_section(amr, axis, pos):
    """Area of the domain (union of disjoint level-0 boxes) cut by x_axis = pos (half-open boxes)."""
    total = 0.0
    for lo, hi in level0_boxes(amr):
        if lo[axis] <= pos < hi[axis]:
            u, v = [a for a in range(3) if a != axis]
            total += (hi[u] - lo[u]) * (hi[v] - lo[v])
    return total


def box_plane_area(lo, hi, origin, normal):
    """Area of the convex polygon plane ∩ box [lo, hi]: the hull of the edge crossings."""
    corners = list(itertools.product(*[(lo[a], hi[a]) for a in range(3)]))
    d = lambda p: sum(normal[a] * (p[a] - origin[a]) for a in range(3))  # noqa: E731
    pts = []
    for p, q in itertools.combinations(corners, 2):
        if sum(p[a] != q[a] for a in range(3)) != 1:
            continue  # not an edge
        dp, dq = d(p), d(q)
        if (dp < 0) != (dq < 0) or dp == 0:
            t = dp / (dp - dq) if dp != dq else 0.0
            pts.append([p[a] + t * (q[a] - p[a]) for a in range(3)])
    if len(pts) < 3:
        return 0.0
    c = [sum(p[a] for p in pts) / len(pts) for a in range(3)]
    n = normal
    # An orthonormal frame of the plane.
    e1 = [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0]
    nn = math.sqrt(sum(x * x for x in n))
    nu = [x / nn for x in n]
    dot = sum(e1[a] * nu[a] for a in range(3))
    e1 = [e1[a] - dot * nu[a] for a in range(3)]
    l1 = math.sqrt(sum(x * x for x in e1))
    e1 = [x / l1 for x in e1]
    e2 = [nu[1] * e1[2] - nu[2] * e1[1], nu[2] * e1[0] - nu[0] * e1[2], nu[0] * e1[1] - nu[1] * e1[0]]
    uv = [
        (sum((p[a] - c[a]) * e1[a] for a in range(3)), sum((p[a] - c[a]) * e2[a] for a in range(3)))
        for p in pts
    ]
    uv.sort(key=lambda w: math.atan2(w[1], w[0]))
    area = 0.0
    for k in range(len(uv)):
        (x0, y0), (x1, y1) = uv[k], uv[(k + 1) % len(uv)]
        area += x0 * y1 - x1 * y0
    return 0.5 * abs(area)


def is_box(amr):
    """Whether the level-0 boxes fill their bounding box."""
    boxes = level0_boxes(amr)
    lo = [min(b[0][a] for b in boxes) for a in range(3)]
    hi = [max(b[1][a] for b in boxes) for a in range(3)]
    vol = sum(math.prod(b[1][a] - b[0][a] for a in range(3)) for b in boxes)
    return abs(vol - math.prod(hi[a] - lo[a] for a in range(3))) <= 1e-12 * vol, lo, hi


def check_arrays(poly, name, cell):
    cd, pd = poly.GetCellData(), poly.GetPointData()
    level = cd.GetArray("level")
    assert level is not None and level.GetNumberOfTuples() == poly.GetNumberOfCells()
    assert cd.GetArray("patch_id").GetNumberOfTuples() == poly.GetNumberOfCells()
    if name is None:
        return
    arr = (cd if cell else pd).GetArray(name)
    assert arr is not None, f"no {'cell' if cell else 'point'} array {name}"
    n = poly.GetNumberOfCells() if cell else poly.GetNumberOfPoints()
    assert arr.GetNumberOfTuples() == n


def test_import():
    f = samrvis.vtkSAMRSlice()
    assert f.GetNormal() == (0.0, 0.0, 1.0)
    assert f.GetOrigin() == (0.0, 0.0, 0.0)
    assert f.GetUseDomainCentre()
    assert f.GetMaxLevel() == -1


def test_hand_built_cell_and_point():
    amr = make_amr(VALID)
    f = samrvis.vtkSAMRSlice()
    f.SetInputData(amr)
    # Default array: the first one (density, cell data).
    ok, err = run(f)
    assert ok, err
    check_arrays(f.GetOutput(), "density", cell=True)
    assert f.GetOutput().GetCellData().GetArray("level").GetRange()[1] == 0
    # Through level 1 (z in [4, 5)).
    f.UseDomainCentreOff()
    f.SetOrigin(0.0, 0.0, 4.4)
    ok, err = run(f)
    assert ok, err
    poly = f.GetOutput()
    check_arrays(poly, "density", cell=True)
    assert poly.GetCellData().GetArray("level").GetRange()[1] == 1
    b = domain_bounds(amr)
    assert sum(polygon_areas(poly)) == pytest.approx((b[1] - b[0]) * (b[3] - b[2]), rel=1e-9)

    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "temperature")
    ok, err = run(f)
    assert ok, err
    check_arrays(f.GetOutput(), "temperature", cell=False)
    assert f.GetOutput().GetCellData().GetArray("temperature") is None


def test_an_origin_set_places_the_plane_there():
    """UseDomainCentre is on by default, yet SetOrigin alone moves the plane (it used to be
    ignored until UseDomainCentreOff); UseDomainCentreOn goes back to the centre."""
    amr = make_amr(VALID)
    b = domain_bounds(amr)
    f = samrvis.vtkSAMRSlice()
    f.SetInputData(amr)

    def heights():
        ok, err = run(f)
        assert ok, err
        pts = f.GetOutput().GetPoints()
        assert pts is not None and pts.GetNumberOfPoints() > 0
        return {round(pts.GetPoint(i)[2], 12) for i in range(pts.GetNumberOfPoints())}

    assert heights() == {round(0.5 * (b[4] + b[5]), 12)}
    f.SetOrigin(0.0, 0.0, 4.4)  # through level 1, not the centre
    assert not f.GetUseDomainCentre()
    assert heights() == {4.4}
    f.SetOrigin([0.0, 0.0, 3.2])
    assert heights() == {3.2}
    f.UseDomainCentreOn()
    assert heights() == {round(0.5 * (b[4] + b[5]), 12)}


def test_errors():
    amr = make_amr(VALID)
    f = samrvis.vtkSAMRSlice()
    f.SetInputData(amr)
    f.SetNormal(0, 0, 0)
    ok, err = run(f)
    assert not ok and err
    assert f.GetOutput().GetNumberOfCells() == 0
    f.SetNormal(0, 1, 0)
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
    b = domain_bounds(amr)
    centre = [0.5 * (b[2 * a] + b[2 * a + 1]) for a in range(3)]
    f = samrvis.vtkSAMRSlice()
    f.SetInputConnection(reader.GetOutputPort())
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, arrays[0])
    flat = [a for a in range(3) if b[2 * a + 1] - b[2 * a] <= 0]
    for axis in range(3):
        if flat and axis not in flat:
            continue
        normal = [0.0, 0.0, 0.0]
        normal[axis] = 1.0
        f.SetNormal(normal)
        ok, err = run(f)
        assert ok, err
        poly = f.GetOutput()
        assert poly.GetNumberOfCells() > 0
        check_arrays(poly, arrays[0], cell=True)
        expected = cross_section(amr, axis, centre[axis])
        got = sum(polygon_areas(poly))
        assert got == pytest.approx(expected, rel=1e-9), f"axis {axis}"
        # No polygon is finer than the finest level.
        assert poly.GetCellData().GetArray("level").GetRange()[1] <= amr.GetNumberOfLevels() - 1

    box, lo, hi = is_box(amr)
    if flat or not box:
        return
    normal = [0.3, -0.2, 1.0]
    f.SetNormal(normal)
    ok, err = run(f)
    assert ok, err
    expected = box_plane_area(lo, hi, centre, normal)
    assert expected > 0
    assert sum(polygon_areas(f.GetOutput())) == pytest.approx(expected, rel=1e-9)
    check_arrays(f.GetOutput(), arrays[0], cell=True)

    # Coarser cut: the same area.
    f.SetMaxLevel(0)
    ok, err = run(f)
    assert ok, err
    assert sum(polygon_areas(f.GetOutput())) == pytest.approx(expected, rel=1e-9)
    assert f.GetOutput().GetCellData().GetArray("level").GetRange()[1] == 0


def test_a_modified_input_is_sliced_again(datasets):
    # The filter keeps its converted input between executions (a moved plane reuses it);
    # changing the input's data must show in the next slice.
    _, amr = datasets["chombo"].read()  # changed in place below; the reader is not rerun
    name = datasets["chombo"].arrays[0]
    f = samrvis.vtkSAMRSlice()
    f.SetInputData(amr)
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, name)

    def values():
        ok, err = run(f)
        assert ok, err
        a = f.GetOutput().GetCellData().GetArray(name)
        return [a.GetValue(i) for i in range(a.GetNumberOfTuples())]

    before = values()
    f.SetNormal(0.0, 1.0, 0.0)
    moved = values()
    f.SetNormal(0.0, 0.0, 1.0)
    assert values() == before and moved != before
    scale_in_place(amr, name, 2.0)
    assert values() == [2.0 * v for v in before]


def test_arrays_read_in_place_are_checked_before_every_use(datasets):
    # The cached conversion reads the input's arrays where they are (issue 18, no second
    # copy). An array written and marked modified, or whose buffer VTK reallocated, with
    # neither the data set nor the AMR marked modified, must be converted again, not read
    # stale or freed (valgrind runs this file too); a dropped input must stay readable.
    _, amr = datasets["chombo"].read()
    name = datasets["chombo"].arrays[0]
    f = samrvis.vtkSAMRSlice()
    f.SetInputData(amr)
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, name)

    def values():
        f.Modified()  # the filter runs again; its input does not say it changed
        ok, err = run(f)
        assert ok, err
        a = f.GetOutput().GetCellData().GetArray(name)
        return [a.GetValue(i) for i in range(a.GetNumberOfTuples())]

    def arrays():
        for l in range(amr.GetNumberOfLevels()):
            for i in range(amr.GetNumberOfDataSets(l)):
                yield amr.GetDataSet(l, i).GetCellData().GetArray(name)

    before = values()
    assert any(v != 0.0 for v in before)
    for a in arrays():  # values written, the array marked modified
        for k in range(a.GetNumberOfTuples()):
            a.SetValue(k, 3.0 * a.GetValue(k))
        a.Modified()
    assert values() == [3.0 * v for v in before]
    for a in arrays():  # a new buffer (the old one freed), nothing marked modified
        n = a.GetNumberOfTuples()
        old = [a.GetValue(k) for k in range(n)]
        a.Resize(4 * n)
        a.SetNumberOfTuples(n)
        for k in range(n):
            a.SetValue(k, -old[k])
    assert values() == [-3.0 * v for v in before]
    # The input dropped while the cache holds its arrays, then another one.
    f.SetInputData(None)
    del amr
    _, fresh = datasets["chombo"].read()
    f.SetInputData(fresh)
    assert values() == before
