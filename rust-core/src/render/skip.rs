//! Empty-space skipping, the classification side: which value intervals the transfer function
//! maps to zero opacity, as a prefix count over a uniform partition of its range, so that
//! whether a value range [min, max] can be visible is two index computations and two reads
//! whatever the range's width, and a transfer-function change costs a pass over the
//! partition (~10³ intervals), never over the data; and per frame, from the value ranges of
//! [`super::ranges`], the macro-cells of each rendered patch that no sample can make visible.
//!
//! Why skipping a transparent stretch leaves the image as it is: a sample whose cell lies in
//! such a macro-cell classifies to κ = 0 and η = c·κ = 0 (the range holds every value its
//! interpolation can take, and every interval of the partition it maps to is transparent), and
//! compositing b = 0, T = 1 (eq. 3.12) leaves I and T bit for bit as they were. The fixed
//! steps keep their positions (step k of a segment stays at t0 + (k + ½)·Δ_l), so only
//! steps that would have composited nothing are left out; the adaptive scheme (4.3) keeps its
//! initial grid and leaves out only intervals whose three samples and every bisection inside
//! lie in one empty macro-cell (their trapezoid and Simpson sums, local error and
//! transparency are exactly 0, 0, 0 and 1, so they neither add to S(G) nor are refined).

use rayon::prelude::*;

use super::ranges::RangeCache;
use crate::model::ranges::{MacroRanges, Range, MACRO};
use crate::model::{Field, Hierarchy};

/// Whether value intervals are transparent, as a prefix count of the visible ones over `n`
/// equal intervals of [vmin, vmax], and whether the values below vmin and above vmax are
/// (the classification clamps them to the end entries, so they take exactly the first or the
/// last entry's opacity: data far outside the transfer function's range is the common empty
/// space).
#[derive(Clone, Debug)]
pub(crate) struct OpacityPrefix {
    vmin: f64,
    vmax: f64,
    /// Intervals per unit value.
    scale: f64,
    n: usize,
    /// prefix[i] = visible intervals among the first i.
    prefix: Vec<u32>,
    /// The first and the last entry are visible (values clamped below vmin, above vmax).
    below: bool,
    above: bool,
}

impl OpacityPrefix {
    /// From one visibility flag per interval of [vmin, vmax] (at least one), and those of the
    /// first and last entry, which values outside the range take.
    pub fn new(
        vmin: f64,
        vmax: f64,
        visible: &[bool],
        (below, above): (bool, bool),
    ) -> OpacityPrefix {
        let n = visible.len().max(1);
        let mut prefix = Vec::with_capacity(n + 1);
        prefix.push(0u32);
        let mut c = 0u32;
        for i in 0..n {
            c += u32::from(visible.get(i).copied().unwrap_or(true));
            prefix.push(c);
        }
        OpacityPrefix {
            vmin,
            vmax,
            scale: n as f64 / (vmax - vmin),
            n,
            prefix,
            below,
            above,
        }
    }

    /// The interval of value `v` (clamped).
    #[inline]
    fn index(&self, v: f64) -> usize {
        let x = ((v - self.vmin) * self.scale).clamp(0.0, self.n as f64);
        (x as usize).min(self.n - 1)
    }

    /// Whether any value in `r` can classify to a non-zero opacity. Conservative: the range is
    /// widened by a relative 10⁻⁵ (f32 rounding of samples and of the GPU's own index
    /// computation) and by one interval on either side (rounding of the classifier's index
    /// near an interval boundary); values below vmin or above vmax count as the first or last
    /// entry, the part of the range inside as its intervals. An empty range (no finite sample)
    /// is invisible.
    pub fn visible(&self, r: Range) -> bool {
        if r.is_empty() {
            return false;
        }
        if !self.scale.is_finite() {
            return self.prefix[self.n] > 0 || self.below || self.above;
        }
        let pad = 1e-5 * (r.min.abs().max(r.max.abs()) + (self.vmax - self.vmin));
        let (lo, hi) = (r.min - pad, r.max + pad);
        if (lo < self.vmin && self.below) || (hi > self.vmax && self.above) {
            return true;
        }
        if hi < self.vmin || lo > self.vmax {
            return false;
        }
        let i0 = self.index(lo).saturating_sub(1);
        let i1 = (self.index(hi) + 1).min(self.n - 1);
        self.prefix[i1 + 1] > self.prefix[i0]
    }
}

/// One rendered patch's empty macro-cells for a frame.
#[derive(Clone, Debug)]
pub(crate) struct PatchSkip {
    pub dims: [i64; 3],
    /// Per macro-cell (x fastest): no sample in it can be visible.
    pub empty: Vec<bool>,
    /// Per macro-cell: it and its 26 neighbours (those in the patch) are empty, so a ray in it
    /// stays in empty space until it leaves the 3³ block of macro-cells around it.
    deep: Vec<bool>,
    /// Every macro-cell is empty.
    pub all_empty: bool,
}

