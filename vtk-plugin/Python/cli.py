"""The `samrvis` command: inspect AMR files and write samrvis results from the shell.

Readers are chosen from the path (AMReX plotfile folder, Enzo `.hierarchy`, VTK `.vthb`),
and all levels and arrays are loaded: VTK's AMR readers load only level 0 by default.
"""

import argparse
import os
import sys


def _vtk():
    import vtkmodules.all as vtk  # noqa: F401  (Debian python3-vtk9)

    return vtk


class ProgressBar:
    """Text progress bar on stderr, fed by VTK ProgressEvents."""

    def __init__(self, label, enabled):
        self.label = label
        self.enabled = enabled and sys.stderr.isatty() or os.environ.get("SAMRVIS_PROGRESS") == "1"
        self.last = -1

    def __call__(self, obj, _event):
        if not self.enabled:
            return
        pct = int(round(100 * obj.GetProgress()))
        if pct == self.last:
            return
        self.last = pct
        filled = pct // 5
        sys.stderr.write(f"\r{self.label:<10} [{'#' * filled}{'.' * (20 - filled)}] {pct:3d}%")
        if pct >= 100:
            sys.stderr.write("\n")
        sys.stderr.flush()

    def watch(self, algorithm):
        algorithm.AddObserver("ProgressEvent", self)
        return algorithm


class CliError(Exception):
    pass


def open_reader(path):
    """A VTK AMR reader for `path`, set to read every level and every array."""
    vtk = _vtk()
    if not os.path.exists(path):
        raise CliError(f"{path}: no such file or folder")
    if os.path.isdir(path):
        if not os.path.isfile(os.path.join(path, "Header")):
            raise CliError(f"{path}: a folder, but not an AMReX plotfile (no Header file)")
        reader = vtk.vtkAMReXGridReader()
        reader.SetFileName(path)
    elif path.endswith(".hierarchy"):
        reader = vtk.vtkAMREnzoReader()
        reader.SetFileName(path)
    elif path.endswith((".vthb", ".vth")):
        reader = vtk.vtkXMLUniformGridAMRReader()
        reader.SetFileName(path)
        reader.SetMaximumLevelsToReadByDefault(0)
    else:
        raise CliError(
            f"{path}: unknown format (expected an AMReX plotfile folder, an Enzo .hierarchy or a VTK .vthb)"
        )
    errors = ErrorCatcher().watch(reader)
    reader.UpdateInformation()
    if hasattr(reader, "SetMaxLevel"):
        reader.SetMaxLevel(1 << 20)
    for sel in ("GetCellDataArraySelection", "GetPointDataArraySelection"):
        if hasattr(reader, sel):
            getattr(reader, sel)().EnableAllArrays()
    reader.Update()
    out = reader.GetOutputDataObject(0)
    if errors.messages or out is None or out.GetNumberOfLevels() == 0:
        raise CliError(f"{path}: the VTK reader could not read an AMR hierarchy from it")
    return reader


class ErrorCatcher:
    """Keeps the text of VTK ErrorEvents instead of letting VTK print them."""

    def __init__(self):
        vtk = _vtk()
        self.messages = []

        @vtk.calldata_type(vtk.VTK_STRING)
        def on_error(_obj, _event, message):
            self.messages.append(str(message).strip())

        self.callback = on_error

    def watch(self, obj):
        obj.AddObserver("ErrorEvent", self.callback)
        return self


def run_filter(flt, reader, label, quiet):
    flt.SetInputConnection(reader.GetOutputPort())
    errors = ErrorCatcher().watch(flt)
    ProgressBar(label, not quiet).watch(flt)
    flt.Update()
    if errors.messages:
        # VTK prefixes messages with the source location; the last line is the reason.
        raise CliError(errors.messages[-1].splitlines()[-1])
    return flt


def write_polydata(poly, path):
    vtk = _vtk()
    writer = vtk.vtkXMLPolyDataWriter()
    writer.SetFileName(path)
    writer.SetInputData(poly)
    if writer.Write() != 1:
        raise CliError(f"{path}: could not write the output file")


def render_png(poly, path, array="level", size=(800, 600), wireframe_edges=True):
    """Offscreen picture of a polydata coloured by a cell array."""
    vtk = _vtk()
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputData(poly)
    arr = poly.GetCellData().GetArray(array)
    if arr is not None:
        mapper.SetScalarModeToUseCellFieldData()
        mapper.SelectColorArray(array)
        mapper.SetScalarRange(arr.GetRange())
        lut = vtk.vtkLookupTable()
        lut.SetHueRange(0.66, 0.0)
        lut.Build()
        mapper.SetLookupTable(lut)
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    prop = actor.GetProperty()
    prop.SetOpacity(0.35)
    if wireframe_edges:
        prop.EdgeVisibilityOn()
        prop.SetEdgeColor(0.1, 0.1, 0.1)
    ren = vtk.vtkRenderer()
    ren.SetBackground(1, 1, 1)
    ren.AddActor(actor)
    ren.ResetCamera()
    cam = ren.GetActiveCamera()
    cam.Azimuth(35)
    cam.Elevation(25)
    ren.ResetCameraClippingRange()
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(*size)
    win.AddRenderer(ren)
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()


def cmd_info(args):
    import samrvis

    reader = open_reader(args.file)
    flt = samrvis.vtkSAMRDecomposition()
    run_filter(flt, reader, "decompose", args.quiet)
    print(f"file: {args.file}")
    print(flt.GetSummary(), end="")
    return 0


def cmd_blocks(args):
    import samrvis

    reader = open_reader(args.file)
    flt = samrvis.vtkSAMRDecomposition()
    flt.SetMaxLevel(args.max_level)
    flt.SetLeavesOnly(not args.all_nodes)
    run_filter(flt, reader, "decompose", args.quiet)
    poly = flt.GetOutput()
    write_polydata(poly, args.output)
    if args.png:
        render_png(poly, args.png)
    nblocks = poly.GetNumberOfCells() // 6
    print(f"wrote {args.output}: {nblocks} blocks" + (f", picture {args.png}" if args.png else ""))
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="samrvis", description="Visualise block-structured AMR data.")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("info", help="levels, patches, ratios, arrays and kd leaf blocks per patch")
    p.add_argument("file")
    p.set_defaults(run=cmd_info)

    p = sub.add_parser("blocks", help="write the kd-tree block decomposition as .vtp")
    p.add_argument("file")
    p.add_argument("-o", "--output", required=True, help="output .vtp file")
    p.add_argument("--max-level", type=int, default=-1, help="deepest level (default: all)")
    p.add_argument("--all-nodes", action="store_true", help="also write refined blocks")
    p.add_argument("--png", help="also write a picture of the blocks")
    p.set_defaults(run=cmd_blocks)

    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except CliError as e:
        print(f"samrvis: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
