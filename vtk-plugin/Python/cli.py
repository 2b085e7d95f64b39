"""The `samrvis` command: inspect AMR files and write samrvis results from the shell.

Readers are chosen from the path (AMReX plotfile folder, Enzo `.hierarchy`, VTK `.vthb`),
and all levels and arrays are loaded: VTK's AMR readers load only level 0 by default.
"""

import argparse
import math
import os
import sys

from samrvis import guard, precheck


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


class CliError(precheck.InputError):
    pass


_MPI = []  # [controller] once mpi() has set it up under mpirun


def mpi_size():
    """The number of processes mpirun (Open MPI or MPICH) started, from its environment."""
    for var in ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"):
        if os.environ.get(var, "").isdigit():
            return int(os.environ[var])
    return 1


def mpi():
    """VTK's MPI controller, set as the global one, when the command runs under mpirun with
    more than one process (every samrvis filter then works on this process' blocks); else
    None."""
    if mpi_size() <= 1:
        return None
    if not _MPI:
        try:
            from mpi4py import MPI  # noqa: F401  (first: it initialises MPI for VTK's controller)
        except ImportError as e:
            raise CliError(f"running under mpirun needs mpi4py (python3-mpi4py): {e}") from None
        from vtkmodules.vtkParallelCore import vtkMultiProcessController
        from vtkmodules.vtkParallelMPI import vtkMPIController

        controller = vtkMPIController()
        controller.Initialize()
        vtkMultiProcessController.SetGlobalController(controller)
        _MPI.append(controller)
    return _MPI[0]


def gather_polydata(poly, welded):
    """Under mpirun: every process' part of an output, appended on process 0; None elsewhere.
    For a `welded` output (contours, height fields: one point per position) the points that
    coincide exactly, on the faces between the processes' blocks, are merged as the serial
    output has them. Without mpirun: `poly`."""
    controller = mpi()
    if controller is None:
        return poly
    vtk = _vtk()
    rank, size = controller.GetLocalProcessId(), controller.GetNumberOfProcesses()
    tag = 48031
    if rank != 0:
        controller.Send(poly, 0, tag)
        return None
    append = vtk.vtkAppendPolyData()
    append.AddInputData(poly)
    for other in range(1, size):
        part = vtk.vtkPolyData()
        controller.Receive(part, other, tag)
        append.AddInputData(part)
    if not welded:
        append.Update()
        out = vtk.vtkPolyData()
        out.ShallowCopy(append.GetOutput())
        return out
    merge = vtk.vtkStaticCleanPolyData()
    merge.SetInputConnection(append.GetOutputPort())
    merge.ToleranceIsAbsoluteOn()
    merge.SetAbsoluteTolerance(0.0)  # exactly coincident points only
    merge.ConvertPolysToLinesOff()  # and no cell changed
    merge.ConvertLinesToPointsOff()
    merge.ConvertStripsToPolysOff()
    merge.Update()
    out = vtk.vtkPolyData()
    out.ShallowCopy(merge.GetOutput())
    return out


def check_path(path):
    """Fails with a CliError unless `path` exists and is of a format the readers take."""
    if not os.path.exists(path):
        raise CliError(f"{path}: no such file or folder")
    # VTK 9.1's readers crash or loop on corrupted files: check what they will read first.
    precheck.check_input(path)
    if os.path.isdir(path):
        if not os.path.isfile(os.path.join(path, "Header")):
            raise CliError(f"{path}: a folder, but not an AMReX plotfile (no Header file)")
    elif not path.endswith((".hierarchy", ".vthb", ".vth")):
        raise CliError(
            f"{path}: unknown format (expected an AMReX plotfile folder, an Enzo .hierarchy or a VTK .vthb)"
        )


def open_reader(path):
    """A VTK AMR reader for `path`, set to read every level and every array."""
    vtk = _vtk()
    check_path(path)
    with guard.phase("read", path):  # a crash or hang of the reader is named as such
        return _read(vtk, path)


def _read(vtk, path):
    if os.path.isdir(path):
        reader = vtk.vtkAMReXGridReader()
        reader.SetFileName(path)
    elif path.endswith(".hierarchy"):
        reader = vtk.vtkAMREnzoReader()
        reader.SetFileName(path)
    elif path.endswith((".vthb", ".vth")):
        reader = vtk.vtkXMLUniformGridAMRReader()
        reader.SetFileName(path)
        reader.SetMaximumLevelsToReadByDefault(0)
    errors = ErrorCatcher().watch(reader)
    controller = mpi()
    if controller is not None and hasattr(reader, "SetController"):
        reader.SetController(controller)  # each process reads its blocks
    reader.UpdateInformation()
    if hasattr(reader, "SetMaxLevel"):
        reader.SetMaxLevel(1 << 20)
    for sel in ("GetCellDataArraySelection", "GetPointDataArraySelection"):
        if hasattr(reader, sel):
            getattr(reader, sel)().EnableAllArrays()
    if controller is not None and not hasattr(reader, "SetController"):
        reader.UpdatePiece(controller.GetLocalProcessId(), controller.GetNumberOfProcesses(), 0)
    else:
        reader.Update()
    out = reader.GetOutputDataObject(0)
    if errors.messages or out is None or out.GetNumberOfLevels() == 0:
        raise CliError(f"{path}: the VTK reader could not read an AMR hierarchy from it")
    return reader


class ErrorCatcher:
    """Keeps the text of VTK ErrorEvents instead of letting VTK print them, swallows the
    executive's "returned failure for request" dump that follows a failed filter, and prints
    warnings (e.g. an array skipped as malformed) as one line of the command's own."""

    def __init__(self):
        vtk = _vtk()
        self.messages = []

        @vtk.calldata_type(vtk.VTK_STRING)
        def on_error(_obj, _event, message):
            self.messages.append(str(message).strip())

        @vtk.calldata_type(vtk.VTK_STRING)
        def on_warning(_obj, _event, message):
            # VTK prefixes messages with the source location; the last line is the text.
            print(f"samrvis: warning: {str(message).strip().splitlines()[-1]}", file=sys.stderr)

        self.callbacks = (on_error, on_warning, lambda *_: None)

    def watch(self, obj):
        on_error, on_warning, ignore = self.callbacks
        obj.AddObserver("ErrorEvent", on_error)
        obj.AddObserver("WarningEvent", on_warning)
        if hasattr(obj, "GetExecutive"):
            obj.GetExecutive().AddObserver("ErrorEvent", ignore)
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
    # vtkXMLWriter::Write returns 1 even where the file could not be opened.
    if writer.Write() != 1 or writer.GetErrorCode() != 0 or not os.path.isfile(path):
        raise CliError(f"{path}: could not write the output file")


