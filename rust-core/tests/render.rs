//! Volume rendering (thesis 3.4, 4.3, 5.5) checked against analytic results and independent
//! references: Beer–Lambert on constant fields, level independence through opacity
//! correction (eq. 5.2), multi-level vs finest-uniform PSNR, adaptive vs fine fixed stepping,
//! determinism across thread counts, LOD cuts, and input errors.

use std::sync::Arc;

use samr::decompose::{KdNode, KdTree};
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};
use samr::render::{
    render, render_with_progress, render_with_stops, Accumulation, AdaptiveParams, Camera,
    Classification, Image, Integration, RenderCache, RenderParams, TransferFunction,
};
use samr::synthetic::{generate, SynthParams};
use samr::Error;

mod common;
use common::{cross, psnr, ramp_tf, sub};

/// A hierarchy with the boxes of `like` (or one level-0 box of `cells` over [0,1]·scale) and a
/// cell field "c" and vertex field "v" sampling `f` at cell centres and vertices.
fn with_field(like: &Hierarchy, f: &dyn Fn([f64; 3]) -> f64) -> Arc<Hierarchy> {
    with_level_field(like, &|x, _| f(x))
}

/// [`with_field`] with a value that may depend on the level too.
fn with_level_field(like: &Hierarchy, f: &dyn Fn([f64; 3], usize) -> f64) -> Arc<Hierarchy> {
    let mut b = HierarchyBuilder::new(like.origin());
    let c = b.add_field("c", Centering::Cell);
    let v = b.add_field("v", Centering::Vertex);
    let o = like.origin();
    for (l, lv) in like.levels().iter().enumerate() {
        b.add_level(lv.spacing, lv.ratio);
        for &p in &lv.patches {
            let bx = like.patch(p).cells;
            let m = b.add_patch(l, bx).unwrap();
            let h = lv.spacing;
            let cv: Vec<f64> = bx
                .cells()
                .map(|q| f([0, 1, 2].map(|a| o[a] + (q[a] as f64 + 0.5) * h[a]), l))
                .collect();
            let vb = IndexBox::new(bx.lo, bx.hi.map(|x| x + 1));
            let vv: Vec<f64> = vb
                .cells()
                .map(|q| f([0, 1, 2].map(|a| o[a] + q[a] as f64 * h[a]), l))
                .collect();
            b.set_samples(c, l, m, bx, Samples::from_f64(cv)).unwrap();
            b.set_samples(v, l, m, bx, Samples::from_f64(vv)).unwrap();
        }
    }
    b.build().unwrap()
}

/// One level of `n` cells of size `h` from `origin`, fields from `f`.
fn uniform(
    origin: [f64; 3],
    n: [i64; 3],
    h: [f64; 3],
    f: &dyn Fn([f64; 3]) -> f64,
) -> Arc<Hierarchy> {
    let mut b = HierarchyBuilder::new(origin);
    b.add_level(h, [1; 3]);
    b.add_patch(0, IndexBox::new([0; 3], n.map(|x| x - 1)))
        .unwrap();
    let shape = b.build().unwrap();
    with_field(&shape, f)
}

/// The finest level of `h` as one uniform level over the whole domain.
fn finest_uniform(h: &Hierarchy, f: &dyn Fn([f64; 3]) -> f64) -> Arc<Hierarchy> {
    let (lo, hi) = h.domain_bounds();
    let hf = h.level(h.finest_level()).spacing;
    let n = [0, 1, 2].map(|a| ((hi[a] - lo[a]) / hf[a]).round() as i64);
    uniform(lo, n, hf, f)
}

fn generated(seed: u64, ratios: Vec<[i64; 3]>) -> Arc<Hierarchy> {
    generate(&SynthParams {
        seed,
        root_cells: [16, 16, 16],
        ratios,
        spheres: 3,
        band: 0.1,
        ..Default::default()
    })
    .unwrap()
}

fn kd(h: &Arc<Hierarchy>) -> KdTree {
    KdTree::build(h).unwrap()
}

fn max_diff(a: &Image, b: &Image) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    a.rgba
        .iter()
        .zip(&b.rgba)
        .map(|(x, y)| (x - y).abs() as f64)
        .fold(0.0, f64::max)
}

/// Bitwise equality of two images, reporting the largest difference otherwise.
fn assert_same(a: &Image, b: &Image, what: &str) {
    let n = a
        .rgba
        .iter()
        .zip(&b.rgba)
        .filter(|(x, y)| x.to_bits() != y.to_bits())
        .count();
    assert!(
        n == 0 && a.rgba.len() == b.rgba.len(),
        "{what}: {n} channels differ, by up to {}",
        max_diff(a, b)
    );
}

