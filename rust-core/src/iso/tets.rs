//! Vertex data with trilinear interpolation (thesis 5.4.3.2–5.4.3.3): marching tetrahedra on
//! a conforming tetrahedral split of the leaf cells.
//!
//! Marching cubes on the leaf cells cracks at level boundaries (Fig. 5.11 (a), 5.12): the
//! coarse face approximates the isoline by one segment, the fine faces by several, and with
//! dangling nodes that are not dependent nodes the fine side may see a contour the coarse side
//! does not see at all. The thesis therefore replaces the coarse cells at level boundaries by
//! pyramids and tetrahedra that use the finer neighbours' vertices (the conforming split,
//! Fig. 5.13), which works for unrestricted hierarchies and non-dependent dangling nodes.
//! Here:
//!
//! * A *regular* leaf cell — no finer leaf touches it along a face or an edge — is split into
//!   the 6 tetrahedra around its main diagonal (Kuhn). This is a consistent case table by
//!   construction ("marching tetrahedra … generates triangulations with coinciding isocontours
//!   on common interfaces", 3.3.2): every face gets the diagonal from its low to its high
//!   corner, whichever cell it belongs to, so no face ambiguity (Fig. 3.6) arises and no
//!   asymptotic decider is needed. A modified cube table would be continuous too, but "not
//!   invariant under the sign inversion operation" (3.3.2); the tetrahedra are. The price: the
//!   surface is that of the piecewise *linear* interpolant on the tetrahedra, which agrees with
//!   the trilinear one at the lattice vertices and on the classification of every vertex, but
//!   may connect a face's ambiguous saddle the other way than the asymptotic decider would;
//!   and it has more triangles than marching cubes (up to 12 per cell; the crossing on the
//!   main diagonal, used by this cell only, is removed afterwards where safe, see
//!   [`reduce_star`]). Its corners may be
//!   dangling nodes of a coarser neighbour: that neighbour is split and uses them too.
//! * Every other leaf cell (a finer leaf touches a face, or only an edge — "necessary also for
//!   coarse cells that share only an edge with a refined cell") gets a new vertex at its
//!   centre with the trilinear interpolant's value there (the mean of its 8 corners), and one
//!   pyramid per face with that apex. The pyramid base is the face as the other side sees it:
//!   the finer neighbours' faces tiling it ([`segments`]), each triangulated over all lattice
//!   vertices on its edges, dangling ones included ([`triangulate`]); every base triangle plus
//!   the apex is a tetrahedron. A plain same-level face gets the same low–high diagonal as the
//!   Kuhn split, so pyramids and regular neighbours agree.
//!
//! Every lattice vertex has one value, whichever cell uses it: the raw sample of the finest
//! level among the leaf cells around it (from that level's lowest-id patch), i.e. dangling
//! nodes keep their own samples (5.3: the conforming split is what removes the cracks). The
//! tetrahedra form a conforming mesh on which the field is piecewise linear, so the marching
//! tetrahedra surface is watertight: every surface edge lies on a tetrahedron face shared by
//! exactly two tetrahedra (one on the domain boundary). Edge crossings are interpolated
//! linearly from the end with the smaller key, so both sides compute the same bits, kept a
//! millionth of the edge away from its ends ([`crossing`]), and a triangle is oriented so that
//! its normal points towards the tetrahedron's vertices above the value (along its gradient).
//! A sample equal to the isovalue counts as above, and its crossings lie next to it rather
//! than on it: the surface of the value lowered by an infinitesimal. That keeps the surface a
//! manifold where such a sample is a saddle of the interpolant (there `f = iso` itself is two
//! sheets crossing, which happens with data that jump between sibling patches, e.g. VTK's
//! HierarchicalBoxDataset at a sample value); on the sample, the sheets would share edges.
//! Under `f → −f, iso → −iso` the classification of every vertex not equal to the isovalue
//! flips, the crossings are the same numbers and the gradients flip exactly: the same surface
//! with the opposite orientation (the sign-inversion invariance of 3.3.2), up to the side on
//! which the surface passes samples equal to the isovalue.

