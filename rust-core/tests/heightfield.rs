//! Height fields over axis slices (thesis 5.4.2) on generated unrestricted hierarchies: after
//! merging coincident points the meshes are edge-manifold with no T-vertices, for bars (cell
//! data) and for the C0 surface with transition fans (vertex data).

use std::collections::HashMap;
use std::sync::Arc;

use samr::decompose::KdTree;
use samr::heightfield::{height_field, height_field_with, HeightData, HeightMesh};
use samr::interp::Sampler;
use samr::model::Hierarchy;
use samr::slice::slice;
use samr::synthetic::{analytic, Rng};

mod common;
use common::{cross, length, sub};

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

/// Slice positions: random, exactly on faces of every level, and on the domain boundary;
/// each with an axis and a search depth.
fn slices(h: &Hierarchy, kd: &KdTree, rng: &mut Rng) -> Vec<(usize, f64, usize)> {
    let (lo, hi) = h.domain_bounds();
    let f = h.finest_level();
    let hf = h.level(f).spacing;
    let mut out = Vec::new();
    for a in 0..3 {
        for i in 0..3 {
            out.push((a, lo[a] + (hi[a] - lo[a]) * rng.unit(), f - i % 2));
        }
        for l in 0..h.num_levels() {
            let s = kd.scale(l)[a];
            let nf = ((hi[a] - lo[a]) / hf[a]).round() as i64;
            let i = rng.below((nf / s) as u64) as i64 * s;
            out.push((a, h.origin()[a] + i as f64 * hf[a], f));
        }
        out.push((a, lo[a], f));
        out.push((a, hi[a], f));
    }
    out
}

/// Edge statistics of a mesh after merging exactly coincident points.
struct Edges {
    /// Undirected edge (merged ids) → directed uses (a→b with a < b, b→a).
    uses: HashMap<(usize, usize), (usize, usize)>,
    pts: Vec<[f64; 3]>,
}

fn edges(m: &HeightMesh) -> Edges {
    let mut canon: HashMap<[u64; 3], usize> = HashMap::new();
    let mut pts = Vec::new();
    let ids: Vec<usize> = m
        .points
        .iter()
        .map(|p| {
            *canon.entry(p.map(f64::to_bits)).or_insert_with(|| {
                pts.push(*p);
                pts.len() - 1
            })
        })
        .collect();
    let mut uses: HashMap<(usize, usize), (usize, usize)> = HashMap::new();
    for t in &m.triangles {
        let v = t.map(|i| ids[i as usize]);
        assert!(
            v[0] != v[1] && v[1] != v[2] && v[0] != v[2],
            "triangle with repeated points"
        );
        let (a, b, c) = (pts[v[0]], pts[v[1]], pts[v[2]]);
        let w = length(cross(sub(b, a), sub(c, a)));
        let size = length(sub(b, a)).max(length(sub(c, a)));
        assert!(
            w > 1e-12 * size * size,
            "degenerate triangle {a:?} {b:?} {c:?}"
        );
        for k in 0..3 {
            let (x, y) = (v[k], v[(k + 1) % 3]);
            let e = uses.entry((x.min(y), x.max(y))).or_default();
            if x < y {
                e.0 += 1;
            } else {
                e.1 += 1;
            }
        }
    }
    Edges { uses, pts }
}

/// True if in-plane coordinate `x` lies on the domain boundary along axis `a`.
fn on_bound(x: f64, lo: f64, hi: f64) -> bool {
    (x - lo).abs() < 1e-12 || (x - hi).abs() < 1e-12
}

/// Asserts edge-manifoldness: interior edges used exactly twice, once in each direction
/// (consistent orientation, no T-vertex), edges used once only on the domain boundary.
/// `extra(edge endpoints, uses)` may accept an edge used more often (bars' saddles).
fn assert_manifold(
    m: &HeightMesh,
    axis: usize,
    dom: ([f64; 3], [f64; 3]),
    extra: &dyn Fn([f64; 3], [f64; 3], usize) -> bool,
) -> usize {
    let e = edges(m);
    let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut accepted = 0;
    for (&(a, b), &(f, r)) in &e.uses {
        let (x, y) = (e.pts[a], e.pts[b]);
        match f + r {
            1 => {
                let along = |k: usize| {
                    on_bound(x[k], dom.0[k], dom.1[k])
                        && on_bound(y[k], dom.0[k], dom.1[k])
                        && (x[k] - y[k]).abs() < 1e-12
                };
                assert!(
                    along(p) || along(q),
                    "edge {x:?}–{y:?} used once away from the domain boundary (T-vertex or gap)"
                );
            }
            2 => assert_eq!(
                (f, r),
                (1, 1),
                "edge {x:?}–{y:?} used twice in one direction"
            ),
            n => {
                assert!(
                    extra(x, y, n),
                    "edge {x:?}–{y:?} used by {n} triangles ({f} {r})"
                );
                assert_eq!(f, r, "edge {x:?}–{y:?}: inconsistent orientation");
                accepted += 1;
            }
        }
    }
    accepted
}