/// Ray parameters inside the box (independent slab test for the reference chord lengths).
fn chord(o: [f64; 3], d: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> f64 {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for a in 0..3 {
        if d[a].abs() < 1e-300 {
            if o[a] < lo[a] || o[a] > hi[a] {
                return 0.0;
            }
        } else {
            let (p, q) = ((lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]);
            t0 = t0.max(p.min(q));
            t1 = t1.min(p.max(q));
        }
    }
    (t1 - t0).max(0.0)
}

fn gaussian(p: [f64; 3]) -> f64 {
    let r2: f64 = (0..3).map(|a| (p[a] - 0.45).powi(2)).sum();
    (-r2 / (2.0 * 0.2 * 0.2)).exp()
}

/// Transparent below 0.35: most of the domain is empty space, as in typical data.
fn sparse_tf() -> TransferFunction {
    TransferFunction::new(
        0.0,
        1.0,
        vec![
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
            [0.2, 0.8, 0.4, 0.1],
            [0.9, 0.7, 0.1, 0.3],
            [1.0, 0.2, 0.1, 0.6],
        ],
    )
    .unwrap()
    .with_unit_distance(0.1)
    .unwrap()
}

fn oblique(width: usize) -> Camera {
    Camera::perspective(
        [2.2, 1.6, 1.9],
        [0.5, 0.5, 0.5],
        [0.0, 0.0, 1.0],
        30.0,
        width,
        width,
    )
}

#[test]
fn beer_lambert_on_constant_fields() {
    // Non-cubic box, so the axis views see three different chord lengths.
    let h = uniform([0.0; 3], [10, 5, 20], [0.1; 3], &|_| 0.3);
    let kd = kd(&h);
    let (lo, hi) = h.domain_bounds();
    let (alpha0, unit) = (0.3, 0.25);
    let rgb = [0.8, 0.4, 0.2];
    let tf = TransferFunction::constant(0.0, 1.0, [rgb[0], rgb[1], rgb[2], alpha0])
        .unwrap()
        .with_unit_distance(unit)
        .unwrap();
    let kappa = -(1.0f64 - alpha0).ln() / unit;
    let cams = [
        // Along x, y, z (chords 1, 0.5, 2), and an oblique view with chords varying per pixel.
        Camera::orthographic(
            [-1.0, 0.25, 1.0],
            [0.5, 0.25, 1.0],
            [0.0, 0.0, 1.0],
            1.2,
            24,
            24,
        ),
        Camera::orthographic(
            [0.5, -1.0, 1.0],
            [0.5, 0.25, 1.0],
            [0.0, 0.0, 1.0],
            1.2,
            24,
            24,
        ),
        Camera::orthographic(
            [0.5, 0.25, -3.0],
            [0.5, 0.25, 1.0],
            [0.0, 1.0, 0.0],
            0.8,
            24,
            24,
        ),
        Camera::orthographic(
            [-1.3, -0.7, -0.4],
            [0.5, 0.25, 1.0],
            [0.0, 0.0, 1.0],
            1.3,
            40,
            32,
        ),
    ];
    let mut lengths = Vec::new();
    for field in ["c", "v"] {
        for acc in [Accumulation::F64, Accumulation::F32] {
            for cam in &cams {
                let params = RenderParams {
                    early_termination: 1.0,
                    accumulation: acc,
                    ..Default::default()
                };
                let img = render(&kd, field, cam, &tf, &params).unwrap();
                let tol = if acc == Accumulation::F64 { 1e-6 } else { 1e-5 };
                // Rays of the parallel camera, rebuilt here from the camera definition.
                let e = cam.eye;
                let f = common::unit(sub(cam.target, e));
                let r = common::unit(cross(f, cam.up));
                let u = cross(r, f);
                let samr::render::Projection::Orthographic { parallel_scale: s } = cam.projection
                else {
                    unreachable!()
                };
                let (w, hh) = (cam.width as f64, cam.height as f64);
                for y in 0..cam.height {
                    for x in 0..cam.width {
                        let sx = ((x as f64 + 0.5) / w * 2.0 - 1.0) * (w / hh) * s;
                        let sy = (1.0 - (y as f64 + 0.5) / hh * 2.0) * s;
                        let o = [0, 1, 2].map(|a| e[a] + r[a] * sx + u[a] * sy);
                        let len = chord(o, f, lo, hi);
                        let a = 1.0 - (-kappa * len).exp();
                        let px = img.pixel(x, y).unwrap();
                        for ch in 0..3 {
                            assert!(
                                (px[ch] as f64 - rgb[ch] * a).abs() < tol,
                                "{field} pixel ({x},{y}) ch {ch}: {} vs {} (L = {len})",
                                px[ch],
                                rgb[ch] * a
                            );
                        }
                        assert!(
                            (px[3] as f64 - a).abs() < tol,
                            "{field} pixel ({x},{y}) alpha {} vs 1 − e^(−κL) = {a} (L = {len})",
                            px[3]
                        );
                        lengths.push((len * 1e6).round() as i64);
                    }
                }
            }
        }
    }
    lengths.sort_unstable();
    lengths.dedup();
    // 0, the three axis chords and many oblique ones.
    assert!(lengths.len() > 50, "only {} distinct chords", lengths.len());
    assert!(
        lengths.contains(&500_000) && lengths.contains(&1_000_000) && lengths.contains(&2_000_000)
    );
}

#[test]
fn samples_follow_the_sampler_interpolant() {
    // Values offset by level, so that reading a wrong level or a wrong canonical value of a
    // dangling node shows. With an almost transparent, linear transfer function the red
    // channel is κ·∫ (v − vmin)/(vmax − vmin) ds along the ray (up to O(κL)); the reference
    // integrates samr::interp::Sampler along the same rays with a fine midpoint rule.
    let gen = generated(11, vec![[2; 3], [4; 3]]);
    let h = with_level_field(&gen, &|x, l| gaussian(x) + 0.2 * l as f64);
    let k = kd(&h);
    let (alpha, unit) = (1e-5, 1.0);
    let kappa = -(1.0f64 - alpha).ln() / unit;
    let (vmin, vmax) = (0.0, 1.6);
    let tf = TransferFunction::new(
        vmin,
        vmax,
        vec![[0.0, 0.0, 0.0, alpha], [1.0, 1.0, 1.0, alpha]],
    )
    .unwrap();
    let cam = Camera::orthographic([1.9, 1.3, 1.6], [0.5; 3], [0.0, 0.0, 1.0], 0.8, 12, 12);
    let (lo, hi) = h.domain_bounds();
    let step = Some(h.level(0).spacing[0] / 16.0);
    for field in ["v", "c"] {
        let img = render(
            &k,
            field,
            &cam,
            &tf,
            &RenderParams {
                step,
                ..Default::default()
            },
        )
        .unwrap();
        let s = samr::interp::Sampler::new(&k, field, usize::MAX).unwrap();
        let e = cam.eye;
        let f = common::unit(sub(cam.target, e));
        let r = common::unit(cross(f, cam.up));
        let u = cross(r, f);
        let mut checked = 0;
        for y in 0..cam.height {
            for x in 0..cam.width {
                let sx = ((x as f64 + 0.5) / 12.0 * 2.0 - 1.0) * 0.8;
                let sy = (1.0 - (y as f64 + 0.5) / 12.0 * 2.0) * 0.8;
                let o = [0, 1, 2].map(|a| e[a] + r[a] * sx + u[a] * sy);
                let len = chord(o, f, lo, hi);
                if len < 0.2 {
                    continue;
                }
                // Entry point: smallest t with o + t f inside the box.
                let t0 = (0..3)
                    .filter(|&a| f[a].abs() > 1e-12)
                    .map(|a| ((lo[a] - o[a]) / f[a]).min((hi[a] - o[a]) / f[a]))
                    .fold(0.0f64, f64::max);
                let n = 6000;
                let integral: f64 = (0..n)
                    .map(|i| {
                        let t = t0 + (i as f64 + 0.5) * len / n as f64;
                        let v = s.sample([0, 1, 2].map(|a| o[a] + t * f[a])).unwrap();
                        (v - vmin) / (vmax - vmin) * len / n as f64
                    })
                    .sum();
                let got = img.pixel(x, y).unwrap()[0] as f64 / kappa;
                // Cell data jumps at cell faces, where a step straddling a face is off by up
                // to Δ·jump; the level offsets (12.5 % of the range) are far above either.
                let rel = if field == "v" { 2e-3 } else { 1e-2 };
                assert!(
                    (got - integral).abs() <= rel * integral,
                    "{field} pixel ({x},{y}): {got} vs Sampler integral {integral}"
                );
                checked += 1;
            }
        }
        assert!(checked > 60, "{checked} rays checked");
    }
}

#[test]
fn constant_field_is_level_independent_with_opacity_correction() {
    let tf = TransferFunction::constant(0.0, 1.0, [0.9, 0.5, 0.3, 0.2])
        .unwrap()
        .with_unit_distance(0.05)
        .unwrap();
    for ratios in [vec![[2; 3], [2; 3]], vec![[4; 3], [2; 3]]] {
        let gen = generated(3, ratios);
        assert!(gen.num_levels() >= 3);
        let multi = with_field(&gen, &|_| 0.5);
        let single = with_field(
            &uniform([0.0; 3], [16; 3], gen.level(0).spacing, &|_| 0.5),
            &|_| 0.5,
        );
        let (km, ks) = (kd(&multi), kd(&single));
        for field in ["c", "v"] {
            // Early termination would stop the rays at slightly different opacities, one
            // step granularity apart; the claim is about the integral.
            let p = RenderParams {
                early_termination: 1.0,
                ..Default::default()
            };
            let a = render(&km, field, &oblique(48), &tf, &p).unwrap();
            let b = render(&ks, field, &oblique(48), &tf, &p).unwrap();
            assert!(a.rgba.iter().any(|x| *x > 0.1), "nothing rendered");
            let d = max_diff(&a, &b);
            assert!(
                d <= 1e-4,
                "{field}: multi-level vs single-level differ by {d}"
            );
            // The multi-level rays really sample finer levels with shorter steps.
            assert!(a.stats.evaluations > b.stats.evaluations + b.stats.evaluations / 4);
            let off = RenderParams {
                opacity_correction: false,
                ..p
            };
            let a_off = render(&km, field, &oblique(48), &tf, &off).unwrap();
            let d_off = max_diff(&a_off, &b);
            assert!(
                d_off > 1e-2,
                "{field}: without opacity correction the levels should show ({d_off})"
            );
        }
    }
}

#[test]
fn deep_zoom_renders_with_the_default_step() {
    // 26 levels of ratio 2, each a 4³ patch at the domain's low corner: a zoom-in like a
    // cosmology run's around one halo. The domain's diagonal over the finest step would be
    // ~10⁹ steps per ray, but a ray samples each level only inside its patches: ~10 steps
    // per level, which the step bound now counts.
    let mut b = HierarchyBuilder::new([0.0; 3]);
    let mut h = 0.125;
    b.add_level([h; 3], [1; 3]);
    b.add_patch(0, IndexBox::new([0; 3], [7; 3])).unwrap();
    for l in 1..26 {
        h /= 2.0;
        b.add_level([h; 3], [2; 3]);
        b.add_patch(l, IndexBox::new([0; 3], [3; 3])).unwrap();
    }
    let deep = with_field(&b.build().unwrap(), &|_| 0.5);
    let flat = uniform([0.0; 3], [8; 3], [0.125; 3], &|_| 0.5);
    let tf = TransferFunction::constant(0.0, 1.0, [0.9, 0.5, 0.3, 0.2])
        .unwrap()
        .with_unit_distance(0.2)
        .unwrap();
    // Looking at the zoomed corner, whose rays cross every level.
    let cam = Camera::perspective(
        [-0.9, -0.7, -0.8],
        [0.2, 0.25, 0.3],
        [0.0, 0.0, 1.0],
        40.0,
        24,
        24,
    );
    let p = RenderParams {
        early_termination: 1.0,
        ..Default::default()
    };
    let (kd_deep, kd_flat) = (kd(&deep), kd(&flat));
    for field in ["c", "v"] {
        let a = render(&kd_deep, field, &cam, &tf, &p).unwrap();
        let b = render(&kd_flat, field, &cam, &tf, &p).unwrap();
        assert!(a.rgba.iter().any(|x| *x > 0.1), "nothing rendered");
        // The rays through the corner take the finer levels' shorter steps.
        assert!(a.stats.evaluations > b.stats.evaluations);
        // Opacity correction: a constant field looks the same through any number of levels.
        let d = max_diff(&a, &b);
        assert!(d <= 1e-4, "{field}: 26 levels vs one differ by {d}");
    }
    // A step that could take more samples per ray than allowed is still refused, saying what
    // to change.
    let tiny = RenderParams {
        step: Some(1e-9),
        ..p
    };
    let e = render(&kd_deep, "c", &cam, &tf, &tiny)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("steps per ray") && e.contains("lower maximal level"),
        "{e}"
    );
}

