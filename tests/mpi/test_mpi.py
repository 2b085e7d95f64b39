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