#[test]
fn cell_bars_are_edge_manifold_without_t_vertices() {
    let mut rng = Rng::new(3);
    let (mut saddles, mut walls_seen, mut fans_seen) = (0, 0, 0);
    for (h, kd) in hierarchies() {
        let dom = h.domain_bounds();
        let cell = h.field("cell").unwrap();
        for (axis, pos, ml) in slices(&h, &kd, &mut rng) {
            let scale = 0.3;
            let m = height_field(&kd, "cell", axis, pos, scale, ml).unwrap();
            let npoly = slice(&kd, None, unit_origin(axis, pos), unit_normal(axis), ml)
                .unwrap()
                .num_polygons();
            // A top is 2 triangles, or a fan where a neighbour's vertex lies on its edge.
            let flat = m
                .triangles
                .iter()
                .filter(|t| {
                    t.iter()
                        .all(|&i| m.points[i as usize][axis] == m.points[t[0] as usize][axis])
                })
                .count();
            walls_seen += m.triangles.len() - flat;
            fans_seen += flat.saturating_sub(2 * npoly);
            // The heights of the four cells diagonally around a 2-D point.
            let around = |x: [f64; 3]| -> Option<[f64; 4]> {
                let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
                let hf = h.level(h.finest_level()).spacing;
                let mut z = [0.0; 4];
                for (k, (dp, dq)) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
                    .iter()
                    .enumerate()
                {
                    let mut y = x;
                    // The cells the slice owns: above a face, below the domain's upper face.
                    y[axis] = if pos >= dom.1[axis] {
                        pos - 1e-3 * hf[axis]
                    } else {
                        pos + 1e-3 * hf[axis]
                    };
                    y[p] += dp * 1e-3 * hf[p];
                    y[q] += dq * 1e-3 * hf[q];
                    let b = kd.locate(y, ml)?;
                    let fc = kd.finest_cell(y);
                    let s = kd.scale(b.level);
                    let ci = [0, 1, 2].map(|a| fc[a].div_euclid(s[a]));
                    z[k] = cell.data[b.patch].get(h.patch(b.patch).cells.linear_index(ci));
                }
                Some(z)
            };
            let saddle = |x: [f64; 3], y: [f64; 3], n: usize| {
                let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
                // Four walls between four distinct cells alternating around the point.
                n == 4
                    && x[p] == y[p]
                    && x[q] == y[q]
                    && around(x).is_some_and(|z| {
                        z[0].min(z[2]) > z[1].max(z[3]) || z[1].min(z[3]) > z[0].max(z[2])
                    })
            };
            saddles += assert_manifold(&m, axis, dom, &saddle);
            // Tops sit at position + scale · value.
            for (pt, v) in m.points.iter().zip(&m.values) {
                assert_eq!(pt[axis], pos + scale * v);
            }
        }
    }
    assert!(
        walls_seen > 0 && fans_seen > 0,
        "walls {walls_seen} fans {fans_seen}"
    );
    // Discrete saddles are common: cells of different levels sample at different centres.
    assert!(saddles > 0, "the saddle exception was never exercised");
    eprintln!("discrete saddles (4 walls on one vertical edge): {saddles}");
}

fn unit_origin(axis: usize, pos: f64) -> [f64; 3] {
    let mut o = [0.0; 3];
    o[axis] = pos;
    o
}
fn unit_normal(axis: usize) -> [f64; 3] {
    let mut n = [0.0; 3];
    n[axis] = 1.0;
    n
}