#[test]
fn multi_level_matches_finest_uniform_psnr() {
    let gen = generated(5, vec![[2; 3], [2; 3]]);
    assert_eq!(gen.num_levels(), 3);
    let multi = with_field(&gen, &gaussian);
    let fine = finest_uniform(&gen, &gaussian);
    assert_eq!(fine.num_levels(), 1);
    let (km, kf) = (kd(&multi), kd(&fine));
    let tf = ramp_tf(0.0, 1.0);
    for class in [Classification::Post, Classification::Pre] {
        let p = RenderParams {
            classification: class,
            ..Default::default()
        };
        let a = render(&km, "v", &oblique(64), &tf, &p).unwrap();
        let b = render(&kf, "v", &oblique(64), &tf, &p).unwrap();
        let mean_alpha: f64 = b.rgba.chunks(4).map(|px| px[3] as f64).sum::<f64>() / (64.0 * 64.0);
        assert!(
            mean_alpha > 0.1,
            "reference image nearly empty ({mean_alpha})"
        );
        let q = psnr(&a, &b);
        println!("{class:?}: multi-level vs finest uniform PSNR {q:.1} dB");
        assert!(q >= 40.0, "{class:?}: PSNR {q:.1} dB < 40 dB");
        // A wrong field gives a poor PSNR: the check can fail.
        let wrong = with_field(&gen, &|x| gaussian([x[0] + 0.05, x[1], x[2]]));
        let c = render(&kd(&wrong), "v", &oblique(64), &tf, &p).unwrap();
        assert!(psnr(&c, &b) < q - 6.0);
    }
}

