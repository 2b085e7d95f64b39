//! Which cells are relevant (thesis 4.4.3, eq. 4.14): by opacity under a transfer function
//! (4.4.6) or by membership in a set of labels (a segmented image).

use crate::render::TransferFunction;
use crate::Error;

/// The importance criterion R of eq. 4.14.
#[derive(Clone, Debug)]
pub enum Relevance {
    /// A cell is relevant when the opacity it may reach along its diagonal d exceeds
    /// `threshold`: with Ã the largest table opacity over the cell's value range (defined for
    /// the transfer function's unit distance u), 1 − (1 − Ã)^{d/u} > `threshold` (4.4.6).
    Opacity {
        tf: TransferFunction,
        /// α_thres in (0, 1); the thesis' and VTK-like default is 0.03.
        threshold: f64,
    },
    /// A cell is relevant when one of the samples its interpolant reads equals one of these
    /// labels.
    Labels(Vec<f64>),
}

/// The default α_thres of [`Relevance::Opacity`].
pub const DEFAULT_OPACITY_THRESHOLD: f64 = 0.03;

/// [`Relevance`] ready to test cell ranges: the map applied to the samples before the range
/// pyramid is taken, and the test of a mapped range per level.
pub(crate) enum Criterion {
    /// Ranges of the values; relevant where they meet the values whose opacity exceeds the
    /// threshold on Ã of a voxel's diagonal (the diagonal correction solved for Ã once).
    Opacity(Visible),
    /// Ranges of the label indicator (1 for a label, else 0); relevant where the max is 1.
    Labels(Vec<f64>),
}

impl Criterion {
    /// Checks `rel` and solves its threshold for cells of size `h`, the voxels'.
    ///
    /// Coarse cells are tested against the voxels' threshold too: a coarse cell must be
    /// refined when a voxel below it may be relevant, and its value range contains theirs, so
    /// this tags every ancestor of a relevant voxel and few others (a superset of eq. 4.15's
    /// OR without a pass over the voxels). 4.4.6's threshold for the coarse cell's own,
    /// longer diagonal would tag more: a long diagonal reaches α_thres with less opacity.
    pub fn new(rel: &Relevance, h: [f64; 3]) -> Result<Criterion, Error> {
        match rel {
            Relevance::Opacity { tf, threshold } => {
                if !(*threshold > 0.0 && *threshold < 1.0) {
                    return Err(Error::InvalidArgument(format!(
                        "opacity threshold {threshold} must lie in (0, 1)"
                    )));
                }
                let u = tf.unit_distance();
                // 1 − (1 − Ã)^{d/u} > α_t  ⇔  Ã > 1 − (1 − α_t)^{u/d}.
                let d = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
                let alpha_min = 1.0 - (1.0 - threshold).powf(u / d);
                Ok(Criterion::Opacity(Visible::new(tf, alpha_min)))
            }
            Relevance::Labels(labels) => {
                if labels.is_empty() {
                    return Err(Error::InvalidArgument("the label set is empty".into()));
                }
                if let Some(l) = labels.iter().find(|l| !l.is_finite()) {
                    return Err(Error::InvalidArgument(format!("label {l} is not finite")));
                }
                Ok(Criterion::Labels(labels.clone()))
            }
        }
    }

    /// Whether the pyramid of this criterion is that of the values themselves (and so may be
    /// reused for any transfer function).
    pub fn on_values(&self) -> bool {
        matches!(self, Criterion::Opacity(_))
    }

