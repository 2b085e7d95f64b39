"""samrvis filters on hierarchies spread over MPI processes, against the serial output.

Run under mpirun (tests/mpi/test_mpi.py does, for 1, 2 and 4 processes):

    mpirun -np 4 /usr/bin/python3 tests/mpi/mpi_check.py

Every process reads its blocks: the AMReX and Enzo readers through their controller, the
.vthb reader through UpdatePiece, and, as a reader without controller support would leave
them, a complete read with the blocks of the other processes removed by hand. Each samrvis
filter (contour by faces and smooth, slice, height field, cell → point) runs on the parts; the
gathered output must equal the serial output of process 0 exactly: the same triangles or
polygons with the same coordinates, the same point values per block. Exits non-zero on any
difference, on every process.
"""

import pathlib
import sys

from mpi4py import MPI  # before the VTK controller: it initialises MPI (see the README)

from vtkmodules.vtkCommonDataModel import vtkAMRInformation, vtkOverlappingAMR
from vtkmodules.vtkParallelCore import vtkMultiProcessController
from vtkmodules.vtkParallelMPI import vtkMPIController
from vtkmodules.util.numpy_support import vtk_to_numpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
from conftest import DATASETS  # noqa: E402  (the one table of the shared data sets)

import samrvis  # noqa: E402

CONTROLLER = vtkMPIController()
CONTROLLER.Initialize()
vtkMultiProcessController.SetGlobalController(CONTROLLER)
RANK = CONTROLLER.GetLocalProcessId()
SIZE = CONTROLLER.GetNumberOfProcesses()
COMM = MPI.COMM_WORLD


def cells_of(poly):
    """The polygons of `poly` as tuples of point coordinates, each rotated to start at its
    smallest point (orientation kept), sorted."""
    if poly.GetNumberOfCells() == 0:
        return []
    pts = vtk_to_numpy(poly.GetPoints().GetData())
    cells = []
    for arr in (poly.GetPolys(),):
        offsets = vtk_to_numpy(arr.GetOffsetsArray())
        conn = vtk_to_numpy(arr.GetConnectivityArray())
        for i in range(len(offsets) - 1):
            c = [tuple(pts[j]) for j in conn[offsets[i]:offsets[i + 1]]]
            k = c.index(min(c))
            cells.append(tuple(c[k:] + c[:k]))
    return sorted(cells)


def point_values_of(amr, name):
    """(level, block, values) of the blocks this process has in a cell → point output."""
    out = []
    for level in range(amr.GetNumberOfLevels()):
        for index in range(amr.GetNumberOfDataSets(level)):
            grid = amr.GetDataSet(level, index)
            if grid is not None:
                out.append((level, index, vtk_to_numpy(grid.GetPointData().GetArray(name)).tolist()))
    return sorted(out)


def run_filters(amr, array, iso):
    """What each samrvis filter makes of `amr`, as comparable lists."""
    results = {}
    for mode in ("Faces", "Smooth"):
        f = samrvis.vtkSAMRContour()
        f.SetInputData(amr)
        f.SetInputArrayToProcess(0, 0, 0, 1, array)  # cell data
        f.SetValue(0, iso)
        getattr(f, f"SetModeTo{mode}")()
        f.Update()
        results[f"contour {mode}"] = cells_of(f.GetOutput())
    s = samrvis.vtkSAMRSlice()
    s.SetInputData(amr)
    s.SetNormal(1.0, 0.3, 0.2)
    s.Update()
    results["slice"] = cells_of(s.GetOutput())
    for axis in range(3):
        hf = samrvis.vtkSAMRHeightField()
        hf.SetInputData(amr)
        hf.SetAxis(axis)
        hf.Update()
        results[f"height field {axis}"] = cells_of(hf.GetOutput())
    c2p = samrvis.vtkSAMRCellToPoint()
    c2p.SetInputData(amr)
    c2p.SetInputArrayToProcess(0, 0, 0, 1, array)
    c2p.Update()
    results["cell to point"] = point_values_of(c2p.GetOutputDataObject(0), array)
    return results


