//! Interpolation on generated unrestricted hierarchies (thesis 5.3): C0 continuity of the
//! vertex interpolant across level jumps, exact reproduction of linear data, nearest-neighbour
//! cell sampling against brute force, thread-count independence, and errors.

use std::sync::Arc;
use std::time::Instant;

use samr::decompose::{classify_vertex, KdTree, NodeKind, VertexKind};
use samr::interp::{cell_to_vertex, Sampler};
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};
use samr::synthetic::Rng;

/// The generator setup of the decompose tests: ratios 2, 4 and mixed, 2–4 refinements.
fn hierarchies() -> Vec<Arc<Hierarchy>> {
    samr::synthetic::test_set().expect("generated hierarchies are valid")
}

fn phys(h: &Hierarchy, f: [f64; 3]) -> [f64; 3] {
    let hf = h.level(h.finest_level()).spacing;
    let o = h.origin();
    [0, 1, 2].map(|a| o[a] + f[a] * hf[a])
}

/// The blocks acting as leaves at search depth `max_level`, in finest-lattice units.
fn leaf_blocks(kd: &KdTree, max_level: usize) -> Vec<(usize, [i64; 3], [i64; 3])> {
    kd.blocks(max_level)
        .into_iter()
        .filter(|(_, k, b)| *k == NodeKind::Leaf || b.level == max_level)
        .map(|(_, _, b)| {
            let s = kd.scale(b.level);
            (
                b.level,
                [0, 1, 2].map(|a| b.cells.lo[a] * s[a]),
                [0, 1, 2].map(|a| (b.cells.hi[a] + 1) * s[a]),
            )
        })
        .collect()
}

/// Random points (finest-lattice units) on the common faces of face-adjacent leaf blocks of
/// different levels, with the face normal axis and the level difference.
fn face_points(kd: &KdTree, max_level: usize, rng: &mut Rng) -> Vec<([f64; 3], usize, usize)> {
    let blocks = leaf_blocks(kd, max_level);
    let mut out = Vec::new();
    for (i, a) in blocks.iter().enumerate() {
        for b in &blocks[i + 1..] {
            if a.0 == b.0 {
                continue;
            }
            for ax in 0..3 {
                let plane = if a.2[ax] == b.1[ax] {
                    a.2[ax]
                } else if b.2[ax] == a.1[ax] {
                    b.2[ax]
                } else {
                    continue;
                };
                let (u, w) = ((ax + 1) % 3, (ax + 2) % 3);
                let lo = [u, w].map(|d| a.1[d].max(b.1[d]));
                let hi = [u, w].map(|d| a.2[d].min(b.2[d]));
                if lo[0] >= hi[0] || lo[1] >= hi[1] {
                    continue;
                }
                for _ in 0..6 {
                    let mut p = [0.0; 3];
                    p[ax] = plane as f64;
                    // Strictly inside the common face (away from its edges).
                    p[u] = lo[0] as f64 + (0.02 + 0.96 * rng.unit()) * (hi[0] - lo[0]) as f64;
                    p[w] = lo[1] as f64 + (0.02 + 0.96 * rng.unit()) * (hi[1] - lo[1]) as f64;
                    out.push((p, ax, a.0.abs_diff(b.0)));
                }
            }
        }
    }
    out
}

/// Plain trilinear interpolation of a vertex field's raw patch samples in the leaf cell
/// holding `p` — no dependent-node rule.
fn naive_trilinear(kd: &KdTree, field: &str, max_level: usize, p: [f64; 3]) -> Option<f64> {
    let h = kd.hierarchy();
    let f = h.field(field).unwrap();
    let b = kd.locate(p, max_level)?;
    let s = kd.scale(b.level);
    let c = kd.finest_cell(p);
    let ci = [0, 1, 2].map(|a| c[a].div_euclid(s[a]));
    let sp = h.level(b.level).spacing;
    let t = [0, 1, 2].map(|a| ((p[a] - h.origin()[a]) / sp[a] - ci[a] as f64).clamp(0.0, 1.0));
    let cells = h.patch(b.patch).cells;
    let vb = IndexBox::new(cells.lo, cells.hi.map(|x| x + 1));
    let mut acc = 0.0;
    for corner in 0..8 {
        let mut w = 1.0;
        let mut v = ci;
        for a in 0..3 {
            let up = (corner >> a) & 1 == 1;
            w *= if up { t[a] } else { 1.0 - t[a] };
            v[a] += up as i64;
        }
        acc += w * f.data[b.patch].get(vb.linear_index(v));
    }
    Some(acc)
}

