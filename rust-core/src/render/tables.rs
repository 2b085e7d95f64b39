//! The transfer function resampled into tables (5.5.2): per level the colour and opacity of a
//! full step with eq. 5.2 applied, so a full step costs no logarithm or exponential; values
//! where linear interpolation of the table is not close enough are refined or classified
//! exactly.

use rayon::prelude::*;

use super::skip::OpacityPrefix;
use super::transfer::{Coef, TransferFunction};

/// Nodes the transfer function is resampled to for [`Tables`] (about; a multiple of the
/// table's intervals so that every entry of the table is a node).
const RESAMPLED_NODES: usize = 1024;

/// Largest error of a table read against the exact classification, in κ·Δ_0 and in the
/// colour and transparency of one step; intervals between nodes that miss it are classified
/// exactly instead.
const TABLE_TOLERANCE: f64 = 1e-6;

/// Most sub-intervals of a table interval where linear interpolation between its two nodes
/// misses the tolerance ([`Tables`]).
const MAX_SUBINTERVALS: usize = 32;

/// How a table interval is read.
const INTERPOLATED: u32 = 0;
const EXACT: u32 = u32::MAX;

/// The transfer function resampled once per frame at `last + 1` evenly spaced nodes over
/// [vmin, vmax], each node holding what a sample needs, interpolated linearly between nodes:
/// the coefficients (η, κ) and, per level l, the premultiplied colour c·α_l and transparency
/// 1 − α_l of one full step Δ_l, α_l = 1 − (1 − α_0)^{Δ_l/u} (eq. 5.2). A full fixed step then
/// costs a table read instead of the logarithm of κ and the exponential of eq. 5.2 (the
/// correction computed once per level and table entry, not per sample).
///
/// Every entry of the user's table is a node, so the piecewise linear RGBA is represented
/// exactly and a constant transfer function is reproduced exactly; only the nonlinear maps
/// α_0 ↦ κ, α_l are interpolated. Where α_0 approaches 1 those have unbounded slope
/// (1 − α_l = (1 − α_0)^{Δ_l/u} with a small exponent), and no node spacing makes linear
/// interpolation accurate everywhere. An interval whose interpolation misses the exact values
/// by more than [`TABLE_TOLERANCE`] (checked at its quarter points, per level) is refined
/// once into sub-intervals with nodes of their own, appended to the node arrays: as many as
/// the error asks for where the maps are smooth (it falls with the square of the width, so
/// ⌈1.25·√(error/tolerance)⌉), at most [`MAX_SUBINTERVALS`]; sub-intervals that still miss
/// are classified exactly. A table read is so
/// never worse than the tolerance, whatever the transfer function, and the exact (logarithm
/// and exponential) classification is left to a sliver next to the opaque end: without the
/// refinement it took the top tenth of an opacity ramp 0 → 1, a fifth of a Chombo frame.
pub(crate) struct Tables {
    /// For the exact classification in flagged intervals.
    tf: TransferFunction,
    vmin: f64,
    /// Nodes per unit value.
    scale: f64,
    /// Index of the last node (≥ 1), also as f64 (converted once, not per sample).
    last: usize,
    last_f: f64,
    /// (η_r, η_g, η_b, κ) per node: the `last + 1` even nodes, then the nodes of every refined
    /// interval (its sub-intervals + 1).
    coef: Vec<[f64; 4]>,
    /// Per interval between even nodes j and j + 1: [`INTERPOLATED`], [`EXACT`] or 1 + the
    /// number of its refinement.
    interval: Vec<u32>,
    /// Per refinement: its first node, its first entry in `sub_exact`, its sub-intervals.
    refinements: Vec<Refinement>,
    /// Per sub-interval of the refined intervals: classify exactly.
    sub_exact: Vec<bool>,
    /// Per level, the full-step table (nodes as in `coef`).
    steps: Vec<StepTable>,
    /// Which intervals between even nodes classify to zero opacity (empty-space skipping).
    opacity: OpacityPrefix,
}

