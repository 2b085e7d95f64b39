//! The GPU raycaster (thesis 5.5.1–5.5.2, `samr::render::gpu`) against the CPU raycaster on
//! generated hierarchies (ratios 2, 4 and mixed; cell and vertex data; perspective and
//! parallel views; LOD cuts, pre-classification, no opacity correction, background), and
//! against Beer–Lambert on constant fields. These tests need a wgpu adapter (lavapipe on
//! machines without a GPU: Debian `libvulkan1` and `mesa-vulkan-drivers`); without one they
//! fail, they do not skip.
#![cfg(feature = "gpu")]

use std::sync::Arc;

use samr::decompose::KdTree;
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};
use samr::render::gpu::GpuRenderer;
use samr::render::{
    render, render_with_stops, Camera, Classification, Image, Integration, RenderParams,
    TransferFunction,
};
use samr::synthetic::test_set;

mod common;
use common::ramp_tf;

/// Agreement required between GPU (f32) and CPU (f64) frames, on premultiplied RGBA
/// quantised to 8 bits: root-mean-square and largest difference, in units of 1/255.
const RMSE_MAX: f64 = 0.5;
const DIFF_MAX: f64 = 2.0;

fn gpu() -> GpuRenderer {
    GpuRenderer::new().unwrap_or_else(|e| {
        panic!(
            "GpuRenderer::new failed: {e}\n(these tests need a wgpu adapter; on Debian without a \
             GPU install libvulkan1 and mesa-vulkan-drivers for lavapipe)"
        )
    })
}

/// RMSE and largest difference of two frames' premultiplied RGBA in 8-bit units.
fn diff(a: &Image, b: &Image) -> (f64, f64) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let q = |x: f32| (f64::from(x).clamp(0.0, 1.0) * 255.0).round();
    let (mut sum, mut max) = (0.0, 0.0f64);
    for (x, y) in a.rgba.iter().zip(&b.rgba) {
        let d = (q(*x) - q(*y)).abs();
        sum += d * d;
        max = max.max(d);
    }
    ((sum / a.rgba.len() as f64).sqrt(), max)
}

#[test]
fn gpu_matches_cpu_on_generated_hierarchies() {
    let mut g = gpu();
    eprintln!("adapter: {}", g.adapter_info());
    let set = test_set().unwrap();
    let persp = |w| Camera::perspective([1.9, -0.8, 1.4], [0.5; 3], [0.0, 0.0, 1.0], 38.0, w, w);
    let ortho = |w| Camera::orthographic([-0.6, 1.7, 1.3], [0.5; 3], [0.0, 0.0, 1.0], 0.75, w, w);
    // Perspective from inside the domain: blocks behind the eye, eye on split planes' sides.
    let inside = |w| {
        Camera::perspective(
            [0.3, 0.35, 0.4],
            [0.9, 0.7, 0.8],
            [0.0, 0.0, 1.0],
            70.0,
            w,
            w,
        )
    };
    let base = RenderParams::default();
    let variants: Vec<(&str, Camera, RenderParams)> = vec![
        ("perspective", persp(64), base),
        ("parallel", ortho(64), base),
        ("inside", inside(48), base),
        (
            "LOD 2 px, max level 2",
            persp(48),
            RenderParams {
                lod_pixels: 2.0,
                max_level: 2,
                ..base
            },
        ),
        (
            "pre-classified, background",
            ortho(48),
            RenderParams {
                classification: Classification::Pre,
                background: [0.2, 0.3, 0.4, 0.5],
                ..base
            },
        ),
        (
            "no opacity correction, no termination",
            persp(48),
            RenderParams {
                opacity_correction: false,
                early_termination: 1.0,
                step: Some(0.02),
                ..base
            },
        ),
    ];
    let mut worst = (0.0f64, 0.0f64);
    for (hi, h) in set.iter().enumerate() {
        let kd = KdTree::build(h).unwrap();
        for field in ["cell", "vertex"] {
            let (vmin, vmax) = h.field(field).unwrap().range();
            let tf = ramp_tf(vmin, vmax);
            for (name, cam, p) in &variants {
                let cpu = render(&kd, field, cam, &tf, p).unwrap();
                let img = g.render(&kd, field, cam, &tf, p).unwrap();
                let (rmse, max) = diff(&cpu, &img);
                eprintln!("hierarchy {hi} {field} {name}: RMSE {rmse:.3}/255, max {max}/255");
                assert!(
                    rmse <= RMSE_MAX && max <= DIFF_MAX,
                    "hierarchy {hi} {field} {name}: RMSE {rmse:.3}/255, max {max}/255"
                );
                let lit = cpu.rgba.chunks(4).filter(|p| p[3] > 0.05).count();
                assert!(
                    lit > cpu.width * cpu.height / 10,
                    "{name}: {lit} visible pixels"
                );
                assert_eq!(img.stats.lod_blocks, cpu.stats.lod_blocks);
                worst = (worst.0.max(rmse), worst.1.max(max));
            }
        }
    }
    eprintln!("worst: RMSE {:.3}/255, max {}/255", worst.0, worst.1);
}