use super::lattice::{segments, triangulate, FaceLoop, FacePt, Key, Loc, Positions, Rect};
use super::mesh::{cross, dot, sub, LocalMesh};
use crate::decompose::Block;
use crate::model::{Field, Hierarchy, IndexBox};
use crate::slice::hash::WeldMap;

/// A tetrahedron vertex: doubled finest-lattice key, position, value.
#[derive(Clone, Copy, Debug)]
struct TV {
    key: [i64; 3],
    pos: [f64; 3],
    val: f64,
}

/// Per work unit: reusable buffers.
#[derive(Default)]
pub(super) struct Scratch {
    lp: FaceLoop,
    buf: Vec<i64>,
    segs: Vec<Rect>,
    tris: Vec<[FacePt; 3]>,
    /// Levels around and values of the block-boundary lattice vertices met so far.
    cache: WeldMap<VKey, VInfo>,
    /// The triangles of the current cell.
    cell_tris: Vec<Tri>,
}

/// An oriented triangle of isovalue `ii` with the unit gradient of its tetrahedron.
#[derive(Clone, Copy, Debug)]
struct Tri {
    ii: usize,
    p: [(Key, [f64; 3]); 3],
    g: [f64; 3],
}

/// The work unit's block with its half-open finest-lattice box.
struct Own {
    block: Block,
    lo: [i64; 3],
    hi: [i64; 3],
}

/// Marks an octant outside the domain in [`VInfo::levels`].
const OUTSIDE: usize = usize::MAX;

/// A lattice vertex: the levels of the 8 leaf cells around it (octant `o` holds the cell
/// `vf − 1 + ((o >> a) & 1)` per axis) and its value.
#[derive(Clone, Copy, Debug)]
struct VInfo {
    levels: [usize; 8],
    val: f64,
}

/// A finest-lattice vertex as a map key, hashed one word per coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct VKey([i64; 3]);

impl std::hash::Hash for VKey {
    #[inline]
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        for x in self.0 {
            state.write_u64(x as u64);
        }
    }
}

pub(super) struct Tets<'a> {
    pub h: &'a Hierarchy,
    pub field: &'a Field,
    pub isos: &'a [f64],
    pub pos: Positions,
}

/// The 6 Kuhn tetrahedra of a cube as corner indices (bit `a` set: upper side on axis `a`):
/// the paths 0 → e_a → e_a + e_b → 7 for the permutations (a, b, c).
const KUHN: [[usize; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 1, 5, 7],
    [0, 2, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 4, 6, 7],
];

