"""The ParaView 5.11 plugin SAMRVis without a GUI: pvbatch (builtin session) or pvpython
connected to a pvserver loads the plugin, builds reader → SAMR filter pipelines through
ParaView's proxies and renders the SAMR Volume representation (pv_pipeline.py); this driver,
with Debian's /usr/bin/python3 and the VTK 9.1 module, runs the same filters and mapper on the
same input and checks what ParaView wrote: the same triangle and polygon counts, SAMR Contour
watertight (no open edge away from the domain boundary), the property defaults and domains a
ParaView user sees, the same image (PSNR ≥ 40 dB).

ParaView's programs run with python3-paraview's modules unpacked in the build
(SAMRVIS_PARAVIEW_PYTHON) and nothing of python3-vtk9 before them: the two VTKs in one
process crash. Rendering needs an X display (ctest runs under xvfb-run).

Run by ctest (see tests/CMakeLists.txt) when the plugin is built.
"""

import json
import os
import pathlib
import subprocess
import sys

import pytest

from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

import samrvis

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
from test_contour import edge_report, median, quantile  # noqa: E402
from test_slice import domain_bounds  # noqa: E402
from test_temporal import series_paths  # noqa: E402

from conftest import _enzo  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
ENZO_EMBEDDED = HERE.parent / "data" / "enzo_moving7" / "moving7_0010.hierarchy"
CELLS = vtkDataObject.FIELD_ASSOCIATION_CELLS


@pytest.fixture(scope="module", autouse=True)
def hold_display():
    """Holds a connection to the X display while the tests run: an X server (xvfb-run's
    Xvfb) resets when its last client disconnects, and a ParaView program that connects
    during that reset fails ("bad X server connection"); with one client always there, it
    never resets."""
    import ctypes
    import ctypes.util

    display = None
    if os.environ.get("DISPLAY") and ctypes.util.find_library("X11"):
        x11 = ctypes.CDLL(ctypes.util.find_library("X11"))
        x11.XOpenDisplay.restype = ctypes.c_void_p
        x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
        display = x11.XOpenDisplay(None)
    yield
    if display:
        x11.XCloseDisplay(display)


