//! Time-dependent hierarchies (thesis 5.6): merged grids of moving key frames (exact cover of
//! the union, nesting, counts), key-frame projection and the interpolants (exact at key frames,
//! analytic moving wave: Hermite and flux beat linear), consumers on interpolated hierarchies,
//! and the errors for incompatible key frames and bad requests.

use std::collections::HashMap;
use std::sync::Arc;

use samr::decompose::KdTree;
use samr::interp::Sampler;
use samr::iso::{contour, IsoMode};
use samr::model::{Hierarchy, HierarchyBuilder, IndexBox};
use samr::regrid::ClusterParams;
use samr::synthetic::WavePacket;
use samr::temporal::{merge_grids, FluxFields, Interpolant, KeyFrameRequest, KeyFrames};
use samr::Error;

/// The thesis' dataset III (5.6.3): the damped cosine packet travelling along x.
const WAVE: WavePacket = WavePacket {
    speed: 1.0,
    wavelength: 0.3,
    width: 0.25,
};

fn wave(p: [f64; 3], t: f64) -> f64 {
    WAVE.value(p, t)
}

fn wave_frame(t: f64, root: [i64; 3], ratio: i64, levels: usize) -> Arc<Hierarchy> {
    WAVE.frame(t, root, ratio, levels).unwrap()
}

/// Cells of `b` covered by the boxes of `level` (disjoint), counted by intersection.
fn covered_cells(b: &IndexBox, level: &[IndexBox]) -> u64 {
    level
        .iter()
        .filter_map(|m| m.intersect(b))
        .map(|i| i.num_cells())
        .sum()
}

fn level_boxes(h: &Hierarchy, l: usize) -> Vec<IndexBox> {
    h.level(l)
        .patches
        .iter()
        .map(|&p| h.patch(p).cells)
        .collect()
}

/// Pairs of generated unrestricted hierarchies with the same root and ratios but patches in
/// other places (different seeds): "moving" key frames with level jumps ≥ 2, ratios 2, 4 and
/// mixed.
fn generated_pairs() -> Vec<(Arc<Hierarchy>, Arc<Hierarchy>)> {
    [
        vec![[2; 3], [2; 3], [2; 3]],
        vec![[4; 3], [2; 3]],
        vec![[2, 4, 2], [2; 3], [4; 3]],
    ]
    .into_iter()
    .enumerate()
    .map(|(i, ratios)| {
        let g =
            |seed| samr::synthetic::generate(&samr::synthetic::test_params(seed, ratios.clone()));
        (g(10 + i as u64).unwrap(), g(20 + i as u64).unwrap())
    })
    .collect()
}

/// Checks a merged grid against its key frames: it builds into a valid hierarchy (disjoint
/// subgrids, nesting), every key-frame cell of level l lies in the merged level l, and every
/// merged level-(l+1) subgrid lies over cells some key frame refines (no subgrid without a
/// reason: its parent cells are tagged, eq. 5.5).
fn check_merge(frames: &[&Hierarchy]) -> samr::temporal::MergedGrid {
    let cluster = KeyFrameRequest::default().cluster;
    let grid = merge_grids(frames, &cluster).expect("compatible key frames merge");
    let mut b = HierarchyBuilder::new(grid.origin);
    for (l, lv) in grid.levels.iter().enumerate() {
        b.add_level(lv.spacing, lv.ratio);
        for bx in &lv.boxes {
            b.add_patch(l, *bx).unwrap();
        }
    }
    let merged = b.build().expect("the merged grid is a valid hierarchy");
    let deepest = frames.iter().map(|f| f.num_levels()).max().unwrap();
    assert_eq!(merged.num_levels(), deepest);
    for l in 0..deepest {
        let mb = level_boxes(&merged, l);
        for (k, f) in frames.iter().enumerate() {
            if l >= f.num_levels() {
                continue;
            }
            for fb in level_boxes(f, l) {
                assert_eq!(
                    covered_cells(&fb, &mb),
                    fb.num_cells(),
                    "key frame {k}, level {l}: box {fb} not inside the merged level"
                );
            }
        }
        let c = grid.counts[l];
        assert!(c.union_cells <= c.merged_cells && c.max_frame_cells <= c.union_cells);
        if l > 0 {
            let r = grid.levels[l].ratio;
            for g in &mb {
                // Each merged subgrid's coarse footprint must meet some key frame's level l.
                let hit = frames
                    .iter()
                    .filter(|f| f.num_levels() > l)
                    .any(|f| covered_cells(g, &level_boxes(f, l)) > 0);
                assert!(
                    hit,
                    "level {l}: subgrid {g} (ratio {r:?}) covers no refined cell"
                );
            }
        }
    }
    grid
}

