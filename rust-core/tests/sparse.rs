//! Sparse volumes → AMR hierarchies (thesis 4.4): complete covers, disjoint bricks, images
//! equal to the full grid's, the octree for comparison, and bad input.

use std::sync::Arc;

use samr::decompose::KdTree;
use samr::model::{Centering, Hierarchy, Samples};
use samr::regrid::ClusterParams;
use samr::render::{render, Camera, Image, RenderParams, TransferFunction};
use samr::sparse::{
    Method, OctreeParams, PyramidParams, Relevance, SparseHierarchy, SparseVolume, UniformVolume,
};
use samr::synthetic::vessel_tree;
use samr::Error;

mod common;
use common::psnr;

/// Opacity 0 below 0.25, then a ramp to 0.6 at 1 (per 1/64 of the unit cube).
fn vessel_tf() -> TransferFunction {
    TransferFunction::new(
        0.0,
        1.0,
        vec![
            [0.2, 0.2, 0.9, 0.0],
            [0.2, 0.3, 0.9, 0.0],
            [0.9, 0.4, 0.2, 0.3],
            [1.0, 0.9, 0.3, 0.6],
        ],
    )
    .unwrap()
    .with_unit_distance(1.0 / 64.0)
    .unwrap()
}

fn opacity(tf: TransferFunction) -> Relevance {
    Relevance::Opacity {
        tf,
        threshold: 0.03,
    }
}

/// The vessel tree as vertex data: `n`³ samples over the unit cube.
fn vessels(n: usize, seed: u64) -> UniformVolume {
    let c = n as i64 - 1;
    UniformVolume::new(
        "density",
        [0.0; 3],
        [1.0 / c as f64; 3],
        [c; 3],
        Centering::Vertex,
        Samples::from_f32(vessel_tree(n, 120, seed)),
    )
    .unwrap()
}

fn sparse(
    vol: UniformVolume,
    pyramid: &PyramidParams,
    rel: &Relevance,
    m: &Method,
) -> SparseHierarchy {
    let sv = SparseVolume::new(vol, pyramid).unwrap();
    sv.hierarchy(rel, m, &mut |_| true).unwrap()
}

fn full_grid(vol: UniformVolume) -> Arc<Hierarchy> {
    let p = PyramidParams {
        levels: Some(1),
        ..Default::default()
    };
    let rel = Relevance::Labels(vec![1.0]);
    sparse(vol, &p, &rel, &Method::default()).hierarchy
}

fn camera(w: usize) -> Camera {
    Camera::perspective(
        [2.3, 1.7, 1.4],
        [0.5, 0.5, 0.5],
        [0.0, 0.0, 1.0],
        30.0,
        w,
        w,
    )
}

fn image(h: &Arc<Hierarchy>, field: &str, tf: &TransferFunction) -> Image {
    // The default step, half a level-0 cell, gives every level's blocks steps of half their
    // cells: the same steps at the original resolution for any number of levels.
    let p = RenderParams::default();
    render(&KdTree::build(h).unwrap(), field, &camera(64), tf, &p).unwrap()
}

/// The properties every cover must have: relevant cells all inside bricks, bricks at the
/// original resolution and disjoint (the hierarchy validates), patches nested.
fn check_complete(s: &SparseHierarchy, what: &str) {
    let c = &s.cover;
    assert!(c.relevant_cells > 0, "{what}: nothing relevant");
    assert_eq!(
        c.enclosed_relevant, c.relevant_cells,
        "{what}: relevant cells left out"
    );
    assert!(c.covered_cells >= c.enclosed_relevant, "{what}");
    assert!(c.bricks > 0 && c.bricks <= c.patches, "{what}");
    let h = &s.hierarchy;
    let fine = h.finest_level();
    assert_eq!(h.level(fine).patches.len(), c.bricks, "{what}");
    // The kd decomposition of 5.2 takes it: disjoint same-level blocks covering the root.
    let kd = KdTree::build(h).unwrap();
    assert!(!kd.blocks(usize::MAX).is_empty(), "{what}");
}