def write_picture(ren, path, size, legend=None):
    """Renders `ren` (and the `legend` renderer beside it, if any) offscreen and writes it as
    a PNG."""
    vtk = _vtk()
    ren.ResetCameraClippingRange()
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(*size)
    win.AddRenderer(ren)
    if legend is not None:
        win.AddRenderer(legend)
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    if writer.GetErrorCode() != 0 or not os.path.isfile(path):
        raise CliError(f"{path}: could not write the picture")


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
    write_picture(ren, path, size)


def use_log_scale(lo, hi, requested):
    """Whether a colour scale over [lo, hi] is logarithmic: as `requested` (True: --log, False:
    --linear), else automatically for positive values spanning more than 3 decades. A log
    scale needs positive values."""
    positive = lo > 0 and hi > lo
    if requested is None:
        return positive and hi / lo > 1e3
    if requested and not positive:
        raise CliError(f"--log needs positive values; the range is {lo:g} .. {hi:g}")
    return requested


def scale_choice(args):
    """--log / --linear as use_log_scale's `requested` (None: automatic)."""
    if getattr(args, "log", False):
        return True
    if getattr(args, "linear", False):
        return False
    return None


def _label_format(lo, hi, log):
    if log or max(abs(lo), abs(hi)) >= 1e4 or 0 < max(abs(lo), abs(hi)) < 1e-2:
        return "%.2g"
    return "%.3g"


def scalar_bar(lut, title, log=False, integers=False):
    """A vertical colour legend for `lut`, at the right edge of the picture."""
    vtk = _vtk()
    bar = vtk.vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle(title)
    bar.SetOrientationToVertical()
    bar.GetPositionCoordinate().SetCoordinateSystemToNormalizedViewport()
    bar.GetPositionCoordinate().SetValue(0.1, 0.08)
    bar.SetWidth(0.85)
    bar.SetHeight(0.84)
    bar.SetBarRatio(0.3)
    lo, hi = lut.GetTableRange()
    if integers:
        # One swatch per value of the indexed table, named by its annotation.
        bar.SetNumberOfLabels(0)
        tprop = bar.GetAnnotationTextProperty()
        tprop.SetColor(0.1, 0.1, 0.1)
        tprop.ShadowOff()
        tprop.ItalicOff()
        tprop.SetFontSize(14)
        bar.AnnotationTextScalingOff()
        bar.GetPositionCoordinate().SetValue(0.45, 0.08)
        bar.SetWidth(0.5)
    else:
        bar.SetNumberOfLabels(5)
        bar.SetLabelFormat(_label_format(lo, hi, log))
    for tprop in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
        tprop.SetColor(0.1, 0.1, 0.1)
        tprop.ShadowOff()
        tprop.ItalicOff()
        tprop.BoldOff()
    bar.UnconstrainedFontSizeOn()
    bar.GetTitleTextProperty().SetFontSize(15)
    bar.GetLabelTextProperty().SetFontSize(13)
    return bar


def legend_renderer(bar):
    """A renderer for the right-hand strip of the picture that holds `bar`."""
    vtk = _vtk()
    legend = vtk.vtkRenderer()
    legend.SetBackground(1, 1, 1)
    legend.SetViewport(LEGEND_LEFT, 0.0, 1.0, 1.0)
    legend.AddActor2D(bar)
    return legend


# Where the legend strip of a picture begins (normalised width).
LEGEND_LEFT = 0.82


def render_coloured(poly, path, array, view_normal=None, size=(800, 600), log=None, bar=True):
    """Offscreen picture of a polydata coloured by `array` (point or cell data) through a
    vtkLookupTable over its range, with a scalar bar (unless `bar` is false). The scale is
    logarithmic as use_log_scale(range, `log`) says; an integer array `level` gets one colour
    per level. With `view_normal` the camera looks along -view_normal; otherwise it looks
    obliquely at the data."""
    vtk = _vtk()
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputData(poly)
    arr = poly.GetPointData().GetArray(array) if array else None
    if arr is not None:
        mapper.SetScalarModeToUsePointFieldData()
    elif array:
        arr = poly.GetCellData().GetArray(array)
        if arr is not None:
            mapper.SetScalarModeToUseCellFieldData()
    ren = vtk.vtkRenderer()
    ren.SetBackground(1, 1, 1)
    legend = None
    if arr is not None:
        mapper.SelectColorArray(array)
        lo, hi = arr.GetRange()
        integers = array == "level" and arr.GetDataType() in (vtk.VTK_INT, vtk.VTK_UNSIGNED_INT)
        logscale = not integers and use_log_scale(lo, hi, log)
        lut = vtk.vtkLookupTable()
        lut.SetHueRange(0.66, 0.0)
        if integers:
            # Indexed: one colour per value, each annotated (the legend lists them).
            lut.SetNumberOfTableValues(int(hi - lo + 1))
            lut.IndexedLookupOn()
            for v in range(int(lo), int(hi) + 1):
                lut.SetAnnotation(vtk.vtkVariant(v), str(v))
        elif logscale:
            lut.SetScaleToLog10()
        lut.SetTableRange(lo, hi if hi > lo else lo + 1.0)
        lut.Build()
        mapper.SetLookupTable(lut)
        mapper.UseLookupTableScalarRangeOn()
        mapper.ScalarVisibilityOn()
        if bar:
            legend = legend_renderer(scalar_bar(lut, array + (" (log)" if logscale else ""), logscale, integers))
            ren.SetViewport(0.0, 0.0, LEGEND_LEFT, 1.0)
    else:
        mapper.ScalarVisibilityOff()
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    ren.AddActor(actor)
    ren.ResetCamera()
    cam = ren.GetActiveCamera()
    if view_normal is not None:
        n = list(view_normal)
        norm = sum(x * x for x in n) ** 0.5 or 1.0
        n = [x / norm for x in n]
        focal = cam.GetFocalPoint()
        dist = cam.GetDistance()
        cam.SetPosition(*[focal[a] + dist * n[a] for a in range(3)])
        up = (0.0, 0.0, 1.0) if abs(n[2]) < 0.9 else (0.0, 1.0, 0.0)
        cam.SetViewUp(*up)
        cam.OrthogonalizeViewUp()
        ren.ResetCamera()
    else:
        cam.Azimuth(35)
        cam.Elevation(25)
    write_picture(ren, path, size, legend)


def _select_array(vtk, flt, amr, name):
    """Input array 0 of `flt` by name: cell data if the name is a cell array of `amr`'s first
    block, else point data."""
    if not name:
        return
    assoc = vtk.vtkDataObject.FIELD_ASSOCIATION_CELLS
    block = amr.GetDataSet(0, 0) if amr is not None and amr.GetNumberOfLevels() else None
    if block is not None and block.GetCellData().GetArray(name) is None:
        if block.GetPointData().GetArray(name) is not None:
            assoc = vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS
    flt.SetInputArrayToProcess(0, 0, 0, assoc, name)