def paraview_env():
    """The environment ParaView's programs run in: python3-paraview's unpacked modules, nothing
    of python3-vtk9 or of this process's Python settings; mpirun allowed as root (CI)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VTK", "PV_"))}
    env["PYTHONPATH"] = os.environ["SAMRVIS_PARAVIEW_PYTHON"]
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    return env


def run_pipeline(program, spec, tmp):
    """Runs pv_pipeline.py with `program` (pvbatch, or pvpython for a pvserver; a list: with
    its launcher, mpirun) on `spec` (jobs as pv_pipeline.py reads them); returns its result."""
    spec = dict(spec, plugin=os.environ["SAMRVIS_PARAVIEW_PLUGIN"])
    jobs = tmp / "jobs.json"
    result = tmp / "result.json"
    jobs.write_text(json.dumps(spec))
    program = program if isinstance(program, list) else [program]
    run = subprocess.run(program + [str(HERE / "pv_pipeline.py"), str(jobs), str(result)],
                         env=paraview_env(), capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "ERR|" not in run.stdout + run.stderr, run.stdout + run.stderr
    return json.loads(result.read_text())


def pvbatch(spec, tmp):
    """pv_pipeline.py in pvbatch (builtin session)."""
    return run_pipeline(os.environ["SAMRVIS_PVBATCH"], spec, tmp)


def pvserver_session(spec, tmp, processes=None):
    """pv_pipeline.py in pvpython connected to a pvserver of its own (client–server session);
    with `processes`, a parallel pvserver under mpirun."""
    import shutil
    import socket
    import time

    with socket.socket() as s:
        s.bind(("localhost", 0))
        port = s.getsockname()[1]
    log = open(tmp / "pvserver.log", "w")
    launcher = [shutil.which("mpirun"), "-np", str(processes)] if processes else []
    server = subprocess.Popen(launcher + [os.environ["SAMRVIS_PVSERVER"], f"--server-port={port}"],
                              env=paraview_env(), stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60
        while "Accepting connection" not in (tmp / "pvserver.log").read_text():
            assert server.poll() is None and time.monotonic() < deadline, \
                (tmp / "pvserver.log").read_text()
            time.sleep(0.2)
        return run_pipeline(os.environ["SAMRVIS_PVPYTHON"], dict(spec, server=port), tmp)
    finally:
        try:
            server.wait(timeout=30)  # pvserver exits when its client disconnects
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
        log.close()


def read_vtp(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


def cell_count(amr):
    return sum(amr.GetDataSet(l, i).GetNumberOfCells()
               for l in range(amr.GetNumberOfLevels())
               for i in range(amr.GetNumberOfDataSets(l)) if amr.GetDataSet(l, i))


def array_range(amr, name):
    lo, hi = float("inf"), float("-inf")
    for l in range(amr.GetNumberOfLevels()):
        for i in range(amr.GetNumberOfDataSets(l)):
            r = amr.GetDataSet(l, i).GetCellData().GetArray(name).GetRange()
            lo, hi = min(lo, r[0]), max(hi, r[1])
    return lo, hi


def vtk_contour(reader, name, isos, smooth, max_level):
    c = samrvis.vtkSAMRContour()
    c.SetInputConnection(reader.GetOutputPort())
    c.SetInputArrayToProcess(0, 0, 0, CELLS, name)
    for k, iso in enumerate(isos):
        c.SetValue(k, iso)
    c.SetMode(1 if smooth else 0)
    c.SetMaxLevel(max_level)
    c.Update()
    return c.GetOutput()


def contour_jobs(tmp, name, cases):
    """SAMR Contour of `name` in both modes for each (isovalues, max level) of `cases`."""
    return [{"name": f"contour-{mode}-{k}", "filter": "SAMRContour",
             "properties": {"ContourBy": ["CELLS", name], "Isosurfaces": list(isos),
                            "Mode": mode, "MaxLevel": m},
             "output": str(tmp / f"contour-{mode}-{k}.vtp")}
            for mode in ("Faces", "Smooth") for k, (isos, m) in enumerate(cases)]


def check_contours(result, tmp, reader, amr, name, cases):
    """pvbatch's contours: the VTK module's triangle and point counts and bounds, watertight."""
    bounds = domain_bounds(amr)
    for mode in ("Faces", "Smooth"):
        counts = []
        for k, (isos, m) in enumerate(cases):
            job = f"contour-{mode}-{k}"
            ours = vtk_contour(reader, name, isos, mode == "Smooth", m)
            theirs = read_vtp(tmp / f"{job}.vtp")
            assert ours.GetNumberOfCells() > 0, job
            assert result[job]["cells"] == ours.GetNumberOfCells(), job
            assert theirs.GetNumberOfCells() == ours.GetNumberOfCells(), job
            assert theirs.GetNumberOfPoints() == ours.GetNumberOfPoints(), job
            assert edge_report(theirs, bounds) == (0, 0, 0), job
            for a in range(6):
                assert theirs.GetBounds()[a] == pytest.approx(ours.GetBounds()[a], abs=1e-12), job
            counts.append(ours.GetNumberOfCells())
        # The cases differ (several values, fewer levels): each setting reached the filter.
        assert len(set(counts)) == len(counts), (mode, counts)


def test_enzo_pipelines_match_the_vtk_module(tmp_path):
    """The embedded Enzo data (8 levels): every SAMR filter of the plugin, through ParaView's
    EnzoReader and proxies, against the VTK module on VTK's vtkAMREnzoReader."""
    reader = _enzo(str(ENZO_EMBEDDED))
    reader.Update()
    amr = reader.GetOutputDataObject(0)
    # The median surface lies in the coarse levels, the 0.999 quantile's in the collapsing core,
    # the 0.9 quantile's across levels 0 to 7 (88 triangles up to level 3, 1472 with all).
    mid, core = median(amr, "Density"), quantile(amr, "Density", 0.999)
    dense = quantile(amr, "Density", 0.9)
    cases = [([mid], -1), ([mid, core], -1), ([dense], -1), ([dense], 3)]
    jobs = contour_jobs(tmp_path, "Density", cases)
    jobs += [
        {"name": "decomposition", "filter": "SAMRDecomposition", "properties": {},
         "output": str(tmp_path / "decomposition.vtp")},
        {"name": "slice", "filter": "SAMRSlice", "properties": {"Scalars": ["CELLS", "Density"]},
         "output": str(tmp_path / "slice.vtp")},
        {"name": "slice-oblique", "filter": "SAMRSlice",
         "properties": {"Scalars": ["CELLS", "Density"], "Origin": [0.4, 0.45, 0.5],
                        "Normal": [1.0, 1.0, 0.5], "MaxLevel": 5},
         "output": str(tmp_path / "slice-oblique.vtp")},
        {"name": "height", "filter": "SAMRHeightField",
         "properties": {"Scalars": ["CELLS", "Temperature"], "Axis": "Y", "ScaleFactor": 1e-5},
         "output": str(tmp_path / "height.vtp")},
        {"name": "cell-to-point", "filter": "SAMRCellToPoint",
         "properties": {"Scalars": ["CELLS", "Temperature"]}, "output": ""},
        {"name": "temporal", "filter": "SAMRTemporalInterpolator", "properties": {}, "output": ""},
    ]
    result = pvbatch({"file": str(ENZO_EMBEDDED), "reader": "enzo", "jobs": jobs}, tmp_path)
    assert result["reader"]["levels"] == amr.GetNumberOfLevels() == 8

    check_contours(result, tmp_path, reader, amr, "Density", cases)
    # The panel: every cell array of the input offered, the isovalue's range that of the array
    # chosen, its default the middle of that range, the other defaults as in the VTK class.
    contour = result["contour-Faces-0"]
    names = [amr.GetDataSet(0, 0).GetCellData().GetArrayName(k)
             for k in range(amr.GetDataSet(0, 0).GetCellData().GetNumberOfArrays())]
    assert set(names) - {"vtkGhostType"} <= set(contour["arrays"])
    default_array = contour["defaults"]["ContourBy"][1]
    lo, hi = array_range(amr, default_array)
    assert contour["range"] == pytest.approx([lo, hi], rel=1e-12)
    assert contour["defaults"]["Isosurfaces"] == pytest.approx([(lo + hi) / 2], rel=1e-12)
    defaults = samrvis.vtkSAMRContour()
    assert contour["defaults"]["Mode"] == ["Faces"] and defaults.GetMode() == 0
    assert contour["defaults"]["MaxLevel"] == defaults.GetMaxLevel() == -1
    assert contour["defaults"]["Reduction"] == defaults.GetReduction() == 1
    assert contour["defaults"]["ComputeScalars"] == defaults.GetComputeScalars() == 1
    assert contour["defaults"]["ComputeNormals"] == defaults.GetComputeNormals() == 1

    d = samrvis.vtkSAMRDecomposition()
    d.SetInputConnection(reader.GetOutputPort())
    d.Update()
    assert result["decomposition"]["cells"] == d.GetOutput().GetNumberOfCells() > 0
    assert read_vtp(tmp_path / "decomposition.vtp").GetNumberOfCells() == d.GetOutput().GetNumberOfCells()
    assert result["decomposition"]["summary"] == d.GetSummary()

    # The slice's default plane: through the domain centre (ParaView's bounds domain), normal z.
    lo = domain_bounds(amr)
    centre = [(lo[2 * a] + lo[2 * a + 1]) / 2 for a in range(3)]
    assert result["slice"]["defaults"]["Origin"] == pytest.approx(centre)
    assert result["slice"]["defaults"]["Normal"] == [0.0, 0.0, 1.0]
    for job, setup in (("slice", lambda s: None),
                       ("slice-oblique", lambda s: (s.SetOrigin(0.4, 0.45, 0.5),
                                                    s.SetNormal(1.0, 1.0, 0.5), s.SetMaxLevel(5)))):
        s = samrvis.vtkSAMRSlice()
        s.SetInputConnection(reader.GetOutputPort())
        s.SetInputArrayToProcess(0, 0, 0, CELLS, "Density")
        setup(s)
        s.Update()
        theirs = read_vtp(tmp_path / f"{job}.vtp")
        assert theirs.GetNumberOfCells() == s.GetOutput().GetNumberOfCells() > 0, job
        assert theirs.GetNumberOfPoints() == s.GetOutput().GetNumberOfPoints(), job

    h = samrvis.vtkSAMRHeightField()
    h.SetInputConnection(reader.GetOutputPort())
    h.SetInputArrayToProcess(0, 0, 0, CELLS, "Temperature")
    h.SetAxis(1)
    h.SetScaleFactor(1e-5)
    h.Update()
    theirs = read_vtp(tmp_path / "height.vtp")
    assert theirs.GetNumberOfCells() == h.GetOutput().GetNumberOfCells() > 0
    for a in range(6):
        assert theirs.GetBounds()[a] == pytest.approx(h.GetOutput().GetBounds()[a], abs=1e-12)
    assert result["height"]["defaults"]["UseDomainCentre"] == 1
    assert result["height"]["defaults"]["Axis"] == ["Z"]

    c2p = samrvis.vtkSAMRCellToPoint()
    c2p.SetInputConnection(reader.GetOutputPort())
    c2p.SetInputArrayToProcess(0, 0, 0, CELLS, "Temperature")
    c2p.Update()
    out = c2p.GetOutputDataObject(0)
    points = sum(out.GetDataSet(l, i).GetNumberOfPoints()
                 for l in range(out.GetNumberOfLevels()) for i in range(out.GetNumberOfDataSets(l)))
    assert result["cell-to-point"]["type"] == "vtkOverlappingAMR"
    assert result["cell-to-point"]["points"] == points

    # No TIME_STEPS upstream: the interpolator passes the one hierarchy on.
    assert result["temporal"]["type"] == "vtkOverlappingAMR"
    assert result["temporal"]["cells"] == cell_count(amr)
    assert result["temporal"]["defaults"]["InterpolationMethod"] == ["Linear"]


