"""A bad block on one MPI process makes every process fail with a message, and none waits.

Run under mpirun (tests/mpi/test_mpi.py does, for 2 and 3 processes):

    mpirun -np 3 /usr/bin/python3 tests/mpi/mpi_errors.py

Every process reads its blocks of the Chombo data set (UpdatePiece); the last process then
spoils one of its own blocks: a NaN in the array, the array one value short, or the array
removed; and a row of blocks, one per process, whose last block has a NaN that no other
process' halo reaches. Every samrvis filter must fail on every process (its request fails and it reports
an error), not hang in a collective the failing process never reaches (mpirun's timeout in
the test catches that), and a clean read afterwards must work again on all. Process 0 prints
one line per case, filter and process; exits non-zero on any process where a case went
otherwise.
"""

import math
import pathlib
import sys

from mpi4py import MPI  # before the VTK controller: it initialises MPI (see the README)

from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkCommonDataModel import vtkAMRBox, vtkOverlappingAMR, vtkUniformGrid
from vtkmodules.vtkParallelCore import vtkMultiProcessController
from vtkmodules.vtkParallelMPI import vtkMPIController

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
from conftest import DATASETS  # noqa: E402
from test_decomposition import run  # noqa: E402  (Update, collecting the ErrorEvents)

import samrvis  # noqa: E402

CONTROLLER = vtkMPIController()
CONTROLLER.Initialize()
vtkMultiProcessController.SetGlobalController(CONTROLLER)
RANK = CONTROLLER.GetLocalProcessId()
SIZE = CONTROLLER.GetNumberOfProcesses()
COMM = MPI.COMM_WORLD


def spoil(amr, array, how):
    """Spoils the first block this process holds (the last process only)."""
    if RANK != SIZE - 1:
        return
    for level in range(amr.GetNumberOfLevels()):
        for index in range(amr.GetNumberOfDataSets(level)):
            grid = amr.GetDataSet(level, index)
            if grid is None:
                continue
            cd = grid.GetCellData()
            a = cd.GetArray(array)
            if how == "nan":
                a.SetValue(a.GetNumberOfTuples() // 2, math.nan)
                a.Modified()
            elif how == "short":
                b = vtkDoubleArray()
                b.SetName(array)
                b.SetNumberOfValues(a.GetNumberOfTuples() - 1)
                for k in range(b.GetNumberOfValues()):
                    b.SetValue(k, a.GetValue(k))
                cd.RemoveArray(array)
                cd.AddArray(b)
            elif how == "missing":
                cd.RemoveArray(array)
            amr.Modified()
            return


def message(err):
    """The filter's own message among the executive's report: 'vtkSAMR… (0x…): text'."""
    for line in err.splitlines():
        if "vtkSAMR" in line and "): " in line:
            return line.split("): ", 1)[1].strip()
    return err.strip() or "no message"


def row_of_blocks():
    """One level of SIZE blocks of 16³ cells in a row along x, process p holding block p (the
    others null), and a cell array 'f'; the last block's last cell is NaN, 14 cells beyond
    the halo (2 cells) any other process receives of it."""
    n = 16
    amr = vtkOverlappingAMR()
    amr.Initialize(1, [SIZE])
    amr.SetOrigin([0.0, 0.0, 0.0])
    amr.SetSpacing(0, [1.0, 1.0, 1.0])
    amr.SetGridDescription(8)
    amr.SetRefinementRatio(0, 2)
    for b in range(SIZE):
        amr.SetAMRBox(0, b, vtkAMRBox([b * n, 0, 0], [b * n + n - 1, n - 1, n - 1]))
        if b != RANK:
            continue
        g = vtkUniformGrid()
        g.SetOrigin(b * n, 0.0, 0.0)
        g.SetSpacing(1.0, 1.0, 1.0)
        g.SetDimensions(n + 1, n + 1, n + 1)
        a = vtkDoubleArray()
        a.SetName("f")
        a.SetNumberOfValues(n ** 3)
        for k in range(n ** 3):
            a.SetValue(k, float(k % n + b * n))
        if b == SIZE - 1:
            a.SetValue(n ** 3 - 1, math.nan)
        g.GetCellData().AddArray(a)
        amr.SetDataSet(0, b, g)
    return amr


def filters(array):
    contour = samrvis.vtkSAMRContour()
    contour.SetValue(0, 10.0)
    slice_ = samrvis.vtkSAMRSlice()
    height = samrvis.vtkSAMRHeightField()
    c2p = samrvis.vtkSAMRCellToPoint()
    out = {"contour": contour, "slice": slice_, "height field": height, "cell to point": c2p}
    for f in out.values():
        f.SetInputArrayToProcess(0, 0, 0, 1, array)  # cell data
    return out


def main():
    dataset = next(d for d in DATASETS if d.name == "chombo")
    array = dataset.arrays[0]
    bad, lines = [], []
    for how in ("nan", "short", "missing", "nan outside the halos", None):
        if how == "nan outside the halos":
            amr, name_of_array = row_of_blocks(), "f"
        else:
            reader = dataset.reader()
            reader.UpdatePiece(RANK, SIZE, 0)
            amr, name_of_array = reader.GetOutputDataObject(0), array
            spoil(amr, array, how)
        for name, f in filters(name_of_array).items():
            f.SetInputData(amr)
            ok, err = run(f)
            expected = how is None
            line = f"process {RANK} {how or 'clean'} {name}: {'ok' if ok else 'failed'}"
            if not ok:
                line += f" ({message(err)})"
            lines.append(line)
            if ok != expected or (not ok and not err.strip()):
                bad.append(line)
        COMM.Barrier()
    # Printed by process 0 alone: the processes' lines would interleave.
    for per in COMM.gather(lines, root=0) or []:
        for line in per:
            print(line, flush=True)
    bad = COMM.allgather(bad)
    flat = [b for per in bad for b in per]
    if flat and RANK == 0:
        print("FAILED:\n  " + "\n  ".join(flat), flush=True)
    CONTROLLER.Finalize(1)
    return 1 if flat else 0


if __name__ == "__main__":
    sys.exit(main())