fn increase(grid: &samr::temporal::MergedGrid) -> (f64, usize, usize) {
    let merged: u64 = grid.counts.iter().map(|c| c.merged_cells).sum();
    let frame: u64 = grid.counts.iter().map(|c| c.max_frame_cells).sum();
    let patches = grid.counts.iter().map(|c| c.merged_patches).sum();
    let frame_patches = grid.counts.iter().map(|c| c.max_frame_patches).sum();
    (
        100.0 * (merged as f64 / frame as f64 - 1.0),
        patches,
        frame_patches,
    )
}

#[test]
fn merged_grids_cover_the_union_of_moving_key_frames() {
    for (a, b) in generated_pairs() {
        let grid = check_merge(&[&a, &b]);
        let (inc, p, fp) = increase(&grid);
        println!("generated pair: +{inc:.1} % cells, {p} patches (key frames up to {fp})");
    }
    let frames: Vec<Arc<Hierarchy>> = (0..4)
        .map(|k| wave_frame(0.08 * k as f64, [32, 16, 16], 2, 3))
        .collect();
    let refs: Vec<&Hierarchy> = frames.iter().map(|f| f.as_ref()).collect();
    for set in [&refs[0..2], &refs[1..3], &refs[0..4]] {
        let grid = check_merge(set);
        let (inc, p, fp) = increase(&grid);
        println!(
            "wave, {} key frames: +{inc:.1} % cells, {p} patches (key frames up to {fp})",
            set.len()
        );
    }
    let ratio4: Vec<Arc<Hierarchy>> = (0..2)
        .map(|k| wave_frame(0.1 * k as f64, [16, 8, 8], 4, 3))
        .collect();
    check_merge(&[&ratio4[0], &ratio4[1]]);
}

#[test]
fn merged_grid_is_independent_of_thread_count() {
    let (a, b) = generated_pairs().remove(2);
    let cluster = KeyFrameRequest::default().cluster;
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let kf = KeyFrames::new(
                    &[(0.0, a.clone()), (1.0, b.clone())],
                    &KeyFrameRequest::default(),
                )
                .unwrap();
                let h = kf.interpolate(0.3, Interpolant::Linear).unwrap();
                (
                    merge_grids(&[&a, &b], &cluster).unwrap().levels,
                    h.field("vertex").unwrap().data.clone(),
                )
            })
    };
    assert_eq!(run(1), run(3));
}

/// Index of the cells each frame has at each level: level → cell → (patch, index).
fn cell_table(h: &Hierarchy) -> Vec<HashMap<[i64; 3], (usize, usize)>> {
    (0..h.num_levels())
        .map(|l| {
            let mut m = HashMap::new();
            for &p in &h.level(l).patches {
                let b = h.patch(p).cells;
                for c in b.cells() {
                    m.insert(c, (p, b.linear_index(c)));
                }
            }
            m
        })
        .collect()
}

#[test]
fn interpolation_at_key_frames_reproduces_them() {
    for (a, b) in generated_pairs() {
        let frames = [(0.0, a.clone()), (0.5, b.clone()), (1.5, a.clone())];
        let kf = KeyFrames::new(&frames, &KeyFrameRequest::default()).unwrap();
        for (k, (t, src)) in frames.iter().enumerate() {
            let table = cell_table(src);
            let kd = KdTree::build(src).unwrap();
            // Hermite weights differ from linear ones only between key frames; check it at one.
            let methods: &[Interpolant] = if k == 1 {
                &[Interpolant::Linear, Interpolant::Hermite]
            } else {
                &[Interpolant::Linear]
            };
            for &method in methods {
                let h = kf.interpolate(*t, method).unwrap();
                let cell = h.field("cell").unwrap();
                let vertex = h.field("vertex").unwrap();
                let (mut same, mut checked) = (0usize, 0usize);
                for (pid, p) in h.patches().iter().enumerate() {
                    for c in p.cells.cells() {
                        if let Some(&(sp, si)) = table.get(p.level).and_then(|m| m.get(&c)) {
                            let want = src.field("cell").unwrap().data[sp].get(si);
                            assert_eq!(
                                cell.data[pid].get(p.cells.linear_index(c)),
                                want,
                                "key frame {k} ({method:?}), level {}, cell {c:?}",
                                p.level
                            );
                            same += 1;
                        }
                    }
                    // Vertex data: the key frame's C0 interpolant over levels ≤ l (5.6.2).
                    let sampler = Sampler::new(&kd, "vertex", p.level).unwrap();
                    let hl = h.level(p.level).spacing;
                    let vb = IndexBox::new(p.cells.lo, p.cells.hi);
                    for v in vb.cells().step_by(7) {
                        let x = [0, 1, 2].map(|a| v[a] as f64 * hl[a]);
                        let want = sampler.sample(x).unwrap();
                        let vi =
                            IndexBox::new(p.cells.lo, p.cells.hi.map(|x| x + 1)).linear_index(v);
                        let got = vertex.data[pid].get(vi);
                        assert!(
                            (got - want).abs() <= 1e-6 * want.abs().max(1.0),
                            "vertex {v:?} at level {}: {got}, the key frame's {want}",
                            p.level
                        );
                        checked += 1;
                    }
                }
                assert!(same > 0 && checked > 0);
            }
        }
        // Half-way, linear interpolation is the mean of the two projections.
        let h0 = kf.interpolate(0.0, Interpolant::Linear).unwrap();
        let h1 = kf.interpolate(0.5, Interpolant::Linear).unwrap();
        let hm = kf.interpolate(0.25, Interpolant::Linear).unwrap();
        let (f0, f1, fm) = (
            h0.field("cell").unwrap(),
            h1.field("cell").unwrap(),
            hm.field("cell").unwrap(),
        );
        for p in 0..hm.num_patches() {
            for i in 0..fm.data[p].len() {
                let mean = 0.5 * (f0.data[p].get(i) + f1.data[p].get(i));
                assert!((fm.data[p].get(i) - mean).abs() <= 1e-12 * mean.abs().max(1.0));
            }
        }
    }
}