SESSIONS = {"builtin": pvbatch, "pvserver": pvserver_session}


def _mpirun(processes):
    import shutil

    return [shutil.which("mpirun"), "-np", str(processes)]


# ParaView's parallel sessions (issue 21): the reader spreads the blocks over the processes
# and every SAMR filter runs on its part, collective through ParaView's global controller.
MPI_SESSIONS = {
    "pvbatch-np2": lambda spec, tmp: run_pipeline(_mpirun(2) + [os.environ["SAMRVIS_PVBATCH"]], spec, tmp),
    "pvbatch-np3": lambda spec, tmp: run_pipeline(_mpirun(3) + [os.environ["SAMRVIS_PVBATCH"]], spec, tmp),
    "pvserver-np2": lambda spec, tmp: pvserver_session(spec, tmp, processes=2),
}


@pytest.mark.parametrize("session", MPI_SESSIONS)
def test_parallel_paraview_gives_the_serial_output(session, datasets, tmp_path):
    """The SAMR filters in pvbatch under mpirun and in a parallel pvserver, on the AMReX
    plotfile as ParaView's AMReX reader spreads it: the same cells as serial pvbatch (the
    points of the contours are counted per process piece, where the pieces meet twice)."""
    amrex = datasets["amrex"]
    _, amr = amrex.read()
    iso = median(amr, "phi")
    jobs = [{"name": f"contour-{mode}", "filter": "SAMRContour",
             "properties": {"ContourBy": ["CELLS", "phi"], "Isosurfaces": [iso], "Mode": mode},
             "output": ""} for mode in ("Faces", "Smooth")]
    jobs += [
        {"name": "slice", "filter": "SAMRSlice",
         "properties": {"Scalars": ["CELLS", "phi"], "Normal": [1.0, 0.3, 0.2]}, "output": ""},
        {"name": "height", "filter": "SAMRHeightField",
         "properties": {"Scalars": ["CELLS", "phi"], "Axis": "Y"}, "output": ""},
        {"name": "cell-to-point", "filter": "SAMRCellToPoint",
         "properties": {"Scalars": ["CELLS", "phi"]}, "output": ""},
    ]
    spec = {"file": amrex.require(), "reader": "amrex", "jobs": jobs}
    serial_dir, mpi_dir = tmp_path / "serial", tmp_path / "mpi"
    serial_dir.mkdir()
    mpi_dir.mkdir()
    serial = pvbatch(spec, serial_dir)
    parallel = MPI_SESSIONS[session](spec, mpi_dir)
    for job in jobs:
        name = job["name"]
        assert serial[name]["cells"] > 0, name
        assert parallel[name]["cells"] == serial[name]["cells"], name
    assert parallel["cell-to-point"]["points"] == serial["cell-to-point"]["points"]
    # The blocks were spread: each process' piece of the surface has its own copies of the
    # points where the pieces meet (one process holding everything would give serial's).
    assert parallel["contour-Faces"]["points"] > serial["contour-Faces"]["points"]


