"""Checks of what the `samrvis` command hands VTK 9.1's readers, and of its own arguments.

VTK 9.1's vtkAMReXGridReader, vtkAMREnzoReader and vtkXMLUniformGridAMRReader crash, abort,
allocate without bound or loop forever on many corrupted files (an empty or truncated
Header or Cell_H, a missing level folder, a ratio of 0, a NaN edge in an Enzo hierarchy, a
.vthb box that does not match its image file ...). Before a file reaches one of them, the
function of its format here reads the file's structure in pure Python, checks it against
itself and against the files on disk, and raises InputError with one line naming the file
and the problem. Sizes that cannot be honoured (levels, patches, cells, components, image
sizes, steps per ray) are refused with the limit in the message, before anything is
allocated.

Nothing here imports VTK.
"""

import math
import mmap
import os
import re
import xml.etree.ElementTree as ET

# Hard limits. Each message that refuses a size names its limit.
MAX_LEVELS = 64  # deep zoom hierarchies have 20-40 levels
MAX_PATCHES = 10_000_000  # patches (grids, FABs, blocks) in one file
MAX_CELLS_PER_PATCH = 2**31 - 1  # VTK image dimensions are ints
MAX_COMPONENTS = 4096  # variables of an AMReX plotfile
MAX_RATIO = 64  # refinement ratio between two levels
MAX_GHOST = 64  # ghost layers of an AMReX FAB
MAX_TEXT_BYTES = 1 << 30  # a Header, Cell_H, .hierarchy or .vthb read as text
MAX_IMAGE_SIDE = 16384  # pixels per side of a picture
MAX_PIXELS = 1 << 28  # pixels of a picture (1 GiB of RGBA)
MAX_STEPS_PER_RAY = 1_000_000  # ray-marching steps along the domain diagonal
INT_LIMIT = 2**31 - 1  # what a VTK int setter takes


class InputError(Exception):
    """A file or argument the command refuses; the text is the one-line message."""


def _fail(path, problem):
    raise InputError(f"{path}: {problem}")


# --------------------------------------------------------------------------------------
# Numbers as the C++ readers parse them (iostream >>: no nan, no inf, no hex).
_INT = re.compile(r"[+-]?\d+\Z")
_FLOAT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\Z")


def _int(path, text, what, lo=None, hi=None):
    text = text.strip()
    if not _INT.match(text):
        _fail(path, f"{what} is '{_short(text)}', not an integer")
    v = int(text)
    if lo is not None and v < lo:
        _fail(path, f"{what} is {v}; it must be at least {lo}")
    if hi is not None and v > hi:
        _fail(path, f"{what} is {v}; the limit is {hi}")
    return v


def _float(path, text, what, positive=False):
    text = text.strip()
    if not _FLOAT.match(text):
        _fail(path, f"{what} is '{_short(text)}', not a finite number")
    v = float(text)
    if not math.isfinite(v):
        _fail(path, f"{what} is {text}, not a finite number")
    if positive and not v > 0:
        _fail(path, f"{what} is {text}; it must be positive")
    return v


def _short(text, n=40):
    text = text.replace("\n", " ")
    return text if len(text) <= n else text[:n] + "..."


