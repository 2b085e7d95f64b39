//! Classified samples along a ray inside one kd block: nearest-neighbour for cell data and
//! C0 trilinear for vertex data (5.3, 5.5.1), with post- or pre-classification (3.4.1).
//!
//! The ray already knows its block, so point location is not repeated per sample (5.5.3: the
//! block decomposition "accelerates the point location operation"): the level-l cell follows
//! from the coordinates. Vertex data needs the canonical vertex values of 5.3.0.1 (dependent
//! dangling nodes) so that the interpolant is C0 across blocks and levels. Where all 8 cells
//! around a vertex are leaf cells of one patch, the canonical value is the patch sample; only
//! vertices on patch boundaries and next to covered cells need the rule itself. Those are
//! evaluated once per frame and patch (for the patches the frame's kd cut renders) into a
//! copy of the patch's vertex array, not once per ray: a boundary cell is visited by many
//! rays, and a canonical value costs several point locations. The rule is
//! [`crate::interp::Sampler`]'s own (`interp::canonical`), with a location cache shared along
//! a patch's vertex rows.

use glam::DVec3;
use rayon::prelude::*;

use super::transfer::{Coef, TransferFunction};
use crate::decompose::Block;
use crate::decompose::KdTree;
use crate::decompose::Locator;
use crate::interp::canonical::vertex_field_value;
use crate::model::{Centering, Field, Hierarchy, IndexBox};

use super::Classification;

/// What a frame's samples share: the field, the transfer function and, for vertex data, the
/// canonical vertex values.
pub(crate) struct Classifier<'a> {
    h: &'a Hierarchy,
    field: &'a Field,
    tf: &'a TransferFunction,
    class: Classification,
    vertices: Option<VertexTable<'a>>,
    origin: DVec3,
    inv_spacing: Vec<DVec3>,
}

/// Canonical vertex values per patch and search depth, computed before the rays start for
/// the patches the frame's kd cut can render. Leaf blocks use the frame's depth; refined
/// blocks the LOD cut renders with their own cells use their own level, so their values come
/// from the level rendered (slot 1).
pub(crate) struct VertexTable<'a> {
    kd: &'a KdTree,
    max_level: usize,
    /// Per patch: values at depth `max_level`, and at the patch's own level.
    slots: Vec<[Option<Vec<f64>>; 2]>,
}

impl<'a> VertexTable<'a> {
    /// The tables of the (patch, search depth) pairs in `needed`, patches in parallel.
    pub fn new(
        kd: &'a KdTree,
        field: &str,
        max_level: usize,
        needed: &[(usize, usize)],
    ) -> Result<Self, crate::Error> {
        let h = kd.hierarchy();
        let fld = h.field(field)?;
        let mut t = VertexTable {
            kd,
            max_level,
            slots: (0..h.num_patches()).map(|_| Default::default()).collect(),
        };
        let mut needed = needed.to_vec();
        needed.sort_unstable();
        needed.dedup();
        let filled: Vec<Vec<f64>> = needed
            .par_iter()
            .map(|&(p, d)| t.fill(h, fld, p, d))
            .collect();
        for ((p, d), v) in needed.into_iter().zip(filled) {
            let slot = usize::from(d != max_level);
            t.slots[p][slot] = Some(v);
        }
        Ok(t)
    }

    /// The canonical values over the vertex box of `patch` at search depth `depth` (empty if
    /// the frame's cut does not render it).
    fn values(&self, patch: usize, depth: usize) -> &[f64] {
        let slot = usize::from(depth != self.max_level);
        self.slots[patch][slot].as_deref().unwrap_or(&[])
    }

