//! Transfer functions T : Im(f) → (η_r, η_g, η_b, χ) as a lookup table (thesis 3.4.1) and
//! the choice between post- and pre-classification.

use super::exp::exp_neg;
use crate::Error;

/// Where the transfer function is applied relative to interpolation (thesis 3.4.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Classification {
    /// Interpolate the data, then classify: C_post(x) = T ∘ I_data(f)(x). The default, because
    /// only this order can reconstruct T ∘ f faithfully when T has high frequencies (3.4.1,
    /// Fig. 3.9: pre-classification aliases).
    #[default]
    Post,
    /// Classify the samples, then interpolate the radiometric coefficients:
    /// C_pre(x) = I_color(T ∘ f)(x). For vertex data the 8 corners of the cell are classified
    /// and their emission η = c·κ and absorption κ interpolated trilinearly (the thesis
    /// interpolates "the resulting emission and absorption coefficients"). Cell data is
    /// sampled nearest-neighbour, where both orders coincide.
    Pre,
}

/// Emission and absorption coefficients at one point: η (per channel, per unit length) and κ
/// (per unit length). The colour of the emission–absorption model is c = η / κ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Coef {
    pub q: [f64; 3],
    pub kappa: f64,
}

impl Coef {
    /// Emission and transparency of a homogeneous segment of length `len`: T = e^{−κ·len} and
    /// b = ∫ η e^{−κ(len−s)} ds = (η/κ)(1 − T) (eq. 3.9, 3.10 with constant coefficients).
    #[inline]
    pub fn homogeneous(&self, len: f64) -> ([f64; 3], f64) {
        let tau = self.kappa * len;
        if (0.0..SERIES_TAU).contains(&tau) {
            // g(τ) = (1 − e^{−τ})/τ = Σ_j (−τ)^j/(j+1)!, j ≤ 6 (remainder < τ⁷/8! < 10⁻¹³
            // for τ < 1/16), by Estrin's scheme: b = η·len·g and T = 1 − τ·g need neither the
            // exponential nor the division by κ, and b keeps its relative precision where
            // 1 − T cancels. Most last, partial steps of a ray segment take this path.
            let t2 = tau * tau;
            let p01 = 1.0 - tau * 0.5;
            let p23 = (1.0 / 6.0) - tau * (1.0 / 24.0);
            let p45 = (1.0 / 120.0) - tau * (1.0 / 720.0);
            let g = p01 + t2 * (p23 + t2 * (p45 + t2 * (1.0 / 5_040.0)));
            let f = len * g;
            return (self.q.map(|q| q * f), 1.0 - tau * g);
        }
        let t = exp_neg(tau);
        let b = if tau > 1e-12 {
            let f = (1.0 - t) / self.kappa;
            self.q.map(|q| q * f)
        } else {
            self.q.map(|q| q * len)
        };
        (b, t)
    }

    /// Trilinear combination of 8 corner coefficients with weights `w`.
    #[inline]
    pub fn blend(corners: &[Coef; 8], w: &[f64; 8]) -> Coef {
        let mut out = Coef::default();
        for (c, wi) in corners.iter().zip(w) {
            for (o, q) in out.q.iter_mut().zip(c.q) {
                *o += wi * q;
            }
            out.kappa += wi * c.kappa;
        }
        out
    }
}

/// Optical depths below this take the series of [`Coef::homogeneous`].
const SERIES_TAU: f64 = 0.0625;

/// Largest table opacity used: α = 1 would mean κ = ∞, and η = c·κ must stay finite.
const MAX_ALPHA: f64 = 1.0 - 1e-12;

