//! Contouring the cells of the trilinear path one by one: cubes, pyramids and tetrahedra
//! (thesis 3.3.2, 5.4.3.2, Fig. 5.14), and re-triangulating a split cell's surface patch
//! without its interior points (5.4.3.3).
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

use super::lattice::Key;
use super::mesh::{cross, dot, sub};
use crate::slice::hash::WeldMap;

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
    pub g: [f64; 3],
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
    tri: Triangulator,
    merge: MergeScratch,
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
                let p = t.map(|i| pts[i].1);
                let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
                dot(n, n) > 0.0 && dot(n, grad(centroid(t))) > 0.0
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
                g: unit(grad(centroid(t))),
            }));
            sc.tri.out = tris;
            sc.loop_pts = pts;
            sc.loop_faces = on;
        }
    }
}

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
/// orientation-dependent choice ([`Triangulator`]), so sign inversion still only flips it.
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
            let p = t.map(|i| cycle[i].1);
            let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            dot(n, n) > 0.0 && dot(n, gsum) > 0.0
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
fn summed_gradient(tris: &[Tri], ids: impl Iterator<Item = usize>) -> [f64; 3] {
    ids.fold([0.0; 3], |a, i| {
        let g = tris[i].g;
        [a[0] + g[0], a[1] + g[1], a[2] + g[2]]
    })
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
    if dot(g, g) == 0.0 {
        return true;
    }
    let d = unit(g);
    // Heights above the first point: the differences are exact for nearby points, so the
    // rounding stays that of the group's size, not of the coordinates.
    let o = tris[idx[0]].p[0].1;
    let height = |q: &SP| dot(d, sub(q.1, o));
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

/// The squared distance from `p` to the triangle `t` (closest point by Voronoi regions,
/// Ericson, Real-Time Collision Detection 5.1.5).
pub(super) fn dist2_point_triangle(p: [f64; 3], t: [[f64; 3]; 3]) -> f64 {
    let [a, b, c] = t;
    let d2 = |q: [f64; 3]| {
        let d = sub(p, q);
        dot(d, d)
    };
    let along = |o: [f64; 3], e: [f64; 3], s: f64| [0, 1, 2].map(|k| o[k] + s * e[k]);
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2_) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2_ <= 0.0 {
        return d2(a);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return d2(b);
    }
    let vc = d1 * d4 - d3 * d2_;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return d2(along(a, ab, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return d2(c);
    }
    let vb = d5 * d2_ - d1 * d6;
    if vb <= 0.0 && d2_ >= 0.0 && d6 <= 0.0 {
        return d2(along(a, ac, d2_ / (d2_ - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return d2(along(b, sub(c, b), w));
    }
    let den = va + vb + vc;
    if den == 0.0 || !den.is_finite() {
        // A triangle without area (never passed in): the nearest vertex.
        return d2(a).min(d2(b)).min(d2(c));
    }
    let (v, w) = (vb / den, vc / den);
    d2([0, 1, 2].map(|k| a[k] + v * ab[k] + w * ac[k]))
}

/// Whether a triangle has an area (its edges are not parallel in floating point).
pub(super) fn has_area(p: [[f64; 3]; 3]) -> bool {
    let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
    dot(n, n) > 0.0
}

/// The gradient of the trilinear interpolant of cube `c` (corners as in [`CUBE_FACES`]) at
/// `x`. Negating the values negates it exactly.
pub(super) fn trilinear_gradient(c: &[TV; 8], x: [f64; 3]) -> [f64; 3] {
    let h = [0, 1, 2].map(|a| c[7].pos[a] - c[0].pos[a]);
    let u = [0, 1, 2].map(|a| ((x[a] - c[0].pos[a]) / h[a]).clamp(0.0, 1.0));
    let w = |k: usize, a: usize| if (k >> a) & 1 == 1 { u[a] } else { 1.0 - u[a] };
    [0, 1, 2].map(|a| {
        let mut d = 0.0;
        for (k, ck) in c.iter().enumerate() {
            let s = if (k >> a) & 1 == 1 { 1.0 } else { -1.0 };
            let mut p = s * ck.val;
            for b in 0..3 {
                if b != a {
                    p *= w(k, b);
                }
            }
            d += p;
        }
        d / h[a]
    })
}

/// The least-squares linear gradient of the values at the vertices `v` (the linear part of
/// the best affine fit): `M g = Σ (v − v̄)(x − x̄)` with `M = Σ (x − x̄)(x − x̄)ᵀ`. Negating
/// the values negates it exactly.
pub(super) fn fitted_gradient(v: &[TV]) -> [f64; 3] {
    let n = v.len() as f64;
    let xm = v
        .iter()
        .fold([0.0; 3], |a, t| [0, 1, 2].map(|k| a[k] + t.pos[k] / n));
    let vm = v.iter().map(|t| t.val).sum::<f64>() / n;
    let mut m = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for t in v {
        let d = sub(t.pos, xm);
        for r in 0..3 {
            b[r] += (t.val - vm) * d[r];
            for c in 0..3 {
                m[r][c] += d[r] * d[c];
            }
        }
    }
    let det = dot(m[0], cross(m[1], m[2]));
    if det == 0.0 {
        return [0.0; 3];
    }
    // Cramer's rule: column k of M replaced by b.
    [0, 1, 2].map(|k| {
        let mut x = m;
        for r in 0..3 {
            x[r][k] = b[r];
        }
        dot(x[0], cross(x[1], x[2])) / det
    })
}

pub(super) fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = dot(v, v).sqrt();
    if l > 0.0 && l.is_finite() {
        v.map(|x| x / l)
    } else {
        [0.0; 3]
    }
}

/// The minimum-weight triangulation of a closed polygon of surface points (dynamic
/// programming over its chords, O(n³), for the small loops of one cell), restricted to
/// allowed chords and triangles and made independent of where and in which direction the
/// loop is listed: it runs on the loop rotated to its lowest key and walked towards the lower
/// of that vertex's neighbours, so a loop and its reverse (the surface under sign inversion)
/// get the same triangles. Weight: the squared chord lengths, then the order of the search.
#[derive(Default)]
pub(super) struct Triangulator {
    cost: Vec<f64>,
    split: Vec<usize>,
    /// The canonical walk and the reconstruction stack (reused: it runs once per loop).
    walk: Vec<usize>,
    stack: Vec<(usize, usize)>,
    pub out: Vec<[usize; 3]>,
}

impl Triangulator {
    /// Triangles (indices into `pts`, in its orientation) into `out`; `false` (and `out`
    /// empty) if the restrictions leave none. `chord_ok(i, j)` and `tri_ok(t)` see indices
    /// into `pts`; `tri_ok` gets the triangle in `pts`' orientation.
    pub fn run(
        &mut self,
        pts: &[SP],
        chord_ok: &impl Fn(usize, usize) -> bool,
        tri_ok: &impl Fn([usize; 3]) -> bool,
        out: &mut Vec<[usize; 3]>,
    ) -> bool {
        out.clear();
        let n = pts.len();
        if n < 3 {
            return false;
        }
        let m = (0..n).min_by_key(|&i| pts[i].0).unwrap_or(0);
        let forward = pts[(m + 1) % n].0 < pts[(m + n - 1) % n].0;
        // s[k]: index into pts of the k-th vertex of the canonical walk.
        let mut s = std::mem::take(&mut self.walk);
        s.clear();
        s.extend((0..n).map(|k| {
            if forward {
                (m + k) % n
            } else {
                (m + n - k) % n
            }
        }));
        let ok = self.run_walk(pts, &s, forward, chord_ok, tri_ok, out);
        self.walk = s;
        ok
    }

    /// [`Triangulator::run`] on the canonical walk `s` (`forward`: in `pts`' direction).
    fn run_walk(
        &mut self,
        pts: &[SP],
        s: &[usize],
        forward: bool,
        chord_ok: &impl Fn(usize, usize) -> bool,
        tri_ok: &impl Fn([usize; 3]) -> bool,
        out: &mut Vec<[usize; 3]>,
    ) -> bool {
        let n = s.len();
        let orient = |t: [usize; 3]| {
            let t = t.map(|k| s[k]);
            if forward {
                t
            } else {
                [t[0], t[2], t[1]]
            }
        };
        if n == 3 {
            let t = orient([0, 1, 2]);
            if tri_ok(t) {
                out.push(t);
                return true;
            }
            return false;
        }
        let d2 = |i: usize, j: usize| {
            let d = sub(pts[s[i]].1, pts[s[j]].1);
            dot(d, d)
        };
        let ok_chord =
            |i: usize, j: usize| j == i + 1 || (i == 0 && j == n - 1) || chord_ok(s[i], s[j]);
        self.cost.clear();
        self.cost.resize(n * n, f64::INFINITY);
        self.split.clear();
        self.split.resize(n * n, usize::MAX);
        for i in 0..n - 1 {
            self.cost[i * n + i + 1] = 0.0;
        }
        for len in 2..n {
            for i in 0..n - len {
                let j = i + len;
                if !ok_chord(i, j) {
                    continue;
                }
                let w = if len == n - 1 { 0.0 } else { d2(i, j) };
                let mut best = f64::INFINITY;
                let mut arg = usize::MAX;
                for k in i + 1..j {
                    let c = self.cost[i * n + k] + self.cost[k * n + j];
                    if c >= best || !tri_ok(orient([i, k, j])) {
                        continue;
                    }
                    best = c;
                    arg = k;
                }
                if arg != usize::MAX {
                    self.cost[i * n + j] = best + w;
                    self.split[i * n + j] = arg;
                }
            }
        }
        if self.split[n - 1] == usize::MAX {
            return false;
        }
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        stack.push((0, n - 1));
        while let Some((i, j)) = stack.pop() {
            if j <= i + 1 {
                continue;
            }
            let k = self.split[i * n + j];
            out.push(orient([i, k, j]));
            stack.push((k, j));
            stack.push((i, k));
        }
        self.stack = stack;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
            let p = f.iter().map(|&i| c[i].pos).collect::<Vec<_>>();
            let n = cross(sub(p[1], p[0]), sub(p[2], p[1]));
            let out = sub(p[0], [1.0; 3]);
            assert!(dot(n, out) > 0.0, "face {f:?}");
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
                let p = t.p.map(|q| q.1);
                let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
                assert!(dot(n, n) > 0.0);
                agree += dot(n, t.g);
                total += 1;
                folded += (dot(n, t.g) <= 0.0) as usize;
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

#[cfg(test)]
mod reduction_tests {
    use super::*;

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
                    let p = t.p.map(|q| q.1);
                    let nrm = cross(sub(p[1], p[0]), sub(p[2], p[0]));
                    let cosine = dot(nrm, g) / (dot(nrm, nrm) * dot(g, g)).sqrt();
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

    /// The closest-point distance against a dense sampling of the triangle.
    #[test]
    fn point_triangle_distance() {
        let t = [[0.0, 0.0, 0.0], [2.0, 0.5, 0.0], [0.3, 1.7, 0.4]];
        let m = 200;
        for p in [
            [0.5, 0.5, 1.0],
            [-1.0, -1.0, 0.0],
            [3.0, 0.2, -0.5],
            [0.1, 3.0, 0.9],
            [1.5, 1.5, 0.2],
            [1.0, -0.7, 0.3],
            [-0.8, 0.9, -0.2],
        ] {
            let mut best = f64::INFINITY;
            for i in 0..=m {
                for j in 0..=m - i {
                    let (u, v) = (i as f64 / m as f64, j as f64 / m as f64);
                    let q = [0, 1, 2]
                        .map(|k| t[0][k] + u * (t[1][k] - t[0][k]) + v * (t[2][k] - t[0][k]));
                    let d = sub(p, q);
                    best = best.min(dot(d, d));
                }
            }
            let d = dist2_point_triangle(p, t);
            assert!(
                d <= best + 1e-12 && best.sqrt() - d.sqrt() < 0.02,
                "{p:?}: {d} vs {best}"
            );
        }
    }
}
