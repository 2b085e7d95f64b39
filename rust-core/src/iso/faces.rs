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

use super::lattice::{triangulate, FaceLoop, FacePt, Key, Loc, Rect};
use super::mesh::{LatticeWeld, LocalMesh};
use crate::decompose::{Block, FinestLattice, KdNode, KdTree};
use crate::interp::canonical::vertex_box;
use crate::model::{Field, Hierarchy, IndexBox, Samples};
use glam::DVec3;

/// Per work unit: reusable buffers.
#[derive(Default)]
pub(super) struct Scratch {
    lp: FaceLoop,
    buf: Vec<i64>,
    tris: Vec<[FacePt; 3]>,
    /// Per cell of the unit: which of its faces cross (bit `2a` for `+a`, `2a + 1` for `−a`).
    flags: Vec<u8>,
    /// The weld ids of the current face's points.
    ids: Vec<(FacePt, u32)>,
    /// The leaf blocks around the unit, of its level or coarser, and whether finer leaves
    /// lie around it too (else no finer cell touches an edge of its faces: all are quads).
    near: Vec<Block>,
    finer_near: bool,
    /// The unit's neighbours across the block's sides, indexed `2a + up`.
    halo: [Halo; 6],
    /// Per isovalue the weld of the unit's cell corners (most points of its faces).
    weld: Vec<LatticeWeld>,
}

/// The cells just outside one side of a unit, one per cell of the unit's side (same level):
/// the sample and level of the leaf cell there, or `None` where finer cells (which emit the
/// faces themselves) or the domain boundary lie beyond. Filled per neighbouring block, so the
/// cells on a block's boundary need no point location per face.
#[derive(Default)]
struct Halo {
    cells: Vec<Option<(f64, usize)>>,
    /// The side's first cell on the in-plane axes `u = (a+1) % 3`, `v = (a+2) % 3`, and its
    /// extent along `u`.
    lo: [i64; 2],
    nu: usize,
}

impl Halo {
    #[inline]
    fn at(&self, cu: i64, cv: i64) -> Option<(f64, usize)> {
        self.cells[(cu - self.lo[0]) as usize + self.nu * (cv - self.lo[1]) as usize]
    }
}

pub(super) struct Faces<'a> {
    pub h: &'a Hierarchy,
    pub field: &'a Field,
    pub isos: &'a [f64],
    pub pos: FinestLattice,
    pub kd: &'a KdTree,
    pub max_level: usize,
}

/// A cell face to emit: its rectangle on the finest lattice, the samples on its `+a` side
/// (`v_plus`) and its `−a` side (`v_minus`), and the level of the cell it bounds.
struct Face {
    r: Rect,
    v_plus: f64,
    v_minus: f64,
    level: usize,
}

