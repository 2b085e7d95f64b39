//! The temporal interpolants of 5.6.2 as weights over key-frame samples, and the blend.
//!
//! Piecewise linear (eq. 5.6), cubic Hermite (eq. 5.7–5.8) with Catmull-Rom derivatives and
//! Hermite with flux derivatives are all linear in the samples they read: f(t) = Σ_k w_k s_k.
//! Computing the weights once per time and then one fused multiply-add pass per source keeps
//! the blend at memory speed, and makes the result at a key frame's own time that frame's
//! samples exactly (weight 1 on it, 0 elsewhere, zero weights skipped).

use rayon::prelude::*;

use crate::model::Samples;
use crate::Error;

/// Index `i` of the interval [t_i, t_{i+1}] holding `t`, and s = (t − t_i)/(t_{i+1} − t_i).
pub(crate) fn interval(times: &[f64], t: f64) -> Result<(usize, f64), Error> {
    let (first, last) = (times[0], times[times.len() - 1]);
    if !t.is_finite() || t < first || t > last {
        return Err(Error::InvalidArgument(format!(
            "time {t} lies outside the key frames' times [{first}, {last}]"
        )));
    }
    let i = times
        .windows(2)
        .position(|w| t <= w[1])
        .unwrap_or(times.len() - 2);
    Ok((i, (t - times[i]) / (times[i + 1] - times[i])))
}

/// Cubic Hermite basis h00, h10, h01, h11 at s ∈ [0, 1].
fn hermite_basis(s: f64) -> [f64; 4] {
    let (s2, s3) = (s * s, s * s * s);
    [
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    ]
}

/// Weights over all key frames of linear interpolation in interval `i` at `s` (eq. 5.6).
pub(crate) fn linear_weights(n: usize, i: usize, s: f64) -> Vec<f64> {
    let mut w = vec![0.0; n];
    w[i] = 1.0 - s;
    w[i + 1] = s;
    w
}

/// Weights over all key frames of the Catmull-Rom spline in interval `i` at `s` (eq. 5.7–5.8):
/// the derivative at a key frame is the difference quotient of its two neighbours over their
/// time span (unequal spacing allowed), one-sided at the first and last key frame.
pub(crate) fn catmull_rom_weights(times: &[f64], i: usize, s: f64) -> Vec<f64> {
    let n = times.len();
    let dt = times[i + 1] - times[i];
    let [h00, h10, h01, h11] = hermite_basis(s);
    let mut w = vec![0.0; n];
    w[i] += h00;
    w[i + 1] += h01;
    // Derivative at key frame j as weights: (f_hi − f_lo) / (t_hi − t_lo), scaled by `scale`.
    let mut derivative = |j: usize, scale: f64| {
        let lo = j.saturating_sub(1);
        let hi = (j + 1).min(n - 1);
        let span = times[hi] - times[lo];
        w[hi] += scale / span;
        w[lo] -= scale / span;
    };
    derivative(i, dt * h10);
    derivative(i + 1, dt * h11);
    w
}

/// Weights of value and derivative samples for Hermite interpolation with known derivatives
/// (flux-based, eq. 5.9–5.10): [f_i, f_{i+1}, f'_i, f'_{i+1}].
pub(crate) fn hermite_weights(dt: f64, s: f64) -> [f64; 4] {
    let [h00, h10, h01, h11] = hermite_basis(s);
    [h00, h01, dt * h10, dt * h11]
}

/// Σ_k w_k · source_k over one patch; single precision if every source is (whatever the
/// weights, so that one field keeps one precision at every time). Zero weights are skipped.
pub(crate) fn blend(sources: &[(&Samples, f64)]) -> Samples {
    let n = sources.first().map(|(s, _)| s.len()).unwrap_or(0);
    let single = sources.iter().all(|(s, _)| matches!(s, Samples::F32(_)));
    let used: Vec<(&Samples, f64)> = sources
        .iter()
        .filter(|(_, w)| *w != 0.0)
        .map(|(s, w)| (*s, *w))
        .collect();
    let f32s: Option<Vec<(&[f32], f64)>> = used
        .iter()
        .map(|(s, w)| match s {
            Samples::F32(v) => Some((v.as_slice(), *w)),
            Samples::F64(_) => None,
        })
        .collect();
    let f64s: Option<Vec<(&[f64], f64)>> = used
        .iter()
        .map(|(s, w)| match s {
            Samples::F64(v) => Some((v.as_slice(), *w)),
            Samples::F32(_) => None,
        })
        .collect();
    if let (true, Some(srcs)) = (single, &f32s) {
        Samples::from_f32(blend_one_type(srcs, n, |x| x as f32))
    } else if let Some(srcs) = &f64s {
        Samples::from_f64(blend_one_type(srcs, n, |x| x))
    } else if single {
        let mut out = vec![0.0f32; n];
        blend_into(&used, &mut out, |x| x as f32);
        Samples::from_f32(out)
    } else {
        let mut out = vec![0.0f64; n];
        blend_into(&used, &mut out, |x| x);
        Samples::from_f64(out)
    }
}

