"""vtkSAMRTemporalInterpolator on the AMReX Advection_AmrCore series (thesis 5.6): merged
hierarchies of every pair and consecutive quadruple cover the union of the key frames' cells
and validate; interpolating between steps k-1 and k+1 approximates the stored step k better
than the nearer key frame; the samrvis filters and the volume mapper consume the result
(contours watertight); errors for times outside, incompatible key frames and missing arrays."""

import itertools
import math

import pytest
from vtkmodules.vtkCommonDataModel import vtkOverlappingAMR
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
from vtkmodules.vtkIOAMR import vtkAMReXGridReader  # noqa: F401 (registers the reader)

import samrvis
from samrvis import cli
from test_contour import edge_report
from conftest import DATA_DIR
from test_decomposition import run
from test_slice import domain_bounds

SERIES = DATA_DIR / "amrex_advection_amrcore_3d"
STEPS = [f"plt000{k}0" for k in range(6)]


def series_paths():
    paths = [str(SERIES / s) for s in STEPS]
    if not all((SERIES / s / "Header").exists() for s in STEPS):
        pytest.skip(f"the AMReX series under {SERIES} is missing")
    return paths


def interpolator(paths, method="linear"):
    src, times = cli.key_frame_series(paths)
    interp = samrvis.vtkSAMRTemporalInterpolator()
    interp.SetInputConnection(src.GetOutputPort())
    interp.SetInterpolationMethod({"linear": 0, "hermite": 1, "flux": 2}[method])
    return interp, times


def at(interp, t):
    """Updates `interp` at time `t`; returns (ok, error text, output)."""
    interp.UpdateInformation()
    interp.GetOutputInformation(0).Set(vtkStreamingDemandDrivenPipeline.UPDATE_TIME_STEP(), t)
    ok, err = run(interp)
    out = vtkOverlappingAMR()
    out.ShallowCopy(interp.GetOutputDataObject(0))
    return ok, err, out


def boxes(amr, level):
    out = []
    for i in range(amr.GetNumberOfDataSets(level)):
        lo, hi = [0, 0, 0], [0, 0, 0]
        amr.GetAMRBox(level, i).GetDimensions(lo, hi)
        out.append((tuple(lo), tuple(hi)))
    return out


def overlap(a, b):
    n = 1
    for k in range(3):
        lo, hi = max(a[0][k], b[0][k]), min(a[1][k], b[1][k])
        if hi < lo:
            return 0
        n *= hi - lo + 1
    return n


def cells(b):
    return math.prod(b[1][k] - b[0][k] + 1 for k in range(3))


def read(path):
    return cli.open_reader(path).GetOutputDataObject(0)


def test_merged_hierarchies_cover_the_key_frames():
    paths = series_paths()
    frames = [read(p) for p in paths]
    sets = [list(c) for c in itertools.combinations(range(6), 2)]
    sets += [list(range(k, k + 4)) for k in range(3)]
    for ks in sets:
        interp, times = interpolator([paths[k] for k in ks], "hermite" if len(ks) == 4 else "linear")
        t = 0.5 * (times[len(ks) // 2 - 1] + times[len(ks) // 2])
        ok, err, out = at(interp, t)
        assert ok, f"key frames {ks}: {err}"
        # The output converts: every samrvis rule holds (disjoint boxes, nesting, arrays).
        dec = samrvis.vtkSAMRDecomposition()
        dec.SetInputData(out)
        assert run(dec)[0], f"key frames {ks}: the interpolated hierarchy does not validate"
        for level in range(out.GetNumberOfLevels()):
            merged = boxes(out, level)
            for k in ks:
                if level >= frames[k].GetNumberOfLevels():
                    continue
                for b in boxes(frames[k], level):
                    assert sum(overlap(b, m) for m in merged) == cells(b), (
                        f"key frames {ks}: level {level} box {b} of step {k} is not covered")
        print(f"key frames {ks} at t={t:.4f}:\n{interp.GetSummary()}")
        assert "level 2" in interp.GetSummary()


def probe(amr, points):
    """Values of the first cell array of `amr` at `points` from the finest block holding each."""
    vals = [None] * len(points)
    for level in reversed(range(amr.GetNumberOfLevels())):
        for i in range(amr.GetNumberOfDataSets(level)):
            g = amr.GetDataSet(level, i)
            arr = g.GetCellData().GetArray("phi")
            for j, p in enumerate(points):
                if vals[j] is None:
                    ijk = [0, 0, 0]
                    pc = [0.0, 0.0, 0.0]
                    if g.ComputeStructuredCoordinates(p, ijk, pc):
                        vals[j] = arr.GetTuple1(g.ComputeCellId(ijk))
    return vals


def rms(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)) / len(a))


