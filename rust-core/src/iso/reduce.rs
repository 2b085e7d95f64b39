//! Triangle reduction of the trilinear path (thesis 5.4.3.3, compact cubes, Fig. 5.15 right):
//! a split cell's surface re-triangulated without the points inside the cell, and a group of
//! cells' surface re-triangulated over its boundary on the group's faces where it stays close
//! to the trilinear isosurface. Both replace a piece of surface by a triangulation of its
//! boundary, which the neighbours share, so the welding is untouched.

use super::geometry::{dist2_point_triangle, unit};
use super::lattice::Key;
use super::polyhedra::{PolyScratch, Tri, SP};
use crate::weld::WeldMap;
use glam::DVec3;

/// Triangle reduction in a split cell, in the spirit of the compact cubes of 5.4.3.3: the
/// points on the edges to the apex lie inside the cell and are used by this cell's triangles
/// only, so each connected piece of the cell's surface around them can be replaced by a
/// triangulation of its boundary — the isolines on the cell's faces, which the neighbours
/// share — without touching the welding. A piece of 10–20 triangles (the pyramids and
/// tetrahedra each cut) becomes `n − 2` for a boundary of `n` points, what marching cubes
/// gives a cell of the finer neighbours. Done only where it is safe: the piece is a disc (one
/// boundary cycle, Euler characteristic 1), no new edge lies in a face of the cell (where a
/// neighbour may have it), and every new triangle has an area and faces along the piece's
/// summed gradient (no fold). Otherwise the piece stays. Keys and lengths only, no
/// orientation-dependent choice ([`Triangulator`](super::triangulator::Triangulator)), so sign inversion still only flips it.
pub(super) fn reduce_split_cell(
    tris: &mut Vec<Tri>,
    ii: usize,
    apex: [i64; 3],
    lo: [i64; 3],
    hi: [i64; 3],
    sc: &mut PolyScratch,
) {
    let interior = |k: &Key| k.a == apex || k.b == apex;
    reduce_pieces(tris, ii, &interior, lo, hi, None, sc);
}

/// Triangle reduction across the cells of a group (the compact cubes of 5.4.3.3,
/// Fig. 5.15 right, which the thesis applies to the marching cubes surface in a
/// post-processing step): `tris` is the surface of the cells of the box with doubled
/// finest-lattice corners `lo`, `hi`, all leaf cells of one block (split cells already
/// reduced). The crossings on lattice edges inside the box (not in one of its faces) are used
/// by the group's cells only (a finer leaf lies outside the box, so every point a split cell
/// shares with one is on the box's faces),
/// so the surface of isovalue `ii` may be re-triangulated over its boundary on the box's
/// faces, which the neighbours share, as for a split cell ([`reduce_split_cell`]: a disc, no
/// new edge in a face of the box, no fold). Two more conditions keep it close to the
/// trilinear isosurface and simple: the piece is the group's whole surface of this isovalue
/// (so no other sheet of it in the group can touch or cross the new triangles, and no new
/// edge can be one of another piece's), and every dropped crossing — a point of the
/// trilinear isosurface — lies within `tol` of the new triangles. Otherwise the group keeps
/// its triangles. Whether it merged.
pub(super) fn reduce_group(
    tris: &mut Vec<Tri>,
    ii: usize,
    lo: [i64; 3],
    hi: [i64; 3],
    tol: f64,
    sc: &mut PolyScratch,
) -> bool {
    let interior = |k: &Key| !in_box_face(k, lo, hi);
    reduce_pieces(tris, ii, &interior, lo, hi, Some(tol), sc)
}

/// Whether the lattice edge of crossing `k` lies in a face plane of the box `lo`–`hi` (for an
/// edge of a cell in the box: in one of the box's faces).
#[inline]
fn in_box_face(k: &Key, lo: [i64; 3], hi: [i64; 3]) -> bool {
    (0..3).any(|a| (k.a[a] == lo[a] && k.b[a] == lo[a]) || (k.a[a] == hi[a] && k.b[a] == hi[a]))
}

