//! Planar slices through the leaf cells (thesis 5.4.1) on generated unrestricted hierarchies:
//! the polygons cover plane ∩ domain exactly once, lie in their cells, and carry the field.

use std::sync::Arc;

use samr::decompose::{KdTree, NodeKind};
use samr::interp::Sampler;
use samr::model::{Centering, Hierarchy};
use samr::slice::{slice, slice_image, slice_with, SliceMesh};
use samr::synthetic::{analytic, generate, Rng};

mod common;
use common::{cross, dot, sub, unit};

/// The hierarchies of the decompose tests: ratios 2, 4 and mixed, level jumps ≥ 2.
fn hierarchies() -> Vec<(Arc<Hierarchy>, KdTree)> {
    samr::synthetic::test_set()
        .expect("generated hierarchies are valid")
        .into_iter()
        .map(|h| {
            let kd = KdTree::build(&h).unwrap();
            (h, kd)
        })
        .collect()
}

/// An orthonormal in-plane basis, chosen independently of the library's.
fn basis(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let e = if n[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let u = unit(cross(e, n));
    (u, cross(n, u))
}

/// Area of plane ∩ box by clipping a large in-plane square against the six faces.
fn plane_box_area(o: [f64; 3], n: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> f64 {
    let n = unit(n);
    let (u, v) = basis(n);
    let c = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let c = {
        let d = dot(sub(c, o), n);
        [0, 1, 2].map(|a| c[a] - d * n[a])
    };
    let r = 2.0 * dot(sub(hi, lo), sub(hi, lo)).sqrt();
    let mut poly: Vec<[f64; 3]> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(a, b)| [0, 1, 2].map(|k| c[k] + r * (a * u[k] + b * v[k])))
        .collect();
    for a in 0..3 {
        for (bound, sign) in [(lo[a], -1.0), (hi[a], 1.0)] {
            // keep sign·(x_a − bound) ≤ 0
            let f = |p: &[f64; 3]| sign * (p[a] - bound);
            let mut out = Vec::new();
            for i in 0..poly.len() {
                let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
                let (fp, fq) = (f(&p), f(&q));
                if fp <= 0.0 {
                    out.push(p);
                }
                if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
                    let t = fp / (fp - fq);
                    out.push([0, 1, 2].map(|k| p[k] + t * (q[k] - p[k])));
                }
            }
            poly = out;
            if poly.is_empty() {
                return 0.0;
            }
        }
    }
    let mut s = [0.0; 3];
    for i in 1..poly.len().saturating_sub(1) {
        let w = cross(sub(poly[i], poly[0]), sub(poly[i + 1], poly[0]));
        for k in 0..3 {
            s[k] += w[k];
        }
    }
    0.5 * dot(s, s).sqrt()
}

/// Random planes through the domain plus axis planes exactly on faces of every level
/// (including the domain boundary), each with a search depth.
fn planes(h: &Hierarchy, kd: &KdTree, rng: &mut Rng) -> Vec<([f64; 3], [f64; 3], usize)> {
    let (lo, hi) = h.domain_bounds();
    let mut out = Vec::new();
    for i in 0..12 {
        let n = loop {
            let n = [0, 1, 2].map(|_| 2.0 * rng.unit() - 1.0);
            let l = dot(n, n);
            if l > 1e-4 && l <= 1.0 {
                break n;
            }
        };
        let o = [0, 1, 2].map(|a| lo[a] + (hi[a] - lo[a]) * rng.unit());
        out.push((o, n, i % h.num_levels()));
    }
    let f = h.finest_level();
    let hf = h.level(f).spacing;
    for l in 0..h.num_levels() {
        let s = kd.scale(l);
        for a in 0..3 {
            let mut n = [0.0; 3];
            n[a] = if rng.unit() < 0.5 { 1.0 } else { -3.0 };
            let nf = ((hi[a] - lo[a]) / hf[a]).round() as i64;
            // A face of level l (a multiple of its scale on the finest lattice).
            let i = (rng.below((nf / s[a]) as u64 + 1) as i64) * s[a];
            let mut o = [0, 1, 2].map(|b| lo[b] + (hi[b] - lo[b]) * rng.unit());
            o[a] = h.origin()[a] + i as f64 * hf[a];
            out.push((o, n, f - (l % 2)));
        }
    }
    for a in 0..3 {
        let mut n = [0.0; 3];
        n[a] = 1.0;
        let mut o = [0.5; 3];
        o[a] = lo[a];
        out.push((o, n, f));
        o[a] = hi[a];
        out.push((o, n, f));
    }
    out
}