    /// The map applied to every sample before ranges are taken.
    pub fn map(&self, v: f64) -> f64 {
        match self {
            Criterion::Opacity(_) => v,
            Criterion::Labels(set) => {
                if set.contains(&v) {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// Whether a cell whose mapped samples span `[lo, hi]` may hold a relevant voxel.
    #[inline]
    pub fn relevant(&self, [lo, hi]: [f64; 2]) -> bool {
        match self {
            Criterion::Opacity(visible) => visible.meets(lo, hi),
            Criterion::Labels(_) => hi >= 0.5,
        }
    }
}

/// The values whose opacity exceeds a threshold t: for a piecewise-linear table, a union of
/// open intervals, found once per transfer function (O(N) for N entries). A cell is relevant
/// when its value range meets one — the maximum of α over the range exceeds t — which costs
/// a binary search instead of a pass over the table, and no pass over the data.
pub(crate) struct Visible {
    /// Disjoint, ascending (a, b): α(v) > t for a < v < b (±∞ where the table is clamped).
    intervals: Vec<(f64, f64)>,
}

impl Visible {
    pub fn new(tf: &TransferFunction, t: f64) -> Visible {
        let table = tf.table();
        let (vmin, vmax) = tf.range();
        let n = table.len();
        let at = |i: usize| {
            if n == 1 {
                vmin
            } else {
                vmin + (vmax - vmin) * i as f64 / (n - 1) as f64
            }
        };
        // Crossing points are rounded; widening them by this keeps the set a superset.
        let eps = 1e-9 * (vmax - vmin);
        let mut pieces: Vec<(f64, f64)> = Vec::new();
        let mut push = |a: f64, b: f64| match pieces.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => pieces.push((a, b)),
        };
        if table[0][3] > t {
            push(f64::NEG_INFINITY, if n == 1 { f64::INFINITY } else { vmin });
        }
        for i in 0..n.saturating_sub(1) {
            let (a0, a1) = (table[i][3], table[i + 1][3]);
            let (v0, v1) = (at(i), at(i + 1));
            let cross = |f: f64| (v0 + (v1 - v0) * f).clamp(v0, v1);
            match (a0 > t, a1 > t) {
                (true, true) => push(v0, v1),
                (true, false) => push(v0, cross((t - a0) / (a1 - a0)) + eps),
                (false, true) => push(cross((t - a0) / (a1 - a0)) - eps, v1),
                (false, false) => {}
            }
        }
        if n > 1 && table[n - 1][3] > t {
            push(vmax, f64::INFINITY);
        }
        // Knots where α > t are endpoints of the pieces; make them interior by closing gaps of
        // touching pieces (done by `push`) and widening the isolated ones.
        let intervals = pieces
            .into_iter()
            .map(|(a, b)| if a == b { (a - eps, b + eps) } else { (a, b) })
            .collect();
        Visible { intervals }
    }

    /// Whether some v in [lo, hi] has α(v) > t.
    #[inline]
    pub fn meets(&self, lo: f64, hi: f64) -> bool {
        // The first interval ending above lo; it is met when it starts below hi. A knot where α
        // itself exceeds t lies inside a piece (or at its closed end, v0 of (true, _)).
        let i = self.intervals.partition_point(|&(_, b)| b < lo);
        self.intervals
            .get(i)
            .is_some_and(|&(a, b)| a <= hi && b >= lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: the largest α over [lo, hi] — at an end or at a knot inside.
    fn brute(tf: &TransferFunction, lo: f64, hi: f64) -> f64 {
        let (vmin, vmax) = tf.range();
        let n = tf.table().len();
        let mut m = tf.lookup(lo)[3].max(tf.lookup(hi)[3]);
        for (i, e) in tf.table().iter().enumerate() {
            let v = vmin + (vmax - vmin) * i as f64 / (n - 1) as f64;
            if v > lo && v < hi {
                m = m.max(e[3]);
            }
        }
        m
    }

    #[test]
    fn visible_values_match_brute_force() {
        let mut s = 1u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for entries in [2usize, 3, 37] {
            let table: Vec<[f64; 4]> = (0..entries)
                .map(|i| {
                    [
                        0.5,
                        0.5,
                        0.5,
                        if i % 3 == 0 {
                            0.0
                        } else {
                            ((i * 7919) % 101) as f64 / 100.0
                        },
                    ]
                })
                .collect();
            let tf = TransferFunction::new(-2.0, 5.0, table).unwrap();
            for t in [0.0, 0.05, 0.3, 0.99] {
                let vis = Visible::new(&tf, t);
                for _ in 0..3000 {
                    let (a, c) = (-4.0 + 11.0 * next(), -4.0 + 11.0 * next());
                    let (lo, hi) = (a.min(c), a.max(c));
                    let m = brute(&tf, lo, hi);
                    // Exact but for ranges whose maximum is within rounding of t.
                    if (m - t).abs() > 1e-7 {
                        assert_eq!(
                            vis.meets(lo, hi),
                            m > t,
                            "{entries} entries, t {t}, [{lo}, {hi}]: max α {m}"
                        );
                    }
                }
                // Point ranges at the knots.
                for i in 0..entries {
                    let v = -2.0 + 7.0 * i as f64 / (entries - 1) as f64;
                    let m = tf.lookup(v)[3];
                    if (m - t).abs() > 1e-7 {
                        assert_eq!(vis.meets(v, v), m > t, "knot {i}, t {t}");
                    }
                }
            }
        }
        let constant = TransferFunction::constant(0.0, 1.0, [1.0, 1.0, 1.0, 0.4]).unwrap();
        assert!(Visible::new(&constant, 0.3).meets(-10.0, -9.0));
        assert!(!Visible::new(&constant, 0.5).meets(0.0, 1.0));
    }

    #[test]
    fn the_threshold_is_the_voxel_diagonal_s_and_bad_criteria_fail() {
        // Over the voxel diagonal √3 (unit distance 1) the threshold on a table opacity is
        // 1 − 0.97^{1/√3}: a constant opacity just above it is relevant, just below it not.
        let t = 1.0 - 0.97f64.powf(1.0 / 3f64.sqrt());
        for (alpha, relevant) in [(t * 1.001, true), (t * 0.999, false)] {
            let tf = TransferFunction::constant(0.0, 1.0, [1.0, 1.0, 1.0, alpha]).unwrap();
            let rel = Relevance::Opacity {
                tf,
                threshold: 0.03,
            };
            let c = Criterion::new(&rel, [1.0; 3]).unwrap();
            assert_eq!(c.relevant([0.2, 0.5]), relevant, "opacity {alpha}");
        }
        for t in [0.0, 1.0, f64::NAN] {
            let rel = Relevance::Opacity {
                tf: TransferFunction::constant(0.0, 1.0, [1.0; 4]).unwrap(),
                threshold: t,
            };
            assert!(Criterion::new(&rel, [1.0; 3]).is_err());
        }
        assert!(Criterion::new(&Relevance::Labels(vec![]), [1.0; 3]).is_err());
        let labels = Criterion::new(&Relevance::Labels(vec![3.0]), [1.0; 3]).unwrap();
        assert_eq!(labels.map(3.0), 1.0);
        assert_eq!(labels.map(2.0), 0.0);
        assert!(labels.relevant([0.0, 1.0]) && !labels.relevant([0.0, 0.0]));
    }
}
