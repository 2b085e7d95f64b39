//! Structure-aware fuzzing of the crate's input-driven paths (issue 19): random, mostly
//! malformed hierarchies — levels, ratios (zero, negative, huge), overlapping, unaligned,
//! empty and far-away boxes, arrays of wrong length with NaN and ghost layers — and random
//! algorithm parameters, through every consumer; and random uniform volumes and transfer
//! functions through the sparse conversion. Every case must return `Ok` or `Err`; a panic
//! fails the test with the seed that reproduces it (`SAMR_FUZZ_SEED=…`).
//!
//! The case count is fixed (`SAMR_FUZZ_CASES`, default 400), so the run is deterministic.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicU64, Ordering};

use samr::decompose::KdTree;
use samr::interp::cell_to_vertex;
use samr::iso::{contour, IsoMode};
use samr::model::{Centering, HierarchyBuilder, IndexBox, Samples};
use samr::render::{render, Camera, RenderParams, TransferFunction};
use samr::slice::slice;
use samr::sparse::{Method, OctreeParams, PyramidParams, Relevance, SparseVolume, UniformVolume};
use samr::synthetic::Rng;

/// Cases that reached the consumers (a valid hierarchy or sparse volume), so that the test
/// fails if the generator stops producing any.
static REACHED: [AtomicU64; 2] = [AtomicU64::new(0), AtomicU64::new(0)];

fn pick<T: Copy>(r: &mut Rng, v: &[T]) -> T {
    v[r.below(v.len() as u64) as usize]
}

/// A float that is usually sensible and sometimes hostile.
fn number(r: &mut Rng, lo: f64, hi: f64) -> f64 {
    match r.below(20) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => -1e300,
        3 => 0.0,
        _ => lo + (hi - lo) * r.unit(),
    }
}

/// A generated (valid, unrestricted) hierarchy rebuilt with at most one mutation: a patch
/// dropped or moved by a cell, a ratio changed, an array cut short, a NaN sample; then the
/// consumers with hostile parameters (every other case), or random input from scratch.
fn hierarchy_case(seed: u64) {
    if seed.is_multiple_of(2) {
        return mutated_case(seed);
    }
    random_case(seed);
}

fn mutated_case(seed: u64) {
    let r = &mut Rng::new(seed);
    let ratios = vec![[pick(r, &[2, 4]); 3]; 1 + r.below(2) as usize];
    let src = samr::synthetic::generate(&samr::synthetic::test_params(seed, ratios)).unwrap();
    let mutation = r.below(8);
    let victim = r.below(src.num_patches() as u64) as usize;
    let mut b = HierarchyBuilder::new(src.origin());
    for (l, lv) in src.levels().iter().enumerate() {
        let ratio = if mutation == 1 && l == src.finest_level() {
            [3; 3]
        } else {
            lv.ratio
        };
        b.add_level(lv.spacing, ratio);
    }
    let mut index = vec![usize::MAX; src.num_patches()];
    for (id, p) in src.patches().iter().enumerate() {
        let mut cells = p.cells;
        match mutation {
            0 if id == victim && p.level > 0 => continue,
            2 if id == victim => {
                cells = IndexBox::new(cells.lo.map(|x| x + 1), cells.hi.map(|x| x + 1))
            }
            _ => {}
        }
        index[id] = b.add_patch(p.level, cells).unwrap();
    }
    for f in src.fields() {
        let k = b.add_field(&f.name, f.centering);
        for (id, p) in src.patches().iter().enumerate() {
            if index[id] == usize::MAX {
                continue;
            }
            let mut v: Vec<f64> = (0..f.data[id].len()).map(|i| f.data[id].get(i)).collect();
            if id == victim {
                match mutation {
                    3 => {
                        v.pop();
                    }
                    4 => v[0] = f64::NAN,
                    _ => {}
                }
            }
            let _ = b.set_samples(k, p.level, index[id], p.cells, Samples::F64(v));
        }
    }
    consumers(b, r);
}

