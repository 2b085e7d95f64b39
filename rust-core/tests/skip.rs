//! Empty-space skipping in the raycaster: images with and without it are the same bit for bit
//! (only steps that composite nothing are left out, the others keep their positions), over
//! generated hierarchies with ratios 2 and 4 and unrestricted level jumps, cell and vertex
//! data, fixed and adaptive integration (4.3), pre- and post-classification, without opacity
//! correction, f32 accumulation, level-of-detail cuts and geometry stops; and the number of
//! evaluations drops where most of the domain is transparent.

use std::sync::Arc;

use samr::decompose::KdTree;
use samr::model::Hierarchy;
use samr::render::{
    render, Accumulation, AdaptiveParams, Camera, Classification, Image, Integration, RenderCache,
    RenderParams, RenderRequest, TransferFunction,
};
use samr::synthetic::{generate, test_set, SynthParams};

/// Bitwise equality of two images, reporting how many channels differ otherwise.
fn assert_same(a: &Image, b: &Image, what: &str) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let (n, worst) = a
        .rgba
        .iter()
        .zip(&b.rgba)
        .filter(|(x, y)| x.to_bits() != y.to_bits())
        .fold((0, 0.0f32), |(n, w), (x, y)| (n + 1, w.max((x - y).abs())));
    assert!(n == 0, "{what}: {n} channels differ, by up to {worst}");
}

/// Transparent over the lower part of the data range and in a gap in the middle: the
/// generated field (1 + linear ramp + bump, ~0.6 … 2.3) has transparent and visible
/// stretches everywhere, with visible bands on both sides of an empty one.
fn gappy_tf() -> TransferFunction {
    TransferFunction::new(
        0.5,
        2.5,
        vec![
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
            [0.2, 0.8, 0.4, 0.2],
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0],
            [0.9, 0.7, 0.1, 0.5],
            [1.0, 0.2, 0.1, 0.9],
        ],
    )
    .unwrap()
    .with_unit_distance(0.05)
    .unwrap()
}

fn camera(width: usize) -> Camera {
    Camera::perspective(
        [1.9, 1.4, 1.6],
        [0.5, 0.5, 0.5],
        [0.0, 0.0, 1.0],
        35.0,
        width,
        width,
    )
}

fn on_off(
    kd: &KdTree,
    field: &str,
    cam: &Camera,
    tf: &TransferFunction,
    p: &RenderParams,
) -> (Image, Image) {
    let on = render(
        kd,
        field,
        cam,
        tf,
        &RenderParams {
            empty_space_skipping: true,
            ..*p
        },
    )
    .unwrap();
    let off = render(
        kd,
        field,
        cam,
        tf,
        &RenderParams {
            empty_space_skipping: false,
            ..*p
        },
    )
    .unwrap();
    (on, off)
}

/// The parameter variants every hierarchy is rendered with.
fn variants(h: &Hierarchy) -> Vec<(String, RenderParams)> {
    let adaptive = Integration::Adaptive(AdaptiveParams::default());
    let d = RenderParams::default();
    vec![
        ("fixed".into(), d),
        (
            "adaptive".into(),
            RenderParams {
                integration: adaptive,
                ..d
            },
        ),
        (
            "pre-classified".into(),
            RenderParams {
                classification: Classification::Pre,
                ..d
            },
        ),
        (
            "uncorrected, f32".into(),
            RenderParams {
                opacity_correction: false,
                accumulation: Accumulation::F32,
                ..d
            },
        ),
        (
            "coarser cut, opaque end".into(),
            RenderParams {
                max_level: h.finest_level().saturating_sub(1),
                lod_pixels: 1.5,
                early_termination: 1.0,
                ..d
            },
        ),
        (
            "adaptive, pre-classified, coarse step".into(),
            RenderParams {
                integration: adaptive,
                classification: Classification::Pre,
                step: Some(0.03),
                ..d
            },
        ),
    ]
}