def _shown_array(poly, requested):
    """The data array of the output to colour by: the requested one, or the one that is not
    `level` / `patch_id`."""
    if requested:
        return requested
    for attrs in (poly.GetPointData(), poly.GetCellData()):
        for i in range(attrs.GetNumberOfArrays()):
            name = attrs.GetArrayName(i)
            if name not in ("level", "patch_id"):
                return name
    return "level"


def run_polydata_command(args, flt, label, noun, picture, welded=True):
    """What the commands writing a vtkPolyData share: read the file, pick the array and the
    deepest level, run `flt`, write the .vtp and, with --png, `picture(poly, path)`. Under
    mpirun, process 0 gathers the parts (`welded`: as gather_polydata) and writes."""
    reader = open_reader(args.file)
    flt.SetMaxLevel(args.max_level)
    _select_array(_vtk(), flt, reader.GetOutputDataObject(0), args.array)
    run_filter(flt, reader, label, args.quiet or mpi_size() > 1)
    poly = gather_polydata(flt.GetOutput(), welded)
    if poly is None:
        return 0  # under mpirun, process 0 writes
    write_polydata(poly, args.output)
    if args.png:
        picture(poly, args.png)
    print(
        f"wrote {args.output}: {poly.GetNumberOfCells()} {noun}"
        + (f", picture {args.png}" if args.png else "")
    )
    return 0


def cmd_slice(args):
    import samrvis

    flt = samrvis.vtkSAMRSlice()
    if args.origin is not None:
        flt.SetOrigin(*args.origin)  # turns UseDomainCentre off
    flt.SetNormal(*args.normal)
    return run_polydata_command(
        args, flt, "slice", "polygons",
        lambda poly, png: render_coloured(poly, png, _shown_array(poly, args.array), view_normal=args.normal,
                                          log=scale_choice(args), bar=not args.no_scalar_bar),
        welded=False,  # every block's polygons have their own points
    )


def cmd_height(args):
    import samrvis

    flt = samrvis.vtkSAMRHeightField()
    flt.SetAxis(args.axis)
    if args.position is not None:
        flt.SetPosition(args.position)  # turns UseDomainCentre off
    flt.SetScaleFactor(args.scale)
    # Obliquely from above the slice, so that the heights show.
    view = [0.9, -1.2, 0.9]
    view[args.axis] = 1.0
    return run_polydata_command(
        args, flt, "height", "triangles",
        lambda poly, png: render_coloured(poly, png, _shown_array(poly, args.array), view_normal=view,
                                          log=scale_choice(args), bar=not args.no_scalar_bar),
    )


def cmd_contour(args):
    import samrvis

    flt = samrvis.vtkSAMRContour()
    for i, v in enumerate(args.iso):
        flt.SetValue(i, v)
    if args.smooth:
        flt.SetModeToSmooth()
    flt.SetReduction(not args.no_reduction)
    return run_polydata_command(
        args, flt, "contour", "triangles",
        lambda poly, png: render_coloured(poly, png, "level", bar=not args.no_scalar_bar)
    )


# The default transfer function: (fraction of the range, colour, opacity per unit distance).
# Transparent at the low end, ramping through saturated colours to opaque at the high end.
DEFAULT_TF = [
    (0.0, (0.23, 0.30, 0.75), 0.0),
    (0.25, (0.10, 0.60, 0.85), 0.08),
    (0.5, (0.30, 0.75, 0.30), 0.25),
    (0.75, (0.95, 0.55, 0.10), 0.6),
    (1.0, (0.75, 0.05, 0.10), 1.0),
]


def parse_tf(spec, lo, hi):
    """Transfer function points `v:r,g,b,a` (value, colour, opacity per unit distance); the
    default (DEFAULT_TF) ramps from transparent blue at the low end to opaque red at the high
    end of [lo, hi]."""
    if not spec:
        return [(lo + t * (hi - lo), (*c, a)) for t, c, a in DEFAULT_TF]
    points = []
    for item in spec:
        try:
            v, rgba = item.split(":")
            c = tuple(float(x) for x in rgba.split(","))
            if len(c) != 4 or not all(math.isfinite(x) for x in (float(v), *c)):
                raise ValueError
            points.append((float(v), c))
        except ValueError:
            raise CliError(f"transfer function point '{item}' is not VALUE:R,G,B,A") from None
    return sorted(points)


def cmd_render(args):
    if is_volume_file(args.file):
        return render_volume_file(args)
    reader = open_reader(args.file)
    where = render_picture(reader, args, args.output, progress=not args.quiet)
    print(f"wrote {args.output}: {args.size[0]}x{args.size[1]}, {where}")
    return 0


# Uniform volumes (thesis 4.4): read as vtkImageData, covered by a sparse AMR hierarchy.
VOLUME_READERS = {
    ".vti": "vtkXMLImageDataReader",
    ".mha": "vtkMetaImageReader",
    ".mhd": "vtkMetaImageReader",
    ".vtk": "vtkStructuredPointsReader",
    ".nrrd": "vtkNrrdReader",
    ".nhdr": "vtkNrrdReader",
}


def is_volume_file(path):
    return os.path.splitext(path)[1].lower() in VOLUME_READERS


def open_volume(path):
    """A reader of the uniform volume `path` (.vti, .mha/.mhd, legacy .vtk, .nrrd), updated;
    its output is a vtkImageData with at least one array."""
    vtk = _vtk()
    if not os.path.isfile(path):
        raise CliError(f"{path}: no such file")
    if os.path.getsize(path) == 0:
        raise CliError(f"{path}: the file is empty")
    reader = getattr(vtk, VOLUME_READERS[os.path.splitext(path)[1].lower()])()
    reader.SetFileName(path)
    errors = ErrorCatcher().watch(reader)
    with guard.phase("read", path):
        reader.Update()
    image = reader.GetOutputDataObject(0)
    if errors.messages or image is None or not image.IsA("vtkImageData"):
        raise CliError(f"{path}: the VTK reader could not read a uniform volume from it")
    if image.GetPointData().GetNumberOfArrays() + image.GetCellData().GetNumberOfArrays() == 0:
        raise CliError(f"{path}: the volume holds no arrays")
    return reader


def _volume_array(image, name):
    """(association, array) of `name` in `image` (point data first), or of its active
    scalars (point, then cell) when `name` is None."""
    vtk = _vtk()
    pd, cd = image.GetPointData(), image.GetCellData()
    if name is None:
        for assoc, data in ((vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS, pd),
                            (vtk.vtkDataObject.FIELD_ASSOCIATION_CELLS, cd)):
            a = data.GetScalars() or (data.GetArray(0) if data.GetNumberOfArrays() else None)
            if a is not None:
                return assoc, a
    for assoc, data in ((vtk.vtkDataObject.FIELD_ASSOCIATION_POINTS, pd),
                        (vtk.vtkDataObject.FIELD_ASSOCIATION_CELLS, cd)):
        if data.GetArray(name) is not None:
            return assoc, data.GetArray(name)
    names = [data.GetArrayName(i) for data in (pd, cd) for i in range(data.GetNumberOfArrays())]
    raise CliError(f"unknown array '{name}' (available: {', '.join(names) or 'none'})")