#[test]
fn adaptive_integration_meets_tolerance_with_fewer_evaluations() {
    // Vertex data (C0 trilinear, the integrand 4.3 is designed for) and a transfer function
    // that leaves most of the domain empty, as in typical data.
    let gen = generated(5, vec![[2; 3], [2; 3]]);
    let h = with_field(&gen, &gaussian);
    let k = kd(&h);
    let tf = sparse_tf();
    let cam = oblique(48);
    let base = RenderParams {
        early_termination: 1.0,
        ..Default::default()
    };
    let step0 = 0.5 * h.level(0).spacing[0];
    let fixed = |f: f64| {
        render(
            &k,
            "v",
            &cam,
            &tf,
            &RenderParams {
                step: Some(step0 * f),
                ..base
            },
        )
        .unwrap()
    };
    let reference = fixed(1.0 / 16.0);
    let fixed_runs: Vec<(f64, u64)> = [1.0, 0.5, 0.25, 0.125]
        .iter()
        .map(|&f| {
            let img = fixed(f);
            (max_diff(&img, &reference), img.stats.evaluations)
        })
        .collect();
    let mut last_err = f64::INFINITY;
    for c_tol in [1e-2, 1e-3, 1e-4] {
        let ap = AdaptiveParams {
            c_tol,
            ..Default::default()
        };
        let p = RenderParams {
            integration: Integration::Adaptive(ap),
            ..base
        };
        let img = render(&k, "v", &cam, &tf, &p).unwrap();
        let err = max_diff(&img, &reference);
        let evals = img.stats.evaluations;
        // Fixed stepping needs this many evaluations for at least the same accuracy.
        let matched = fixed_runs.iter().find(|(e, _)| *e <= err).map(|r| r.1);
        println!(
            "c_tol {c_tol:e}: adaptive max err {err:.2e}, {evals} evaluations; fixed stepping \
             (err, evaluations) {fixed_runs:?}, reference {}",
            reference.stats.evaluations
        );
        // The error estimate of eq. 4.9 is an estimate: allow a factor 3 on the tolerance.
        assert!(
            err <= 3.0 * c_tol,
            "adaptive error {err:.2e} vs c_tol {c_tol:e}"
        );
        assert!(err < last_err, "tighter c_tol must be more accurate");
        last_err = err;
        assert!(evals * 8 < reference.stats.evaluations);
        if let Some(m) = matched {
            assert!(
                c_tol > 1e-3 || evals < m,
                "c_tol {c_tol:e}: adaptive {evals} vs fixed {m} evaluations at equal accuracy"
            );
        }
    }
}

#[test]
fn adaptive_needs_fewer_evaluations_than_fixed_on_smooth_data() {
    // The default adaptive parameters against default fixed steps, with early ray
    // termination on (the defaults): on a smooth vertex field (C0 trilinear, 4.3) the coarse
    // initial discretisation plus the transparency-weighted refinement must need clearly
    // fewer field evaluations (the thesis saw 53–76 % fewer, Table 4.1) at an image error
    // against a fine fixed-step reference comparable to that of fixed stepping.
    let gen = generated(5, vec![[2; 3], [2; 3]]);
    let h = with_field(&gen, &gaussian);
    let k = kd(&h);
    let cam = oblique(48);
    // The integrators' own evaluations: empty-space skipping (which leaves out more of fixed
    // stepping's samples than of the adaptive scheme's long initial intervals) off in both.
    let base = RenderParams {
        empty_space_skipping: false,
        ..Default::default()
    };
    for tf in [ramp_tf(0.0, 1.0), sparse_tf()] {
        let step0 = 0.5 * h.level(0).spacing[0];
        let reference = render(
            &k,
            "v",
            &cam,
            &tf,
            &RenderParams {
                step: Some(step0 / 16.0),
                ..base
            },
        )
        .unwrap();
        let fixed = render(&k, "v", &cam, &tf, &base).unwrap();
        let adaptive = render(
            &k,
            "v",
            &cam,
            &tf,
            &RenderParams {
                integration: Integration::Adaptive(AdaptiveParams::default()),
                ..base
            },
        )
        .unwrap();
        let mean = |a: &Image| {
            a.rgba
                .iter()
                .zip(&reference.rgba)
                .map(|(x, y)| (x - y).abs() as f64)
                .sum::<f64>()
                / a.rgba.len() as f64
        };
        let (ef, ea) = (
            max_diff(&fixed, &reference),
            max_diff(&adaptive, &reference),
        );
        let (nf, na) = (fixed.stats.evaluations, adaptive.stats.evaluations);
        println!(
            "fixed {nf} evaluations, max err {ef:.2e} mean {:.2e}; adaptive {na}, max err \
             {ea:.2e} mean {:.2e}",
            mean(&fixed),
            mean(&adaptive)
        );
        assert!(
            (na as f64) < 0.6 * nf as f64,
            "adaptive {na} vs fixed {nf} evaluations"
        );
        // The error bound the tolerance promises (as in the test above), and a mean error of
        // the order of fixed stepping's.
        let c_tol = AdaptiveParams::default().c_tol;
        assert!(
            ea <= 3.0 * c_tol,
            "adaptive max error {ea:.2e} vs c_tol {c_tol:e}"
        );
        assert!(
            mean(&adaptive) <= 4.0 * mean(&fixed),
            "adaptive mean error {:.2e} vs fixed {:.2e}",
            mean(&adaptive),
            mean(&fixed)
        );
    }
}