@pytest.mark.parametrize("session", SESSIONS)
def test_amrex_contour_matches_the_vtk_module(session, datasets, tmp_path):
    """The AMReX plotfile of ../shared/data (3 levels, many boxes), where ParaView's own
    Contour cracks: SAMR Contour through ParaView's AMReX reader, watertight and as the VTK
    module's; in pvbatch and in pvpython connected to a pvserver."""
    amrex = datasets["amrex"]
    reader, amr = amrex.read()
    cases = [([median(amr, "phi")], -1)]
    result = SESSIONS[session]({"file": amrex.require(), "reader": "amrex",
                                "jobs": contour_jobs(tmp_path, "phi", cases)}, tmp_path)
    assert result["reader"]["levels"] == amr.GetNumberOfLevels()
    check_contours(result, tmp_path, reader, amr, "phi", cases)


def test_series_reader_and_temporal_interpolator_match_the_vtk_module(tmp_path):
    """SAMR Series Reader → SAMR Temporal Interpolator (→ SAMR Contour) on the AMReX series of
    ../shared/data (6 plotfiles whose patches move): the files' times as ParaView's time
    steps, and at a time between two key frames the VTK module's merged hierarchy and contour."""
    paths = series_paths()
    series = samrvis.vtkSAMRSeriesReader()
    for p in paths:
        series.AddFileName(p)
    series.UpdateInformation()
    times = list(series.GetOutputInformation(0).Get(vtkStreamingDemandDrivenPipeline.TIME_STEPS()))
    between = 0.5 * (times[1] + times[2])
    interp = samrvis.vtkSAMRTemporalInterpolator()
    interp.SetInputConnection(series.GetOutputPort())
    interp.SetInterpolationMethod(1)
    interp.UpdateInformation()
    interp.GetOutputInformation(0).Set(vtkStreamingDemandDrivenPipeline.UPDATE_TIME_STEP(), between)
    interp.Update()
    merged = interp.GetOutputDataObject(0)
    contour = samrvis.vtkSAMRContour()
    contour.SetInputConnection(interp.GetOutputPort())
    contour.SetInputArrayToProcess(0, 0, 0, CELLS, "phi")
    iso = quantile(merged, "phi", 0.7)
    contour.SetValue(0, iso)
    contour.UpdateInformation()
    contour.GetOutputInformation(0).Set(vtkStreamingDemandDrivenPipeline.UPDATE_TIME_STEP(), between)
    contour.Update()

    jobs = [{"name": "between", "filter": "SAMRTemporalInterpolator", "time": between,
             "properties": {"InterpolationMethod": "Hermite"}, "output": ""},
            {"name": "contour", "filter": "SAMRContour", "input": "between", "time": between,
             "properties": {"ContourBy": ["CELLS", "phi"], "Isosurfaces": [iso]},
             "output": str(tmp_path / "contour.vtp")}]
    result = pvbatch({"files": paths, "reader": "series", "jobs": jobs}, tmp_path)
    assert result["reader"]["times"] == pytest.approx(times, rel=1e-12)
    assert len(times) == len(paths)
    assert result["between"]["type"] == "vtkOverlappingAMR"
    assert result["between"]["cells"] == cell_count(merged)
    assert result["between"]["summary"] == interp.GetSummary() != ""
    theirs = read_vtp(tmp_path / "contour.vtp")
    assert theirs.GetNumberOfCells() == contour.GetOutput().GetNumberOfCells() > 0
    assert edge_report(theirs, domain_bounds(merged)) == (0, 0, 0)


