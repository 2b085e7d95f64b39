//! A leaf cell's triangles (thesis 5.4.3.2, Fig. 5.13): a regular cell contoured as a cube,
//! any other by the conforming split into pyramids and tetrahedra over its faces as the
//! finer neighbours see them, then reduced without its interior points (5.4.3.3).

use super::{Own, Scratch, SplitFaces, SplitParts, Trilinear};
use crate::iso::geometry::{fitted_gradient, trilinear_gradient};
use crate::iso::lattice::{segments, triangulate, FacePt, Loc, Rect};
use crate::iso::polyhedra::{polyhedron, CUBE_FACES, TV};
use crate::iso::reduce::reduce_split_cell;

/// Per octant `o` of a vertex, the octants that share a face (one index bit differs) or an
/// edge (two bits) with it: a finer leaf there touches the cell in octant `o` along a face or
/// an edge ([`Trilinear::cell`]).
const FACE_OR_EDGE: [u8; 8] = {
    let mut t = [0u8; 8];
    let mut o = 0;
    while o < 8 {
        let mut q = 0;
        while q < 8 {
            let d = ((o ^ q) as u8).count_ones();
            if d == 1 || d == 2 {
                t[o] |= 1 << q;
            }
            q += 1;
        }
        o += 1;
    }
    t
};