impl PatchSkip {
    pub fn new(r: &MacroRanges, op: &OpacityPrefix) -> PatchSkip {
        // A patch whose whole range is invisible needs no query per macro-cell.
        if !op.visible(r.whole) {
            return PatchSkip {
                dims: r.dims,
                empty: vec![true; r.ranges.len()],
                deep: vec![true; r.ranges.len()],
                all_empty: true,
            };
        }
        let empty: Vec<bool> = r.ranges.iter().map(|&x| !op.visible(x)).collect();
        let d = r.dims;
        let idx = |m: [i64; 3]| (m[0] + d[0] * (m[1] + d[1] * m[2])) as usize;
        let mut deep = vec![false; empty.len()];
        for z in 0..d[2] {
            for y in 0..d[1] {
                for x in 0..d[0] {
                    let around = |a: i64, n: i64| (a - 1).max(0)..=(a + 1).min(n - 1);
                    deep[idx([x, y, z])] = around(z, d[2]).all(|k| {
                        around(y, d[1]).all(|j| around(x, d[0]).all(|i| empty[idx([i, j, k])]))
                    });
                }
            }
        }
        PatchSkip {
            dims: r.dims,
            all_empty: empty.iter().all(|&e| e),
            empty,
            deep,
        }
    }

    /// Whether cell offset `c` of the patch lies in an empty macro-cell (offsets outside the
    /// patch never do).
    #[inline(always)]
    pub fn cell_empty(&self, c: [i64; 3]) -> bool {
        let m = [c[0] / MACRO, c[1] / MACRO, c[2] / MACRO];
        if (0..3).any(|a| c[a] < 0 || m[a] >= self.dims[a]) {
            return false;
        }
        let i = (m[0] + self.dims[0] * (m[1] + self.dims[1] * m[2])) as usize;
        self.empty.get(i).copied().unwrap_or(false)
    }

    /// For a ray x(t) = x0 + t·dx in patch-lattice coordinates with a sample in cell `c`: the
    /// ray parameter before which it stays in that cell's macro-cell (for a deep-empty one, in
    /// the 3³ macro-cells around it, all empty), faces moved inwards by [`INSET`] cells (so
    /// that rounding of a sample position near the exit cannot put it into the neighbour), and
    /// faces on the patch boundary taken as infinitely far (the sampler clamps positions there
    /// into the patch). Every position of the ray between the sample and that parameter lies
    /// in the box (it is convex), so its cell lies in one of those macro-cells.
    #[inline]
    pub fn exit(&self, c: [i64; 3], x0: [f64; 3], dx: [f64; 3]) -> f64 {
        let m = [c[0] / MACRO, c[1] / MACRO, c[2] / MACRO];
        let i = (m[0] + self.dims[0] * (m[1] + self.dims[1] * m[2])) as usize;
        let reach = i64::from(self.deep.get(i).copied().unwrap_or(false));
        let mut te = f64::INFINITY;
        for a in 0..3 {
            let plane = if dx[a] > 0.0 && m[a] + 1 + reach < self.dims[a] {
                ((m[a] + 1 + reach) * MACRO) as f64 - INSET
            } else if dx[a] < 0.0 && m[a] - reach > 0 {
                ((m[a] - reach) * MACRO) as f64 + INSET
            } else {
                continue;
            };
            te = te.min((plane - x0[a]) / dx[a]);
        }
        te
    }
}

/// A frame's empty macro-cells per rendered (patch, search depth), in the slots of
/// [`super::sample::VertexTable`] (the frame's depth `max_level`, and the patch's own level
/// for refined blocks the level-of-detail cut renders coarse). A patch none of whose
/// macro-cells is empty has no entry, so its samples pay nothing for the test.
pub(crate) struct FrameSkip {
    max_level: usize,
    slots: Vec<[Option<PatchSkip>; 2]>,
}

impl FrameSkip {
    /// From the ranges of the (patch, depth) pairs `needed` (filled before) and the transfer
    /// function's opacity prefix `op`; patches in parallel, each a function of its ranges
    /// alone.
    pub fn new(
        h: &Hierarchy,
        ranges: &RangeCache,
        field: &Field,
        needed: &[(usize, usize)],
        op: &OpacityPrefix,
        max_level: usize,
    ) -> FrameSkip {
        let made: Vec<Option<PatchSkip>> = needed
            .par_iter()
            .map(|&k| {
                let s = PatchSkip::new(ranges.get(h, field, k)?, op);
                s.empty.iter().any(|&e| e).then_some(s)
            })
            .collect();
        let mut slots: Vec<[Option<PatchSkip>; 2]> = Vec::new();
        for (&(p, d), s) in needed.iter().zip(made) {
            if slots.len() <= p {
                slots.resize_with(p + 1, || [None, None]);
            }
            slots[p][usize::from(d != max_level)] = s;
        }
        FrameSkip { max_level, slots }
    }