/// Where one refined interval's nodes and flags are.
#[derive(Clone, Copy)]
struct Refinement {
    node: usize,
    flag: usize,
    parts: usize,
}

/// Premultiplied colour and transparency (c·α, 1 − α) of one step of length `len` per node.
pub(crate) struct StepTable {
    pub len: f64,
    entries: Vec<[f64; 4]>,
}

/// (η, κ) as the table stores them.
fn coef_entry(c: Coef) -> [f64; 4] {
    [c.q[0], c.q[1], c.q[2], c.kappa]
}

/// Colour and transparency of a step as the table stores them.
fn step_entry(c: Coef, len: f64) -> [f64; 4] {
    let (b, t) = c.homogeneous(len);
    [b[0], b[1], b[2], t]
}

impl Tables {
    /// The tables of `tf` for steps of length `steps[l]` at level l (at least one step).
    /// Nodes and interval checks are computed in parallel (a few milliseconds of every first
    /// frame otherwise); each is a function of its position alone, so the tables do not
    /// depend on the thread count.
    pub fn new(tf: &TransferFunction, steps: &[f64]) -> Tables {
        let n = tf.table.len();
        // k fine intervals per table interval (a constant table gets one interval).
        let k = RESAMPLED_NODES.div_ceil(n.saturating_sub(1).max(1));
        let last = (k * n.saturating_sub(1)).max(1);
        let scale = last as f64 / (tf.vmax - tf.vmin);
        let value = |x: f64| tf.vmin + x / scale;
        let longest = steps.iter().fold(0.0, |m: f64, &s| m.max(s));
        // Node-major rows: (η, κ), then the step entry of every level.
        let width = steps.len() + 1;
        let row = |x: f64, out: &mut [[f64; 4]]| {
            let c = tf.coef(value(x));
            out[0] = coef_entry(c);
            for (o, &len) in out[1..].iter_mut().zip(steps) {
                *o = step_entry(c, len);
            }
        };
        // The largest error, over the quarter points of [x, x + w] (in even-node units) and
        // the row's entries, of interpolating between rows `a` and `a + 1` of `rows`, in units
        // of the tolerance.
        let error = |rows: &[[f64; 4]], a: usize, x: f64, w: f64| {
            let (p, q) = (&rows[a * width..], &rows[(a + 1) * width..]);
            let mut want = vec![[0.0; 4]; width];
            let mut worst: f64 = 0.0;
            for f in [0.25, 0.5, 0.75] {
                row(x + f * w, &mut want);
                for (e, want) in want.iter().enumerate() {
                    let wt = if e == 0 { longest } else { 1.0 };
                    let got = lerp(&[p[e], q[e]], 0, f);
                    for c in 0..4 {
                        worst = worst.max((want[c] - got[c]).abs() * wt / TABLE_TOLERANCE);
                    }
                }
            }
            worst
        };
        let mut main = vec![[0.0; 4]; (last + 1) * width];
        main.par_chunks_mut(width)
            .enumerate()
            .for_each(|(j, out)| row(j as f64, out));
        // A range so narrow that the node spacing overflows (width ~1e-305) is classified
        // exactly everywhere.
        let errors: Vec<f64> = (0..last)
            .into_par_iter()
            .map(|j| {
                if scale.is_finite() {
                    error(&main, j, j as f64, 1.0)
                } else {
                    0.0
                }
            })
            .collect();
        // NaN errors (not expected) refine too.
        let misses = |e: f64| e > 1.0 || e.is_nan();
        let parts = |e: f64| {
            let n = (1.25 * e.sqrt()).ceil();
            if n.is_finite() {
                (n as usize).clamp(2, MAX_SUBINTERVALS)
            } else {
                MAX_SUBINTERVALS
            }
        };
        let refined: Vec<(Vec<[f64; 4]>, Vec<bool>)> = (0..last)
            .into_par_iter()
            .filter(|&j| misses(errors[j]))
            .map(|j| {
                let n = parts(errors[j]);
                let w = 1.0 / n as f64;
                let x = |s: usize| j as f64 + s as f64 * w;
                let mut rows = vec![[0.0; 4]; (n + 1) * width];
                for (s, out) in rows.chunks_mut(width).enumerate() {
                    row(x(s), out);
                }
                let exact = (0..n).map(|s| misses(error(&rows, s, x(s), w))).collect();
                (rows, exact)
            })
            .collect();
        let mut count = 0;
        let interval: Vec<u32> = errors
            .iter()
            .map(|&e| {
                if !scale.is_finite() {
                    EXACT
                } else if misses(e) {
                    count += 1;
                    count
                } else {
                    INTERPOLATED
                }
            })
            .collect();
        let (mut node, mut flag) = (last + 1, 0);
        let refinements = refined
            .iter()
            .map(|(_, exact)| {
                let r = Refinement {
                    node,
                    flag,
                    parts: exact.len(),
                };
                node += exact.len() + 1;
                flag += exact.len();
                r
            })
            .collect();
        // Column e of the main rows, then of every refinement's rows.
        let column = |e: usize| -> Vec<[f64; 4]> {
            std::iter::once(&main)
                .chain(refined.iter().map(|(r, _)| r))
                .flat_map(|rows| rows.chunks(width).map(move |r| r[e]))
                .collect()
        };
        let coef = column(0);
        let step_tables: Vec<StepTable> = steps
            .iter()
            .enumerate()
            .map(|(l, &len)| StepTable {
                len,
                entries: column(l + 1),
            })
            .collect();
        let opacity = OpacityPrefix::new(
            tf.vmin,
            tf.vmax,
            &visible_intervals(&coef, &interval, &step_tables, last),
            // Above vmax a value reads the last interval at fraction 1: a + 1·(b − a), which
            // is b exactly only where a = b, so both of its nodes must be clear.
            (
                !clear_node(&coef, &step_tables, 0),
                !(clear_node(&coef, &step_tables, last)
                    && clear_node(&coef, &step_tables, last - 1)),
            ),
        );
        Tables {
            tf: tf.clone(),
            vmin: tf.vmin,
            scale,
            last,
            last_f: last as f64,
            coef,
            interval,
            refinements,
            sub_exact: refined
                .iter()
                .flat_map(|(_, e)| e.iter().copied())
                .collect(),
            steps: step_tables,
            opacity,
        }
    }