fn random_case(seed: u64) {
    let r = &mut Rng::new(seed);
    let origin = [0, 1, 2].map(|_| if r.below(30) == 0 { f64::NAN } else { r.unit() });
    let mut b = HierarchyBuilder::new(origin);
    let levels = 1 + r.below(4) as usize;
    let mut h = [1.0 / (4 + r.below(8)) as f64; 3];
    let mut extent = [
        4 + r.below(6) as i64,
        4 + r.below(6) as i64,
        1 + r.below(6) as i64,
    ];
    let mut boxes_per_level = Vec::new();
    for l in 0..levels {
        let ratio = match r.below(12) {
            0 => [0, 2, 2],
            1 => [-2; 3],
            2 => [1 << 40; 3],
            3 => [2, 4, 2],
            4 => [1; 3],
            _ => [pick(r, &[2, 2, 4, 3]); 3],
        };
        if l > 0 {
            for a in 0..3 {
                h[a] /= ratio[a].max(1) as f64;
                extent[a] *= ratio[a].clamp(1, 4);
            }
        }
        let spacing = if r.below(25) == 0 {
            [h[0], -h[1], h[2]]
        } else {
            h
        };
        b.add_level(spacing, ratio);
        let n = 1 + r.below(4) as usize;
        let mut boxes = Vec::new();
        for _ in 0..n {
            let lo = [0, 1, 2].map(|a| r.below(extent[a] as u64) as i64);
            let mut hi = [0, 1, 2].map(|a| (lo[a] + r.below(6) as i64).min(extent[a] - 1));
            match r.below(25) {
                0 => hi[0] = lo[0] - 1,         // empty
                1 => hi[1] = lo[1] + (1 << 41), // absurdly large
                _ => {}
            }
            let bx = IndexBox::new(lo, hi);
            if b.add_patch(l, bx).is_ok() {
                boxes.push(bx);
            }
        }
        boxes_per_level.push(boxes);
    }
    for (k, centering) in [Centering::Cell, Centering::Vertex].into_iter().enumerate() {
        let f = b.add_field(["c", "v"][k], centering);
        for (l, boxes) in boxes_per_level.iter().enumerate() {
            for (m, bx) in boxes.iter().enumerate() {
                let ghost = r.below(6) == 0;
                let data_box = if ghost {
                    IndexBox::new(bx.lo.map(|x| x - 1), bx.hi.map(|x| x + 1))
                } else {
                    *bx
                };
                let want = match centering {
                    Centering::Cell => data_box.num_cells(),
                    Centering::Vertex => data_box.num_vertices(),
                };
                if want > 1 << 16 {
                    continue; // a box this large has no array (the VTK path cannot build one)
                }
                let len = match r.below(15) {
                    0 => want.saturating_sub(1),
                    1 => want + 1,
                    _ => want,
                } as usize;
                let mut v: Vec<f64> = (0..len)
                    .map(|i| (i as f64 * 0.37 + l as f64).sin())
                    .collect();
                if r.below(15) == 0 && !v.is_empty() {
                    let i = r.below(v.len() as u64) as usize;
                    v[i] = f64::NAN;
                }
                let s = if r.below(2) == 0 {
                    Samples::F64(v)
                } else {
                    Samples::F32(v.into_iter().map(|x| x as f32).collect())
                };
                let _ = b.set_samples(f, l, m, data_box, s);
            }
        }
    }
    consumers(b, r);
}

/// Builds `b` and, if valid, runs every consumer on its fields with random parameters.
fn consumers(b: HierarchyBuilder, r: &mut Rng) {
    let Ok(hier) = b.build() else { return };
    let Ok(kd) = KdTree::build(&hier) else { return };
    REACHED[0].fetch_add(1, Ordering::Relaxed);
    for field in ["c", "v", "cell", "vertex", "missing"] {
        let max_level = pick(r, &[0, 1, usize::MAX]);
        let p = [0, 1, 2].map(|_| number(r, -0.5, 1.5));
        let n = [0, 1, 2].map(|_| number(r, -1.0, 1.0));
        let _ = slice(&kd, Some(field), p, n, max_level);
        let iso = [number(r, -1.0, 1.0), number(r, -1.0, 1.0)];
        let mode = pick(r, &[IsoMode::Faces, IsoMode::Smooth]);
        let _ = contour(&kd, field, &iso, mode, max_level);
        let axis = r.below(4) as usize;
        let _ =
            samr::heightfield::height_field(&kd, field, axis, number(r, 0.0, 1.0), 1.0, max_level);
        let _ = cell_to_vertex(&kd, field);
        if let Ok(tf) =
            TransferFunction::new(-1.0, 1.0, vec![[0.2, 0.4, 0.9, 0.0], [1.0, 0.5, 0.1, 0.8]])
        {
            let eye = [0, 1, 2].map(|_| number(r, -3.0, 3.0));
            let w = pick(r, &[0, 1, 7]);
            let cam =
                Camera::perspective(eye, [0.5; 3], [0.0, 0.0, 1.0], number(r, 1.0, 179.0), w, 7);
            let params = RenderParams {
                step: pick(r, &[None, Some(0.05), Some(-1.0), Some(f64::NAN)]),
                max_level,
                ..Default::default()
            };
            let _ = render(&kd, field, &cam, &tf, &params);
        }
    }
}