    /// The empty macro-cells of `patch` at search depth `depth`, if any.
    #[inline]
    pub fn get(&self, patch: usize, depth: usize) -> Option<&PatchSkip> {
        self.slots.get(patch)?[usize::from(depth != self.max_level)].as_ref()
    }
}

/// How far inside a macro-cell's faces a skipped sample stays, in cells: far above the
/// rounding of lattice positions (|x|·2⁻²⁴ for the GPU's f32 at |x| ≤ 4096 cells is
/// 2.4·10⁻⁴), small against a macro-cell.
pub(crate) const INSET: f64 = 1e-2;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefix_answers_range_queries_like_a_scan() {
        let mut rng = crate::synthetic::Rng::new(11);
        for n in [1usize, 2, 7, 64, 1000] {
            let visible: Vec<bool> = (0..n).map(|_| rng.unit() < 0.3).collect();
            let (below, above) = (rng.unit() < 0.5, rng.unit() < 0.5);
            let op = OpacityPrefix::new(-2.0, 3.0, &visible, (below, above));
            let w = 5.0 / n as f64;
            for _ in 0..2000 {
                let a = rng.unit() * 7.0 - 3.0;
                let b = a + rng.unit() * rng.unit() * 3.0;
                let r = Range { min: a, max: b };
                // A scan over the padded interval indices.
                let idx = |v: f64| (((v + 2.0) / w).clamp(0.0, n as f64) as usize).min(n - 1);
                let pad = 1e-5 * (a.abs().max(b.abs()) + 5.0);
                let (i0, i1) = (
                    idx(a - pad).saturating_sub(1),
                    (idx(b + pad) + 1).min(n - 1),
                );
                let inside = b + pad >= -2.0 && a - pad <= 3.0;
                let want = (a - pad < -2.0 && below)
                    || (b + pad > 3.0 && above)
                    || (inside && visible[i0..=i1].iter().any(|&v| v));
                assert_eq!(op.visible(r), want, "n {n} [{a}, {b}]");
                // Never claims invisible where a value of the range maps to a visible one.
                if !op.visible(r) {
                    for k in 0..=20 {
                        let v = a + (b - a) * k as f64 / 20.0;
                        if v < -2.0 {
                            assert!(!below);
                        } else if v > 3.0 {
                            assert!(!above);
                        } else {
                            assert!(!visible[idx(v)]);
                        }
                    }
                }
            }
            assert!(!op.visible(Range::EMPTY));
        }
    }

    #[test]
    fn exit_is_where_the_ray_leaves_the_macro_cell() {
        let ps = PatchSkip {
            dims: [3, 3, 3],
            empty: vec![true; 27],
            deep: vec![false; 27],
            all_empty: true,
        };
        // From cell (9, 9, 9) (macro-cell 1) along +x: leaves at x = 16 − INSET.
        let te = ps.exit([9, 9, 9], [9.5, 9.5, 9.5], [1.0, 0.0, 0.0]);
        assert!((te - (6.5 - INSET)).abs() < 1e-12);
        // Along −y from macro-cell 1: the face at y = 8 + INSET.
        let te = ps.exit([9, 9, 9], [9.5, 9.5, 9.5], [0.0, -2.0, 0.0]);
        assert!((te - (1.5 - INSET) / 2.0).abs() < 1e-12);
        // In the last macro-cell going up, and the first going down: the patch boundary is
        // not an exit (positions beyond it clamp into the patch).
        assert_eq!(
            ps.exit([20, 1, 1], [20.5, 1.5, 1.5], [1.0, -1.0, 0.0]),
            f64::INFINITY
        );
        assert!(!ps.cell_empty([-1, 0, 0]) && !ps.cell_empty([0, 24, 0]) && ps.cell_empty([0; 3]));
        // Deep-empty macro-cells (all neighbours empty) reach one macro-cell further.
        let mr = MacroRanges {
            dims: [4, 4, 4],
            ranges: vec![Range::EMPTY; 64],
            whole: Range { min: 0.0, max: 1.0 },
        };
        let op = OpacityPrefix::new(0.0, 1.0, &[true], (true, true));
        let mut ps = PatchSkip::new(&mr, &op);
        assert!(ps.deep.iter().all(|&d| d));
        let te = ps.exit([9, 9, 9], [9.5, 9.5, 9.5], [1.0, 0.0, 0.0]);
        assert!((te - (14.5 - INSET)).abs() < 1e-12);
        ps.deep[ps.dims[0] as usize + 1 + 16] = false;
        let te = ps.exit([9, 9, 9], [9.5, 9.5, 9.5], [1.0, 0.0, 0.0]);
        assert!((te - (6.5 - INSET)).abs() < 1e-12);
    }
}