#[test]
fn vessel_tree_cover_is_complete_tight_and_renders_like_the_full_grid() {
    let tf = vessel_tf();
    let rel = opacity(tf.clone());
    let amr = sparse(
        vessels(97, 7),
        &PyramidParams::default(),
        &rel,
        &Method::default(),
    );
    check_complete(&amr, "AMR");
    let c = amr.cover;
    assert!(
        c.relevant_cells * 40 < c.volume_cells,
        "the tree must be sparse: {c:?}"
    );
    assert!(c.covered_fraction() < 0.3, "{c:?}");
    assert!(c.hierarchy_bytes < c.volume_bytes / 2, "{c:?}");
    let full = full_grid(vessels(97, 7));
    let (a, b) = (
        image(&amr.hierarchy, "density", &tf),
        image(&full, "density", &tf),
    );
    assert!(b.rgba.iter().any(|x| *x > 0.05), "the tree must be visible");
    let q = psnr(&a, &b);
    assert!(q >= 50.0, "PSNR {q:.1} dB against the full grid");
}

#[test]
fn amr_cover_beats_the_octree_on_a_vessel_tree() {
    let rel = opacity(vessel_tf());
    let amr = sparse(
        vessels(129, 3),
        &PyramidParams::default(),
        &rel,
        &Method::default(),
    );
    check_complete(&amr, "AMR");
    for leaf in [8, 16, 32] {
        for fill in [1.0, 0.5] {
            let m = Method::Octree(OctreeParams { leaf, fill });
            let oct = sparse(vessels(129, 3), &PyramidParams::default(), &rel, &m);
            check_complete(&oct, "octree");
            assert_eq!(oct.cover.relevant_cells, amr.cover.relevant_cells);
            assert_eq!(oct.hierarchy.num_levels(), 2);
            // Tighter with fewer bricks than the octree at a comparable tightness.
            if leaf >= 16 {
                assert!(
                    amr.cover.irrelevant_covered() < oct.cover.irrelevant_covered(),
                    "leaf {leaf} fill {fill}: AMR {:?} octree {:?}",
                    amr.cover,
                    oct.cover
                );
            } else {
                assert!(
                    amr.cover.bricks < oct.cover.bricks,
                    "leaf {leaf} fill {fill}: AMR {:?} octree {:?}",
                    amr.cover,
                    oct.cover
                );
            }
        }
    }
}

/// A blob of cell data on a grid whose cells are not a multiple of the factors: padding, a
/// pyramid by 4 and by (2, 3, 2), mean values on the coarse levels.
#[test]
fn cell_data_with_padding_and_factors_4_and_mixed() {
    let cells = [70i64, 45, 53];
    let blob = |x: f64, y: f64, z: f64| {
        let r2 = (x - 0.3).powi(2) + (y - 0.6).powi(2) + (z - 0.5).powi(2);
        (-r2 / 0.01).exp()
    };
    let values: Vec<f64> = (0..cells[2])
        .flat_map(|z| (0..cells[1]).flat_map(move |y| (0..cells[0]).map(move |x| [x, y, z])))
        .map(|c| {
            let p = [0, 1, 2].map(|a| (c[a] as f64 + 0.5) / cells[a] as f64);
            blob(p[0], p[1], p[2])
        })
        .collect();
    let vol = || {
        UniformVolume::new(
            "blob",
            [0.0; 3],
            [0, 1, 2].map(|a| 1.0 / cells[a] as f64),
            cells,
            Centering::Cell,
            Samples::from_f64(values.clone()),
        )
        .unwrap()
    };
    let tf = TransferFunction::new(
        0.0,
        1.0,
        vec![
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [1.0, 0.5, 0.0, 0.4],
        ],
    )
    .unwrap()
    .with_unit_distance(0.02)
    .unwrap();
    let full = full_grid(vol());
    let reference = image(&full, "blob", &tf);
    // Ratio 4, mixed factors per axis, and per-axis depth (ratios (2, 2, 2) then (2, 1, 1)).
    for (factor, levels, per_axis) in [
        ([4; 3], Some(3), false),
        ([2, 3, 2], Some(3), false),
        ([2; 3], None, true),
    ] {
        let p = PyramidParams {
            factor,
            levels,
            per_axis,
        };
        let s = sparse(vol(), &p, &opacity(tf.clone()), &Method::default());
        check_complete(&s, &format!("factor {factor:?}"));
        let h = &s.hierarchy;
        if per_axis {
            assert_eq!(h.level(1).ratio, [2, 1, 1]);
            assert_eq!(h.level(2).ratio, [2; 3]);
        } else {
            assert_eq!(h.level(1).ratio, factor);
        }
        let factor = h.levels()[1..]
            .iter()
            .fold([1; 3], |s, l| [0, 1, 2].map(|a| s[a] * l.ratio[a]));
        // Coarse values are means of the voxels below: the root's sum times the voxels per
        // root cell is the volume's sum (the padding repeats the border, where the blob is 0).
        let f = h.field("blob").unwrap();
        let total: f64 = values.iter().sum();
        let per_root: f64 = (0..3).map(|a| factor[a] as f64).product();
        let root: f64 = h
            .level(0)
            .patches
            .iter()
            .map(|&p| {
                let s = &f.data[p];
                (0..s.len()).map(|i| s.get(i)).sum::<f64>()
            })
            .sum();
        assert!(
            (root * per_root - total).abs() < 1e-4 * total,
            "{factor:?}: {root} {total}"
        );
        let q = psnr(&image(h, "blob", &tf), &reference);
        assert!(q >= 50.0, "factor {factor:?}: PSNR {q:.1} dB");
    }
}