#[test]
fn skipping_leaves_every_image_bit_for_bit_the_same() {
    let tf = gappy_tf();
    let cam = camera(40);
    let mut checked = 0;
    // Evaluations with and without skipping per field and variant, over the hierarchies.
    let mut evals = std::collections::BTreeMap::new();
    for h in test_set().unwrap() {
        let kd = KdTree::build(&h).unwrap();
        for field in ["cell", "vertex"] {
            for (what, p) in variants(&h) {
                let (on, off) = on_off(&kd, field, &cam, &tf, &p);
                assert_same(&on, &off, &format!("{field}, {what}"));
                assert!(on.stats.evaluations <= off.stats.evaluations);
                assert!(on.rgba.iter().any(|&x| x > 0.01), "{field}, {what}: blank");
                let e = evals.entry((field, what)).or_insert((0, 0));
                e.0 += on.stats.evaluations;
                e.1 += off.stats.evaluations;
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 5 * 2 * 6);
    // Something is skipped in every variant (the small test patches have few empty
    // macro-cells; the large drop is the next tests' matter).
    for ((field, what), (on, off)) in evals {
        assert!(
            on < off,
            "{field}, {what}: {on} evaluations with skipping, {off} without"
        );
    }
}

/// A transfer function with visible entries scattered at random (narrow bands next to
/// transparent ones), for many seeds: the ranges and the prefix table must be conservative
/// for whatever falls near a band's edge.
#[test]
fn skipping_is_exact_for_random_banded_transfer_functions() {
    let mut rng = samr::synthetic::Rng::new(17);
    let hs = test_set().unwrap();
    for round in 0..8 {
        let n = 4 + (rng.unit() * 60.0) as usize;
        let table: Vec<[f64; 4]> = (0..n)
            .map(|_| {
                if rng.unit() < 0.25 {
                    [rng.unit(), rng.unit(), rng.unit(), rng.unit()]
                } else {
                    [0.0; 4]
                }
            })
            .collect();
        let tf = TransferFunction::new(0.6, 2.3, table)
            .unwrap()
            .with_unit_distance(0.1)
            .unwrap();
        let h = &hs[round % hs.len()];
        let kd = KdTree::build(h).unwrap();
        for field in ["cell", "vertex"] {
            for (what, p) in variants(h).into_iter().take(3) {
                let (on, off) = on_off(&kd, field, &camera(24), &tf, &p);
                assert_same(&on, &off, &format!("round {round}, {field}, {what}"));
            }
        }
    }
}

/// A mostly transparent frame: a narrow shell of the generated bump is visible, the rest is
/// empty space. Skipping cuts the evaluations to a fraction (the target of issue 22 on the
/// 26 M-cell benchmark is a quarter); an all-transparent transfer function evaluates
/// nothing and draws the background.
#[test]
fn evaluations_drop_where_the_volume_is_mostly_transparent() {
    let h = generate(&SynthParams {
        seed: 3,
        root_cells: [32, 32, 32],
        ratios: vec![[2; 3], [4; 3]],
        spheres: 3,
        band: 0.05,
        ..Default::default()
    })
    .unwrap();
    let kd = KdTree::build(&h).unwrap();
    let mut shell = vec![[0.0; 4]; 64];
    for e in &mut shell[50..53] {
        *e = [1.0, 0.6, 0.2, 0.8];
    }
    let tf = TransferFunction::new(0.6, 2.3, shell)
        .unwrap()
        .with_unit_distance(0.05)
        .unwrap();
    for field in ["cell", "vertex"] {
        let (on, off) = on_off(&kd, field, &camera(64), &tf, &RenderParams::default());
        assert_same(&on, &off, field);
        let ratio = on.stats.evaluations as f64 / off.stats.evaluations as f64;
        assert!(
            ratio < 0.25,
            "{field}: {} of {} evaluations ({ratio:.3})",
            on.stats.evaluations,
            off.stats.evaluations
        );
        assert!(on.rgba.iter().any(|&x| x > 0.01), "{field}: blank");
    }
    // Cell data, integrated exactly cell by cell: the walk leaves empty macro-cells in one
    // move; the chords after it are the same bit for bit, also for rays along the axes and
    // the diagonals (ties between the crossings of several axes).
    let adaptive = RenderParams {
        integration: Integration::Adaptive(AdaptiveParams::default()),
        ..Default::default()
    };
    let cams = [
        camera(48),
        Camera::orthographic([0.5, 0.5, 3.0], [0.5; 3], [0.0, 1.0, 0.0], 0.6, 40, 40),
        Camera::orthographic([3.0, 3.0, 3.0], [0.5; 3], [0.0, 0.0, 1.0], 0.8, 40, 40),
        Camera::perspective(
            [0.5, 0.5, 0.5],
            [1.0, 1.0, 0.5],
            [0.0, 0.0, 1.0],
            80.0,
            40,
            40,
        ),
    ];
    for (i, cam) in cams.iter().enumerate() {
        let (on, off) = on_off(&kd, "cell", cam, &tf, &adaptive);
        assert_same(&on, &off, &format!("cell, adaptive, camera {i}"));
        assert!(
            on.stats.evaluations * 4 < off.stats.evaluations,
            "camera {i}"
        );
    }
    let clear = TransferFunction::constant(0.0, 1.0, [1.0, 1.0, 1.0, 0.0]).unwrap();
    let p = RenderParams {
        background: [0.2, 0.3, 0.4, 1.0],
        ..Default::default()
    };
    let (on, off) = on_off(&kd, "vertex", &camera(32), &clear, &p);
    assert_same(&on, &off, "all transparent");
    assert_eq!(on.stats.evaluations, 0);
    assert!(off.stats.evaluations > 0);
}

/// Through a render cache: the ranges are computed once, and frames with another transfer
/// function or camera (no pass over the data) give the images of frames without skipping.
#[test]
fn cached_ranges_follow_transfer_function_changes() {
    let h: Arc<Hierarchy> = test_set().unwrap().swap_remove(2);
    let kd = KdTree::build(&h).unwrap();
    let mut cache = RenderCache::new();
    let tfs = [
        gappy_tf(),
        TransferFunction::new(0.5, 2.5, vec![[0.0; 4], [1.0, 0.5, 0.0, 0.7], [0.0; 4]]).unwrap(),
        TransferFunction::constant(0.0, 1.0, [0.5, 0.5, 0.5, 0.2]).unwrap(),
        // Ranges over part of the data: values below (above) take the transparent first
        // (last) entry, the common empty space of real data.
        TransferFunction::new(
            1.6,
            2.4,
            vec![[0.0; 4], [1.0, 0.5, 0.0, 0.3], [0.2, 0.3, 1.0, 0.9]],
        )
        .unwrap()
        .with_unit_distance(0.05)
        .unwrap(),
        TransferFunction::new(
            0.5,
            1.2,
            vec![
                [1.0, 0.5, 0.0, 0.3],
                [0.3, 0.5, 0.0, 0.6],
                [0.0; 4],
                [0.0; 4],
            ],
        )
        .unwrap()
        .with_unit_distance(0.05)
        .unwrap(),
    ];
    for field in ["vertex", "cell"] {
        for (i, tf) in tfs.iter().enumerate() {
            for cam in [
                camera(24),
                Camera::perspective([-0.8, 0.4, 0.3], [0.5; 3], [0.0, 0.0, 1.0], 50.0, 24, 24),
            ] {
                let params = RenderParams::default();
                let req = RenderRequest {
                    field,
                    camera: &cam,
                    tf,
                    params: &params,
                    stops: None,
                };
                let got = cache.render_with_stops(&kd, &req, &mut |_| true).unwrap();
                let off = RenderParams {
                    empty_space_skipping: false,
                    ..params
                };
                let want = render(&kd, field, &cam, tf, &off).unwrap();
                assert_same(&got, &want, &format!("{field}, transfer function {i}"));
                if i >= 3 {
                    assert!(
                        got.stats.evaluations * 2 < want.stats.evaluations,
                        "{field}, transfer function {i}: {} vs {} evaluations",
                        got.stats.evaluations,
                        want.stats.evaluations
                    );
                }
            }
        }
    }
}