/// Reusable buffers of [`reduce_pieces`] (it runs once per isovalue and group or split cell
/// with surface: no allocation once warm).
#[derive(Default)]
pub(super) struct MergeScratch {
    /// The triangles of the isovalue (indices into `tris`); their points' keys with slots;
    /// per slot the local point id; per id the point, whether it is interior, and the first
    /// triangle met with it.
    idx: Vec<usize>,
    /// Per distinct key its number in order of first use.
    first_use: WeldMap<Key, usize>,
    tid: Vec<usize>,
    pts: Vec<SP>,
    inside: Vec<bool>,
    first: Vec<usize>,
    parent: Vec<usize>,
    roots: Vec<usize>,
    done: Vec<bool>,
    drop: Vec<bool>,
    added: Vec<Tri>,
    /// One piece: its triangles (indices into `idx`), edges and boundary (point ids), the
    /// boundary cycle with the face planes of its points, and its dropped points.
    piece: Vec<usize>,
    /// Directed edges (from, to) packed as `from << 32 | to`, so that they sort and search as
    /// one word in (from, to) order.
    edges: Vec<u64>,
    boundary: Vec<(usize, usize)>,
    cycle: Vec<SP>,
    planes: Vec<u8>,
    ids: Vec<usize>,
    inner: Vec<SP>,
    near: Vec<NearTri>,
}

/// A new triangle's vertices and its bounding box grown by the distance bound.
type NearTri = ([[f64; 3]; 3], [f64; 3], [f64; 3]);