/// `like`'s boxes with both a cell and a vertex field of constant value `v`.
fn constant(like: &Hierarchy, v: f64) -> Arc<Hierarchy> {
    let mut b = HierarchyBuilder::new(like.origin());
    let c = b.add_field("c", Centering::Cell);
    let vf = b.add_field("v", Centering::Vertex);
    for (l, lv) in like.levels().iter().enumerate() {
        b.add_level(lv.spacing, lv.ratio);
        for &p in &lv.patches {
            let bx = like.patch(p).cells;
            let m = b.add_patch(l, bx).unwrap();
            let nc = bx.num_cells() as usize;
            let vb = IndexBox::new(bx.lo, bx.hi.map(|x| x + 1));
            let nv = vb.num_cells() as usize;
            b.set_samples(c, l, m, bx, Samples::from_f64(vec![v; nc]))
                .unwrap();
            b.set_samples(vf, l, m, bx, Samples::from_f64(vec![v; nv]))
                .unwrap();
        }
    }
    b.build().unwrap()
}

#[test]
fn constant_field_gives_beer_lambert_over_all_levels() {
    let mut g = gpu();
    let set = test_set().unwrap();
    let (alpha0, unit) = (0.3, 0.25);
    let rgb = [0.8, 0.4, 0.2];
    let tf = TransferFunction::constant(0.0, 1.0, [rgb[0], rgb[1], rgb[2], alpha0])
        .unwrap()
        .with_unit_distance(unit)
        .unwrap();
    let kappa = -(1.0f64 - alpha0).ln() / unit;
    // Along x through [0,1]³: every ray inside the domain's shadow has chord 1.
    let cam = Camera::orthographic([-1.0, 0.5, 0.5], [0.5; 3], [0.0, 0.0, 1.0], 0.5, 32, 32);
    let p = RenderParams {
        early_termination: 1.0,
        ..Default::default()
    };
    let want = 1.0 - (-kappa).exp();
    for (hi, like) in [&set[1], &set[3]].into_iter().enumerate() {
        let h = constant(like, 0.5);
        let kd = KdTree::build(&h).unwrap();
        assert!(h.num_levels() >= 3);
        for field in ["c", "v"] {
            let img = g.render(&kd, field, &cam, &tf, &p).unwrap();
            let mut worst: f64 = 0.0;
            for px in img.rgba.chunks(4) {
                let a = f64::from(px[3]);
                worst = worst.max((a - want).abs());
                for ch in 0..3 {
                    worst = worst.max((f64::from(px[ch]) - rgb[ch] * want).abs());
                }
            }
            assert!(
                worst < 2e-5,
                "hierarchy {hi} {field}: opacity deviates {worst:e} from 1 − e^(−κ) = {want}"
            );
        }
    }
}

#[test]
fn gpu_frames_are_deterministic_and_reuse_uploads() {
    let mut g = gpu();
    let h = &test_set().unwrap()[2];
    let kd = KdTree::build(h).unwrap();
    let (vmin, vmax) = h.field("vertex").unwrap().range();
    let tf = ramp_tf(vmin, vmax);
    let cam = Camera::perspective([1.8, 1.5, -0.7], [0.5; 3], [0.0, 0.0, 1.0], 40.0, 40, 40);
    let p = RenderParams::default();
    let a = g.render(&kd, "vertex", &cam, &tf, &p).unwrap();
    // Another field and back: the upload is replaced, and the frame is the same.
    g.render(&kd, "cell", &cam, &tf, &p).unwrap();
    let b = g.render(&kd, "vertex", &cam, &tf, &p).unwrap();
    let c = g.render(&kd, "vertex", &cam, &tf, &p).unwrap();
    assert_eq!(a.rgba, b.rgba);
    assert_eq!(b.rgba, c.rgba);
}