def without_others_blocks(full, holders):
    """`full` with only this process' blocks (round robin over the global block index and the
    first `holders` processes), as a reader without controller support, cut by hand, would
    give them."""
    levels = full.GetNumberOfLevels()
    part = vtkOverlappingAMR()
    part.Initialize(levels, [full.GetNumberOfDataSets(level) for level in range(levels)])
    info = vtkAMRInformation()
    info.DeepCopy(full.GetAMRInfo())
    part.SetAMRInfo(info)
    k = 0
    for level in range(levels):
        for index in range(full.GetNumberOfDataSets(level)):
            if k % holders == RANK:
                part.SetDataSet(level, index, full.GetDataSet(level, index))
            k += 1
    return part


def distributed_reads(dataset):
    """(how, reader kept alive, this process' part) for each way the data set can be read."""
    reads = []
    reader = dataset.reader()
    if hasattr(reader, "SetController"):
        reader.SetController(CONTROLLER)
        reader.Modified()
        reader.Update()
        reads.append(("reader's controller", reader, reader.GetOutputDataObject(0)))
    else:
        reader.UpdatePiece(RANK, SIZE, 0)
        reads.append(("UpdatePiece", reader, reader.GetOutputDataObject(0)))
    full = dataset.reader()
    if hasattr(full, "SetController"):
        full.SetController(None)
    full.Update()
    reads.append(("blocks removed by hand", full, without_others_blocks(full.GetOutputDataObject(0), SIZE)))
    if SIZE > 2:
        reads.append(("last process no blocks", full, without_others_blocks(full.GetOutputDataObject(0), SIZE - 1)))
    return reads


def serial(dataset, array, iso):
    """The serial output, on process 0 alone: no global controller while it runs."""
    reader = dataset.reader()
    if hasattr(reader, "SetController"):
        reader.SetController(None)
    reader.Update()
    vtkMultiProcessController.SetGlobalController(None)
    try:
        return run_filters(reader.GetOutputDataObject(0), array, iso)
    finally:
        vtkMultiProcessController.SetGlobalController(CONTROLLER)


def main():
    failures = []
    for dataset in DATASETS:
        if not dataset.path.exists():
            if RANK == 0:
                print(f"skipped {dataset.name}: {dataset.path} is missing", flush=True)
            continue
        array = dataset.arrays[0]
        # The isovalue: the middle of the array's range over every process' blocks.
        reader = dataset.reader()
        if hasattr(reader, "SetController"):
            reader.SetController(None)
        reader.Update()
        amr = reader.GetOutputDataObject(0)
        ranges = [
            amr.GetDataSet(l, i).GetCellData().GetArray(array).GetRange()
            for l in range(amr.GetNumberOfLevels())
            for i in range(amr.GetNumberOfDataSets(l))
        ]
        lo, hi = min(r[0] for r in ranges), max(r[1] for r in ranges)
        iso = COMM.bcast(0.5 * (lo + hi) if RANK == 0 else None, root=0)
        for how, _reader, part in distributed_reads(dataset):
            blocks = sum(
                part.GetDataSet(l, i) is not None
                for l in range(part.GetNumberOfLevels())
                for i in range(part.GetNumberOfDataSets(l))
            )
            mine = run_filters(part, array, iso)
            parts = COMM.gather((blocks, mine), root=0)
            if RANK == 0:
                reference = serial(dataset, array, iso)
                held = [b for b, _ in parts]
                for key, ref in reference.items():
                    union = sorted(x for _, p in parts for x in p[key])
                    ok = union == ref
                    if not ok:
                        failures.append(f"{dataset.name} ({how}): {key}")
                    print(
                        f"{dataset.name:9s} {how:22s} {key:15s} blocks {held}: serial {len(ref)}, "
                        f"union {len(union)}{'' if ok else '  DIFFERENT'}",
                        flush=True,
                    )
                    if not ref and key.startswith(("contour", "slice")):
                        failures.append(f"{dataset.name}: {key} is empty (the check would be void)")
    failures = COMM.bcast(failures, root=0)
    if failures and RANK == 0:
        print("FAILED:\n  " + "\n  ".join(failures), flush=True)
    CONTROLLER.Finalize(1)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
