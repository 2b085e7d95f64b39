"""vtkSAMRDecomposition from Python (Debian python3-vtk9 + the samrvis package).

Run by ctest with PYTHONPATH pointing at the build tree's site dir, or by hand:
    PYTHONPATH=build/lib/python3.11/site-packages /usr/bin/python3 -m pytest tests/python
Data sets come from $SAMRVIS_DATA_DIR (default: ../shared/data next to the repository), as
tests/conftest.py lists them; tests of a missing data set are skipped.
"""

import pytest

from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkFloatArray
from vtkmodules.vtkCommonDataModel import vtkAMRBox, vtkOverlappingAMR, vtkUniformGrid

import samrvis

VTK_XYZ_GRID = 8  # vtkStructuredData.h (a macro, not wrapped)

class Errors:
    """Collects ErrorEvents of a filter and its executive (so they are not printed)."""

    def __init__(self, algorithm):
        self.messages = []

        @calldata_type(VTK_STRING)
        def on_error(_obj, _event, message):
            self.messages.append(message)

        self._callback = on_error
        self._tags = [
            (algorithm, algorithm.AddObserver("ErrorEvent", on_error)),
            (algorithm.GetExecutive(), algorithm.GetExecutive().AddObserver("ErrorEvent", on_error)),
        ]

    def remove(self):
        for obj, tag in self._tags:
            obj.RemoveObserver(tag)


def run(filt):
    """Updates `filt`; returns (ok, error text)."""
    errors = Errors(filt)
    try:
        ok = filt.GetExecutive().Update() == 1 and not errors.messages
    finally:
        errors.remove()
    return ok, "\n".join(errors.messages)


def scale_in_place(amr, name, factor):
    """Multiplies cell array `name` of every block by `factor` and marks `amr` modified (a
    changed input, same object)."""
    for l in range(amr.GetNumberOfLevels()):
        for i in range(amr.GetNumberOfDataSets(l)):
            a = amr.GetDataSet(l, i).GetCellData().GetArray(name)
            for k in range(a.GetNumberOfTuples()):
                a.SetComponent(k, 0, factor * a.GetComponent(k, 0))
            a.Modified()
    amr.Modified()


def domain_volume(amr):
    h = [0.0] * 3
    amr.GetSpacing(0, h)
    cells = 0
    for i in range(amr.GetNumberOfDataSets(0)):
        lo, hi = [0] * 3, [0] * 3
        amr.GetAMRBox(0, i).GetDimensions(lo, hi)
        n = 1
        for a in range(3):
            n *= max(1, hi[a] - lo[a] + 1)
        cells += n
    return cells * h[0] * h[1] * h[2]