/// Edges used by other than exactly two triangles, away from the domain boundary.
fn open_edges(points: &[[f64; 3]], triangles: &[[u32; 3]], lo: [f64; 3], hi: [f64; 3]) -> usize {
    let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
    for t in triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let on_boundary =
        |p: [f64; 3]| (0..3).any(|a| (p[a] - lo[a]).abs() < 1e-9 || (p[a] - hi[a]).abs() < 1e-9);
    edges
        .iter()
        .filter(|((a, b), n)| {
            **n != 2 && !(on_boundary(points[*a as usize]) && on_boundary(points[*b as usize]))
        })
        .count()
}

#[test]
fn interpolated_hierarchies_feed_every_consumer() {
    let frames: Vec<(f64, Arc<Hierarchy>)> = (0..3)
        .map(|k| {
            (
                0.08 * k as f64,
                wave_frame(0.08 * k as f64, [32, 16, 16], 2, 3),
            )
        })
        .collect();
    let kf = KeyFrames::new(&frames, &KeyFrameRequest::default()).unwrap();
    let h = kf.interpolate(0.05, Interpolant::Hermite).unwrap();
    let kd = KdTree::build(&h).unwrap();
    let (lo, hi) = h.domain_bounds();
    for (field, mode) in [
        ("phi", IsoMode::Faces),
        ("density", IsoMode::Faces),
        ("density", IsoMode::Smooth),
    ] {
        let mesh = contour(&kd, field, &[1.2], mode, usize::MAX).unwrap();
        assert!(!mesh.triangles.is_empty(), "{field} {mode:?}: no surface");
        assert_eq!(
            open_edges(&mesh.points, &mesh.triangles, lo, hi),
            0,
            "{field} {mode:?}: cracks"
        );
    }
    let resampled = samr::interp::cell_to_vertex(&kd, "density").unwrap();
    assert_eq!(resampled.num_patches(), h.num_patches());
}

/// RMS of the interpolated density against the wave over the leaf cells, at cell centres.
fn rms_error(h: &Hierarchy, t: f64) -> f64 {
    let f = h.field("density").unwrap();
    let (mut sum, mut n) = (0.0, 0usize);
    for (pid, p) in h.patches().iter().enumerate() {
        let covered = h.covered_mask(pid);
        let hl = h.level(p.level).spacing;
        for (i, c) in p.cells.cells().enumerate() {
            if !covered[i] {
                let x = [0, 1, 2].map(|a| (c[a] as f64 + 0.5) * hl[a]);
                sum += (f.data[pid].get(i) - wave(x, t)).powi(2);
                n += 1;
            }
        }
    }
    (sum / n as f64).sqrt()
}