#[test]
fn adaptive_integrates_cell_data_exactly_per_cell() {
    // Nearest-neighbour cell data is constant per cell: adaptive mode integrates every chord
    // with the homogeneous formula, so it matches a very fine fixed-step reference (which
    // converges to the same integral) far better than default fixed steps, with fewer
    // evaluations (one per cell crossed, < 2 per cell spacing), and ends rays where T
    // reaches the early-termination threshold like the reference.
    let gen = generated(5, vec![[2; 3], [2; 3]]);
    let h = with_field(&gen, &gaussian);
    let k = kd(&h);
    let cam = oblique(48);
    let tf = ramp_tf(0.0, 1.0);
    let step0 = 0.5 * h.level(0).spacing[0];
    for et in [1.0, 0.99] {
        let base = RenderParams {
            early_termination: et,
            ..Default::default()
        };
        let reference = render(
            &k,
            "c",
            &cam,
            &tf,
            &RenderParams {
                step: Some(step0 / 32.0),
                ..base
            },
        )
        .unwrap();
        let fixed = render(&k, "c", &cam, &tf, &base).unwrap();
        let adaptive = render(
            &k,
            "c",
            &cam,
            &tf,
            &RenderParams {
                integration: Integration::Adaptive(AdaptiveParams::default()),
                ..base
            },
        )
        .unwrap();
        let (ef, ea) = (
            max_diff(&fixed, &reference),
            max_diff(&adaptive, &reference),
        );
        let (nf, na) = (fixed.stats.evaluations, adaptive.stats.evaluations);
        println!("early termination {et}: fixed {nf} evaluations, max err {ef:.2e}; adaptive {na}, {ea:.2e}");
        assert!(na < nf, "adaptive {na} vs fixed {nf} evaluations");
        assert!(ea < 0.5 * ef, "adaptive error {ea:.2e} vs fixed {ef:.2e}");
        assert!(ea < 2e-3, "adaptive error {ea:.2e}");
    }
}

fn in_pool<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn identical_images_for_any_thread_count() {
    let gen = generated(7, vec![[2; 3], [4; 3]]);
    let h = with_field(&gen, &gaussian);
    let k = kd(&h);
    let tf = ramp_tf(0.0, 1.0);
    let cases = [
        ("v", RenderParams::default()),
        (
            "v",
            RenderParams {
                classification: Classification::Pre,
                integration: Integration::Adaptive(AdaptiveParams::default()),
                tile: 7,
                ..Default::default()
            },
        ),
        (
            "c",
            RenderParams {
                lod_pixels: 2.0,
                accumulation: Accumulation::F32,
                ..Default::default()
            },
        ),
    ];
    for (field, p) in cases {
        let one = in_pool(1, || render(&k, field, &oblique(40), &tf, &p).unwrap());
        let four = in_pool(4, || render(&k, field, &oblique(40), &tf, &p).unwrap());
        assert!(one.rgba.iter().any(|x| *x > 0.05));
        assert_same(&one, &four, &format!("{field} {p:?}: 1 vs 4 threads"));
        assert_eq!(one.stats, four.stats);
        // The tile size is a schedule too.
        let t3 = render(&k, field, &oblique(40), &tf, &RenderParams { tile: 3, ..p }).unwrap();
        assert_same(&one, &t3, "tile 16 vs 3");
    }
}

