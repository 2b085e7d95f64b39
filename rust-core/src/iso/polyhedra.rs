//! Contouring the cells of the trilinear path one by one: cubes, pyramids and tetrahedra
//! (thesis 3.3.2, 5.4.3.2, Fig. 5.14). Re-triangulating a split cell's surface patch without
//! its interior points (5.4.3.3) is in [`super::reduce`].
//!
//! Cubes and pyramids are contoured face by face ("marching polyhedra"): on every face the
//! isolines are the segments between the edge crossings, and on a quad face with four
//! crossings (the face ambiguity of Fig. 3.6) the asymptotic decider of Nielson and Hamann
//! picks the pairing the bilinear interpolant on the face has. The segments of a cell's faces
//! close into loops, which are triangulated. That is the marching cubes case table derived
//! rather than tabulated, and what makes it consistent (3.3.2): a face's segments depend only
//! on the face's four values, so the two cells sharing the face — cube or pyramid base — see
//! the same isolines on it, and the loops of neighbouring cells meet edge to edge. The
//! decider is written so that `f → −f, iso → −iso` gives the same pairing (`decide`), so
//! the surface only flips its orientation. (The cube's interior ambiguity — tunnels — is not
//! resolved; it does not affect consistency.)
//!
//! Orientation: a face's vertices are listed counter-clockwise seen from outside the cell;
//! a segment runs from the crossing where the walk leaves the vertices `≥ iso` to the one
//! where it re-enters them. Every crossing is the end of one segment and the start of the
//! next (its edge is walked once in each direction by its two faces), and the loops come out
//! counter-clockwise seen from the side `≥ iso`, the orientation of the whole module.

use super::geometry::{has_area, unit};
use super::lattice::Key;
use super::reduce::MergeScratch;
use super::triangulator::Triangulator;
use glam::DVec3;

/// A cell vertex: doubled finest-lattice key, position, value.
#[derive(Clone, Copy, Debug)]
pub(super) struct TV {
    pub key: [i64; 3],
    pub pos: [f64; 3],
    pub val: f64,
}

/// A surface point: its key and position.
pub(super) type SP = (Key, [f64; 3]);

/// An oriented triangle of isovalue `ii` with the unit field gradient near it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tri {
    pub ii: usize,
    pub p: [SP; 3],
    pub g: DVec3,
}

/// The faces of a cube (corner `k` has bit `a` set on the upper side of axis `a`),
/// counter-clockwise seen from outside.
pub(super) const CUBE_FACES: [&[usize]; 6] = [
    &[0, 4, 6, 2], // x low
    &[1, 3, 7, 5], // x high
    &[0, 1, 5, 4], // y low
    &[2, 6, 7, 3], // y high
    &[0, 2, 3, 1], // z low
    &[4, 5, 7, 6], // z high
];

/// How close to an end of its edge a crossing may lie, as a fraction of the edge: far enough
/// that crossings on different edges are different points in floating point (up to ~10⁹
/// finest cells from the origin), close enough not to matter (a millionth of a cell).
pub(super) const T_MIN: f64 = 1.0 / (1u64 << 20) as f64;

/// The isovalue crossing on the edge between two vertices of different class, computed from
/// the end with the smaller key so that every cell sharing the edge gets the same bits, and
/// keyed by the edge. Its parameter is kept within `[T_MIN, 1 − T_MIN]`: an end equal to
/// the isovalue (which counts as above) gets a crossing next to it, not on it, so that the
/// crossings of its different edges stay different points. Placed on the sample itself they
/// would weld, and where the sample is a saddle of the interpolant — `f = iso` is then two
/// sheets crossing there, the data is degenerate — the sheets of the sectors below would
/// share the lattice edges between such samples (edges of four triangles). Kept apart, the
/// surface is that of the isovalue lowered by an infinitesimal (simulation of simplicity),
/// a manifold. The same clamp keeps a crossing that rounds onto an end (a value within an
/// ulp of the isovalue) off the crossings of the end's other edges (no collapsed triangle).
pub(super) fn crossing(p: &TV, q: &TV, iso: f64) -> SP {
    let (a, b) = if p.key <= q.key { (p, q) } else { (q, p) };
    let t = ((iso - a.val) / (b.val - a.val)).clamp(T_MIN, 1.0 - T_MIN);
    let x = [0, 1, 2].map(|d| a.pos[d] + t * (b.pos[d] - a.pos[d]));
    (Key { a: a.key, b: b.key }, x)
}