/// The common part of [`reduce_split_cell`] and [`reduce_group`]: the triangles of isovalue
/// `ii` in `tris` are joined into pieces through their `interior` points (used by these
/// triangles only), and every piece that is a disc bounded by points that are not interior is
/// replaced by a triangulation of its boundary, without chords in a face plane of the box
/// `lo`–`hi` and without folds against the piece's summed gradient. With a distance `bound`,
/// the piece must also be all of `ii`'s triangles and its dropped points within `bound` of
/// the new triangles. Whether any piece was replaced.
fn reduce_pieces(
    tris: &mut Vec<Tri>,
    ii: usize,
    interior: &impl Fn(&Key) -> bool,
    lo: [i64; 3],
    hi: [i64; 3],
    bound: Option<f64>,
    sc: &mut PolyScratch,
) -> bool {
    let ms = &mut sc.merge;
    ms.idx.clear();
    ms.idx.extend((0..tris.len()).filter(|&i| tris[i].ii == ii));
    let n_idx = ms.idx.len();
    // Nothing to merge without two triangles and an interior point (most groups: a surface
    // crossing only the group's faces), checked before the sorts below.
    if n_idx < 2
        || !ms
            .idx
            .iter()
            .any(|&i| tris[i].p.iter().any(|q| interior(&q.0)))
    {
        return false;
    }
    if let Some(tol) = bound {
        if !within_slab(tris, &ms.idx, interior, tol) {
            return false;
        }
    }
    // Local point ids, numbered in order of first use: slot 3n + k is corner k of the n-th
    // triangle. No choice below depends on the numbering (pieces are numbered by triangle, the
    // boundary cycle only by its points, and the triangulator starts at the cycle's lowest
    // key), so the triangles' order and orientation do not matter.
    ms.first_use.clear();
    ms.tid.clear();
    ms.pts.clear();
    ms.inside.clear();
    for &i in ms.idx.iter() {
        for q in tris[i].p.iter() {
            let next = ms.pts.len();
            let id = *ms.first_use.entry(q.0).or_insert(next);
            if id == next {
                ms.pts.push(*q);
                ms.inside.push(interior(&q.0));
            }
            ms.tid.push(id);
        }
    }
    // No interior point: every piece would be skipped below.
    if !ms.inside.contains(&true) {
        return false;
    }
    // Pieces: triangles joined through shared points (union–find over idx, a component's
    // root its smallest index). In a split cell, pieces meet only through interior points; in
    // a group, through any point (a cell's triangle that touches only the group's faces, e.g.
    // one cutting off a corner of the group, belongs to the sheet of its neighbours).
    ms.parent.clear();
    ms.parent.extend(0..n_idx);
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    ms.first.clear();
    ms.first.resize(ms.pts.len(), usize::MAX);
    for slot in 0..3 * n_idx {
        let (n, p) = (slot / 3, ms.tid[slot]);
        if !ms.inside[p] && bound.is_none() {
            continue;
        }
        if ms.first[p] == usize::MAX {
            ms.first[p] = n;
        } else {
            let (a, b) = (root(&mut ms.parent, ms.first[p]), root(&mut ms.parent, n));
            ms.parent[a.max(b)] = a.min(b);
        }
    }
    // Per point the face planes of the box its lattice edge lies in (bit 2a: lo[a], 2a + 1:
    // hi[a]): a chord lies in a face plane where its ends share one.
    let planes = |k: &Key| {
        (0..3).fold(0u8, |m, a| {
            let at = |w: i64| u8::from(k.a[a] == w && k.b[a] == w);
            m | at(lo[a]) << (2 * a) | at(hi[a]) << (2 * a + 1)
        })
    };
    ms.drop.clear();
    ms.drop.resize(tris.len(), false);
    ms.added.clear();
    ms.roots.clear();
    for n in 0..n_idx {
        let r = root(&mut ms.parent, n);
        ms.roots.push(r);
    }
    ms.done.clear();
    ms.done.resize(n_idx, false);
    for r0 in 0..n_idx {
        let r = ms.roots[r0];
        if ms.done[r] {
            continue;
        }
        ms.done[r] = true;
        ms.piece.clear();
        ms.piece.extend((0..n_idx).filter(|&n| ms.roots[n] == r));
        let (tid, inside) = (&ms.tid, &ms.inside);
        if !ms
            .piece
            .iter()
            .any(|&n| (0..3).any(|k| inside[tid[3 * n + k]]))
        {
            continue;
        }
        if bound.is_some() && ms.piece.len() != n_idx {
            // A group surface of several pieces is not simple: keep it (module docs).
            return false;
        }
        // Directed edges, and the boundary: those whose reverse is not in the piece.
        let pack = |a: usize, b: usize| ((a as u64) << 32) | b as u64;
        ms.edges.clear();
        ms.edges.extend(ms.piece.iter().flat_map(|&n| {
            let t = [tid[3 * n], tid[3 * n + 1], tid[3 * n + 2]];
            (0..3).map(move |k| pack(t[k], t[(k + 1) % 3]))
        }));
        let edges = &mut ms.edges;
        edges.sort_unstable();
        ms.boundary.clear();
        ms.boundary.extend(edges.iter().filter_map(|&e| {
            let (a, b) = ((e >> 32) as usize, (e & 0xffff_ffff) as usize);
            edges.binary_search(&pack(b, a)).is_err().then_some((a, b))
        }));
        let boundary = &ms.boundary;
        if boundary.len() < 3 || boundary.iter().any(|e| inside[e.0]) {
            continue;
        }
        // Points: the distinct starts of the sorted edges.
        let verts = 1 + edges
            .windows(2)
            .filter(|w| w[0] >> 32 != w[1] >> 32)
            .count();
        let undirected = (edges.len() + boundary.len()) / 2;
        if verts + ms.piece.len() != undirected + 1 {
            continue; // not a disc
        }
        // One cycle through every boundary edge (boundary is sorted by start).
        let cycle = &mut ms.cycle;
        cycle.clear();
        let mut cur = boundary[0].0;
        for _ in 0..boundary.len() {
            let k = boundary.partition_point(|e| e.0 < cur);
            if k >= boundary.len()
                || boundary[k].0 != cur
                || (k + 1 < boundary.len() && boundary[k + 1].0 == cur)
            {
                cycle.clear();
                break;
            }
            cycle.push(ms.pts[cur]);
            cur = boundary[k].1;
        }
        if cycle.len() != boundary.len() || cur != boundary[0].0 || cycle.len() > 64 {
            continue;
        }
        let gsum = summed_gradient(tris, ms.piece.iter().map(|&n| ms.idx[n]));
        let cycle = &ms.cycle;
        ms.planes.clear();
        ms.planes.extend(cycle.iter().map(|q| planes(&q.0)));
        let cycle_planes = &ms.planes;
        let chord_ok = |i: usize, j: usize| cycle_planes[i] & cycle_planes[j] == 0;
        let tri_ok = |t: [usize; 3]| {
            let [a, b, c] = t.map(|i| DVec3::from(cycle[i].1));
            let n = (b - a).cross(c - a);
            n.length_squared() > 0.0 && n.dot(gsum) > 0.0
        };
        let mut out = std::mem::take(&mut sc.tri.out);
        let mut ok = sc.tri.run(cycle, &chord_ok, &tri_ok, &mut out);
        if let (true, Some(tol)) = (ok, bound) {
            // The dropped points: the piece's interior points, once each.
            ms.ids.clear();
            ms.ids.extend(
                ms.piece
                    .iter()
                    .flat_map(|&n| [0, 1, 2].map(|k| ms.tid[3 * n + k]))
                    .filter(|&p| ms.inside[p]),
            );
            ms.ids.sort_unstable();
            ms.ids.dedup();
            ms.inner.clear();
            ms.inner.extend(ms.ids.iter().map(|&p| ms.pts[p]));
            let tol2 = tol * tol;
            // The new triangles with their vertices in key order (the same bits for the
            // reversed triangle: sign inversion gives the same decision) and their bounding
            // boxes grown by the bound, which rule most of them out cheaply.
            ms.near.clear();
            ms.near.extend(out.iter().map(|t| {
                let mut v = t.map(|i| cycle[i]);
                v.sort_unstable_by_key(|p| p.0);
                let v = v.map(|p| p.1);
                let lo = [0, 1, 2].map(|a| v[0][a].min(v[1][a]).min(v[2][a]) - tol);
                let hi = [0, 1, 2].map(|a| v[0][a].max(v[1][a]).max(v[2][a]) + tol);
                (v, lo, hi)
            }));
            ok = ms.inner.iter().all(|q| {
                ms.near.iter().any(|(v, lo, hi)| {
                    (0..3).all(|a| lo[a] <= q.1[a] && q.1[a] <= hi[a])
                        && dist2_point_triangle(q.1, *v) <= tol2
                })
            });
        }
        if ok {
            let g = unit(gsum);
            for &n in &ms.piece {
                ms.drop[ms.idx[n]] = true;
            }
            ms.added.extend(out.iter().map(|t| Tri {
                ii,
                p: t.map(|i| cycle[i]),
                g,
            }));
        }
        sc.tri.out = out;
    }
    if ms.added.is_empty() {
        return false;
    }
    let drop = &ms.drop;
    let mut n = 0;
    tris.retain(|_| {
        n += 1;
        !drop[n - 1]
    });
    tris.append(&mut ms.added);
    true
}

