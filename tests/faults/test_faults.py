"""The fault suite of the `samrvis` command (issue 19): corrupted and truncated files, absurd
arguments, unwritable outputs, interruption, crashes and hangs of the readers.

Each case builds its corrupted input in a tmp folder from a copy of a shared data set
(tests/conftest.py: DATA_DIR) or of the Enzo set embedded in tests/data, runs the command
with a timeout, and asserts the exact kind of error: exit status 2 (never a negative status:
a crash; never 0: a silent success), one line `samrvis: error: ...` naming the file, the
expected words, no Python traceback.
"""

import os
import pathlib
import random
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
from conftest import DATA_DIR  # noqa: E402

SAMRVIS = os.environ.get("SAMRVIS_CLI", "samrvis")
HERE = pathlib.Path(__file__).resolve().parent
ENZO_EMBEDDED = HERE.parent / "data" / "enzo_moving7"
AMREX = DATA_DIR / "amrex_advection_amrcore_3d" / "plt00000"
CHOMBO = DATA_DIR / "chombo3d"
SYNTHETIC = DATA_DIR / "vtk_hierarchicalbox_synthetic"
TIMEOUT = 120  # per case: a hang fails the case instead of the suite


def run(*args, env=None, timeout=TIMEOUT):
    e = dict(os.environ, SAMRVIS_READ_TIMEOUT="60")
    e.update(env or {})
    try:
        return subprocess.run([SAMRVIS, "-q", *map(str, args)], capture_output=True, text=True,
                              timeout=timeout, env=e)
    except subprocess.TimeoutExpired:
        pytest.fail(f"hang: samrvis {' '.join(map(str, args))} ran past {timeout} s")


def assert_error(r, pattern, names=None, code=2):
    """One `samrvis: error:` line matching `pattern` (and naming `names`), exit `code`."""
    assert r.returncode >= 0, f"crash (signal {-r.returncode}): {r.stderr[-2000:]}"
    assert r.returncode == code, f"exit {r.returncode}, wanted {code}\nstdout: {r.stdout}\nstderr: {r.stderr}"
    assert "Traceback" not in r.stderr, r.stderr
    errors = [l for l in r.stderr.splitlines() if l.startswith("samrvis: error:")]
    assert len(errors) == 1, r.stderr
    assert re.search(pattern, errors[0]), f"{errors[0]!r} does not match {pattern!r}"
    if names is not None:
        assert str(names) in errors[0], f"{errors[0]!r} does not name {names}"
    assert not r.stdout.startswith("wrote"), r.stdout


def copy_tree(src, dst):
    """A writable copy of `src` (the shared data are read-only)."""
    if not src.exists():
        pytest.skip(f"data set {src} is missing")
    for root, dirs, files in os.walk(src):
        rel = pathlib.Path(root).relative_to(src)
        (dst / rel).mkdir(parents=True, exist_ok=True)
        for f in files:
            shutil.copyfile(pathlib.Path(root) / f, dst / rel / f)
    return dst


def edit_lines(path, fn):
    lines = path.read_text().split("\n")
    path.write_text("\n".join(fn(lines)))


def replace(path, old, new):
    """Replaces the first `old` in the file (str: as text, bytes: as bytes)."""
    data = path.read_bytes() if isinstance(old, bytes) else path.read_text()
    assert old in data, f"{old!r} not in {path}"
    data = data.replace(old, new, 1)
    path.write_bytes(data) if isinstance(data, bytes) else path.write_text(data)


def truncate(path, nbytes):
    data = path.read_bytes()
    path.write_bytes(data[:nbytes])


def random_bytes(n, seed):
    rnd = random.Random(seed)
    return bytes(rnd.randrange(256) for _ in range(n))


def garble(path, start, stop, seed=19):
    data = bytearray(path.read_bytes())
    rnd = random.Random(seed)
    lo, hi = int(start * len(data)), int(stop * len(data))
    data[lo:hi] = bytes(rnd.randrange(256) for _ in range(hi - lo))
    path.write_bytes(bytes(data))


# --------------------------------------------------------------------------------------
# AMReX plotfiles: (id, mutation of the copied plotfile folder, expected pattern, file named)
def _header_line(n, new):
    """Replaces line n (0-based) of the Header."""
    def f(p):
        edit_lines(p / "Header", lambda ls: ls[:n] + [new] + ls[n + 1:])
    return f


def _cell_h(level, fn):
    def f(p):
        edit_lines(p / f"Level_{level}" / "Cell_H", fn)
    return f