#[test]
fn vertex_surface_is_edge_manifold_with_transition_fans() {
    let mut rng = Rng::new(4);
    let mut fans = 0;
    for (h, kd) in hierarchies() {
        let dom = h.domain_bounds();
        for (axis, pos, ml) in slices(&h, &kd, &mut rng) {
            let scale = -0.7;
            let m = height_field(&kd, "vertex", axis, pos, scale, ml).unwrap();
            let npoly = slice(&kd, None, unit_origin(axis, pos), unit_normal(axis), ml)
                .unwrap()
                .num_polygons();
            assert!(m.triangles.len() >= 2 * npoly);
            fans += m.triangles.len() - 2 * npoly;
            assert_eq!(assert_manifold(&m, axis, dom, &|_, _, _| false), 0);
            // Every point is the C0 interpolant at its projection onto the slice.
            let s = Sampler::new(&kd, "vertex", ml).unwrap();
            for (pt, v) in m.points.iter().zip(&m.values) {
                assert_eq!(pt[axis], pos + scale * v);
                let mut x = *pt;
                x[axis] = pos;
                if let Some(want) = s.sample(x) {
                    assert_eq!(*v, want, "value at {x:?}");
                } else {
                    // Upper domain faces: half-open location finds no cell there.
                    assert!((0..3).any(|a| on_bound(x[a], dom.0[a], dom.1[a])));
                }
            }
            // An analytic (smooth) function on the same mesh.
            let f = |x: [f64; 3]| Some(analytic(x));
            let m2 = height_field_with(&kd, axis, pos, 1.0, ml, HeightData::Point(&f)).unwrap();
            assert_eq!(m2.triangles, m.triangles);
            assert_eq!(assert_manifold(&m2, axis, dom, &|_, _, _| false), 0);
        }
    }
    assert!(
        fans > 0,
        "no transition fans: level boundaries not exercised"
    );
}

#[test]
fn constant_fields_give_flat_meshes_with_the_slice_area() {
    let mut rng = Rng::new(8);
    for (h, kd) in hierarchies().into_iter().take(3) {
        let (lo, hi) = h.domain_bounds();
        for (axis, pos, ml) in slices(&h, &kd, &mut rng) {
            let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
            let inside = pos >= lo[axis] && pos <= hi[axis];
            let want = if inside {
                (hi[p] - lo[p]) * (hi[q] - lo[q])
            } else {
                0.0
            };
            let c = |_: usize, _: usize, _: [i64; 3]| 2.5;
            let f = |_: [f64; 3]| Some(2.5);
            for m in [
                height_field_with(&kd, axis, pos, 0.4, ml, HeightData::Cell(&c)).unwrap(),
                height_field_with(&kd, axis, pos, 0.4, ml, HeightData::Point(&f)).unwrap(),
            ] {
                let z = pos + 0.4 * 2.5;
                assert!(m.points.iter().all(|x| x[axis] == z), "not flat");
                let mut area = 0.0;
                for t in &m.triangles {
                    let [a, b, c] = t.map(|i| m.points[i as usize]);
                    let w = cross(sub(b, a), sub(c, a));
                    assert!(
                        w[axis] > 0.0,
                        "top triangle not counter-clockwise from +axis"
                    );
                    area += 0.5 * w[axis];
                }
                assert!((area - want).abs() <= 1e-12 * want, "area {area} ≠ {want}");
                assert_manifold(&m, axis, (lo, hi), &|_, _, _| false);
            }
        }
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let (_, kd) = hierarchies().swap_remove(3);
    let run = |threads: usize| -> Vec<HeightMesh> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut v = Vec::new();
            for axis in 0..3 {
                for f in ["cell", "vertex"] {
                    v.push(height_field(&kd, f, axis, 0.43, 0.5, 9).unwrap());
                }
            }
            v
        })
    };
    assert_eq!(run(1), run(4));
}

#[test]
fn bad_arguments_are_errors() {
    let (_, kd) = hierarchies().swap_remove(0);
    assert!(height_field(&kd, "cell", 3, 0.5, 1.0, 9).is_err());
    assert!(height_field(&kd, "cell", 0, f64::NAN, 1.0, 9).is_err());
    assert!(height_field(&kd, "cell", 0, 0.5, f64::INFINITY, 9).is_err());
    assert!(height_field(&kd, "nope", 0, 0.5, 1.0, 9).is_err());
    // Values whose height overflows are reported, not turned into infinite points.
    let c = |_: usize, _: usize, _: [i64; 3]| 1e308;
    assert!(height_field_with(&kd, 0, 0.5, 1e10, 9, HeightData::Cell(&c)).is_err());
    let f = |_: [f64; 3]| None;
    assert!(height_field_with(&kd, 0, 0.5, 1.0, 9, HeightData::Point(&f)).is_err());
    // A slice missing the domain is empty.
    let m = height_field(&kd, "vertex", 2, 7.0, 1.0, 9).unwrap();
    assert!(m.points.is_empty() && m.triangles.is_empty());
}
