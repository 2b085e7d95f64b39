"""Run by pvbatch (ParaView 5.11) for test_paraview_plugin.py: loads the SAMRVis plugin, builds
the pipelines a job file asks for (an AMR reader → one SAMR filter, through ParaView's proxies
as a ParaView user would), writes each output and what ParaView reports about it.

    pvbatch pv_pipeline.py JOBS.json RESULT.json

JOBS.json: {"plugin": ".../SAMRVis.so", "reader": "enzo" | "amrex" | "series", "file": ...
(or "files": [...] for the plugin's SAMR Series Reader), "jobs": [{"name", "filter",
"properties": {...}, "time" and "input" (an earlier job's name; default the reader), both
optional, "output": ".vtp" or ""}]}. RESULT.json: per
job the property values before the job's own were set (the defaults and domain defaults
ParaView gave), the array list and value range the domains offer, and the output's counts.
Runs with ParaView's own Python modules only (never Debian's python3-vtk9).
"""

import json
import sys

from paraview import simple

spec = json.load(open(sys.argv[1]))
simple.LoadPlugin(spec["plugin"], remote=False, ns=globals())

if spec["reader"] == "series":
    reader = SAMRSeriesReader(FileNames=spec["files"])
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
times = reader.TimestepValues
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
        seen["defaults"][name] = value if isinstance(value, (int, float, str)) else list(value)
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
    if "time" in job:
        filt.UpdatePipeline(job["time"])
    else:
        filt.UpdatePipeline()
    info = filt.GetDataInformation()
    seen["type"] = info.GetDataSetTypeAsString()
    seen["cells"] = info.GetNumberOfCells()
    seen["points"] = info.GetNumberOfPoints()
    if filt.GetProperty("Summary") is not None:
        filt.UpdatePropertyInformation()
        seen["summary"] = filt.GetPropertyValue("Summary")
    if job["output"]:
        simple.SaveData(job["output"], proxy=filt)
    result[job["name"]] = seen

json.dump(result, open(sys.argv[2], "w"), indent=1)
