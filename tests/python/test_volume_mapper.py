"""vtkSAMRVolumeMapper in a VTK scene (offscreen, Mesa under xvfb) and its windowless path.

Run by ctest (see tests/CMakeLists.txt) under xvfb-run.
"""

import pytest

from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
from vtkmodules.vtkFiltersSources import vtkPlaneSource
from vtkmodules.vtkRenderingCore import (
    vtkActor,
    vtkColorTransferFunction,
    vtkPolyDataMapper,
    vtkRenderer,
    vtkRenderWindow,
    vtkVolume,
    vtkVolumeProperty,
    vtkWindowToImageFilter,
)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL factories)
import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401

import samrvis

from test_contour import quantile

SIZE = 96


def volume_for(reader, field):
    reader.Update()
    amr = reader.GetOutputDataObject(0)
    lo, hi = quantile(amr, field, 0.02), quantile(amr, field, 0.98)
    if not hi > lo:
        lo, hi = lo - 1.0, lo + 1.0
    colour = vtkColorTransferFunction()
    colour.AddRGBPoint(lo, 0.1, 0.2, 1.0)
    colour.AddRGBPoint(hi, 1.0, 0.9, 0.1)
    opacity = vtkPiecewiseFunction()
    opacity.AddPoint(lo, 0.05)
    opacity.AddPoint(hi, 0.6)
    prop = vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    b = [0.0] * 6
    amr.GetBounds(b)
    prop.SetScalarOpacityUnitDistance(0.1 * max(b[1] - b[0], b[3] - b[2], b[5] - b[4]))
    mapper = samrvis.vtkSAMRVolumeMapper()
    mapper.SetInputConnection(reader.GetOutputPort())
    mapper.SelectScalarArray(field)
    vol = vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    return vol, mapper, b


def scene(vol, actors=()):
    ren = vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.AddVolume(vol)
    for a in actors:
        ren.AddActor(a)
    ren.ResetCamera()
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(SIZE, SIZE)
    win.AddRenderer(ren)
    return ren, win


def grab(win):
    win.Render()
    g = vtkWindowToImageFilter()
    g.SetInput(win)
    g.ReadFrontBufferOff()
    g.Update()
    img = g.GetOutput()
    arr = img.GetPointData().GetScalars()
    return [arr.GetTuple(i)[:3] for i in range(arr.GetNumberOfTuples())]


def windowless(mapper, vol, cam):
    """The RGBA pixels of the mapper's windowless image of `vol` seen by `cam`."""
    img = vtkImageData()
    assert mapper.RenderImage(cam, vol, SIZE, SIZE, img) == 1
    arr = img.GetPointData().GetScalars()
    return [arr.GetTuple(i) for i in range(arr.GetNumberOfTuples())]


def test_every_dataset_renders_in_a_scene(dataset):
    name, arrays = dataset.name, dataset.arrays
    vol, mapper, _ = volume_for(dataset.reader(), arrays[0])
    ren, win = scene(vol)
    pixels = grab(win)
    lit = sum(1 for p in pixels if max(p) > 8)
    assert lit > 0.05 * len(pixels), f"{name}: only {lit} of {len(pixels)} pixels show the volume"
    # The windowless path sees the same image: up to 8-bit rounding, and at silhouettes up to
    # the half-texel filtering of VTK's image display helper.
    img = vtkImageData()
    assert mapper.RenderImage(ren.GetActiveCamera(), vol, SIZE, SIZE, img) == 1
    arr = img.GetPointData().GetScalars()
    off = 0
    for i in range(arr.GetNumberOfTuples()):
        r, g, b, a = arr.GetTuple(i)
        over_black = [c * a / 255.0 for c in (r, g, b)]
        off += max(abs(over_black[k] - pixels[i][k]) for k in range(3)) > 6
    assert off < 0.03 * len(pixels), f"{name}: {off} pixels differ between windowless and scene"