/// The sum of the gradients of the triangles `ids` (in their order).
fn summed_gradient(tris: &[Tri], ids: impl Iterator<Item = usize>) -> DVec3 {
    ids.fold(DVec3::ZERO, |a, i| a + tris[i].g)
}

/// A necessary condition of [`reduce_group`]'s distance bound, checked before the sorts and
/// the triangulation (most groups that do not merge fail here: Chombo, 59 %): every interior
/// point of the triangles `idx` lies within `tol` of the slab, normal to their summed
/// gradient, that their other points span. A merge re-triangulates the whole surface over its
/// boundary points, which are among the other points, and the new triangles lie in their
/// convex hull, so in the slab. The margin covers the rounding of the heights and of the
/// distance test; a rejection only keeps a group's triangles, never breaks the surface.
fn within_slab(tris: &[Tri], idx: &[usize], interior: &impl Fn(&Key) -> bool, tol: f64) -> bool {
    let g = summed_gradient(tris, idx.iter().copied());
    if g.length_squared() == 0.0 {
        return true;
    }
    let d = unit(g);
    // Heights above the first point: the differences are exact for nearby points, so the
    // rounding stays that of the group's size, not of the coordinates.
    let o = DVec3::from(tris[idx[0]].p[0].1);
    let height = |q: &SP| d.dot(DVec3::from(q.1) - o);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &i in idx {
        for t in tris[i].p.iter().filter(|q| !interior(&q.0)).map(height) {
            lo = lo.min(t);
            hi = hi.max(t);
        }
    }
    let m = tol * (1.0 + 1e-6);
    idx.iter().all(|&i| {
        tris[i].p.iter().all(|q| {
            let t = height(q);
            !interior(&q.0) || (lo - m <= t && t <= hi + m)
        })
    })
}