    /// Which value intervals classify to zero opacity, for empty-space skipping.
    pub fn opacity(&self) -> &OpacityPrefix {
        &self.opacity
    }

    /// Whether these are the tables of `tf` for `steps` (bit for bit).
    pub fn is_for(&self, tf: &TransferFunction, steps: &[f64]) -> bool {
        self.tf == *tf
            && self.steps.len() == steps.len()
            && self
                .steps
                .iter()
                .zip(steps)
                .all(|(s, &len)| s.len.to_bits() == len.to_bits())
    }

    /// The full-step table of level `level` (clamped to the levels given).
    #[inline]
    pub fn step_table(&self, level: usize) -> &StepTable {
        &self.steps[level.min(self.steps.len() - 1)]
    }

    /// Node index (into the node arrays) and fraction of value `v` (clamped to the range)
    /// where interpolation is accurate; `Err(true)` where `v` needs the exact classification,
    /// `Err(false)` if it is not finite.
    #[inline(always)]
    fn locate(&self, v: f64) -> Result<(usize, f64), bool> {
        if !v.is_finite() {
            return Err(false);
        }
        let x = ((v - self.vmin) * self.scale).clamp(0.0, self.last_f);
        // Through i64: the f64 ↔ i64 conversions are single instructions, usize's are not.
        let i = (x as i64).min(self.last as i64 - 1);
        let f = x - i as f64;
        match self.interval.get(i as usize).copied().unwrap_or(EXACT) {
            INTERPOLATED => Ok((i as usize, f)),
            EXACT => Err(true),
            r => self.locate_refined(r as usize - 1, f),
        }
    }