impl Trilinear<'_> {
    /// The triangles of leaf cell `ci` of the unit's block into `sc.cell_tris` (a split
    /// cell's already reduced with `self.reduce`).
    pub(super) fn cell(&self, loc: &mut Loc, own: &Own, ci: [i64; 3], sc: &mut Scratch) {
        sc.cell_tris.clear();
        let kd = loc.kd();
        let b = &own.block;
        let l = b.level;
        let s = kd.scale(l);
        // Corner values first: most cells have no crossing and need nothing else.
        let [nx, nxy] = sc.vstride;
        let d = [0, 1, 2].map(|a| (ci[a] - sc.vlo[a]) as usize);
        let base = d[0] + nx * d[1] + nxy * d[2];
        let mut vals = [0.0; 8];
        let mut regular = true;
        for (k, val) in vals.iter_mut().enumerate() {
            let i = base + (k & 1) + ((k >> 1) & 1) * nx + ((k >> 2) & 1) * nxy;
            *val = sc.vals[i];
            // The cell is octant `!k` of its corner k. A finer leaf in an octant sharing a
            // face or an edge with it touches the cell along a face or edge: a level-l region
            // with a finer leaf at its corner is refined entirely, so checking at the corners
            // finds every such contact. Corner-only contacts leave the cell regular.
            regular &= sc.finer[i] & FACE_OR_EDGE[!k & 7] == 0;
        }
        let (cmin, cmax) = vals
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |m, &v| {
                (m.0.min(v), m.1.max(v))
            });
        // A regular cell with no isovalue strictly between its corner classes has nothing.
        if regular && !self.isos.iter().any(|&iso| cmin < iso && cmax >= iso) {
            return;
        }
        let corners: [TV; 8] = std::array::from_fn(|k| {
            let key = [0, 1, 2].map(|a| 2 * (ci[a] + ((k >> a) & 1) as i64) * s[a]);
            TV {
                key,
                pos: self.pos.at_doubled(key),
                val: vals[k],
            }
        });
        if regular {
            let grad = |x| trilinear_gradient(&corners, x);
            polyhedron(
                &corners,
                &CUBE_FACES,
                self.isos,
                &grad,
                &mut sc.poly,
                &mut sc.cell_tris,
            );
            return;
        }
        // Split cell: apex at the centre with the trilinear interpolant's value.
        let apex_key = [0, 1, 2].map(|a| (2 * ci[a] + 1) * s[a]);
        let apex = TV {
            key: apex_key,
            pos: self.pos.at_doubled(apex_key),
            val: corners.iter().map(|c| c.val).sum::<f64>() / 8.0,
        };
        // Every value the split cell uses is one of its corners' values, a sample of a
        // finer leaf touching it at a vertex on the cell's closure (the only level-l
        // lattice points there are its corners; every other lattice point on it is a corner
        // of a finer leaf there, and takes the finest leaf's sample), or a mean of those
        // (face centres, the apex). So the samples of the finer blocks touching the cell,
        // over the vertices they share with its closure, bound them all. Skip the cell,
        // before any face walk, when no isovalue lies within that range: most split cells,
        // which cost far more than regular ones (a bound from the touching blocks' whole
        // ranges let 45–80 % of them through to a face walk that found no crossing, on the
        // shared data sets).
        let index = own.sub.linear_index(ci) as u32;
        let kept = own.kept.and_then(|m| m.get(&index));
        let bound = match kept {
            Some(p) => p.bound,
            None => {
                let (mut vmin, mut vmax) = (cmin, cmax);
                let cell_lo = [0, 1, 2].map(|a| ci[a] * s[a]);
                let cell_hi = [0, 1, 2].map(|a| (ci[a] + 1) * s[a]);
                kd.touching(cell_lo, cell_hi, self.max_level, &mut |_, b| {
                    if b.level > l {
                        let (lo, hi) = self.contact_range(b, kd.scale(b.level), cell_lo, cell_hi);
                        vmin = vmin.min(lo);
                        vmax = vmax.max(hi);
                    }
                });
                (vmin, vmax)
            }
        };
        if !self.isos.iter().any(|&iso| bound.0 < iso && bound.1 >= iso) {
            if own.keep && kept.is_none() {
                sc.split_new
                    .insert(index, SplitParts { bound, faces: None });
            }
            return;
        }
        let (vmin, vmax) = match kept.and_then(|p| p.faces.as_ref()) {
            Some(f) => {
                sc.pieces.clone_from(&f.pieces);
                sc.piece_pts.clone_from(&f.pts);
                sc.piece_tvs.clone_from(&f.tvs);
                f.range
            }
            None => {
                let range = self.split_faces(loc, own, ci, sc);
                if own.keep {
                    let faces = SplitFaces {
                        pieces: sc.pieces.clone(),
                        pts: sc.piece_pts.clone(),
                        tvs: sc.piece_tvs.clone(),
                        range,
                    };
                    sc.split_new.insert(
                        index,
                        SplitParts {
                            bound,
                            faces: Some(faces),
                        },
                    );
                }
                range
            }
        };
        // Every value the cell's pyramids and tetrahedra use is one of these or a mean of
        // them (face centres, the apex): no isovalue in range, no surface (most split
        // cells, which cost far more than regular ones to contour).
        if !self.isos.iter().any(|&iso| vmin < iso && vmax >= iso) {
            return;
        }
        self.split_cell(apex, &corners, sc);
    }

    /// Pass 1 of split cell `ci`: the pieces of its faces as the other side sees them, with
    /// the value of every lattice vertex on them, into `sc.pieces`, `sc.piece_pts` and
    /// `sc.piece_tvs`; the range of those values.
    fn split_faces(&self, loc: &mut Loc, own: &Own, ci: [i64; 3], sc: &mut Scratch) -> (f64, f64) {
        let l = own.block.level;
        let s = loc.kd().scale(l);
        sc.pieces.clear();
        sc.piece_pts.clear();
        sc.piece_tvs.clear();
        let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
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
                    let start = sc.piece_pts.len();
                    for q in &sc.lp.pts {
                        let key = q.map(|x| 2 * x);
                        let val = self.cached_info(loc, own, &mut sc.cache, *q).val;
                        vmin = vmin.min(val);
                        vmax = vmax.max(val);
                        sc.piece_pts.push(*q);
                        sc.piece_tvs.push(TV {
                            key,
                            pos: self.pos.at_doubled(key),
                            val,
                        });
                    }
                    sc.pieces
                        .push((up, start, sc.piece_pts.len(), sc.lp.corners));
                }
                sc.segs = segs;
            }
        }
        (vmin, vmax)
    }

    /// Pass 2 of a split cell (its faces' pieces in `sc`): a pyramid per plain quad piece to
    /// the apex, tetrahedra over the triangulation of any other, contoured into
    /// `sc.cell_tris`, then reduced.
    fn split_cell(&self, apex: TV, corners: &[TV; 8], sc: &mut Scratch) {
        for pi in 0..sc.pieces.len() {
            let (up, start, end, corners_at) = sc.pieces[pi];
            let tvs = &sc.piece_tvs[start..end];
            if end - start == 4 {
                // A plain quad base: one pyramid, its base contoured like the cube face
                // on the other side. Base walk counter-clockwise seen from outside the
                // cell: the loop's order (seen from +a) on the upper face, reversed on the
                // lower one.
                let v = [tvs[0], tvs[1], tvs[2], tvs[3], apex];
                let base: [usize; 4] = if up { [0, 1, 2, 3] } else { [0, 3, 2, 1] };
                let side = |j: usize| [base[(j + 1) % 4], base[j], 4];
                let (s0, s1, s2, s3) = (side(0), side(1), side(2), side(3));
                let faces: [&[usize]; 5] = [&base, &s0, &s1, &s2, &s3];
                let g = fitted_gradient(&v);
                polyhedron(
                    &v,
                    &faces,
                    self.isos,
                    &|_| g,
                    &mut sc.poly,
                    &mut sc.cell_tris,
                );
                continue;
            }
            sc.lp.pts.clear();
            sc.lp.pts.extend_from_slice(&sc.piece_pts[start..end]);
            sc.lp.corners = corners_at;
            sc.tris.clear();
            triangulate(&sc.lp, &mut sc.tris);
            let c00 = sc.lp.pts[corners_at[0]];
            let c11 = sc.lp.pts[corners_at[2]];
            let centre_key = [0, 1, 2].map(|d| c00[d] + c11[d]);
            // Bilinear at the centre: the mean of the 4 corners, the same from both sides
            // of the face.
            let centre = TV {
                key: centre_key,
                pos: self.pos.at_doubled(centre_key),
                val: corners_at.iter().map(|&k| tvs[k].val).sum::<f64>() / 4.0,
            };
            for t in 0..sc.tris.len() {
                let tv = sc.tris[t].map(|p| match p {
                    FacePt::Lattice(vf) => sc
                        .lp
                        .pts
                        .iter()
                        .position(|q| *q == vf)
                        .map_or(centre, |k| tvs[k]),
                    FacePt::Centre => centre,
                });
                self.tet([apex, tv[0], tv[1], tv[2]], &mut sc.cell_tris);
            }
        }
        let lo_key = corners[0].key;
        let hi_key = corners[7].key;
        for ii in (0..self.isos.len()).filter(|_| self.reduce) {
            reduce_split_cell(
                &mut sc.cell_tris,
                ii,
                apex.key,
                lo_key,
                hi_key,
                &mut sc.poly,
            );
        }
    }
}