/// The pairing of the four crossings of an ambiguous quad face `f` (vertex indices in walk
/// order, values relative to the isovalue `g`): whether the vertices `f[0]`, `f[2]` are
/// joined across the face. Asymptotic decider: the bilinear saddle value
/// `(g0·g2 − g1·g3)/(g0 + g2 − g1 − g3)` lies on the side of the pair it joins; the
/// denominator has the sign of the pair that is `≥ iso`, so the diagonal `d` is joined iff
/// its product exceeds the other one. Evaluated from the diagonal through the face's
/// lowest-key vertex, `p − q` is the same number from both cells and under sign inversion
/// (products of negated values are bit-identical); a tie (the saddle exactly at the value)
/// joins that diagonal, a geometric choice too.
fn decide(f: &[usize], key: &[[i64; 3]], g: &[f64]) -> bool {
    let m = (0..4).min_by_key(|&i| key[f[i]]).unwrap_or(0);
    let p = g[f[m]] * g[f[(m + 2) % 4]];
    let q = g[f[(m + 1) % 4]] * g[f[(m + 3) % 4]];
    let join_m = p - q >= 0.0;
    // Diagonal through f[m] is {0, 2} for even m.
    join_m == (m % 2 == 0)
}

/// Reusable buffers for [`polyhedron`] and the triangle reductions.
#[derive(Default)]
pub(super) struct PolyScratch {
    /// Crossing slots: the edge (lower, higher local vertex), its point, the faces it lies on.
    edges: Vec<(usize, usize)>,
    pts: Vec<SP>,
    faces: Vec<u32>,
    next: Vec<usize>,
    seen: Vec<bool>,
    lp: Vec<usize>,
    /// The cell's vertex keys and values relative to the isovalue; one loop's points and
    /// the faces each lies on.
    keys: Vec<[i64; 3]>,
    g: Vec<f64>,
    loop_pts: Vec<SP>,
    loop_faces: Vec<u32>,
    pub tri: Triangulator,
    pub merge: MergeScratch,
}

impl PolyScratch {
    fn slot(&mut self, v: &[TV], u: usize, w: usize, iso: f64) -> usize {
        let e = (u.min(w), u.max(w));
        if let Some(i) = self.edges.iter().position(|&x| x == e) {
            return i;
        }
        self.edges.push(e);
        self.pts.push(crossing(&v[u], &v[w], iso));
        self.faces.push(0);
        self.next.push(usize::MAX);
        self.edges.len() - 1
    }
}