/// Leaf blocks of the tree cut at `max_level`: (level, lo, hi) physical boxes.
fn leaf_boxes(h: &Hierarchy, kd: &KdTree, max_level: usize) -> Vec<(usize, [f64; 3], [f64; 3])> {
    kd.blocks(max_level)
        .into_iter()
        .filter(|(_, k, b)| *k == NodeKind::Leaf || b.level >= max_level)
        .map(|(_, _, b)| {
            let (lo, hi) = h.box_bounds(b.level, &b.cells);
            (b.level, lo, hi)
        })
        .collect()
}

#[test]
fn slice_area_per_level_equals_plane_inside_leaf_region() {
    let mut rng = Rng::new(11);
    let mut planes_checked = 0;
    for (h, kd) in hierarchies() {
        let (lo, hi) = h.domain_bounds();
        for (o, n, ml) in planes(&h, &kd, &mut rng) {
            let m = slice(&kd, None, o, n, ml).unwrap();
            let want = plane_box_area(o, n, lo, hi);
            let got = m.area();
            assert!(
                (got - want).abs() <= 1e-9 * want.max(1e-300),
                "plane {o:?} {n:?} max level {ml}: area {got} ≠ {want}"
            );
            if want > 0.0 {
                planes_checked += 1;
            }
            // Per level: the plane inside that level's leaf region (boxes disjoint).
            let ml = ml.min(h.finest_level());
            let boxes = leaf_boxes(&h, &kd, ml);
            for l in 0..=ml {
                let got: f64 = (0..m.num_polygons())
                    .filter(|&i| m.cell_level[i] as usize == l)
                    .map(|i| m.polygon_area(i))
                    .sum();
                let axis =
                    (0..3).find(|&a| n[a] != 0.0 && n.iter().filter(|x| **x == 0.0).count() == 2);
                let want_l: f64 = boxes
                    .iter()
                    .filter(|b| b.0 == l)
                    .map(|b| match axis {
                        // Half-open cells: the block owns the plane if lo ≤ x < hi, or x = hi
                        // on the domain's upper boundary.
                        Some(a) => {
                            let x = o[a];
                            if (b.1[a] <= x && x < b.2[a]) || (x == b.2[a] && x == hi[a]) {
                                let (p, q) = ((a + 1) % 3, (a + 2) % 3);
                                (b.2[p] - b.1[p]) * (b.2[q] - b.1[q])
                            } else {
                                0.0
                            }
                        }
                        None => plane_box_area(o, n, b.1, b.2),
                    })
                    .sum();
                assert!(
                    (got - want_l).abs() <= 1e-9 * want.max(1e-300),
                    "plane {o:?} {n:?}: level {l} area {got} ≠ {want_l}"
                );
            }
            assert!(m.cell_level.iter().all(|&l| l as usize <= ml));
        }
    }
    assert!(planes_checked > 50);
}