/// Opaque geometry (stop points, as vtkSAMRVolumeMapper reads them from the depth buffer)
/// ends the GPU's rays where it ends the CPU's: on the left half of the image every ray stops
/// at the depth of the domain's centre, the right half has no geometry.
#[test]
fn gpu_rays_stop_at_opaque_geometry_like_the_cpu() {
    let mut g = gpu();
    let (w, hgt) = (40, 36);
    let stops: Vec<[f64; 3]> = (0..w * hgt)
        .map(|i| {
            if i % w < w / 2 {
                [0.5; 3]
            } else {
                [f64::NAN; 3]
            }
        })
        .collect();
    for h in &test_set().unwrap()[..3] {
        let kd = KdTree::build(h).unwrap();
        for field in ["cell", "vertex"] {
            let (vmin, vmax) = h.field(field).unwrap().range();
            let tf = ramp_tf(vmin, vmax);
            let cam =
                Camera::perspective([1.8, 1.5, -0.7], [0.5; 3], [0.0, 0.0, 1.0], 40.0, w, hgt);
            let p = RenderParams::default();
            let cpu =
                render_with_stops(&kd, field, &cam, &tf, &p, Some(&stops), &mut |_| true).unwrap();
            let img = g
                .render_with_stops(&kd, field, &cam, &tf, &p, Some(&stops))
                .unwrap();
            let (rmse, max) = diff(&cpu, &img);
            assert!(
                rmse <= RMSE_MAX && max <= DIFF_MAX,
                "{field}: RMSE {rmse:.3}/255, max {max}/255"
            );
            // The stops change the left half and only it.
            let open = g.render(&kd, field, &cam, &tf, &p).unwrap();
            let alpha = |im: &Image, x: usize, y: usize| im.rgba[4 * (y * w + x) + 3];
            let (mut less, mut same) = (0, true);
            for y in 0..hgt {
                for x in 0..w {
                    if x < w / 2 {
                        less += usize::from(alpha(&img, x, y) + 0.02 < alpha(&open, x, y));
                    } else {
                        same &= alpha(&img, x, y) == alpha(&open, x, y);
                    }
                }
            }
            assert!(same, "{field}: pixels without geometry changed");
            assert!(
                less > w * hgt / 8,
                "{field}: only {less} pixels lost opacity"
            );
        }
    }
    // A stop list of the wrong size is an error, not a crash.
    let h = &test_set().unwrap()[0];
    let kd = KdTree::build(h).unwrap();
    let cam = Camera::perspective([1.8, 1.5, 1.7], [0.5; 3], [0.0, 0.0, 1.0], 40.0, 8, 8);
    let tf = ramp_tf(0.0, 2.0);
    let p = RenderParams::default();
    assert!(g
        .render_with_stops(&kd, "cell", &cam, &tf, &p, Some(&stops))
        .is_err());
}

#[test]
fn gpu_rejects_what_it_does_not_do() {
    let mut g = gpu();
    let h = &test_set().unwrap()[0];
    let kd = KdTree::build(h).unwrap();
    let tf = ramp_tf(0.0, 2.0);
    let cam = Camera::perspective([1.8, 1.5, 1.7], [0.5; 3], [0.0, 0.0, 1.0], 40.0, 8, 8);
    let adaptive = RenderParams {
        integration: Integration::Adaptive(Default::default()),
        ..Default::default()
    };
    assert!(g.render(&kd, "vertex", &cam, &tf, &adaptive).is_err());
    assert!(g
        .render(&kd, "nope", &cam, &tf, &RenderParams::default())
        .is_err());
    let bad = RenderParams {
        step: Some(-1.0),
        ..Default::default()
    };
    assert!(g.render(&kd, "cell", &cam, &tf, &bad).is_err());
    let zero = Camera::perspective([1.8, 1.5, 1.7], [0.5; 3], [0.0, 0.0, 1.0], 40.0, 0, 8);
    assert!(g
        .render(&kd, "cell", &zero, &tf, &RenderParams::default())
        .is_err());
}

/// Empty-space skipping on the GPU: on and off give the same frames (the steps left out are
/// those of macro-cells the transfer function makes transparent; the others keep their
/// positions), for cell and vertex data, pre-classification and a coarser LOD cut, with
/// transfer functions transparent over most of the data's range, in a gap, and everywhere.
#[test]
fn gpu_skipping_leaves_frames_the_same() {
    let mut g = gpu();
    let cam = Camera::perspective([1.9, 1.4, 1.6], [0.5; 3], [0.0, 0.0, 1.0], 35.0, 48, 48);
    let mut table = vec![[0.0; 4]; 40];
    for (i, e) in table.iter_mut().enumerate() {
        if (22..26).contains(&i) || i >= 33 {
            *e = [1.0, 0.5 + 0.01 * i as f64, 0.2, 0.6];
        }
    }
    let tfs = [
        TransferFunction::new(0.6, 2.3, table)
            .unwrap()
            .with_unit_distance(0.05)
            .unwrap(),
        TransferFunction::constant(0.0, 1.0, [1.0, 1.0, 1.0, 0.0]).unwrap(),
    ];
    let mut frames = 0;
    for h in test_set().unwrap().iter().take(3) {
        let kd = KdTree::build(h).unwrap();
        for field in ["cell", "vertex"] {
            for (ti, tf) in tfs.iter().enumerate() {
                for p in [
                    RenderParams::default(),
                    RenderParams {
                        classification: Classification::Pre,
                        max_level: 1,
                        ..Default::default()
                    },
                ] {
                    let on = g.render(&kd, field, &cam, tf, &p).unwrap();
                    let off = RenderParams {
                        empty_space_skipping: false,
                        ..p
                    };
                    let off = g.render(&kd, field, &cam, tf, &off).unwrap();
                    let n = on
                        .rgba
                        .iter()
                        .zip(&off.rgba)
                        .filter(|(a, b)| a.to_bits() != b.to_bits())
                        .count();
                    let (rmse, max) = diff(&on, &off);
                    assert!(
                        n == 0,
                        "{field}, tf {ti}, {p:?}: {n} channels differ (rmse {rmse}, max {max} /255)"
                    );
                    if ti == 0 {
                        assert!(on.rgba.iter().any(|&x| x > 0.01), "{field}: blank");
                    }
                    frames += 1;
                }
            }
        }
    }
    assert_eq!(frames, 3 * 2 * 2 * 2);
}