#[cfg(test)]
mod reduction_tests {
    use super::*;
    use crate::iso::geometry::fitted_gradient;
    use crate::iso::polyhedra::{polyhedron, CUBE_FACES, TV};

    /// The six pyramids of a split cube (apex at the centre) cut by a plane: the reduced
    /// piece keeps its boundary on the cube faces, loses every point on an apex edge, and has
    /// `n − 2` triangles for a boundary of `n` points.
    #[test]
    fn split_cell_reduction_keeps_the_boundary() {
        let corner = |k: usize| [0, 1, 2].map(|a| 4 * ((k >> a) & 1) as i64);
        for (c, sign) in [(1.3, 1.0), (1.3, -1.0), (0.7, 1.0), (2.1, -1.0)] {
            let f = |p: [f64; 3]| sign * (0.9 * p[0] + 0.5 * p[1] + 0.3 * p[2] - 2.0 * c);
            let tv = |key: [i64; 3]| {
                let pos = key.map(|x| x as f64);
                TV {
                    key,
                    pos,
                    val: f(pos),
                }
            };
            let apex = tv([2; 3]);
            let mut tris = Vec::new();
            let mut sc = PolyScratch::default();
            for face in CUBE_FACES {
                let mut v = [apex; 5];
                for (j, &k) in face.iter().enumerate() {
                    v[j] = tv(corner(k));
                }
                let base = [0, 1, 2, 3];
                let side = |j: usize| [base[(j + 1) % 4], base[j], 4];
                let (s0, s1, s2, s3) = (side(0), side(1), side(2), side(3));
                let faces: [&[usize]; 5] = [&base, &s0, &s1, &s2, &s3];
                let g = fitted_gradient(&v);
                polyhedron(&v, &faces, &[0.0], &|_| g, &mut sc, &mut tris);
            }
            let boundary = super::group_tests::boundary;
            let before = boundary(&tris);
            let n_before = tris.len();
            reduce_split_cell(&mut tris, 0, [2; 3], [0; 3], [4; 3], &mut sc);
            assert_eq!(boundary(&tris), before, "c {c} sign {sign}");
            assert!(tris
                .iter()
                .all(|t| t.p.iter().all(|q| q.0.a != [2; 3] && q.0.b != [2; 3])));
            assert_eq!(
                tris.len() + 2,
                before.len(),
                "c {c}: {n_before} → {}",
                tris.len()
            );
            assert!(n_before > tris.len());
        }
    }
}

#[cfg(test)]
mod group_tests {
    use super::*;
    use crate::iso::geometry::trilinear_gradient;
    use crate::iso::polyhedra::{polyhedron, CUBE_FACES, TV};