    /// The patch's vertex samples, with the canonical value wherever it can differ: on the
    /// patch boundary (siblings, coarser or finer neighbours) and next to cells a finer level
    /// covers (when the depth reaches it). Elsewhere all 8 cells around the vertex are leaf
    /// cells of this patch, and the canonical value is the patch sample (5.3.0.1: the finest
    /// level around a non-dangling vertex gives it). Vertices whose in-patch cells are all
    /// covered are never read at this depth and keep the patch sample.
    fn fill(&self, h: &Hierarchy, field: &Field, patch: usize, depth: usize) -> Vec<f64> {
        let p = h.patch(patch);
        let cells = p.cells;
        let vb = IndexBox::new(cells.lo, cells.hi.map(|x| x + 1));
        let data = &field.data[patch];
        let mut out: Vec<f64> = (0..data.len()).map(|i| data.get(i)).collect();
        let covered = if p.level < depth {
            h.covered_mask(patch)
        } else {
            vec![false; cells.num_cells() as usize]
        };
        let sl = self.kd.scale(p.level);
        let mut loc = Locator::new(self.kd, depth);
        for (i, v) in vb.cells().enumerate() {
            let (mut inside, mut any_cov, mut all_cov) = (0, false, true);
            for oct in 0..8 {
                let c = [0, 1, 2].map(|a| v[a] - 1 + ((oct >> a) & 1) as i64);
                if cells.contains_cell(c) {
                    inside += 1;
                    let cv = covered[cells.linear_index(c)];
                    any_cov |= cv;
                    all_cov &= cv;
                }
            }
            if all_cov || (inside == 8 && !any_cov) {
                continue;
            }
            let vf = [0, 1, 2].map(|a| v[a] * sl[a]);
            out[i] = vertex_field_value(&mut loc, field, vf).unwrap_or(f64::NAN);
        }
        out
    }
}

/// Per-ray cache of the last vertex cell (patch, cell) with its corner values and corner
/// coefficients: consecutive samples mostly fall in the same cell. Only saves work.
#[derive(Default)]
pub(crate) struct CellCache {
    key: Option<(usize, [i64; 3])>,
    values: [f64; 8],
    coefs: [Coef; 8],
}

/// The block a segment samples, with what its samples need.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BlockCtx {
    pub block: Block,
    /// Search depth of the sampler for boundary cells.
    pub depth: usize,
    cells: IndexBox,
}

impl<'a> Classifier<'a> {
    pub fn new(
        h: &'a Hierarchy,
        field: &'a Field,
        tf: &'a TransferFunction,
        class: Classification,
        vertices: Option<VertexTable<'a>>,
    ) -> Self {
        Classifier {
            h,
            field,
            tf,
            class,
            vertices,
            origin: DVec3::from(h.origin()),
            inv_spacing: h
                .levels()
                .iter()
                .map(|lv| DVec3::from(lv.spacing).recip())
                .collect(),
        }
    }

    pub fn block(&self, block: Block, depth: usize) -> BlockCtx {
        BlockCtx {
            block,
            depth,
            cells: self.h.patch(block.patch).cells,
        }
    }

    /// Emission and absorption at point `p` of block `b`'s segment.
    #[inline]
    pub fn coef(&self, cache: &mut CellCache, b: &BlockCtx, p: DVec3) -> Coef {
        let x = (p - self.origin) * self.inv_spacing[b.block.level];
        let (lo, hi) = (b.block.cells.lo, b.block.cells.hi);
        // Rounding may put a point on a block face one cell outside: clamp into the block.
        let ci = [0, 1, 2].map(|a| (x[a].floor() as i64).clamp(lo[a], hi[a]));
        match self.field.centering {
            Centering::Cell => {
                let v = self.field.data[b.block.patch].get(b.cells.linear_index(ci));
                self.tf.coef(v)
            }
            Centering::Vertex => {
                let t = [0, 1, 2].map(|a| (x[a] - ci[a] as f64).clamp(0.0, 1.0));
                let w = trilinear_weights(t);
                if cache.key != Some((b.block.patch, ci)) {
                    cache.values = self.corners(b, ci);
                    if self.class == Classification::Pre {
                        cache.coefs = cache.values.map(|v| self.tf.coef(v));
                    }
                    cache.key = Some((b.block.patch, ci));
                }
                match self.class {
                    Classification::Post => {
                        let v = cache.values.iter().zip(&w).map(|(v, w)| v * w).sum();
                        self.tf.coef(v)
                    }
                    Classification::Pre => Coef::blend(&cache.coefs, &w),
                }
            }
        }
    }

    /// The canonical corner values of vertex cell `ci` of block `b`, corner bit `a` meaning the
    /// upper side on axis `a`.
    fn corners(&self, b: &BlockCtx, ci: [i64; 3]) -> [f64; 8] {
        let Some(t) = &self.vertices else {
            return [f64::NAN; 8];
        };
        let vals = t.values(b.block.patch, b.depth);
        let vb = IndexBox::new(b.cells.lo, b.cells.hi.map(|x| x + 1));
        [0usize, 1, 2, 3, 4, 5, 6, 7].map(|c| {
            let v = [0, 1, 2].map(|a| ci[a] + ((c >> a) & 1) as i64);
            vals.get(vb.linear_index(v)).copied().unwrap_or(f64::NAN)
        })
    }
}

