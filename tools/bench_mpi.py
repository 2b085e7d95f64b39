"""Strong scaling of the samrvis filters over MPI processes, and what the halo exchange moves.

    /usr/bin/python3 tools/bench_mpi.py make OUT.vthb [--root 128]    # generate the hierarchy
    mpirun -np N /usr/bin/python3 tools/bench_mpi.py run OUT.vthb      # time the filters

`make` writes a three-level hierarchy (ratio 2, blocks of 32³, an analytic cell field):
level 0 the whole root³ domain, level 1 its central half, level 2 the central three eighths;
root 128 gives 11.3 M cells in 344 blocks. `run` reads each process' blocks (UpdatePiece),
times each filter (the slowest process, after a barrier), and prints the cells each process
output and the halo cells it received (SAMRVIS_MPI_REPORT). SAMRVIS_MPI_BALANCE=1 balances the
owners by cells instead of keeping the reader's round robin. Last, each process' peak
resident set.
"""

import argparse
import os
import sys
import time


def make(path, root):
    import numpy as np
    from vtkmodules.vtkCommonDataModel import vtkAMRBox, vtkOverlappingAMR, vtkUniformGrid
    from vtkmodules.vtkIOXML import vtkXMLUniformGridAMRWriter
    from vtkmodules.util.numpy_support import numpy_to_vtk

    block = 32
    # (lo, hi) of each level's region in its own index space, half-open.
    regions = [(0, root), (root // 2, 3 * root // 2), (5 * root // 4, 11 * root // 4)]
    amr = vtkOverlappingAMR()
    boxes = []
    for level, (lo, hi) in enumerate(regions):
        starts = range(lo, hi, block)
        boxes.append([(x, y, z) for z in starts for y in starts for x in starts])
    amr.Initialize(len(regions), [len(b) for b in boxes])
    amr.SetOrigin([0.0, 0.0, 0.0])
    for level, level_boxes in enumerate(boxes):
        h = 1.0 / (root * 2**level)
        amr.SetSpacing(level, [h] * 3)
        if level > 0:
            amr.SetRefinementRatio(level - 1, 2)
        for i, (x, y, z) in enumerate(level_boxes):
            g = vtkUniformGrid()
            g.SetOrigin(x * h, y * h, z * h)
            g.SetSpacing(h, h, h)
            g.SetDimensions(block + 1, block + 1, block + 1)
            c = (np.arange(block) + 0.5) * h
            zz, yy, xx = np.meshgrid(z * h + c, y * h + c, x * h + c, indexing="ij")
            r = np.sqrt((xx - 0.5) ** 2 + (yy - 0.5) ** 2 + (zz - 0.5) ** 2)
            v = np.cos(12.0 * r) * np.exp(-2.0 * r) + 0.1 * np.sin(20.0 * xx)
            a = numpy_to_vtk(v.ravel(), deep=1)
            a.SetName("rho")
            g.GetCellData().SetScalars(a)
            amr.SetAMRBox(level, i, vtkAMRBox([x, y, z], [x + block - 1, y + block - 1, z + block - 1]))
            amr.SetDataSet(level, i, g)
    amr.GenerateParentChildInformation()
    w = vtkXMLUniformGridAMRWriter()
    w.SetFileName(path)
    w.SetInputData(amr)
    w.Write()
    cells = sum(len(b) for b in boxes) * block**3
    print(f"wrote {path}: {cells / 1e6:.1f} M cells in {sum(len(b) for b in boxes)} blocks")


def run(path):
    from mpi4py import MPI

    from vtkmodules.vtkIOXML import vtkXMLUniformGridAMRReader
    from vtkmodules.vtkParallelCore import vtkMultiProcessController
    from vtkmodules.vtkParallelMPI import vtkMPIController

    import samrvis

    c = vtkMPIController()
    c.Initialize()
    vtkMultiProcessController.SetGlobalController(c)
    comm = MPI.COMM_WORLD
    rank, size = comm.Get_rank(), comm.Get_size()
    os.environ["SAMRVIS_MPI_REPORT"] = "1"

    reader = vtkXMLUniformGridAMRReader()
    reader.SetFileName(path)
    reader.SetMaximumLevelsToReadByDefault(0)
    reader.UpdatePiece(rank, size, 0)
    amr = reader.GetOutputDataObject(0)

    def timed(name, make_filter):
        comm.Barrier()
        t = time.perf_counter()
        f = make_filter()
        f.SetInputData(amr)
        f.Update()
        dt = comm.reduce(time.perf_counter() - t, op=MPI.MAX, root=0)
        n = comm.reduce(f.GetOutputDataObject(0).GetNumberOfCells()
                        if hasattr(f.GetOutputDataObject(0), "GetNumberOfCells") else 0, root=0)
        if rank == 0:
            print(f"np {size} {name:16s} {dt:7.2f} s  {n} cells out", flush=True)

    def contour(mode):
        def make_it():
            f = samrvis.vtkSAMRContour()
            f.SetValue(0, 0.2)
            getattr(f, f"SetModeTo{mode}")()
            return f
        return make_it

    timed("contour Faces", contour("Faces"))
    timed("contour Smooth", contour("Smooth"))
    timed("slice", samrvis.vtkSAMRSlice)
    timed("cell to point", samrvis.vtkSAMRCellToPoint)
    # Peak resident set per process (the read blocks, the halo, the filters' work).
    with open("/proc/self/status") as f:
        peak = next(int(line.split()[1]) for line in f if line.startswith("VmHWM:"))
    peaks = comm.gather(peak // 1024, root=0)
    if rank == 0:
        print(f"np {size} peak resident set per process (MiB): {peaks}", flush=True)
    c.Finalize(1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("make")
    m.add_argument("out")
    m.add_argument("--root", type=int, default=128)
    r = sub.add_parser("run")
    r.add_argument("path")
    a = ap.parse_args()
    if a.cmd == "make":
        make(a.out, a.root)
    else:
        run(a.path)


if __name__ == "__main__":
    sys.exit(main())