impl Tets<'_> {
    /// Sample of `patch` at vertex `v` of its level.
    #[inline]
    fn vertex_sample(&self, patch: usize, v: [i64; 3]) -> f64 {
        let cells = self.h.patch(patch).cells;
        let vb = IndexBox::new(cells.lo, cells.hi.map(|x| x + 1));
        self.field.data[patch].get(vb.linear_index(v))
    }

    /// The leaf levels around finest-lattice vertex `vf` and its value: the sample of the
    /// finest level among the leaf cells around it, from the lowest-id patch of that level
    /// there. A corner of a level-m leaf lies on the lattice of every level ≥ m, so that
    /// level holds a sample. NaN only if no cell around it is in the domain (never for a leaf
    /// cell's vertex).
    fn vertex_info(&self, loc: &mut Loc, own: &Own, vf: [i64; 3]) -> VInfo {
        let mut best: Option<(usize, usize)> = None;
        let mut levels = [OUTSIDE; 8];
        for (oct, lv) in levels.iter_mut().enumerate() {
            let c = [0, 1, 2].map(|a| vf[a] - 1 + ((oct >> a) & 1) as i64);
            // Octants in the unit's own block need no search.
            let found = if (0..3).all(|a| own.lo[a] <= c[a] && c[a] < own.hi[a]) {
                Some(own.block)
            } else {
                loc.locate(c)
            };
            if let Some(b) = found {
                *lv = b.level;
                let better = match best {
                    None => true,
                    Some((l, p)) => b.level > l || (b.level == l && b.patch < p),
                };
                if better {
                    best = Some((b.level, b.patch));
                }
            }
        }
        let val = match best {
            Some((l, p)) => {
                let s = loc.kd().scale(l);
                self.vertex_sample(p, [0, 1, 2].map(|a| vf[a].div_euclid(s[a])))
            }
            None => f64::NAN,
        };
        VInfo { levels, val }
    }

    /// [`Tets::vertex_info`] through the work unit's cache: a block-boundary vertex is shared
    /// by up to 8 cells of the unit.
    fn cached_info(
        &self,
        loc: &mut Loc,
        own: &Own,
        cache: &mut WeldMap<VKey, VInfo>,
        vf: [i64; 3],
    ) -> VInfo {
        if let Some(i) = cache.get(&VKey(vf)) {
            return *i;
        }
        let i = self.vertex_info(loc, own, vf);
        cache.insert(VKey(vf), i);
        i
    }

    /// The tetrahedra of the cells `sub` (⊆ block `b`), contoured.
    pub fn unit(
        &self,
        loc: &mut Loc,
        b: &Block,
        sub: &IndexBox,
        sc: &mut Scratch,
        out: &mut [LocalMesh],
    ) {
        let kd = loc.kd();
        let l = b.level;
        let s = kd.scale(l);
        let (lo, hi) = (b.cells.lo, b.cells.hi);
        let own = Own {
            block: *b,
            lo: [0, 1, 2].map(|a| lo[a] * s[a]),
            hi: [0, 1, 2].map(|a| (hi[a] + 1) * s[a]),
        };
        for ci in sub.cells() {
            // Strictly inside the block: all neighbours are this block's cells.
            let interior = (0..3).all(|a| ci[a] > lo[a] && ci[a] < hi[a]);
            let mut regular = true;
            let mut corners = [TV {
                key: [0; 3],
                pos: [0.0; 3],
                val: 0.0,
            }; 8];
            for (k, tv) in corners.iter_mut().enumerate() {
                let v = [0, 1, 2].map(|a| ci[a] + ((k >> a) & 1) as i64);
                let vf = [0, 1, 2].map(|a| v[a] * s[a]);
                // A vertex with lo < v ≤ hi is surrounded by this block's 8 cells only.
                let inside = interior || (0..3).all(|a| v[a] > lo[a] && v[a] <= hi[a]);
                let val = if inside {
                    self.vertex_sample(b.patch, v)
                } else {
                    let info = self.cached_info(loc, &own, &mut sc.cache, vf);
                    // The cell is octant `!k` of its corner k. A finer leaf in an octant
                    // sharing a face (1 bit differs) or an edge (2 bits) with it touches the
                    // cell along a face or edge: a level-l region with a finer leaf at its
                    // corner is refined entirely, so checking at the corners finds every such
                    // contact. Corner-only contacts (3 bits) leave the cell regular.
                    let this = !k & 7;
                    for (o, &lv) in info.levels.iter().enumerate() {
                        let d = (o ^ this).count_ones();
                        if (d == 1 || d == 2) && lv != OUTSIDE && lv > l {
                            regular = false;
                        }
                    }
                    info.val
                };
                let key = vf.map(|x| 2 * x);
                *tv = TV {
                    key,
                    pos: self.pos.at(key),
                    val,
                };
            }
            if regular {
                // No isovalue strictly between the corner classes: nothing in this cell.
                let (cmin, cmax) = corners
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |m, c| {
                        (m.0.min(c.val), m.1.max(c.val))
                    });
                if !self.isos.iter().any(|&iso| cmin < iso && cmax >= iso) {
                    continue;
                }
                sc.cell_tris.clear();
                for t in &KUHN {
                    self.tet(t.map(|i| corners[i]), &mut sc.cell_tris);
                }
                let centre = Key {
                    a: corners[0].key,
                    b: corners[7].key,
                };
                for ii in 0..self.isos.len() {
                    reduce_star(
                        &mut sc.cell_tris,
                        ii,
                        centre,
                        corners[0].key,
                        corners[7].key,
                    );
                }
                for t in sc.cell_tris.drain(..) {
                    out[t.ii].triangle(t.p, t.g, l);
                }
                continue;
            }
            // Split cell: apex at the centre with the trilinear interpolant's value.
            let apex_key = [0, 1, 2].map(|a| (2 * ci[a] + 1) * s[a]);
            let apex = TV {
                key: apex_key,
                pos: self.pos.at(apex_key),
                val: corners.iter().map(|c| c.val).sum::<f64>() / 8.0,
            };
            for a in 0..3 {
                let (u, v) = ((a + 1) % 3, (a + 2) % 3);
                for up in [false, true] {
                    let f = Rect {
                        a,
                        w: (ci[a] + up as i64) * s[a],
                        lo: [ci[u] * s[u], ci[v] * s[v]],
                        hi: [(ci[u] + 1) * s[u], (ci[v] + 1) * s[v]],
                    };
                    let side = if up { f.w } else { f.w - 1 };
                    let mut segs = std::mem::take(&mut sc.segs);
                    segments(loc, &f, side, l, &mut segs);
                    for r in &segs {
                        sc.lp.build(loc, r, &mut sc.buf);
                        sc.tris.clear();
                        triangulate(&sc.lp, &mut sc.tris);
                        let c00 = sc.lp.pts[sc.lp.corners[0]];
                        let c11 = sc.lp.pts[sc.lp.corners[2]];
                        let centre_key = [0, 1, 2].map(|d| c00[d] + c11[d]);
                        let mut centre_val = None;
                        for t in 0..sc.tris.len() {
                            let tri = sc.tris[t];
                            let mut tv = [apex; 3];
                            for (j, p) in tri.iter().enumerate() {
                                tv[j] = match *p {
                                    FacePt::Lattice(vf) => {
                                        let key = vf.map(|x| 2 * x);
                                        TV {
                                            key,
                                            pos: self.pos.at(key),
                                            val: self.cached_info(loc, &own, &mut sc.cache, vf).val,
                                        }
                                    }
                                    FacePt::Centre => {
                                        // Bilinear at the centre: the mean of the 4 corners,
                                        // the same from both sides of the face.
                                        let cv = match centre_val {
                                            Some(x) => x,
                                            None => {
                                                let mut acc = 0.0;
                                                for k in 0..4 {
                                                    let q = sc.lp.pts[sc.lp.corners[k]];
                                                    acc += self
                                                        .cached_info(loc, &own, &mut sc.cache, q)
                                                        .val;
                                                }
                                                centre_val = Some(acc / 4.0);
                                                acc / 4.0
                                            }
                                        };
                                        TV {
                                            key: centre_key,
                                            pos: self.pos.at(centre_key),
                                            val: cv,
                                        }
                                    }
                                };
                            }
                            sc.cell_tris.clear();
                            self.tet([apex, tv[0], tv[1], tv[2]], &mut sc.cell_tris);
                            for t in sc.cell_tris.drain(..) {
                                out[t.ii].triangle(t.p, t.g, l);
                            }
                        }
                    }
                    sc.segs = segs;
                }
            }
        }
    }

    /// Marching tetrahedra on one tetrahedron for every isovalue: `val ≥ iso` is inside.
    fn tet(&self, t: [TV; 4], out: &mut Vec<Tri>) {
        if t.iter().any(|v| !v.val.is_finite()) {
            return;
        }
        let mut grad: Option<[f64; 3]> = None;
        for (ii, &iso) in self.isos.iter().enumerate() {
            let mask = (0..4).fold(0u8, |m, i| m | (((t[i].val >= iso) as u8) << i));
            if mask == 0 || mask == 15 {
                continue;
            }
            let g = *grad.get_or_insert_with(|| gradient(&t));
            let ones = mask.count_ones();
            if ones == 1 || ones == 3 {
                // The lone vertex and the three edges from it.
                let lone_inside = ones == 1;
                let k = (0..4)
                    .find(|&i| ((mask >> i) & 1 == 1) == lone_inside)
                    .unwrap_or(0);
                let others: Vec<usize> = (0..4).filter(|&i| i != k).collect();
                let p = [0, 1, 2].map(|j| crossing(&t[k], &t[others[j]], iso));
                self.oriented(ii, p, g, &t, mask, out);
            } else {
                // Two inside (a, b), two outside (c, d): the quad ac, ad, bd, bc, split by
                // its shorter diagonal (a geometric choice, the same under sign inversion).
                let ins: Vec<usize> = (0..4).filter(|&i| (mask >> i) & 1 == 1).collect();
                let outs: Vec<usize> = (0..4).filter(|&i| (mask >> i) & 1 == 0).collect();
                let (a, b, c, d) = (ins[0], ins[1], outs[0], outs[1]);
                let q = [
                    crossing(&t[a], &t[c], iso),
                    crossing(&t[a], &t[d], iso),
                    crossing(&t[b], &t[d], iso),
                    crossing(&t[b], &t[c], iso),
                ];
                let d02 = len2(sub(q[0].1, q[2].1));
                let d13 = len2(sub(q[1].1, q[3].1));
                let use02 = d02 < d13 || (d02 == d13 && q[0].0.min(q[2].0) < q[1].0.min(q[3].0));
                if use02 {
                    self.oriented(ii, [q[0], q[1], q[2]], g, &t, mask, out);
                    self.oriented(ii, [q[0], q[2], q[3]], g, &t, mask, out);
                } else {
                    self.oriented(ii, [q[1], q[2], q[3]], g, &t, mask, out);
                    self.oriented(ii, [q[1], q[3], q[0]], g, &t, mask, out);
                }
            }
        }
    }

    /// Pushes triangle `p` of tetrahedron `t` (inside vertices: the bits of `mask`) oriented
    /// towards the inside. Its points lie strictly inside edges between the two classes (the
    /// crossing parameters are clamped away from the ends), so its plane strictly separates
    /// the inside vertices from the outside ones, and `Σ ±(vertex − p₀)` (+ inside, − outside)
    /// lies on the inside of it: a test that holds for the clamped crossings too, and for
    /// triangles far smaller than the tetrahedron. (The tetrahedron's gradient `g`, which
    /// agrees with it for unclamped crossings, is kept for the point normals.)
    fn oriented(
        &self,
        ii: usize,
        p: [(Key, [f64; 3]); 3],
        g: [f64; 3],
        t: &[TV; 4],
        mask: u8,
        out: &mut Vec<Tri>,
    ) {
        let n = cross(sub(p[1].1, p[0].1), sub(p[2].1, p[0].1));
        let gl = len2(g).sqrt();
        let gu = if gl > 0.0 { g.map(|x| x / gl) } else { g };
        let towards_inside = (0..4).fold([0.0; 3], |acc, i| {
            let d = sub(t[i].pos, p[0].1);
            let s = if (mask >> i) & 1 == 1 { 1.0 } else { -1.0 };
            [0, 1, 2].map(|k| acc[k] + s * d[k])
        });
        let p = if dot(n, towards_inside) < 0.0 {
            [p[0], p[2], p[1]]
        } else {
            p
        };
        out.push(Tri { ii, p, g: gu });
    }
}