/// Largest relative jump across the level-boundary faces of `kd` at depth `max_level`, for
/// the C0 sampler and for naive trilinear, and the largest level difference tested.
fn jumps(kd: &KdTree, field: &str, max_level: usize, rng: &mut Rng) -> (f64, f64, usize, usize) {
    let h = kd.hierarchy();
    let s = Sampler::new(kd, field, max_level).unwrap();
    let eps = 1e-9;
    let (mut c0, mut naive, mut dl, mut n) = (0.0f64, 0.0f64, 0, 0);
    for (pf, ax, d) in face_points(kd, max_level, rng) {
        let p = phys(h, pf);
        let mut lo = p;
        let mut hi = p;
        lo[ax] -= eps;
        hi[ax] += eps;
        let (a, b) = (s.sample(lo).unwrap(), s.sample(hi).unwrap());
        c0 = c0.max((a - b).abs() / a.abs().max(1.0));
        let (na, nb) = (
            naive_trilinear(kd, field, max_level, lo).unwrap(),
            naive_trilinear(kd, field, max_level, hi).unwrap(),
        );
        naive = naive.max((na - nb).abs() / na.abs().max(1.0));
        dl = dl.max(d);
        n += 1;
    }
    (c0, naive, dl, n)
}

// The normal offset ±1e-9 alone changes a trilinear interpolant with gradient ≲ 3 by ≲ 6e-9.
const C0_TOL: f64 = 1e-8;

#[test]
fn vertex_interpolant_is_c0_across_level_jumps() {
    let mut rng = Rng::new(7);
    let (mut worst, mut worst_naive, mut max_dl, mut points) = (0.0f64, f64::INFINITY, 0, 0);
    for h in hierarchies() {
        let kd = KdTree::build(&h).unwrap();
        for m in 1..=h.finest_level() {
            // The generator's `vertex` field samples a nonlinear function at every level, so
            // its dangling samples are not the coarse face interpolant.
            let (c0, naive, dl, n) = jumps(&kd, "vertex", m, &mut rng);
            assert!(n > 0, "no level-boundary faces at depth {m}");
            worst = worst.max(c0);
            worst_naive = worst_naive.min(naive);
            max_dl = max_dl.max(dl);
            points += n;
        }
    }
    assert!(
        worst <= C0_TOL,
        "C0 interpolant jumps by {worst:e} across a level boundary"
    );
    // The test can fail: without the dependent-node rule every configuration cracks.
    assert!(
        worst_naive > 1e-5,
        "naive trilinear jump only {worst_naive:e}: the test data has no dangling cracks"
    );
    assert!(max_dl >= 2, "no face between levels ≥ 2 apart was tested");
    assert!(points > 1000, "only {points} face points");
}

#[test]
fn resampled_cell_data_is_c0_even_for_naive_trilinear() {
    // cell_to_vertex stores dependent values at dangling vertices and one value per vertex,
    // so plain per-patch trilinear interpolation of its output is continuous already.
    let mut rng = Rng::new(8);
    for h in hierarchies() {
        let kd = KdTree::build(&h).unwrap();
        let hv = cell_to_vertex(&kd, "cell").unwrap();
        let kv = KdTree::build(&hv).unwrap();
        let f = hv.finest_level();
        let (c0, naive, dl, n) = jumps(&kv, "cell", f, &mut rng);
        assert!(n > 0);
        assert!(dl >= 1);
        assert!(c0 <= C0_TOL, "C0 sampler jump {c0:e} on resampled data");
        assert!(naive <= C0_TOL, "naive jump {naive:e} on resampled data");
    }
}