/// Point-in-polygon over all polygons through a bucket grid on the plane.
fn containing_polygons(m: &SliceMesh, n: [f64; 3], o: [f64; 3], pts: &[[f64; 2]]) -> Vec<usize> {
    let (u, v) = basis(unit(n));
    let uv = |p: [f64; 3]| [dot(sub(p, o), u), dot(sub(p, o), v)];
    let polys: Vec<Vec<[f64; 2]>> = m
        .polygons()
        .map(|p| p.iter().map(|&i| uv(m.points[i as usize])).collect())
        .collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in polys.iter().flatten() {
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    const G: usize = 64;
    let cell = |x: f64, k: usize| {
        (((x - lo[k]) / (hi[k] - lo[k]) * G as f64).floor().max(0.0) as usize).min(G - 1)
    };
    let mut grid = vec![Vec::new(); G * G];
    for (i, p) in polys.iter().enumerate() {
        let (mut a, mut b) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in p {
            for k in 0..2 {
                a[k] = a[k].min(q[k]);
                b[k] = b[k].max(q[k]);
            }
        }
        for x in cell(a[0], 0)..=cell(b[0], 0) {
            for y in cell(a[1], 1)..=cell(b[1], 1) {
                grid[x + G * y].push(i);
            }
        }
    }
    pts.iter()
        .map(|&pt| {
            if pt[0] < lo[0] || pt[0] > hi[0] || pt[1] < lo[1] || pt[1] > hi[1] {
                return 0;
            }
            grid[cell(pt[0], 0) + G * cell(pt[1], 1)]
                .iter()
                .filter(|&&i| {
                    let p = &polys[i];
                    let mut sgn = 0.0f64;
                    (0..p.len()).all(|j| {
                        let (a, b) = (p[j], p[(j + 1) % p.len()]);
                        let c = (b[0] - a[0]) * (pt[1] - a[1]) - (b[1] - a[1]) * (pt[0] - a[0]);
                        if sgn == 0.0 {
                            sgn = c.signum();
                        }
                        c * sgn > 0.0
                    })
                })
                .count()
        })
        .collect()
}

#[test]
fn every_plane_point_in_the_domain_lies_in_exactly_one_polygon() {
    let mut rng = Rng::new(23);
    for (h, kd) in hierarchies() {
        let (lo, hi) = h.domain_bounds();
        for (o, n, ml) in planes(&h, &kd, &mut rng) {
            let m = slice(&kd, None, o, n, ml).unwrap();
            let nn = unit(n);
            let (u, v) = basis(nn);
            let r = dot(sub(hi, lo), sub(hi, lo)).sqrt();
            let mut uv = Vec::new();
            let mut inside = Vec::new();
            for _ in 0..3000 {
                let (a, b) = (r * (2.0 * rng.unit() - 1.0), r * (2.0 * rng.unit() - 1.0));
                let p = [0, 1, 2].map(|k| o[k] + a * u[k] + b * v[k]);
                // Points on the domain boundary are ambiguous; skip a thin shell.
                let eps = 1e-9;
                let strictly = (0..3).all(|k| p[k] > lo[k] + eps && p[k] < hi[k] - eps);
                let outside = (0..3).any(|k| p[k] < lo[k] - eps || p[k] > hi[k] + eps);
                if strictly || outside {
                    uv.push([a, b]);
                    inside.push(strictly);
                }
            }
            let counts = containing_polygons(&m, n, o, &uv);
            for (i, &c) in counts.iter().enumerate() {
                assert_eq!(
                    c, inside[i] as usize,
                    "plane {o:?} {n:?}: point {:?} in {c} polygons",
                    uv[i]
                );
            }
        }
    }
}

#[test]
fn polygons_are_convex_ccw_on_the_plane_and_inside_their_leaf_cells() {
    let mut rng = Rng::new(37);
    for (h, kd) in hierarchies() {
        let hf = h.level(h.finest_level()).spacing;
        for (o, n, ml) in planes(&h, &kd, &mut rng) {
            let ml = ml.min(h.finest_level());
            let m = slice(&kd, None, o, n, ml).unwrap();
            let nn = unit(n);
            assert_eq!(m.offsets.len(), m.cell_level.len() + 1);
            assert_eq!(m.cell_patch.len(), m.cell_level.len());
            assert_eq!(m.cell_index.len(), m.cell_level.len());
            for i in 0..m.num_polygons() {
                let poly = m.polygon(i);
                assert!((3..=6).contains(&poly.len()), "{} vertices", poly.len());
                let l = m.cell_level[i] as usize;
                let c = m.cell_index[i];
                let (clo, chi) = h.box_bounds(l, &samr::model::IndexBox::new(c, c));
                let tol = 1e-12;
                let pts: Vec<[f64; 3]> = poly.iter().map(|&k| m.points[k as usize]).collect();
                for p in &pts {
                    assert!(dot(sub(*p, o), nn).abs() < tol, "point off the plane");
                    for a in 0..3 {
                        assert!(
                            p[a] >= clo[a] - tol && p[a] <= chi[a] + tol,
                            "point outside cell"
                        );
                    }
                }
                for j in 0..pts.len() {
                    let (a, b, c2) = (pts[j], pts[(j + 1) % pts.len()], pts[(j + 2) % pts.len()]);
                    let w = dot(cross(sub(b, a), sub(c2, b)), nn);
                    assert!(w > -1e-15, "polygon {i} not convex counter-clockwise");
                }
                assert!(m.polygon_area(i) > 0.0);
                // The cell is a leaf cell of the cut tree, in the patch named.
                let s = kd.scale(l);
                let fc = [0, 1, 2].map(|a| c[a] * s[a] + s[a] / 2);
                let b = kd.locate_cell(fc, ml).expect("cell inside the domain");
                assert_eq!((b.level, b.patch), (l, m.cell_patch[i]));
                assert!(b.cells.contains_cell(c));
                let _ = hf;
            }
        }
    }
}

#[test]
fn cell_and_point_values_are_the_cells_and_the_function() {
    let mut rng = Rng::new(41);
    for (h, kd) in hierarchies().into_iter().take(3) {
        let cell = h.field("cell").unwrap();
        assert_eq!(cell.centering, Centering::Cell);
        for (o, n, ml) in planes(&h, &kd, &mut rng) {
            let ml = ml.min(h.finest_level());
            let m = slice(&kd, Some("cell"), o, n, ml).unwrap();
            assert!(m.point_values.is_none());
            let cv = m.cell_values.as_ref().unwrap();
            assert_eq!(cv.len(), m.num_polygons());
            for (i, &value) in cv.iter().enumerate() {
                // The cell holding the polygon's centroid, found by point location.
                let poly = m.polygon(i);
                let mut c = [0, 1, 2].map(|a| {
                    poly.iter().map(|&k| m.points[k as usize][a]).sum::<f64>() / poly.len() as f64
                });
                // An axis plane on a face belongs to the cell above it (below it on the
                // domain's upper boundary): move off the face into that cell.
                if let Some(a) =
                    (0..3).find(|&a| n.iter().filter(|x| **x == 0.0).count() == 2 && n[a] != 0.0)
                {
                    let eps = 1e-3 * h.level(h.finest_level()).spacing[a];
                    c[a] += if c[a] == h.domain_bounds().1[a] {
                        -eps
                    } else {
                        eps
                    };
                }
                let b = kd.locate(c, ml).unwrap();
                let fc = kd.finest_cell(c);
                let s = kd.scale(b.level);
                let ci = [0, 1, 2].map(|a| fc[a].div_euclid(s[a]));
                let want = cell.data[b.patch].get(h.patch(b.patch).cells.linear_index(ci));
                assert_eq!(value, want, "plane {o:?} {n:?} ml {ml} poly {i} cell {:?} level {} centroid {c:?} located {b:?}", m.cell_index[i], m.cell_level[i]);
            }
            // Vertex data: the C0 interpolant at the polygon vertices.
            let mv = slice(&kd, Some("vertex"), o, n, ml).unwrap();
            assert!(mv.cell_values.is_none());
            assert_eq!(mv.points, m.points);
            assert_eq!(mv.connectivity, m.connectivity);
            let s = Sampler::new(&kd, "vertex", ml).unwrap();
            let (_, dhi) = h.domain_bounds();
            for (p, v) in mv.points.iter().zip(mv.point_values.as_ref().unwrap()) {
                match s.sample(*p) {
                    Some(w) => assert_eq!(*v, w, "point {p:?}"),
                    None => {
                        // Upper domain faces: sampled a hair inside (C0, so ~1e-9 away).
                        assert!((0..3).any(|a| (p[a] - dhi[a]).abs() < 1e-12));
                        assert!(v.is_finite());
                    }
                }
            }
            let f = |p: [f64; 3]| Some(analytic(p));
            let m2 = slice_with(&kd, o, n, ml, Some(&f)).unwrap();
            assert_eq!(m2.points, m.points);
            let pv = m2.point_values.as_ref().unwrap();
            for (p, v) in m2.points.iter().zip(pv) {
                assert_eq!(*v, analytic(*p));
            }
        }
    }
}

#[test]
fn points_are_welded_within_a_block() {
    // One level, one patch: a single block, so no point may appear twice.
    let h = generate(&samr::synthetic::test_params(3, vec![])).unwrap();
    let kd = KdTree::build(&h).unwrap();
    assert_eq!(h.num_patches(), 1);
    let mut rng = Rng::new(5);
    for (o, n, ml) in planes(&h, &kd, &mut rng) {
        let m = slice(&kd, None, o, n, ml).unwrap();
        let mut keys: Vec<[u64; 3]> = m.points.iter().map(|p| p.map(f64::to_bits)).collect();
        keys.sort_unstable();
        let before = keys.len();
        keys.dedup();
        assert_eq!(keys.len(), before, "duplicate points in one block");
        // Every point is used (no stray points).
        let mut used = vec![false; m.points.len()];
        for &i in &m.connectivity {
            used[i as usize] = true;
        }
        assert!(used.iter().all(|u| *u));
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let (_, kd) = hierarchies().swap_remove(3);
    let run = |threads: usize| -> Vec<SliceMesh> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            [[0.3, 0.7, 0.2], [1.0, 0.0, 0.0], [-0.2, 0.5, 1.0]]
                .iter()
                .map(|&n| slice(&kd, Some("cell"), [0.41, 0.52, 0.33], n, 9).unwrap())
                .collect()
        })
    };
    assert_eq!(run(1), run(4));
}

