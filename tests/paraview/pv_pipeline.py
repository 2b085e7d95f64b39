"""Run by pvbatch (ParaView 5.11) for test_paraview_plugin.py, or by pvpython connected to a
pvserver ("server": port in JOBS.json): loads the SAMRVis plugin, builds
the pipelines a job file asks for (an AMR reader → one SAMR filter, through ParaView's proxies
as a ParaView user would), writes each output and what ParaView reports about it.

    pvbatch pv_pipeline.py JOBS.json RESULT.json
    pvpython pv_pipeline.py JOBS.json RESULT.json      (with "server" in JOBS.json)

JOBS.json: {"plugin": ".../SAMRVis.so", "reader": "enzo" | "amrex" | "series" | "wavelet",
"file": ... (or "files": [...] for the plugin's SAMR Series Reader, "extent" for ParaView's
Wavelet source), "jobs": [{"name", "filter",
"properties": {...}, optional "time", "input" (an earlier job's name; default the reader),
"opacity_points" (value, alpha, ... for a ScalarOpacityFunction) and "information" (names of
information properties to report), "output": ".vtp" or ""}]}. RESULT.json: per
job the property values before the job's own were set (the defaults and domain defaults
ParaView gave), the array list and value range the domains offer, and the output's counts.
Runs with ParaView's own Python modules only (never Debian's python3-vtk9).
"""

import json
import os
import sys

# pvpython puts /lib/python3/dist-packages (python3-vtk9's vtkmodules, through the /lib → /usr/lib
# link) before PYTHONPATH: ParaView's own modules (PYTHONPATH) must come first.
sys.path.sort(key=lambda p: os.path.realpath(p or ".") == "/usr/lib/python3/dist-packages")

from paraview import simple  # noqa: E402

spec = json.load(open(sys.argv[1]))
if "server" in spec:
    # Client–server: pvpython connects to a pvserver on this port; the plugin is loaded on
    # both sides, the pipelines run and render on the server.
    simple.Connect("localhost", spec["server"])
    simple.LoadPlugin(spec["plugin"], remote=True, ns=globals())
simple.LoadPlugin(spec["plugin"], remote=False, ns=globals())

if spec["reader"] == "series":
    reader = SAMRSeriesReader(FileNames=spec["files"])
elif spec["reader"] == "wavelet":
    reader = simple.Wavelet(WholeExtent=spec["extent"])
else:
    if spec["reader"] == "enzo":
        reader = simple.EnzoReader(FileNames=[spec["file"]])
        reader.ConvertToCGS = 1  # as VTK's vtkAMREnzoReader does by default
    else:
        reader = simple.AMReXBoxLibGridReader(FileNames=[spec["file"]])
    reader.UpdatePipelineInformation()
    # ParaView's AMR readers load one level and no array unless told: all levels (as the
    # tests' VTK readers, SetMaxLevel(100)), all arrays.
    reader.Level = 100
    reader.CellArrayStatus = reader.CellArrayStatus.Available
reader.UpdatePipelineInformation()
times = reader.TimestepValues if reader.GetProperty("TimestepValues") is not None else []
times = [times] if isinstance(times, float) else list(times or [])
reader.UpdatePipeline(times[0] if times else 0.0)

result = {"reader": {"levels": reader.GetDataInformation().DataInformation.GetNumberOfAMRLevels(),
                     "times": times}}
