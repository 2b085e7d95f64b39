"""Generated uniform volumes for tests, benchmarks and demos of the sparse-volume path
(thesis 4.4): a branching tube tree (vessels, neurons) and the vtkImageData that holds an
array of samples."""

import numpy as np
from vtkmodules.util import numpy_support as ns
from vtkmodules.vtkCommonDataModel import vtkImageData


def vessel_tree(n, segments=60, seed=3, radius=None):
    """A branching tube tree in an n³ voxel cube (values 1 − (d/r)² inside the tubes, 0
    outside; z, y, x order): each tube starts on an earlier one and bends at random, its
    radius 0.8 of its parent's (at least 1.2 voxels), the root's `radius` (default n/40)."""
    rng = np.random.default_rng(seed)
    v = np.zeros((n, n, n), np.float32)  # z, y, x
    tubes = []
    for k in range(segments):
        if not tubes:
            start, d, r = np.array([n / 2, n / 2, 0.0]), np.array([0, 0, 1.0]), radius or n / 40
        else:
            a, b, r0 = tubes[rng.integers(len(tubes))]
            start, d, r = a + rng.random() * (b - a), b - a, max(0.8 * r0, 1.2)
        d = d / np.linalg.norm(d) + (rng.random(3) - 0.5) * 1.6
        end = np.clip(start + d / np.linalg.norm(d) * n * (0.12 + 0.18 * rng.random()) * (2 if k == 0 else 1),
                      1, n - 2)
        tubes.append((start, end, r))
        lo = np.maximum(np.floor(np.minimum(start, end) - r), 0).astype(int)
        hi = np.minimum(np.ceil(np.maximum(start, end) + r), n - 1).astype(int)
        x, y, z = np.meshgrid(*[np.arange(lo[a], hi[a] + 1) for a in range(3)], indexing="ij")
        p = np.stack([x, y, z], -1).astype(float)
        ab = end - start
        t = np.clip(((p - start) @ ab) / max(ab @ ab, 1e-12), 0, 1)
        d2 = ((p - start - t[..., None] * ab) ** 2).sum(-1)
        f = (1 - d2 / (r * r)).transpose(2, 1, 0)
        box = v[lo[2]:hi[2] + 1, lo[1]:hi[1] + 1, lo[0]:hi[0] + 1]
        np.maximum(box, f.astype(np.float32), out=box)
    return v


def image_of(values, point_data=True, name="density", spacing=None):
    """A vtkImageData over the unit cube holding `values` (z, y, x) as point or cell data."""
    nz, ny, nx = values.shape
    img = vtkImageData()
    dims = (nx, ny, nz) if point_data else (nx + 1, ny + 1, nz + 1)
    img.SetDimensions(*dims)
    img.SetSpacing(*(spacing or [1.0 / max(d - 1, 1) for d in dims]))
    a = ns.numpy_to_vtk(np.ascontiguousarray(values).ravel(), deep=1)
    a.SetName(name)
    (img.GetPointData() if point_data else img.GetCellData()).SetScalars(a)
    return img


def write_vessel_tree(path, n=192, segments=120, seed=3):
    """Writes `vessel_tree(n, segments, seed)` as a .vti (point data 'density')."""
    from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

    w = vtkXMLImageDataWriter()
    w.SetFileName(str(path))
    w.SetInputData(image_of(vessel_tree(n, segments, seed, radius=n / 60)))
    if not w.Write() or w.GetErrorCode() != 0:
        raise OSError(f"{path}: could not write the volume")


if __name__ == "__main__":
    import sys

    # python3 -m samrvis.volumes OUT.vti [N]: a vessel tree of N³ voxels (default 192).
    write_vessel_tree(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 192)
