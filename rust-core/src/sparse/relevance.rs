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
    /// Ranges of the values; relevant where the bound on the opacity exceeds the threshold
    /// on Ã of a voxel's diagonal (the diagonal correction solved for Ã once).
    Opacity { bound: OpacityBound, alpha_min: f64 },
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
                Ok(Criterion::Opacity {
                    bound: OpacityBound::new(tf),
                    alpha_min,
                })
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
        matches!(self, Criterion::Opacity { .. })
    }

    /// The map applied to every sample before ranges are taken.
    pub fn map(&self, v: f64) -> f64 {
        match self {
            Criterion::Opacity { .. } => v,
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
            Criterion::Opacity { bound, alpha_min } => bound.max(lo, hi) > *alpha_min,
            Criterion::Labels(_) => hi >= 0.5,
        }
    }
}

/// The largest opacity of a piecewise-linear table over any value interval in O(1): the ends
/// by lookup and the table entries strictly inside by a sparse table of maxima. A transfer
/// function change rebuilds this (O(N log N) for N entries), not the pyramid.
pub(crate) struct OpacityBound {
    tf: TransferFunction,
    /// `max[k][i]` = the largest alpha of entries i..i+2^k.
    max: Vec<Vec<f64>>,
}

impl OpacityBound {
    pub fn new(tf: &TransferFunction) -> OpacityBound {
        let mut max = vec![tf.table().iter().map(|e| e[3]).collect::<Vec<f64>>()];
        let mut w = 1;
        while 2 * w <= max[0].len() {
            let prev = &max[max.len() - 1];
            let next = (0..prev.len() - w)
                .map(|i| prev[i].max(prev[i + w]))
                .collect();
            max.push(next);
            w *= 2;
        }
        OpacityBound {
            tf: tf.clone(),
            max,
        }
    }

    /// max α(v) over v ∈ [lo, hi] (lo ≤ hi), with α the table's linear interpolation,
    /// clamped outside its range.
    pub fn max(&self, lo: f64, hi: f64) -> f64 {
        let ends = self.tf.lookup(lo)[3].max(self.tf.lookup(hi)[3]);
        let n = self.max[0].len();
        if n < 2 {
            return ends;
        }
        let (vmin, vmax) = self.tf.range();
        let x = |v: f64| (v - vmin) / (vmax - vmin) * (n - 1) as f64;
        // Entries with lo < v_i < hi: the maximum of a piecewise-linear function over an
        // interval lies at an end or at a knot inside.
        let first = (x(lo).floor() + 1.0).max(0.0);
        let last = (x(hi).ceil() - 1.0).min((n - 1) as f64);
        if first > last {
            return ends;
        }
        let (i, j) = (first as usize, last as usize);
        let k = (usize::BITS - 1 - (j - i + 1).leading_zeros()) as usize;
        let w = 1usize << k;
        ends.max(self.max[k][i]).max(self.max[k][j + 1 - w])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: the ends and every knot inside.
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
    fn opacity_bound_matches_brute_force() {
        let table: Vec<[f64; 4]> = (0..37)
            .map(|i| [0.5, 0.5, 0.5, ((i * 7919) % 101) as f64 / 100.0])
            .collect();
        let tf = TransferFunction::new(-2.0, 5.0, table).unwrap();
        let b = OpacityBound::new(&tf);
        let mut s = 1u64;
        for _ in 0..5000 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let a = -4.0 + 11.0 * ((s >> 11) as f64 / (1u64 << 53) as f64);
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let c = -4.0 + 11.0 * ((s >> 11) as f64 / (1u64 << 53) as f64);
            let (lo, hi) = (a.min(c), a.max(c));
            assert_eq!(b.max(lo, hi), brute(&tf, lo, hi), "[{lo}, {hi}]");
        }
        // A point interval and the exact knots.
        assert_eq!(b.max(1.0, 1.0), tf.lookup(1.0)[3]);
        assert_eq!(b.max(-2.0, 5.0), brute(&tf, -2.0, 5.0));
    }

    #[test]
    fn the_threshold_is_the_voxel_diagonal_s_and_bad_criteria_fail() {
        let tf = TransferFunction::constant(0.0, 1.0, [1.0, 1.0, 1.0, 0.5]).unwrap();
        let rel = Relevance::Opacity {
            tf,
            threshold: 0.03,
        };
        let c = Criterion::new(&rel, [1.0; 3]).unwrap();
        let Criterion::Opacity { alpha_min, .. } = &c else {
            panic!("opacity criterion expected")
        };
        // Over the voxel diagonal √3, Ã = 1 − 0.97^{1/√3}.
        assert!((alpha_min - (1.0 - 0.97f64.powf(1.0 / 3f64.sqrt()))).abs() < 1e-15);
        assert!(c.relevant([0.0, 0.5]));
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