#[test]
fn lod_cut_by_pixel_threshold_and_max_level() {
    let gen = generated(3, vec![[2; 3], [2; 3]]);
    let h = with_field(&gen, &gaussian);
    let k = kd(&h);
    let tf = ramp_tf(0.0, 1.0);
    let cam = oblique(48);
    let at = |p: RenderParams| render(&k, "c", &cam, &tf, &p).unwrap();
    let full = at(RenderParams::default());
    let coarse = at(RenderParams {
        max_level: 0,
        ..Default::default()
    });
    let huge = at(RenderParams {
        lod_pixels: 1e9,
        ..Default::default()
    });
    assert_eq!(full.stats.lod_blocks, 0);
    assert!(huge.stats.lod_blocks > 0);
    // Every refined level-0 block cut: the same image as stopping at level 0.
    assert_same(&huge, &coarse, "LOD 1e9 px vs max_level 0");
    assert!(max_diff(&full, &coarse) > 1e-3);
    // A threshold between: fewer evaluations than full, more than level 0, monotone.
    let mut last = full.stats.evaluations;
    let mut strictly_between = false;
    for px in [0.5, 2.0, 8.0, 32.0] {
        let img = at(RenderParams {
            lod_pixels: px,
            ..Default::default()
        });
        assert!(img.stats.evaluations <= last, "LOD {px}px not monotone");
        assert!(img.stats.evaluations >= coarse.stats.evaluations);
        strictly_between |= img.stats.evaluations < full.stats.evaluations
            && img.stats.evaluations > coarse.stats.evaluations;
        last = img.stats.evaluations;
    }
    assert!(strictly_between, "no threshold cut only part of the tree");
    // max_level 1 renders no level-2 cells: equals a hierarchy without level 2.
    let two = with_field(
        &*{
            let mut b = HierarchyBuilder::new(gen.origin());
            for (l, lv) in gen.levels().iter().enumerate().take(2) {
                b.add_level(lv.spacing, lv.ratio);
                for &p in &lv.patches {
                    b.add_patch(l, gen.patch(p).cells).unwrap();
                }
            }
            b.build().unwrap()
        },
        &gaussian,
    );
    // (Block boundaries differ between the two kd trees, and with them the fixed steps, so
    // they agree up to the discretisation error; vertex data and fine steps make it small.)
    let fine = RenderParams {
        step: Some(h.level(0).spacing[0] / 16.0),
        ..Default::default()
    };
    let atv = |p: RenderParams| render(&k, "v", &cam, &tf, &p).unwrap();
    let l1 = atv(RenderParams {
        max_level: 1,
        ..fine
    });
    let l2 = atv(fine);
    let ref1 = render(&kd(&two), "v", &cam, &tf, &fine).unwrap();
    let (d1, d2) = (max_diff(&l1, &ref1), max_diff(&l2, &ref1));
    println!("max_level 1 vs 2-level hierarchy {d1:.2e}, full vs it {d2:.2e}");
    assert!(d1 < 1e-4 && d2 > 10.0 * d1, "max_level 1: {d1}, full: {d2}");
}

#[test]
fn pre_and_post_classification() {
    let gen = generated(3, vec![[2; 3], [2; 3]]);
    let h = with_field(&gen, &gaussian);
    let k = kd(&h);
    let cam = oblique(32);
    let pre = RenderParams {
        classification: Classification::Pre,
        ..Default::default()
    };
    let post = RenderParams::default();
    let tf = ramp_tf(0.0, 1.0);
    // Cell data is nearest-neighbour: both orders are the same function.
    let a = render(&k, "c", &cam, &tf, &pre).unwrap();
    let b = render(&k, "c", &cam, &tf, &post).unwrap();
    assert_same(&a, &b, "cell data pre vs post");
    // A constant transfer function commutes with interpolation.
    let flat = TransferFunction::constant(0.0, 1.0, [0.3, 0.6, 0.9, 0.2]).unwrap();
    let a = render(&k, "v", &cam, &flat, &pre).unwrap();
    let b = render(&k, "v", &cam, &flat, &post).unwrap();
    assert!(max_diff(&a, &b) < 1e-6);
    // A narrow spike does not: pre-classification blurs it over whole cells (3.4.1).
    let spike = TransferFunction::new(
        0.0,
        1.0,
        (0..64)
            .map(|i| {
                if i == 40 {
                    [1.0, 1.0, 1.0, 0.9]
                } else {
                    [0.0; 4]
                }
            })
            .collect(),
    )
    .unwrap()
    .with_unit_distance(0.02)
    .unwrap();
    let a = render(&k, "v", &cam, &spike, &pre).unwrap();
    let b = render(&k, "v", &cam, &spike, &post).unwrap();
    assert!(max_diff(&a, &b) > 1e-2);
}

#[test]
fn early_termination_and_background() {
    let h = uniform([0.0; 3], [8; 3], [0.125; 3], &|_| 0.5);
    let k = kd(&h);
    let tf = TransferFunction::constant(0.0, 1.0, [1.0, 1.0, 1.0, 0.5])
        .unwrap()
        .with_unit_distance(0.05)
        .unwrap();
    let cam = Camera::orthographic([0.5, 0.5, -2.0], [0.5; 3], [0.0, 1.0, 0.0], 1.0, 16, 16);
    let bg = [0.2, 0.4, 0.6, 1.0];
    let early = render(
        &k,
        "c",
        &cam,
        &tf,
        &RenderParams {
            background: bg,
            ..Default::default()
        },
    )
    .unwrap();
    let all = render(
        &k,
        "c",
        &cam,
        &tf,
        &RenderParams {
            background: bg,
            early_termination: 1.0,
            ..Default::default()
        },
    )
    .unwrap();
    // The centre ray crosses 1 unit: opacity 1 − 0.5^20, stopped once past 0.99.
    assert!(early.stats.terminated > 0);
    assert!(early.stats.evaluations < all.stats.evaluations / 2);
    let c = early.pixel(8, 8).unwrap();
    assert!(c[3] >= 0.99 && c[0] >= 0.99 * 0.99);
    // Outside the domain (the corner pixels see past the unit cube): the background.
    let out = early.pixel(0, 0).unwrap();
    assert_eq!(out, [0.2, 0.4, 0.6, 1.0].map(|x: f64| x as f32));
    assert_eq!(&early.to_rgba8()[..4], &[51, 102, 153, 255]);
    assert!(max_diff(&early, &all) < 0.011);
}