#[test]
fn bad_planes_and_fields_are_errors() {
    let (_, kd) = hierarchies().swap_remove(0);
    assert!(slice(&kd, None, [0.5; 3], [0.0; 3], 9).is_err());
    assert!(slice(&kd, None, [f64::NAN, 0.5, 0.5], [0.0, 0.0, 1.0], 9).is_err());
    assert!(slice(&kd, None, [0.5; 3], [f64::INFINITY, 0.0, 1.0], 9).is_err());
    assert!(slice(&kd, Some("nope"), [0.5; 3], [0.0, 0.0, 1.0], 9).is_err());
    // Huge normals are normalised without overflow; planes missing the domain are empty.
    let m = slice(&kd, None, [0.5; 3], [1e300, 1e300, 0.0], 9).unwrap();
    assert!(m.num_polygons() > 0);
    let m = slice(&kd, None, [5.0; 3], [0.0, 0.0, 1.0], 9).unwrap();
    assert_eq!(m.num_polygons(), 0);
    assert_eq!(m.offsets, vec![0]);
}

#[test]
fn slice_image_samples_texel_centres() {
    let (h, kd) = hierarchies().swap_remove(1);
    let (o, u, v) = ([-0.1, 0.2, 0.37], [1.2, 0.1, 0.0], [0.0, 0.9, 0.3]);
    for field in ["cell", "vertex"] {
        for ml in [1, h.finest_level()] {
            let img = slice_image(&kd, field, o, u, v, [31, 17], ml).unwrap();
            assert_eq!(img.len(), 31 * 17);
            let s = Sampler::new(&kd, field, ml).unwrap();
            let mut outside = 0;
            for j in 0..17 {
                for i in 0..31 {
                    let (a, b) = ((i as f64 + 0.5) / 31.0, (j as f64 + 0.5) / 17.0);
                    let p = [0, 1, 2].map(|c| o[c] + a * u[c] + b * v[c]);
                    let got = img[i + 31 * j];
                    match s.sample(p) {
                        Some(w) => assert_eq!(got, w),
                        None => {
                            assert!(got.is_nan());
                            outside += 1;
                        }
                    }
                }
            }
            assert!(outside > 0 && outside < 31 * 17);
        }
    }
    assert!(slice_image(&kd, "cell", o, u, v, [0, 4], 9).is_err());
    assert!(slice_image(&kd, "cell", [f64::NAN; 3], u, v, [4, 4], 9).is_err());
    assert!(slice_image(&kd, "nope", o, u, v, [4, 4], 9).is_err());
}
