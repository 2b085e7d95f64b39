//! Isosurfaces on generated unrestricted hierarchies (thesis 5.4.3): watertight, T-vertex
//! free and consistently oriented meshes for cell data (faces), vertex data and resampled
//! cell data (smooth); geometry against analytic spheres; enclosed volumes; sign inversion;
//! thread-count independence; progress, abort and errors.

use std::collections::HashMap;
use std::sync::Arc;

use samr::decompose::{KdTree, NodeKind};
use samr::iso::{contour, contour_with_progress, ContourCache, IsoMesh, IsoMode, IsoRequest};
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};
use samr::Error;

mod common;
use common::{cross, dot, sub};

/// The generator setup of the decompose tests: ratios 2, 4 and mixed, level jumps ≥ 2.
fn hierarchies() -> Vec<Arc<Hierarchy>> {
    samr::synthetic::test_set().expect("generated hierarchies are valid")
}

const CENTRE: [f64; 3] = [0.4713, 0.5221, 0.4897];
const RADIUS: f64 = 0.3131;

fn dist(p: [f64; 3]) -> f64 {
    ((p[0] - CENTRE[0]).powi(2) + (p[1] - CENTRE[1]).powi(2) + (p[2] - CENTRE[2]).powi(2)).sqrt()
}

/// The same levels and patches with fields of `f` and `−f`: vertex fields `v`, `nv`, cell
/// fields `c`, `nc` (f64, sampled at vertices and cell centres).
fn with_field(h: &Hierarchy, f: &dyn Fn([f64; 3]) -> f64) -> Arc<Hierarchy> {
    let mut b = HierarchyBuilder::new(h.origin());
    let fv = b.add_field("v", Centering::Vertex);
    let fnv = b.add_field("nv", Centering::Vertex);
    let fc = b.add_field("c", Centering::Cell);
    let fnc = b.add_field("nc", Centering::Cell);
    let o = h.origin();
    for (l, lv) in h.levels().iter().enumerate() {
        b.add_level(lv.spacing, lv.ratio);
        let sp = lv.spacing;
        for &p in &lv.patches {
            let bx = h.patch(p).cells;
            let m = b.add_patch(l, bx).unwrap();
            let vb = IndexBox::new(bx.lo, bx.hi.map(|x| x + 1));
            let vv: Vec<f64> = vb
                .cells()
                .map(|c| f([0, 1, 2].map(|a| o[a] + c[a] as f64 * sp[a])))
                .collect();
            let cv: Vec<f64> = bx
                .cells()
                .map(|c| f([0, 1, 2].map(|a| o[a] + (c[a] as f64 + 0.5) * sp[a])))
                .collect();
            let neg = |v: &Vec<f64>| Samples::from_f64(v.iter().map(|x| -x).collect());
            b.set_samples(fnv, l, m, bx, neg(&vv)).unwrap();
            b.set_samples(fnc, l, m, bx, neg(&cv)).unwrap();
            b.set_samples(fv, l, m, bx, Samples::from_f64(vv)).unwrap();
            b.set_samples(fc, l, m, bx, Samples::from_f64(cv)).unwrap();
        }
    }
    b.build().unwrap()
}

#[derive(Debug, Default)]
struct Stats {
    triangles: usize,
    /// Edges used by one triangle (all on the domain boundary).
    open: usize,
    /// Edges used twice in each direction (faces: discrete saddles).
    saddles: usize,
}