def blocks(poly):
    """(bounds, level, refined, patch) per block of a vtkSAMRDecomposition output."""
    ncells, npts = poly.GetNumberOfCells(), poly.GetNumberOfPoints()
    assert ncells % 6 == 0 and npts == 8 * (ncells // 6)
    cd = poly.GetCellData()
    arrays = {name: cd.GetArray(name) for name in ("level", "refined", "patch_id", "block_id")}
    for name, arr in arrays.items():
        assert arr is not None, f"cell array {name} missing"
        assert arr.GetNumberOfTuples() == ncells
    out = []
    for b in range(ncells // 6):
        pts = [poly.GetPoint(8 * b + k) for k in range(8)]
        bounds = []
        for a in range(3):
            bounds += [min(p[a] for p in pts), max(p[a] for p in pts)]
        values = {}
        for name, arr in arrays.items():
            vals = {arr.GetValue(6 * b + f) for f in range(6)}
            assert len(vals) == 1, f"block {b}: {name} differs between faces"
            values[name] = vals.pop()
        out.append((bounds, values["level"], values["refined"], values["patch_id"]))
    return out


def volume(bounds):
    return (bounds[1] - bounds[0]) * (bounds[3] - bounds[2]) * (bounds[5] - bounds[4])


def check_cover(poly, amr, max_level=-1):
    """Leaf blocks: inside the domain, pairwise disjoint, volumes summing to the domain's."""
    bl = blocks(poly)
    assert bl, "no blocks"
    finest = amr.GetNumberOfLevels() - 1 if max_level < 0 else max_level
    for bounds, level, refined, patch in bl:
        assert 0 <= level <= finest
        assert 0 <= patch < amr.GetNumberOfDataSets(level)
        assert refined == 0 or level == finest
        assert volume(bounds) > 0
    dom = domain_volume(amr)
    total = sum(volume(b[0]) for b in bl)
    assert abs(total - dom) <= 1e-9 * dom, f"leaf volume {total!r} != domain volume {dom!r}"
    boxes = sorted((b[0] for b in bl), key=lambda bb: bb[0])
    for i, p in enumerate(boxes):
        for q in boxes[i + 1 :]:
            if q[0] >= p[1]:
                break
            ov = 1.0
            for a in range(3):
                ov *= max(0.0, min(p[2 * a + 1], q[2 * a + 1]) - max(p[2 * a], q[2 * a]))
            assert ov <= 1e-9 * min(volume(p), volume(q)), f"blocks {p} and {q} overlap"
    return len(bl)


# --- hand-built hierarchies ---------------------------------------------------------------

def build_amr(level_boxes, fill, h0=0.5, origin=(1.0, 2.0, 3.0), ratio=2):
    """A vtkOverlappingAMR with the given boxes per level (ratio `ratio`, level-0 spacing
    `h0`); `fill(grid, level, index)` adds the arrays of each block's vtkUniformGrid."""
    amr = vtkOverlappingAMR()
    amr.Initialize(len(level_boxes), [len(b) for b in level_boxes])
    amr.SetOrigin(origin)
    amr.SetGridDescription(VTK_XYZ_GRID)
    h = h0
    for l, boxes in enumerate(level_boxes):
        if l > 0:
            h /= ratio
        amr.SetSpacing(l, [h, h, h])
        amr.SetRefinementRatio(l, ratio)
        for i, (lo, hi) in enumerate(boxes):
            amr.SetAMRBox(l, i, vtkAMRBox(lo, hi))
            grid = vtkUniformGrid()
            grid.SetOrigin([origin[a] + h * lo[a] for a in range(3)])
            grid.SetSpacing(h, h, h)
            grid.SetDimensions([hi[a] - lo[a] + 2 for a in range(3)])
            fill(grid, l, i)
            amr.SetDataSet(l, i, grid)
    return amr


def make_amr(level_boxes, h0=0.5, origin=(1.0, 2.0, 3.0), ratio=2, short=None):
    """A vtkOverlappingAMR with a cell array 'density' and a point array 'temperature'.
    `short` = (level, block) makes that block's density one value too short."""

    def fill(grid, l, i):
        nc = grid.GetNumberOfCells()
        density = vtkDoubleArray()
        density.SetName("density")
        n = nc - 1 if short == (l, i) else nc
        density.SetNumberOfValues(n)
        for c in range(n):
            density.SetValue(c, float(c))
        temperature = vtkFloatArray()
        temperature.SetName("temperature")
        temperature.SetNumberOfValues(grid.GetNumberOfPoints())
        for p in range(grid.GetNumberOfPoints()):
            temperature.SetValue(p, 0.5 * p)
        grid.GetCellData().AddArray(density)
        grid.GetPointData().AddArray(temperature)

    return build_amr(level_boxes, fill, h0, origin, ratio)


def with_level0(amr, spacing=None, box=None):
    """`amr` with level 0's spacing or its first AMR box replaced (the grids unchanged)."""
    if spacing is not None:
        amr.SetSpacing(0, spacing)
    if box is not None:
        amr.SetAMRBox(0, 0, vtkAMRBox(*box))
    return amr


VALID = [
    [((0, 0, 0), (7, 7, 7))],
    [((4, 4, 4), (7, 7, 7)), ((8, 4, 4), (11, 9, 7))],
]


def test_import():
    assert hasattr(samrvis, "vtkSAMRDecomposition")
    f = samrvis.vtkSAMRDecomposition()
    assert f.GetMaxLevel() == -1
    assert f.GetLeavesOnly()
    assert f.GetSummary() == ""


def test_hand_built():
    amr = make_amr(VALID)
    f = samrvis.vtkSAMRDecomposition()
    f.SetInputData(amr)
    ok, err = run(f)
    assert ok, err
    n = check_cover(f.GetOutput(), amr)
    assert n > 0
    summary = f.GetSummary()
    assert "array density (cell)" in summary
    assert "array temperature (point)" in summary

    f.SetMaxLevel(0)
    ok, err = run(f)
    assert ok, err
    check_cover(f.GetOutput(), amr, max_level=0)
    assert f.GetOutput().GetCellData().GetArray("level").GetRange()[1] == 0

    f.SetMaxLevel(-1)
    f.LeavesOnlyOff()
    ok, err = run(f)
    assert ok, err
    bl = blocks(f.GetOutput())
    assert len(bl) > n
    assert any(b[2] == 1 for b in bl)


@pytest.mark.parametrize(
    "name, amr, expected",
    [
        (
            "overlap",
            make_amr([VALID[0], [((4, 4, 4), (7, 7, 7)), ((6, 4, 4), (9, 7, 7))]]),
            ["level 1", "overlap"],
        ),
        ("empty", vtkOverlappingAMR(), ["empty AMR input"]),
        ("zero spacing", with_level0(make_amr(VALID), spacing=[0.5, 0.0, 0.5]), ["level 0", "spacing", "not finite and positive"]),
        ("inverted box", with_level0(make_amr(VALID), box=((7, 0, 0), (0, 7, 7))), ["empty box"]),
        (
            "2-D level 0, 3-D level 1",
            with_level0(make_amr([[((0, 0, 0), (7, 7, 7))], [((4, 4, 0), (7, 7, 1))]]), box=((0, 0, 0), (7, 7, -1))),
            ["level 1 block 0", "flat (2-D)"],
        ),
    ],
)
def test_malformed(name, amr, expected):
    f = samrvis.vtkSAMRDecomposition()
    f.SetInputData(amr)
    ok, err = run(f)
    assert not ok, f"{name}: malformed input accepted"
    for e in expected:
        assert e in err, f"{name}: error lacks {e!r}: {err}"
    assert f.GetOutput().GetNumberOfCells() == 0
    assert f.GetSummary() == ""
    # The same filter recovers on a valid input.
    f.SetInputData(make_amr(VALID))
    ok, err = run(f)
    assert ok, err


def test_bad_array_is_skipped_not_fatal():
    """An array that fails validation (here one block's density one value short) is left
    out with a warning naming it; the filters that do not use it run, and one that asks for
    it fails with the reason."""
    amr = make_amr(VALID, short=(1, 0))
    f = samrvis.vtkSAMRDecomposition()
    f.SetInputData(amr)
    warnings = []

    @calldata_type(VTK_STRING)
    def on_warning(_obj, _event, message):
        warnings.append(message)

    f.AddObserver("WarningEvent", on_warning)
    ok, err = run(f)
    assert ok, err
    assert check_cover(f.GetOutput(), amr) > 0
    assert any("'density' skipped" in w and "level 1, patch 0" in w for w in warnings), warnings
    assert "array density rejected" in f.GetSummary()
    assert "array temperature (point)" in f.GetSummary()

    # A filter converts only the array it asks for: the bad one is neither read nor named.
    warnings.clear()
    c = samrvis.vtkSAMRContour()
    c.SetInputData(amr)
    c.SetValue(0, 10.0)
    c.SetInputArrayToProcess(0, 0, 0, 0, "temperature")
    c.AddObserver("WarningEvent", on_warning)
    ok, err = run(c)
    assert ok, err
    assert c.GetOutput().GetNumberOfCells() > 0
    assert not warnings, warnings
    # An unknown name still lists every usable array.
    c.SetInputArrayToProcess(0, 0, 0, 0, "pressure")
    ok, err = run(c)
    assert not ok
    assert "unknown array 'pressure'" in err and "available: temperature" in err, err
    # Without a name the default (the first cell array) is the bad one: it is named, not
    # silently replaced by another array.
    d = samrvis.vtkSAMRContour()
    d.SetInputData(amr)
    d.SetValue(0, 10.0)
    ok, err = run(d)
    assert not ok
    assert "'density' (the default) cannot be used" in err and "length" in err, err
    c.SetInputArrayToProcess(0, 0, 0, 1, "density")
    ok, err = run(c)
    assert not ok
    assert "'density' cannot be used" in err and "length" in err, err
    assert c.GetOutput().GetNumberOfCells() == 0


# --- real data (the data sets: tests/conftest.py) -------------------------------------

def test_dataset(dataset):
    name, arrays = dataset.name, dataset.arrays
    reader = dataset.reader()
    f = samrvis.vtkSAMRDecomposition()
    f.SetInputConnection(reader.GetOutputPort())
    ok, err = run(f)
    assert ok, err
    amr = reader.GetOutputDataObject(0)
    assert amr.GetNumberOfLevels() > 1, "the reader loaded only one level"
    n = check_cover(f.GetOutput(), amr)
    assert n >= amr.GetNumberOfDataSets(amr.GetNumberOfLevels() - 1)
    summary = f.GetSummary()
    for a in arrays:
        assert f"array {a} (cell)" in summary, summary
