#!/usr/bin/env python3
"""First execution of vtkSAMRContour (Faces, one isovalue at the median) on each shared data
set read with all its arrays: wall time of the first Update and the process's peak RSS above
what the read left, each in a fresh process. Measures what converting the input costs a
filter that uses one array of many (Enzo: 7 cell arrays).

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 tools/bench_first_use.py
"""
import json
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.environ.get("SAMRVIS_DATA", os.path.join(HERE, "..", "..", "shared", "data"))
CASES = [
    ("Enzo moving7 DD0010", "enzo", "enzo_moving7/DD0010/moving7_0010.hierarchy", "Temperature"),
    ("AMReX advection plt00030", "amrex", "amrex_advection_amrcore_3d/plt00030", "phi"),
    ("Chombo 3-D", "xml", "chombo3d/chombo3d_v1.1.vthb", "phi"),
    ("VTK HierarchicalBox (synthetic)", "xml",
     "vtk_hierarchicalbox_synthetic/HierarchicalBoxDataset.v1.1.vthb", "TestX"),
]


def reader_for(kind, path):
    from vtkmodules.vtkIOAMR import vtkAMREnzoReader, vtkAMReXGridReader
    from vtkmodules.vtkIOXML import vtkXMLUniformGridAMRReader

    if kind == "xml":
        r = vtkXMLUniformGridAMRReader()
        r.SetFileName(path)
        r.SetMaximumLevelsToReadByDefault(0)
        return r
    r = vtkAMREnzoReader() if kind == "enzo" else vtkAMReXGridReader()
    r.SetFileName(path)
    r.SetMaxLevel(100)
    r.UpdateInformation()
    r.GetCellDataArraySelection().EnableAllArrays()
    return r


def one(kind, rel, array):
    import samrvis
    from vtkmodules.vtkCommonDataModel import vtkDataObject

    r = reader_for(kind, os.path.join(DATA, rel))
    r.Update()
    amr = r.GetOutputDataObject(0)
    vals = []
    for l in range(amr.GetNumberOfLevels()):
        for i in range(amr.GetNumberOfDataSets(l)):
            a = amr.GetDataSet(l, i).GetCellData().GetArray(array)
            vals += [a.GetComponent(k, 0) for k in range(a.GetNumberOfTuples())]
    vals.sort()
    cd = amr.GetDataSet(0, 0).GetCellData()
    arrays = sum(cd.GetArrayName(k) != "vtkGhostType" for k in range(cd.GetNumberOfArrays()))
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    c = samrvis.vtkSAMRContour()
    c.SetInputData(amr)
    c.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, array)
    c.SetValue(0, vals[len(vals) // 2])
    t = time.perf_counter()
    c.Update()
    dt = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base
    print(json.dumps({"s": dt, "peak_kib": peak, "arrays": arrays,
                      "tris": c.GetOutput().GetNumberOfCells()}))


def main():
    if len(sys.argv) == 4:
        one(*sys.argv[1:])
        return
    print("| data set | cell arrays read | first Update (s), best of 5 | peak RSS above the read (KiB), max of 5 | triangles |")
    print("|---|---|---|---|---|")
    for name, kind, rel, array in CASES:
        if not os.path.exists(os.path.join(DATA, rel)):
            continue
        runs = []
        for _ in range(5):
            out = subprocess.run([sys.executable, __file__, kind, rel, array],
                                 capture_output=True, text=True, check=True)
            runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
        print(f"| {name} `{array}` | {runs[0]['arrays']} | {min(x['s'] for x in runs):.4f} | "
              f"{max(x['peak_kib'] for x in runs)} | {runs[0]['tris']} |")


if __name__ == "__main__":
    main()