def _read_text(path, what="file"):
    """The file as text; refuses a missing, empty, huge or binary file."""
    try:
        size = os.path.getsize(path)
    except OSError:
        _fail(path, f"{what} is missing")
    if not os.path.isfile(path):
        _fail(path, f"{what} is not a regular file")
    if size == 0:
        _fail(path, f"{what} is empty")
    if size > MAX_TEXT_BYTES:
        _fail(path, f"{what} has {size} bytes; the limit for a text file is {MAX_TEXT_BYTES}")
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        _fail(path, f"cannot read the {what} ({e.strerror})")
    if b"\0" in data:
        _fail(path, f"{what} holds binary data, not text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        _fail(path, f"{what} holds binary data, not text")


class _Lines:
    """A cursor over the lines of a text file; running out names what was expected."""

    def __init__(self, path, text):
        self.path = path
        self.lines = text.split("\n")
        self.i = 0

    def next(self, what, allow_empty=False):
        while self.i < len(self.lines):
            line = self.lines[self.i].strip()
            self.i += 1
            if line or allow_empty:
                return line
        _fail(self.path, f"ends early (truncated?): no {what} after line {len(self.lines)}")

    def remaining(self):
        return len(self.lines) - self.i

    @property
    def lineno(self):
        return self.i


def _cells(lo, hi):
    n = 1
    for a, b in zip(lo, hi):
        n *= b - a + 1
    return n


def physical_memory():
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 1 << 40


def _check_total(path, cells, values_per_cell, bytes_per_value=8):
    need = cells * values_per_cell * bytes_per_value
    have = physical_memory()
    if need > have:
        _fail(path, f"holds {cells} cells x {values_per_cell} arrays ({need / 2**30:.1f} GiB); the limit "
                    f"is this machine's memory ({have / 2**30:.1f} GiB)")


# --------------------------------------------------------------------------------------
# AMReX plotfiles: Header, Level_*/Cell_H and the Cell_D FABs they point at.
_BOX = re.compile(r"\(\(\s*([-+\d,\s]+)\)\s*\(\s*([-+\d,\s]+)\)\s*\(\s*([-+\d,\s]+)\)\s*\)")


def _parse_boxes(path, text, dim, what):
    boxes = []
    for m in _BOX.finditer(text):
        parts = [m.group(k).replace(" ", "").split(",") for k in (1, 2)]
        if any(len(p) != dim for p in parts):
            _fail(path, f"{what}: box '{_short(m.group(0))}' does not have {dim} coordinates")
        lo = [_int(path, x, f"{what} box coordinate") for x in parts[0]]
        hi = [_int(path, x, f"{what} box coordinate") for x in parts[1]]
        if any(b < a for a, b in zip(lo, hi)):
            _fail(path, f"{what}: box {m.group(0)} has a high corner below its low corner")
        if _cells(lo, hi) > MAX_CELLS_PER_PATCH:
            _fail(path, f"{what}: box {m.group(0)} has {_cells(lo, hi)} cells; the limit per box is "
                        f"{MAX_CELLS_PER_PATCH}")
        boxes.append((lo, hi))
    return boxes


def check_amrex(folder):
    """Checks an AMReX plotfile folder: its Header, and per level its Cell_H and the FABs in
    the Cell_D files; returns nothing, raises InputError."""
    header = os.path.join(folder, "Header")
    text = _read_text(header, "Header")
    L = _Lines(header, text)
    version = L.next("version line")
    if not version.isprintable():
        _fail(header, "the version line is not text")
    nvars = _int(header, L.next("number of variables"), "the number of variables", 1, MAX_COMPONENTS)
    names = [L.next(f"name of variable {k + 1}") for k in range(nvars)]
    if len(set(names)) != len(names):
        _fail(header, "two variables have the same name")
    dim = _int(header, L.next("dimension"), "the dimension", 1, 3)
    _float(header, L.next("time"), "the time")
    finest = _int(header, L.next("finest level"), "the finest level", 0, MAX_LEVELS - 1)
    nlev = finest + 1

    def floats(line, what, n, positive=False):
        parts = line.split()
        if len(parts) != n:
            _fail(header, f"{what} has {len(parts)} numbers, not {n} (line {L.lineno})")
        return [_float(header, p, what, positive) for p in parts]

    lo = floats(L.next("problem low corner"), "the problem's low corner", dim)
    hi = floats(L.next("problem high corner"), "the problem's high corner", dim)
    if any(b <= a for a, b in zip(lo, hi)):
        _fail(header, f"the problem's high corner {hi} is not above its low corner {lo}")
    ratio_line = L.next("refinement ratios", allow_empty=finest == 0)
    parts = ratio_line.split()
    if len(parts) != finest:
        _fail(header, f"the refinement ratio line has {len(parts)} numbers for {nlev} levels "
                      f"(needs {finest}; line {L.lineno})")
    ratios = [_int(header, p, f"refinement ratio {k}", 1, MAX_RATIO) for k, p in enumerate(parts)]
    domain_line = L.next("problem domains")
    domains = _parse_boxes(header, domain_line, dim, "the problem domain")
    if len(domains) != nlev:
        _fail(header, f"lists {len(domains)} problem domains for {nlev} levels (line {L.lineno})")
    for l in range(1, nlev):
        for a in range(dim):
            n0 = domains[l - 1][1][a] - domains[l - 1][0][a] + 1
            n1 = domains[l][1][a] - domains[l][0][a] + 1
            if n1 != n0 * ratios[l - 1]:
                _fail(header, f"level {l}'s domain has {n1} cells along axis {a}, not {n0} x ratio "
                              f"{ratios[l - 1]}")
    steps = L.next("level steps").split()
    if len(steps) != nlev:
        _fail(header, f"the level steps line has {len(steps)} numbers for {nlev} levels")
    for s in steps:
        _int(header, s, "a level step")
    dx = []
    for l in range(nlev):
        d = floats(L.next(f"cell size of level {l}"), f"level {l}'s cell size", dim, positive=True)
        for a in range(dim):
            n = domains[l][1][a] - domains[l][0][a] + 1
            expect = (hi[a] - lo[a]) / n
            if abs(d[a] - expect) > 1e-4 * expect:
                _fail(header, f"level {l}'s cell size {d[a]:g} along axis {a} does not match its domain "
                              f"({n} cells over {hi[a] - lo[a]:g})")
        dx.append(d)
    _int(header, L.next("coordinate system"), "the coordinate system")
    _int(header, L.next("boundary width"), "the boundary width")
    total_cells = 0
    total_patches = 0
    for l in range(nlev):
        head = L.next(f"level {l}'s grid count line").split()
        if len(head) != 3:
            _fail(header, f"level {l}'s line '{' '.join(head)}' is not 'LEVEL GRIDS TIME' (line {L.lineno})")
        if _int(header, head[0], f"level {l}'s level number") != l:
            _fail(header, f"level {l}'s section says level {head[0]}")
        ngrids = _int(header, head[1], f"level {l}'s number of grids", 1, MAX_PATCHES)
        _float(header, head[2], f"level {l}'s time")
        total_patches += ngrids
        if total_patches > MAX_PATCHES:
            _fail(header, f"lists {total_patches} grids; the limit is {MAX_PATCHES}")
        _int(header, L.next(f"level {l}'s step"), f"level {l}'s step")
        if L.remaining() < ngrids * dim:
            _fail(header, f"level {l} lists {ngrids} grids but the file ends first (truncated?)")
        gboxes = []
        for g in range(ngrids):
            plo, phi = [], []
            for a in range(dim):
                parts = L.next(f"level {l} grid {g} extent").split()
                if len(parts) != 2:
                    _fail(header, f"level {l} grid {g}: extent line {L.lineno} is not 'LO HI'")
                x0, x1 = (_float(header, p, f"level {l} grid {g} extent") for p in parts)
                if not x1 > x0:
                    _fail(header, f"level {l} grid {g}: extent {x0:g} .. {x1:g} is empty")
                plo.append(x0)
                phi.append(x1)
            gboxes.append((plo, phi))
        rel = L.next(f"level {l}'s path")
        if os.path.isabs(rel) or ".." in rel.split("/"):
            _fail(header, f"level {l}'s path '{_short(rel)}' leaves the plotfile folder")
        total_cells += _check_amrex_level(folder, header, l, rel, nvars, dim, lo, dx[l], domains[l], gboxes)
    _check_total(folder, total_cells, nvars)


def _check_amrex_level(folder, header, l, rel, nvars, dim, lo, dx, domain, gboxes):
    level_dir = os.path.join(folder, os.path.dirname(rel))
    if not os.path.isdir(level_dir):
        _fail(header, f"level {l}'s folder {level_dir} is missing")
    cell_h = os.path.join(folder, rel + "_H")
    text = _read_text(cell_h, "Cell_H file")
    L = _Lines(cell_h, text)
    _int(cell_h, L.next("version"), "the version")
    _int(cell_h, L.next("layout"), "the layout")
    ncomp = _int(cell_h, L.next("number of components"), "the number of components", 1, MAX_COMPONENTS)
    if ncomp != nvars:
        _fail(cell_h, f"holds {ncomp} components; the Header names {nvars} variables")
    nghost = _int(cell_h, L.next("number of ghost cells"), "the number of ghost cells", 0, MAX_GHOST)
    open_line = L.next("box array")
    m = re.match(r"\(\s*(\S+)\s+(\S+)\s*\Z", open_line)
    if not m:
        _fail(cell_h, f"box array line '{_short(open_line)}' is not '(COUNT 0'")
    nboxes = _int(cell_h, m.group(1), "the number of boxes", 1, MAX_PATCHES)
    if nboxes != len(gboxes):
        _fail(cell_h, f"lists {nboxes} boxes; the Header lists {len(gboxes)} grids on level {l}")
    if L.remaining() < nboxes:
        _fail(cell_h, f"lists {nboxes} boxes but ends first (truncated?)")
    boxes = []
    for b in range(nboxes):
        line = L.next(f"box {b}")
        got = _parse_boxes(cell_h, line, dim, f"box {b}")
        if len(got) != 1:
            _fail(cell_h, f"box {b}: line '{_short(line)}' is not one box (truncated?)")
        blo, bhi = got[0]
        if any(blo[a] < domain[0][a] or bhi[a] > domain[1][a] for a in range(dim)):
            _fail(cell_h, f"box {b} {blo}..{bhi} lies outside level {l}'s domain {domain[0]}..{domain[1]}")
        plo, phi = gboxes[b]
        for a in range(dim):
            i0 = (plo[a] - lo[a]) / dx[a]
            i1 = (phi[a] - lo[a]) / dx[a]
            if abs(i0 - blo[a]) > 1e-3 or abs(i1 - (bhi[a] + 1)) > 1e-3:
                _fail(cell_h, f"box {b} {blo}..{bhi} does not match the Header's grid {b} on level {l}")
        boxes.append((blo, bhi))
    if L.next("end of the box array") != ")":
        _fail(cell_h, f"the box array does not end after {nboxes} boxes (line {L.lineno})")
    nfabs = _int(cell_h, L.next("number of FABs"), "the number of FABs", 0, MAX_PATCHES)
    if nfabs != nboxes:
        _fail(cell_h, f"lists {nfabs} FABs for {nboxes} boxes")
    if L.remaining() < nfabs:
        _fail(cell_h, f"lists {nfabs} FABs but ends first (truncated?)")
    files = {}
    for b in range(nfabs):
        parts = L.next(f"FabOnDisk line {b}").split()
        if len(parts) != 3 or parts[0] != "FabOnDisk:":
            _fail(cell_h, f"FAB {b}: line {L.lineno} is not 'FabOnDisk: FILE OFFSET'")
        name = parts[1]
        if "/" in name or name in (".", ".."):
            _fail(cell_h, f"FAB {b}: data file '{_short(name)}' is not a file of the level folder")
        offset = _int(cell_h, parts[2], f"FAB {b}'s offset", 0)
        data = os.path.join(level_dir, name)
        if data not in files:
            try:
                files[data] = os.path.getsize(data)
            except OSError:
                _fail(data, f"FAB data file is missing (named by {cell_h})")
        _check_fab(data, files[data], offset, b, boxes[b], nghost, ncomp, dim)
    cells = sum(_cells(a, b) for a, b in boxes)
    return cells


_FAB = re.compile(rb"FAB\s*\(\(\s*(\d+)\s*,\s*\(([^)]*)\)\s*\)\s*,\s*\(\s*(\d+)\s*,\s*\(([^)]*)\)\s*\)\s*\)")


def _check_fab(data, size, offset, b, box, nghost, ncomp, dim):
    if offset >= size:
        _fail(data, f"FAB {b} starts at byte {offset}, past the end of the file ({size} bytes; truncated?)")
    with open(data, "rb") as f:
        f.seek(offset)
        head = f.read(4096)
    end = head.find(b"\n")
    if end < 0:
        _fail(data, f"FAB {b}'s header at byte {offset} has no end (truncated or not a FAB)")
    line = head[:end]
    m = _FAB.match(line)
    if not m:
        _fail(data, f"FAB {b}'s header at byte {offset} is not 'FAB ((...),(...))(BOX) NCOMP'")
    nbytes = int(m.group(1))
    if nbytes not in (4, 8):
        _fail(data, f"FAB {b}: {nbytes}-byte reals (only 4 and 8 are read)")
    order = m.group(4).split()
    if len(order) != nbytes:
        _fail(data, f"FAB {b}: byte order lists {len(order)} bytes for {nbytes}-byte reals")
    rest = line[m.end():].decode("ascii", "replace")
    got = _parse_boxes(data, rest, dim, f"FAB {b}")
    if len(got) != 1:
        _fail(data, f"FAB {b}'s header has no box")
    flo, fhi = got[0]
    want_lo = [x - nghost for x in box[0]]
    want_hi = [x + nghost for x in box[1]]
    if flo != want_lo or fhi != want_hi:
        _fail(data, f"FAB {b}'s box {tuple(flo)}..{tuple(fhi)} is not the Cell_H box "
                    f"{tuple(want_lo)}..{tuple(want_hi)}")
    tail = rest[rest.rfind(")") + 1:].split()
    if len(tail) != 1:
        _fail(data, f"FAB {b}'s header does not end in its number of components")
    n = _int(data, tail[0], f"FAB {b}'s number of components", 1, MAX_COMPONENTS)
    if n != ncomp:
        _fail(data, f"FAB {b} holds {n} components; Cell_H says {ncomp}")
    need = offset + end + 1 + _cells(flo, fhi) * n * nbytes
    if need > size:
        _fail(data, f"FAB {b} needs bytes up to {need}; the file has {size} (truncated?)")


# --------------------------------------------------------------------------------------
# Enzo: the parameter file, the .hierarchy and the HDF5 data files it names.
_POINTER = re.compile(r"Pointer:\s*Grid\[(\d+)\]->(NextGridThisLevel|NextGridNextLevel)\s*=\s*(\S+)\s*\Z")


def check_enzo(path):
    """Checks an Enzo .hierarchy, its parameter file and the HDF5 files its grids name."""
    directory = os.path.dirname(os.path.abspath(path))
    params = path[: -len(".hierarchy")]
    ptext = _read_text(params, "parameter file (the .hierarchy's name without the suffix)")
    rank = None
    for line in ptext.split("\n"):
        key, eq, value = line.partition("=")
        if eq and key.strip() == "TopGridRank":
            rank = _int(params, value.split()[0] if value.split() else "", "TopGridRank", 1, 3)
        elif eq and key.strip() in ("InitialTime", "InitialCycleNumber") and value.split():
            conv = _float if key.strip() == "InitialTime" else _int
            conv(params, value.split()[0], key.strip())
    if rank is None:
        _fail(params, "the parameter file has no TopGridRank")
    text = _read_text(path, "hierarchy file")
    grids = []
    pointers = {}
    current = None
    for no, raw in enumerate(text.split("\n"), 1):
        line = raw.strip()
        if not line:
            continue
        tokens = line.split()
        if tokens[0] == "Pointer:":
            m = _POINTER.match(line)
            if not m:
                _fail(path, f"line {no}: '{_short(line)}' is not 'Pointer: Grid[N]->NextGrid... = M'")
            src = int(m.group(1))
            dst = _int(path, m.group(3), f"line {no}: the pointer target")
            if not 1 <= src <= len(grids):
                _fail(path, f"line {no}: a pointer of grid {src}, which is not (yet) defined")
            key = (src, m.group(2))
            if key in pointers:
                _fail(path, f"line {no}: grid {src}'s {m.group(2)} is given twice")
            pointers[key] = dst
            current = None
            continue
        key, eq, value = line.partition("=")
        key = key.strip()
        if not eq:
            if "Grid" in tokens or "Time" in tokens:
                _fail(path, f"line {no}: '{_short(line)}' is not 'KEY = VALUE'")
            continue
        if key == "Grid":
            n = _int(path, value, f"line {no}: the grid number", 1, MAX_PATCHES)
            if n != len(grids) + 1:
                _fail(path, f"line {no}: grid {n} follows grid {len(grids)} (grids must be listed in order)")
            current = {"line": no}
            grids.append(current)
            continue
        if key == "Time":
            _float(path, value, f"line {no}: Time")
        if current is None:
            continue
        current[key] = (no, value.split())
    if not grids:
        _fail(path, "lists no grids (empty or truncated)")
    files = {}
    for g, grid in enumerate(grids, 1):
        def values(key, n, conv, what=None):
            if key not in grid:
                _fail(path, f"grid {g} has no {key} (truncated?)")
            no, vals = grid[key]
            if len(vals) < n:
                _fail(path, f"line {no}: grid {g}'s {key} has {len(vals)} values, not {n}")
            return [conv(path, v, f"line {no}: grid {g}'s {key}") for v in vals[:n]]

        start = values("GridStartIndex", rank, _int)
        end = values("GridEndIndex", rank, _int)
        if any(e < s for s, e in zip(start, end)):
            _fail(path, f"grid {g}: GridEndIndex {end} lies below GridStartIndex {start}")
        cells = 1
        for s, e in zip(start, end):
            cells *= e - s + 1
        if cells > MAX_CELLS_PER_PATCH:
            _fail(path, f"grid {g} has {cells} cells; the limit per grid is {MAX_CELLS_PER_PATCH}")
        grid["cells"] = cells
        left = values("GridLeftEdge", rank, _float)
        right = values("GridRightEdge", rank, _float)
        if any(r <= l for l, r in zip(left, right)):
            _fail(path, f"grid {g}: GridRightEdge {right} is not above GridLeftEdge {left}")
        (nparticles,) = values("NumberOfParticles", 1, _int)
        if nparticles < 0:
            _fail(path, f"grid {g}: NumberOfParticles is {nparticles}")
        for key in ("BaryonFileName",) + (("ParticleFileName",) if nparticles > 0 else ()):
            if key not in grid or not grid[key][1]:
                _fail(path, f"grid {g} has no {key} (truncated?)")
            name = grid[key][1][0].rsplit("/", 1)[-1]
            files.setdefault(os.path.join(directory, name), []).append(g)
        for which in ("NextGridThisLevel", "NextGridNextLevel"):
            if (g, which) not in pointers:
                _fail(path, f"grid {g} has no {which} pointer (truncated?)")
            dst = pointers[(g, which)]
            if dst > len(grids):
                _fail(path, f"grid {g}'s {which} points at grid {dst}, which the file does not list "
                            "(truncated?)")
            if dst < 0 or dst == g:
                _fail(path, f"grid {g}'s {which} points at grid {dst}, which cannot be")
    _check_enzo_levels(path, grids, pointers)
    for data, ids in files.items():
        _check_hdf5(data, sorted(set(ids)), path)
    _check_total(path, sum(g["cells"] for g in grids), 8)


def _check_enzo_levels(path, grids, pointers):
    """The pointers form a tree of at most MAX_LEVELS levels that reaches every grid once."""
    seen = set()
    stack = [(1, 0)]
    while stack:
        g, level = stack.pop()
        while g:
            if g in seen:
                _fail(path, f"grid {g} is reached twice through the pointers (a loop)")
            if level >= MAX_LEVELS:
                _fail(path, f"has more than {MAX_LEVELS} levels; the limit is {MAX_LEVELS}")
            seen.add(g)
            child = pointers[(g, "NextGridNextLevel")]
            if child:
                stack.append((child, level + 1))
            g = pointers[(g, "NextGridThisLevel")]
    if len(seen) != len(grids):
        missing = min(set(range(1, len(grids) + 1)) - seen)
        _fail(path, f"grid {missing} is not reached through the pointers")


_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def _check_hdf5(data, grid_ids, hierarchy):
    """An HDF5 file, not truncated (its superblock's end-of-file address lies within it),
    that names the groups Grid%08d of `grid_ids`."""
    try:
        size = os.path.getsize(data)
    except OSError:
        _fail(data, f"the data file of grids {_ids(grid_ids)} is missing (named by {hierarchy})")
    if size == 0:
        _fail(data, f"the data file of grids {_ids(grid_ids)} is empty")
    try:
        with open(data, "rb") as f:
            mm = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    except (OSError, ValueError) as e:
        _fail(data, f"cannot read the data file ({e})")
    with mm:
        base = None
        for at in (0, 512, 1024, 2048, 4096):
            if mm[at:at + 8] == _HDF5_SIGNATURE:
                base = at
                break
        if base is None:
            _fail(data, "is not an HDF5 file (no HDF5 signature; garbled or truncated?)")
        sb = mm[base:base + 128]
        version = sb[8] if len(sb) > 8 else -1
        if version in (0, 1):
            if len(sb) < 24:
                _fail(data, "the HDF5 superblock is cut short (truncated)")
            so, sl = sb[13], sb[14]
            at = 24 + (4 if version == 1 else 0)
        elif version in (2, 3):
            if len(sb) < 12:
                _fail(data, "the HDF5 superblock is cut short (truncated)")
            so, sl = sb[9], sb[10]
            at = 12
        else:
            _fail(data, f"HDF5 superblock version {version} is unknown (garbled?)")
        if so not in (2, 4, 8, 16) or sl not in (2, 4, 8, 16):
            _fail(data, f"the HDF5 superblock gives {so}-byte offsets and {sl}-byte lengths (garbled?)")
        # base address, [free-space / extension address], end-of-file address
        fields = sb[at:at + 3 * so]
        if len(fields) < 3 * so:
            _fail(data, "the HDF5 superblock is cut short (truncated)")
        base_addr = int.from_bytes(fields[0:so], "little")
        eof = int.from_bytes(fields[2 * so:3 * so], "little")
        if eof + base_addr > size:
            _fail(data, f"is truncated: HDF5 says it has {eof + base_addr} bytes, it has {size}")
        for g in grid_ids:
            if mm.find(b"Grid%08d" % g) < 0:
                _fail(data, f"holds no group Grid{g:08d} for grid {g} of {hierarchy} (garbled or wrong file?)")


def _ids(ids):
    return ", ".join(map(str, ids[:5])) + (" ..." if len(ids) > 5 else "")


# --------------------------------------------------------------------------------------
# VTK .vthb (vtkOverlappingAMR / vtkHierarchicalBoxDataSet XML) and its image files.
_VTI_HEAD = re.compile(rb"<(ImageData|UniformGrid)\b([^>]*)>")


def _attr(path, elem, name, n, conv, what, positive=False):
    text = elem.get(name)
    if text is None:
        _fail(path, f"{what} has no {name} attribute")
    parts = text.split()
    if len(parts) != n:
        _fail(path, f"{what}'s {name}=\"{_short(text)}\" has {len(parts)} numbers, not {n}")
    if conv is _float:
        return [_float(path, p, f"{what}'s {name}", positive) for p in parts]
    return [_int(path, p, f"{what}'s {name}") for p in parts]


def check_vthb(path):
    """Checks a .vthb: the XML, each level's spacing, each block's amr_box against the
    image file it names (extent, spacing, complete)."""
    text = _read_text(path, ".vthb file")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        _fail(path, f"is not well-formed XML ({e})")
    if root.tag != "VTKFile":
        _fail(path, f"the root element is <{_short(root.tag)}>, not <VTKFile>")
    kind = root.get("type")
    if kind not in ("vtkOverlappingAMR", "vtkHierarchicalBoxDataSet"):
        _fail(path, f"VTKFile type '{kind}' is not vtkOverlappingAMR or vtkHierarchicalBoxDataSet")
    body = root.find(kind)
    if body is None:
        _fail(path, f"has no <{kind}> element")
    _attr(path, body, "origin", 3, _float, f"<{kind}>")
    blocks = body.findall("Block")
    if not blocks:
        _fail(path, "has no <Block> (no level)")
    if len(blocks) > MAX_LEVELS:
        _fail(path, f"has {len(blocks)} levels; the limit is {MAX_LEVELS}")
    directory = os.path.dirname(os.path.abspath(path))
    levels = set()
    patches = 0
    cells = 0
    for block in blocks:
        (level,) = _attr(path, block, "level", 1, _int, "a <Block>")
        if not 0 <= level < len(blocks) or level in levels:
            _fail(path, f"<Block level=\"{level}\">: levels must be 0 .. {len(blocks) - 1}, each once")
        levels.add(level)
        spacing = _attr(path, block, "spacing", 3, _float, f"level {level}", positive=True)
        sets = block.findall("DataSet")
        patches += len(sets)
        if patches > MAX_PATCHES:
            _fail(path, f"has more than {MAX_PATCHES} blocks; the limit is {MAX_PATCHES}")
        indices = set()
        for ds in sets:
            (index,) = _attr(path, ds, "index", 1, _int, f"a DataSet of level {level}")
            if index < 0 or index in indices:
                _fail(path, f"level {level}: DataSet index {index} is negative or repeated")
            indices.add(index)
            what = f"level {level} DataSet {index}"
            box = _attr(path, ds, "amr_box", 6, _int, what)
            lo, hi = box[0::2], box[1::2]
            if any(b < a for a, b in zip(lo, hi)):
                _fail(path, f"{what}: amr_box {box} has a high corner below its low corner")
            n = _cells(lo, hi)
            if n > MAX_CELLS_PER_PATCH:
                _fail(path, f"{what}: amr_box {box} has {n} cells; the limit per block is {MAX_CELLS_PER_PATCH}")
            cells += n
            name = ds.get("file")
            if name:
                _check_vti(path, os.path.join(directory, name), what, box, spacing)
    _check_total(path, cells, 4)


def _check_vti(vthb, vti, what, box, spacing):
    try:
        size = os.path.getsize(vti)
    except OSError:
        _fail(vthb, f"{what}: its file {vti} is missing")
    if not os.path.isfile(vti) or size == 0:
        _fail(vti, f"the image file of {what} of {vthb} is empty or not a file")
    with open(vti, "rb") as f:
        head = f.read(65536)
        f.seek(max(0, size - 512))
        tail = f.read()
    if b"<VTKFile" not in head:
        _fail(vti, f"is not a VTK XML file (the image of {what} of {vthb})")
    if b"</VTKFile>" not in tail:
        _fail(vti, f"is truncated (no </VTKFile> at its end; the image of {what} of {vthb})")
    m = _VTI_HEAD.search(head)
    if not m:
        _fail(vti, f"holds no <ImageData> (the image of {what} of {vthb})")
    attrs = dict(re.findall(rb'(\w+)="([^"]*)"', m.group(2)))
    ext = attrs.get(b"WholeExtent")
    if ext is None:
        _fail(vti, "the <ImageData> has no WholeExtent")
    parts = ext.decode("ascii", "replace").split()
    if len(parts) != 6:
        _fail(vti, f"WholeExtent '{_short(ext.decode('ascii', 'replace'))}' does not have 6 numbers")
    e = [_int(vti, p, "WholeExtent") for p in parts]
    for a in range(3):
        ncell = max(e[2 * a + 1] - e[2 * a], 1)
        nbox = box[2 * a + 1] - box[2 * a] + 1
        if e[2 * a + 1] < e[2 * a] or ncell != nbox:
            _fail(vthb, f"{what}: amr_box {' '.join(map(str, box))} does not match the extent "
                        f"{' '.join(parts)} of {vti}")
    sp = attrs.get(b"Spacing")
    if sp is not None:
        got = [_float(vti, p, "Spacing") for p in sp.decode("ascii", "replace").split()]
        if len(got) != 3 or any(abs(g - s) > 1e-3 * s for g, s in zip(got, spacing)):
            _fail(vthb, f"{what}: the level's spacing {spacing} does not match {vti}'s {got}")


# --------------------------------------------------------------------------------------
def check_input(path):
    """Checks the AMR file or folder `path` for the reader its form selects (an AMReX
    plotfile folder, an Enzo .hierarchy, a .vthb / .vth)."""
    if os.path.isdir(path):
        if os.path.isfile(os.path.join(path, "Header")):
            check_amrex(path)
    elif path.endswith(".hierarchy"):
        check_enzo(path)
    elif path.endswith((".vthb", ".vth")):
        check_vthb(path)


def check_output(path, option="-o"):
    """An output file the command can create: not a folder, in a folder that exists and is
    writable."""
    if path is None:
        return
    if not path or path.endswith(os.sep):
        raise InputError(f"{option} '{path}': not a file name")
    if os.path.isdir(path):
        raise InputError(f"{path}: is a folder; {option} needs a file name")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise InputError(f"{path}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise InputError(f"{path}: the folder {folder} is not writable")
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise InputError(f"{path}: the file is not writable")


def check_args(args):
    """The command's numeric arguments: finite numbers, ints a VTK setter takes, picture
    sizes and steps per ray within the limits, output paths that can be written."""
    size = getattr(args, "size", None)
    if size is not None:
        w, h = size
        if w < 1 or h < 1:
            raise InputError(f"--size {w} {h}: no pixels; width and height must be 1 .. {MAX_IMAGE_SIDE}")
        if w > MAX_IMAGE_SIDE or h > MAX_IMAGE_SIDE or w * h > MAX_PIXELS:
            raise InputError(f"--size {w} {h}: too large; the limit is {MAX_IMAGE_SIDE} pixels per side "
                             f"and {MAX_PIXELS} pixels in all")
    for name, value in sorted(vars(args).items()):
        option = "--" + name.replace("_", "-")
        items = value if isinstance(value, list) else [value]
        for v in items:
            if isinstance(v, bool):
                continue
            if isinstance(v, int) and not -INT_LIMIT - 1 <= v <= INT_LIMIT:
                raise InputError(f"{option} {v}: out of range (the limit is {INT_LIMIT})")
            if isinstance(v, float) and not math.isfinite(v):
                raise InputError(f"{option} {v}: not a finite number")
    for opt in ("output", "png"):
        if opt == "output" and getattr(args, "command", None) == "animate":
            continue  # a folder of frames
        check_output(getattr(args, opt, None), "-o" if opt == "output" else "--png")


def check_steps(sample_distance, diagonal):
    """Steps per ray at a fixed level-0 step `sample_distance` (<= 0: automatic) over the
    domain diagonal."""
    if sample_distance > 0 and diagonal / sample_distance > MAX_STEPS_PER_RAY:
        raise InputError(f"--sample-distance {sample_distance:g}: {diagonal / sample_distance:.3g} steps "
                         f"per ray along the domain diagonal; the limit is {MAX_STEPS_PER_RAY}")
