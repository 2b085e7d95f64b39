"""The `samrvis` command on the shared datasets (tests/conftest.py) and on bad input (run by
ctest)."""

import os
import subprocess
import xml.etree.ElementTree as ET

import pytest
from conftest import DATA_DIR

SAMRVIS = os.environ.get("SAMRVIS_CLI", "samrvis")
EMBEDDED = os.path.join(os.path.dirname(__file__), "..", "data", "enzo_moving7", "moving7_0010.hierarchy")


def run(*args):
    return subprocess.run([SAMRVIS, "-q", *args], capture_output=True, text=True, timeout=300)


def test_info_reports_every_level(dataset):
    path = dataset.require()
    r = run("info", path)
    assert r.returncode == 0, r.stderr
    levels = int(r.stdout.split("levels:")[1].split()[0])
    assert levels == dataset.levels, r.stdout
    assert "leaf blocks per patch" in r.stdout


def test_blocks_writes_vtp_with_arrays(dataset, tmp_path):
    out = tmp_path / "blocks.vtp"
    r = run("blocks", dataset.require(), "-o", str(out))
    assert r.returncode == 0, r.stderr
    root = ET.parse(out).getroot()
    piece = root.find("PolyData/Piece")
    assert int(piece.get("NumberOfPolys")) > 0
    names = {a.get("Name") for a in piece.findall("CellData/DataArray")}
    assert {"level", "refined", "patch_id", "block_id"} <= names


def test_embedded_dataset_and_picture(tmp_path):
    out, png = tmp_path / "b.vtp", tmp_path / "b.png"
    r = run("blocks", EMBEDDED, "-o", str(out), "--png", str(png))
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 1000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_unreadable_inputs_give_clear_messages(tmp_path):
    r = run("info", str(tmp_path / "missing.hierarchy"))
    assert r.returncode == 2 and "no such file" in r.stderr
    bad = tmp_path / "x.txt"
    bad.write_text("hello")
    r = run("info", str(bad))
    assert r.returncode == 2 and "unknown format" in r.stderr
    r = run("info", str(tmp_path))
    assert r.returncode == 2 and "not an AMReX plotfile" in r.stderr
    garbage = tmp_path / "g.vthb"
    garbage.write_text("<VTKFile> not really")
    r = run("info", str(garbage))
    assert r.returncode == 2 and "samrvis: error" in r.stderr
    assert "Traceback" not in r.stderr


def test_slice_writes_vtp(dataset, tmp_path):
    out = tmp_path / "slice.vtp"
    r = run("slice", dataset.require(), "--normal", "1", "0", "0", "-o", str(out))
    assert r.returncode == 0, r.stderr
    piece = ET.parse(out).getroot().find("PolyData/Piece")
    assert int(piece.get("NumberOfPolys")) > 0
    names = {a.get("Name") for a in piece.findall("CellData/DataArray")}
    assert {"level", "patch_id"} <= names
    assert len(names) == 3, names  # plus the first array of the data set


def test_slice_array_origin_and_picture(tmp_path):
    out, png = tmp_path / "s.vtp", tmp_path / "s.png"
    r = run("slice", EMBEDDED, "--origin", "0.5", "0.5", "0.5", "--normal", "0.2", "0.3", "1",
            "--array", "Density", "--max-level", "1", "-o", str(out), "--png", str(png))
    assert r.returncode == 0, r.stderr
    assert "polygons" in r.stdout
    piece = ET.parse(out).getroot().find("PolyData/Piece")
    names = {a.get("Name") for a in piece.findall("CellData/DataArray")}
    assert "Density" in names
    assert png.stat().st_size > 1000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_slice_errors(tmp_path):
    out = tmp_path / "s.vtp"
    r = run("slice", EMBEDDED, "--normal", "0", "0", "0", "-o", str(out))
    assert r.returncode == 2
    assert "normal" in r.stderr.lower()
    r = run("slice", EMBEDDED, "--array", "no_such_array", "-o", str(out))
    assert r.returncode == 2
    assert "no_such_array" in r.stderr