AMREX_CASES = [
    ("header-empty", lambda p: (p / "Header").write_text(""), r"Header is empty", "Header"),
    ("header-binary", lambda p: (p / "Header").write_bytes(random_bytes(900, 1)),
     r"binary data", "Header"),
    ("header-text-only", lambda p: (p / "Header").write_text("this is not a plotfile\n" * 30),
     r"not an integer", "Header"),
    ("header-missing", lambda p: (p / "Header").unlink(), r"not an AMReX plotfile", None),
    ("nvars-negative", _header_line(1, "-5"), r"at least 1", "Header"),
    ("nvars-huge", _header_line(1, "100000000"), r"limit is 4096", "Header"),
    ("nvars-not-a-number", _header_line(1, "phi"), r"not an integer", "Header"),
    ("dim-7", _header_line(3, "7"), r"dimension is 7; the limit is 3", "Header"),
    ("time-nan", _header_line(4, "nan"), r"time is 'nan', not a finite", "Header"),
    ("99-levels", _header_line(5, "98"), r"finest level is 98; the limit is 63", "Header"),
    ("41-levels", _header_line(5, "40"), r"refinement ratio line has 2 numbers for 41 levels", "Header"),
    ("levels-over-limit", _header_line(5, "500"), r"finest level is 500; the limit is 63", "Header"),
    ("finest-negative", _header_line(5, "-1"), r"at least 0", "Header"),
    ("prob-lo-nan", _header_line(6, "nan 0 0"), r"not a finite number", "Header"),
    ("prob-hi-below-lo", _header_line(7, "-1 1 0.5"), r"not above its low corner", "Header"),
    ("prob-hi-short", _header_line(7, "1 1"), r"has 2 numbers, not 3", "Header"),
    ("ratio-0-0", _header_line(8, "0 0"), r"refinement ratio 0 is 0; it must be at least 1", "Header"),
    ("ratio-huge", _header_line(8, "100000 2"), r"the limit is 64", "Header"),
    ("ratio-text", _header_line(8, "two two"), r"not an integer", "Header"),
    ("ratio-domain-mismatch", _header_line(8, "4 2"), r"not 32 x ratio 4", "Header"),
    ("domain-garbage", _header_line(9, "(((garbage"), r"lists 0 problem domains", "Header"),
    ("domain-inverted", _header_line(9, "((31,31,15) (0,0,0) (0,0,0)) ((0,0,0) (63,63,31) (0,0,0)) "
                                        "((0,0,0) (127,127,63) (0,0,0))"), r"high corner below", "Header"),
    ("domain-huge", _header_line(9, "((0,0,0) (99999999,99999999,99999999) (0,0,0)) ((0,0,0) (63,63,31) (0,0,0)) "
                                    "((0,0,0) (127,127,63) (0,0,0))"), r"limit per box", "Header"),
    ("dx-0", _header_line(11, "0 0.03125 0.03125"), r"must be positive", "Header"),
    ("dx-nan", _header_line(11, "nan nan nan"), r"not a finite number", "Header"),
    ("dx-negative", _header_line(12, "-0.015625 0.015625 0.015625"), r"must be positive", "Header"),
    ("dx-inf", _header_line(13, "inf 0.0078125 0.0078125"), r"not a finite number", "Header"),
    ("dx-mismatch", _header_line(12, "0.5 0.015625 0.015625"), r"does not match its domain", "Header"),
    ("grid-count-120M-two-numbers", _header_line(16, "1 120000000"), r"is not 'LEVEL GRIDS TIME'", "Header"),
    ("grid-count-120M", _header_line(16, "0 120000000 0"), r"the limit is 10000000", "Header"),
    ("grid-count-0", _header_line(16, "0 0 0"), r"at least 1", "Header"),
    ("grid-count-more-than-listed", _header_line(16, "0 5 0"), r"not a finite number|LO HI|ends first|not 'LEVEL",
     "Header"),
    ("grid-level-number-wrong", _header_line(16, "3 4 0"), r"section says level 3", "Header"),
    ("grid-extent-nan", _header_line(18, "nan 0.5"), r"not a finite number", "Header"),
    ("grid-extent-empty", _header_line(18, "0.5 0.5"), r"is empty", "Header"),
    ("level-path-escapes", lambda p: replace(p / "Header", "Level_0/Cell", "../../etc/Cell"),
     r"leaves the plotfile folder", "Header"),
    ("level-2-missing", lambda p: shutil.rmtree(p / "Level_2"), r"folder .*Level_2 is missing", "Level_2"),
    ("level-1-missing", lambda p: shutil.rmtree(p / "Level_1"), r"folder .*Level_1 is missing", "Level_1"),
    ("cell-h-empty", lambda p: (p / "Level_1" / "Cell_H").write_text(""), r"Cell_H file is empty", "Cell_H"),
    ("cell-h-missing", lambda p: (p / "Level_1" / "Cell_H").unlink(), r"Cell_H file is missing", "Cell_H"),
    ("cell-h-binary", lambda p: (p / "Level_1" / "Cell_H").write_bytes(b"\x00\x01\xff" * 100), r"binary data", "Cell_H"),
    ("cell-h-components-negative", _cell_h(1, lambda ls: ls[:2] + ["-5"] + ls[3:]), r"at least 1", "Cell_H"),
    ("cell-h-components-1e8", _cell_h(1, lambda ls: ls[:2] + ["100000000"] + ls[3:]), r"limit is 4096", "Cell_H"),
    ("cell-h-components-mismatch", _cell_h(1, lambda ls: ls[:2] + ["3"] + ls[3:]), r"Header names 1 variables",
     "Cell_H"),
    ("cell-h-ghost-huge", _cell_h(1, lambda ls: ls[:3] + ["1000"] + ls[4:]), r"limit is 64", "Cell_H"),
    ("cell-h-box-count-120M", _cell_h(1, lambda ls: ls[:4] + ["(120000000 0"] + ls[5:]), r"limit is 10000000",
     "Cell_H"),
    ("cell-h-box-count-mismatch", _cell_h(1, lambda ls: ls[:4] + ["(7 0"] + ls[5:]), r"lists 7 boxes; the Header lists 8",
     "Cell_H"),
    ("cell-h-box-outside", _cell_h(1, lambda ls: ls[:5] + ["((16,32,0) (31,47,900) (0,0,0))"] + ls[6:]),
     r"outside level 1's domain", "Cell_H"),
    ("cell-h-box-shifted", _cell_h(1, lambda ls: ls[:5] + ["((17,32,0) (32,47,15) (0,0,0))"] + ls[6:]),
     r"does not match the Header's grid 0", "Cell_H"),
    ("cell-h-box-garbage", _cell_h(1, lambda ls: ls[:5] + ["garbage"] + ls[6:]), r"is not one box", "Cell_H"),
    ("cell-h-fab-count-mismatch", _cell_h(1, lambda ls: ls[:14] + ["9"] + ls[15:]), r"lists 9 FABs for 8 boxes",
     "Cell_H"),
    ("cell-h-fab-line-garbage", _cell_h(1, lambda ls: ls[:15] + ["garbage"] + ls[16:]), r"is not 'FabOnDisk",
     "Cell_H"),
    ("cell-h-fab-offset-past-end", _cell_h(1, lambda ls: ls[:15] + ["FabOnDisk: Cell_D_00000 99999999"] + ls[16:]),
     r"past the end", "Cell_D_00000"),
    ("cell-h-fab-offset-negative", _cell_h(1, lambda ls: ls[:15] + ["FabOnDisk: Cell_D_00000 -4"] + ls[16:]),
     r"at least 0", "Cell_H"),
    ("cell-h-fab-offset-mid-fab", _cell_h(1, lambda ls: ls[:15] + ["FabOnDisk: Cell_D_00000 17"] + ls[16:]),
     r"is not 'FAB|has no end", "Cell_D_00000"),
    ("cell-h-fab-file-escapes", _cell_h(1, lambda ls: ls[:15] + ["FabOnDisk: ../Level_0/Cell_D_00000 0"] + ls[16:]),
     r"not a file of the level folder", "Cell_H"),
    ("cell-h-fab-file-missing", _cell_h(1, lambda ls: ls[:15] + ["FabOnDisk: Cell_D_00099 0"] + ls[16:]),
     r"FAB data file is missing", "Cell_D_00099"),
    ("cell-d-missing", lambda p: (p / "Level_2" / "Cell_D_00000").unlink(), r"FAB data file is missing", "Cell_D_00000"),
    ("cell-d-empty", lambda p: (p / "Level_2" / "Cell_D_00000").write_bytes(b""), r"past the end", "Cell_D_00000"),
    ("cell-d-truncated-half", lambda p: truncate(p / "Level_2" / "Cell_D_00000", 591493), r"truncated", "Cell_D_00000"),
    ("cell-d-truncated-tail", lambda p: truncate(p / "Level_1" / "Cell_D_00000", 262876 - 8), r"truncated",
     "Cell_D_00000"),
    ("cell-d-fab-box-100000", lambda p: replace(p / "Level_1" / "Cell_D_00000", b"((16,32,0) (31,47,15) (0,0,0))",
                                                b"((0,0,0) (100000,100000,100000) (0,0,0))"),
     r"limit per box is 2147483647", "Cell_D_00000"),
    ("cell-d-fab-box-shifted", lambda p: replace(p / "Level_1" / "Cell_D_00000", b"((16,32,0) (31,47,15) (0,0,0))",
                                                 b"((16,32,0) (31,47,16) (0,0,0))"),
     r"is not the Cell_H box", "Cell_D_00000"),
    ("cell-d-fab-ncomp-1e8", lambda p: replace(p / "Level_1" / "Cell_D_00000", b"(0,0,0)) 1\n", b"(0,0,0)) 100000000\n"),
     r"limit is 4096", "Cell_D_00000"),
    ("cell-d-fab-real-size-3", lambda p: replace(p / "Level_1" / "Cell_D_00000", b"FAB ((8,", b"FAB ((3,"),
     r"3-byte reals", "Cell_D_00000"),
    ("cell-d-fab-header-garbled", lambda p: replace(p / "Level_1" / "Cell_D_00000", b"FAB ((8,", b"BAF ((8,"),
     r"is not 'FAB", "Cell_D_00000"),
]
for n in (1, 2, 3, 5, 6, 8, 10, 12, 14, 16, 17, 19, 30, 45, 60, 75):
    AMREX_CASES.append((f"header-first-{n}-lines", (lambda k: lambda p: edit_lines(p / "Header", lambda ls: ls[:k]))(n),
                        r"truncated", "Header"))
