"""What the Python (tests/python) and CLI (tests/cli) tests share: the one table of the
shared data sets and how to open them.

Data sets come from $SAMRVIS_DATA_DIR (default: ../shared/data next to the repository);
tests of a missing data set are skipped. A test that takes a `dataset` argument runs once
per data set (pytest_generate_tests); the `datasets` fixture looks one up by name.
"""

import os
import pathlib

import pytest

DATA_DIR = pathlib.Path(
    os.environ.get(
        "SAMRVIS_DATA_DIR",
        pathlib.Path(__file__).resolve().parents[1] / ".." / "shared" / "data",
    )
)


def _enzo(path):
    from vtkmodules.vtkIOAMR import vtkAMREnzoReader

    r = vtkAMREnzoReader()
    r.SetFileName(str(path))
    r.SetMaxLevel(100)
    r.UpdateInformation()
    r.GetCellDataArraySelection().EnableAllArrays()
    return r


def _amrex(path):
    from vtkmodules.vtkIOAMR import vtkAMReXGridReader

    r = vtkAMReXGridReader()
    r.SetFileName(str(path))
    r.SetMaxLevel(100)
    r.UpdateInformation()
    r.GetCellDataArraySelection().EnableAllArrays()
    return r


def _vthb(path):
    from vtkmodules.vtkIOXML import vtkXMLUniformGridAMRReader

    r = vtkXMLUniformGridAMRReader()
    r.SetFileName(str(path))
    r.SetMaximumLevelsToReadByDefault(0)
    return r


class DataSet:
    """One shared data set: `name`, its path `rel` under DATA_DIR, the VTK 9.1 reader that
    opens it (set to load every level and array), cell `arrays` the tests use (the first is
    the one to contour, slice, render) and its number of `levels`."""

    def __init__(self, name, rel, make_reader, arrays, levels):
        self.name = name
        self.rel = rel
        self.make_reader = make_reader
        self.arrays = arrays
        self.levels = levels

    def __repr__(self):
        return f"DataSet({self.name})"

    @property
    def path(self):
        return DATA_DIR / self.rel

    def require(self):
        """The data set's path (a str); skips the test if it is missing."""
        if not self.path.exists():
            pytest.skip(f"data set {self.path} is missing")
        return str(self.path)

    def reader(self):
        """A reader of the data set, not updated; skips the test if it is missing."""
        return self.make_reader(self.require())

    def read(self):
        """The updated reader and its vtkOverlappingAMR; skips the test if it is missing."""
        reader = self.reader()
        reader.Update()
        return reader, reader.GetOutputDataObject(0)


DATASETS = [
    DataSet("enzo", "enzo_moving7/DD0010/moving7_0010.hierarchy", _enzo, ["Density", "Temperature"], 8),
    DataSet("amrex", "amrex_advection_amrcore_3d/plt00000", _amrex, ["phi"], 3),
    DataSet("chombo", "chombo3d/chombo3d_v1.1.vthb", _vthb, ["phi"], 3),
    DataSet("synthetic", "vtk_hierarchicalbox_synthetic/HierarchicalBoxDataset.v1.1.vthb", _vthb, ["TestX"], 4),
]


def pytest_generate_tests(metafunc):
    """A test taking `dataset` runs on every data set of the table."""
    if "dataset" in metafunc.fixturenames:
        metafunc.parametrize("dataset", DATASETS, ids=[d.name for d in DATASETS])


@pytest.fixture
def datasets():
    """The table by name: datasets["chombo"].read()."""
    return {d.name: d for d in DATASETS}
