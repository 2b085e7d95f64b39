"""vtkSAMRCellToPoint from Python: same structure, (n+1)^3 point values per block, linear
functions reproduced exactly away from the domain boundary, output usable by vtkSAMRSlice."""

import pytest

from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkCommonDataModel import vtkDataObject

import samrvis

from test_decomposition import build_amr, make_amr, run, VALID


def linear(p):
    return 1.5 + 2.0 * p[0] - 3.0 * p[1] + 0.5 * p[2]


def make_linear_amr(level_boxes, h0=0.5, origin=(1.0, 2.0, 3.0), ratio=2):
    """A vtkOverlappingAMR whose cell arrays 'f' and 'g' are `linear` at the cell centres."""

    def fill(grid, _l, _i):
        f = vtkDoubleArray()
        f.SetName("f")
        f.SetNumberOfValues(grid.GetNumberOfCells())
        for c in range(grid.GetNumberOfCells()):
            bb = grid.GetCell(c).GetBounds()
            f.SetValue(c, linear([0.5 * (bb[2 * a] + bb[2 * a + 1]) for a in range(3)]))
        grid.GetCellData().AddArray(f)
        g = vtkDoubleArray()
        g.DeepCopy(f)
        g.SetName("g")
        grid.GetCellData().AddArray(g)

    return build_amr(level_boxes, fill, h0, origin, ratio)


def check_structure(inp, out, name):
    assert out.GetNumberOfLevels() == inp.GetNumberOfLevels()
    for l in range(inp.GetNumberOfLevels()):
        assert out.GetNumberOfDataSets(l) == inp.GetNumberOfDataSets(l)
        hi_, ho = [0.0] * 3, [0.0] * 3
        inp.GetSpacing(l, hi_)
        out.GetSpacing(l, ho)
        assert hi_ == ho
        for i in range(inp.GetNumberOfDataSets(l)):
            lo, hi = [0] * 3, [0] * 3
            inp.GetAMRBox(l, i).GetDimensions(lo, hi)
            lo2, hi2 = [0] * 3, [0] * 3
            out.GetAMRBox(l, i).GetDimensions(lo2, hi2)
            assert (lo, hi) == (lo2, hi2)
            g = out.GetDataSet(l, i)
            arr = g.GetPointData().GetArray(name)
            assert arr is not None
            n = 1
            for a in range(3):
                n *= hi[a] - lo[a] + 2
            assert arr.GetNumberOfTuples() == n == g.GetNumberOfPoints()


def test_import():
    f = samrvis.vtkSAMRCellToPoint()
    assert f.GetOutputPortInformation(0) is not None


def test_linear_field_is_reproduced():
    boxes = [
        [((0, 0, 0), (7, 7, 7))],
        [((4, 4, 4), (7, 7, 7)), ((8, 4, 4), (11, 9, 7))],
        [((18, 10, 10), (21, 15, 13))],
    ]
    amr = make_linear_amr(boxes)
    f = samrvis.vtkSAMRCellToPoint()
    f.SetInputData(amr)
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "f")
    ok, err = run(f)
    assert ok, err
    out = f.GetOutput()
    check_structure(amr, out, "f")
    lo_d = [1.0, 2.0, 3.0]
    hi_d = [lo_d[a] + 8 * 0.5 for a in range(3)]
    checked = 0
    for l in range(out.GetNumberOfLevels()):
        for i in range(out.GetNumberOfDataSets(l)):
            g = out.GetDataSet(l, i)
            arr = g.GetPointData().GetArray("f")
            # The other cell arrays are passed on (no ghost layers in the input).
            assert g.GetCellData().GetArray("g") is not None
            assert g.GetCellData().GetArray("f") is None
            for p in range(g.GetNumberOfPoints()):
                x = g.GetPoint(p)
                if any(abs(x[a] - lo_d[a]) < 1e-12 or abs(x[a] - hi_d[a]) < 1e-12 for a in range(3)):
                    continue
                assert arr.GetValue(p) == pytest.approx(linear(x), abs=1e-12), (l, i, x)
                checked += 1
    assert checked > 500


def test_feeds_slice():
    amr = make_linear_amr([[((0, 0, 0), (7, 7, 7))], [((4, 4, 4), (7, 7, 7))]])
    c2p = samrvis.vtkSAMRCellToPoint()
    c2p.SetInputData(amr)
    s = samrvis.vtkSAMRSlice()
    s.SetInputConnection(c2p.GetOutputPort())
    s.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "f")
    s.UseDomainCentreOff()
    s.SetOrigin(0.0, 0.0, 4.6)
    s.SetNormal(0.1, 0.2, 1.0)
    ok, err = run(s)
    assert ok, err
    poly = s.GetOutput()
    arr = poly.GetPointData().GetArray("f")
    assert arr is not None and arr.GetNumberOfTuples() == poly.GetNumberOfPoints() > 0
    assert poly.GetCellData().GetArray("f") is None
    # Linear data: the C0 interpolant of the resampled field is the field, away from the
    # cells at the domain boundary (where the resampling extrapolates by a constant).
    interior = 0
    m = 0.5 + 1e-9
    for p in range(poly.GetNumberOfPoints()):
        x = poly.GetPoint(p)
        if all(lo + m < x[a] < lo + 4.0 - m for a, lo in enumerate((1.0, 2.0, 3.0))):
            assert arr.GetValue(p) == pytest.approx(linear(x), abs=1e-9)
            interior += 1
    assert interior > 0


def test_errors():
    f = samrvis.vtkSAMRCellToPoint()
    f.SetInputData(make_amr(VALID))
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "temperature")
    ok, err = run(f)
    assert not ok and "temperature" in err
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "nope")
    ok, err = run(f)
    assert not ok and "nope" in err
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "density")
    ok, err = run(f)
    assert ok, err


def test_dataset(dataset):
    name, arrays = dataset.name, dataset.arrays
    reader = dataset.reader()
    f = samrvis.vtkSAMRCellToPoint()
    f.SetInputConnection(reader.GetOutputPort())
    f.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, arrays[0])
    ok, err = run(f)
    assert ok, err
    check_structure(reader.GetOutputDataObject(0), f.GetOutput(), arrays[0])