def test_interpolation_approximates_the_step_in_between():
    paths = series_paths()
    points = [((i + 0.5) / 24, (j + 0.5) / 24, 0.25) for i in range(24) for j in range(24)]
    for k in range(1, 5):
        interp, times = interpolator([paths[k - 1], paths[k + 1]])
        tk = cli.key_frame_series([paths[k]])[1][0]
        ok, err, out = at(interp, tk)
        assert ok, err
        stored = probe(read(paths[k]), points)
        nearer = k - 1 if times[1] - tk > tk - times[0] else k + 1
        e_interp = rms(probe(out, points), stored)
        e_near = rms(probe(read(paths[nearer]), points), stored)
        print(f"step {k}: RMS against the stored step: interpolated {e_interp:.4f}, "
              f"nearer key frame (step {nearer}) {e_near:.4f}")
        assert e_interp < e_near


def test_filters_and_mapper_consume_the_interpolated_hierarchy():
    paths = series_paths()
    interp, times = interpolator(paths[1:5], "hermite")
    ok, err, out = at(interp, 0.5 * (times[1] + times[2]))
    assert ok, err
    for smooth in (False, True):
        contour = samrvis.vtkSAMRContour()
        contour.SetInputData(out)
        contour.SetValue(0, 1.3)
        if smooth:
            contour.SetModeToSmooth()
        assert run(contour)[0]
        poly = contour.GetOutput()
        assert poly.GetNumberOfCells() > 0
        assert edge_report(poly, domain_bounds(out)) == (0, 0, 0)
    for flt in (samrvis.vtkSAMRSlice(), samrvis.vtkSAMRHeightField(), samrvis.vtkSAMRCellToPoint()):
        flt.SetInputData(out)
        assert run(flt)[0], flt.GetClassName()
    # The volume mapper renders it: some pixels hold the field.
    from vtkmodules.vtkCommonExecutionModel import vtkTrivialProducer
    from vtkmodules.vtkRenderingCore import vtkCamera
    from test_volume_mapper import volume_for, windowless

    producer = vtkTrivialProducer()
    producer.SetOutput(out)
    vol, mapper, b = volume_for(producer, "phi")
    cam = vtkCamera()
    cam.SetFocalPoint(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]))
    cam.SetPosition(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 4.0)
    pixels = windowless(mapper, vol, cam)
    assert sum(1 for p in pixels if p[3] > 0) > len(pixels) // 4
    # At a key frame's own time the key frame itself comes out.
    ok, err, key = at(interp, times[2])
    assert ok and key.GetNumberOfDataSets(2) == read(paths[3]).GetNumberOfDataSets(2)


def test_series_reader_reports_the_files_times_and_refuses_bad_series():
    paths = series_paths()
    _, times = cli.key_frame_series(paths)
    assert times[0] == 0.0 and abs(times[1] - 0.2230) < 1e-4 and abs(times[5] - 1.7448) < 1e-4
    series = samrvis.vtkSAMRSeriesReader()
    for p in paths:
        series.AddFileName(p)
    for t, step in ((0.0, 0), (0.3, 1), (times[2], 2), (9.0, 5)):
        series.UpdateTimeStep(t)
        amr = series.GetOutputDataObject(0)
        assert amr.GetNumberOfDataSets(1) == read(paths[step]).GetNumberOfDataSets(1), t
    backwards = samrvis.vtkSAMRSeriesReader()
    backwards.AddFileName(paths[1])
    backwards.AddFileName(paths[0])
    ok, err = run(backwards)
    assert not ok and "times must increase" in err
    chombo = DATA_DIR / "chombo3d" / "chombo3d_v1.1.vthb"
    if chombo.exists():
        untimed = samrvis.vtkSAMRSeriesReader()
        untimed.AddFileName(str(chombo))
        ok, err = run(untimed)
        assert not ok and "stores no time" in err


def test_bad_requests_are_errors():
    paths = series_paths()
    interp, times = interpolator(paths[0:2])
    ok, err, _ = at(interp, times[1] + 1.0)
    assert not ok and "outside" in err
    interp, times = interpolator(paths[0:2], "hermite")
    ok, err, _ = at(interp, 0.5 * (times[0] + times[1]))
    assert not ok and "at least 3 key frames" in err
    interp, times = interpolator(paths[0:2], "flux")
    ok, err, _ = at(interp, 0.5 * (times[0] + times[1]))
    assert not ok and "SetDensityArray" in err
    interp.SetDensityArray("rho")
    interp.SetVelocityArrays("u", "v", "w")
    ok, err, _ = at(interp, 0.5 * (times[0] + times[1]))
    assert not ok and "rho" in err
    enzo = DATA_DIR / "enzo_moving7" / "DD0010" / "moving7_0010.hierarchy"
    if enzo.exists():
        src, _ = cli.key_frame_series([paths[0], str(enzo)], [0.0, 1.0])
        mixed = samrvis.vtkSAMRTemporalInterpolator()
        mixed.SetInputConnection(src.GetOutputPort())
        ok, err, _ = at(mixed, 0.5)
        assert not ok and "key frame 1" in err