def test_height_writes_vtp(dataset, tmp_path):
    out = tmp_path / "h.vtp"
    r = run("height", dataset.require(), "--axis", "2", "--scale", "0.1", "-o", str(out))
    assert r.returncode == 0, r.stderr
    piece = ET.parse(out).getroot().find("PolyData/Piece")
    assert int(piece.get("NumberOfPolys")) > 0
    assert len(piece.findall("PointData/DataArray")) == 1


def test_height_array_position_and_picture(tmp_path):
    out, png = tmp_path / "h.vtp", tmp_path / "h.png"
    r = run("height", EMBEDDED, "--axis", "1", "--position", "0.4", "--scale", "0.5",
            "--array", "Density", "-o", str(out), "--png", str(png))
    assert r.returncode == 0, r.stderr
    assert "triangles" in r.stdout
    piece = ET.parse(out).getroot().find("PolyData/Piece")
    assert {a.get("Name") for a in piece.findall("PointData/DataArray")} == {"Density"}
    assert png.stat().st_size > 1000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    r = run("height", EMBEDDED, "--array", "no_such_array", "-o", str(out))
    assert r.returncode == 2 and "no_such_array" in r.stderr


def test_contour_writes_vtp_and_picture(dataset, tmp_path):
    out, png = tmp_path / "c.vtp", tmp_path / "c.png"
    array = dataset.arrays[0]
    iso = {"enzo": "1e-24", "amrex": "1.5", "chombo": "-0.01", "synthetic": "-1.7"}[dataset.name]
    r = run("contour", dataset.require(), "--array", array, "--iso", iso, "-o", str(out), "--png", str(png))
    assert r.returncode == 0, r.stderr
    piece = ET.parse(out).getroot().find("PolyData/Piece")
    assert int(piece.get("NumberOfPolys")) > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_contour_smooth_reduction_switch(tmp_path):
    polys = []
    for extra in ([], ["--no-reduction"]):
        out = tmp_path / f"c{len(polys)}.vtp"
        r = run("contour", EMBEDDED, "--array", "Density", "--iso", "1e-25", "--smooth", *extra, "-o", str(out))
        assert r.returncode == 0, r.stderr
        polys.append(int(ET.parse(out).getroot().find("PolyData/Piece").get("NumberOfPolys")))
    assert polys[1] > polys[0] > 0


def test_contour_errors(tmp_path):
    r = run("contour", EMBEDDED, "--array", "nope", "--iso", "1", "-o", str(tmp_path / "c.vtp"))
    assert r.returncode == 2 and "nope" in r.stderr and "Traceback" not in r.stderr


def test_render_writes_a_picture(dataset, tmp_path):
    png = tmp_path / "r.png"
    r = run("render", dataset.require(), "--size", "64", "48", "-o", str(png))
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "64x48" in r.stdout


def test_render_smooth_differs_from_nearest(tmp_path):
    pictures = []
    for extra in ([], ["--smooth"]):
        png = tmp_path / f"r{len(pictures)}.png"
        r = run("render", EMBEDDED, "--array", "Temperature", "--size", "48", "48", *extra, "-o", str(png))
        assert r.returncode == 0, r.stderr
        pictures.append(png.read_bytes())
    assert pictures[0] != pictures[1]