def sparse_of(reader, args, opacity=None, unit_distance=1.0, levels=0):
    """A vtkSAMRSparseVolume over `reader`'s volume for the array of `args`, with the
    relevance of `args` (labels, or `opacity` per `unit_distance` with --threshold)."""
    import samrvis

    image = reader.GetOutputDataObject(0)
    assoc, array = _volume_array(image, args.array)
    if array.GetNumberOfComponents() != 1:
        raise CliError(f"array '{array.GetName()}' has {array.GetNumberOfComponents()} components; "
                       "a sparse volume needs a scalar array")
    sparse = samrvis.vtkSAMRSparseVolume()
    sparse.SetInputConnection(reader.GetOutputPort())
    sparse.SetInputArrayToProcess(0, 0, 0, assoc, array.GetName())
    if getattr(args, "labels", None):
        for label in args.labels:
            sparse.AddLabel(label)
    else:
        sparse.SetScalarOpacity(opacity)
        sparse.SetScalarOpacityUnitDistance(unit_distance)
    sparse.SetOpacityThreshold(args.threshold)
    if getattr(args, "octree", False):
        sparse.SetMethodToOctree()
        sparse.SetOctreeLeafSize(args.leaf)
        sparse.SetOctreeFillRatio(args.fill)
    sparse.SetSubsamplingFactor(getattr(args, "factor", 2))
    sparse.SetNumberOfLevels(levels or getattr(args, "levels", 0))
    sparse.SetEfficiency(getattr(args, "efficiency", 0.85))
    sparse.SetMinimumExtent(getattr(args, "min_extent", 8))
    return sparse


def _volume_tf(image, array, args):
    """The opacity function and unit distance of the render options in `args` over the
    range of `array` (as render_picture builds them), and that range."""
    vtk = _vtk()
    lo, hi = args.range or array.GetRange(0)
    if not hi > lo:
        hi = lo + 1.0
    opacity = vtk.vtkPiecewiseFunction()
    for v, (_r, _g, _b, a) in parse_tf(getattr(args, "tf", None), lo, hi):
        opacity.AddPoint(v, a)
    bounds = image.GetBounds()
    diag = sum((bounds[2 * a + 1] - bounds[2 * a]) ** 2 for a in range(3)) ** 0.5
    return opacity, (getattr(args, "unit_distance", 0.0) or diag / 20.0), (lo, hi)


def _update_sparse(sparse, quiet):
    errors = ErrorCatcher().watch(sparse)
    ProgressBar("sparse", not quiet).watch(sparse)
    sparse.Update()
    if errors.messages:
        raise CliError(errors.messages[-1].splitlines()[-1])


def cover_summary(sparse):
    """One line on what the cover of an updated vtkSAMRSparseVolume holds."""
    amr = sparse.GetOutputDataObject(0)
    cells, covered = sparse.GetVolumeCells(), sparse.GetCoveredCells()
    relevant, enclosed = sparse.GetRelevantCells(), sparse.GetEnclosedRelevantCells()
    patches = sum(amr.GetNumberOfDataSets(l) for l in range(amr.GetNumberOfLevels()))
    return (f"{sparse.GetNumberOfBricks()} bricks covering {100.0 * covered / max(cells, 1):.2f} % of "
            f"the volume, {enclosed} of {relevant} relevant cells enclosed; {amr.GetNumberOfLevels()} "
            f"levels, {patches} patches, {sparse.GetHierarchyBytes() / 2**20:.1f} MiB of samples "
            f"(volume {sparse.GetVolumeBytes() / 2**20:.1f} MiB)")


def render_volume_file(args):
    """samrvis render on a uniform volume: through its sparse hierarchy (--no-sparse: the
    full grid as one block)."""
    if args.log:
        raise CliError("--log is not available for uniform volumes (their values are rendered "
                       "linearly)")
    args.linear = True
    reader = open_volume(args.file)
    image = reader.GetOutputDataObject(0)
    _assoc, array = _volume_array(image, args.array)
    opacity, unit, value_range = _volume_tf(image, array, args)
    args.unit_distance = unit
    args.array = array.GetName()
    sparse = sparse_of(reader, args, opacity, unit, levels=1 if args.no_sparse else 0)
    _update_sparse(sparse, args.quiet)
    where = render_picture(sparse, args, args.output, value_range=value_range,
                           progress=not args.quiet)
    what = "full grid" if args.no_sparse else cover_summary(sparse)
    print(f"wrote {args.output}: {args.size[0]}x{args.size[1]}, {where}; {what}")
    return 0


def cmd_sparse(args):
    vtk = _vtk()
    reader = open_volume(args.file)
    image = reader.GetOutputDataObject(0)
    _assoc, array = _volume_array(image, args.array)
    opacity, unit, _range = _volume_tf(image, array, args)
    sparse = sparse_of(reader, args, opacity, unit)
    _update_sparse(sparse, args.quiet)
    amr = sparse.GetOutputDataObject(0)
    writer = vtk.vtkXMLUniformGridAMRWriter()
    writer.SetFileName(args.output)
    writer.SetInputData(amr)
    if not writer.Write() or writer.GetErrorCode() != 0 or not os.path.isfile(args.output):
        raise CliError(f"{args.output}: could not write the hierarchy")
    method = "octree" if args.octree else "AMR"
    print(f"wrote {args.output} ({method}): {cover_summary(sparse)}")
    return 0