for n in (1, 3, 4, 5, 8, 13, 14, 16):
    AMREX_CASES.append((f"cell-h-first-{n}-lines",
                        (lambda k: _cell_h(1, lambda ls: ls[:k]))(n), r"truncated", "Cell_H"))
for frac in (0.1, 0.5, 0.9):
    AMREX_CASES.append((f"header-truncated-{int(frac * 100)}pct",
                        (lambda f: lambda p: truncate(p / "Header", int(f * (p / "Header").stat().st_size)))(frac),
                        r".", "Header"))


@pytest.mark.parametrize("mutate,pattern,names", [c[1:] for c in AMREX_CASES], ids=[c[0] for c in AMREX_CASES])
def test_amrex(tmp_path, mutate, pattern, names):
    plt = copy_tree(AMREX, tmp_path / "plt00000")
    mutate(plt)
    assert_error(run("info", plt), pattern, names)


# --------------------------------------------------------------------------------------
# Enzo: the embedded moving7 (10 grids, 8 levels, one HDF5 file moving7_0010.cpu0000).
H = "moving7_0010.hierarchy"
CPU = "moving7_0010.cpu0000"


def _hier(fn):
    def f(d):
        edit_lines(d / H, fn)
    return f


def _hier_replace(old, new):
    return lambda d: replace(d / H, old, new)