impl Faces<'_> {
    /// The faces of the cells `sub` (⊆ block `b`) that these cells emit, cell by cell in
    /// raster order (x fastest).
    pub fn unit(
        &self,
        loc: &mut Loc,
        b: &Block,
        sub: &IndexBox,
        sc: &mut Scratch,
        out: &mut [LocalMesh],
    ) {
        // The blocks beyond the unit's sides, from one query: cut at the unit's level, so
        // that finer leaves there (which emit the faces themselves) end the descent as their
        // refined level-l block, which is left out.
        let kd = self.kd;
        let l = b.level;
        let s = kd.scale(l);
        let refined_is_finer = l < self.max_level;
        sc.near.clear();
        sc.finer_near = false;
        kd.touching(
            [0, 1, 2].map(|d| (sub.lo[d] - 1) * s[d]),
            [0, 1, 2].map(|d| (sub.hi[d] + 2) * s[d]),
            l,
            &mut |id, nb| {
                if refined_is_finer && matches!(kd.nodes()[id as usize], KdNode::Refined { .. }) {
                    sc.finer_near = true;
                } else {
                    sc.near.push(*nb);
                }
            },
        );
        for a in 0..3 {
            for up in [false, true] {
                let on_side = if up {
                    sub.hi[a] == b.cells.hi[a]
                } else {
                    sub.lo[a] == b.cells.lo[a]
                };
                if on_side {
                    let halo = &mut sc.halo[2 * a + up as usize];
                    self.fill_halo(&sc.near, b, sub, a, up, halo);
                }
            }
        }
        match &self.field.data[b.patch] {
            Samples::F32(d) => self.unit_in(d, loc, b, sub, sc, out),
            Samples::F64(d) => self.unit_in(d, loc, b, sub, sc, out),
        }
    }

    /// The halo of `sub`'s side `(a, up)` on block `b`'s boundary, from the blocks `near`
    /// (of `b`'s level or coarser) around the unit. Cells are refined completely or not at
    /// all, so a neighbouring cell of the unit's level or coarser lies in one leaf block,
    /// whose boundary is aligned with the unit's level: those blocks give every entry exactly.
    fn fill_halo(
        &self,
        near: &[Block],
        b: &Block,
        sub: &IndexBox,
        a: usize,
        up: bool,
        halo: &mut Halo,
    ) {
        let l = b.level;
        let s = self.kd.scale(l);
        let (u, v) = ((a + 1) % 3, (a + 2) % 3);
        // The side's cells (inclusive), one layer outside the block.
        let (mut lo, mut hi) = (sub.lo, sub.hi);
        lo[a] = if up {
            b.cells.hi[a] + 1
        } else {
            b.cells.lo[a] - 1
        };
        hi[a] = lo[a];
        halo.lo = [lo[u], lo[v]];
        halo.nu = (hi[u] - lo[u] + 1) as usize;
        halo.cells.clear();
        halo.cells
            .resize(halo.nu * (hi[v] - lo[v] + 1) as usize, None);
        for nb in near {
            // The neighbour's cells in the unit's level: its scale is a multiple of `s`.
            let sn = self.kd.scale(nb.level);
            let k = [0, 1, 2].map(|d| sn[d] / s[d]);
            let olo = [0, 1, 2].map(|d| lo[d].max(nb.cells.lo[d] * k[d]));
            let ohi = [0, 1, 2].map(|d| hi[d].min((nb.cells.hi[d] + 1) * k[d] - 1));
            if (0..3).any(|d| olo[d] > ohi[d]) {
                continue; // not beyond this side
            }
            let cells = self.h.patch(nb.patch).cells;
            let data = &self.field.data[nb.patch];
            // The neighbour's cell under side cell (cu, cv) steps by one every k[u] (k[v])
            // side cells: counted, not divided, per cell.
            let shape = cells.shape();
            let step_u = [1, shape[0], shape[0] * shape[1]][u] as usize;
            let mut c0 = [0; 3];
            c0[a] = lo[a];
            c0[u] = olo[u];
            for cv in olo[v]..=ohi[v] {
                c0[v] = cv;
                let nc = [0, 1, 2].map(|d| c0[d].div_euclid(k[d]));
                let mut i = cells.linear_index(nc);
                let mut left = k[u] - olo[u].rem_euclid(k[u]);
                let row = halo.nu * (cv - halo.lo[1]) as usize;
                let slots = &mut halo.cells
                    [row + (olo[u] - halo.lo[0]) as usize..=row + (ohi[u] - halo.lo[0]) as usize];
                for slot in slots {
                    *slot = Some((data.get(i), nb.level));
                    left -= 1;
                    if left == 0 {
                        i += step_u;
                        left = k[u];
                    }
                }
            }
        }
    }

    /// [`Self::unit`] on the patch's samples `d`, monomorphised per precision, in two passes.
    /// First the faces that cross an isovalue are flagged per cell (bit `2a` for `+a`,
    /// `2a + 1` for `−a`): a neighbour in the block is read at a fixed stride, row by row
    /// without branches, one across the block's boundary from the halo. Then the flagged
    /// faces are emitted cell by cell in raster order (x fastest), each cell's in the order
    /// `+x, −x, +y, −y, +z, −z`.
    fn unit_in<T: Copy + Into<f64>>(
        &self,
        d: &[T],
        loc: &mut Loc,
        b: &Block,
        sub: &IndexBox,
        sc: &mut Scratch,
        out: &mut [LocalMesh],
    ) {
        let l = b.level;
        let cells = self.h.patch(b.patch).cells;
        let nx = cells.extent(0) as usize;
        let stride = [1, nx, nx * cells.extent(1) as usize];
        let (lo, hi) = (b.cells.lo, b.cells.hi);
        let ext = [0, 1, 2].map(|a| sub.extent(a) as usize);
        sc.weld.resize_with(self.isos.len(), LatticeWeld::default);
        for w in &mut sc.weld {
            w.start(vertex_box(sub));
        }
        let mut flags = std::mem::take(&mut sc.flags);
        flags.clear();
        flags.resize(ext[0] * ext[1] * ext[2], 0);
        // Faces to neighbours in the block (the `−a` ones are the lower cells' `+a` faces).
        let nx_in = (sub.hi[0].min(hi[0] - 1) - sub.lo[0] + 1).max(0) as usize;
        for z in sub.lo[2]..=sub.hi[2] {
            for y in sub.lo[1]..=sub.hi[1] {
                let i = cells.linear_index([sub.lo[0], y, z]);
                let k = sub.linear_index([sub.lo[0], y, z]);
                let f = &mut flags[k..k + ext[0]];
                self.mark(&mut f[..nx_in], &d[i..], &d[i + 1..], 0);
                if y < hi[1] {
                    self.mark(f, &d[i..], &d[i + stride[1]..], 2);
                }
                if z < hi[2] {
                    self.mark(f, &d[i..], &d[i + stride[2]..], 4);
                }
            }
        }
        // Faces across the block's sides: the finer side emits (no entry), on one level the
        // lower cell.
        for a in 0..3 {
            let (u, v) = ((a + 1) % 3, (a + 2) % 3);
            for up in [true, false] {
                let w = if up { hi[a] } else { lo[a] };
                if (up && sub.hi[a] != w) || (!up && sub.lo[a] != w) {
                    continue;
                }
                let halo = &sc.halo[2 * a + usize::from(up)];
                for cv in sub.lo[v]..=sub.hi[v] {
                    for cu in sub.lo[u]..=sub.hi[u] {
                        let mut c = [0; 3];
                        c[a] = w;
                        c[u] = cu;
                        c[v] = cv;
                        if let Some((vn, nl)) = halo.at(cu, cv) {
                            if (up || nl < l) && self.crosses(d[cells.linear_index(c)].into(), vn) {
                                flags[sub.linear_index(c)] |= 1 << (2 * a + usize::from(!up));
                            }
                        }
                    }
                }
            }
        }
        for (k, &f) in flags.iter().enumerate() {
            if f == 0 {
                continue;
            }
            let ci = [
                sub.lo[0] + (k % ext[0]) as i64,
                sub.lo[1] + ((k / ext[0]) % ext[1]) as i64,
                sub.lo[2] + (k / (ext[0] * ext[1])) as i64,
            ];
            let i = cells.linear_index(ci);
            let vc: f64 = d[i].into();
            // No finer cell touches the edges of a cell strictly inside the block (or of any
            // cell of a unit without finer leaves around it), so its faces are plain quads.
            let plain = !sc.finer_near || (0..3).all(|a| lo[a] < ci[a] && ci[a] < hi[a]);
            for a in 0..3 {
                let (u, v) = ((a + 1) % 3, (a + 2) % 3);
                for up in [true, false] {
                    if f & (1 << (2 * a + usize::from(!up))) == 0 {
                        continue;
                    }
                    let vn = if up && ci[a] < hi[a] {
                        d[i + stride[a]].into()
                    } else {
                        match sc.halo[2 * a + usize::from(up)].at(ci[u], ci[v]) {
                            Some((vn, _)) => vn,
                            None => continue, // flagged only with an entry
                        }
                    };
                    let (v_plus, v_minus) = if up { (vn, vc) } else { (vc, vn) };
                    let face = Face {
                        r: self.face(l, ci, a, up),
                        v_plus,
                        v_minus,
                        level: l,
                    };
                    if plain {
                        // The face's corner c00 on the unit's level: cell ci's, shifted up.
                        let mut c00 = ci;
                        c00[a] += i64::from(up);
                        self.emit_quad(&face, c00, &mut sc.weld, out);
                    } else {
                        sc.lp.build(loc, &face.r, &mut sc.buf);
                        self.emit_face(&face, sc, out);
                    }
                }
            }
        }
        sc.flags = flags;
    }

    /// Sets bit `bit` of `f[j]` where samples `c[j]` and `n[j]` lie on different sides of an
    /// isovalue (one `≥ iso`, the other `< iso`), for every `j < f.len()`. Branch-free, so
    /// that it vectorises.
    fn mark<T: Copy + Into<f64>>(&self, f: &mut [u8], c: &[T], n: &[T], bit: u8) {
        let m = f.len();
        let (c, n) = (&c[..m], &n[..m]);
        for &iso in self.isos {
            for ((f, &c), &n) in f.iter_mut().zip(c).zip(n) {
                *f |= u8::from((c.into() >= iso) != (n.into() >= iso)) << bit;
            }
        }
    }

    /// Whether some isovalue lies between two samples (one `≥ iso`, the other `< iso`).
    #[inline]
    fn crosses(&self, v: f64, w: f64) -> bool {
        let (lo, hi) = if v < w { (v, w) } else { (w, v) };
        self.isos.iter().any(|&iso| lo < iso && iso <= hi)
    }

    /// The face of cell `ci` (level `level`) normal to `a`, on its `+a` side if `up`.
    fn face(&self, level: usize, ci: [i64; 3], a: usize, up: bool) -> Rect {
        let s = self.kd.scale(level);
        let mut r = Rect {
            a,
            w: (ci[a] + up as i64) * s[a],
            lo: [0; 2],
            hi: [0; 2],
        };
        let (u, v) = r.uv();
        r.lo = [ci[u] * s[u], ci[v] * s[v]];
        r.hi = [(ci[u] + 1) * s[u], (ci[v] + 1) * s[v]];
        r
    }

    /// [`Self::emit_face`] of a face without points inside its edges, a plain quad: the two
    /// triangles [`triangulate`] gives it (the fan from `c00`), its points added in the order
    /// those triangles first use them, without the face loop.
    fn emit_quad(
        &self,
        face: &Face,
        c00: [i64; 3],
        weld: &mut [LatticeWeld],
        out: &mut [LocalMesh],
    ) {
        let Face {
            ref r,
            v_plus,
            v_minus,
            level,
        } = *face;
        // The corners c00, c10, c11, c01 on the unit's level, and their keys.
        let (u, v) = r.uv();
        let corner = |du: i64, dv: i64| {
            let mut c = c00;
            c[u] += du;
            c[v] += dv;
            c
        };
        let corners = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
        let s = self.kd.scale(level);
        let keys = corners.map(|c| [0, 1, 2].map(|d| 2 * c[d] * s[d]));
        for (ii, &iso) in self.isos.iter().enumerate() {
            let plus_above = v_plus >= iso;
            if plus_above == (v_minus >= iso) {
                continue;
            }
            let mesh = &mut out[ii];
            let mut n = DVec3::ZERO;
            n[r.a] = if plus_above { 1.0 } else { -1.0 };
            let (order, tris) = if plus_above {
                ([0, 1, 2, 3], [[0, 1, 2], [0, 2, 3]])
            } else {
                ([0, 2, 1, 3], [[0, 2, 1], [0, 3, 2]])
            };
            let w = &mut weld[ii];
            let mut ids = [0u32; 4];
            for j in order {
                let slot = w.slot(corners[j]);
                ids[j] =
                    mesh.lattice_point(w, slot, Key::point(keys[j]), self.pos.at_doubled(keys[j]));
            }
            for t in tris {
                mesh.triangle_of(t.map(|j| ids[j]), n, level);
            }
        }
    }

    /// Triangulates `face` (its boundary in `sc.lp`) and emits it for every isovalue between
    /// the samples on its `+a` side (`v_plus`) and its `−a` side (`v_minus`).
    fn emit_face(&self, face: &Face, sc: &mut Scratch, out: &mut [LocalMesh]) {
        let Face {
            ref r,
            v_plus,
            v_minus,
            level,
        } = *face;
        sc.tris.clear();
        triangulate(&sc.lp, &mut sc.tris);
        for (ii, &iso) in self.isos.iter().enumerate() {
            if (v_plus >= iso) != (v_minus >= iso) {
                self.emit(r, sc, ii, v_plus >= iso, level, &mut out[ii]);
            }
        }
    }

    /// The triangles of face `r`, facing `+a` if the `+a` side is the one ≥ iso.
    fn emit(
        &self,
        r: &Rect,
        sc: &mut Scratch,
        ii: usize,
        plus_above: bool,
        level: usize,
        out: &mut LocalMesh,
    ) {
        let s = self.kd.scale(level);
        let c00 = sc.lp.pts[sc.lp.corners[0]];
        let c11 = sc.lp.pts[sc.lp.corners[2]];
        let mut n = DVec3::ZERO;
        n[r.a] = if plus_above { 1.0 } else { -1.0 };
        // A face's points recur in its triangles: their ids are looked up in the unit's weld
        // once per face, in the order the triangles first use them.
        sc.ids.clear();
        for t in &sc.tris {
            let t = if plus_above { *t } else { [t[0], t[2], t[1]] };
            let ids = t.map(|p| {
                if let Some(&(_, id)) = sc.ids.iter().find(|(q, _)| *q == p) {
                    return id;
                }
                let id = match p {
                    // A corner of the unit's level goes to the lattice weld, like a quad's.
                    FacePt::Lattice(x) if (0..3).all(|d| x[d] % s[d] == 0) => {
                        let k = x.map(|c| 2 * c);
                        let w = &mut sc.weld[ii];
                        let slot = w.slot([0, 1, 2].map(|d| x[d] / s[d]));
                        out.lattice_point(w, slot, Key::point(k), self.pos.at_doubled(k))
                    }
                    FacePt::Lattice(x) => {
                        let k = x.map(|c| 2 * c);
                        out.point(Key::point(k), self.pos.at_doubled(k))
                    }
                    FacePt::Centre => {
                        let k = [0, 1, 2].map(|d| c00[d] + c11[d]);
                        out.point(Key::point(k), self.pos.at_doubled(k))
                    }
                };
                sc.ids.push((p, id));
                id
            });
            out.triangle_of(ids, n, level);
        }
    }
}
