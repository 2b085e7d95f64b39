//! Key-frame projection (thesis 5.6.2): each key frame's field resampled once onto the merged
//! grid, so that every merged subgrid has a corresponding subgrid in every key frame and an
//! intermediate time costs only the blend.
//!
//! A merged cell that a key frame also has at its level takes that frame's value; one the
//! frame lacks at that level (the frame is coarser there) takes, for cell data, the value of
//! the finest covering cell of level ≤ l (nearest neighbour), and for vertex data the frame's
//! C0 interpolant restricted to levels ≤ l (5.3) — the two rules of 5.6.2.

use rayon::prelude::*;

use super::merge::{level_boxes, MergedGrid};
use crate::decompose::KdTree;
use crate::interp::canonical::trilinear_weights;
use crate::interp::Sampler;
use crate::model::{BoxTree, Centering, Field, Hierarchy, IndexBox, Samples};
use crate::Error;

/// The patch boxes of every level of one key frame, indexed for box queries (id = global
/// patch id).
pub(crate) struct FrameIndex {
    levels: Vec<BoxTree>,
}

impl FrameIndex {
    pub(crate) fn new(h: &Hierarchy) -> Self {
        FrameIndex {
            levels: (0..h.num_levels())
                .map(|l| {
                    BoxTree::new(
                        level_boxes(h, l)
                            .into_iter()
                            .zip(h.level(l).patches.iter().copied()),
                    )
                })
                .collect(),
        }
    }
}

/// One field of one key frame, with the frame's box index.
#[derive(Clone, Copy)]
struct Source<'a> {
    frame: &'a Hierarchy,
    index: &'a FrameIndex,
    field: &'a Field,
    /// Vertex data: per patch of the frame, its [`interior_cells`].
    interior: &'a [Vec<bool>],
}

/// Whether a field's samples are all single precision (then its projection is too: no
/// precision is made up, none is lost).
pub(crate) fn is_f32(field: &Field) -> bool {
    field.data.iter().all(|s| matches!(s, Samples::F32(_)))
}

pub(crate) fn from_f64(v: Vec<f64>, f32: bool) -> Samples {
    if f32 {
        Samples::from_f32(v.into_iter().map(|x| x as f32).collect())
    } else {
        Samples::from_f64(v)
    }
}

/// `field` of key frame `frame` on every merged subgrid, in merged patch order.
pub(crate) fn project_field(
    frame: &Hierarchy,
    index: &FrameIndex,
    kd: &KdTree,
    field: &Field,
    grid: &MergedGrid,
) -> Result<Vec<Samples>, Error> {
    let patches: Vec<(usize, IndexBox)> = grid
        .levels
        .iter()
        .enumerate()
        .flat_map(|(l, lv)| lv.boxes.iter().map(move |b| (l, *b)))
        .collect();
    let f32 = is_f32(field);
    let interior: Vec<Vec<bool>> = match field.centering {
        Centering::Cell => Vec::new(),
        Centering::Vertex => (0..frame.num_patches())
            .into_par_iter()
            .map(|p| interior_cells(frame, p))
            .collect(),
    };
    let source = Source {
        frame,
        index,
        field,
        interior: &interior,
    };
    match field.centering {
        Centering::Cell => patches
            .par_iter()
            .map(|(l, g)| project_cells(source, grid, *l, g).map(|v| from_f64(v, f32)))
            .collect(),
        Centering::Vertex => {
            let samplers: Vec<Sampler> = (0..grid.levels.len())
                .map(|l| Sampler::new(kd, &field.name, l))
                .collect::<Result<_, Error>>()?;
            let bounds = frame.domain_bounds();
            Ok(patches
                .par_iter()
                .map(|(l, g)| {
                    let v = project_vertices(source, &samplers[*l], grid, *l, g, bounds);
                    from_f64(v, f32)
                })
                .collect())
        }
    }
}