/// Contours the convex cell with vertices `v` and faces `faces` (vertex indices,
/// counter-clockwise seen from outside) for every isovalue, pushing triangles with the
/// gradient `grad(point)` to `out`. `v ≥ iso` is inside. Faces have 3 or 4 vertices.
pub(super) fn polyhedron(
    v: &[TV],
    faces: &[&[usize]],
    isos: &[f64],
    grad: &dyn Fn([f64; 3]) -> [f64; 3],
    sc: &mut PolyScratch,
    out: &mut Vec<Tri>,
) {
    if v.iter().any(|x| !x.val.is_finite()) {
        return;
    }
    sc.keys.clear();
    sc.keys.extend(v.iter().map(|x| x.key));
    sc.g.clear();
    sc.g.resize(v.len(), 0.0);
    let quads: u32 = faces
        .iter()
        .enumerate()
        .filter(|(_, f)| f.len() == 4)
        .fold(0, |m, (i, _)| m | (1 << i));
    for (ii, &iso) in isos.iter().enumerate() {
        let mut inside = 0u32;
        for (i, x) in v.iter().enumerate() {
            sc.g[i] = x.val - iso;
            inside |= ((x.val >= iso) as u32) << i;
        }
        if inside == 0 || inside == (1 << v.len()) - 1 {
            continue;
        }
        sc.edges.clear();
        sc.pts.clear();
        sc.faces.clear();
        sc.next.clear();
        for (fi, f) in faces.iter().enumerate() {
            // Crossings in walk order: (slot, leaves the inside).
            let mut cr = [(0usize, false); 4];
            let mut n = 0;
            for i in 0..f.len() {
                let (u, w) = (f[i], f[(i + 1) % f.len()]);
                let (iu, iw) = ((inside >> u) & 1 == 1, (inside >> w) & 1 == 1);
                if iu != iw {
                    let s = sc.slot(v, u, w, iso);
                    sc.faces[s] |= 1 << fi;
                    cr[n] = (s, iu);
                    n += 1;
                }
            }
            let mut link = |a: (usize, bool), b: (usize, bool)| {
                let (exit, entry) = if a.1 { (a.0, b.0) } else { (b.0, a.0) };
                sc.next[exit] = entry;
            };
            match n {
                2 => link(cr[0], cr[1]),
                4 => {
                    if decide(f, &sc.keys, &sc.g) {
                        // f0, f2 joined: the crossings around f1 and around f3 pair up.
                        link(cr[0], cr[1]);
                        link(cr[2], cr[3]);
                    } else {
                        link(cr[1], cr[2]);
                        link(cr[3], cr[0]);
                    }
                }
                _ => {}
            }
        }
        if sc.next.contains(&usize::MAX) {
            continue; // an open walk: impossible for a closed convex cell
        }
        sc.seen.clear();
        sc.seen.resize(sc.pts.len(), false);
        for start in 0..sc.pts.len() {
            if sc.seen[start] {
                continue;
            }
            sc.lp.clear();
            let mut c = start;
            while !sc.seen[c] {
                sc.seen[c] = true;
                sc.lp.push(c);
                c = sc.next[c];
            }
            let mut pts = std::mem::take(&mut sc.loop_pts);
            let mut on = std::mem::take(&mut sc.loop_faces);
            pts.clear();
            pts.extend(sc.lp.iter().map(|&i| sc.pts[i]));
            on.clear();
            on.extend(sc.lp.iter().map(|&i| sc.faces[i]));
            // Triangles with an area that face along the gradient at their centroid (a loop
            // over an ambiguous face is far from planar, and some of its triangulations fold).
            let centroid = |t: [usize; 3]| {
                [0, 1, 2].map(|k| (pts[t[0]].1[k] + pts[t[1]].1[k] + pts[t[2]].1[k]) / 3.0)
            };
            let facing = |t: [usize; 3]| {
                let [a, b, c] = t.map(|i| DVec3::from(pts[i].1));
                let n = (b - a).cross(c - a);
                n.length_squared() > 0.0 && n.dot(grad(centroid(t)).into()) > 0.0
            };
            let area = |t: [usize; 3]| has_area(t.map(|i| pts[i].1));
            // A chord with both ends on one quad face lies in that face, where the cell on
            // the other side may draw it too.
            let chord_ok = |i: usize, j: usize| on[i] & on[j] & quads == 0;
            let mut tris = std::mem::take(&mut sc.tri.out);
            // Relaxed in turn where nothing fits (not met in the tests): no fold, then no
            // face chord (consistent within the cell either way).
            let _ = sc.tri.run(&pts, &chord_ok, &facing, &mut tris)
                || sc.tri.run(&pts, &chord_ok, &area, &mut tris)
                || sc.tri.run(&pts, &|_, _| true, &area, &mut tris);
            out.extend(tris.iter().map(|&t| Tri {
                ii,
                p: t.map(|i| pts[i]),
                g: unit(grad(centroid(t)).into()),
            }));
            sc.tri.out = tris;
            sc.loop_pts = pts;
            sc.loop_faces = on;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iso::geometry::trilinear_gradient;
    use std::collections::HashMap;

    fn cube(lo: [i64; 3], vals: [f64; 8]) -> [TV; 8] {
        std::array::from_fn(|k| {
            let key = [0, 1, 2].map(|a| lo[a] + 2 * ((k >> a) & 1) as i64);
            TV {
                key,
                pos: key.map(|x| x as f64),
                val: vals[k],
            }
        })
    }

    fn contour_cube(c: &[TV; 8], iso: f64) -> Vec<Tri> {
        let mut out = Vec::new();
        let grad = |x| trilinear_gradient(c, x);
        polyhedron(
            c,
            &CUBE_FACES,
            &[iso],
            &grad,
            &mut PolyScratch::default(),
            &mut out,
        );
        out
    }

    /// Directed edge uses among `tris`, by key.
    fn uses(tris: &[Tri]) -> HashMap<(Key, Key), i32> {
        let mut m = HashMap::new();
        for t in tris {
            for k in 0..3 {
                *m.entry((t.p[k].0, t.p[(k + 1) % 3].0)).or_default() += 1;
            }
        }
        m
    }

    #[test]
    fn cube_faces_point_outwards_and_close() {
        let c = cube([0; 3], [0.0; 8]);
        for f in CUBE_FACES {
            let p = f.iter().map(|&i| DVec3::from(c[i].pos)).collect::<Vec<_>>();
            let n = (p[1] - p[0]).cross(p[2] - p[1]);
            let out = p[0] - DVec3::ONE;
            assert!(n.dot(out) > 0.0, "face {f:?}");
        }
        // Every edge is walked once in each direction.
        let mut e: HashMap<(usize, usize), i32> = HashMap::new();
        for f in CUBE_FACES {
            for i in 0..4 {
                *e.entry((f[i], f[(i + 1) % 4])).or_default() += 1;
            }
        }
        assert_eq!(e.len(), 24);
        assert!(e.keys().all(|&(a, b)| e.get(&(b, a)) == Some(&1)));
    }

    /// All 254 sign cases: closed surface pieces (every edge inside the cube used once each
    /// way, edges on faces once), triangles with area, facing along the gradient (area
    /// weighted; single triangles only rarely against it), and the same triangles reversed
    /// under sign inversion.
    #[test]
    fn every_cube_case_gives_closed_oriented_loops() {
        let (mut total, mut folded) = (0, 0);
        for case in 1..255u32 {
            let vals: [f64; 8] = std::array::from_fn(|k| {
                let base = if (case >> k) & 1 == 1 { 1.0 } else { -1.0 };
                base * (1.0 + 0.1 * k as f64)
            });
            let c = cube([0; 3], vals);
            let tris = contour_cube(&c, 0.0);
            assert!(!tris.is_empty(), "case {case}");
            let u = uses(&tris);
            for (&(a, b), &n) in &u {
                let back = u.get(&(b, a)).copied().unwrap_or(0);
                let face = (0..3).any(|ax| {
                    [0, 2]
                        .iter()
                        .any(|&w| a.a[ax] == w && a.b[ax] == w && b.a[ax] == w && b.b[ax] == w)
                });
                if face {
                    assert_eq!((n, back), (1, 0), "case {case}: face edge");
                } else {
                    assert_eq!((n, back), (1, 1), "case {case}: inner edge");
                }
            }
            let mut agree = 0.0;
            for t in &tris {
                let [a, b, c] = t.p.map(|q| DVec3::from(q.1));
                let n = (b - a).cross(c - a);
                assert!(n.length_squared() > 0.0);
                agree += n.dot(t.g);
                total += 1;
                folded += (n.dot(t.g) <= 0.0) as usize;
            }
            // Along the trilinear gradient (towards the corners above), area-weighted.
            assert!(agree > 0.0, "case {case}: orientation");
            let neg = cube([0; 3], vals.map(|v| -v));
            let mut a: Vec<[Key; 3]> = tris.iter().map(|t| canon(t.p.map(|q| q.0))).collect();
            let mut b: Vec<[Key; 3]> = contour_cube(&neg, 0.0)
                .iter()
                .map(|t| canon([t.p[0].0, t.p[2].0, t.p[1].0]))
                .collect();
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b, "case {case}: sign inversion");
        }
        // Single triangles against the local gradient: only in loops over ambiguous faces,
        // which no triangulation of theirs avoids entirely.
        assert!(folded * 20 < total, "{folded} of {total} triangles fold");
    }

    fn canon(t: [Key; 3]) -> [Key; 3] {
        let m = (0..3).min_by_key(|&i| t[i]).unwrap_or(0);
        [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
    }

    /// Two cubes sharing an ambiguous face, in either order of listing: the isolines on the
    /// shared face are used once in each direction, and the decider follows the saddle.
    #[test]
    fn neighbours_agree_on_an_ambiguous_face() {
        // Face x = 2 holds corners 1, 3, 5, 7 of the left cube: 1 and 7 above, 3 and 5 below.
        for (s1, s7, joined) in [(3.0, 3.0, true), (0.2, 0.2, false)] {
            let mut l = [-1.0; 8];
            l[1] = s1;
            l[7] = s7;
            l[3] = -1.0;
            l[5] = -1.0;
            let mut r = [-1.0; 8];
            r[0] = s1;
            r[6] = s7;
            r[2] = -1.0;
            r[4] = -1.0;
            let mut tris = contour_cube(&cube([0; 3], l), 0.0);
            let right = contour_cube(&cube([2, 0, 0], r), 0.0);
            tris.extend(right);
            let u = uses(&tris);
            let on_shared = |k: &Key| k.a[0] == 2 && k.b[0] == 2;
            let mut shared = 0;
            for (&(a, b), &n) in &u {
                if on_shared(&a) && on_shared(&b) {
                    assert_eq!((n, u.get(&(b, a)).copied()), (1, Some(1)));
                    shared += 1;
                }
            }
            assert_eq!(shared, 4, "two isolines on the shared face, each way");
            // Joined: the two corners above are connected, one piece per cube.
            let pieces = |tris: &[Tri]| {
                let mut keys: Vec<Key> = tris.iter().flat_map(|t| t.p.map(|q| q.0)).collect();
                keys.sort_unstable();
                keys.dedup();
                keys.len()
            };
            let left = contour_cube(&cube([0; 3], l), 0.0);
            // Left cube: 6 crossings on the face loops; one hexagon (4 triangles) when the
            // face joins corners 1 and 7, two triangles' worth of separate loops otherwise.
            assert_eq!(pieces(&left), 6);
            assert_eq!(left.len(), if joined { 4 } else { 2 }, "joined {joined}");
        }
    }
}