def render_picture(source, args, output, value_range=None, progress=False):
    """Volume-renders the AMR output of `source` (updated) with the render options in `args`
    to the PNG `output`; `value_range` overrides the array's range (an animation keeps one).
    Returns where it rendered ("on the GPU" or the number of samples)."""
    import samrvis

    vtk = _vtk()
    reader = source
    amr = reader.GetOutputDataObject(0)
    mapper = samrvis.vtkSAMRVolumeMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    if args.array:
        mapper.SelectScalarArray(args.array)
    mapper.SetMaxLevel(args.max_level)
    mapper.SetLODPixelThreshold(args.lod_pixels)
    mapper.SetSampleDistance(args.sample_distance)
    mapper.SetAdaptive(args.adaptive)
    mapper.SetTolerance(args.tolerance)
    mapper.SetUseGPU(args.gpu)
    mapper.SetEmptySpaceSkipping(not args.no_skip)
    # The colour range of the array the mapper renders (named, or the mapper's default).
    array = mapper.GetArrayToRender()
    lo, hi = args.range or value_range or _array_range(amr, array)
    logscale = use_log_scale(lo, hi, scale_choice(args))
    to_tf = None  # value -> transfer-function coordinate, where they differ
    if logscale and not args.tf:
        # The default transfer function spread evenly in log10 of the value: render log10 of
        # the array (the mapper's transfer-function table is linear in what it renders).
        logs = log10_of(reader, amr, array)  # kept: a port does not keep its algorithm alive
        mapper.SetInputConnection(logs.GetOutputPort())
        mapper.SelectScalarArray(f"log10({array})")
        to_tf = math.log10
    tf_lo, tf_hi = (lo, hi) if to_tf is None else (to_tf(lo), to_tf(hi))
    colour = vtk.vtkColorTransferFunction()
    opacity = vtk.vtkPiecewiseFunction()
    for v, (r, g, b, a) in parse_tf(args.tf, tf_lo, tf_hi):
        colour.AddRGBPoint(v, r, g, b)
        opacity.AddPoint(v, a)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    if args.smooth:
        prop.SetInterpolationTypeToLinear()
    bounds = [0.0] * 6
    amr.GetBounds(bounds)
    diag = sum((bounds[2 * a + 1] - bounds[2 * a]) ** 2 for a in range(3)) ** 0.5
    precheck.check_steps(args.sample_distance, diag)
    prop.SetScalarOpacityUnitDistance(args.unit_distance or diag / 20.0)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    ren = vtk.vtkRenderer()
    ren.AddVolume(volume)
    cam = ren.GetActiveCamera()
    cam.SetParallelProjection(args.parallel)
    if args.camera:
        if len(args.camera) not in (6, 9):
            raise CliError("--camera takes 6 numbers (position, focal point) or 9 (and view up), "
                           f"not {len(args.camera)}")
        cam.SetPosition(args.camera[0:3])
        cam.SetFocalPoint(args.camera[3:6])
        if len(args.camera) == 9:
            cam.SetViewUp(args.camera[6:9])
        if args.parallel:
            # The parallel scale that shows the whole domain; the camera goes back where it
            # was put (the ray caster reads no clipping range).
            ren.ResetCamera()
            cam.SetPosition(args.camera[0:3])
            cam.SetFocalPoint(args.camera[3:6])
        turn = (0.0, 0.0)
    else:
        ren.ResetCamera()
        turn = (30.0, 20.0)
    cam.Azimuth(turn[0] if args.azimuth is None else args.azimuth)
    cam.Elevation(turn[1] if args.elevation is None else args.elevation)
    cam.OrthogonalizeViewUp()
    cam.Zoom(args.zoom)
    errors = ErrorCatcher().watch(mapper)
    ProgressBar("render", progress).watch(mapper)
    image = vtk.vtkImageData()
    ok = mapper.RenderImage(cam, volume, args.size[0], args.size[1], image)
    if not ok or errors.messages:
        raise CliError(errors.messages[-1].splitlines()[-1] if errors.messages else "rendering failed")
    picture = composite_over(image, [int(255 * c) for c in args.background])
    if not args.no_scalar_bar:
        draw_colour_bar(picture, colour, lo, hi, logscale, array, to_tf, args.background)
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(output)
    writer.SetInputData(picture)
    writer.Write()
    if writer.GetErrorCode() != 0 or not os.path.isfile(output):
        raise CliError(f"{output}: could not write the picture")
    return "on the GPU" if mapper.GetLastFrameOnGPU() else f"{mapper.GetLastEvaluations()} samples"


def composite_over(image, bg):
    """The RGBA vtkImageData `image` composited over the RGB colour `bg` (0..255) by
    vtkImageBlend: an RGB unsigned-char image, rgb * a + bg * (1 - a) per pixel (exact where
    a is 0 or 1, within 1/255 elsewhere), with no per-pixel Python."""
    vtk = _vtk()
    w, h, _ = image.GetDimensions()
    back = vtk.vtkImageData()
    back.SetDimensions(w, h, 1)
    back.AllocateScalars(vtk.VTK_UNSIGNED_CHAR, 3)
    colour = back.GetPointData().GetScalars()
    for c in range(3):
        colour.FillComponent(c, bg[c])
    blend = vtk.vtkImageBlend()
    blend.AddInputData(back)
    blend.AddInputData(image)
    blend.SetOpacity(1, 1.0)
    blend.Update()
    picture = vtk.vtkImageData()
    picture.ShallowCopy(blend.GetOutput())
    return picture


def log10_of(reader, amr, name):
    """A vtkArrayCalculator adding log10 of array `name` (cell data if it is a cell array of
    `amr`'s first block, else point data) as `log10(name)` to the reader's output."""
    vtk = _vtk()
    calc = vtk.vtkArrayCalculator()
    calc.SetInputConnection(reader.GetOutputPort())
    block = amr.GetDataSet(0, 0)
    if block is not None and block.GetCellData().GetArray(name) is None:
        calc.SetAttributeTypeToPointData()
    else:
        calc.SetAttributeTypeToCellData()
    calc.AddScalarVariable("v", name, 0)  # any array name, even one the parser cannot read
    calc.SetFunction("log10(v)")
    calc.SetResultArrayName(f"log10({name})")
    calc.SetResultArrayType(vtk.VTK_DOUBLE)
    ErrorCatcher().watch(calc)
    calc.Update()
    return calc


def _array_range(amr, name):
    """Range of the cell or point array `name` over all blocks."""
    lo, hi = float("inf"), float("-inf")
    for level in range(amr.GetNumberOfLevels()):
        for i in range(amr.GetNumberOfDataSets(level)):
            g = amr.GetDataSet(level, i)
            if g is None or not name:
                continue
            for attrs in (g.GetCellData(), g.GetPointData()):
                arr = attrs.GetArray(name)
                if arr is not None:
                    r = arr.GetRange()
                    lo, hi = min(lo, r[0]), max(hi, r[1])
                    break
    if not hi >= lo:
        raise CliError(f"no array {name or ''} to render")
    return (lo, hi if hi > lo else lo + 1.0)


def key_frame_series(paths, times=None):
    """A vtkSAMRSeriesReader over the key frames `paths` (checked as open_reader checks a
    file), at `times` or at the times the files store; returns it and the times."""
    import samrvis

    vtk = _vtk()
    series = samrvis.vtkSAMRSeriesReader()
    for i, path in enumerate(paths):
        check_path(path)
        if times:
            series.AddFileName(path, float(times[i]))
        else:
            series.AddFileName(path)
    errors = ErrorCatcher().watch(series)
    # The readers open every key frame here (levels, boxes, times): a crash or a hang of
    # theirs is named as such.
    with guard.phase("read", ", ".join(paths)):
        series.UpdateInformation()
    if errors.messages:
        raise CliError(errors.messages[-1].splitlines()[-1])
    info = series.GetOutputInformation(0)
    return series, list(info.Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS()))


def _key_frames(args):
    if args.times and len(args.times) != len(args.files):
        raise CliError(f"--times gives {len(args.times)} times for {len(args.files)} files")
    return key_frame_series(args.files, args.times)