/// Merges exactly coincident points (same position and isovalue) and checks: no degenerate
/// triangle, every edge used once in each direction, except edges used once that lie on the
/// domain boundary, and — where `saddles_ok` — edges used twice in each direction.
fn check_mesh(m: &IsoMesh, lo: [f64; 3], hi: [f64; 3], saddles_ok: bool, what: &str) -> Stats {
    assert_eq!(m.points.len(), m.normals.len(), "{what}");
    assert_eq!(m.points.len(), m.values.len(), "{what}");
    assert_eq!(m.triangles.len(), m.level.len(), "{what}");
    let mut ids: HashMap<[u64; 4], u32> = HashMap::new();
    let merged: Vec<u32> = m
        .points
        .iter()
        .zip(&m.values)
        .map(|(p, v)| {
            let k = [p[0].to_bits(), p[1].to_bits(), p[2].to_bits(), v.to_bits()];
            let n = ids.len() as u32;
            *ids.entry(k).or_insert(n)
        })
        .collect();
    let mut pos = vec![[0.0; 3]; ids.len()];
    for (i, &g) in merged.iter().enumerate() {
        pos[g as usize] = m.points[i];
    }
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for t in &m.triangles {
        let g = t.map(|i| merged[i as usize]);
        assert!(
            g[0] != g[1] && g[1] != g[2] && g[0] != g[2],
            "{what}: triangle with coincident points"
        );
        let [a, b, c] = g.map(|i| pos[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        assert!(
            dot(n, n) > 0.0,
            "{what}: zero-area triangle {a:?} {b:?} {c:?}"
        );
        for k in 0..3 {
            *directed.entry((g[k], g[(k + 1) % 3])).or_default() += 1;
        }
    }
    let on_bound = |p: [f64; 3], q: [f64; 3]| {
        (0..3).any(|a| (p[a] == lo[a] && q[a] == lo[a]) || (p[a] == hi[a] && q[a] == hi[a]))
    };
    let mut st = Stats {
        triangles: m.triangles.len(),
        ..Default::default()
    };
    for (&(a, b), &n) in &directed {
        let back = directed.get(&(b, a)).copied().unwrap_or(0);
        if a > b && back > 0 {
            continue; // counted from the other direction
        }
        match (n, back) {
            (1, 1) => {}
            (1, 0) if on_bound(pos[a as usize], pos[b as usize]) => st.open += 1,
            (2, 2) if saddles_ok => st.saddles += 1,
            _ => panic!(
                "{what}: edge {:?}–{:?} used {n}× forwards, {back}× backwards",
                pos[a as usize], pos[b as usize]
            ),
        }
    }
    st
}

fn isovalues(h: &Hierarchy, field: &str, n: usize) -> Vec<f64> {
    let (a, b) = h.field(field).unwrap().range();
    // Irregular fractions so that no sample equals an isovalue.
    (0..n)
        .map(|i| a + (b - a) * (0.1234567 + 0.7654321 * i as f64 / n as f64))
        .collect()
}

#[test]
fn cell_faces_are_watertight_and_t_vertex_free() {
    let mut saddles = 0;
    for (i, h) in hierarchies().iter().enumerate() {
        let kd = KdTree::build(h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let isos = isovalues(h, "cell", 4);
        for max_level in [h.finest_level(), 1] {
            let m = contour(&kd, "cell", &isos, IsoMode::Faces, max_level).unwrap();
            let st = check_mesh(&m, lo, hi, true, &format!("faces h{i} depth {max_level}"));
            assert!(st.triangles > 0);
            assert!(m.level.iter().all(|&l| l as usize <= max_level));
            saddles += st.saddles;
            eprintln!("faces h{i} depth {max_level}: {st:?}");
        }
    }
    eprintln!("discrete saddles: {saddles}");
}

/// The region below the isovalue, summed over leaf cells, is exactly the volume the face
/// surface encloses (divergence theorem), which catches missing, doubled or flipped faces.
#[test]
fn cell_faces_enclose_the_cells_below_the_value() {
    for (i, h0) in hierarchies().iter().enumerate() {
        let h = with_field(h0, &dist);
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let f = h.field("c").unwrap();
        for max_level in 0..=h.finest_level() {
            let m = contour(&kd, "c", &[RADIUS], IsoMode::Faces, max_level).unwrap();
            let st = check_mesh(&m, lo, hi, true, &format!("sphere faces h{i}"));
            assert_eq!(st.open, 0, "the sphere lies inside the domain");
            let mut below = 0.0;
            for (_, kind, b) in kd.blocks(max_level) {
                if kind == NodeKind::Refined && b.level < max_level {
                    continue;
                }
                let sp = h.level(b.level).spacing;
                let cells = h.patch(b.patch).cells;
                for c in b.cells.cells() {
                    if f.data[b.patch].get(cells.linear_index(c)) < RADIUS {
                        below += sp[0] * sp[1] * sp[2];
                    }
                }
            }
            let v = volume(&m);
            assert!(
                (v - below).abs() < 1e-9 * below.max(1.0),
                "h{i} depth {max_level}: enclosed {v}, cells below {below}"
            );
        }
    }
}

/// Signed volume by the divergence theorem (positive when normals point outwards).
fn volume(m: &IsoMesh) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.points[i as usize]);
            dot(a, cross(b, c)) / 6.0
        })
        .sum()
}