def test_render_no_skip_gives_the_same_picture_from_more_samples(tmp_path):
    # AMReX phi lies in [1, 2]; the colour range from 1.6 leaves the values below it
    # transparent (the default transfer function's low end): empty-space skipping leaves
    # their samples out, --no-skip evaluates them, and the pictures are the same.
    path = os.path.join(DATA_DIR, "amrex_advection_amrcore_3d", "plt00000")
    if not os.path.isdir(path):
        pytest.skip(f"{path} missing")
    pictures, samples = [], []
    for extra in ([], ["--no-skip"]):
        png = tmp_path / f"s{len(pictures)}.png"
        r = run("render", path, "--range", "1.6", "2.0", "--size", "64", "64", *extra, "-o", str(png))
        assert r.returncode == 0, r.stderr
        pictures.append(png.read_bytes())
        samples.append(int(r.stdout.split(", ")[-1].split()[0]))
    assert pictures[0] == pictures[1]
    assert 0 < samples[0] < samples[1] / 2, samples
    r = run("render", path, "--no-skip", "--gpu", "--size", "32", "32", "-o", str(tmp_path / "g.png"))
    assert r.returncode == 0, r.stderr


def test_render_on_the_gpu(tmp_path):
    png = tmp_path / "g.png"
    r = run("render", EMBEDDED, "--array", "Temperature", "--size", "48", "48", "--gpu", "-o", str(png))
    assert r.returncode == 0, r.stderr
    assert "on the GPU" in r.stdout and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_render_errors(tmp_path):
    png = tmp_path / "r.png"
    r = run("render", EMBEDDED, "--array", "nope", "-o", str(png))
    assert r.returncode == 2 and "nope" in r.stderr and "Traceback" not in r.stderr
    r = run("render", EMBEDDED, "--tf", "1:bad", "-o", str(png))
    assert r.returncode == 2 and "VALUE:R,G,B,A" in r.stderr
    r = run("render", EMBEDDED, "--size", "0", "10", "-o", str(png))
    assert r.returncode == 2 and "no pixels" in r.stderr


def write_amr(path, arrays, vector=None):
    """A two-level .vthb (level 0: 8³ cells on [0, 8], level 1: a 6³-cell patch) with
    `arrays`: (name, "cell" or "point", value of sample i of `level`), in that order, and a
    3-component cell array named `vector` if given."""
    from vtkmodules.vtkCommonCore import vtkDoubleArray
    from vtkmodules.vtkCommonDataModel import vtkAMRBox, vtkOverlappingAMR, vtkUniformGrid
    from vtkmodules.vtkIOXML import vtkXMLUniformGridAMRWriter

    boxes = [[((0, 0, 0), (7, 7, 7))], [((4, 4, 4), (9, 9, 9))]]
    amr = vtkOverlappingAMR()
    amr.Initialize(2, [1, 1])
    amr.SetOrigin([0.0, 0.0, 0.0])
    amr.SetGridDescription(8)  # VTK_XYZ_GRID
    for level, ((lo, hi),) in enumerate(boxes):
        h = 1.0 / 2**level
        amr.SetSpacing(level, [h, h, h])
        amr.SetRefinementRatio(level, 2)
        amr.SetAMRBox(level, 0, vtkAMRBox(lo, hi))
        grid = vtkUniformGrid()
        grid.SetOrigin([h * x for x in lo])
        grid.SetSpacing(h, h, h)
        grid.SetDimensions([b - a + 2 for a, b in zip(lo, hi)])
        for name, where, value in arrays:
            n, attrs = ((grid.GetNumberOfCells(), grid.GetCellData()) if where == "cell"
                        else (grid.GetNumberOfPoints(), grid.GetPointData()))
            a = vtkDoubleArray()
            a.SetName(name)
            a.SetNumberOfValues(n)
            for i in range(n):
                a.SetValue(i, value(i, level))
            attrs.AddArray(a)
        if vector:
            v = vtkDoubleArray()
            v.SetName(vector)
            v.SetNumberOfComponents(3)
            v.SetNumberOfTuples(grid.GetNumberOfCells())
            v.Fill(1.0)
            grid.GetCellData().AddArray(v)
        amr.SetDataSet(level, 0, grid)
    w = vtkXMLUniformGridAMRWriter()
    w.SetInputData(amr)
    w.SetFileName(str(path))
    assert w.Write() == 1


