//! Height fields over axis-aligned slices (thesis 5.4.2, Fig. 5.6 and 5.9).
//!
//! The slice's leaf cells ([`crate::slice`]) are axis-aligned rectangles of several sizes; each
//! is lifted to `position + scale · value` along the slice normal.
//!
//! * Cell data is shown "as axis-aligned bars with top-faces perpendicular to the considered
//!   data slice", the height "proportional to the value of the grid function at the projection
//!   of the top-face onto the considered slice" (Fig. 5.6 (a)): a flat top per cell and vertical
//!   walls where neighbouring tops differ.
//! * Vertex data is approximated by a triangle mesh of the C0 interpolant: two triangles per
//!   cell in the interior of a level (Fig. 5.9 (a)). At a coarse cell abutting a finer level,
//!   the finer neighbours' vertices on its edges would be T-vertices, which "can result in
//!   shading artifacts" (Fig. 5.9 (c)) even though the data there is continuous. As in the
//!   thesis, "instead of modifying the grid function at dangling nodes, we rather decided to
//!   remove these nodes by replacing the triangles of coarse boundary cells by sets of smaller
//!   triangles … Therefore we introduce a new central vertex and connect it to the triangle
//!   nodes from the adjacent cells that lie on the coarse cell faces" (Fig. 5.9 (b)).
//!
//! Both meshes are built on exact integer positions in the finest lattice, so points are
//! welded exactly and the result is edge-manifold without T-vertices (bars: except where four
//! walls meet at a discrete saddle, see [`height_field_with`]).

mod mesh;

use crate::decompose::KdTree;
use crate::model::Centering;
use crate::slice::{with_sampler, PointFn};
use crate::Error;

/// A triangle mesh with one value per point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeightMesh {
    pub points: Vec<[f64; 3]>,
    /// Counter-clockwise seen from `+axis` for the tops; walls face the lower bar.
    pub triangles: Vec<[u32; 3]>,
    /// The data value each point's height was made from.
    pub values: Vec<f64>,
}

/// Function of a cell: `(level, global patch id, cell index in the level)` → value.
pub type CellFn<'a> = dyn Fn(usize, usize, [i64; 3]) -> f64 + Sync + 'a;

/// What to lift: per-cell values (bars) or a continuous function (triangle mesh).
#[derive(Clone, Copy)]
pub enum HeightData<'a> {
    Cell(&'a CellFn<'a>),
    Point(&'a PointFn<'a>),
}

/// The height field of `field` over the slice `x_axis = position` of the leaf cells of the kd
/// tree cut at `max_level` (clamped to the finest level): heights `position + scale · value`
/// along `axis`. Cell data gives bars, vertex data the C0 triangle mesh (module docs).
///
/// Fails for `axis > 2`, a non-finite position or scale, or an unknown field. A slice that
/// misses the domain gives an empty mesh.
pub fn height_field(
    kd: &KdTree,
    field: &str,
    axis: usize,
    position: f64,
    scale: f64,
    max_level: usize,
) -> Result<HeightMesh, Error> {
    let h = kd.hierarchy();
    let f = h.field(field)?;
    match f.centering {
        Centering::Cell => {
            let value = |_: usize, patch: usize, c: [i64; 3]| {
                f.data[patch].get(h.patch(patch).cells.linear_index(c))
            };
            height_field_with(
                kd,
                axis,
                position,
                scale,
                max_level,
                HeightData::Cell(&value),
            )
        }
        Centering::Vertex => with_sampler(kd, field, max_level, |s| {
            height_field_with(kd, axis, position, scale, max_level, HeightData::Point(s))
        }),
    }
}

/// [`height_field`] with the values given as functions.
///
/// For [`HeightData::Cell`] every edge of the bar surface is shared by exactly two triangles
/// (one on the domain boundary) except at a discrete saddle: where the four cells around a
/// vertex have heights with `min(z₁, z₃) > max(z₂, z₄)` (alternating around the vertex), the
/// four walls between them meet along one vertical segment — inherent to bars, which are
/// solid columns touching along that line. For [`HeightData::Point`] a point where the
/// function is `None` (the domain's upper boundary, for a half-open point location) is retried
/// a hair inside its cell; if still undefined, the call fails.
pub fn height_field_with(
    kd: &KdTree,
    axis: usize,
    position: f64,
    scale: f64,
    max_level: usize,
    data: HeightData,
) -> Result<HeightMesh, Error> {
    if axis > 2 {
        return Err(Error::InvalidArgument(format!(
            "height field: axis {axis} is not 0, 1 or 2"
        )));
    }
    if !position.is_finite() || !scale.is_finite() {
        return Err(Error::InvalidArgument(format!(
            "height field: position {position} and scale {scale} must be finite"
        )));
    }
    let cells = mesh::slice_cells(kd, axis, position, max_level)?;
    match data {
        HeightData::Cell(f) => mesh::bars(&cells, position, scale, f),
        HeightData::Point(f) => mesh::surface(&cells, position, scale, f),
    }
}
