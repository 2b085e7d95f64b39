//! Cell data with nearest-neighbour interpolation (thesis 5.4.3.1, Fig. 5.10): the isosurface
//! of a piecewise constant function is made of cell faces.
//!
//! "If two neighboring cells on the same level of resolution have associated data values
//! below and above the iso-value, a surface element with the shape of the common face is
//! generated. If the two cells belong to different levels of resolution, the smaller face
//! segment of the higher resolved cell is chosen." So every face is emitted by the finer of
//! its two cells (by the lower one on the same level), and the coarse cell's face is covered
//! exactly by its finer neighbours' faces. A value `v ≥ iso` counts as above, `v < iso` as
//! below, so equality is decided the same way on both sides of every face.
//!
//! A face whose edges carry corners of finer cells (the coarse side of a T-junction between
//! surface faces) is triangulated over all of them ([`triangulate`]), so no T-vertex remains.

use super::lattice::{triangulate, FaceLoop, FacePt, Key, Loc, Positions, Rect};
use super::mesh::LocalMesh;
use crate::decompose::Block;
use crate::model::{Field, Hierarchy, IndexBox};

/// Per work unit: reusable buffers.
#[derive(Default)]
pub(super) struct Scratch {
    lp: FaceLoop,
    buf: Vec<i64>,
    tris: Vec<[FacePt; 3]>,
}

pub(super) struct Faces<'a> {
    pub h: &'a Hierarchy,
    pub field: &'a Field,
    pub isos: &'a [f64],
    pub pos: Positions,
}

impl Faces<'_> {
    #[inline]
    fn value(&self, b: &Block, ci: [i64; 3]) -> f64 {
        let cells = self.h.patch(b.patch).cells;
        self.field.data[b.patch].get(cells.linear_index(ci))
    }

    /// The faces of the cells `sub` (⊆ block `b`) that these cells emit.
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
        for ci in sub.cells() {
            let vc = self.value(b, ci);
            // Strictly inside the block: the +a neighbours are this block's cells and no finer
            // cell touches the cell's edges, so a face is a plain quad.
            let interior = (0..3).all(|a| ci[a] > lo[a] && ci[a] < hi[a]);
            for a in 0..3 {
                for up in [true, false] {
                    let mut r = Rect {
                        a,
                        w: (ci[a] + up as i64) * s[a],
                        lo: [0; 2],
                        hi: [0; 2],
                    };
                    let (u, v) = r.uv();
                    r.lo = [ci[u] * s[u], ci[v] * s[v]];
                    r.hi = [(ci[u] + 1) * s[u], (ci[v] + 1) * s[v]];
                    let vn = if interior {
                        if !up {
                            continue;
                        }
                        let mut cn = ci;
                        cn[a] += 1;
                        self.value(b, cn)
                    } else {
                        let mut c = r.vertex(r.lo[0], r.lo[1]);
                        if !up {
                            c[a] -= 1;
                        }
                        let Some(nb) = loc.locate(c) else {
                            continue; // domain boundary
                        };
                        // The finer side emits; on one level, the lower cell.
                        if nb.level > l || (nb.level == l && !up) {
                            continue;
                        }
                        let sn = kd.scale(nb.level);
                        self.value(&nb, [0, 1, 2].map(|d| c[d].div_euclid(sn[d])))
                    };
                    let v_plus = if up { vn } else { vc };
                    let v_minus = if up { vc } else { vn };
                    let mut built = false;
                    for (ii, &iso) in self.isos.iter().enumerate() {
                        if (v_plus >= iso) == (v_minus >= iso) {
                            continue;
                        }
                        if !built {
                            if interior {
                                sc.lp.corners_only(&r);
                            } else {
                                sc.lp.build(loc, &r, &mut sc.buf);
                            }
                            sc.tris.clear();
                            triangulate(&sc.lp, &mut sc.tris);
                            built = true;
                        }
                        self.emit(&r, sc, v_plus >= iso, l, &mut out[ii]);
                    }
                }
            }
        }
    }

    /// The triangles of face `r`, facing `+a` if the `+a` side is the one ≥ iso.
    fn emit(&self, r: &Rect, sc: &Scratch, plus_above: bool, level: usize, out: &mut LocalMesh) {
        let c00 = sc.lp.pts[sc.lp.corners[0]];
        let c11 = sc.lp.pts[sc.lp.corners[2]];
        let mut n = [0.0; 3];
        n[r.a] = if plus_above { 1.0 } else { -1.0 };
        for t in &sc.tris {
            let pt = |p: FacePt| {
                let k = match p {
                    FacePt::Lattice(x) => x.map(|c| 2 * c),
                    FacePt::Centre => [0, 1, 2].map(|d| c00[d] + c11[d]),
                };
                (Key::point(k), self.pos.at(k))
            };
            let [p0, p1, p2] = t.map(pt);
            let tri = if plus_above {
                [p0, p1, p2]
            } else {
                [p0, p2, p1]
            };
            out.triangle(tri, n, level);
        }
    }
}
