//! Planar slices through the leaf cells of a hierarchy (thesis 5.4.1, Fig. 5.7–5.8).
//!
//! The thesis renders one texture per patch crossed by the slice, finest level first, and lets
//! the stencil buffer suppress the coarser textures where a finer one was drawn, because
//! "multiple rendering of regions that are covered by subgrids on different resolution levels
//! would result in noticeable artifacts, in particular if semi-transparent colormaps are
//! applied". Here the kd decomposition of 5.2 does that job geometrically: the slice is cut
//! from the *leaf* cells of the tree cut at `max_level` only (leaf blocks, plus refined blocks
//! at `max_level`), which are disjoint and cover the domain, so every point of the plane inside
//! the domain is drawn exactly once, with any transparency, by any renderer.
//!
//! Values follow Fig. 5.7: cell data is constant per polygon (nearest neighbour, the value of
//! the cut cell, 5.7 (a)); vertex data is the C0 trilinear interpolant at the polygon
//! vertices (5.7 (b)), whose dangling nodes are dependent on the coarse cell (5.3, Fig. 5.8),
//! so linear interpolation across each polygon is continuous across level boundaries.

pub(crate) mod cut;

use glam::DVec3;
use rayon::prelude::*;

pub(crate) use cut::Plane;
pub use cut::PointFn;

use crate::decompose::{Block, FinestLattice, KdTree, NodeKind};
use crate::interp::Sampler;
use crate::model::Centering;
use crate::Error;

/// The polygons of a slice, with VTK-style polygon storage (`offsets` + `connectivity`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SliceMesh {
    pub points: Vec<[f64; 3]>,
    /// Polygon `i` is `connectivity[offsets[i]..offsets[i + 1]]`; `offsets[0] = 0`.
    pub offsets: Vec<u32>,
    pub connectivity: Vec<u32>,
    /// Level of each polygon's cell.
    pub cell_level: Vec<u32>,
    /// Global patch id of each polygon's cell.
    pub cell_patch: Vec<usize>,
    /// Index of each polygon's cell in its level's index space.
    pub cell_index: Vec<[i64; 3]>,
    /// Vertex data: the C0 interpolant at each point.
    pub point_values: Option<Vec<f64>>,
    /// Cell data: the value of each polygon's cell.
    pub cell_values: Option<Vec<f64>>,
}

impl SliceMesh {
    pub fn num_polygons(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }
    /// Point ids of polygon `i`, counter-clockwise seen from the plane normal.
    pub fn polygon(&self, i: usize) -> &[u32] {
        &self.connectivity[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }
    pub fn polygons(&self) -> impl Iterator<Item = &[u32]> + '_ {
        (0..self.num_polygons()).map(|i| self.polygon(i))
    }
    /// Area of polygon `i` (its vertices are coplanar, so the vector area is exact).
    pub fn polygon_area(&self, i: usize) -> f64 {
        let poly = self.polygon(i);
        let p = |w: usize| DVec3::from(self.points[poly[w] as usize]);
        let p0 = p(0);
        let mut s = DVec3::ZERO;
        for w in 1..poly.len().saturating_sub(1) {
            s += (p(w) - p0).cross(p(w + 1) - p0);
        }
        0.5 * s.length()
    }
    /// Total area of the slice.
    pub fn area(&self) -> f64 {
        (0..self.num_polygons()).map(|i| self.polygon_area(i)).sum()
    }
}

/// Slices the leaf cells of `kd` cut at `max_level` (clamped to the finest level) by the plane
/// through `origin` with normal `normal` (any length, not zero). `field` names the data to
/// carry: cell data gives `cell_values`, vertex data `point_values` (NaN where undefined).
///
/// Fails for a non-finite plane, a zero normal, or an unknown field.
pub fn slice(
    kd: &KdTree,
    field: Option<&str>,
    origin: [f64; 3],
    normal: [f64; 3],
    max_level: usize,
) -> Result<SliceMesh, Error> {
    let h = kd.hierarchy();
    let Some(name) = field else {
        return slice_with(kd, origin, normal, max_level, None);
    };
    let f = h.field(name)?;
    match f.centering {
        Centering::Vertex => with_sampler(kd, name, max_level, |f| {
            slice_with(kd, origin, normal, max_level, Some(f))
        }),
        Centering::Cell => {
            let mut m = slice_with(kd, origin, normal, max_level, None)?;
            // The value of the cut cell itself: nearest neighbour (Fig. 5.7 (a)).
            let cv = m
                .cell_patch
                .iter()
                .zip(&m.cell_index)
                .map(|(&p, &c)| f.data[p].get(h.patch(p).cells.linear_index(c)))
                .collect();
            m.cell_values = Some(cv);
            Ok(m)
        }
    }
}

/// [`slice()`] with point values from any function (an analytic field, a sampler of another
/// hierarchy, ...): `point_values[i] = values(points[i])`. Where `values` is `None` at a point
/// (a point on the domain's upper faces for a half-open point location), the point is moved
/// 1e-9 of the way to its cell's centre and retried; NaN if still undefined.
pub fn slice_with(
    kd: &KdTree,
    origin: [f64; 3],
    normal: [f64; 3],
    max_level: usize,
    values: Option<&PointFn>,
) -> Result<SliceMesh, Error> {
    slice_of(kd, origin, normal, max_level, values, false)
}