#[test]
fn progress_and_abort() {
    let h = uniform([0.0; 3], [8; 3], [0.125; 3], &|x| x[0]);
    let k = kd(&h);
    let tf = ramp_tf(0.0, 1.0);
    let cam = oblique(64);
    let mut seen = Vec::new();
    let img = render_with_progress(&k, "c", &cam, &tf, &RenderParams::default(), &mut |f| {
        seen.push(f);
        true
    })
    .unwrap();
    assert!(seen.len() >= 2 && seen[0] == 0.0 && *seen.last().unwrap() == 1.0);
    assert!(seen.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(
        img,
        render(&k, "c", &cam, &tf, &RenderParams::default()).unwrap()
    );
    let mut calls = 0;
    let r = render_with_progress(&k, "c", &cam, &tf, &RenderParams::default(), &mut |_| {
        calls += 1;
        calls < 2
    });
    assert_eq!(r, Err(Error::Aborted));
}

#[test]
fn bad_inputs_are_errors() {
    let h = uniform([0.0; 3], [4; 3], [0.25; 3], &|x| x[0]);
    let k = kd(&h);
    let tf = ramp_tf(0.0, 1.0);
    let p = RenderParams::default();
    let ok = oblique(8);
    assert!(render(&k, "c", &ok, &tf, &p).is_ok());
    let is_arg = |r: Result<Image, Error>| matches!(r, Err(Error::InvalidArgument(_)));
    assert!(is_arg(render(&k, "c", &Camera { width: 0, ..ok }, &tf, &p)));
    assert!(is_arg(render(
        &k,
        "c",
        &Camera { height: 0, ..ok },
        &tf,
        &p
    )));
    assert!(is_arg(render(
        &k,
        "c",
        &Camera {
            width: 1 << 20,
            height: 1 << 20,
            ..ok
        },
        &tf,
        &p
    )));
    assert!(is_arg(render(
        &k,
        "c",
        &Camera {
            eye: [f64::NAN, 0.0, 0.0],
            ..ok
        },
        &tf,
        &p
    )));
    assert!(is_arg(render(
        &k,
        "c",
        &Camera {
            up: [0.0, 0.0, f64::INFINITY],
            ..ok
        },
        &tf,
        &p
    )));
    assert!(is_arg(render(
        &k,
        "c",
        &Camera {
            target: ok.eye,
            ..ok
        },
        &tf,
        &p
    )));
    assert!(is_arg(render(
        &k,
        "c",
        &Camera {
            up: sub(ok.target, ok.eye),
            ..ok
        },
        &tf,
        &p
    )));
    let fov = |f| Camera::perspective(ok.eye, ok.target, ok.up, f, 8, 8);
    assert!(is_arg(render(&k, "c", &fov(0.0), &tf, &p)));
    assert!(is_arg(render(&k, "c", &fov(180.0), &tf, &p)));
    assert!(is_arg(render(&k, "c", &fov(f64::NAN), &tf, &p)));
    let ortho = Camera::orthographic(ok.eye, ok.target, ok.up, -1.0, 8, 8);
    assert!(is_arg(render(&k, "c", &ortho, &tf, &p)));
    assert!(is_arg(render(&k, "nope", &ok, &tf, &p)));
    // Transfer functions are checked when made.
    assert!(TransferFunction::constant(1.0, 1.0, [0.5; 4]).is_err());
    assert!(TransferFunction::constant(2.0, 1.0, [0.5; 4]).is_err());
    assert!(TransferFunction::constant(f64::NAN, 1.0, [0.5; 4]).is_err());
    assert!(TransferFunction::new(0.0, 1.0, vec![]).is_err());
    assert!(TransferFunction::constant(0.0, 1.0, [0.5, 0.5, 0.5, 1.5]).is_err());
    assert!(TransferFunction::constant(0.0, 1.0, [0.5, f64::NAN, 0.5, 0.5]).is_err());
    assert!(ramp_tf(0.0, 1.0).with_unit_distance(0.0).is_err());
    for bad in [
        RenderParams {
            step: Some(0.0),
            ..p
        },
        RenderParams {
            step: Some(f64::NAN),
            ..p
        },
        RenderParams {
            step: Some(1e-12),
            ..p
        },
        RenderParams {
            early_termination: 0.0,
            ..p
        },
        RenderParams {
            early_termination: f64::NAN,
            ..p
        },
        RenderParams {
            lod_pixels: -1.0,
            ..p
        },
        RenderParams { tile: 0, ..p },
        RenderParams {
            background: [0.0, 0.0, 2.0, 1.0],
            ..p
        },
        RenderParams {
            integration: Integration::Adaptive(AdaptiveParams {
                c_tol: 0.0,
                ..Default::default()
            }),
            ..p
        },
        RenderParams {
            integration: Integration::Adaptive(AdaptiveParams {
                max_refinements: 99,
                ..Default::default()
            }),
            ..p
        },
        RenderParams {
            integration: Integration::Adaptive(AdaptiveParams::default()),
            opacity_correction: false,
            ..p
        },
    ] {
        assert!(is_arg(render(&k, "c", &ok, &tf, &bad)), "{bad:?} accepted");
    }
}

#[test]
fn opaque_stops_end_rays_at_the_geometry() {
    // Box [0,1]×[0,0.5]×[0,2], looked at along +z: a wall at z = zs stops every ray, so alpha is
    // Beer–Lambert over the chord in front of it only; rays without a stop see the whole chord.
    let h = uniform([0.0; 3], [10, 5, 20], [0.1; 3], &|_| 0.3);
    let kd = kd(&h);
    let (alpha0, unit) = (0.3, 0.25);
    let tf = TransferFunction::constant(0.0, 1.0, [0.8, 0.4, 0.2, alpha0])
        .unwrap()
        .with_unit_distance(unit)
        .unwrap();
    let kappa = -(1.0f64 - alpha0).ln() / unit;
    let cam = Camera::orthographic(
        [0.5, 0.25, -3.0],
        [0.5, 0.25, 1.0],
        [0.0, 1.0, 0.0],
        0.2,
        8,
        8,
    );
    let params = RenderParams {
        early_termination: 1.0,
        ..Default::default()
    };
    let zs = 0.7;
    let n = 8 * 8;
    // Stops on the left half of the image only (non-finite = no geometry on that pixel).
    let stops: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            if i % 8 < 4 {
                [0.5, 0.25, zs]
            } else {
                [f64::NAN; 3]
            }
        })
        .collect();
    for field in ["c", "v"] {
        let img =
            render_with_stops(&kd, field, &cam, &tf, &params, Some(&stops), &mut |_| true).unwrap();
        for y in 0..8 {
            for x in 0..8 {
                let a = img.pixel(x, y).unwrap()[3] as f64;
                let len = if x < 4 { zs } else { 2.0 };
                let expect = 1.0 - (-kappa * len).exp();
                assert!(
                    (a - expect).abs() < 1e-5,
                    "{field} pixel ({x},{y}): {a} vs {expect}"
                );
            }
        }
    }
    assert!(
        render_with_stops(&kd, "c", &cam, &tf, &params, Some(&stops[1..]), &mut |_| {
            true
        })
        .is_err()
    );
}

