"""The samrvis filters under MPI (tests/mpi/mpi_check.py) for 1, 2 and 4 processes, and with
the balanced owners (SAMRVIS_MPI_BALANCE=1): the gathered output equals the serial output.

Run by ctest (see tests/CMakeLists.txt); needs mpirun (openmpi-bin) and python3-mpi4py.
"""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

CHECK = pathlib.Path(__file__).with_name("mpi_check.py")


@pytest.mark.parametrize("processes,balance", [(1, False), (2, False), (4, False), (3, True)])
def test_union_over_processes_is_serial(processes, balance):
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        pytest.fail("mpirun is not installed (openmpi-bin)")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    if balance:
        env["SAMRVIS_MPI_BALANCE"] = "1"
    cmd = [mpirun, "-np", str(processes), sys.executable, str(CHECK)]
    run = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    out = run.stdout + run.stderr
    print(out)
    assert run.returncode == 0, out[-4000:]
    assert "DIFFERENT" not in out
    # Every data set present was checked, by every filter.
    assert out.count("union") >= 7, out[-4000:]


@pytest.mark.parametrize("processes", [2, 3])
def test_a_bad_block_on_one_process_fails_every_process(processes):
    # tests/mpi/mpi_errors.py: the last process spoils one of its blocks; a hang in a
    # collective would run into the timeout.
    cmd = [shutil.which("mpirun"), "-np", str(processes), sys.executable,
           str(CHECK.with_name("mpi_errors.py"))]
    run = subprocess.run(cmd, env=_mpi_env(), capture_output=True, text=True, timeout=120)
    out = run.stdout + run.stderr
    print(out)
    assert run.returncode == 0, out[-4000:]
    lines = [line for line in run.stdout.splitlines() if line.startswith("process ")]
    assert len(lines) == processes * 5 * 4, run.stdout  # 5 cases × 4 filters per process
    far = [line for line in lines if "outside the halos" in line]
    assert all("failed" in line and "not finite" in line for line in far), far
    short = [line for line in lines if " short " in line]
    assert all("failed" in line and "samples for the" in line for line in short), short
    assert all(f"process {processes - 1}: " in line for line in short
               if not line.startswith(f"process {processes - 1} ")), short


def _cells(path):
    """Sorted polygons (by their points' coordinates, orientation kept) and the number of
    points of a .vtp file."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

    r = vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    poly = r.GetOutput()
    pts = vtk_to_numpy(poly.GetPoints().GetData())
    offsets = vtk_to_numpy(poly.GetPolys().GetOffsetsArray())
    conn = vtk_to_numpy(poly.GetPolys().GetConnectivityArray())
    cells = []
    for i in range(len(offsets) - 1):
        c = [tuple(pts[j]) for j in conn[offsets[i]:offsets[i + 1]]]
        k = c.index(min(c))
        cells.append(tuple(c[k:] + c[:k]))
    return sorted(cells), poly.GetNumberOfPoints()


def _mpi_env():
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                OMPI_MCA_rmaps_base_oversubscribe="1")


@pytest.mark.parametrize("name", ["amrex", "chombo", "enzo"])
@pytest.mark.parametrize("command", [["contour", "--iso", "MID"], ["contour", "--iso", "MID", "--smooth"],
                                     ["slice", "--normal", "1", "0.3", "0.2"], ["height", "--axis", "1"],
                                     ["blocks"]])
def test_command_under_mpirun_writes_the_serial_output(tmp_path, datasets, name, command):
    cli = os.environ.get("SAMRVIS_CLI")
    if not cli:
        pytest.skip("SAMRVIS_CLI (the built command) is not set")
    dataset = datasets[name]
    path = dataset.require()
    if "MID" in command:
        reader, amr = dataset.read()
        ranges = [amr.GetDataSet(l, i).GetCellData().GetArray(dataset.arrays[0]).GetRange()
                  for l in range(amr.GetNumberOfLevels()) for i in range(amr.GetNumberOfDataSets(l))]
        mid = 0.5 * (min(r[0] for r in ranges) + max(r[1] for r in ranges))
        command = [repr(mid) if c == "MID" else c for c in command]
    array = [] if command[0] == "blocks" else ["--array", dataset.arrays[0]]
    args = command[:1] + [path] + command[1:] + array + ["-o"]
    serial = subprocess.run([cli] + args + [str(tmp_path / "serial.vtp")], capture_output=True,
                            text=True, timeout=300)
    assert serial.returncode == 0, serial.stderr
    run = subprocess.run([shutil.which("mpirun"), "-np", "3", cli] + args + [str(tmp_path / "mpi.vtp")],
                         env=_mpi_env(), capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.count("wrote ") == 1, run.stdout  # process 0 alone writes and tells
    (a, na), (b, nb) = _cells(tmp_path / "serial.vtp"), _cells(tmp_path / "mpi.vtp")
    assert a, "empty serial output: the check would be void"
    assert a == b
    assert na == nb  # points welded across the processes as in the serial output


def test_commands_that_do_not_run_under_mpirun_say_so(tmp_path, datasets):
    cli = os.environ.get("SAMRVIS_CLI")
    if not cli:
        pytest.skip("SAMRVIS_CLI (the built command) is not set")
    path = datasets["amrex"].require()
    run = subprocess.run([shutil.which("mpirun"), "-np", "2", cli, "render", path, "-o", str(tmp_path / "a.png")],
                         env=_mpi_env(), capture_output=True, text=True, timeout=300)
    assert run.returncode != 0
    assert "does not run under mpirun yet" in run.stderr
    assert not (tmp_path / "a.png").exists()