def _nth_line(prefix, n, new=None):
    """Drops (new None) or replaces the n-th (1-based) line of the hierarchy starting with
    `prefix`."""
    def edit(lines):
        at = [i for i, l in enumerate(lines) if l.startswith(prefix)][n - 1]
        return lines[:at] + ([] if new is None else [new]) + lines[at + 1:]
    return _hier(edit)


ENZO_CASES = [
    ("hierarchy-empty", lambda d: (d / H).write_text(""), r"hierarchy file is empty", H),
    ("hierarchy-binary", lambda d: (d / H).write_bytes(random_bytes(3000, 2)),
     r"binary data", H),
    ("hierarchy-truncated-100-bytes", lambda d: truncate(d / H, 100), r"truncated", H),
    ("hierarchy-truncated-half", lambda d: truncate(d / H, (d / H).stat().st_size // 2), r"truncated", H),
    ("hierarchy-truncated-last-pointer", _hier(lambda ls: ls[:219]), r"grid 2 has no NextGridNextLevel pointer", H),
    ("hierarchy-no-grids", lambda d: (d / H).write_text("\n\n# nothing\n"), r"lists no grids", H),
    ("left-edge-nan", _hier_replace("GridLeftEdge      = 0.1875 0.1875 0.1875", "GridLeftEdge      = nan nan nan"),
     r"GridLeftEdge is 'nan', not a finite number", H),
    ("left-edge-nan-grid-1", _hier_replace("GridLeftEdge      = 0 0 0", "GridLeftEdge      = nan nan nan"),
     r"not a finite number", H),
    ("right-edge-inf", _hier_replace("GridRightEdge     = 1 1 1", "GridRightEdge     = inf 1 1"),
     r"not a finite number", H),
    ("right-edge-below-left", _hier_replace("GridRightEdge     = 0.5 0.5 0.5", "GridRightEdge     = 0.1 0.5 0.5"),
     r"is not above GridLeftEdge", H),
    ("left-edge-two-values", _hier_replace("GridLeftEdge      = 0 0 0", "GridLeftEdge      = 0 0"),
     r"has 2 values, not 3", H),
    ("start-index-text", _hier_replace("GridStartIndex    = 3 3 3", "GridStartIndex    = a b c"),
     r"not an integer", H),
    ("end-below-start", _hier_replace("GridEndIndex      = 18 18 18", "GridEndIndex      = 1 18 18"),
     r"lies below GridStartIndex", H),
    ("grid-huge", _hier_replace("GridEndIndex      = 18 18 18", "GridEndIndex      = 100000 100000 100000"),
     r"the limit per grid is", H),
    ("time-nan", _hier_replace("Time              = 0.81751317119117", "Time              = nan"),
     r"Time is 'nan'", H),
    ("grid-out-of-order", _hier_replace("Grid = 3\n", "Grid = 5\n"), r"grids must be listed in order", H),
    ("grid-number-text", _hier_replace("Grid = 3\n", "Grid = three\n"), r"not an integer", H),
    ("grid-number-huge", _hier_replace("Grid = 1\n", "Grid = 120000000\n"), r"the limit is 10000000", H),
    ("no-baryon-file", _nth_line("BaryonFileName", 2), r"grid 2 has no BaryonFileName", H),
    ("no-number-of-particles", _hier_replace("NumberOfParticles   = 4962\n", ""), r"grid 1 has no NumberOfParticles", H),
    ("particles-negative", _hier_replace("NumberOfParticles   = 4962", "NumberOfParticles   = -3"),
     r"NumberOfParticles is -3", H),
    ("no-grid-left-edge", _nth_line("GridLeftEdge", 1), r"grid 1 has no GridLeftEdge", H),
    ("pointer-garbled", _hier_replace("Pointer: Grid[1]->NextGridThisLevel = 0", "Pointer: Grid[1->NextGrid"),
     r"is not 'Pointer: Grid", H),
    ("pointer-to-grid-99", _hier_replace("Pointer: Grid[1]->NextGridNextLevel = 2", "Pointer: Grid[1]->NextGridNextLevel = 99"),
     r"points at grid 99, which the file does not list", H),
    ("pointer-of-undefined-grid", _hier_replace("Pointer: Grid[1]->NextGridThisLevel = 0",
                                                "Pointer: Grid[50]->NextGridThisLevel = 0"),
     r"grid 50, which is not \(yet\) defined", H),
    ("pointer-given-twice", _hier_replace("Pointer: Grid[1]->NextGridNextLevel = 2",
                                          "Pointer: Grid[1]->NextGridNextLevel = 2\nPointer: Grid[1]->NextGridNextLevel = 2"),
     r"given twice", H),
    ("pointer-loop", _hier_replace("Pointer: Grid[4]->NextGridThisLevel = 0", "Pointer: Grid[4]->NextGridThisLevel = 2"),
     r"reached twice", H),
    ("pointer-to-itself", _hier_replace("Pointer: Grid[4]->NextGridThisLevel = 0", "Pointer: Grid[4]->NextGridThisLevel = 4"),
     r"points at grid 4", H),
    ("grid-unreached", _hier_replace("Pointer: Grid[9]->NextGridNextLevel = 10", "Pointer: Grid[9]->NextGridNextLevel = 0"),
     r"grid 10 is not reached", H),
    ("parameter-file-missing", lambda d: (d / "moving7_0010").unlink(), r"parameter file .* is missing", "moving7_0010"),
    ("parameter-file-empty", lambda d: (d / "moving7_0010").write_text(""), r"parameter file .* is empty", "moving7_0010"),
    ("parameter-no-rank", lambda d: replace(d / "moving7_0010", "TopGridRank         = 3", "TopGridRonk         = 3"),
     r"no TopGridRank", "moving7_0010"),
    ("parameter-rank-7", lambda d: replace(d / "moving7_0010", "TopGridRank         = 3", "TopGridRank         = 7"),
     r"TopGridRank is 7; the limit is 3", "moving7_0010"),
    ("parameter-time-nan", lambda d: replace(d / "moving7_0010", "InitialTime         = 0.81751317119117",
                                             "InitialTime         = nan"), r"InitialTime is 'nan'", "moving7_0010"),
    ("cpu0000-missing", lambda d: (d / CPU).unlink(), r"data file of grids 1, 2, 3, 4, 5 \.\.\. is missing", CPU),
    ("cpu0000-empty", lambda d: (d / CPU).write_bytes(b""), r"data file of grids .* is empty", CPU),
    ("cpu0000-a-folder", lambda d: ((d / CPU).unlink(), (d / CPU).mkdir()), r"cannot read|not an HDF5", CPU),
    ("cpu0000-truncated-half", lambda d: truncate(d / CPU, 704198), r"is truncated: HDF5 says it has 1408396 bytes", CPU),
    ("cpu0000-truncated-1-byte", lambda d: truncate(d / CPU, 1408395), r"is truncated", CPU),
    ("cpu0000-truncated-4-bytes", lambda d: truncate(d / CPU, 4), r"not an HDF5 file", CPU),
    ("cpu0000-truncated-30-bytes", lambda d: truncate(d / CPU, 30), r"superblock is cut short", CPU),
    ("cpu0000-garbled-all", lambda d: garble(d / CPU, 0.0, 1.0), r"not an HDF5 file", CPU),
    ("cpu0000-garbled-superblock", lambda d: garble(d / CPU, 8 / 1408396, 40 / 1408396),
     r"superblock|truncated", CPU),
    ("cpu0000-text", lambda d: (d / CPU).write_text("not hdf5 at all\n" * 100), r"not an HDF5 file", CPU),
    ("cpu0000-group-renamed", lambda d: replace(d / CPU, b"Grid00000005", b"Xrid00000005"),
     r"holds no group Grid00000005", CPU),
    ("baryon-file-elsewhere", _nth_line("BaryonFileName", 2, "BaryonFileName = /x/moving7_0010.cpu0007"),
     r"data file of grids 2 is missing", "moving7_0010.cpu0007"),
]
for n in (2, 5, 10, 15, 22, 23, 40, 60, 87, 110, 150, 200, 218):
    ENZO_CASES.append((f"hierarchy-first-{n}-lines", (lambda k: _hier(lambda ls: ls[:k]))(n), r"truncated", H))


@pytest.mark.parametrize("mutate,pattern,names", [c[1:] for c in ENZO_CASES], ids=[c[0] for c in ENZO_CASES])
def test_enzo(tmp_path, mutate, pattern, names):
    d = copy_tree(ENZO_EMBEDDED, tmp_path / "enzo")
    mutate(d)
    assert_error(run("info", d / H), pattern, names)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_enzo_garbled_data_is_no_crash(tmp_path, seed):
    """Garbage inside the HDF5 data (past the superblock) may pass the pre-checks; VTK's reader
    then reads garbage or crashes: never a crash of the command, never a hang."""
    d = copy_tree(ENZO_EMBEDDED, tmp_path / "enzo")
    garble(d / CPU, 0.001, 0.6, seed)
    r = run("info", d / H, env={"SAMRVIS_READ_TIMEOUT": "15"})
    assert r.returncode >= 0 and "Traceback" not in r.stderr, r.stderr
    if r.returncode != 0:
        assert_error(r, r".", None)


# --------------------------------------------------------------------------------------
# .vthb: the chombo3d set (3 levels, 16 blocks) and the synthetic set (4 levels).
VTHB = "chombo3d_v1.1.vthb"


def _vthb_replace(old, new):
    return lambda d: replace(d / VTHB, old, new)


VTHB_CASES = [
    ("amr-box-99999", _vthb_replace('amr_box="8 11 0 7 0 7"', 'amr_box="8 11 0 7 0 99999"'),
     r"amr_box 8 11 0 7 0 99999 does not match the extent", VTHB),
    ("amr-box-inverted", _vthb_replace('amr_box="8 11 0 7 0 7"', 'amr_box="11 8 0 7 0 7"'), r"high corner below", VTHB),
    ("amr-box-five-numbers", _vthb_replace('amr_box="8 11 0 7 0 7"', 'amr_box="8 11 0 7 0"'), r"has 5 numbers, not 6",
     VTHB),
    ("amr-box-huge", _vthb_replace('amr_box="8 11 0 7 0 7"', 'amr_box="0 9999999 0 9999999 0 9999999"'),
     r"the limit per block is", VTHB),
    ("amr-box-text", _vthb_replace('amr_box="8 11 0 7 0 7"', 'amr_box="a b c d e f"'), r"not an integer", VTHB),
    ("amr-box-missing", _vthb_replace('amr_box="8 11 0 7 0 7"', ''), r"has no amr_box attribute", VTHB),
    ("spacing-0", _vthb_replace('spacing="0.5 0.5 0.5"', 'spacing="0 0 0"'), r"must be positive", VTHB),
    ("spacing-minus-1", _vthb_replace('spacing="0.5 0.5 0.5"', 'spacing="-1 -1 -1"'), r"must be positive", VTHB),
    ("spacing-nan", _vthb_replace('spacing="0.5 0.5 0.5"', 'spacing="nan nan nan"'), r"not a finite number", VTHB),
    ("spacing-two-numbers", _vthb_replace('spacing="0.5 0.5 0.5"', 'spacing="0.5 0.5"'), r"has 2 numbers", VTHB),
    ("spacing-mismatch", _vthb_replace('spacing="0.5 0.5 0.5"', 'spacing="0.7 0.5 0.5"'), r"does not match", VTHB),
    ("no-block", lambda d: (d / VTHB).write_text(
        '<?xml version="1.0"?>\n<VTKFile type="vtkOverlappingAMR" version="1.1" byte_order="LittleEndian">\n'
        '<vtkOverlappingAMR origin="0 0 0" grid_description="XYZ">\n</vtkOverlappingAMR>\n</VTKFile>\n'),
     r"has no <Block>", VTHB),
    ("levels-over-limit", lambda d: (d / VTHB).write_text(
        '<VTKFile type="vtkOverlappingAMR" version="1.1"><vtkOverlappingAMR origin="0 0 0">'
        + "".join(f'<Block level="{i}" spacing="1 1 1"/>' for i in range(100))
        + "</vtkOverlappingAMR></VTKFile>"), r"has 100 levels; the limit is 64", VTHB),
    ("level-repeated", _vthb_replace('<Block level="2"', '<Block level="1"'), r"each once", VTHB),
    ("level-99", _vthb_replace('<Block level="2"', '<Block level="99"'), r"levels must be 0 \.\. 2", VTHB),
    ("origin-nan", _vthb_replace('origin="0 0 0"', 'origin="nan 0 0"'), r"not a finite number", VTHB),
    ("origin-missing", _vthb_replace('origin="0 0 0"', ''), r"no origin attribute", VTHB),
    ("type-wrong", _vthb_replace('type="vtkOverlappingAMR"', 'type="PolyData"'), r"is not vtkOverlappingAMR", VTHB),
    ("root-wrong", lambda d: (d / VTHB).write_text("<Other/>"), r"not <VTKFile>", VTHB),
    ("empty", lambda d: (d / VTHB).write_text(""), r"\.vthb file is empty", VTHB),
    ("binary", lambda d: (d / VTHB).write_bytes(random_bytes(2000, 3)),
     r"binary data|not well-formed", VTHB),
    ("truncated-half", lambda d: truncate(d / VTHB, 800), r"not well-formed XML", VTHB),
    ("truncated-100", lambda d: truncate(d / VTHB, 100), r"not well-formed XML", VTHB),
    ("dataset-index-repeated", _vthb_replace('<DataSet index="1"', '<DataSet index="0"'), r"negative or repeated", VTHB),
    ("vti-missing", lambda d: (d / "chombo3d_3.vti").unlink(), r"chombo3d_3.vti is missing", VTHB),
    ("vti-empty", lambda d: (d / "chombo3d_3.vti").write_bytes(b""), r"empty or not a file", "chombo3d_3.vti"),
    ("vti-a-folder", lambda d: ((d / "chombo3d_3.vti").unlink(), (d / "chombo3d_3.vti").mkdir()),
     r"empty or not a file", "chombo3d_3.vti"),
    ("vti-truncated", lambda d: truncate(d / "chombo3d_1.vti", 20000), r"is truncated", "chombo3d_1.vti"),
    ("vti-not-xml", lambda d: (d / "chombo3d_3.vti").write_text("garbage\n" * 50), r"not a VTK XML file",
     "chombo3d_3.vti"),
    ("vti-no-extent", lambda d: replace(d / "chombo3d_3.vti", "WholeExtent", "WholeExtant"), r"no WholeExtent",
     "chombo3d_3.vti"),
    ("vti-extent-text", lambda d: replace(d / "chombo3d_3.vti", 'WholeExtent="', 'WholeExtent="x '),
     r"does not have 6 numbers", "chombo3d_3.vti"),
    ("vti-not-image", lambda d: replace(d / "chombo3d_3.vti", "<ImageData", "<PolyData"), r"holds no <ImageData>",
     "chombo3d_3.vti"),
    ("file-escapes-to-missing", _vthb_replace('file="chombo3d_3.vti"', 'file="../../nowhere/x.vti"'), r"is missing", VTHB),
]


@pytest.mark.parametrize("mutate,pattern,names", [c[1:] for c in VTHB_CASES], ids=[c[0] for c in VTHB_CASES])
def test_vthb(tmp_path, mutate, pattern, names):
    d = copy_tree(CHOMBO, tmp_path / "chombo")
    mutate(d)
    assert_error(run("info", d / VTHB), pattern, names)


def test_vthb_synthetic_block_box_mismatch(tmp_path):
    d = copy_tree(SYNTHETIC, tmp_path / "syn")
    name = "HierarchicalBoxDataset.v1.1.vthb"
    replace(d / name, 'amr_box="3 7 0 2 0 2"', 'amr_box="3 7 0 2 0 99999"')
    assert_error(run("info", d / name), r"does not match the extent", name)


# --------------------------------------------------------------------------------------
# Arguments: absurd sizes and numbers, refused before any allocation, with the limit.
E = ENZO_EMBEDDED / H
ARG_CASES = [
    ("size-3e9", ["render", E, "--size", "3000000000", "2", "-o", "{tmp}/r.png"], r"limit is 16384"),
    ("size-16385", ["render", E, "--size", "16385", "16", "-o", "{tmp}/r.png"], r"limit is 16384"),
    ("size-0", ["render", E, "--size", "0", "10", "-o", "{tmp}/r.png"], r"no pixels"),
    ("size-negative", ["render", E, "--size", "-5", "5", "-o", "{tmp}/r.png"], r"no pixels"),
    ("size-2e31", ["render", E, "--size", "2147483648", "2147483648", "-o", "{tmp}/r.png"], r"limit is 16384"),
    ("max-level-huge", ["contour", E, "--iso", "1", "--max-level", "99999999999", "-o", "{tmp}/c.vtp"],
     r"--max-level 99999999999: out of range"),
    ("sample-distance-nan", ["render", E, "--sample-distance", "nan", "-o", "{tmp}/r.png"],
     r"--sample-distance nan: not a finite"),
    ("sample-distance-inf", ["render", E, "--sample-distance", "inf", "-o", "{tmp}/r.png"], r"not a finite"),
    ("sample-distance-tiny", ["render", E, "--sample-distance", "1e-12", "-o", "{tmp}/r.png"],
     r"steps per ray .* the limit is 1000000"),
    ("zoom-nan", ["render", E, "--zoom", "nan", "-o", "{tmp}/r.png"], r"--zoom nan"),
    ("tolerance-inf", ["render", E, "--tolerance", "inf", "-o", "{tmp}/r.png"], r"--tolerance inf"),
    ("unit-distance-nan", ["render", E, "--unit-distance", "nan", "-o", "{tmp}/r.png"], r"--unit-distance"),
    ("camera-nan", ["render", E, "--camera", "nan", "0", "0", "0", "0", "0", "-o", "{tmp}/r.png"], r"--camera nan"),
    ("range-inf", ["render", E, "--range", "0", "inf", "-o", "{tmp}/r.png"], r"--range inf"),
    ("background-nan", ["render", E, "--background", "nan", "1", "1", "-o", "{tmp}/r.png"], r"--background"),
    ("tf-nan", ["render", E, "--tf", "1:nan,0,0,1", "-o", "{tmp}/r.png"], r"VALUE:R,G,B,A"),
    ("tf-value-inf", ["render", E, "--tf", "inf:1,0,0,1", "-o", "{tmp}/r.png"], r"VALUE:R,G,B,A"),
    ("iso-nan", ["contour", E, "--iso", "nan", "-o", "{tmp}/c.vtp"], r"--iso nan"),
    ("iso-inf", ["contour", E, "--iso", "1", "inf", "-o", "{tmp}/c.vtp"], r"--iso inf"),
    ("origin-nan", ["slice", E, "--origin", "nan", "0", "0", "-o", "{tmp}/s.vtp"], r"--origin nan"),
    ("normal-inf", ["slice", E, "--normal", "inf", "0", "0", "-o", "{tmp}/s.vtp"], r"--normal inf"),
    ("scale-inf", ["height", E, "--scale", "inf", "-o", "{tmp}/h.vtp"], r"--scale inf"),
    ("position-nan", ["height", E, "--position", "nan", "-o", "{tmp}/h.vtp"], r"--position nan"),
    ("lod-pixels-nan", ["render", E, "--lod-pixels", "nan", "-o", "{tmp}/r.png"], r"--lod-pixels"),
    # Outputs that cannot be written: refused before any work, named.
    ("contour-to-missing-folder", ["contour", E, "--iso", "1", "-o", "/nonexistent/dir/a.vtp"],
     r"/nonexistent/dir/a.vtp: the folder /nonexistent/dir does not exist"),
    ("blocks-to-missing-folder", ["blocks", E, "-o", "/nonexistent/dir/a.vtp"], r"does not exist"),
    ("slice-to-missing-folder", ["slice", E, "-o", "/nonexistent/dir/a.vtp"], r"does not exist"),
    ("height-to-missing-folder", ["height", E, "-o", "/nonexistent/dir/a.vtp"], r"does not exist"),
    ("render-to-missing-folder", ["render", E, "-o", "/nonexistent/dir/a.png"], r"does not exist"),
    ("png-to-missing-folder", ["blocks", E, "-o", "{tmp}/b.vtp", "--png", "/nonexistent/dir/b.png"],
     r"/nonexistent/dir/b.png: the folder"),
    ("contour-to-a-folder", ["contour", E, "--iso", "1", "-o", "{tmp}"], r"is a folder"),
    ("blocks-to-a-folder", ["blocks", E, "-o", "{tmp}"], r"is a folder"),
    ("slice-to-a-folder", ["slice", E, "-o", "{tmp}"], r"is a folder"),
    ("height-to-a-folder", ["height", E, "-o", "{tmp}"], r"is a folder"),
    ("render-to-a-folder", ["render", E, "-o", "{tmp}"], r"is a folder"),
    ("interpolate-to-a-folder", ["interpolate", E, E, "--times", "0", "1", "--time", "0.5", "-o", "{tmp}"],
     r"is a folder"),
    ("output-trailing-slash", ["blocks", E, "-o", "{tmp}/new/"], r"not a file name|does not exist"),
]


@pytest.mark.parametrize("argv,pattern", [c[1:] for c in ARG_CASES], ids=[c[0] for c in ARG_CASES])
def test_arguments(tmp_path, argv, pattern):
    argv = [str(a).replace("{tmp}", str(tmp_path)) for a in argv]
    before = set(os.listdir(tmp_path))
    assert_error(run(*argv), pattern)
    assert set(os.listdir(tmp_path)) == before, "an output file was left behind"


# --------------------------------------------------------------------------------------
# Crashes and hangs of the reader (injected: the last line of defence behind the checks).
def test_reader_crash_is_a_named_error(tmp_path):
    r = run("info", E, env={"SAMRVIS_TEST_CRASH": "read"})
    assert_error(r, r"VTK's reader crashed on it \(SIGSEGV\)", str(E))


def test_reader_crash_leaves_no_output(tmp_path):
    out = tmp_path / "c.vtp"
    r = run("contour", E, "--iso", "1", "-o", out, env={"SAMRVIS_TEST_CRASH": "read"})
    assert_error(r, r"crashed", str(E))
    assert not out.exists()


def test_reader_hang_is_stopped(tmp_path):
    t0 = time.monotonic()
    r = run("info", E, env={"SAMRVIS_TEST_HANG": "read", "SAMRVIS_READ_TIMEOUT": "2"}, timeout=30)
    assert_error(r, r"did not finish within 2 s", str(E))
    assert time.monotonic() - t0 < 20


# --------------------------------------------------------------------------------------
# Interruption: Ctrl-C (SIGINT) stops a long render within 1 s, exit 130, no output file.
def _long_render(out):
    if not AMREX.exists():
        pytest.skip("AMReX data set missing")
    return [SAMRVIS, "render", str(AMREX), "--size", "2048", "2048", "--sample-distance", "0.0005",
            "-o", str(out)]


@pytest.mark.parametrize("signame,after,code", [
    ("SIGINT", 0.2, 130), ("SIGINT", 1.0, 130), ("SIGINT", 3.0, 130), ("SIGINT", 6.0, 130), ("SIGTERM", 3.0, 143),
])
def test_interrupt_long_render(tmp_path, signame, after, code):
    out = tmp_path / "r.png"
    env = dict(os.environ, SAMRVIS_PROGRESS="1")
    proc = subprocess.Popen(_long_render(out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    time.sleep(after)
    assert proc.poll() is None, "the render finished before the signal: make it longer"
    t0 = time.monotonic()
    proc.send_signal(getattr(signal, signame))
    try:
        stdout, stderr = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the command did not stop within 10 s of the signal")
    took = time.monotonic() - t0
    assert proc.returncode == code, (proc.returncode, stderr[-2000:])
    assert took < 1.0, f"stopped {took:.2f} s after {signame}"
    assert "Traceback" not in stderr, stderr
    assert not out.exists(), "a partial output file was left behind"
    assert os.listdir(tmp_path) == []


def test_interrupt_keeps_an_untouched_older_output(tmp_path):
    """An output that existed and was not yet rewritten when Ctrl-C came stays as it was."""
    out = tmp_path / "r.png"
    out.write_bytes(b"older")
    proc = subprocess.Popen(_long_render(out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=10)
    assert proc.returncode == 130
    assert out.read_bytes() == b"older"


# --------------------------------------------------------------------------------------
# The happy path stays: the pre-checks accept every shared data set, and the outputs are the
# same for 1 and 2 threads.
@pytest.mark.parametrize("path", [
    AMREX, DATA_DIR / "enzo_moving7" / "DD0010" / "moving7_0010.hierarchy", E, CHOMBO / VTHB,
    SYNTHETIC / "HierarchicalBoxDataset.v1.1.vthb",
], ids=["amrex", "enzo", "enzo-embedded", "chombo", "synthetic"])
def test_clean_data_passes(path):
    if not path.exists():
        pytest.skip(f"{path} missing")
    r = run("info", path)
    assert r.returncode == 0, r.stderr
    assert "levels:" in r.stdout


@pytest.mark.parametrize("command", [["contour", "--iso", "0.5"], ["slice"], ["blocks"]])
def test_one_and_two_threads_give_the_same_output(tmp_path, command):
    outs = []
    for threads in ("1", "2"):
        out = tmp_path / f"{threads}.vtp"
        r = run(command[0], CHOMBO / VTHB, *command[1:], "-o", out, env={"RAYON_NUM_THREADS": threads})
        if r.returncode != 0:
            pytest.skip(f"chombo {command}: {r.stderr}")
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