def write_amr_with_a_nan_array(path):
    """A two-level .vthb whose cell array 'density' holds one NaN and whose point array
    'temperature' is fine."""
    write_amr(path, [
        ("density", "cell", lambda i, level: float("nan") if (level, i) == (1, 5) else float(i % 17)),
        ("temperature", "point", lambda i, level: float(i % 17)),
    ])


def png_pixels(path):
    """(width, height, pixel(x, y) -> RGB tuple) of a PNG (y = 0 at the bottom)."""
    from vtkmodules.vtkIOImage import vtkPNGReader

    r = vtkPNGReader()
    r.SetFileName(str(path))
    r.Update()
    img = r.GetOutput()
    w, h = img.GetDimensions()[:2]
    scalars = img.GetPointData().GetScalars()
    return w, h, lambda x, y: tuple(int(c) for c in scalars.GetTuple(y * w + x)[:3])


def legend_colours(path, left=0.8):
    """How many distinct colours the right-hand strip (x >= left · width) of a picture holds,
    counted column by column: the most in one column."""
    w, h, pixel = png_pixels(path)
    return max(len({pixel(x, y) for y in range(h)}) for x in range(int(left * w), w))


def test_a_bad_array_is_skipped_with_a_warning(tmp_path):
    path = tmp_path / "nan.vthb"
    write_amr_with_a_nan_array(path)
    out = tmp_path / "c.vtp"
    r = run("info", str(path))
    assert r.returncode == 0, r.stderr
    assert "samrvis: warning:" in r.stderr and "'density' skipped" in r.stderr, r.stderr
    assert "level 1, patch 0: sample 5 is not finite" in r.stderr, r.stderr
    assert "array density rejected" in r.stdout, r.stdout
    # A contour reads only the array it uses: nothing to say about the bad one.
    r = run("contour", str(path), "--array", "temperature", "--iso", "8.5", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "density" not in r.stderr, r.stderr
    assert int(ET.parse(out).getroot().find("PolyData/Piece").get("NumberOfPolys")) > 0
    r = run("contour", str(path), "--array", "density", "--iso", "8.5", "-o", str(out))
    assert r.returncode == 2
    assert "'density' cannot be used" in r.stderr and "not finite" in r.stderr, r.stderr
    # One line of the command's own per message, not VTK's pipeline dump.
    assert "returned failure for request" not in r.stderr and "Traceback" not in r.stderr


def test_render_cameras(tmp_path):
    """Perspective and orthographic projection, the default view and an explicit camera: each
    a different picture; a camera that looks at itself is an error."""
    pictures = {}
    for name, extra in {
        "default": [],
        "parallel": ["--parallel"],
        "from +z": ["--camera", "0.5", "0.5", "3", "0.5", "0.5", "0.5"],
        "from +z, x up, parallel": ["--camera", "0.5", "0.5", "3", "0.5", "0.5", "0.5", "1", "0", "0", "--parallel"],
    }.items():
        png = tmp_path / f"r{len(pictures)}.png"
        r = run("render", EMBEDDED, "--array", "Temperature", "--size", "48", "40", *extra, "-o", str(png))
        assert r.returncode == 0, (name, r.stderr)
        pictures[name] = png.read_bytes()
    assert len(set(pictures.values())) == len(pictures)
    png = tmp_path / "bad.png"
    r = run("render", EMBEDDED, "--camera", "1", "2", "-o", str(png))
    assert r.returncode == 2 and "--camera takes 6 numbers" in r.stderr
    r = run("render", EMBEDDED, "--camera", "0.5", "0.5", "0.5", "0.5", "0.5", "0.5", "-o", str(png))
    assert r.returncode == 2 and "coincide" in r.stderr and "Traceback" not in r.stderr


def amrex_step(k):
    path = os.path.join(DATA_DIR, "amrex_advection_amrcore_3d", f"plt000{k}0")
    if not os.path.isdir(path):
        pytest.skip(f"{path} is missing")
    return path


def test_interpolate_writes_the_hierarchy_between_key_frames(tmp_path):
    out = tmp_path / "mid.vthb"
    r = run("interpolate", amrex_step(1), amrex_step(2), "--time", "0.3", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert out.is_file() and "3 levels" in r.stdout
    info = run("info", str(out))
    assert info.returncode == 0 and "array phi (cell)" in info.stdout, info.stdout + info.stderr
    four = run("interpolate", *(amrex_step(k) for k in range(4)), "--time", "0.35",
               "--method", "hermite", "-o", str(tmp_path / "h.vthb"))
    assert four.returncode == 0, four.stderr
    times = run("interpolate", amrex_step(1), amrex_step(2), "--times", "0", "1", "--time", "0.5",
                "--array", "phi", "-o", str(tmp_path / "t.vthb"))
    assert times.returncode == 0, times.stderr


def test_interpolate_errors(tmp_path):
    out = str(tmp_path / "x.vthb")
    cases = [
        (("--time", "5"), "outside"),
        (("--time", "0.3", "--method", "hermite"), "4 key frames"),
        (("--time", "0.3", "--method", "flux"), "--density"),
        (("--time", "0.3", "--times", "1"), "--times gives 1"),
        (("--time", "0.3", "--array", "nothere"), "no array named"),
    ]
    for extra, message in cases:
        r = run("interpolate", amrex_step(1), amrex_step(2), *extra, "-o", out)
        assert r.returncode != 0 and message in r.stderr, (extra, r.stderr)


def test_render_default_colour_range_is_the_rendered_arrays(tmp_path):
    """Without --array the mapper renders the first scalar cell array *by name* ('alpha'); the
    colour range must be that array's too, not the first array by index ('zeta', whose values
    lie far above alpha's)."""
    path = tmp_path / "two.vthb"
    write_amr(path, [
        ("zeta", "cell", lambda i, level: 5000.0 + 1000.0 * (i % 17)),
        ("alpha", "cell", lambda i, level: float(i % 17)),
    ])
    pictures = []
    for extra in ([], ["--array", "alpha"]):
        png = tmp_path / f"r{len(pictures)}.png"
        r = run("render", str(path), "--size", "64", "64", *extra, "-o", str(png))
        assert r.returncode == 0, r.stderr
        pictures.append(png.read_bytes())
    assert pictures[0] == pictures[1]
    png = tmp_path / "z.png"
    r = run("render", str(path), "--size", "64", "64", "--array", "zeta", "-o", str(png))
    assert r.returncode == 0, r.stderr
    assert png.read_bytes() != pictures[0]


@pytest.mark.parametrize("command", ["slice", "height", "contour", "render"])
def test_pictures_have_a_colour_legend(command, tmp_path):
    """A vertical colour bar at the right edge: many colours in one column there, which
    --no-scalar-bar leaves out."""
    counts = []
    for extra in ([], ["--no-scalar-bar"]):
        png = tmp_path / f"p{len(counts)}.png"
        if command == "render":
            args = ["render", EMBEDDED, "--array", "Temperature", "--size", "240", "200", *extra, "-o", str(png)]
        else:
            args = [command, EMBEDDED, "--array", "Density", "-o", str(tmp_path / "p.vtp"), "--png", str(png), *extra]
            if command == "contour":
                args += ["--iso", "1e-24"]
        r = run(*args)
        assert r.returncode == 0, r.stderr
        counts.append(legend_colours(png, left=0.85))
    # Contours are coloured by level: one colour per level.
    assert counts[0] >= (6 if command == "contour" else 20) and counts[1] < counts[0], counts


def test_log_colour_scale(tmp_path):
    """--log and --linear give different pictures of a field spanning 4 decades; without
    either the scale is chosen automatically (log here); --log on values that are not all
    positive is an error."""
    pictures = {}
    for name, extra in {"auto": [], "log": ["--log"], "linear": ["--linear"]}.items():
        png = tmp_path / f"{name}.png"
        r = run("slice", EMBEDDED, "--array", "Temperature", "--origin", "0.75", "0.75", "0.75",  # 1 .. 9e3 K
                "-o", str(tmp_path / "s.vtp"), "--png", str(png), *extra)
        assert r.returncode == 0, r.stderr
        pictures[name] = png.read_bytes()
    assert pictures["log"] != pictures["linear"]
    assert pictures["auto"] == pictures["log"]
    for name, extra in {"log": ["--log"], "linear": ["--linear"]}.items():
        png = tmp_path / f"r-{name}.png"
        r = run("render", EMBEDDED, "--array", "Density", "--size", "64", "64", *extra, "-o", str(png))
        assert r.returncode == 0, r.stderr
        pictures["render " + name] = png.read_bytes()
    assert pictures["render log"] != pictures["render linear"]
    path = tmp_path / "signed.vthb"
    write_amr(path, [("phi", "cell", lambda i, level: float(i % 17) - 8.0)])
    r = run("slice", str(path), "--log", "-o", str(tmp_path / "s.vtp"), "--png", str(tmp_path / "s.png"))
    assert r.returncode == 2 and "--log needs positive values" in r.stderr, r.stderr


def test_animate_writes_one_picture_per_frame(tmp_path):
    out = tmp_path / "frames"
    r = run("animate", amrex_step(1), amrex_step(2), amrex_step(3), "--frames-between", "2",
            "--method", "hermite", "--size", "48", "40", "-o", str(out))
    assert r.returncode == 0, r.stderr
    frames = sorted(out.glob("frame_*.png"))
    assert len(frames) == 7 and "wrote 7 frames" in r.stdout
    pictures = [f.read_bytes() for f in frames]
    # The interpolated frames are pictures of their own, not copies of the key frames.
    assert pictures[1] != pictures[0] and pictures[1] != pictures[3] and pictures[2] != pictures[1]
    surfaces = tmp_path / "surfaces"
    r = run("animate", amrex_step(1), amrex_step(2), "--frames-between", "1", "--iso", "1.3",
            "--size", "48", "40", "-o", str(surfaces))
    assert r.returncode == 0, r.stderr
    assert len(list(surfaces.glob("frame_*.png"))) == 3


def test_animate_errors(tmp_path):
    a_file = tmp_path / "a.png"
    a_file.write_bytes(b"")
    cases = [
        ((amrex_step(1),), str(tmp_path / "f"), "at least 2 key frames"),
        ((amrex_step(1), amrex_step(2), "--frames-between", "-1"), str(tmp_path / "f"), "--frames-between"),
        ((amrex_step(1), amrex_step(2), "--method", "hermite"), str(tmp_path / "f"), "hermite needs"),
        ((amrex_step(1), amrex_step(2)), str(a_file), "not a folder"),
        ((amrex_step(2), amrex_step(1)), str(tmp_path / "f"), "times must increase"),
    ]
    for extra, out, message in cases:
        r = run("animate", *extra, "--size", "16", "16", "-o", out)
        assert r.returncode != 0 and message in r.stderr, (extra, r.stderr)


def write_volume(path, n=49, components=1, dims_z=None, kind="blob"):
    """A .vti of n³ point samples over the unit cube: two Gaussian blobs (sparse under the
    default transfer function) with `components` components; `dims_z` = 1 makes it 2-D."""
    import numpy as np
    from vtkmodules.util import numpy_support as ns
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

    nz = dims_z or n
    z, y, x = np.meshgrid(np.linspace(0, 1, nz), np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    f = np.exp(-((x - 0.3) ** 2 + (y - 0.6) ** 2 + (z - 0.5) ** 2) / 0.004)
    f += 0.8 * np.exp(-((x - 0.7) ** 2 + (y - 0.3) ** 2 + (z - 0.6) ** 2) / 0.002)
    values = np.repeat(f.astype(np.float32).ravel()[:, None], components, axis=1)
    img = vtkImageData()
    img.SetDimensions(n, n, nz)
    img.SetSpacing(1 / (n - 1), 1 / (n - 1), 1 / max(nz - 1, 1))
    a = ns.numpy_to_vtk(values if components > 1 else values[:, 0], deep=1)
    a.SetName("density")
    img.GetPointData().SetScalars(a)
    w = vtkXMLImageDataWriter()
    w.SetFileName(str(path))
    w.SetInputData(img)
    assert w.Write()
    return path


def test_sparse_writes_the_hierarchy_and_reports_the_cover(tmp_path):
    vol = write_volume(tmp_path / "v.vti")
    for extra, method in (([], "AMR"), (["--octree", "--leaf", "8"], "octree")):
        out = tmp_path / f"{method}.vthb"
        r = run("sparse", str(vol), "-o", str(out), *extra)
        assert r.returncode == 0, r.stderr
        assert f"({method})" in r.stdout and "bricks covering" in r.stdout
        relevant = r.stdout.split(" relevant cells enclosed")[0].split()
        assert relevant[-3] == relevant[-1] and int(relevant[-1]) > 0, r.stdout  # "E of R"
        info = run("info", str(out))
        assert info.returncode == 0, info.stderr
        assert "density" in info.stdout
    r = run("sparse", str(vol), "-o", str(tmp_path / "l.vthb"), "--labels", "7")
    assert r.returncode == 0 and "0 bricks" in r.stdout, r.stdout + r.stderr


def test_render_of_a_uniform_volume_goes_through_the_sparse_hierarchy(tmp_path):
    import numpy as np

    vol = write_volume(tmp_path / "v.vti")
    pictures = []
    for extra in ([], ["--no-sparse"]):
        png = tmp_path / f"r{len(pictures)}.png"
        r = run("render", str(vol), "--size", "64", "64", "--no-scalar-bar", *extra, "-o", str(png))
        assert r.returncode == 0, r.stderr
        assert ("full grid" in r.stdout) == bool(extra), r.stdout
        w, h, pixel = png_pixels(png)
        pictures.append(np.array([pixel(x, y) for y in range(h) for x in range(w)], float))
    assert np.abs(pictures[0] - 255).max() > 50, "the blobs must show"
    mse = ((pictures[0] - pictures[1]) ** 2).mean()
    assert mse == 0 or 10 * np.log10(255 ** 2 / mse) >= 40


def test_sparse_errors(tmp_path):
    out = str(tmp_path / "o.vthb")
    flat = write_volume(tmp_path / "flat.vti", dims_z=1)
    r = run("sparse", str(flat), "-o", out)
    assert r.returncode == 2 and "3-D volume" in r.stderr, r.stderr
    vec = write_volume(tmp_path / "vec.vti", components=3)
    r = run("sparse", str(vec), "-o", out)
    assert r.returncode == 2 and "3 components" in r.stderr, r.stderr
    empty = tmp_path / "e.vti"
    empty.write_bytes(b"")
    r = run("sparse", str(empty), "-o", out)
    assert r.returncode == 2 and "empty" in r.stderr
    ok = write_volume(tmp_path / "v.vti", n=17)
    r = run("sparse", str(ok), "-o", out, "--array", "nope")
    assert r.returncode == 2 and "unknown array 'nope'" in r.stderr
    r = run("sparse", str(ok), "-o", out, "--threshold", "2")
    assert r.returncode == 2 and "threshold" in r.stderr
    r = run("render", str(ok), "-o", str(tmp_path / "x.png"), "--log")
    assert r.returncode == 2 and "--log" in r.stderr
    assert "Traceback" not in r.stderr


def test_info_lists_arrays_it_does_not_use(tmp_path):
    path = tmp_path / "vec.vthb"
    write_amr(path, [("density", "cell", lambda i, level: i + level)], vector="velocity")
    r = run("info", str(path))
    assert r.returncode == 0, r.stderr
    assert "array density (cell)" in r.stdout
    assert "array 'velocity' skipped: 3 components" in r.stdout, r.stdout