/// [`slice_with`]; `remote` also slices the remote patches' leaf cells of a distributed
/// hierarchy (crate::distribute), which a caller needs as neighbours (the height field's
/// transition fans).
pub(crate) fn slice_of(
    kd: &KdTree,
    origin: [f64; 3],
    normal: [f64; 3],
    max_level: usize,
    values: Option<&PointFn>,
    remote: bool,
) -> Result<SliceMesh, Error> {
    let pl = Plane::new(origin, normal)?;
    let h = kd.hierarchy();
    let max_level = max_level.min(h.finest_level());
    let lat = FinestLattice::of(kd);
    // Only blocks whose box the plane meets are visited (the "Γ ∩ S ≠ ∅" of the pseudocode).
    let blocks: Vec<Block> = kd
        .blocks(max_level)
        .into_iter()
        .filter(|(_, kind, b)| *kind == NodeKind::Leaf || b.level >= max_level)
        .map(|(_, _, b)| b)
        .filter(|b| remote || h.is_local(b.patch))
        .filter(|b| {
            let s = kd.scale(b.level);
            let lo = [0, 1, 2].map(|a| b.cells.lo[a] * s[a]);
            let hi = [0, 1, 2].map(|a| (b.cells.hi[a] + 1) * s[a]);
            cut::plane_meets_box(&pl, &lat, lo, hi)
        })
        .collect();
    // Blocks are sliced independently and concatenated in block order, so the output does
    // not depend on the number of threads.
    let parts: Vec<cut::Part> = blocks
        .par_iter()
        .map(|b| cut::slice_block(kd, &pl, &lat, b, max_level, values))
        .collect();
    let too_big = || Error::InvalidArgument("slice has more than 2³² points or indices".into());
    let np: usize = parts.iter().map(|p| p.points.len()).sum();
    let nconn: usize = parts.iter().map(|p| p.conn.len()).sum();
    u32::try_from(np).map_err(|_| too_big())?;
    u32::try_from(nconn).map_err(|_| too_big())?;
    let npoly: usize = parts.iter().map(|p| p.sizes.len()).sum();
    let mut m = SliceMesh {
        points: Vec::with_capacity(np),
        offsets: Vec::with_capacity(npoly + 1),
        connectivity: Vec::with_capacity(nconn),
        cell_level: Vec::with_capacity(npoly),
        cell_patch: Vec::with_capacity(npoly),
        cell_index: Vec::with_capacity(npoly),
        point_values: values.map(|_| Vec::with_capacity(np)),
        cell_values: None,
    };
    m.offsets.push(0);
    for (b, part) in blocks.iter().zip(parts) {
        let base = m.points.len() as u32;
        m.points.extend_from_slice(&part.points);
        if let Some(pv) = m.point_values.as_mut() {
            pv.extend_from_slice(&part.values);
        }
        m.connectivity.extend(part.conn.iter().map(|&i| i + base));
        let mut off = *m.offsets.last().unwrap_or(&0);
        for &sz in &part.sizes {
            off += sz as u32;
            m.offsets.push(off);
        }
        let n = part.sizes.len();
        m.cell_level.extend(std::iter::repeat_n(b.level as u32, n));
        m.cell_patch.extend(std::iter::repeat_n(b.patch, n));
        m.cell_index.extend_from_slice(&part.cells);
    }
    Ok(m)
}

/// Runs `run` with the C0 point sampler of field `name` (5.3) as a [`PointFn`].
pub(crate) fn with_sampler<R>(
    kd: &KdTree,
    name: &str,
    max_level: usize,
    run: impl FnOnce(&PointFn) -> Result<R, Error>,
) -> Result<R, Error> {
    let s = Sampler::new(kd, name, max_level)?;
    let f = |p: [f64; 3]| s.sample(p);
    run(&f)
}

/// Samples `field` on a regular `nu × nv` grid over the parallelogram `origin + s·u_axis +
/// t·v_axis`, s, t ∈ [0, 1], at texel centres `((i + ½)/nu, (j + ½)/nv)`, `i` fastest; NaN
/// outside the domain. This is the texture of 5.4.1 for one image of the whole slice (cell data
/// nearest neighbour, vertex data C0 trilinear), read through the kd-tree cut at `max_level`,
/// so each texel comes from the one leaf cell holding it: no overdraw to mask.
pub fn slice_image(
    kd: &KdTree,
    field: &str,
    origin: [f64; 3],
    u_axis: [f64; 3],
    v_axis: [f64; 3],
    resolution: [usize; 2],
    max_level: usize,
) -> Result<Vec<f64>, Error> {
    if origin
        .iter()
        .chain(&u_axis)
        .chain(&v_axis)
        .any(|x| !x.is_finite())
    {
        return Err(Error::InvalidArgument(format!(
            "slice image: origin {origin:?}, u {u_axis:?} and v {v_axis:?} must be finite"
        )));
    }
    let [nu, nv] = resolution;
    let n = nu
        .checked_mul(nv)
        .filter(|&n| n > 0 && n <= 1 << 31)
        .ok_or_else(|| {
            Error::InvalidArgument(format!(
                "slice image: resolution {nu} × {nv} must be positive and at most 2³¹ texels"
            ))
        })?;
    let s = Sampler::new(kd, field, max_level)?;
    let pts: Vec<[f64; 3]> = (0..n)
        .map(|k| {
            let (i, j) = (k % nu, k / nu);
            let (a, b) = ((i as f64 + 0.5) / nu as f64, (j as f64 + 0.5) / nv as f64);
            [0, 1, 2].map(|c| origin[c] + a * u_axis[c] + b * v_axis[c])
        })
        .collect();
    Ok(s.sample_many(&pts))
}
