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

/// Reusable buffers for [`polyhedron`].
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
    let idx: Vec<usize> = (0..tris.len()).filter(|&i| tris[i].ii == ii).collect();
    if idx.len() < 2 {
        return;
    }
    // Pieces: triangles joined through shared interior points (union–find over idx).
    let mut parent: Vec<usize> = (0..idx.len()).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut at: Vec<(Key, usize)> = Vec::new();
    for (n, &i) in idx.iter().enumerate() {
        for q in &tris[i].p {
            if interior(&q.0) {
                at.push((q.0, n));
            }
        }
    }
    at.sort_unstable();
    for w in at.windows(2) {
        if w[0].0 == w[1].0 {
            let (a, b) = (root(&mut parent, w[0].1), root(&mut parent, w[1].1));
            parent[a.max(b)] = a.min(b);
        }
    }
    let on_face = |p: &Key, q: &Key| {
        (0..3).any(|a| {
            [lo[a], hi[a]]
                .iter()
                .any(|&w| p.a[a] == w && p.b[a] == w && q.a[a] == w && q.b[a] == w)
        })
    };
    let mut drop = vec![false; tris.len()];
    let mut added: Vec<Tri> = Vec::new();
    let roots: Vec<usize> = (0..idx.len()).map(|n| root(&mut parent, n)).collect();
    let mut done = vec![false; idx.len()];
    for r0 in 0..idx.len() {
        let r = roots[r0];
        if done[r] {
            continue;
        }
        done[r] = true;
        let piece: Vec<usize> = (0..idx.len())
            .filter(|&n| roots[n] == r)
            .map(|n| idx[n])
            .collect();
        if !piece
            .iter()
            .any(|&i| tris[i].p.iter().any(|q| interior(&q.0)))
        {
            continue;
        }
        // Directed edges, and the boundary: those whose reverse is not in the piece.
        let mut edges: Vec<(SP, SP)> = piece
            .iter()
            .flat_map(|&i| {
                let p = tris[i].p;
                (0..3).map(move |k| (p[k], p[(k + 1) % 3]))
            })
            .collect();
        edges.sort_unstable_by_key(|e| (e.0 .0, e.1 .0));
        let has = |a: &Key, b: &Key| {
            edges
                .binary_search_by_key(&(*a, *b), |e| (e.0 .0, e.1 .0))
                .is_ok()
        };
        let boundary: Vec<(SP, SP)> = edges
            .iter()
            .filter(|e| !has(&e.1 .0, &e.0 .0))
            .copied()
            .collect();
        if boundary.len() < 3 || boundary.iter().any(|e| interior(&e.0 .0)) {
            continue;
        }
        let mut verts: Vec<Key> = edges.iter().map(|e| e.0 .0).collect();
        verts.sort_unstable();
        verts.dedup();
        let undirected = (edges.len() + boundary.len()) / 2;
        if verts.len() + piece.len() != undirected + 1 {
            continue; // not a disc
        }
        // One cycle through every boundary edge (boundary is sorted by start key).
        let mut cycle: Vec<SP> = Vec::with_capacity(boundary.len());
        let mut cur = boundary[0].0;
        for _ in 0..boundary.len() {
            let k = boundary.partition_point(|e| e.0 .0 < cur.0);
            if k >= boundary.len()
                || boundary[k].0 .0 != cur.0
                || (k + 1 < boundary.len() && boundary[k + 1].0 .0 == cur.0)
            {
                cycle.clear();
                break;
            }
            cycle.push(cur);
            cur = boundary[k].1;
        }
        if cycle.len() != boundary.len() || cur.0 != boundary[0].0 .0 || cycle.len() > 64 {
            continue;
        }
        let gsum = piece.iter().fold([0.0; 3], |a, &i| {
            let g = tris[i].g;
            [a[0] + g[0], a[1] + g[1], a[2] + g[2]]
        });
        let chord_ok = |i: usize, j: usize| !on_face(&cycle[i].0, &cycle[j].0);
        let tri_ok = |t: [usize; 3]| {
            let p = t.map(|i| cycle[i].1);
            let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
            dot(n, n) > 0.0 && dot(n, gsum) > 0.0
        };
        let mut out = std::mem::take(&mut sc.tri.out);
        if sc.tri.run(&cycle, &chord_ok, &tri_ok, &mut out) {
            let g = unit(gsum);
            for &i in &piece {
                drop[i] = true;
            }
            added.extend(out.iter().map(|t| Tri {
                ii,
                p: t.map(|i| cycle[i]),
                g,
            }));
        }
        sc.tri.out = out;
    }
    let mut n = 0;
    tris.retain(|_| {
        n += 1;
        !drop[n - 1]
    });
    tris.extend(added);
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
    pub out: Vec<[usize; 3]>,
}

impl Triangulator {
    /// Triangles (indices into `pts`, in its orientation) into `out`; `false` (and `out`
    /// empty) if the restrictions leave none. `chord_ok(i, j)` and `tri_ok(t)` see indices
    /// into `pts`; `tri_ok` gets the triangle in `pts`' orientation.
    pub fn run(
        &mut self,
        pts: &[SP],
        chord_ok: &dyn Fn(usize, usize) -> bool,
        tri_ok: &dyn Fn([usize; 3]) -> bool,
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
        let s: Vec<usize> = (0..n)
            .map(|k| {
                if forward {
                    (m + k) % n
                } else {
                    (m + n - k) % n
                }
            })
            .collect();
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
        let mut stack = vec![(0, n - 1)];
        while let Some((i, j)) = stack.pop() {
            if j <= i + 1 {
                continue;
            }
            let k = self.split[i * n + j];
            out.push(orient([i, k, j]));
            stack.push((k, j));
            stack.push((i, k));
        }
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
            let boundary = |tris: &[Tri]| {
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
            };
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
