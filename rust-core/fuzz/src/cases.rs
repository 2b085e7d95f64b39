//! The generators of samr's fuzzing (issue 19), shared by the seeded property test
//! (`rust-core/tests/fuzz.rs`, through `#[path]`, drawing from `samr::synthetic::Rng`) and the
//! coverage-guided libFuzzer targets of `rust-core/fuzz` (drawing from the fuzzer's bytes,
//! `samr_fuzz::Bytes`): random, mostly malformed hierarchies — levels, ratios (zero,
//! negative, huge, raw 64-bit), overlapping, unaligned, empty and far-away boxes, arrays of
//! wrong length with NaN and ghost layers — and random algorithm parameters, through every
//! consumer; and random uniform volumes and transfer functions through the sparse
//! conversion. Every case must return (its inputs accepted or refused with an `Err`); a panic
//! is a failure. Sizes are bounded so that one case takes milliseconds.

use samr::decompose::KdTree;
use samr::interp::cell_to_vertex;
use samr::iso::{contour, IsoMode};
use samr::model::{Centering, HierarchyBuilder, IndexBox, Samples};
use samr::render::{render, Camera, RenderParams, TransferFunction};
use samr::slice::slice;
use samr::sparse::{Method, OctreeParams, PyramidParams, Relevance, SparseVolume, UniformVolume};

/// Where a case draws its choices from.
pub trait Source {
    /// In `0..n` (0 for `n` ≤ 1).
    fn below(&mut self, n: u64) -> u64;
    /// In [0, 1).
    fn unit(&mut self) -> f64;
    /// Any 64-bit integer.
    fn raw(&mut self) -> i64 {
        self.below(u64::MAX) as i64
    }
}

impl Source for samr::synthetic::Rng {
    fn below(&mut self, n: u64) -> u64 {
        samr::synthetic::Rng::below(self, n)
    }
    fn unit(&mut self) -> f64 {
        samr::synthetic::Rng::unit(self)
    }
}

fn pick<T: Copy>(r: &mut impl Source, v: &[T]) -> T {
    v[r.below(v.len() as u64) as usize]
}

/// A float that is usually sensible and sometimes hostile.
fn number(r: &mut impl Source, lo: f64, hi: f64) -> f64 {
    match r.below(24) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => -1e300,
        3 => 0.0,
        4 => f64::from_bits(r.raw() as u64),
        _ => lo + (hi - lo) * r.unit(),
    }
}

/// A generated (valid, unrestricted) hierarchy rebuilt with at most one mutation, or random
/// input from scratch, through every consumer. True if it reached the consumers (a valid
/// hierarchy).
pub fn hierarchy_case(r: &mut impl Source) -> bool {
    if r.below(2) == 0 {
        mutated_case(r)
    } else {
        random_case(r)
    }
}

/// A generated hierarchy with at most one mutation: a patch dropped or moved by a cell, a
/// ratio changed, an array cut short, a NaN sample.
fn mutated_case(r: &mut impl Source) -> bool {
    let seed = r.raw() as u64;
    // Small roots mostly (the consumers' cost grows with the cells: milliseconds a case).
    let root = pick(r, &[[4, 3, 2], [6, 5, 4], [6, 5, 4], [12, 10, 8]]);
    let ratio = if root[0] > 6 { 2 } else { pick(r, &[2, 4]) };
    let refinements = if root[0] * ratio > 8 { 1 } else { 2 };
    let ratios = vec![[ratio; 3]; 1 + r.below(refinements) as usize];
    let mut params = samr::synthetic::test_params(seed, ratios);
    params.root_cells = root;
    let Ok(src) = samr::synthetic::generate(&params) else {
        return false;
    };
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
            let _ = b.set_samples(k, p.level, index[id], p.cells, Samples::from_f64(v));
        }
    }
    consumers(b, r)
}