@pytest.mark.parametrize("use_gpu", [False, True], ids=["cpu", "gpu"])
def test_opaque_geometry_occludes_and_intermixes(use_gpu, datasets):
    reader, arrays = datasets["chombo"].reader(), datasets["chombo"].arrays  # Chombo: a cube [0, 8]^3
    vol, mapper, b = volume_for(reader, arrays[0])
    mapper.SetUseGPU(use_gpu)
    ren, win = scene(vol)
    ren.ResetCamera()
    cam = ren.GetActiveCamera()
    plain = grab(win)

    def plane_at(offset):
        # A red square facing the camera, covering the left half of the view, `offset` of the
        # way from the focal point to the camera.
        fp, pos = cam.GetFocalPoint(), cam.GetPosition()
        c = [fp[a] + offset * (pos[a] - fp[a]) for a in range(3)]
        src = vtkPlaneSource()
        s = b[1] - b[0]
        src.SetOrigin(c[0] - 2 * s, c[1] - 2 * s, c[2])
        src.SetPoint1(c[0], c[1] - 2 * s, c[2])
        src.SetPoint2(c[0] - 2 * s, c[1] + 2 * s, c[2])
        m = vtkPolyDataMapper()
        m.SetInputConnection(src.GetOutputPort())
        a = vtkActor()
        a.SetMapper(m)
        a.GetProperty().SetColor(1, 0, 0)
        a.GetProperty().LightingOff()
        return a

    # ResetCamera looks down -z at the cube's centre; a plane near the camera hides the volume.
    front = plane_at(0.5)
    ren.AddActor(front)
    ren.ResetCameraClippingRange()
    covered = grab(win)
    # With geometry in the depth buffer the GPU path still runs (its rays stop there too).
    assert mapper.GetLastFrameOnGPU() == use_gpu
    row = SIZE // 2
    left = [covered[row * SIZE + x] for x in range(2, SIZE // 2 - 2)]
    assert all(p[0] >= 250 and p[1] <= 3 and p[2] <= 3 for p in left), "volume leaks through"
    right = [covered[row * SIZE + x] for x in range(SIZE // 2 + 4, SIZE - 2)]
    assert right == [plain[row * SIZE + x] for x in range(SIZE // 2 + 4, SIZE - 2)]
    # A plane through the middle of the volume: the front half of the volume is drawn over it,
    # the back half is hidden, so the pixels are neither pure red nor the plain rendering.
    ren.RemoveActor(front)
    ren.AddActor(plane_at(0.0))
    ren.ResetCameraClippingRange()
    mixed = grab(win)
    mid = [mixed[row * SIZE + x] for x in range(SIZE // 4 - 4, SIZE // 4 + 4)]
    plain_mid = [plain[row * SIZE + x] for x in range(SIZE // 4 - 4, SIZE // 4 + 4)]
    assert all(p != (255.0, 0.0, 0.0) for p in mid)
    assert mid != plain_mid
    assert all(p[0] > q[0] for p, q in zip(mid, plain_mid)), "the plane behind shows through"


def test_errors_are_reported_not_fatal(datasets):
    reader, arrays = datasets["chombo"].reader(), datasets["chombo"].arrays
    vol, mapper, _ = volume_for(reader, arrays[0])
    img = vtkImageData()
    from vtkmodules.vtkRenderingCore import vtkCamera

    assert mapper.RenderImage(vtkCamera(), vol, 0, 10, img) == 0
    mapper.SelectScalarArray("no such array")
    assert mapper.RenderImage(vtkCamera(), vol, 8, 8, img) == 0
    # A NaN sample distance is an error, not "automatic" (which ≤ 0 asks for).
    mapper.SelectScalarArray(arrays[0])
    assert mapper.RenderImage(vtkCamera(), vol, 8, 8, img) == 1
    mapper.SetSampleDistance(float("nan"))
    assert mapper.RenderImage(vtkCamera(), vol, 8, 8, img) == 0
    mapper.SetSampleDistance(-1.0)
    assert mapper.RenderImage(vtkCamera(), vol, 8, 8, img) == 1


def test_interpolation_type_selects_nearest_or_resampled_linear(datasets):
    """Cell data: nearest per cell by default; linear renders what vtkSAMRCellToPoint's
    resampled point data renders, pixel for pixel."""
    reader, arrays = datasets["chombo"].reader(), datasets["chombo"].arrays  # Chombo, cell data
    vol, mapper, _ = volume_for(reader, arrays[0])
    # The acceleration structures compared below are the kd trees and vertex tables; the
    # value ranges of empty-space skipping (which the resampling has too) are left out.
    mapper.EmptySpaceSkippingOff()
    ren, _ = scene(vol)
    cam = ren.GetActiveCamera()
    cam.Azimuth(30)
    cam.Elevation(20)

    nearest = windowless(mapper, vol, cam)
    field_bytes = mapper.GetLastHierarchyBytes()
    assert field_bytes > 0 and mapper.GetLastResampledBytes() == 0
    nearest_accel = mapper.GetLastAccelerationBytes()
    assert 0 < nearest_accel < field_bytes
    vol.GetProperty().SetInterpolationTypeToLinear()
    linear = windowless(mapper, vol, cam)
    assert nearest != linear
    # The resampling has one value per vertex (more than per cell), as f64; its vertex
    # tables are its own samples and its kd tree shares the input's nodes, so the
    # acceleration structures do not grow.
    assert mapper.GetLastHierarchyBytes() == field_bytes
    assert mapper.GetLastResampledBytes() > field_bytes
    assert mapper.GetLastAccelerationBytes() == nearest_accel

    c2p = samrvis.vtkSAMRCellToPoint()
    c2p.SetInputConnection(reader.GetOutputPort())
    c2p.SetInputArrayToProcess(0, 0, 0, 1, arrays[0])  # cell data
    point_mapper = samrvis.vtkSAMRVolumeMapper()
    point_mapper.SetInputConnection(c2p.GetOutputPort())
    point_mapper.SelectScalarArray(arrays[0])
    point_vol = vtkVolume()
    point_vol.SetMapper(point_mapper)
    point_vol.SetProperty(vol.GetProperty())
    assert windowless(point_mapper, point_vol, cam) == linear


def test_gpu_frames_match_the_cpu(datasets):
    """UseGPU renders through wgpu (lavapipe on machines without a GPU): the same image as the
    CPU raycaster up to f32 rounding, and the mapper says where the frame ran."""
    reader, arrays = datasets["chombo"].reader(), datasets["chombo"].arrays  # Chombo
    vol, mapper, _ = volume_for(reader, arrays[0])
    ren, _ = scene(vol)
    cam = ren.GetActiveCamera()
    cam.Azimuth(30)

    cpu = windowless(mapper, vol, cam)
    assert not mapper.GetLastFrameOnGPU()
    mapper.UseGPUOn()
    gpu = windowless(mapper, vol, cam)
    assert mapper.GetLastFrameOnGPU(), "no GPU adapter (install libvulkan1 mesa-vulkan-drivers)"
    worst = max(max(abs(a - b) for a, b in zip(p, q)) for p, q in zip(cpu, gpu))
    assert worst <= 3, f"GPU and CPU images differ by {worst}/255"
    assert sum(1 for p in gpu if p[3] > 0) > 0.05 * len(gpu)


def test_a_kept_mapper_follows_the_array_selected(datasets):
    # The mapper converts only the array it renders and keeps it across frames: selecting
    # another must convert again and give what a fresh mapper gives (Enzo: Density and
    # Temperature, cell arrays with ranges twenty orders of magnitude apart).
    reader, arrays = datasets["enzo"].reader(), datasets["enzo"].arrays
    kept, kept_mapper, _ = volume_for(reader, arrays[0])
    ren, _ = scene(kept)
    cam = ren.GetActiveCamera()

    images = {}
    for field in (arrays[0], arrays[1], arrays[0]):
        fresh, fresh_mapper, _ = volume_for(reader, field)
        kept_mapper.SelectScalarArray(field)
        kept.SetProperty(fresh.GetProperty())
        got = windowless(kept_mapper, kept, cam)
        assert got == windowless(fresh_mapper, fresh, cam), field
        images[field] = got
    assert images[arrays[0]] != images[arrays[1]]


def test_empty_space_skipping_leaves_the_image_unchanged(dataset):
    """EmptySpaceSkipping (default on) leaves out the samples of macro-cells the transfer
    function makes transparent: on every real data set, with an opacity that is 0 below the
    median, nearest and linear (resampled) interpolation and the GPU give the same image with
    it off, from more samples."""
    name, arrays = dataset.name, dataset.arrays
    reader = dataset.reader()
    vol, mapper, _ = volume_for(reader, arrays[0])
    assert mapper.GetEmptySpaceSkipping()
    amr = reader.GetOutputDataObject(0)
    lo, mid, hi = (quantile(amr, arrays[0], q) for q in (0.02, 0.5, 0.98))
    if not hi > mid:
        pytest.skip(f"{name}: {arrays[0]} is nearly constant")
    opacity = vtkPiecewiseFunction()
    opacity.AddPoint(lo, 0.0)
    opacity.AddPoint(mid, 0.0)
    opacity.AddPoint(hi, 0.7)
    vol.GetProperty().SetScalarOpacity(opacity)
    ren, _ = scene(vol)
    cam = ren.GetActiveCamera()
    cam.Azimuth(25)
    cam.Elevation(15)
    mapper.EmptySpaceSkippingOff()
    windowless(mapper, vol, cam)
    accel_off = mapper.GetLastAccelerationBytes()
    for linear, gpu in ((False, False), (True, False), (False, True)):
        if linear:
            vol.GetProperty().SetInterpolationTypeToLinear()
        else:
            vol.GetProperty().SetInterpolationTypeToNearest()
        mapper.SetUseGPU(gpu)
        mapper.EmptySpaceSkippingOn()
        on = windowless(mapper, vol, cam)
        samples_on = mapper.GetLastEvaluations()
        mapper.EmptySpaceSkippingOff()
        off = windowless(mapper, vol, cam)
        samples_off = mapper.GetLastEvaluations()
        what = f"{name}, linear {linear}, gpu {gpu}"
        print(f"{what}: {samples_on} samples with skipping, {samples_off} without")
        assert on == off, f"{what}: images differ with skipping on and off"
        assert sum(1 for p in on if p[3] > 0) > 0, f"{what}: blank"
        if not gpu:
            # Enzo's levels are one small patch each, and its Temperature crosses the median
            # inside every 8³ macro-cell: nothing to skip there, the others skip.
            if name == "enzo":
                assert samples_on <= samples_off, f"{what}: {samples_on} vs {samples_off}"
            else:
                assert samples_on < samples_off, f"{what}: {samples_on} vs {samples_off} samples"
            # The value ranges kept for it: two f64 per 8³ cells of the rendered samples.
            mapper.EmptySpaceSkippingOn()
            windowless(mapper, vol, cam)
            with_ranges = mapper.GetLastAccelerationBytes()
            assert with_ranges - accel_off <= max(mapper.GetLastHierarchyBytes(),
                                                  mapper.GetLastResampledBytes()) // 16
    assert "EmptySpaceSkipping: Off" in str(mapper)