/// The boxes of `h` with a vertex field whose samples differ per level and per patch at the
/// same vertex: 10·level + 0.001·patch id + 10⁻³·sin(0.37i + 0.61j + 0.23k), (i, j, k) the vertex's
/// level index
/// (nonlinear, so a dangling sample is not the coarse interpolant).
fn tagged_vertex_hierarchy(h: &Hierarchy) -> Arc<Hierarchy> {
    let mut b = HierarchyBuilder::new(h.origin());
    let vf = b.add_field("tagged", Centering::Vertex);
    for (l, lv) in h.levels().iter().enumerate() {
        b.add_level(lv.spacing, lv.ratio);
        for &pid in &lv.patches {
            let bx = h.patch(pid).cells;
            let m = b.add_patch(l, bx).unwrap();
            let vv = IndexBox::new(bx.lo, bx.hi.map(|x| x + 1))
                .cells()
                .map(|c| tag(c, l, pid))
                .collect();
            b.set_samples(vf, l, m, bx, Samples::from_f64(vv)).unwrap();
        }
    }
    b.build().unwrap()
}

fn tag(v: [i64; 3], level: usize, patch: usize) -> f64 {
    10.0 * level as f64
        + 1e-3 * patch as f64
        + 1e-3 * (0.37 * v[0] as f64 + 0.61 * v[1] as f64 + 0.23 * v[2] as f64).sin()
}