fn random_case(r: &mut impl Source) -> bool {
    let origin = [0, 1, 2].map(|_| match r.below(30) {
        0 => f64::NAN,
        1 => f64::from_bits(r.raw() as u64),
        _ => r.unit(),
    });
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
        let ratio = match r.below(13) {
            0 => [0, 2, 2],
            1 => [-2; 3],
            2 => [1 << 40; 3],
            3 => [2, 4, 2],
            4 => [1; 3],
            5 => [0, 1, 2].map(|_| r.raw()),
            _ => [pick(r, &[2, 2, 4, 3]); 3],
        };
        if l > 0 {
            for a in 0..3 {
                h[a] /= ratio[a].max(1) as f64;
                extent[a] *= ratio[a].clamp(1, 4);
            }
        }
        let spacing = match r.below(25) {
            0 => [h[0], -h[1], h[2]],
            1 => [h[0], h[1], number(r, 0.0, 1.0)],
            _ => h,
        };
        b.add_level(spacing, ratio);
        let n = 1 + r.below(4) as usize;
        let mut boxes = Vec::new();
        for _ in 0..n {
            let mut lo = [0, 1, 2].map(|a| r.below(extent[a] as u64) as i64);
            let mut hi = [0, 1, 2].map(|a| (lo[a] + r.below(6) as i64).min(extent[a] - 1));
            match r.below(30) {
                0 => hi[0] = lo[0] - 1,         // empty
                1 => hi[1] = lo[1] + (1 << 41), // absurdly large
                2 => {
                    // anywhere, far away included
                    let a = r.below(3) as usize;
                    lo[a] = r.raw();
                    hi[a] = lo[a].saturating_add(r.below(4) as i64);
                }
                3 => hi[2] = i64::MAX,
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
                    IndexBox::new(
                        bx.lo.map(|x| x.saturating_sub(1)),
                        bx.hi.map(|x| x.saturating_add(1)),
                    )
                } else {
                    *bx
                };
                let want = data_box
                    .checked_count(centering == Centering::Vertex)
                    .unwrap_or(u64::MAX);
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
                    v[i] = number(r, -1.0, 1.0);
                }
                let s = if r.below(2) == 0 {
                    Samples::from_f64(v)
                } else {
                    Samples::from_f32(v.into_iter().map(|x| x as f32).collect())
                };
                let _ = b.set_samples(f, l, m, data_box, s);
            }
        }
    }
    consumers(b, r)
}

/// Builds `b` and, if valid, runs every consumer on its fields with random parameters.
fn consumers(b: HierarchyBuilder, r: &mut impl Source) -> bool {
    let Ok(hier) = b.build() else { return false };
    let Ok(kd) = KdTree::build(&hier) else {
        return false;
    };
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
    true
}

/// A random uniform volume (up to 40³ cells) through the sparse conversion with random
/// pyramid, relevance and cover parameters; a cover must enclose every relevant cell. True
/// if a sparse volume was built.
pub fn sparse_case(r: &mut impl Source) -> bool {
    let cells = [0, 1, 2].map(|_| pick(r, &[0, 1, 2, 7, 33, 40, -1]) as i64);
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
        let i = r.below(v.len() as u64) as usize;
        v[i] = number(r, 0.0, 1.0) as f32;
    }
    let spacing = [number(r, 0.01, 1.0), 0.1, 0.1];
    let origin = [number(r, -1.0, 1.0), 0.0, 0.0];
    let Ok(vol) = UniformVolume::new("f", origin, spacing, cells, centering, Samples::from_f32(v))
    else {
        return false;
    };
    let pyramid = PyramidParams {
        factor: [pick(r, &[0, 1, 2, 3, 4, -2]); 3],
        levels: pick(r, &[None, Some(0), Some(1), Some(3), Some(40)]),
        per_axis: r.below(2) == 0,
    };
    let Ok(sv) = SparseVolume::new(vol, &pyramid) else {
        return false;
    };
    for _ in 0..3 {
        let rel = match r.below(4) {
            0 => Relevance::Labels(vec![number(r, 0.0, 1.0)]),
            _ => match TransferFunction::new(
                number(r, -1.0, 0.5),
                number(r, 0.5, 2.0),
                (0..1 + r.below(5))
                    .map(|_| [0.5, 0.5, 0.5, number(r, 0.0, 1.0)])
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
                leaf: pick(r, &[0, 1, 2, 3, 8, 1 << 20]),
                fill: number(r, 0.0, 1.0),
            }),
            _ => Method::Amr(samr::regrid::ClusterParams {
                efficiency: number(r, 0.0, 1.0),
                min_extent: pick(r, &[-1, 0, 1, 4, 8, i64::MAX]),
            }),
        };
        if let Ok(s) = sv.hierarchy(&rel, &method, &mut |_| true) {
            assert_eq!(s.cover.enclosed_relevant, s.cover.relevant_cells);
        }
    }
    true
}