#[test]
fn moving_wave_hermite_and_flux_beat_linear() {
    // Dataset III: 64×32×32 root, two levels following the wave, 11 key frames.
    let dt = 0.08;
    let frames: Vec<(f64, Arc<Hierarchy>)> = (0..11)
        .map(|k| (dt * k as f64, wave_frame(dt * k as f64, [64, 32, 32], 2, 3)))
        .collect();
    let flux = FluxFields {
        density: "density".into(),
        velocity: ["vx".into(), "vy".into(), "vz".into()],
    };
    let mut errors = [0.0f64; 3];
    let mut at_key = 0.0f64;
    for i in 1..9 {
        let window = &frames[i - 1..i + 3];
        let request = KeyFrameRequest {
            fields: vec!["density".into()],
            flux: Some(flux.clone()),
            ..Default::default()
        };
        let kf = KeyFrames::new(window, &request).unwrap();
        for s in [0.25, 0.5, 0.75] {
            let t = frames[i].0 + s * dt;
            for (m, method) in [Interpolant::Linear, Interpolant::Hermite, Interpolant::Flux]
                .iter()
                .enumerate()
            {
                errors[m] += rms_error(&kf.interpolate(t, *method).unwrap(), t).powi(2);
            }
        }
        at_key = at_key.max(rms_error(
            &kf.interpolate(frames[i].0, Interpolant::Flux).unwrap(),
            frames[i].0,
        ));
    }
    let [linear, hermite, flux] = errors.map(|e| (e / 24.0).sqrt());
    println!(
        "moving wave, RMS error at intermediate times: linear {linear:.3e}, Hermite {hermite:.3e}, \
         flux {flux:.3e}; at key frames (projection only) {at_key:.3e}"
    );
    assert!(hermite < linear, "Hermite {hermite} ≥ linear {linear}");
    assert!(flux < linear, "flux {flux} ≥ linear {linear}");
}

fn message(e: Error) -> String {
    e.to_string()
}

#[test]
fn incompatible_key_frames_and_bad_requests_are_named_errors() {
    let a = wave_frame(0.0, [32, 16, 16], 2, 3);
    let b = wave_frame(0.1, [32, 16, 16], 2, 3);
    let other_root = wave_frame(0.1, [32, 16, 18], 2, 3);
    let other_ratio = wave_frame(0.1, [32, 16, 16], 4, 3);
    let req = KeyFrameRequest::default();
    let err = |frames: &[(f64, Arc<Hierarchy>)], req: &KeyFrameRequest| {
        message(KeyFrames::new(frames, req).err().expect("must fail"))
    };
    let m = err(&[(0.0, a.clone()), (1.0, other_root)], &req);
    assert!(m.contains("key frame 1") && m.contains("level-0"), "{m}");
    let m = err(&[(0.0, a.clone()), (1.0, other_ratio)], &req);
    assert!(
        m.contains("key frame 1") && m.contains("level 1") && m.contains("[4, 4, 4]"),
        "{m}"
    );
    let m = err(&[(0.0, a.clone())], &req);
    assert!(m.contains("at least 2 key frames"), "{m}");
    let m = err(&[(1.0, a.clone()), (0.5, b.clone())], &req);
    assert!(m.contains("strictly increasing"), "{m}");
    let m = err(&[(0.0, a.clone()), (f64::NAN, b.clone())], &req);
    assert!(m.contains("finite"), "{m}");
    let missing = KeyFrameRequest {
        fields: vec!["pressure".into()],
        ..Default::default()
    };
    let m = err(&[(0.0, a.clone()), (1.0, b.clone())], &missing);
    assert!(m.contains("key frame 0") && m.contains("pressure"), "{m}");
    let vertex_flux = KeyFrameRequest {
        flux: Some(FluxFields {
            density: "phi".into(),
            velocity: ["vx".into(), "vy".into(), "vz".into()],
        }),
        ..Default::default()
    };
    let m = err(&[(0.0, a.clone()), (1.0, b.clone())], &vertex_flux);
    assert!(m.contains("'phi'") && m.contains("cell data"), "{m}");
    let bad_cluster = KeyFrameRequest {
        cluster: ClusterParams {
            efficiency: 1.5,
            min_extent: 2,
        },
        ..Default::default()
    };
    assert!(err(&[(0.0, a.clone()), (1.0, b.clone())], &bad_cluster).contains("efficiency"));

    let kf = KeyFrames::new(&[(0.0, a.clone()), (1.0, b.clone())], &req).unwrap();
    let m = message(kf.interpolate(1.5, Interpolant::Linear).err().unwrap());
    assert!(m.contains("outside") && m.contains("[0, 1]"), "{m}");
    let m = message(kf.interpolate(0.5, Interpolant::Hermite).err().unwrap());
    assert!(m.contains("at least 3 key frames"), "{m}");
    let m = message(kf.interpolate(0.5, Interpolant::Flux).err().unwrap());
    assert!(m.contains("density and velocity"), "{m}");
}