def _temporal_interpolator(args, series):
    import samrvis

    interp = samrvis.vtkSAMRTemporalInterpolator()
    interp.SetInputConnection(series.GetOutputPort())
    method = {"linear": interp.LINEAR, "hermite": interp.HERMITE, "flux": interp.FLUX}[args.method]
    interp.SetInterpolationMethod(method)
    if args.method == "flux":
        if not args.density or not args.velocity:
            raise CliError("--method flux needs --density NAME and --velocity VX VY VZ")
    if args.density:
        interp.SetDensityArray(args.density)
    if args.velocity:
        interp.SetVelocityArrays(*args.velocity)
    return interp


def cmd_interpolate(args):
    vtk = _vtk()
    if len(args.files) not in (2, 4):
        raise CliError(f"give 2 or 4 key frames, not {len(args.files)}")
    series, times = _key_frames(args)
    if args.method == "hermite" and len(args.files) != 4:
        raise CliError("--method hermite needs 4 key frames (Catmull-Rom derivatives)")
    lo, hi = (times[1], times[2]) if len(times) == 4 else (times[0], times[1])
    if not lo <= args.time <= hi:
        raise CliError(f"--time {args.time} lies outside the key frames' interval [{lo}, {hi}]")
    interp = _temporal_interpolator(args, series)
    errors = ErrorCatcher().watch(interp)
    ProgressBar("interpolate", not args.quiet).watch(interp)
    interp.UpdateTimeStep(args.time)
    if errors.messages:
        raise CliError(errors.messages[-1].splitlines()[-1])
    amr = interp.GetOutputDataObject(0)
    if args.array:
        _keep_array(amr, args.array)
    writer = vtk.vtkXMLUniformGridAMRWriter()
    writer.SetFileName(args.output)
    writer.SetInputData(amr)
    if not writer.Write() or writer.GetErrorCode() != 0 or not os.path.isfile(args.output):
        raise CliError(f"{args.output}: could not write the hierarchy")
    blocks = sum(amr.GetNumberOfDataSets(l) for l in range(amr.GetNumberOfLevels()))
    print(f"wrote {args.output}: time {args.time}, {amr.GetNumberOfLevels()} levels, {blocks} blocks "
          f"({args.method})")
    return 0


class _Fraction:
    """A progress value for ProgressBar outside a VTK algorithm."""

    def __init__(self):
        self.value = 0.0

    def GetProgress(self):
        return self.value


def contour_of(source, args):
    """The vtkSAMRContour surface of `source`'s output at args.iso (as `samrvis contour`)."""
    import samrvis

    flt = samrvis.vtkSAMRContour()
    for i, v in enumerate(args.iso):
        flt.SetValue(i, v)
    if args.smooth:
        flt.SetModeToSmooth()
    _select_array(_vtk(), flt, source.GetOutputDataObject(0), args.array)
    run_filter(flt, source, "contour", True)
    return flt.GetOutput()


def animation_times(times, between):
    """The key frame times with `between` evenly spaced times inside each interval."""
    out = []
    for a, b in zip(times, times[1:]):
        out.extend(a + (b - a) * j / (between + 1) for j in range(between + 1))
    return out + [times[-1]]


def cmd_animate(args):
    vtk = _vtk()
    if len(args.files) < 2:
        raise CliError(f"give at least 2 key frames, not {len(args.files)}")
    if args.frames_between < 0:
        raise CliError(f"--frames-between must be ≥ 0, not {args.frames_between}")
    if args.method == "hermite" and len(args.files) < 3:
        raise CliError("--method hermite needs at least 3 key frames (Catmull-Rom derivatives)")
    if os.path.exists(args.output) and not os.path.isdir(args.output):
        raise CliError(f"{args.output}: exists and is not a folder")
    series, times = _key_frames(args)
    interp = _temporal_interpolator(args, series)
    os.makedirs(args.output, exist_ok=True)
    errors = ErrorCatcher().watch(interp)
    # One colour range for the whole animation: that of the key frames together.
    value_range = None
    if not args.range and not args.iso:
        import samrvis

        lo, hi = float("inf"), float("-inf")
        for t in times:
            series.UpdateTimeStep(t)
            probe = samrvis.vtkSAMRVolumeMapper()
            probe.SetInputConnection(series.GetOutputPort())
            if args.array:
                probe.SelectScalarArray(args.array)
            r = _array_range(series.GetOutputDataObject(0), probe.GetArrayToRender())
            lo, hi = min(lo, r[0]), max(hi, r[1])
        value_range = (lo, hi)
    frames = animation_times(times, args.frames_between)
    done = _Fraction()
    bar = ProgressBar("animate", not args.quiet)
    for k, t in enumerate(frames):
        interp.UpdateTimeStep(t)
        if errors.messages:
            raise CliError(errors.messages[-1].splitlines()[-1])
        frame = vtk.vtkTrivialProducer()
        amr = vtk.vtkOverlappingAMR()
        amr.ShallowCopy(interp.GetOutputDataObject(0))
        frame.SetOutput(amr)
        path = os.path.join(args.output, f"frame_{k:04d}.png")
        if args.iso:
            render_coloured(contour_of(frame, args), path, "level", size=tuple(args.size),
                            bar=not args.no_scalar_bar)
        else:
            render_picture(frame, args, path, value_range)
        done.value = (k + 1) / len(frames)
        bar(done, None)
    print(f"wrote {len(frames)} frames to {args.output} (times {frames[0]:g} .. {frames[-1]:g}, "
          f"{args.method})")
    return 0


def _keep_array(amr, name):
    """Drops every array but `name` (and VTK's blanking) from the blocks of `amr`."""
    found = False
    for level in range(amr.GetNumberOfLevels()):
        for i in range(amr.GetNumberOfDataSets(level)):
            g = amr.GetDataSet(level, i)
            for attrs in (g.GetCellData(), g.GetPointData()):
                for k in reversed(range(attrs.GetNumberOfArrays())):
                    n = attrs.GetArrayName(k)
                    if n == name:
                        found = True
                    elif n != "vtkGhostType":
                        attrs.RemoveArray(k)
    if not found:
        raise CliError(f"no array named '{name}' in the interpolated hierarchy")


def _paste_text(picture, text, x, y, size, anchor_right=False, colour=(0.1, 0.1, 0.1)):
    """Blends `text` in `colour` into the RGB `picture` with its lower left corner at (x, y),
    or its lower right corner with `anchor_right`. Needs no window (FreeType alone)."""
    vtk = _vtk()
    tprop = vtk.vtkTextProperty()
    tprop.SetFontSize(size)
    tprop.SetColor(*colour)
    image = vtk.vtkImageData()
    dims = [0, 0]
    if not vtk.vtkTextRenderer.GetInstance().RenderString(tprop, text, image, dims, 72):
        return
    w, h = picture.GetDimensions()[:2]
    tw, th = image.GetDimensions()[:2]
    if anchor_right:
        x -= dims[0]
    src = image.GetPointData().GetScalars()
    dst = picture.GetPointData().GetScalars()
    for ty in range(th):
        py = y + ty
        if not 0 <= py < h:
            continue
        for tx in range(tw):
            px = x + tx
            if not 0 <= px < w:
                continue
            r, g, b, a = src.GetTuple4(ty * tw + tx)
            if a <= 0:
                continue
            k = py * w + px
            bg = dst.GetTuple3(k)
            t = a / 255.0
            dst.SetTuple3(k, *(round(c * t + d * (1 - t)) for c, d in zip((r, g, b), bg)))