#[test]
fn label_sets_select_their_voxels() {
    // Labels 1..=3 in three boxes, 0 elsewhere; select 2 and 3.
    let n = 48i64;
    let label = |c: [i64; 3]| match c {
        [x, y, z] if x < 10 && y < 10 && z < 10 => 1.0,
        [x, y, _] if (20..30).contains(&x) && (5..40).contains(&y) => 2.0,
        [x, _, z] if x > 40 && z > 40 => 3.0,
        _ => 0.0,
    };
    let values: Vec<f32> = (0..n)
        .flat_map(|z| (0..n).flat_map(move |y| (0..n).map(move |x| [x, y, z])))
        .map(|c| label(c) as f32)
        .collect();
    let vol = UniformVolume::new(
        "label",
        [0.0; 3],
        [1.0; 3],
        [n; 3],
        Centering::Cell,
        Samples::from_f32(values),
    )
    .unwrap();
    let p = PyramidParams {
        levels: Some(3),
        ..Default::default()
    };
    let s = sparse(
        vol,
        &p,
        &Relevance::Labels(vec![2.0, 3.0]),
        &Method::default(),
    );
    check_complete(&s, "labels");
    assert_eq!(s.cover.relevant_cells, 10 * 35 * 48 + 7 * 48 * 7);
    // Label 1's corner is not covered at the original resolution.
    let fine = s.hierarchy.finest_level();
    for &p in &s.hierarchy.level(fine).patches {
        let b = s.hierarchy.patch(p).cells;
        assert!(!(b.lo[0] < 8 && b.lo[1] < 8 && b.lo[2] < 8), "{b}");
    }
    assert_eq!(s.cover.pyramid_bytes, 0);
}

#[test]
fn all_transparent_gives_the_root_alone_and_a_blank_image() {
    let vol = vessels(65, 1);
    let tf = TransferFunction::constant(0.0, 1.0, [1.0, 1.0, 1.0, 0.0]).unwrap();
    let s = sparse(
        vol,
        &PyramidParams::default(),
        &opacity(tf.clone()),
        &Method::default(),
    );
    assert_eq!(s.hierarchy.num_levels(), 1);
    assert_eq!(
        (
            s.cover.bricks,
            s.cover.relevant_cells,
            s.cover.covered_cells
        ),
        (0, 0, 0)
    );
    assert!(image(&s.hierarchy, "density", &tf)
        .rgba
        .iter()
        .all(|x| *x == 0.0));
    let oct = Method::Octree(OctreeParams::default());
    let s = sparse(
        vessels(65, 1),
        &PyramidParams::default(),
        &opacity(tf),
        &oct,
    );
    assert_eq!((s.hierarchy.num_levels(), s.cover.bricks), (1, 0));
}

#[test]
fn all_relevant_covers_the_whole_volume() {
    let tf = TransferFunction::constant(0.0, 1.0, [1.0, 1.0, 1.0, 0.99])
        .unwrap()
        .with_unit_distance(1.0 / 64.0)
        .unwrap();
    let s = sparse(
        vessels(65, 1),
        &PyramidParams::default(),
        &opacity(tf),
        &Method::default(),
    );
    check_complete(&s, "all relevant");
    assert_eq!(s.cover.covered_cells, s.cover.volume_cells);
    assert_eq!(s.cover.relevant_cells, s.cover.volume_cells);
}