/// Cell data on merged subgrid `g` of level `l`: per cell the value of the finest key-frame
/// cell of level ≤ l that contains it. Painted from level l down, each cell once; stops as
/// soon as every cell has its value (usually after the frame's own level l).
fn project_cells(
    Source {
        frame,
        index,
        field,
        ..
    }: Source,
    grid: &MergedGrid,
    l: usize,
    g: &IndexBox,
) -> Result<Vec<f64>, Error> {
    let n = g.num_cells() as usize;
    let (mut out, mut filled, mut left) = (vec![0.0f64; n], vec![false; n], n);
    let shape = g.shape();
    let mut r = [1i64; 3];
    for lf in (0..=l).rev() {
        if lf < frame.num_levels() {
            let gc = g.coarsen(r);
            for (pbox, pid, piece) in index.levels[lf].overlapping(&gc) {
                let src = &field.data[pid];
                let Some(fine) = piece.refine(r).intersect(g) else {
                    continue;
                };
                let pshape = pbox.shape();
                for z in fine.lo[2]..=fine.hi[2] {
                    let cz = z.div_euclid(r[2]) - pbox.lo[2];
                    for y in fine.lo[1]..=fine.hi[1] {
                        let cy = y.div_euclid(r[1]) - pbox.lo[1];
                        let row = ((z - g.lo[2]) * shape[1] + (y - g.lo[1])) * shape[0] - g.lo[0];
                        let srow = (cz * pshape[1] + cy) * pshape[0] - pbox.lo[0];
                        for x in fine.lo[0]..=fine.hi[0] {
                            let i = (row + x) as usize;
                            if !filled[i] {
                                filled[i] = true;
                                left -= 1;
                                out[i] = src.get((srow + x.div_euclid(r[0])) as usize);
                            }
                        }
                    }
                }
            }
            if left == 0 {
                return Ok(out);
            }
        }
        if lf > 0 {
            let rl = grid.levels[lf].ratio;
            r = [0, 1, 2].map(|a| r[a] * rl[a]);
        }
    }
    Err(Error::InvalidHierarchy(format!(
        "merged level {l} subgrid {g}: {left} cells lie outside the key frame's level-0 patches"
    )))
}

/// Per cell of key-frame patch `p`: whether the C0 interpolant in it is the trilinear
/// interpolant of the patch's own samples — the cell is off the patch's boundary layer and no
/// cell within one of it is covered by a finer level, so no corner is a dangling node or takes
/// a finer level's value (5.3).
fn interior_cells(frame: &Hierarchy, p: usize) -> Vec<bool> {
    let cells = frame.patch(p).cells;
    let covered = frame.covered_mask(p);
    let mut safe: Vec<bool> = cells
        .cells()
        .map(|c| (0..3).all(|a| c[a] > cells.lo[a] && c[a] < cells.hi[a]))
        .collect();
    for (c, cov) in cells.cells().zip(&covered) {
        if *cov {
            let near = IndexBox::new(c.map(|x| x - 1), c.map(|x| x + 1));
            if let Some(near) = near.intersect(&cells) {
                for n in near.cells() {
                    safe[cells.linear_index(n)] = false;
                }
            }
        }
    }
    safe
}