    /// The marching cubes triangles of the `n`³ unit cubes (doubled keys, cube size 2) of
    /// field `f` at isovalue 0.
    fn cubes(n: i64, f: &dyn Fn([f64; 3]) -> f64, sc: &mut PolyScratch) -> Vec<Tri> {
        let mut tris = Vec::new();
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    let c: [TV; 8] = std::array::from_fn(|k| {
                        let key = [0, 1, 2].map(|a| 2 * ([x, y, z][a] + ((k >> a) & 1) as i64));
                        let pos = key.map(|v| v as f64 * 0.5);
                        TV {
                            key,
                            pos,
                            val: f(pos),
                        }
                    });
                    let grad = |p| trilinear_gradient(&c, p);
                    polyhedron(&c, &CUBE_FACES, &[0.0], &grad, sc, &mut tris);
                }
            }
        }
        tris
    }

    /// The directed edges used once (the boundary of a piece), sorted.
    pub(super) fn boundary(tris: &[Tri]) -> Vec<(Key, Key)> {
        let e: Vec<(Key, Key)> = tris
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t.p[k].0, t.p[(k + 1) % 3].0)))
            .collect();
        let mut b: Vec<(Key, Key)> = e
            .iter()
            .filter(|x| !e.contains(&(x.1, x.0)))
            .copied()
            .collect();
        b.sort_unstable();
        b
    }

    /// A plane through a 2³ and a 4³ group: the merged surface keeps the boundary on the
    /// group's faces, loses every crossing inside, and has `n − 2` triangles for `n`
    /// boundary points; all its triangles lie in the plane and face along the gradient.
    #[test]
    fn a_plane_merges_over_its_boundary() {
        for n in [2, 4] {
            // No sample on the isovalue (its crossings would sit a millionth off the plane).
            for (c, sign) in [(1.37, 1.0), (0.93, -1.0), (2.21, 1.0)] {
                let g = [0.9, 0.5, 0.3].map(|x| x * sign);
                let f = |p: [f64; 3]| g[0] * p[0] + g[1] * p[1] + g[2] * p[2] - sign * c;
                let mut sc = PolyScratch::default();
                let mut tris = cubes(n, &f, &mut sc);
                let before = boundary(&tris);
                let n_before = tris.len();
                let (lo, hi) = ([0; 3], [2 * n; 3]);
                let merged = reduce_group(&mut tris, 0, lo, hi, 1e-9, &mut sc);
                assert_eq!(boundary(&tris), before, "n {n} c {c}");
                assert!(tris
                    .iter()
                    .all(|t| t.p.iter().all(|q| in_box_face(&q.0, lo, hi))));
                assert_eq!(
                    tris.len() + 2,
                    before.len(),
                    "n {n} c {c}: {n_before} before"
                );
                assert!(merged && tris.len() < n_before);
                for t in &tris {
                    let [a, b, c] = t.p.map(|q| DVec3::from(q.1));
                    let g = DVec3::from(g);
                    let nrm = (b - a).cross(c - a);
                    let cosine = nrm.dot(g) / (nrm.length_squared() * g.length_squared()).sqrt();
                    assert!(cosine > 1.0 - 1e-9, "n {n} c {c}: {cosine}");
                }
            }
        }
    }

    /// A curved surface merges only as far as the distance bound allows: with a bound of 0
    /// nothing changes; with a generous one it merges, and every dropped crossing lies
    /// within it of the new triangles.
    #[test]
    fn a_curved_surface_respects_the_bound() {
        let f = |p: [f64; 3]| {
            ((p[0] + 0.3).powi(2) + (p[1] + 0.2).powi(2) + (p[2] + 0.1).powi(2)).sqrt() - 2.1
        };
        let mut sc = PolyScratch::default();
        let orig = cubes(2, &f, &mut sc);
        let (lo, hi) = ([0; 3], [4; 3]);
        // The crossings a merge drops: those inside the group, off its faces.
        let dropped: Vec<SP> = orig
            .iter()
            .flat_map(|t| t.p)
            .filter(|q| !in_box_face(&q.0, lo, hi))
            .collect();
        assert!(!dropped.is_empty());
        // The chords over the group miss the sphere (radius 2.1 cells) by more than 0.2 cells.
        for tol in [0.0, 0.2] {
            let mut tris = orig.clone();
            assert!(!reduce_group(&mut tris, 0, lo, hi, tol, &mut sc));
            assert_eq!(tris.len(), orig.len(), "tol {tol}");
        }
        for tol in [0.6, 2.0] {
            let mut tris = orig.clone();
            assert!(reduce_group(&mut tris, 0, lo, hi, tol, &mut sc));
            assert!(tris.len() < orig.len(), "tol {tol}");
            for q in &dropped {
                let d = tris
                    .iter()
                    .map(|t| dist2_point_triangle(q.1, t.p.map(|p| p.1)))
                    .fold(f64::INFINITY, f64::min);
                assert!(d <= tol * tol, "tol {tol}: {}", d.sqrt());
            }
        }
    }
}