/// Trilinear weights of the 8 corners at local coordinates `t`.
#[inline]
fn trilinear_weights(t: [f64; 3]) -> [f64; 8] {
    [0usize, 1, 2, 3, 4, 5, 6, 7].map(|c| {
        (0..3)
            .map(|a| if (c >> a) & 1 == 1 { t[a] } else { 1.0 - t[a] })
            .product()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interp::Sampler;
    use crate::model::{HierarchyBuilder, Samples};
    use crate::synth::{generate, SynthParams};

    /// The generated boxes with a vertex field that differs between patches at shared
    /// vertices (offset by patch id and level), so that the choice of the canonical source
    /// patch and level shows.
    fn inconsistent() -> std::sync::Arc<Hierarchy> {
        let like = generate(&SynthParams {
            seed: 4,
            root_cells: [12, 10, 8],
            ratios: vec![[2; 3], [4; 3]],
            spheres: 3,
            band: 0.1,
            ..Default::default()
        })
        .unwrap();
        let mut b = HierarchyBuilder::new(like.origin());
        let f = b.add_field("v", Centering::Vertex);
        for (l, lv) in like.levels().iter().enumerate() {
            b.add_level(lv.spacing, lv.ratio);
            for &p in &lv.patches {
                let bx = like.patch(p).cells;
                let m = b.add_patch(l, bx).unwrap();
                let vb = IndexBox::new(bx.lo, bx.hi.map(|x| x + 1));
                let vals = vb
                    .cells()
                    .map(|v| {
                        let x = [0, 1, 2].map(|a| v[a] as f64 * lv.spacing[a]);
                        x[0] - 0.5 * x[1] + x[2] * x[2] + 0.01 * p as f64 + 0.1 * l as f64
                    })
                    .collect();
                b.set_samples(f, l, m, bx, Samples::F64(vals)).unwrap();
            }
        }
        b.build().unwrap()
    }

    #[test]
    fn vertex_table_equals_sampler_at_every_used_vertex() {
        let h = inconsistent();
        let kd = KdTree::build(&h).unwrap();
        let mut checked = 0;
        for max_level in [h.finest_level(), 1, 0] {
            let all: Vec<(usize, usize)> = (0..h.num_patches())
                .filter(|&p| h.patch(p).level <= max_level)
                .flat_map(|p| [(p, max_level), (p, h.patch(p).level)])
                .collect();
            let t = VertexTable::new(&kd, "v", max_level, &all).unwrap();
            for pid in 0..h.num_patches() {
                let p = h.patch(pid);
                if p.level > max_level {
                    continue;
                }
                // Slot 0 (leaf blocks at depth max_level) and slot 1 (the patch's own level).
                for depth in [max_level, p.level] {
                    let vals = t.values(pid, depth);
                    let s = Sampler::new(&kd, "v", depth).unwrap();
                    let covered = if p.level < depth {
                        h.covered_mask(pid)
                    } else {
                        vec![false; p.cells.num_cells() as usize]
                    };
                    let vb = IndexBox::new(p.cells.lo, p.cells.hi.map(|x| x + 1));
                    let hl = h.level(p.level).spacing;
                    for (i, v) in vb.cells().enumerate() {
                        // Vertices of uncovered cells only (the ones rays read).
                        let used = (0..8).any(|oct| {
                            let c = [0, 1, 2].map(|a| v[a] - 1 + ((oct >> a) & 1) as i64);
                            p.cells.contains_cell(c) && !covered[p.cells.linear_index(c)]
                        });
                        if !used {
                            continue;
                        }
                        // (No cell holds a vertex on the upper domain faces.)
                        let x = [0, 1, 2].map(|a| v[a] as f64 * hl[a]);
                        let Some(want) = s.sample(x) else {
                            continue;
                        };
                        assert!(
                            (vals[i] - want).abs() < 1e-12,
                            "patch {pid} vertex {v:?} depth {depth}: {} vs {want}",
                            vals[i]
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 1000);
    }
}