/// Fills the vertices of `vb` (level `l`) that lie in interior cells ([`interior_cells`]) of
/// the key frame's coarser patches, finest level first, with the trilinear interpolant of the
/// patch's samples: the point location and canonical corners the sampler would spend on each
/// give the same value there.
fn paint_coarse_interiors(
    Source {
        frame,
        index,
        field,
        interior: safe,
    }: Source,
    grid: &MergedGrid,
    l: usize,
    vb: &IndexBox,
    out: &mut [f64],
    filled: &mut [bool],
) {
    let mut r = [1i64; 3];
    for lf in (0..l).rev() {
        let rl = grid.levels[lf + 1].ratio;
        r = [0, 1, 2].map(|a| r[a] * rl[a]);
        if lf >= frame.num_levels() {
            continue;
        }
        for (pbox, pid, _) in index.levels[lf].overlapping(&vb.coarsen(r)) {
            let Some(region) = IndexBox::new(
                [0, 1, 2].map(|a| pbox.lo[a] * r[a]),
                [0, 1, 2].map(|a| (pbox.hi[a] + 1) * r[a]),
            )
            .intersect(vb) else {
                continue;
            };
            let pv = IndexBox::new(pbox.lo, pbox.hi.map(|v| v + 1));
            let src = &field.data[pid];
            for v in region.cells() {
                let i = vb.linear_index(v);
                if filled[i] {
                    continue;
                }
                let ci = [0, 1, 2].map(|a| v[a].div_euclid(r[a]));
                if !pbox.contains_cell(ci) || !safe[pid][pbox.linear_index(ci)] {
                    continue;
                }
                let t = [0, 1, 2].map(|a| (v[a] - ci[a] * r[a]) as f64 / r[a] as f64);
                let w = trilinear_weights(t);
                out[i] = (0..8).fold(0.0, |acc, c| {
                    let corner = [0, 1, 2].map(|a| ci[a] + ((c >> a) & 1) as i64);
                    acc + w[c] * src.get(pv.linear_index(corner))
                });
                filled[i] = true;
            }
        }
    }
}

/// Vertex data on merged subgrid `g` of level `l`: the key frame's C0 interpolant over levels
/// ≤ l at each vertex. A vertex strictly inside one of the frame's level-l patches is that
/// patch's sample (all cells around it are the patch's, 5.3); the others — on patch faces,
/// or where the frame is coarser — go through the sampler. Vertices on the domain's upper
/// faces are evaluated a hair (10⁻⁹ of the domain) inside it, because cells are half-open
/// and point location there finds none.
fn project_vertices(
    source: Source,
    sampler: &Sampler,
    grid: &MergedGrid,
    l: usize,
    g: &IndexBox,
    (lo, hi): ([f64; 3], [f64; 3]),
) -> Vec<f64> {
    let Source {
        frame,
        index,
        field,
        ..
    } = source;
    let vb = IndexBox::new(g.lo, g.hi.map(|v| v + 1));
    let mut out = vec![f64::NAN; vb.num_cells() as usize];
    let mut filled = vec![false; out.len()];
    if l < frame.num_levels() {
        for (pbox, pid, _) in index.levels[l].overlapping(&vb) {
            let inner = IndexBox::new(pbox.lo.map(|v| v + 1), pbox.hi);
            let Some(common) = inner.intersect(&vb) else {
                continue;
            };
            let pv = IndexBox::new(pbox.lo, pbox.hi.map(|v| v + 1));
            let src = &field.data[pid];
            for v in common.cells() {
                let i = vb.linear_index(v);
                out[i] = src.get(pv.linear_index(v));
                filled[i] = true;
            }
        }
    }
    paint_coarse_interiors(source, grid, l, &vb, &mut out, &mut filled);
    let h = grid.levels[l].spacing;
    let o = grid.origin;
    let rest: Vec<usize> = (0..out.len()).filter(|i| !filled[*i]).collect();
    let shape = vb.shape();
    let pts: Vec<[f64; 3]> = rest
        .iter()
        .map(|&i| {
            let i = i as i64;
            let v = [
                vb.lo[0] + i % shape[0],
                vb.lo[1] + (i / shape[0]) % shape[1],
                vb.lo[2] + i / (shape[0] * shape[1]),
            ];
            [0, 1, 2].map(|a| (o[a] + v[a] as f64 * h[a]).min(hi[a] - 1e-9 * (hi[a] - lo[a])))
        })
        .collect();
    for (i, value) in rest.into_iter().zip(sampler.sample_many(&pts)) {
        out[i] = value;
    }
    out
}