#[test]
fn non_dangling_vertices_take_the_finest_levels_lowest_patch() {
    // At a non-dangling vertex the interpolant equals the sample of the finest level among
    // the leaf cells around it, from that level's lowest-id patch holding the vertex; at a
    // dangling one it is not the vertex's own sample (the value is made dependent).
    let (mut checked, mut dangling) = (0usize, 0usize);
    for g in hierarchies() {
        let h = tagged_vertex_hierarchy(&g);
        let kd = KdTree::build(&h).unwrap();
        let f = h.field("tagged").unwrap();
        for m in [h.finest_level(), 1] {
            let s = Sampler::new(&kd, "tagged", m).unwrap();
            for (_, kind, b) in kd.blocks(m) {
                if !(kind == NodeKind::Leaf || b.level == m) {
                    continue;
                }
                let vb = IndexBox::new(b.cells.lo, b.cells.hi.map(|x| x + 1));
                for v in vb.cells() {
                    // Block-boundary vertices only: the interior ones are trivially the patch's.
                    if (0..3).all(|a| v[a] > vb.lo[a] && v[a] < vb.hi[a]) {
                        continue;
                    }
                    let c = classify_vertex(&kd, b.level, v, m).unwrap();
                    let sp = h.level(b.level).spacing;
                    let x = [0, 1, 2].map(|a| h.origin()[a] + v[a] as f64 * sp[a]);
                    let got = s.sample(x);
                    if c.kind == VertexKind::Dangling {
                        let pc = h.patch(b.patch).cells;
                        let pv = IndexBox::new(pc.lo, pc.hi.map(|x| x + 1));
                        let own = f.data[b.patch].get(pv.linear_index(v));
                        if let Some(got) = got {
                            assert!((got - own).abs() > 1e-9, "dangling vertex kept its sample: {v:?} level {} {c:?} got {got} own {own} m {m} block {b:?}", b.level);
                            dangling += 1;
                        }
                        continue;
                    }
                    let Some(got) = got else {
                        continue; // the upper domain boundary
                    };
                    let l = c.finest_level;
                    let r = h.ratio_between(b.level, l);
                    let vl = [0, 1, 2].map(|a| v[a] * r[a]);
                    let pid = h
                        .level(l)
                        .patches
                        .iter()
                        .copied()
                        .find(|&q| {
                            let cb = h.patch(q).cells;
                            (0..3).all(|a| cb.lo[a] <= vl[a] && vl[a] <= cb.hi[a] + 1)
                        })
                        .unwrap();
                    let want = tag(vl, l, pid);
                    assert!(
                        (got - want).abs() <= 1e-9,
                        "vertex {v:?} of level {} ({:?}, finest {l}): {got} vs {want}",
                        b.level,
                        c.kind
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(
        checked > 10_000 && dangling > 1000,
        "{checked} / {dangling} vertices"
    );
}

fn linear(p: [f64; 3]) -> f64 {
    0.3 + 1.7 * p[0] - 0.9 * p[1] + 2.3 * p[2]
}

/// The boxes of `h` with a cell field `cell` and a vertex field `vertex` sampling [`linear`]
/// exactly at cell centres and vertices.
fn linear_hierarchy(h: &Hierarchy) -> Arc<Hierarchy> {
    let mut b = HierarchyBuilder::new(h.origin());
    let cf = b.add_field("cell", Centering::Cell);
    let vf = b.add_field("vertex", Centering::Vertex);
    let o = h.origin();
    for (l, lv) in h.levels().iter().enumerate() {
        b.add_level(lv.spacing, lv.ratio);
        let sp = lv.spacing;
        for &pid in &lv.patches {
            let bx = h.patch(pid).cells;
            let m = b.add_patch(l, bx).unwrap();
            let cv = bx
                .cells()
                .map(|c| linear([0, 1, 2].map(|a| o[a] + (c[a] as f64 + 0.5) * sp[a])))
                .collect();
            let vv = IndexBox::new(bx.lo, bx.hi.map(|x| x + 1))
                .cells()
                .map(|c| linear([0, 1, 2].map(|a| o[a] + c[a] as f64 * sp[a])))
                .collect();
            b.set_samples(cf, l, m, bx, Samples::from_f64(cv)).unwrap();
            b.set_samples(vf, l, m, bx, Samples::from_f64(vv)).unwrap();
        }
    }
    b.build().unwrap()
}

#[test]
fn linear_data_is_reproduced_exactly() {
    let mut rng = Rng::new(3);
    let mut max_jump = 0;
    let (mut checked_dangling, mut checked) = (0usize, 0usize);
    for g in hierarchies() {
        let h = linear_hierarchy(&g);
        let kd = KdTree::build(&h).unwrap();
        let fl = h.finest_level();
        let (lo, hi) = h.domain_bounds();
        let h0 = h.level(0).spacing;

        // Vertex data: trilinear with dependent nodes is exact for linear data everywhere.
        for m in 0..=fl {
            let s = Sampler::new(&kd, "vertex", m).unwrap();
            for _ in 0..2000 {
                let p = [0, 1, 2].map(|a| lo[a] + (hi[a] - lo[a]) * rng.unit());
                let v = s.sample(p).unwrap();
                assert!(
                    (v - linear(p)).abs() <= 1e-12,
                    "vertex sampler at depth {m}: {v} vs {} at {p:?}",
                    linear(p)
                );
            }
        }

        // Cell → vertex: exact at every vertex off the root boundary. Dependent values within
        // h_0 of it may inherit the (first-order) extrapolated boundary values.
        let hv = cell_to_vertex(&kd, "cell").unwrap();
        let f = hv.field("cell").unwrap();
        assert_eq!(f.centering, Centering::Vertex);
        for (pid, p) in hv.patches().iter().enumerate() {
            let sp = hv.level(p.level).spacing;
            let vb = IndexBox::new(p.cells.lo, p.cells.hi.map(|x| x + 1));
            for v in vb.cells() {
                let x = [0, 1, 2].map(|a| h.origin()[a] + v[a] as f64 * sp[a]);
                let c_all = classify_vertex(&kd, p.level, v, fl).unwrap();
                let c_own = classify_vertex(&kd, p.level, v, p.level).unwrap();
                max_jump = max_jump.max(c_all.finest_level - c_all.coarsest_level);
                if c_all.on_domain_boundary || c_own.on_domain_boundary {
                    continue;
                }
                let dangling =
                    c_all.kind == VertexKind::Dangling || c_own.kind == VertexKind::Dangling;
                let far = (0..3).all(|a| {
                    x[a] >= lo[a] + h0[a] * (1.0 - 1e-9) && x[a] <= hi[a] - h0[a] * (1.0 - 1e-9)
                });
                if dangling && !far {
                    continue;
                }
                let got = f.data[pid].get(vb.linear_index(v));
                assert!(
                    (got - linear(x)).abs() <= 1e-12,
                    "resampled level-{} vertex {v:?} ({:?}): {got} vs {}",
                    p.level,
                    c_all.kind,
                    linear(x)
                );
                checked += 1;
                checked_dangling += dangling as usize;
            }
        }

        // ... and so is its C0 interpolant at points ≥ h_0 from the root boundary.
        let kv = KdTree::build(&hv).unwrap();
        for m in [fl, fl / 2] {
            let s = Sampler::new(&kv, "cell", m).unwrap();
            for _ in 0..2000 {
                let p =
                    [0, 1, 2].map(|a| lo[a] + h0[a] + (hi[a] - lo[a] - 2.0 * h0[a]) * rng.unit());
                let v = s.sample(p).unwrap();
                assert!(
                    (v - linear(p)).abs() <= 1e-12,
                    "resampled sampler at depth {m}: {v} vs {} at {p:?}",
                    linear(p)
                );
            }
        }
    }
    assert!(max_jump >= 2, "no level jump ≥ 2 in the test hierarchies");
    assert!(
        checked_dangling > 100,
        "only {checked_dangling} dangling vertices checked"
    );
    assert!(checked > 10_000);
}

/// Cell value of the finest patch of level ≤ `max_level` containing `p` (brute force).
fn brute_cell(
    h: &Hierarchy,
    kd: &KdTree,
    field: &str,
    p: [f64; 3],
    max_level: usize,
) -> Option<f64> {
    let f = h.field(field).unwrap();
    let c = kd.finest_cell(p);
    (0..=max_level.min(h.finest_level())).rev().find_map(|l| {
        let s = kd.scale(l);
        let cl = [0, 1, 2].map(|a| c[a].div_euclid(s[a]));
        h.level(l)
            .patches
            .iter()
            .find(|&&q| h.patch(q).cells.contains_cell(cl))
            .map(|&q| f.data[q].get(h.patch(q).cells.linear_index(cl)))
    })
}

fn random_points(h: &Hierarchy, n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = Rng::new(seed);
    let (lo, hi) = h.domain_bounds();
    // Some points slightly outside the domain.
    (0..n)
        .map(|_| [0, 1, 2].map(|a| lo[a] - 0.02 + (hi[a] - lo[a] + 0.04) * rng.unit()))
        .collect()
}

#[test]
fn nearest_cell_sampling_equals_brute_force() {
    for (i, h) in hierarchies().into_iter().enumerate() {
        let kd = KdTree::build(&h).unwrap();
        let pts = random_points(&h, 10_000, 40 + i as u64);
        for m in [h.finest_level(), 1] {
            let s = Sampler::new(&kd, "cell", m).unwrap();
            assert_eq!(s.centering(), Centering::Cell);
            let mut inside = 0;
            for p in &pts {
                let got = s.sample(*p);
                assert_eq!(
                    got,
                    brute_cell(&h, &kd, "cell", *p, m),
                    "point {p:?} depth {m}"
                );
                inside += got.is_some() as usize;
            }
            assert!(inside > 8000 && inside < 10_000);
        }
    }
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn sample_many_equals_sample_for_any_thread_count() {
    for (i, h) in hierarchies().into_iter().enumerate() {
        let kd = KdTree::build(&h).unwrap();
        let mut pts = random_points(&h, 5000, 60 + i as u64);
        // Coherent points too (many per cell), where the per-chunk caches answer.
        let (lo, hi) = h.domain_bounds();
        pts.extend((0..5000).map(|k| {
            let u = k as f64 / 5000.0;
            [0, 1, 2].map(|a| lo[a] + (hi[a] - lo[a]) * (0.1 + 0.8 * u * (a + 1) as f64 / 3.0))
        }));
        for field in ["cell", "vertex"] {
            for m in [0, h.finest_level()] {
                let s = Sampler::new(&kd, field, m).unwrap();
                let one: Vec<f64> = pts
                    .iter()
                    .map(|p| s.sample(*p).unwrap_or(f64::NAN))
                    .collect();
                let t1 = in_pool(1, || s.sample_many(&pts));
                let t4 = in_pool(4, || s.sample_many(&pts));
                assert!(same_bits(&one, &t1), "{field}: sample_many ≠ sample");
                assert!(same_bits(&t1, &t4), "{field}: 1 vs 4 threads differ");
                assert!(one.iter().any(|v| v.is_nan()) && one.iter().any(|v| !v.is_nan()));
            }
        }
        let r1 = in_pool(1, || cell_to_vertex(&kd, "cell").unwrap());
        let r4 = in_pool(4, || cell_to_vertex(&kd, "cell").unwrap());
        assert_eq!(r1.num_patches(), h.num_patches());
        for pid in 0..h.num_patches() {
            let (a, b) = (&r1.fields()[0].data[pid], &r4.fields()[0].data[pid]);
            let (Samples::F64(a), Samples::F64(b)) = (a, b) else {
                panic!("resampled field is not f64");
            };
            assert_eq!(a.len() as u64, h.patch(pid).cells.num_vertices());
            assert!(
                same_bits(a, b),
                "cell_to_vertex differs between 1 and 4 threads"
            );
        }
    }
}

#[test]
fn errors_name_the_field_and_depth_is_clamped() {
    let h = hierarchies().swap_remove(1);
    let kd = KdTree::build(&h).unwrap();
    let e = Sampler::new(&kd, "no_such_field", 0).err().unwrap();
    assert!(e.to_string().contains("no_such_field"), "{e}");
    let e = cell_to_vertex(&kd, "no_such_field").err().unwrap();
    assert!(e.to_string().contains("no_such_field"), "{e}");
    let e = cell_to_vertex(&kd, "vertex").err().unwrap();
    assert!(e.to_string().contains("vertex"), "{e}");
    let s = Sampler::new(&kd, "vertex", 99).unwrap();
    assert_eq!(s.max_level(), h.finest_level());
    assert_eq!(s.sample([f64::NAN, 0.5, 0.5]), None);
    assert_eq!(s.sample([2.0, 0.5, 0.5]), None);
}

/// Throughput of `sample_many` (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn bench_sample_many() {
    let h = hierarchies().swap_remove(4);
    let kd = KdTree::build(&h).unwrap();
    let mut rng = Rng::new(5);
    let pts: Vec<[f64; 3]> = (0..2_000_000)
        .map(|_| [rng.unit(), rng.unit(), rng.unit()])
        .collect();
    // A slice through the middle, x fastest: coherent queries as in slicing or ray casting.
    let n = 1400;
    let slice: Vec<[f64; 3]> = (0..n * n)
        .map(|i| [(i % n) as f64 / n as f64, (i / n) as f64 / n as f64, 0.4])
        .collect();
    for (name, pts) in [("random", &pts), ("slice", &slice)] {
        for field in ["cell", "vertex"] {
            let s = Sampler::new(&kd, field, h.finest_level()).unwrap();
            let _ = s.sample_many(&pts[..10_000]);
            let t = Instant::now();
            let v = s.sample_many(pts);
            let dt = t.elapsed().as_secs_f64();
            println!(
                "{field} {name}: {:.2e} points/s ({} threads, {} patches), checksum {:.6}",
                pts.len() as f64 / dt,
                rayon::current_num_threads(),
                h.num_patches(),
                v.iter().sum::<f64>()
            );
        }
    }
    let t = Instant::now();
    let hv = cell_to_vertex(&kd, "cell").unwrap();
    let n: u64 = hv.patches().iter().map(|p| p.cells.num_vertices()).sum();
    let dt = t.elapsed().as_secs_f64();
    println!(
        "cell_to_vertex: {n} vertices in {dt:.3} s ({:.2e} vertices/s)",
        n as f64 / dt
    );
}