    /// [`Tables::locate`] in refined interval number `r`, at fraction `f` of it.
    #[inline]
    fn locate_refined(&self, r: usize, f: f64) -> Result<(usize, f64), bool> {
        let Some(rf) = self.refinements.get(r) else {
            return Err(true);
        };
        let y = f * rf.parts as f64;
        let s = (y as usize).min(rf.parts - 1);
        if self.sub_exact.get(rf.flag + s).copied().unwrap_or(true) {
            return Err(true);
        }
        Ok((rf.node + s, y - s as f64))
    }

    /// Emission and absorption per unit length at value `v` (non-finite → none).
    #[inline(always)]
    pub fn coef(&self, v: f64) -> Coef {
        match self.locate(v) {
            Ok((i, f)) => Coef::from(lerp(&self.coef, i, f)),
            Err(true) => self.exact_coef(v),
            Err(false) => Coef::default(),
        }
    }

    /// The exact classification, out of line: rare, and it would crowd the hot loops.
    #[cold]
    #[inline(never)]
    fn exact_coef(&self, v: f64) -> Coef {
        self.tf.coef(v)
    }
}

impl StepTable {
    /// Premultiplied colour and transparency of a full step at value `v` (non-finite →
    /// transparent).
    #[inline(always)]
    pub fn at(&self, tables: &Tables, v: f64) -> ([f64; 3], f64) {
        match tables.locate(v) {
            Ok((i, f)) => {
                let e = lerp(&self.entries, i, f);
                ([e[0], e[1], e[2]], e[3])
            }
            Err(true) => tables.exact_coef(v).homogeneous(self.len),
            Err(false) => ([0.0; 3], 1.0),
        }
    }
}

/// Per interval between even nodes j and j + 1 (the partition [`Tables::locate`] uses):
/// whether a value in it can classify to anything but η = 0, κ = 0 and a full step to
/// anything but b = 0, T = 1. Transparent only where it is read by interpolation between
/// two nodes that are exactly so (interpolating equal values gives them back exactly); a
/// refined or exactly classified interval counts as visible (it lies next to opacity near
/// 1, where the interpolation error is large, never inside a transparent stretch).
fn visible_intervals(
    coef: &[[f64; 4]],
    interval: &[u32],
    steps: &[StepTable],
    last: usize,
) -> Vec<bool> {
    let clear = |i: usize| clear_node(coef, steps, i);
    (0..last)
        .map(|j| !(interval.get(j) == Some(&INTERPOLATED) && clear(j) && clear(j + 1)))
        .collect()
}

/// Whether even node `i` classifies to η = 0, κ = 0 and full steps to b = 0, T = 1 (values
/// clamped to an end of the range read node 0 or `last` exactly: fraction 0 of the interval,
/// or of its first sub-interval, whose first node has the same value).
fn clear_node(coef: &[[f64; 4]], steps: &[StepTable], i: usize) -> bool {
    coef.get(i).is_some_and(|c| c.iter().all(|&x| x == 0.0))
        && steps.iter().all(|s| {
            s.entries
                .get(i)
                .is_some_and(|e| e[0] == 0.0 && e[1] == 0.0 && e[2] == 0.0 && e[3] == 1.0)
        })
}

