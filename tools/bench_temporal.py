"""Temporal interpolation benchmark (thesis 5.6) on the AMReX Advection_AmrCore series: the
stored step k against the hierarchy interpolated between its neighbours k-1 and k+1 by
samrvis (vtkSAMRTemporalInterpolator, linear, and Hermite with the next key frames outside,
where the series has them) and by VTK 9.1's vtkTemporalInterpolator (which pairs blocks by
composite index), and against the nearer key frame. Reports the RMS difference on a common
probe (the value of the finest block holding each of 32x32x4 points), the time of the first
update (merge and projection included) and of a second update at another time (the blend
alone), and the warnings VTK's filter prints.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 tools/bench_temporal.py
"""

import math
import os
import time

from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkOverlappingAMR
from vtkmodules.vtkFiltersHybrid import vtkTemporalInterpolator

import samrvis

DATA = os.environ.get("SAMRVIS_DATA_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
SERIES = os.path.join(DATA, "amrex_advection_amrcore_3d")
STEPS = [os.path.join(SERIES, f"plt000{k}0") for k in range(6)]
POINTS = [((i + 0.5) / 32, (j + 0.5) / 32, (k + 0.5) / 8) for i in range(32) for j in range(32) for k in range(4)]


def series(paths):
    s = samrvis.vtkSAMRSeriesReader()
    for p in paths:
        s.AddFileName(p)
    s.UpdateInformation()
    return s


def time_of(path):
    s = series([path])
    return s.GetOutputInformation(0).Get(s.GetExecutive().TIME_STEPS())[0]


def at(alg, t):
    alg.UpdateTimeStep(t)
    out = vtkOverlappingAMR()
    out.ShallowCopy(alg.GetOutputDataObject(0))
    return out


def probe(amr, name="phi"):
    vals = [None] * len(POINTS)
    for level in reversed(range(amr.GetNumberOfLevels())):
        for i in range(amr.GetNumberOfDataSets(level)):
            g = amr.GetDataSet(level, i)
            arr = g.GetCellData().GetArray(name) if g else None
            if arr is None:
                continue
            for j, p in enumerate(POINTS):
                if vals[j] is None:
                    ijk, pc = [0, 0, 0], [0.0, 0.0, 0.0]
                    if g.ComputeStructuredCoordinates(p, ijk, pc):
                        vals[j] = arr.GetTuple1(g.ComputeCellId(ijk))
    return vals


def rms(a, b):
    """RMS of a − b where both have a value; and how many points have none or a value beyond
    10^10 (uninitialised memory: VTK's filter leaves such values where it aborts an array)."""
    pairs = [(x, y) for x, y in zip(a, b)
             if x is not None and y is not None and math.isfinite(x) and abs(x) < 1e10]
    missing = len(a) - len(pairs)
    return math.sqrt(sum((x - y) ** 2 for x, y in pairs) / max(1, len(pairs))), missing


class Warnings:
    def __init__(self, obj):
        self.messages = []
        obj.AddObserver(vtkCommand.WarningEvent, lambda o, e: self.messages.append(e))
        obj.AddObserver(vtkCommand.ErrorEvent, lambda o, e: self.messages.append(e))


def timed(alg, t, dt):
    t0 = time.perf_counter()
    out = at(alg, t)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    at(alg, t + dt)
    return out, first, time.perf_counter() - t0


def main():
    times = [time_of(p) for p in STEPS]
    readers = [series([p]) for p in STEPS]
    stored = [probe(at(r, t)) for r, t in zip(readers, times)]
    print("step k | nearer key frame | samrvis linear (first / next update) | samrvis Hermite "
          "(key frames) | vtkTemporalInterpolator (warnings)")
    for k in range(1, 5):
        tk = times[k]
        nearer = k - 1 if tk - times[k - 1] < times[k + 1] - tk else k + 1
        e_near, _ = rms(stored[nearer], stored[k])
        dt = 1e-3 * (times[k + 1] - times[k - 1])

        lin = samrvis.vtkSAMRTemporalInterpolator()
        pair = series([STEPS[k - 1], STEPS[k + 1]])  # a port does not keep its algorithm alive
        lin.SetInputConnection(pair.GetOutputPort())
        out, first, nxt = timed(lin, tk, dt)
        e_lin, _ = rms(probe(out), stored[k])

        keys = [j for j in (k - 3, k - 1, k + 1, k + 3) if 0 <= j < 6]
        her = samrvis.vtkSAMRTemporalInterpolator()
        her.SetInterpolationMethodToHermite()
        around = series([STEPS[j] for j in keys])
        her.SetInputConnection(around.GetOutputPort())
        out, hfirst, hnext = timed(her, tk, dt)
        e_her, _ = rms(probe(out), stored[k])

        vtk_interp = vtkTemporalInterpolator()
        vtk_interp.SetInputConnection(pair.GetOutputPort())
        warned = Warnings(vtk_interp)
        t0 = time.perf_counter()
        try:
            out = at(vtk_interp, tk)
            vfirst = time.perf_counter() - t0
            e_vtk, missing = rms(probe(out), stored[k])
            vtk_text = (f"{e_vtk:.4f} where it has values ({missing} of {len(POINTS)} probe points "
                        f"without a value or beyond 1e10), {vfirst:.2f} s")
        except Exception as e:  # noqa: BLE001 (report whatever VTK does)
            vtk_text = f"failed: {e}"
        print(f"step {k} (t={tk:.4f}) | {e_near:.4f} (step {nearer}) | {e_lin:.4f} "
              f"({first:.2f} s / {nxt:.3f} s) | {e_her:.4f} (steps {keys}; {hfirst:.2f} s / "
              f"{hnext:.3f} s) | {vtk_text}; {len(warned.messages)} warnings")


if __name__ == "__main__":
    main()