def draw_colour_bar(picture, colour, lo, hi, log, title, to_tf=None, background=(1.0, 1.0, 1.0)):
    """Draws the colour legend of `colour` over [lo, hi] (log10 spacing with `log`) at the
    right edge of the RGB `picture`, with the range's end and middle values as labels where
    the picture is big enough for them. `colour` is looked up at to_tf(value) if given; the
    labels are dark on a light `background`, light on a dark one."""
    w, h = picture.GetDimensions()[:2]
    if w < 24 or h < 24:
        return
    bw = max(4, w // 40)
    x1 = w - max(4, w // 30) - 1
    x0 = x1 - bw
    y0, y1 = int(0.12 * h), int(0.82 * h)
    dst = picture.GetPointData().GetScalars()
    rgb = [0.0, 0.0, 0.0]

    def value(t):
        return lo * (hi / lo) ** t if log else lo + t * (hi - lo)

    for y in range(y0, y1 + 1):
        t = (y - y0) / max(1, y1 - y0)
        colour.GetColor(value(t) if to_tf is None else to_tf(value(t)), rgb)
        for x in range(x0, x1 + 1):
            edge = x in (x0, x1) or y in (y0, y1)
            dst.SetTuple3(y * w + x, *((40, 40, 40) if edge else (round(255 * c) for c in rgb)))
    if h < 120:
        return
    size = max(10, min(16, h // 30))
    fmt = _label_format(lo, hi, log)
    ink = (0.1, 0.1, 0.1) if sum(background) > 1.5 else (0.9, 0.9, 0.9)
    for t in (0.0, 0.5, 1.0):
        y = y0 + round(t * (y1 - y0)) - size // 2
        _paste_text(picture, fmt % value(t), x0 - 4, y, size, anchor_right=True, colour=ink)
    if title:
        _paste_text(picture, title + (" (log)" if log else ""), x1, y1 + size // 2 + 4, size,
                    anchor_right=True, colour=ink)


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
    run_filter(flt, reader, "decompose", args.quiet or mpi_size() > 1)
    # Under mpirun each process outputs its own blocks; process 0 appends them and writes
    # (the blocks are disjoint boxes, no point to merge).
    poly = gather_polydata(flt.GetOutput(), welded=False)
    if poly is None:
        return 0
    write_polydata(poly, args.output)
    if args.png:
        render_png(poly, args.png)
    nblocks = poly.GetNumberOfCells() // 6
    print(f"wrote {args.output}: {nblocks} blocks" + (f", picture {args.png}" if args.png else ""))
    return 0


def add_picture_options(p, log=True):
    """The options of a command's pictures: the colour scale and the legend."""
    if log:
        scale = p.add_mutually_exclusive_group()
        scale.add_argument("--log", action="store_true",
                           help="logarithmic colour scale (default: automatic, for positive values "
                                "spanning more than 3 decades)")
        scale.add_argument("--linear", action="store_true", help="linear colour scale, always")
    p.add_argument("--no-scalar-bar", action="store_true", help="no colour legend in the picture")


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

    p = sub.add_parser("slice", help="write a planar slice through the leaf cells as .vtp")
    p.add_argument("file")
    p.add_argument("-o", "--output", required=True, help="output .vtp file")
    p.add_argument("--origin", type=float, nargs=3, metavar=("X", "Y", "Z"),
                   help="a point of the plane (default: the domain centre)")
    p.add_argument("--normal", type=float, nargs=3, metavar=("X", "Y", "Z"), default=[0.0, 0.0, 1.0],
                   help="plane normal (default: 0 0 1)")
    p.add_argument("--array", help="array to carry (default: the first array found)")
    p.add_argument("--max-level", type=int, default=-1, help="deepest level (default: all)")
    p.add_argument("--png", help="also write a picture, coloured by the array")
    add_picture_options(p)
    p.set_defaults(run=cmd_slice)

    p = sub.add_parser("height", help="write a height field over an axis-aligned slice as .vtp")
    p.add_argument("file")
    p.add_argument("-o", "--output", required=True, help="output .vtp file")
    p.add_argument("--axis", type=int, choices=(0, 1, 2), default=2, help="slice normal (default: 2)")
    p.add_argument("--position", type=float, help="slice position on the axis (default: the domain centre)")
    p.add_argument("--scale", type=float, default=1.0, help="height per unit of the value (default: 1)")
    p.add_argument("--array", help="array to lift (default: the first array found)")
    p.add_argument("--max-level", type=int, default=-1, help="deepest level (default: all)")
    p.add_argument("--png", help="also write a picture, coloured by the array")
    add_picture_options(p)
    p.set_defaults(run=cmd_height)

    p = sub.add_parser("contour", help="write crack-free isosurfaces as .vtp")
    p.add_argument("file")
    p.add_argument("-o", "--output", required=True, help="output .vtp file")
    p.add_argument("--iso", type=float, nargs="+", required=True, metavar="V", help="isovalues")
    p.add_argument("--array", help="array to contour (default: the first array found)")
    p.add_argument("--smooth", action="store_true",
                   help="cell data: contour the resampled vertex data instead of cell faces")
    p.add_argument("--no-reduction", action="store_true",
                   help="keep every cell's own triangles: no re-triangulation of split cells and no "
                        "merge across cells (more triangles)")
    p.add_argument("--max-level", type=int, default=-1, help="deepest level (default: all)")
    p.add_argument("--png", help="also write a picture, coloured by level")
    add_picture_options(p, log=False)
    p.set_defaults(run=cmd_contour)

    p = sub.add_parser("render", help="volume-render the hierarchy, or a uniform volume through its "
                       "sparse hierarchy, to a .png (no window needed)")
    p.add_argument("file")
    p.add_argument("--no-sparse", action="store_true",
                   help="uniform volumes: render the full grid, not the sparse hierarchy")
    add_sparse_options(p)
    p.add_argument("-o", "--output", required=True, help="output .png file")
    add_render_options(p)
    p.set_defaults(run=cmd_render)

    p = sub.add_parser("sparse", help="turn a sparse uniform volume (.vti, .mha, .vtk, .nrrd) into an "
                       "AMR hierarchy (.vthb) whose finest blocks enclose the relevant voxels")
    p.add_argument("file")
    p.add_argument("-o", "--output", required=True, help="output .vthb file")
    p.add_argument("--array", help="array to cover (default: the active point scalars, else cell scalars)")
    p.add_argument("--tf", nargs="+", metavar="V:R,G,B,A",
                   help="transfer function points whose opacity decides relevance (default: the "
                        "render ramp over the range)")
    p.add_argument("--range", type=float, nargs=2, metavar=("LO", "HI"),
                   help="value range of the default transfer function (default: the array range)")
    p.add_argument("--unit-distance", type=float, default=0.0,
                   help="length the opacities refer to (default: 1/20 of the volume diagonal)")
    add_sparse_options(p)
    p.add_argument("--labels", type=float, nargs="+", metavar="L",
                   help="relevant label values (segmented images) instead of the opacity")
    p.add_argument("--octree", action="store_true", help="the octree of thesis 4.4.4 instead of AMR")
    p.add_argument("--leaf", type=int, default=16, help="octree brick edge in voxels (default: 16)")
    p.add_argument("--fill", type=float, default=1.0,
                   help="octree: merge a node whose bricks cover this fraction of it (default: 1)")
    p.add_argument("--factor", type=int, default=2, help="pyramid subsampling factor, the ratio of "
                   "every level (default: 2)")
    p.add_argument("--levels", type=int, default=0, help="pyramid levels (default: automatic)")
    p.add_argument("--efficiency", type=float, default=0.85, help="Berger-Rigoutsos efficiency")
    p.add_argument("--min-extent", type=int, default=8, help="Berger-Rigoutsos minimal extent")
    p.set_defaults(run=cmd_sparse)

    p = sub.add_parser("animate",
                       help="volume-render key frames and the times between them, one .png per frame")
    p.add_argument("files", nargs="+", metavar="KEY", help="the key frames, in time order")
    p.add_argument("--frames-between", type=int, default=4, metavar="N",
                   help="interpolated frames between two key frames (default: 4)")
    add_temporal_options(p)
    p.add_argument("-o", "--output", required=True, help="output folder (frame_NNNN.png)")
    p.add_argument("--iso", type=float, nargs="+", metavar="V",
                   help="draw crack-free isosurfaces at these values, coloured by level, instead "
                        "of volume renderings (--smooth: of the resampled cell data)")
    add_render_options(p)
    p.set_defaults(run=cmd_animate)

    p = sub.add_parser("interpolate",
                       help="write the hierarchy at a time between key frames as .vthb (patches may move)")
    p.add_argument("files", nargs="+", metavar="KEY",
                   help="2 key frames, or 4 (then the time lies between the middle two)")
    p.add_argument("--time", type=float, required=True, help="the time to interpolate")
    add_temporal_options(p)
    p.add_argument("--array", help="write only this array (default: all)")
    p.add_argument("-o", "--output", required=True, help="output .vthb file")
    p.set_defaults(run=cmd_interpolate)

    args = parser.parse_args(argv)

    def command():
        try:
            precheck.check_args(args)  # limits and finite numbers, before any work
            if mpi_size() > 1 and args.run not in (cmd_slice, cmd_height, cmd_contour, cmd_blocks):
                raise CliError(f"'{args.command}' does not run under mpirun yet (slice, height, "
                               "contour and blocks do); run it without mpirun")
            return args.run(args)
        except precheck.InputError as e:  # CliError too
            print(f"samrvis: error: {e}", file=sys.stderr)
            return 2

    # As the command: in a supervised child (guard.py), so that Ctrl-C, crashes and hangs of
    # VTK's readers come out as one line and an exit status.
    outputs = [getattr(args, "output", None), getattr(args, "png", None)]
    # Under mpirun each process is an MPI process itself: no forked child (MPI and fork do
    # not mix), mpirun stops the others when one fails.
    return guard.run(command, outputs, supervise=__name__ == "__main__" and mpi_size() <= 1)


def add_temporal_options(p):
    p.add_argument("--method", choices=("linear", "hermite", "flux"), default="linear",
                   help="linear; hermite (Catmull-Rom, needs the neighbouring key frames); flux "
                        "(density derivatives from --density and --velocity)")
    p.add_argument("--density", help="density cell array (flux)")
    p.add_argument("--velocity", nargs=3, metavar=("VX", "VY", "VZ"), help="velocity cell arrays (flux)")
    p.add_argument("--times", type=float, nargs="+", metavar="T",
                   help="key frame times (default: from the files)")


def add_sparse_options(p):
    p.add_argument("--threshold", type=float, default=0.03,
                   help="uniform volumes: the opacity a cell must be able to reach to be relevant "
                        "(default: 0.03)")


def add_render_options(p):
    p.add_argument("--array", help="array to render (default: the first scalar cell array on every "
                   "block, by name; else the first point array)")
    p.add_argument("--size", type=int, nargs=2, default=[512, 512], metavar=("W", "H"))
    p.add_argument("--tf", nargs="+", metavar="V:R,G,B,A",
                   help="transfer function points (default: a ramp over the range)")
    p.add_argument("--range", type=float, nargs=2, metavar=("LO", "HI"),
                   help="value range of the default transfer function and the legend (default: the "
                        "array range)")
    p.add_argument("--unit-distance", type=float, default=0.0,
                   help="length the opacities refer to (default: 1/20 of the domain diagonal)")
    p.add_argument("--camera", type=float, nargs="+", metavar="X",
                   help="camera position and focal point, and optionally the view-up vector: "
                        "PX PY PZ FX FY FZ [UX UY UZ] (default: the whole domain in view, "
                        "turned by --azimuth and --elevation)")
    p.add_argument("--parallel", action="store_true",
                   help="orthographic projection (default: perspective)")
    p.add_argument("--azimuth", type=float,
                   help="turn the camera about the view-up vector, degrees (default: 30, or 0 with --camera)")
    p.add_argument("--elevation", type=float,
                   help="turn the camera up, degrees (default: 20, or 0 with --camera)")
    p.add_argument("--zoom", type=float, default=1.0)
    p.add_argument("--background", type=float, nargs=3, default=[1.0, 1.0, 1.0], metavar=("R", "G", "B"))
    p.add_argument("--sample-distance", type=float, default=-1.0, help="level-0 step (default: auto)")
    p.add_argument("--smooth", action="store_true",
                   help="cell data: trilinear through the vertex resampling (default: nearest per cell)")
    p.add_argument("--gpu", action="store_true",
                   help="render on the GPU (wgpu; fixed steps only, else the CPU renders)")
    p.add_argument("--adaptive", action="store_true", help="adaptive trapezoid/Simpson integration")
    p.add_argument("--no-skip", action="store_true",
                   help="evaluate every step, also in macro-cells the transfer function makes "
                        "fully transparent (same picture; for comparison)")
    p.add_argument("--tolerance", type=float, default=3e-3, help="adaptive integration tolerance")
    p.add_argument("--lod-pixels", type=float, default=0.0, help="LOD threshold in pixels (0: off)")
    p.add_argument("--max-level", type=int, default=-1, help="deepest level (default: all)")
    add_picture_options(p)


if __name__ == "__main__":
    sys.exit(main())