#[inline]
fn len2(a: [f64; 3]) -> f64 {
    dot(a, a)
}

/// Triangle reduction (in the spirit of the compact cubes post-processing, 5.4.3.3): the
/// crossing on a regular cell's main diagonal is used by this cell's triangles only (the
/// diagonal is inside the cell), so it can be removed and its star re-triangulated as a fan
/// over its link polygon, which saves two triangles and leaves the cell's boundary — hence
/// the welding with the neighbours — unchanged. Only done where it is safe: the star is one
/// disc (its link one cycle), and from some link vertex (tried in key order, independent of
/// the orientation, so sign inversion still only flips the result) every fan triangle has
/// area and faces along the summed gradient, and no new edge lies in a cube face (where the
/// neighbour may have it) or already exists among the cell's other triangles. Otherwise the
/// star stays.
fn reduce_star(tris: &mut Vec<Tri>, ii: usize, centre: Key, lo: [i64; 3], hi: [i64; 3]) {
    let star: Vec<usize> = (0..tris.len())
        .filter(|&i| tris[i].ii == ii && tris[i].p.iter().any(|x| x.0 == centre))
        .collect();
    if star.len() < 3 {
        return;
    }
    // Link edges b → d of the star triangles (centre, b, d), orientation kept.
    let mut link = Vec::with_capacity(star.len());
    for &i in &star {
        let p = tris[i].p;
        let Some(k) = (0..3).find(|&k| p[k].0 == centre) else {
            return;
        };
        link.push((p[(k + 1) % 3], p[(k + 2) % 3]));
    }
    // One cycle through all of them.
    let mut poly = Vec::with_capacity(link.len());
    let mut cur = link[0].0;
    for _ in 0..link.len() {
        let mut next = link.iter().filter(|e| e.0 .0 == cur.0);
        let (Some(e), None) = (next.next(), next.next()) else {
            return;
        };
        poly.push(cur);
        cur = e.1;
    }
    if cur.0 != link[0].0 .0 {
        return;
    }
    let mut keys: Vec<Key> = poly.iter().map(|x| x.0).collect();
    keys.sort_unstable();
    keys.dedup();
    if keys.len() != poly.len() {
        return;
    }
    let gsum = star.iter().fold([0.0; 3], |a, &i| {
        let g = tris[i].g;
        [a[0] + g[0], a[1] + g[1], a[2] + g[2]]
    });
    let others: Vec<(Key, Key)> = (0..tris.len())
        .filter(|i| tris[*i].ii == ii && !star.contains(i))
        .flat_map(|i| {
            let p = tris[i].p;
            (0..3).map(move |k| {
                let (a, b) = (p[k].0, p[(k + 1) % 3].0);
                (a.min(b), a.max(b))
            })
        })
        .collect();
    let on_face = |p: Key, q: Key| {
        (0..3).any(|a| {
            [lo[a], hi[a]]
                .iter()
                .any(|&w| p.a[a] == w && p.b[a] == w && q.a[a] == w && q.b[a] == w)
        })
    };
    let n = poly.len();
    for apex_key in &keys {
        let Some(k) = poly.iter().position(|x| x.0 == *apex_key) else {
            continue;
        };
        let at = |j: usize| poly[(k + j) % n];
        let mut fan = Vec::with_capacity(n - 2);
        let mut ok = true;
        for j in 1..n - 1 {
            let t = [at(0), at(j), at(j + 1)];
            let nrm = cross(sub(t[1].1, t[0].1), sub(t[2].1, t[0].1));
            let e = [0, 1, 2]
                .map(|m| len2(sub(t[(m + 1) % 3].1, t[m].1)))
                .into_iter()
                .fold(0.0, f64::max);
            if !(len2(nrm) > 1e-18 * e * e && dot(nrm, gsum) > 0.0) {
                ok = false;
                break;
            }
            if j >= 2 {
                let (a, b) = (t[0].0, t[1].0);
                let chord = (a.min(b), a.max(b));
                if on_face(a, b) || others.contains(&chord) {
                    ok = false;
                    break;
                }
            }
            fan.push(t);
        }
        if !ok {
            continue;
        }
        let gl = len2(gsum).sqrt();
        let g = if gl > 0.0 { gsum.map(|x| x / gl) } else { gsum };
        let mut m = 0;
        tris.retain(|_| {
            m += 1;
            !star.contains(&(m - 1))
        });
        tris.extend(fan.into_iter().map(|p| Tri { ii, p, g }));
        return;
    }
}