made = {}
for job in spec["jobs"]:
    make = globals()[job["filter"]]
    filt = make(Input=made[job["input"]] if "input" in job else reader)
    made[job["name"]] = filt
    seen = {"defaults": {}}
    for name in filt.ListProperties():
        if name == "Input":
            continue
        value = filt.GetPropertyValue(name)
        if value is not None and not isinstance(value, (int, float, str)):
            value = list(value) if hasattr(value, "__len__") else str(value)
        seen["defaults"][name] = value
    prop = filt.GetProperty("ContourBy") or filt.GetProperty("SelectInputScalars")
    if prop is not None:
        domain = prop.FindDomain("vtkSMArrayListDomain")
        seen["arrays"] = [domain.GetString(i) for i in range(domain.GetNumberOfStrings())]
    values = filt.GetProperty("ContourValues")
    if values is not None:
        domain = values.FindDomain("vtkSMArrayRangeDomain")
        seen["range"] = [domain.GetMinimum(0), domain.GetMaximum(0)]
    for name, value in job["properties"].items():
        setattr(filt, name, value)
    if "opacity_points" in job:  # (value, alpha) pairs: a piecewise function proxy
        pairs = zip(job["opacity_points"][0::2], job["opacity_points"][1::2])
        filt.ScalarOpacityFunction = simple.CreatePiecewiseFunction(
            Points=[v for x, a in pairs for v in (x, a, 0.5, 0.0)])
    if "time" in job:
        filt.UpdatePipeline(job["time"])
    else:
        filt.UpdatePipeline()
    info = filt.GetDataInformation()
    seen["type"] = info.GetDataSetTypeAsString()
    seen["cells"] = info.GetNumberOfCells()
    seen["points"] = info.GetNumberOfPoints()
    filt.UpdatePropertyInformation()
    if filt.GetProperty("Summary") is not None:
        seen["summary"] = filt.GetPropertyValue("Summary")
    seen["information"] = {name: filt.GetPropertyValue(name) for name in job.get("information", [])}
    seen["levels"] = info.DataInformation.GetNumberOfAMRLevels()
    if job["output"]:
        simple.SaveData(job["output"], proxy=filt)
    result[job["name"]] = seen

# A volume rendering of the reader's output in the SAMR Volume representation, offscreen:
# {"array", "size", "camera": {"position", "focal_point", "view_up", "view_angle"},
#  "rgb_points" (value r g b ...), "opacity_points" (value alpha ...), "unit_distance",
#  "use_gpu", "empty_space_skipping" (optional), "png"}.
if "render" in spec:
    job = spec["render"]
    view = simple.CreateRenderView()
    view.ViewSize = job["size"]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0.0, 0.0, 0.0]
    shown = simple.Show(reader, view)
    shown.Representation = "SAMR Volume"
    simple.ColorBy(shown, ("CELLS", job["array"]))
    lut = simple.GetColorTransferFunction(job["array"])
    lut.AutomaticRescaleRangeMode = "Never"
    lut.Discretize = 0
    lut.ColorSpace = "RGB"
    lut.RGBPoints = job["rgb_points"]
    opacity = simple.GetOpacityTransferFunction(job["array"])
    opacity.Points = [v for x, a in zip(job["opacity_points"][0::2], job["opacity_points"][1::2])
                      for v in (x, a, 0.5, 0.0)]
    shown.ScalarOpacityUnitDistance = job["unit_distance"]
    shown.UseGPU = int(job.get("use_gpu", False))
    skipping_default = shown.EmptySpaceSkipping[0] if hasattr(shown.EmptySpaceSkipping, "__getitem__") \
        else shown.EmptySpaceSkipping
    shown.EmptySpaceSkipping = int(job.get("empty_space_skipping", True))
    simple.Render(view)  # the first render resets the camera: set it after
    cam = job["camera"]
    view.CameraPosition = cam["position"]
    view.CameraFocalPoint = cam["focal_point"]
    view.CameraViewUp = cam["view_up"]
    view.CameraViewAngle = cam["view_angle"]
    view.CameraParallelProjection = 0
    simple.Render(view)
    simple.SaveScreenshot(job["png"], view, ImageResolution=job["size"], TransparentBackground=0)
    shown.UpdatePropertyInformation()
    result["render"] = {"representations": list(shown.Representation.Available),
                        "on_gpu": shown.GetPropertyValue("LastFrameOnGPU"),
                        "skipping_default": int(skipping_default)}

json.dump(result, open(sys.argv[2], "w"), indent=1)