/// An RGBA lookup table over [vmin, vmax] with linear interpolation between its N entries
/// (entry 0 at vmin, entry N−1 at vmax, values outside clamped), as the four user-defined
/// tables of 3.4.1.
///
/// Colours are the emitted colour c ∈ [0, 1] of the emission–absorption model (3.4.2, with
/// η = c·κ, so that a homogeneous segment of length Δ emits c·(1 − e^{−κΔ})). The alpha entry
/// α_0 is the opacity of a segment of length u = [`TransferFunction::unit_distance`] (the
/// reference distance Δ_0 of eq. 5.2, VTK's "scalar opacity unit distance"):
/// κ = −ln(1 − α_0) / u per unit length (eq. 3.18, 5.2),
/// which is what makes images independent of the sample distance. α_0 is capped at 1 − 10⁻¹²
/// so that κ stays finite.
#[derive(Clone, Debug, PartialEq)]
pub struct TransferFunction {
    pub(super) vmin: f64,
    pub(super) vmax: f64,
    pub(super) table: Vec<[f64; 4]>,
    unit_distance: f64,
}

impl TransferFunction {
    /// A table of `table.len() ≥ 1` RGBA entries spread evenly over [vmin, vmax]; unit
    /// distance 1. Fails unless vmin < vmax are finite and every entry lies in [0, 1].
    pub fn new(vmin: f64, vmax: f64, table: Vec<[f64; 4]>) -> Result<Self, Error> {
        if !(vmin.is_finite() && vmax.is_finite() && vmin < vmax) {
            return Err(Error::InvalidArgument(format!(
                "transfer function range [{vmin}, {vmax}] must be finite with vmin < vmax"
            )));
        }
        if table.is_empty() {
            return Err(Error::InvalidArgument(
                "transfer function table has no entries".into(),
            ));
        }
        if let Some((i, e)) = table
            .iter()
            .enumerate()
            .find(|(_, e)| e.iter().any(|x| !(0.0..=1.0).contains(x)))
        {
            return Err(Error::InvalidArgument(format!(
                "transfer function entry {i} {e:?} is not in [0, 1]"
            )));
        }
        Ok(TransferFunction {
            vmin,
            vmax,
            table,
            unit_distance: 1.0,
        })
    }

    /// The same colour and opacity for every value.
    pub fn constant(vmin: f64, vmax: f64, rgba: [f64; 4]) -> Result<Self, Error> {
        Self::new(vmin, vmax, vec![rgba])
    }

    /// Sets the length u whose opacity the table's alpha entries give (finite, > 0).
    pub fn with_unit_distance(mut self, unit_distance: f64) -> Result<Self, Error> {
        if !(unit_distance.is_finite() && unit_distance > 0.0) {
            return Err(Error::InvalidArgument(format!(
                "opacity unit distance {unit_distance} must be finite and positive"
            )));
        }
        self.unit_distance = unit_distance;
        Ok(self)
    }

    pub fn range(&self) -> (f64, f64) {
        (self.vmin, self.vmax)
    }
    pub fn table(&self) -> &[[f64; 4]] {
        &self.table
    }
    pub fn unit_distance(&self) -> f64 {
        self.unit_distance
    }

    /// The interpolated RGBA entry at value `v` (clamped to the range; non-finite → all 0).
    pub fn lookup(&self, v: f64) -> [f64; 4] {
        if !v.is_finite() {
            return [0.0; 4];
        }
        let n = self.table.len();
        let x = ((v - self.vmin) / (self.vmax - self.vmin)).clamp(0.0, 1.0) * (n - 1) as f64;
        // x ≥ 0: truncation is the floor (`floor` itself is a libm call on baseline x86-64).
        let i = (x as usize).min(n - 1);
        let j = (i + 1).min(n - 1);
        let f = x - i as f64;
        let (a, b) = (self.table[i], self.table[j]);
        [0, 1, 2, 3].map(|k| a[k] + f * (b[k] - a[k]))
    }

    /// Emission and absorption per unit length at value `v`.
    pub(crate) fn coef(&self, v: f64) -> Coef {
        self.coef_of(self.lookup(v))
    }