/// How close to an end of its edge a crossing may lie, as a fraction of the edge: far enough
/// that crossings on different edges are different points in floating point (up to ~10⁹
/// finest cells from the origin), close enough not to matter (a millionth of a cell).
const T_MIN: f64 = 1.0 / (1u64 << 20) as f64;

/// The isovalue crossing on the edge between two vertices of different class, computed from
/// the end with the smaller key so that every tetrahedron sharing the edge gets the same bits,
/// and keyed by the edge. Its parameter is kept within `[T_MIN, 1 − T_MIN]`: an end equal to
/// the isovalue (which counts as above) gets a crossing next to it, not on it, so that the
/// crossings of its different edges stay different points. Placed on the sample itself they
/// would weld, and where the sample is a saddle of the interpolant — `f = iso` is then two
/// sheets crossing there, the data is degenerate — the sheets of the sectors below would
/// share the lattice edges between such samples (edges of four triangles). Kept apart, the
/// surface is that of the isovalue lowered by an infinitesimal (simulation of simplicity),
/// a manifold. The same clamp keeps a crossing that rounds onto an end (a value within an
/// ulp of the isovalue) off the crossings of the end's other edges (no collapsed triangle).
fn crossing(p: &TV, q: &TV, iso: f64) -> (Key, [f64; 3]) {
    let (a, b) = if p.key <= q.key { (p, q) } else { (q, p) };
    let t = ((iso - a.val) / (b.val - a.val)).clamp(T_MIN, 1.0 - T_MIN);
    let x = [0, 1, 2].map(|d| a.pos[d] + t * (b.pos[d] - a.pos[d]));
    (Key { a: a.key, b: b.key }, x)
}