@pytest.mark.parametrize("session,use_gpu,skipping",
                         [("builtin", False, True), ("pvserver", False, True), ("builtin", True, True),
                          ("builtin", False, False)],
                         ids=["builtin", "pvserver", "builtin-gpu", "builtin-no-skip"])
def test_samr_volume_representation_renders_what_render_image_renders(session, use_gpu, skipping,
                                                                      datasets, tmp_path):
    """ParaView's AMR representation offers "SAMR Volume"; pvbatch (or a pvserver for
    pvpython) renders the AMReX plotfile in it offscreen (ParaView's colour and opacity
    transfer functions, unit distance, camera) and the image is the VTK module's
    vtkSAMRVolumeMapper.RenderImage of the same volume and camera, composited over the same
    black background: PSNR ≥ 40 dB, and not a blank image.
    With Use GPU, both through the wgpu raycaster (lavapipe where there is no GPU). Empty
    Space Skipping is on by default and, off, changes nothing in the image."""
    import math

    from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.vtkRenderingCore import vtkCamera, vtkColorTransferFunction, vtkVolume, vtkVolumeProperty

    amrex = datasets["amrex"]
    reader, amr = amrex.read()
    lo, hi = array_range(amr, "phi")
    size = [160, 160]
    camera = {"position": [1.0, -0.15, 0.85], "focal_point": [0.5, 0.75, 0.25],
              "view_up": [0.0, 0.0, 1.0], "view_angle": 30.0}
    rgb_points = [lo, 0.23, 0.30, 0.75, 0.5 * (lo + hi), 0.87, 0.87, 0.87, hi, 0.71, 0.02, 0.15]
    opacity_points = [lo, 0.0, lo + 0.05 * (hi - lo), 0.02, hi, 0.9]
    unit_distance = 0.02
    png = tmp_path / "samr_volume.png"
    result = SESSIONS[session]({"file": amrex.require(), "reader": "amrex", "jobs": [],
                      "render": {"array": "phi", "size": size, "camera": camera,
                                 "rgb_points": rgb_points, "opacity_points": opacity_points,
                                 "unit_distance": unit_distance, "use_gpu": use_gpu,
                                 "empty_space_skipping": skipping, "png": str(png)}},
                               tmp_path)
    assert "SAMR Volume" in result["render"]["representations"]
    assert result["render"]["on_gpu"] == use_gpu
    assert result["render"]["skipping_default"] == 1

    ctf = vtkColorTransferFunction()
    for k in range(0, len(rgb_points), 4):
        ctf.AddRGBPoint(*rgb_points[k:k + 4])
    pwf = vtkPiecewiseFunction()
    for k in range(0, len(opacity_points), 2):
        pwf.AddPoint(*opacity_points[k:k + 2])
    prop = vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(pwf)
    prop.SetScalarOpacityUnitDistance(unit_distance)
    mapper = samrvis.vtkSAMRVolumeMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    mapper.SelectScalarArray("phi")
    mapper.SetUseGPU(use_gpu)
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    cam = vtkCamera()
    cam.SetPosition(camera["position"])
    cam.SetFocalPoint(camera["focal_point"])
    cam.SetViewUp(camera["view_up"])
    cam.SetViewAngle(camera["view_angle"])
    img = vtkImageData()
    assert mapper.RenderImage(cam, vol, size[0], size[1], img) == 1
    assert mapper.GetLastFrameOnGPU() == use_gpu
    ours = img.GetPointData().GetScalars()

    r = vtkPNGReader()
    r.SetFileName(str(png))
    r.Update()
    shot = r.GetOutput()
    assert shot.GetDimensions()[:2] == tuple(size)
    theirs = shot.GetPointData().GetScalars()
    n = size[0] * size[1]
    err2, lit = 0.0, 0
    for i in range(n):
        cr, cg, cb, a = ours.GetTuple4(i)
        want = [c * a / 255.0 for c in (cr, cg, cb)]
        got = [theirs.GetComponent(i, k) for k in range(3)]
        err2 += sum((want[k] - got[k]) ** 2 for k in range(3))
        lit += max(want) > 8
    assert lit > 0.05 * n, f"only {lit} of {n} pixels show the volume"
    mse = err2 / (3 * n)
    psnr = float("inf") if mse == 0 else 10 * math.log10(255.0 ** 2 / mse)
    assert psnr >= 40.0, f"PSNR {psnr:.1f} dB"