#[test]
fn render_cache_gives_the_same_images_across_frames_and_hierarchies() {
    // The cache keeps the canonical vertex values and the transfer-function tables between
    // frames: frames with different cameras, depths and LOD cuts (which need other (patch,
    // depth) tables), sample distances and transfer functions (other transfer tables), and
    // a second hierarchy with the same boxes but another field, must all equal uncached
    // frames.
    let gen = generated(7, vec![[2; 3], [4; 3]]);
    let (h1, h2) = (
        with_field(&gen, &gaussian),
        with_field(&gen, &|x| gaussian([x[0] + 0.1, x[1], x[2]])),
    );
    let (k1, k2) = (kd(&h1), kd(&h2));
    let tf = ramp_tf(0.0, 1.0);
    let tfs = [tf.clone(), ramp_tf(-0.2, 0.8)];
    let far = Camera::perspective([3.5, -1.0, 2.0], [0.5; 3], [0.0, 0.0, 1.0], 25.0, 32, 32);
    let frames = [
        (oblique(32), RenderParams::default()),
        (
            far,
            RenderParams {
                lod_pixels: 2.0,
                ..Default::default()
            },
        ),
        (
            oblique(32),
            RenderParams {
                max_level: 1,
                classification: Classification::Pre,
                ..Default::default()
            },
        ),
        (
            oblique(32),
            RenderParams {
                step: Some(0.03),
                ..Default::default()
            },
        ),
    ];
    let mut cache = RenderCache::new();
    for k in [&k1, &k2, &k1] {
        for ((cam, p), tf) in frames.iter().flat_map(|f| tfs.iter().map(move |t| (f, t))) {
            for field in ["v", "c"] {
                let cached = cache.render(k, field, cam, tf, p).unwrap();
                let fresh = render(k, field, cam, tf, p).unwrap();
                assert!(fresh.rgba.iter().any(|x| *x > 0.05));
                assert_same(&cached, &fresh, &format!("{field} {p:?}: cached vs fresh"));
            }
        }
    }
    let a = cache.render(&k1, "v", &oblique(32), &tf, &RenderParams::default());
    let b = cache.render(&k2, "v", &oblique(32), &tf, &RenderParams::default());
    assert!(
        max_diff(&a.unwrap(), &b.unwrap()) > 1e-2,
        "the fields differ"
    );
}

#[test]
fn blocks_of_one_patch_are_marched_as_one_segment() {
    // Level 0 is one 16³ patch; a level-1 patch over its cells [0, 3]³ makes the kd tree cut
    // the rest of it into several blocks. A ray that meets no level-1 cell samples the level-0
    // patch only, so it must render bit for bit as on the level-0 patch alone, where the
    // patch is one block: consecutive blocks of one patch are one segment, with one step grid
    // and no partial step at the kd planes between them.
    let h0 = 1.0 / 16.0;
    let shape = |fine: bool| {
        let mut b = HierarchyBuilder::new([0.0; 3]);
        b.add_level([h0; 3], [1; 3]);
        b.add_patch(0, IndexBox::new([0; 3], [15; 3])).unwrap();
        if fine {
            b.add_level([h0 / 2.0; 3], [2; 3]);
            b.add_patch(1, IndexBox::new([0; 3], [7; 3])).unwrap();
        }
        b.build().unwrap()
    };
    let (two, one) = (shape(true), shape(false));
    let k2 = kd(&with_field(&two, &gaussian));
    let level0_blocks = k2
        .nodes()
        .iter()
        .filter(|n| matches!(n, KdNode::Leaf(b) if b.level == 0))
        .count();
    assert!(level0_blocks >= 3, "{level0_blocks} level-0 blocks");
    let k1 = kd(&with_field(&one, &gaussian));
    // Which rays meet level 1: opaque where the field is the level, with nearest sampling.
    let cam = Camera::perspective([1.8, 1.4, 1.2], [0.3; 3], [0.0, 0.0, 1.0], 40.0, 48, 48);
    let levels = kd(&with_level_field(&two, &|_, l| l as f64));
    let tf = ramp_tf(0.0, 1.0);
    let hit = render(&levels, "c", &cam, &tf, &RenderParams::default()).unwrap();
    let level0_only: Vec<bool> = hit.rgba.chunks(4).map(|p| p[3] == 0.0).collect();
    let (n0, n) = (
        level0_only.iter().filter(|&&m| m).count(),
        level0_only.len(),
    );
    assert!(n0 > n / 2 && n0 < n, "{n0} of {n} rays see level 0 only");
    for field in ["c", "v"] {
        let (a, b) = (
            render(&k2, field, &cam, &tf, &RenderParams::default()).unwrap(),
            render(&k1, field, &cam, &tf, &RenderParams::default()).unwrap(),
        );
        assert!(b.rgba.iter().any(|x| *x > 0.05));
        let differ = (a.rgba.chunks(4).zip(b.rgba.chunks(4)))
            .zip(&level0_only)
            .filter(|((p, q), &m)| m && p.iter().zip(*q).any(|(x, y)| x.to_bits() != y.to_bits()))
            .count();
        assert_eq!(differ, 0, "{field}: {differ} level-0 pixels differ");
    }
}