/// The blend of sources of one precision, element by element into a fresh vector (no pass to
/// zero it first): memory speed. The sum runs over the sources in order from 0, as in
/// [`blend_into`], so both give the same bits.
fn blend_one_type<S, T>(srcs: &[(&[S], f64)], n: usize, cast: impl Fn(f64) -> T + Sync) -> Vec<T>
where
    S: Copy + Into<f64> + Sync,
    T: Send,
{
    (0..n)
        .into_par_iter()
        .with_min_len(1 << 14)
        .map(|i| cast(srcs.iter().fold(0.0, |acc, (s, w)| acc + w * s[i].into())))
        .collect()
}

/// The blend in chunks small enough for the cache: each source is read once and the output
/// written once (memory speed). Every element sees the same operations in the same order
/// whatever the chunking, so the result does not depend on the number of threads.
fn blend_into<T: Send>(used: &[(&Samples, f64)], out: &mut [T], cast: impl Fn(f64) -> T + Sync) {
    const CHUNK: usize = 4096;
    out.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
        let range = c * CHUNK..c * CHUNK + out.len();
        let mut acc = [0.0f64; CHUNK];
        let acc = &mut acc[..out.len()];
        for (s, w) in used {
            match s {
                Samples::F32(v) => {
                    for (a, x) in acc.iter_mut().zip(&v[range.clone()]) {
                        *a += w * f64::from(*x);
                    }
                }
                Samples::F64(v) => {
                    for (a, x) in acc.iter_mut().zip(&v[range.clone()]) {
                        *a += w * x;
                    }
                }
            }
        }
        for (o, a) in out.iter_mut().zip(acc.iter()) {
            *o = cast(*a);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_reproduce_polynomials_and_key_frames() {
        let times = [0.0, 0.7, 1.5, 2.1];
        // Catmull-Rom reproduces linear functions exactly, on unequal spacing too.
        for s in [0.0, 0.25, 0.5, 0.9, 1.0] {
            let w = catmull_rom_weights(&times, 1, s);
            let t = times[1] + s * (times[2] - times[1]);
            let f: f64 = w
                .iter()
                .zip(times)
                .map(|(w, tk)| w * (3.0 * tk - 1.0))
                .sum();
            assert!((f - (3.0 * t - 1.0)).abs() < 1e-12, "s={s}: {f}");
            let sum: f64 = w.iter().sum();
            assert!((sum - 1.0).abs() < 1e-12);
        }
        assert_eq!(catmull_rom_weights(&times, 1, 0.0)[1], 1.0);
        assert_eq!(linear_weights(4, 2, 0.0), vec![0.0, 0.0, 1.0, 0.0]);
        // Hermite with exact derivatives reproduces cubics.
        let f = |t: f64| t * t * t - 2.0 * t;
        let df = |t: f64| 3.0 * t * t - 2.0;
        let (a, b) = (0.5, 1.25);
        for s in [0.1, 0.5, 0.8] {
            let w = hermite_weights(b - a, s);
            let got = w[0] * f(a) + w[1] * f(b) + w[2] * df(a) + w[3] * df(b);
            assert!((got - f(a + s * (b - a))).abs() < 1e-12);
        }
    }

    #[test]
    fn interval_lookup_and_range() {
        let times = [0.0, 1.0, 3.0];
        assert_eq!(interval(&times, 0.0).unwrap(), (0, 0.0));
        assert_eq!(interval(&times, 2.0).unwrap(), (1, 0.5));
        assert_eq!(interval(&times, 3.0).unwrap(), (1, 1.0));
        assert!(interval(&times, 3.5).is_err());
        assert!(interval(&times, f64::NAN).is_err());
    }

    #[test]
    fn blend_keeps_precision_and_key_frames_exactly() {
        let a = Samples::from_f32(vec![1.1, 2.2, 3.3]);
        let b = Samples::from_f32(vec![5.0, 6.0, 7.0]);
        assert_eq!(blend(&[(&a, 1.0), (&b, 0.0)]), a);
        let c = Samples::from_f64(vec![0.0, 0.0, 0.0]);
        assert!(matches!(blend(&[(&a, 0.5), (&c, 0.5)]), Samples::F64(_)));
        // One precision at every time: a zero-weight f64 source still makes the result f64.
        assert_eq!(
            blend(&[(&a, 1.0), (&c, 0.0)]),
            Samples::from_f64(vec![1.1f32 as f64, 2.2f32 as f64, 3.3f32 as f64])
        );
    }
}
