//! A hand-written e^{−τ}: the last, partial step of every ray segment needs one.

/// e^{−τ} for τ ≥ 0 (and τ = NaN → NaN) to ~10⁻¹⁴ relative, inlined: the last, partial step
/// of every ray segment needs one, and the libm call through the PLT cost as much as all the
/// segment's full steps together. Range reduction τ = k·ln 2 + s, |s| ≤ ln 2 / 2, then
/// e^{−τ} = 2^{−k}·e^{−s} with the Taylor polynomial of degree 11 (remainder < 10⁻¹⁴),
/// evaluated by Estrin's scheme (a short dependency chain: there is no FMA in the baseline
/// x86-64 target, and Horner's 11 dependent multiply-adds would be the latency of the whole
/// step). Results below 2^{−1022} (opaque for any purpose here) flush to 0.
#[inline]
pub(crate) fn exp_neg(tau: f64) -> f64 {
    // ln 2 split as in fdlibm: the high part has trailing zero bits, so k·LN2_HI is exact.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    // 1/j!, folded at compile time.
    const C: [f64; 12] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5_040.0,
        1.0 / 40_320.0,
        1.0 / 362_880.0,
        1.0 / 3_628_800.0,
        1.0 / 39_916_800.0,
    ];
    if tau.is_nan() {
        return tau;
    }
    if tau > 708.0 {
        return 0.0;
    }
    // Nearest integer by truncation (τ ≥ 0); `round` is a libm call without SSE4.1.
    let k = (tau * std::f64::consts::LOG2_E + 0.5) as i64;
    let kf = k as f64;
    let x = -((tau - kf * LN2_HI) - kf * LN2_LO);
    // e^{x} = Σ x^j / j!, j ≤ 11, as pairs (c_j + c_{j+1} x) combined with x², x⁴, x⁸.
    let (x2, pair) = (x * x, |j: usize| C[j] + C[j + 1] * x);
    let x4 = x2 * x2;
    let lo = (pair(0) + x2 * pair(2)) + x4 * (pair(4) + x2 * pair(6));
    let hi = pair(8) + x2 * pair(10);
    let p = lo + (x4 * x4) * hi;
    // 2^{−k} from its exponent bits; k ∈ [0, 1022) here.
    let scale = f64::from_bits(((1023 - k) as u64) << 52);
    p * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_neg_matches_libm() {
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let tau = i as f64 * 1e-3 + (i % 7) as f64 * 1e-7;
            let (a, b) = (exp_neg(tau), (-tau).exp());
            if b > 1e-300 {
                worst = worst.max(((a - b) / b).abs());
            }
        }
        for tau in [0.0, 1e-300, 1e-12, 0.3465, 0.3466, 700.0] {
            let (a, b) = (exp_neg(tau), (-tau).exp());
            assert!(((a - b) / b).abs() < 1e-14, "{tau}: {a} vs {b}");
        }
        assert!(worst < 1e-14, "relative error {worst:e}");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(1e6), 0.0);
        assert_eq!(exp_neg(f64::INFINITY), 0.0);
        assert!(exp_neg(f64::NAN).is_nan());
    }
}