fn sparse_case(seed: u64) {
    let r = &mut Rng::new(seed);
    let cells = [0, 1, 2].map(|_| pick(r, &[0, 1, 2, 7, 33, 40]) as i64);
    let centering = pick(r, &[Centering::Cell, Centering::Vertex]);
    let n: i64 = cells
        .iter()
        .map(|c| {
            if centering == Centering::Vertex {
                c + 1
            } else {
                *c
            }
        })
        .product();
    let len = (n.max(0) as usize + pick(r, &[0, 0, 0, 1])).min(1 << 20);
    let mut v: Vec<f32> = (0..len)
        .map(|i| ((i * 2654435761) % 1000) as f32 / 1000.0)
        .collect();
    if r.below(10) == 0 && !v.is_empty() {
        v[0] = f32::NAN;
    }
    let spacing = [number(r, 0.01, 1.0), 0.1, 0.1];
    let Ok(vol) = UniformVolume::new("f", [0.0; 3], spacing, cells, centering, Samples::F32(v))
    else {
        return;
    };
    let pyramid = PyramidParams {
        factor: [pick(r, &[0, 1, 2, 3, 4]); 3],
        levels: pick(r, &[None, Some(0), Some(1), Some(3), Some(40)]),
        per_axis: r.below(2) == 0,
    };
    let Ok(sv) = SparseVolume::new(vol, &pyramid) else {
        return;
    };
    REACHED[1].fetch_add(1, Ordering::Relaxed);
    for _ in 0..3 {
        let rel = match r.below(4) {
            0 => Relevance::Labels(vec![number(r, 0.0, 1.0)]),
            _ => match TransferFunction::new(
                number(r, -1.0, 0.5),
                number(r, 0.5, 2.0),
                (0..1 + r.below(5))
                    .map(|_| [0.5, 0.5, 0.5, r.unit()])
                    .collect(),
            ) {
                Ok(tf) => Relevance::Opacity {
                    tf,
                    threshold: number(r, 0.0, 1.0),
                },
                Err(_) => continue,
            },
        };
        let method = match r.below(3) {
            0 => Method::Octree(OctreeParams {
                leaf: pick(r, &[0, 2, 3, 8, 1 << 20]),
                fill: number(r, 0.0, 1.0),
            }),
            _ => Method::Amr(samr::regrid::ClusterParams {
                efficiency: number(r, 0.0, 1.0),
                min_extent: pick(r, &[-1, 0, 1, 4, 8]),
            }),
        };
        if let Ok(s) = sv.hierarchy(&rel, &method, &mut |_| true) {
            assert_eq!(
                s.cover.enclosed_relevant, s.cover.relevant_cells,
                "seed {seed}"
            );
        }
    }
}

fn run(name: &str, which: usize, case: fn(u64)) {
    let cases: u64 = std::env::var("SAMR_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400);
    let seeds: Vec<u64> = match std::env::var("SAMR_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        Some(s) => vec![s],
        None => (1..=cases).collect(),
    };
    let mut failed = Vec::new();
    for seed in seeds {
        if catch_unwind(AssertUnwindSafe(|| case(seed))).is_err() {
            failed.push(seed);
        }
    }
    assert!(
        failed.is_empty(),
        "{name}: panics for SAMR_FUZZ_SEED in {failed:?}"
    );
    let reached = REACHED[which].load(Ordering::Relaxed);
    eprintln!("{name}: {reached} of {cases} cases reached the algorithms");
    assert!(
        reached * 10 >= cases.min(100),
        "{name}: only {reached} cases were valid input"
    );
}

#[test]
fn random_hierarchies_through_every_consumer_never_panic() {
    run("hierarchies", 0, hierarchy_case);
}

#[test]
fn random_volumes_through_the_sparse_conversion_never_panic() {
    run("sparse volumes", 1, sparse_case);
}