#[test]
fn a_new_transfer_function_reuses_the_pyramid_and_matches_a_fresh_one() {
    let sv = SparseVolume::new(vessels(65, 5), &PyramidParams::default()).unwrap();
    let tf2 = TransferFunction::new(0.0, 1.0, vec![[1.0; 4], [1.0, 1.0, 1.0, 0.0]]).unwrap();
    let first = sv
        .hierarchy(&opacity(vessel_tf()), &Method::default(), &mut |_| true)
        .unwrap();
    let again = sv
        .hierarchy(&opacity(tf2.clone()), &Method::default(), &mut |_| true)
        .unwrap();
    let fresh = sparse(
        vessels(65, 5),
        &PyramidParams::default(),
        &opacity(tf2),
        &Method::default(),
    );
    assert_ne!(first.cover, again.cover);
    assert_eq!(again.cover, fresh.cover);
    let boxes = |h: &Hierarchy| h.patches().iter().map(|p| p.cells).collect::<Vec<_>>();
    assert_eq!(boxes(&again.hierarchy), boxes(&fresh.hierarchy));
}

#[test]
fn output_does_not_depend_on_the_number_of_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let s = sparse(
                vessels(81, 11),
                &PyramidParams::default(),
                &opacity(vessel_tf()),
                &Method::default(),
            );
            let f = s.hierarchy.field("density").unwrap().data.clone();
            (
                s.hierarchy
                    .patches()
                    .iter()
                    .map(|p| p.cells)
                    .collect::<Vec<_>>(),
                f,
                s.cover,
            )
        })
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn bad_input_is_a_named_error() {
    let msg = |e: Error| e.to_string();
    let vol = |cells: [i64; 3], n: usize, c: Centering| {
        UniformVolume::new(
            "v",
            [0.0; 3],
            [1.0; 3],
            cells,
            c,
            Samples::from_f32(vec![0.5; n]),
        )
    };
    // A 2-D image: one sample along z.
    let e = vol([8, 8, 0], 81, Centering::Vertex).unwrap_err();
    assert!(msg(e).contains("3-D volume"));
    let e = vol([8, 8, 8], 100, Centering::Vertex).unwrap_err();
    assert!(msg(e).contains("100 samples"));
    let mut nan = vec![0.5f32; 512];
    nan[77] = f32::NAN;
    let e = UniformVolume::new(
        "v",
        [0.0; 3],
        [1.0; 3],
        [8; 3],
        Centering::Cell,
        Samples::from_f32(nan),
    )
    .unwrap_err();
    assert!(msg(e).contains("sample 77 at (5, 1, 1)"));
    let e = UniformVolume::new(
        "v",
        [0.0; 3],
        [0.0, 1.0, 1.0],
        [8; 3],
        Centering::Cell,
        Samples::from_f32(vec![0.5; 512]),
    )
    .unwrap_err();
    assert!(msg(e).contains("spacing"));
    let ok = || vol([40; 3], 40 * 40 * 40, Centering::Cell).unwrap();
    assert!(SparseVolume::new(
        ok(),
        &PyramidParams {
            factor: [2, 0, 2],
            ..Default::default()
        }
    )
    .is_err());
    let sv = SparseVolume::new(ok(), &PyramidParams::default()).unwrap();
    let tf = TransferFunction::constant(0.0, 1.0, [1.0; 4]).unwrap();
    let bad_threshold = Relevance::Opacity { tf, threshold: 1.5 };
    assert!(msg(sv
        .hierarchy(&bad_threshold, &Method::default(), &mut |_| true)
        .unwrap_err())
    .contains("threshold"));
    let bad_cluster = Method::Amr(ClusterParams {
        efficiency: 0.0,
        min_extent: 8,
    });
    assert!(sv
        .hierarchy(&opacity(vessel_tf()), &bad_cluster, &mut |_| true)
        .is_err());
    let bad_leaf = Method::Octree(OctreeParams {
        leaf: 12,
        fill: 1.0,
    });
    assert!(msg(sv
        .hierarchy(&opacity(vessel_tf()), &bad_leaf, &mut |_| true)
        .unwrap_err())
    .contains("power of two"));
    assert_eq!(
        sv.hierarchy(&opacity(vessel_tf()), &Method::default(), &mut |_| false)
            .unwrap_err(),
        Error::Aborted
    );
}