    /// Emission and absorption per unit length of the RGBA entry `rgba`: κ = −ln(1 − α_0)/u
    /// (eq. 3.18, 5.2), η = c·κ.
    fn coef_of(&self, [r, g, b, a]: [f64; 4]) -> Coef {
        let kappa = -(-a.min(MAX_ALPHA)).ln_1p() / self.unit_distance;
        Coef {
            q: [r * kappa, g * kappa, b * kappa],
            kappa,
        }
    }
}

impl From<[f64; 4]> for Coef {
    #[inline]
    fn from(c: [f64; 4]) -> Coef {
        Coef {
            q: [c[0], c[1], c[2]],
            kappa: c[3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookup_interpolates_and_clamps() {
        let tf = TransferFunction::new(
            -1.0,
            1.0,
            vec![
                [0.0, 0.0, 0.0, 0.0],
                [1.0, 0.5, 0.0, 0.4],
                [0.0, 1.0, 1.0, 0.8],
            ],
        )
        .unwrap();
        assert_eq!(tf.lookup(-1.0), [0.0; 4]);
        assert_eq!(tf.lookup(-5.0), [0.0; 4]);
        assert_eq!(tf.lookup(1.0), [0.0, 1.0, 1.0, 0.8]);
        assert_eq!(tf.lookup(7.0), [0.0, 1.0, 1.0, 0.8]);
        let m = tf.lookup(0.5);
        for (a, b) in m.iter().zip([0.5, 0.75, 0.5, 0.6]) {
            assert!((a - b).abs() < 1e-15);
        }
        assert_eq!(tf.lookup(f64::NAN), [0.0; 4]);
    }

    #[test]
    fn homogeneous_matches_the_closed_form_on_both_sides_of_the_series() {
        // b = (η/κ)(1 − e^{−τ}) with 1 − e^{−τ} from expm1 (no cancellation), T = e^{−τ}.
        let mut worst: f64 = 0.0;
        for i in 0..4_000 {
            let tau = i as f64 * 5e-5 + (i % 3) as f64 * 1e-9;
            for kappa in [1e-3, 0.7, 40.0] {
                let c = Coef {
                    q: [0.3 * kappa, 2.0 * kappa, 0.0],
                    kappa,
                };
                let len = tau / kappa;
                let (b, t) = c.homogeneous(len);
                let one_minus_t = -(-tau).exp_m1();
                let want_b = c.q.map(|q| {
                    if tau > 0.0 {
                        q / kappa * one_minus_t
                    } else {
                        0.0
                    }
                });
                worst = worst.max(((t - (-tau).exp()) / (-tau).exp()).abs());
                for ch in 0..3 {
                    let scale = want_b[ch].abs().max(1e-300);
                    if want_b[ch] != 0.0 {
                        worst = worst.max(((b[ch] - want_b[ch]) / scale).abs());
                    }
                }
            }
        }
        assert!(worst < 1e-12, "relative error {worst:e}");
        // Zero depth: transparent and no emission; NaN stays NaN.
        let c = Coef {
            q: [1.0; 3],
            kappa: 2.0,
        };
        assert_eq!(c.homogeneous(0.0), ([0.0; 3], 1.0));
        assert!(c.homogeneous(f64::NAN).1.is_nan());
    }

    #[test]
    fn opacity_is_per_unit_distance() {
        let tf = TransferFunction::constant(0.0, 1.0, [0.5, 0.25, 1.0, 0.3])
            .unwrap()
            .with_unit_distance(0.2)
            .unwrap();
        let c = tf.coef(0.5);
        // A segment of the unit distance has the table's opacity.
        assert!(((1.0 - (-c.kappa * 0.2).exp()) - 0.3).abs() < 1e-14);
        assert!((c.q[1] - 0.25 * c.kappa).abs() < 1e-15);
        let opaque = TransferFunction::constant(0.0, 1.0, [1.0; 4]).unwrap();
        assert!(opaque.coef(0.0).kappa.is_finite());
    }
}