/// Gradient of the linear interpolant on a tetrahedron (Cramer's rule). Negating the values
/// negates it exactly, which the sign-inversion invariance relies on.
fn gradient(t: &[TV; 4]) -> [f64; 3] {
    let e1 = sub(t[1].pos, t[0].pos);
    let e2 = sub(t[2].pos, t[0].pos);
    let e3 = sub(t[3].pos, t[0].pos);
    let d = [
        t[1].val - t[0].val,
        t[2].val - t[0].val,
        t[3].val - t[0].val,
    ];
    let (c23, c31, c12) = (cross(e2, e3), cross(e3, e1), cross(e1, e2));
    let det = dot(e1, c23);
    [0, 1, 2].map(|k| (d[0] * c23[k] + d[1] * c31[k] + d[2] * c12[k]) / det)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tv(key: [i64; 3], val: f64) -> TV {
        TV {
            key,
            pos: key.map(|k| k as f64 * 0.5),
            val,
        }
    }

    /// Every Kuhn tetrahedron face on a cube face uses that face's low–high diagonal, the one
    /// [`triangulate`] gives a plain quad: regular cells and pyramids agree.
    #[test]
    fn kuhn_faces_use_the_low_high_diagonal() {
        for t in &KUHN {
            for skip in 0..4 {
                let tri: Vec<usize> = (0..4).filter(|&i| i != skip).map(|i| t[i]).collect();
                for a in 0..3 {
                    for side in 0..2 {
                        if !tri.iter().all(|&c| (c >> a) & 1 == side) {
                            continue;
                        }
                        // On face (a, side); its diagonal joins the in-plane (0,0) and (1,1).
                        let mask = 7 & !(1 << a);
                        let low = side << a;
                        let high = low | mask;
                        assert!(
                            tri.contains(&low) && tri.contains(&high),
                            "tet {t:?} face {tri:?}"
                        );
                    }
                }
            }
        }
    }

    /// Directed edges used once among `tris` (the boundary of the cell's surface patch).
    fn boundary(tris: &[Tri]) -> Vec<(Key, Key)> {
        let mut e: Vec<(Key, Key)> = tris
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t.p[k].0, t.p[(k + 1) % 3].0)))
            .collect();
        let all = e.clone();
        e.retain(|(a, b)| !all.contains(&(*b, *a)));
        e.sort_unstable();
        e
    }

    #[test]
    fn main_diagonal_reduction_keeps_the_cell_boundary() {
        let job_isos = [0.0];
        let h = crate::synth::generate(&crate::synth::SynthParams::default()).unwrap();
        let field = &h.fields()[0];
        let job = Tets {
            h: &h,
            field,
            isos: &job_isos,
            pos: Positions {
                origin: [0.0; 3],
                half_h: [0.5; 3],
            },
        };
        let mut reduced = 0;
        // Planes and a saddle-ish function through the cube, sign-inverted too.
        for (c, sign) in [(1.4, 1.0), (1.4, -1.0), (1.1, 1.0), (1.7, 1.0), (0.9, -1.0)] {
            let corners: [TV; 8] = std::array::from_fn(|k| {
                let x = [0, 1, 2].map(|a| ((k >> a) & 1) as f64);
                let v = x[0] + 0.8 * x[1] + 1.1 * x[2] - c + 0.3 * x[0] * x[1];
                tv([0, 1, 2].map(|a| 2 * ((k >> a) & 1) as i64), sign * v)
            });
            let mut tris = Vec::new();
            for t in &KUHN {
                job.tet(t.map(|i| corners[i]), &mut tris);
            }
            let before = (tris.len(), boundary(&tris));
            let centre = Key {
                a: corners[0].key,
                b: corners[7].key,
            };
            reduce_star(&mut tris, 0, centre, corners[0].key, corners[7].key);
            assert_eq!(boundary(&tris), before.1, "c {c} sign {sign}");
            assert!(tris
                .iter()
                .all(|t| t.p.iter().all(|x| x.0 != centre) || tris.len() == before.0));
            if tris.len() < before.0 {
                assert_eq!(tris.len() + 2, before.0);
                reduced += 1;
            }
        }
        assert!(reduced >= 3, "reduced only {reduced} cells");
    }

    #[test]
    fn crossings_and_gradients_are_symmetric() {
        let a = tv([0, 0, 0], 0.25);
        let b = tv([2, 0, 0], 1.5);
        let (k1, p1) = crossing(&a, &b, 1.0);
        let (k2, p2) = crossing(&b, &a, 1.0);
        assert_eq!((k1, p1), (k2, p2));
        let na = tv(a.key, -a.val);
        let nb = tv(b.key, -b.val);
        assert_eq!(crossing(&na, &nb, -1.0), (k1, p1));
        // Exactly on a sample: keyed by the edge, next to the sample, not on it.
        let (k, p) = crossing(&a, &b, 1.5);
        assert_eq!(k, Key { a: a.key, b: b.key });
        assert!(p[0] < b.pos[0] && p[0] > b.pos[0] - 2.0 * T_MIN * (b.pos[0] - a.pos[0]));
        assert_eq!(
            crossing(&a, &b, 0.25).1[0],
            a.pos[0] + T_MIN * (b.pos[0] - a.pos[0])
        );
        let t = [
            tv([0, 0, 0], 0.1),
            tv([2, 0, 0], 0.7),
            tv([0, 2, 0], -0.3),
            tv([0, 0, 2], 0.9),
        ];
        let g = gradient(&t);
        assert!((g[0] - 0.6).abs() < 1e-12 && (g[1] + 0.4).abs() < 1e-12);
        let n = t.map(|v| tv(v.key, -v.val));
        assert_eq!(gradient(&n), g.map(|x| -x));
    }
}