/// Linear interpolation between nodes `i` and `i + 1` of `t` (`i + 1` clamped to the table).
#[inline(always)]
fn lerp(t: &[[f64; 4]], i: usize, f: f64) -> [f64; 4] {
    let (Some(a), Some(b)) = (t.get(i), t.get(i + 1).or(t.get(i))) else {
        return [0.0, 0.0, 0.0, 1.0];
    };
    // Spelled out: `[_; 4].map` is not always inlined, and this runs once per sample.
    [
        a[0] + f * (b[0] - a[0]),
        a[1] + f * (b[1] - a[1]),
        a[2] + f * (b[2] - a[2]),
        a[3] + f * (b[3] - a[3]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The largest difference, over the levels' steps and the colour and transparency of a
    /// step, between the tables `t` and the exact classification of `tf` at value `v`.
    fn step_error(tf: &TransferFunction, t: &Tables, steps: &[f64], v: f64) -> f64 {
        let want = tf.coef(v);
        let mut worst = 0.0_f64;
        for (l, &len) in steps.iter().enumerate() {
            let (wb, wt) = want.homogeneous(len);
            let (gb, gt) = t.step_table(l).at(t, v);
            worst = worst.max((wt - gt).abs());
            for ch in 0..3 {
                worst = worst.max((wb[ch] - gb[ch]).abs());
            }
        }
        worst
    }

    #[test]
    fn tables_match_the_transfer_function() {
        let tf = TransferFunction::new(
            -1.0,
            2.0,
            vec![
                [0.0, 0.0, 0.0, 0.0],
                [0.1, 0.3, 0.9, 0.05],
                [0.3, 0.9, 0.3, 0.2],
                [1.0, 0.8, 0.1, 0.4],
                [1.0, 0.2, 0.1, 0.999],
            ],
        )
        .unwrap()
        .with_unit_distance(0.3)
        .unwrap();
        let steps = [0.02, 0.005];
        let t = Tables::new(&tf, &steps);
        let (mut worst_c, mut worst_s): (f64, f64) = (0.0, 0.0);
        for i in 0..=30_000 {
            let v = -1.5 + 4.0 * i as f64 / 30_000.0;
            let (want, got) = (tf.coef(v), t.coef(v));
            worst_c = worst_c.max((want.kappa - got.kappa).abs());
            worst_s = worst_s.max(step_error(&tf, &t, &steps, v));
        }
        // The checked tolerance, up to what lies between the quarter points (the opacity
        // runs to 0.999, where interpolation fails and exact classification takes over).
        assert!(
            worst_c * steps[0] < 2e-6 && worst_s < 2e-6,
            "κΔ {:e}, step {worst_s:e}",
            worst_c * steps[0]
        );
        // Some intervals are refined, and fewer of their sub-intervals are classified exactly.
        let refined = t.interval.iter().filter(|&&i| i != INTERPOLATED).count();
        let exact = t.sub_exact.iter().filter(|&&e| e).count();
        assert!(refined > 0 && refined < 100, "{refined} refined intervals");
        assert!(exact < t.sub_exact.len() / 4, "{exact} exact sub-intervals");
        assert!(!t.interval.contains(&EXACT));
        // Table entries are nodes: exact there, and outside the range clamped.
        for v in [-1.0, -0.25, 0.5, 1.25, 2.0, 7.0] {
            let (want, got) = (tf.coef(v), t.coef(v));
            assert!(
                (want.kappa - got.kappa).abs() <= 1e-12 * want.kappa.max(1.0),
                "{v}"
            );
        }
        assert_eq!(t.coef(f64::NAN), Coef::default());
        assert_eq!(t.step_table(1).at(&t, f64::NAN), ([0.0; 3], 1.0));
    }

    #[test]
    fn tables_refine_towards_full_opacity() {
        // The benchmark's transfer function: 256 entries, opacity ramp 0 → 1 (κ unbounded
        // at the top), unit distance a few steps.
        let table: Vec<[f64; 4]> = (0..256)
            .map(|i| {
                let a = i as f64 / 255.0;
                [a, 0.5, 1.0 - a, a]
            })
            .collect();
        let tf = TransferFunction::new(0.0, 1.0, table)
            .unwrap()
            .with_unit_distance(2.75)
            .unwrap();
        let steps = [0.5, 0.25, 0.125];
        let t = Tables::new(&tf, &steps);
        let (samples, mut exact, mut worst) = (200_000, 0, 0.0_f64);
        for i in 0..=samples {
            let v = i as f64 / samples as f64;
            if t.locate(v) == Err(true) {
                exact += 1;
            }
            worst = worst.max(step_error(&tf, &t, &steps, v));
        }
        assert!(worst < 2e-6, "step error {worst:e}");
        // Without refinement the top ~10 % of the range needed the exact classification.
        assert!(
            exact * 100 < samples,
            "{exact} of {samples} values classified exactly"
        );
        assert!(exact > 0, "the last sub-interval cannot be interpolated");
    }
}