def test_sparse_volume_matches_the_vtk_module(tmp_path):
    """SAMR Sparse Volume on ParaView's Wavelet source (64³ cells) with a ParaView opacity
    function: the cover (bricks, covered, relevant and enclosed cells) and the hierarchy's
    levels and cells are the VTK module's on VTK's vtkRTAnalyticSource of the same extent."""
    from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
    from vtkmodules.vtkImagingCore import vtkRTAnalyticSource

    extent = [0, 63, 0, 63, 0, 63]
    opacity_points = [200.0, 0.0, 260.0, 0.8]
    wavelet = vtkRTAnalyticSource()
    wavelet.SetWholeExtent(*extent)
    pwf = vtkPiecewiseFunction()
    for k in range(0, len(opacity_points), 2):
        pwf.AddPoint(*opacity_points[k:k + 2])
    sparse = samrvis.vtkSAMRSparseVolume()
    sparse.SetInputConnection(wavelet.GetOutputPort())
    sparse.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "RTData")
    sparse.SetScalarOpacity(pwf)
    sparse.Update()
    ours = sparse.GetOutputDataObject(0)
    names = ["NumberOfBricks", "CoveredCells", "RelevantCells", "EnclosedRelevantCells"]
    expected = [sparse.GetNumberOfBricks(), sparse.GetCoveredCells(), sparse.GetRelevantCells(),
                sparse.GetEnclosedRelevantCells()]
    # Not trivial: some bricks, some of the volume relevant, not all of it.
    assert expected[0] > 0 and 0 < expected[2] < 64 ** 3 and expected[3] == expected[2]

    jobs = [{"name": "sparse", "filter": "SAMRSparseVolume", "output": "",
             "properties": {"Scalars": ["POINTS", "RTData"]}, "opacity_points": opacity_points,
             "information": names}]
    result = pvbatch({"reader": "wavelet", "extent": extent, "jobs": jobs}, tmp_path)["sparse"]
    assert [result["information"][n] for n in names] == expected
    assert result["type"] == "vtkOverlappingAMR"
    assert result["levels"] == ours.GetNumberOfLevels() > 1
    assert result["cells"] == cell_count(ours)
