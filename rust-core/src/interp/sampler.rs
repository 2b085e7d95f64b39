//! Evaluating a field at arbitrary points: point location with a maximal search depth (5.2),
//! then nearest-neighbour for cell data and C0 trilinear for vertex data (5.3).

use rayon::prelude::*;

use super::canonical::{canonical, finest_sample, trilinear_weights, vertex_box, Around};
use crate::decompose::Locator;
use crate::decompose::{Block, KdTree};
use crate::model::{Centering, Field};
use crate::Error;

/// Evaluates one field of a hierarchy, reading the cells of levels ≤ `max_level` only.
///
/// A search depth below the finest level gives the coarser approximation of 5.2 (no aliasing
/// from sampling fine data at a coarse rate). Cell data is sampled nearest-neighbour, "the
/// natural interpolation scheme" of 5.3.0.2 that shows the samples as they are. Vertex data is
/// interpolated trilinearly with canonical corner values (dependent dangling nodes, 5.3.0.1),
/// which makes the interpolant C0 across level boundaries even where neighbours differ by
/// several levels. Nothing is precomputed: canonical values are classified on the fly, and only
/// for cells touching their kd block's boundary — corners strictly inside a block are corners
/// of that block's cells only and take the block's patch sample directly.
pub struct Sampler<'a> {
    kd: &'a KdTree,
    field: &'a Field,
    max_level: usize,
    origin: [f64; 3],
    /// 1 / h_l per level.
    inv_spacing: Vec<[f64; 3]>,
    scale: Vec<[i64; 3]>,
}

impl<'a> Sampler<'a> {
    /// A sampler of field `field` of `kd`'s hierarchy. `max_level` beyond the finest level is
    /// clamped to it. Fails if there is no field of that name.
    pub fn new(kd: &'a KdTree, field: &str, max_level: usize) -> Result<Self, Error> {
        let h = kd.hierarchy();
        let field = h.field(field)?;
        let max_level = max_level.min(h.finest_level());
        Ok(Sampler {
            kd,
            field,
            max_level,
            origin: h.origin(),
            inv_spacing: h
                .levels()
                .iter()
                .map(|lv| lv.spacing.map(|x| 1.0 / x))
                .collect(),
            scale: (0..h.num_levels()).map(|l| kd.scale(l)).collect(),
        })
    }

    /// The search depth actually used (clamped to the finest level).
    pub fn max_level(&self) -> usize {
        self.max_level
    }

    pub fn centering(&self) -> Centering {
        self.field.centering
    }

    /// The field's value at physical point `p`; `None` outside the domain (or non-finite `p`).
    pub fn sample(&self, p: [f64; 3]) -> Option<f64> {
        self.sample_with(&mut self.scratch(), p)
    }

    /// [`Sampler::sample`] for many points in parallel, NaN outside the domain. Each chunk of
    /// points shares a block cache and the corner values of the last cell, which saves work
    /// for nearby points (slices, rays) but never changes a value, so the result does not
    /// depend on the number of threads.
    pub fn sample_many(&self, pts: &[[f64; 3]]) -> Vec<f64> {
        pts.par_iter()
            .with_min_len(256)
            .map_init(
                || self.scratch(),
                |sc, p| self.sample_with(sc, *p).unwrap_or(f64::NAN),
            )
            .collect()
    }

    fn scratch(&self) -> Scratch<'a> {
        Scratch {
            loc: Locator::new(self.kd, self.max_level),
            last: None,
        }
    }

    fn sample_with(&self, sc: &mut Scratch, p: [f64; 3]) -> Option<f64> {
        if p.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let c = self.kd.finest_cell(p);
        let b = sc.loc.locate(c)?;
        let s = self.scale[b.level];
        let ci = [0, 1, 2].map(|a| c[a].div_euclid(s[a]));
        Some(match self.field.centering {
            Centering::Cell => self.cell_sample(&b, ci),
            Centering::Vertex => self.trilinear(sc, p, &b, ci),
        })
    }

    /// Cell sample of level-`b.level` cell `ci` (inside block `b`, hence inside its patch).
    #[inline]
    fn cell_sample(&self, b: &Block, ci: [i64; 3]) -> f64 {
        let cells = self.kd.hierarchy().patch(b.patch).cells;
        self.field.data[b.patch].get(cells.linear_index(ci))
    }

    /// Vertex sample of `patch` at vertex `v` of its level.
    #[inline]
    fn vertex_sample(&self, patch: usize, v: [i64; 3]) -> f64 {
        let cells = self.kd.hierarchy().patch(patch).cells;
        self.field.data[patch].get(vertex_box(&cells).linear_index(v))
    }

    /// The value of a non-dangling vertex (see [`finest_sample`]).
    fn leaf_value(&self, vf: [i64; 3], around: &Around) -> f64 {
        finest_sample(self.kd, self.field, vf, around)
    }

    /// C0 trilinear interpolation in leaf cell `ci` of block `b` at `p`.
    fn trilinear(&self, sc: &mut Scratch, p: [f64; 3], b: &Block, ci: [i64; 3]) -> f64 {
        let l = b.level;
        let inv = self.inv_spacing[l];
        let t =
            [0, 1, 2].map(|a| ((p[a] - self.origin[a]) * inv[a] - ci[a] as f64).clamp(0.0, 1.0));
        let corners = match sc.last {
            Some((ll, lc, v)) if ll == l && lc == ci => v,
            _ => {
                let v = self.corner_values(&mut sc.loc, b, ci);
                sc.last = Some((l, ci, v));
                v
            }
        };
        trilinear_weights(t)
            .iter()
            .zip(corners)
            .fold(0.0, |acc, (w, v)| acc + w * v)
    }

    /// The canonical values at the 8 corners of leaf cell `ci` of block `b`, corner bit `a`
    /// set meaning the upper side on axis `a`.
    fn corner_values(&self, loc: &mut Locator, b: &Block, ci: [i64; 3]) -> [f64; 8] {
        let l = b.level;
        let (lo, hi) = (b.cells.lo, b.cells.hi);
        // Vertex v is strictly inside the block if lo < v ≤ hi on every axis (vertex v of cell
        // ci is ci or ci + 1): then all 8 cells around it are this block's leaf cells.
        let interior = (0..3).all(|a| ci[a] > lo[a] && ci[a] < hi[a]);
        let s = self.scale[l];
        let leaf = |vf: [i64; 3], around: &Around| self.leaf_value(vf, around);
        let mut out = [0.0; 8];
        for (corner, value) in out.iter_mut().enumerate() {
            let v = [0, 1, 2].map(|a| ci[a] + ((corner >> a) & 1) as i64);
            let inside = interior || (0..3).all(|a| v[a] > lo[a] && v[a] <= hi[a]);
            *value = if inside {
                self.vertex_sample(b.patch, v)
            } else {
                let vf = [0, 1, 2].map(|a| v[a] * s[a]);
                canonical(loc, vf, &leaf).unwrap_or(f64::NAN)
            };
        }
        out
    }
}

/// Per-call or per-chunk scratch of a [`Sampler`]: only ever saves work, never changes a value.
struct Scratch<'a> {
    loc: Locator<'a>,
    /// Level, cell index and corner values of the last vertex-data cell.
    last: Option<(usize, [i64; 3], [f64; 8])>,
}