#[test]
fn vertex_surfaces_are_watertight_and_t_vertex_free() {
    for (i, h) in hierarchies().iter().enumerate() {
        let kd = KdTree::build(h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let isos = isovalues(h, "vertex", 4);
        let mut levels = vec![0usize; h.num_levels()];
        for max_level in [h.finest_level(), 1] {
            let m = contour(&kd, "vertex", &isos, IsoMode::Faces, max_level).unwrap();
            let st = check_mesh(&m, lo, hi, false, &format!("vertex h{i} depth {max_level}"));
            assert!(st.triangles > 0);
            for &l in &m.level {
                levels[l as usize] += 1;
            }
            // The normals follow the gradient: the surface of f = analytic has normals with a
            // positive component along (0.5, −0.25, 0.125) nearly everywhere.
            eprintln!("vertex h{i} depth {max_level}: {st:?}");
        }
        assert!(
            levels.iter().filter(|&&n| n > 0).count() >= 2,
            "h{i}: surface only on one level: {levels:?}"
        );
    }
}

/// The reductions — split cells, and the merge across groups of cells — keep the
/// surface watertight and its boundary on the domain unchanged, never add triangles and
/// remove some on every generated hierarchy (ratios 2 and 4, level jumps), for vertex data
/// and for resampled cell data.
#[test]
fn reduction_removes_triangles_and_keeps_the_surface_closed() {
    for (i, h) in hierarchies().iter().enumerate() {
        let kd = KdTree::build(h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let isos = isovalues(h, "vertex", 3);
        for (field, mode) in [("vertex", IsoMode::Faces), ("cell", IsoMode::Smooth)] {
            let run = |reduce| {
                let m = contour_with_progress(
                    &kd,
                    field,
                    &isos,
                    mode,
                    h.finest_level(),
                    reduce,
                    &mut |_| true,
                )
                .unwrap();
                check_mesh(&m, lo, hi, false, &format!("h{i} {field} reduce {reduce}"))
            };
            let (reduced, full) = (run(true), run(false));
            assert_eq!(
                reduced.open, full.open,
                "h{i} {field}: the boundary is unchanged"
            );
            assert!(
                reduced.triangles < full.triangles,
                "h{i} {field}: {} reduced vs {} unreduced",
                reduced.triangles,
                full.triangles
            );
            eprintln!(
                "h{i} {field}: {} → {} triangles",
                full.triangles, reduced.triangles
            );
        }
    }
}

#[test]
fn smooth_surfaces_are_watertight_and_t_vertex_free() {
    for (i, h) in hierarchies().iter().enumerate() {
        let kd = KdTree::build(h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let isos = isovalues(h, "cell", 3);
        let m = contour(&kd, "cell", &isos, IsoMode::Smooth, h.finest_level()).unwrap();
        let st = check_mesh(&m, lo, hi, false, &format!("smooth h{i}"));
        assert!(st.triangles > 0);
        eprintln!("smooth h{i}: {st:?}");
    }
}

/// Closed, close to the sphere, enclosing nearly its volume, normals outwards (f = |x − c|
/// grows outwards), for vertex data and for cell data resampled to the vertices.
#[test]
fn sphere_surfaces_approximate_the_sphere() {
    let exact = 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3);
    for (i, h0) in hierarchies().iter().enumerate() {
        let h = with_field(h0, &dist);
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let hc = h.level(0).spacing.iter().cloned().fold(0.0, f64::max);
        for (field, mode) in [("v", IsoMode::Faces), ("c", IsoMode::Smooth)] {
            let m = contour(&kd, field, &[RADIUS], mode, h.finest_level()).unwrap();
            let what = format!("sphere {field} h{i}");
            let st = check_mesh(&m, lo, hi, false, &what);
            assert_eq!(st.open, 0, "{what}: the sphere lies inside the domain");
            let dev = m
                .points
                .iter()
                .map(|p| (dist(*p) - RADIUS).abs())
                .fold(0.0, f64::max);
            // Piecewise linear interpolation of |x − c| deviates by O(h²/r) inside the
            // ball's shell; the coarsest cells bound it.
            assert!(dev < 0.25 * hc, "{what}: a point lies {dev} off the sphere");
            let v = volume(&m);
            let rel = (v - exact).abs() / exact;
            if field == "v" {
                // Linear interpolation on the tetrahedra (apex and face-centre values are
                // means of corners) never undershoots a convex function, so the surface lies
                // inside the ball and encloses less than it.
                let outside = m.points.iter().map(|p| dist(*p)).fold(0.0, f64::max);
                assert!(
                    outside <= RADIUS * (1.0 + 1e-12),
                    "{what}: point at {outside}"
                );
                assert!(v < exact, "{what}: volume {v} ≥ ball {exact}");
            }
            let tol = if field == "v" { 0.05 } else { 0.12 };
            assert!(rel < tol, "{what}: volume {v} vs {exact} ({rel})");
            // Normals point outwards (along the gradient of |x − c|).
            let outward = m
                .points
                .iter()
                .zip(&m.normals)
                .filter(|(p, n)| dot(sub(**p, CENTRE), n.map(|x| x as f64)) > 0.0)
                .count();
            assert_eq!(outward, m.points.len(), "{what}: inward normals");
            eprintln!(
                "{what}: {} triangles, max deviation {dev:.2e} (h0 {hc:.3}), volume error {rel:.2e}",
                st.triangles
            );
        }
    }
}

/// Triangles as position triples, rotated to start at the smallest (orientation kept).
fn oriented_set(m: &IsoMesh, flip: bool) -> Vec<[[u64; 3]; 3]> {
    let mut out: Vec<[[u64; 3]; 3]> = m
        .triangles
        .iter()
        .map(|t| {
            let mut p = t.map(|i| m.points[i as usize].map(f64::to_bits));
            if flip {
                p.swap(1, 2);
            }
            let k = (0..3).min_by_key(|&k| p[k]).unwrap_or(0);
            [p[k], p[(k + 1) % 3], p[(k + 2) % 3]]
        })
        .collect();
    out.sort_unstable();
    out
}

#[test]
fn sign_inversion_flips_only_the_orientation() {
    for (i, h0) in hierarchies().iter().enumerate().take(3) {
        let h = with_field(h0, &|p| dist(p) + 0.2 * p[0] * p[1]);
        let kd = KdTree::build(&h).unwrap();
        for (f, nf, mode) in [
            ("v", "nv", IsoMode::Faces),
            ("c", "nc", IsoMode::Faces),
            ("c", "nc", IsoMode::Smooth),
        ] {
            let iso = [0.21357, 0.3131];
            let a = contour(&kd, f, &iso, mode, h.finest_level()).unwrap();
            let b = contour(&kd, nf, &iso.map(|x| -x), mode, h.finest_level()).unwrap();
            assert!(!a.triangles.is_empty());
            assert_eq!(
                oriented_set(&a, false),
                oriented_set(&b, true),
                "h{i} {f} {mode:?}"
            );
        }
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let h = &hierarchies()[3];
    let kd = KdTree::build(h).unwrap();
    let isos = isovalues(h, "cell", 3);
    let run = |threads: usize, field: &str, mode: IsoMode| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| contour(&kd, field, &isos, mode, h.finest_level()).unwrap())
    };
    for (field, mode) in [
        ("cell", IsoMode::Faces),
        ("cell", IsoMode::Smooth),
        ("vertex", IsoMode::Smooth),
    ] {
        let one = run(1, field, mode);
        assert!(!one.triangles.is_empty());
        assert_eq!(one, run(4, field, mode), "{field} {mode:?}");
    }
}

#[test]
fn a_kept_cache_gives_the_fresh_surfaces() {
    // Several isovalues, fields and maximal levels through one cache (block ranges, unit
    // vertex tables, split-cell parts), then another hierarchy through it: every surface as
    // a fresh contour gives it.
    let mut cache = ContourCache::default();
    for h in [&hierarchies()[1], &hierarchies()[3]] {
        let kd = KdTree::build(h).unwrap();
        let top = h.finest_level();
        for (field, mode, max_level, reduce) in [
            ("cell", IsoMode::Faces, top, true),
            ("vertex", IsoMode::Smooth, top, true),
            ("vertex", IsoMode::Smooth, top, false),
            ("cell", IsoMode::Faces, top.saturating_sub(1), true),
            ("vertex", IsoMode::Smooth, top.saturating_sub(1), true),
            ("cell", IsoMode::Smooth, top, true),
        ] {
            // Isovalues in both directions: split cells skipped at one value (only their
            // bound kept) are contoured at another (their faces added to the cache).
            let mut isos = isovalues(h, field, 4);
            isos.extend(isovalues(h, field, 4).into_iter().rev());
            for iso in isos {
                let what = format!("{field} {mode:?} {max_level} {reduce} {iso}");
                let fresh =
                    contour_with_progress(&kd, field, &[iso], mode, max_level, reduce, &mut |_| {
                        true
                    })
                    .unwrap();
                let req = IsoRequest {
                    field,
                    isovalues: &[iso],
                    mode,
                    max_level,
                    reduce,
                };
                let kept = cache.contour(&kd, &req, &mut |_| true).unwrap();
                assert!(!fresh.triangles.is_empty(), "{what}");
                assert_eq!(fresh, kept, "{what}");
            }
        }
    }
}

#[test]
fn progress_is_reported_and_abort_stops() {
    // The largest of the set (1.1 M cells): small data makes a single progress step.
    let h = &hierarchies()[3];
    let kd = KdTree::build(h).unwrap();
    let isos = isovalues(h, "vertex", 2);
    let main = std::thread::current().id();
    let mut seen = Vec::new();
    let m = contour_with_progress(&kd, "vertex", &isos, IsoMode::Faces, 9, true, &mut |f| {
        assert_eq!(std::thread::current().id(), main);
        seen.push(f);
        true
    })
    .unwrap();
    assert!(seen.len() > 1, "progress reported {} times", seen.len());
    assert!(seen.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(seen.last().copied(), Some(1.0));
    assert_eq!(m, contour(&kd, "vertex", &isos, IsoMode::Faces, 9).unwrap());
    let mut calls = 0;
    let r = contour_with_progress(&kd, "cell", &isos, IsoMode::Faces, 9, true, &mut |_| {
        calls += 1;
        false
    });
    assert_eq!(r, Err(Error::Aborted));
    assert_eq!(calls, 1);
}

#[test]
fn bad_arguments_are_errors() {
    let h = &hierarchies()[0];
    let kd = KdTree::build(h).unwrap();
    assert!(matches!(
        contour(&kd, "nope", &[1.0], IsoMode::Faces, 9),
        Err(Error::InvalidArgument(_))
    ));
    assert!(matches!(
        contour(&kd, "cell", &[f64::NAN], IsoMode::Faces, 9),
        Err(Error::InvalidArgument(_))
    ));
    let m = contour(&kd, "cell", &[], IsoMode::Faces, 9).unwrap();
    assert!(m.triangles.is_empty() && m.points.is_empty());
    // An isovalue outside the range gives an empty surface.
    let m = contour(&kd, "vertex", &[1e9], IsoMode::Smooth, 9).unwrap();
    assert!(m.triangles.is_empty());
}

/// Siblings that are not aligned to the refinement ratio one by one (VTK's
/// HierarchicalBoxDataset has such patches): level 1 is split at an odd index, so coarse
/// cells along the cut are refined half by one patch and half by the other, and a level-2
/// patch straddles the cut, starting in the middle of a level-0 cell. With `split2`, level 2
/// is itself two unaligned siblings.
fn unaligned_siblings(split2: bool) -> Arc<Hierarchy> {
    let h0 = [0.125; 3];
    let mut b = HierarchyBuilder::new([0.0; 3]);
    b.add_level(h0, [1; 3]);
    b.add_level(h0.map(|x| x / 2.0), [2; 3]);
    b.add_level(h0.map(|x| x / 4.0), [2; 3]);
    let bx = |lo: [i64; 3], hi: [i64; 3]| IndexBox::new(lo, hi);
    b.add_patch(0, bx([0; 3], [7, 5, 5])).unwrap();
    b.add_patch(1, bx([2, 2, 2], [6, 9, 9])).unwrap();
    b.add_patch(1, bx([7, 2, 2], [11, 9, 9])).unwrap();
    if split2 {
        b.add_patch(2, bx([10, 6, 6], [14, 15, 13])).unwrap();
        b.add_patch(2, bx([15, 6, 6], [17, 15, 13])).unwrap();
    } else {
        b.add_patch(2, bx([10, 6, 6], [17, 15, 13])).unwrap();
    }
    let skeleton = b.build().expect("unaligned siblings are a valid hierarchy");
    with_field(&skeleton, &|p| {
        ((p[0] - 0.43).powi(2) + (p[1] - 0.37).powi(2) + (p[2] - 0.33).powi(2)).sqrt()
    })
}

#[test]
fn unaligned_siblings_give_watertight_surfaces() {
    for split2 in [false, true] {
        let h = unaligned_siblings(split2);
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let isos = [0.0731, 0.1213, 0.1687, 0.2219, 0.3011];
        for max_level in [2, 1] {
            for (field, mode) in [
                ("v", IsoMode::Faces),
                ("c", IsoMode::Smooth),
                ("c", IsoMode::Faces),
            ] {
                let m = contour(&kd, field, &isos, mode, max_level).unwrap();
                let what = format!("unaligned split2 {split2} {field} {mode:?} depth {max_level}");
                let st = check_mesh(&m, lo, hi, mode == IsoMode::Faces && field == "c", &what);
                assert!(st.triangles > 0, "{what}");
                eprintln!("{what}: {st:?}");
            }
        }
    }
}

/// The patch layout of VTK's HierarchicalBoxDataset.v1.1 (cell boxes lo, hi; ratio 2): every
/// level's siblings are cut at odd indices on all three axes, so up to 8 patches refine one
/// coarse cell, and level 3 is unaligned to level 2 as well.
const VTK_BOXES: [&[[i64; 6]]; 4] = [
    &[[0, 0, 0, 3, 2, 2]],
    &[
        [0, 0, 0, 2, 2, 2],
        [3, 0, 0, 7, 2, 2],
        [0, 3, 0, 2, 5, 2],
        [3, 3, 0, 7, 5, 2],
        [0, 0, 3, 2, 2, 5],
        [3, 0, 3, 7, 2, 5],
        [0, 3, 3, 2, 5, 5],
        [3, 3, 3, 7, 5, 5],
    ],
    &[
        [0, 6, 0, 2, 8, 2],
        [3, 6, 0, 5, 8, 2],
        [0, 9, 0, 2, 11, 2],
        [3, 9, 0, 5, 11, 2],
        [0, 6, 3, 2, 8, 5],
        [3, 6, 3, 5, 8, 5],
        [0, 9, 3, 2, 11, 5],
        [3, 9, 3, 5, 11, 5],
        [6, 6, 0, 10, 8, 2],
        [11, 6, 0, 15, 8, 2],
        [6, 9, 0, 10, 11, 2],
        [11, 9, 0, 15, 11, 2],
        [6, 6, 3, 10, 8, 5],
        [11, 6, 3, 15, 8, 5],
        [6, 9, 3, 10, 11, 5],
        [11, 9, 3, 15, 11, 5],
        [0, 0, 6, 2, 2, 8],
        [3, 0, 6, 5, 2, 8],
        [0, 3, 6, 2, 5, 8],
        [3, 3, 6, 5, 5, 8],
        [0, 0, 9, 2, 2, 11],
        [3, 0, 9, 5, 2, 11],
        [0, 3, 9, 2, 5, 11],
        [3, 3, 9, 5, 5, 11],
        [0, 6, 6, 2, 8, 8],
        [3, 6, 6, 5, 8, 8],
        [0, 9, 6, 2, 11, 8],
        [3, 9, 6, 5, 11, 8],
        [0, 6, 9, 2, 8, 11],
        [3, 6, 9, 5, 8, 11],
        [0, 9, 9, 2, 11, 11],
        [3, 9, 9, 5, 11, 11],
        [6, 6, 6, 10, 8, 8],
        [11, 6, 6, 15, 8, 8],
        [6, 9, 6, 10, 11, 8],
        [11, 9, 6, 15, 11, 8],
        [6, 6, 9, 10, 8, 11],
        [11, 6, 9, 15, 8, 11],
        [6, 9, 9, 10, 11, 11],
        [11, 9, 9, 15, 11, 11],
    ],
    &[
        [0, 18, 6, 2, 20, 8],
        [3, 18, 6, 5, 20, 8],
        [0, 21, 6, 2, 23, 8],
        [3, 21, 6, 5, 23, 8],
        [0, 18, 9, 2, 20, 11],
        [3, 18, 9, 5, 20, 11],
        [0, 21, 9, 2, 23, 11],
        [3, 21, 9, 5, 23, 11],
        [6, 18, 6, 8, 20, 8],
        [9, 18, 6, 11, 20, 8],
        [6, 21, 6, 8, 23, 8],
        [9, 21, 6, 11, 23, 8],
        [6, 18, 9, 8, 20, 11],
        [9, 18, 9, 11, 20, 11],
        [6, 21, 9, 8, 23, 11],
        [9, 21, 9, 11, 23, 11],
        [0, 12, 12, 2, 14, 14],
        [3, 12, 12, 5, 14, 14],
        [0, 15, 12, 2, 17, 14],
        [3, 15, 12, 5, 17, 14],
        [0, 12, 15, 2, 14, 17],
        [3, 12, 15, 5, 14, 17],
        [0, 15, 15, 2, 17, 17],
        [3, 15, 15, 5, 17, 17],
        [0, 18, 12, 2, 20, 14],
        [3, 18, 12, 5, 20, 14],
        [0, 21, 12, 2, 23, 14],
        [3, 21, 12, 5, 23, 14],
        [0, 18, 15, 2, 20, 17],
        [3, 18, 15, 5, 20, 17],
        [0, 21, 15, 2, 23, 17],
        [3, 21, 15, 5, 23, 17],
    ],
];

fn vtk_box_layout(f: &dyn Fn([f64; 3]) -> f64) -> Arc<Hierarchy> {
    let mut b = HierarchyBuilder::new([-1.75, -1.25, 0.0]);
    let mut h = [5.0 / 6.0, 5.0 / 6.0, 2.0 / 3.0];
    for (l, boxes) in VTK_BOXES.iter().enumerate() {
        b.add_level(h, [2; 3]);
        h = h.map(|x| x / 2.0);
        for x in boxes.iter() {
            b.add_patch(l, IndexBox::new([x[0], x[1], x[2]], [x[3], x[4], x[5]]))
                .unwrap();
        }
    }
    let skeleton = b.build().expect("VTK's layout is a valid hierarchy");
    with_field(&skeleton, f)
}

#[test]
fn vtk_box_layout_gives_watertight_surfaces() {
    let fields: [&dyn Fn([f64; 3]) -> f64; 2] = [
        &|p| ((p[0] + 0.31).powi(2) + (p[1] - 0.27).powi(2) + (p[2] - 1.13).powi(2)).sqrt(),
        &|p| p[0] - 0.7 * p[1] + 0.45 * p[2] + 0.3 * p[0] * p[2],
    ];
    for (fi, f) in fields.iter().enumerate() {
        let h = vtk_box_layout(f);
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let isos = isovalues(&h, "v", 7);
        for max_level in [3, 2, 1] {
            for (field, mode) in [
                ("v", IsoMode::Faces),
                ("c", IsoMode::Smooth),
                ("c", IsoMode::Faces),
            ] {
                let m = contour(&kd, field, &isos, mode, max_level).unwrap();
                let what = format!("vtk layout f{fi} {field} {mode:?} depth {max_level}");
                let st = check_mesh(&m, lo, hi, mode == IsoMode::Faces && field == "c", &what);
                assert!(st.triangles > 0, "{what}");
                eprintln!("{what}: {st:?}");
            }
        }
    }
}

/// VTK's layout with its `TestX` array: x + y in each patch's own coordinates (origin at the
/// patch's low corner, plus the domain's), so siblings disagree and the field jumps at every
/// patch boundary; as vertex field `v` and cell field `c`.
fn vtk_test_x() -> Arc<Hierarchy> {
    let o = [-1.75, -1.25, 0.0];
    let mut b = HierarchyBuilder::new(o);
    let fv = b.add_field("v", Centering::Vertex);
    let fc = b.add_field("c", Centering::Cell);
    let mut h = [5.0 / 6.0, 5.0 / 6.0, 2.0 / 3.0];
    for (l, boxes) in VTK_BOXES.iter().enumerate() {
        b.add_level(h, [2; 3]);
        for x in boxes.iter() {
            let bx = IndexBox::new([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
            let m = b.add_patch(l, bx).unwrap();
            let local = |c: [i64; 3], d: f64| {
                let p = [0, 1].map(|a| o[a] + (c[a] - bx.lo[a]) as f64 * h[a] + d * h[a]);
                p[0] + p[1]
            };
            let vb = IndexBox::new(bx.lo, bx.hi.map(|x| x + 1));
            let vv = vb.cells().map(|c| local(c, 0.0)).collect();
            let cv = bx.cells().map(|c| local(c, 0.5)).collect();
            b.set_samples(fv, l, m, bx, Samples::from_f64(vv)).unwrap();
            b.set_samples(fc, l, m, bx, Samples::from_f64(cv)).unwrap();
        }
        h = h.map(|x| x / 2.0);
    }
    b.build().unwrap()
}

/// The median of the cell samples (all levels), as the VTK tests take it: a sample value, so
/// many vertices lie exactly on the surface, some of them at saddles of the field (the jumps
/// between siblings make them), where sheets of `f = iso` cross along lattice edges.
#[test]
fn samples_equal_to_the_isovalue_keep_the_surface_a_manifold() {
    let h = vtk_test_x();
    let kd = KdTree::build(&h).unwrap();
    let (lo, hi) = h.domain_bounds();
    let mut all: Vec<f64> = h
        .field("c")
        .unwrap()
        .data
        .iter()
        .flat_map(|d| (0..d.len()).map(|i| d.get(i)))
        .collect();
    all.sort_by(f64::total_cmp);
    let mut isos = vec![all[all.len() / 2], all[all.len() / 3], all[all.len() / 5]];
    isos.dedup();
    for &iso in &isos {
        for max_level in [3, 2, 1] {
            for (field, mode) in [
                ("v", IsoMode::Faces),
                ("c", IsoMode::Smooth),
                ("c", IsoMode::Faces),
            ] {
                let m = contour(&kd, field, &[iso], mode, max_level).unwrap();
                let what = format!("TestX {iso} {field} {mode:?} depth {max_level}");
                let st = check_mesh(&m, lo, hi, false, &what);
                assert!(st.triangles > 0 || max_level < 3, "{what}");
                eprintln!("{what}: {st:?}");
            }
        }
    }
}

/// One level of `n` cells of spacing `1/n[0]`, as two patches cut at `x = cut` (a block
/// boundary and several work units), with the fields of `f` ([`with_field`]).
fn single_level(n: [i64; 3], cut: i64, f: &dyn Fn([f64; 3]) -> f64) -> Arc<Hierarchy> {
    let h = 1.0 / n[0] as f64;
    let mut b = HierarchyBuilder::new([0.0; 3]);
    b.add_level([h; 3], [1; 3]);
    b.add_patch(0, IndexBox::new([0; 3], [cut - 1, n[1] - 1, n[2] - 1]))
        .unwrap();
    b.add_patch(
        0,
        IndexBox::new([cut, 0, 0], [n[0] - 1, n[1] - 1, n[2] - 1]),
    )
    .unwrap();
    with_field(&b.build().unwrap(), f)
}

fn contour_v(kd: &KdTree, field: &str, isos: &[f64], reduce: bool) -> IsoMesh {
    contour_with_progress(kd, field, isos, IsoMode::Faces, 0, reduce, &mut |_| true).unwrap()
}

/// Squared distance from `p` to triangle `t` (closest point by Voronoi regions).
fn dist2_to_triangle(p: [f64; 3], [a, b, c]: [[f64; 3]; 3]) -> f64 {
    let d2 = |q: [f64; 3]| dot(sub(p, q), sub(p, q));
    let at = |o: [f64; 3], e: [f64; 3], s: f64| [0, 1, 2].map(|k| o[k] + s * e[k]);
    let (ab, ac, ap, bp, cp) = (sub(b, a), sub(c, a), sub(p, a), sub(p, b), sub(p, c));
    let (d1, d2_, d3, d4, d5, d6) = (
        dot(ab, ap),
        dot(ac, ap),
        dot(ab, bp),
        dot(ac, bp),
        dot(ab, cp),
        dot(ac, cp),
    );
    if d1 <= 0.0 && d2_ <= 0.0 {
        return d2(a);
    }
    if d3 >= 0.0 && d4 <= d3 {
        return d2(b);
    }
    if d6 >= 0.0 && d5 <= d6 {
        return d2(c);
    }
    let (vc, vb, va) = (d1 * d4 - d3 * d2_, d5 * d2_ - d1 * d6, d3 * d6 - d5 * d4);
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return d2(at(a, ab, d1 / (d1 - d3)));
    }
    if vb <= 0.0 && d2_ >= 0.0 && d6 <= 0.0 {
        return d2(at(a, ac, d2_ / (d2_ - d6)));
    }
    if va <= 0.0 && d4 >= d3 && d5 >= d6 {
        return d2(at(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let (v, w) = (vb / (va + vb + vc), vc / (va + vb + vc));
    d2([0, 1, 2].map(|k| a[k] + v * ab[k] + w * ac[k]))
}

/// Triangle area per isovalue.
fn areas(m: &IsoMesh, isos: &[f64]) -> Vec<f64> {
    isos.iter()
        .map(|&iso| {
            m.triangles
                .iter()
                .filter(|t| m.values[t[0] as usize] == iso)
                .map(|t| {
                    let [a, b, c] = t.map(|i| m.points[i as usize]);
                    let n = cross(sub(b, a), sub(c, a));
                    0.5 * dot(n, n).sqrt()
                })
                .sum()
        })
        .collect()
}

/// The merge across cells (compact cubes, 5.4.3.3) on a plane: far fewer triangles than
/// marching cubes, the same boundary, exactly planar (every triangle in the plane, facing
/// along the gradient, together covering the same area: no overlap, no fold), only
/// marching cubes points, and still exact under sign inversion and for any thread count.
#[test]
fn planar_fields_merge_across_cells() {
    let g = [0.37, 0.61, 0.83];
    let gl = dot(g, g).sqrt();
    let f = |p: [f64; 3]| dot(g, p);
    let h = single_level([21, 19, 17], 11, &f);
    let kd = KdTree::build(&h).unwrap();
    let (lo, hi) = h.domain_bounds();
    let isos = [0.4123, 0.7719, 1.1357];
    let full = contour_v(&kd, "v", &isos, false);
    let red = contour_v(&kd, "v", &isos, true);
    let sf = check_mesh(&full, lo, hi, false, "plane unreduced");
    let sr = check_mesh(&red, lo, hi, false, "plane reduced");
    assert_eq!(sr.open, sf.open, "the boundary on the domain's faces stays");
    assert!(
        2 * sr.triangles < sf.triangles,
        "{} reduced vs {} marching cubes triangles",
        sr.triangles,
        sf.triangles
    );
    eprintln!("plane: {} → {} triangles", sf.triangles, sr.triangles);
    for t in &red.triangles {
        let [a, b, c] = t.map(|i| red.points[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        let cosine = dot(n, g) / (dot(n, n).sqrt() * gl);
        assert!(cosine > 1.0 - 1e-9, "triangle off the plane: {cosine}");
    }
    for (p, &v) in red.points.iter().zip(&red.values) {
        assert!((f(*p) - v).abs() < 1e-12, "point off the plane");
    }
    for (ar, af) in areas(&red, &isos).iter().zip(areas(&full, &isos)) {
        assert!((ar - af).abs() <= 1e-9 * af, "area {ar} vs {af}");
    }
    let bits = |m: &IsoMesh| {
        let mut v: Vec<[u64; 3]> = m.points.iter().map(|p| p.map(f64::to_bits)).collect();
        v.sort_unstable();
        v
    };
    let all = bits(&full);
    assert!(bits(&red).iter().all(|p| all.binary_search(p).is_ok()));
    let neg = contour_v(&kd, "nv", &isos.map(|x| -x), true);
    assert_eq!(oriented_set(&red, false), oriented_set(&neg, true));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| contour_v(&kd, "v", &isos, true));
    assert_eq!(one, red);
}

/// On curved surfaces the merge stops where the new triangles would leave the trilinear
/// isosurface: every marching cubes point (an exact point of it) lies within a tenth of a
/// cell of the reduced surface, from a gently curved sphere (radius ~10 cells, merged a lot)
/// to a tight one (radius ~2.5 cells, merged little).
#[test]
fn curved_fields_merge_within_the_distance_bound() {
    let n = 30;
    let cell = 1.0 / n as f64;
    for (radius, max_ratio) in [(0.3313, 0.8), (0.0831, 1.0)] {
        let f = move |p: [f64; 3]| {
            ((p[0] - 0.4871).powi(2) + (p[1] - 0.5123).powi(2) + (p[2] - 0.4957).powi(2)).sqrt()
        };
        let h = single_level([n; 3], 13, &f);
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let isos = [radius];
        let full = contour_v(&kd, "v", &isos, false);
        let red = contour_v(&kd, "v", &isos, true);
        let sf = check_mesh(&full, lo, hi, false, "sphere unreduced");
        let sr = check_mesh(&red, lo, hi, false, "sphere reduced");
        assert!(
            (sr.triangles as f64) <= max_ratio * sf.triangles as f64,
            "radius {radius}: {} → {}",
            sf.triangles,
            sr.triangles
        );
        eprintln!(
            "sphere {radius}: {} → {} triangles",
            sf.triangles, sr.triangles
        );
        let tris: Vec<[[f64; 3]; 3]> = red
            .triangles
            .iter()
            .map(|t| t.map(|i| red.points[i as usize]))
            .collect();
        let tol = 0.1 * cell;
        let mut worst: f64 = 0.0;
        for p in &full.points {
            let d = tris
                .iter()
                .filter(|t| (0..3).all(|a| t.iter().any(|q| (q[a] - p[a]).abs() <= 8.0 * cell)))
                .map(|t| dist2_to_triangle(*p, *t))
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            worst = worst.max(d);
        }
        assert!(
            worst <= tol * (1.0 + 1e-9),
            "radius {radius}: {worst} > {tol}"
        );
        eprintln!(
            "sphere {radius}: farthest dropped point {:.3} cells",
            worst / cell
        );
        let neg = contour_v(&kd, "nv", &isos.map(|x| -x), true);
        assert_eq!(oriented_set(&red, false), oriented_set(&neg, true));
    }
}

/// A linear field is its own trilinear interpolant on every level, so its isosurface is a
/// plane through the level boundaries too. The merge across groups, split cells included,
/// keeps every triangle in that plane, the area, the welding (watertight, the same boundary
/// on the domain) and the points (a subset of the unreduced ones, dangling nodes included),
/// on the generated unrestricted hierarchies (ratios 2 and 4, level jumps).
#[test]
fn planes_through_level_boundaries_merge_and_stay_planar() {
    let g = [0.37, 0.61, 0.83];
    let gl = dot(g, g).sqrt();
    for (i, shape) in hierarchies().iter().enumerate() {
        let h = with_field(shape, &|p| dot(g, p));
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let isos = [0.4123, 0.9117];
        let run = |reduce| {
            contour_with_progress(
                &kd,
                "v",
                &isos,
                IsoMode::Faces,
                h.finest_level(),
                reduce,
                &mut |_| true,
            )
            .unwrap()
        };
        let (full, red) = (run(false), run(true));
        let sf = check_mesh(&full, lo, hi, false, &format!("h{i} plane unreduced"));
        let sr = check_mesh(&red, lo, hi, false, &format!("h{i} plane reduced"));
        assert_eq!(
            sr.open, sf.open,
            "h{i}: the boundary on the domain's faces stays"
        );
        assert!(
            5 * sr.triangles < 3 * sf.triangles,
            "h{i}: {} reduced vs {} unreduced triangles",
            sr.triangles,
            sf.triangles
        );
        for t in &red.triangles {
            let [a, b, c] = t.map(|k| red.points[k as usize]);
            let n = cross(sub(b, a), sub(c, a));
            let cosine = dot(n, g) / (dot(n, n).sqrt() * gl);
            assert!(
                cosine > 1.0 - 1e-9,
                "h{i}: triangle off the plane: {cosine}"
            );
        }
        for (ar, af) in areas(&red, &isos).iter().zip(areas(&full, &isos)) {
            assert!((ar - af).abs() <= 1e-9 * af, "h{i}: area {ar} vs {af}");
        }
        let mut all: Vec<[u64; 3]> = full.points.iter().map(|p| p.map(f64::to_bits)).collect();
        all.sort_unstable();
        assert!(red
            .points
            .iter()
            .all(|p| all.binary_search(&p.map(f64::to_bits)).is_ok()));
    }
}
