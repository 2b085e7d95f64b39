"""Run inside the ParaView GUI (paraview --script=...): the AMReX plotfile with ParaView's own
route (Cell Data to Point Data + Contour, per block: cracks at level boundaries) on the left
and SAMR Contour (watertight) on the right, at the same isovalue and camera. Used by
tools/paraview_screenshot.sh for docs/images/paraview_contour.png."""

import os

from paraview.simple import *  # noqa: F401,F403

data = os.environ["SAMRVIS_SHOT_DATA"]
iso = float(os.environ.get("SAMRVIS_SHOT_ISO", "1.0731"))

reader = AMReXBoxLibGridReader(registrationName=os.path.basename(data), FileNames=[data])
reader.Level = 100
reader.CellArrayStatus = ["phi"]
points = CellDatatoPointData(registrationName="CellDatatoPointData", Input=reader)
theirs = Contour(registrationName="Contour (ParaView)", Input=points)
theirs.ContourBy = ["POINTS", "phi"]
theirs.Isosurfaces = [iso]
ours = SAMRContour(registrationName="SAMR Contour", Input=reader)
ours.ContourBy = ["CELLS", "phi"]
ours.Isosurfaces = [iso]
ours.Mode = "Smooth"

layout = GetLayout()
left = GetActiveViewOrCreate("RenderView")
right = CreateView("RenderView")
AssignViewToLayout(view=right, layout=layout, hint=0)
for view, source, title in ((left, theirs, "ParaView Contour"), (right, ours, "SAMR Contour")):
    view.OrientationAxesVisibility = 0
    shown = Show(source, view)
    ColorBy(shown, None)
    shown.DiffuseColor = [0.9, 0.75, 0.35]
    text = Text(registrationName=title, Text=title)
    label = Show(text, view)
    label.FontSize = 14
    label.WindowLocation = "Upper Center"
    Render(view)  # the first render resets the camera: set it after
    view.CameraPosition = [0.72, 0.05, 0.72]
    view.CameraFocalPoint = [0.5, 0.75, 0.3]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraViewAngle = 30
    Render(view)
SetActiveView(right)
SetActiveSource(ours)
