//! Vertex data with trilinear interpolation (thesis 5.4.3.2–5.4.3.3): marching cubes on the
//! regular leaf cells, and a conforming split into pyramids and tetrahedra of the cells at
//! level boundaries.
//!
//! Marching cubes on every leaf cell cracks at level boundaries (Fig. 5.11 (a), 5.12): the
//! coarse face approximates the isoline by one segment, the fine faces by several, and with
//! dangling nodes that are not dependent nodes the fine side may see a contour the coarse side
//! does not see at all. The thesis therefore replaces the coarse cells at level boundaries by
//! pyramids and tetrahedra that use the finer neighbours' vertices (the conforming split,
//! Fig. 5.13), which works for unrestricted hierarchies and non-dependent dangling nodes.
//! Here:
//!
//! * A *regular* leaf cell — no finer leaf touches it along a face or an edge — is contoured
//!   as a cube ([`polyhedron`]: marching cubes with the asymptotic decider on ambiguous
//!   faces). Its corners may be dangling nodes of a coarser neighbour: that neighbour is split
//!   and uses them too.
//! * Every other leaf cell (a finer leaf touches a face, or only an edge — "necessary also for
//!   coarse cells that share only an edge with a refined cell") gets a new vertex at its
//!   centre with the trilinear interpolant's value there (the mean of its 8 corners), and a
//!   pyramid per face with that apex (Fig. 5.13). The pyramid base is the face as the other
//!   side sees it: the finer neighbours' faces tiling it ([`segments`]). A base with no
//!   lattice vertex inside its edges is a plain quad, contoured with the same face rule as the
//!   cube on the other side (so the two agree); any other base is triangulated over all
//!   lattice vertices on its edges, dangling ones included ([`triangulate`]), and every base
//!   triangle plus the apex is a tetrahedron (the cells on the other side are split too and
//!   triangulate it the same way). The split cell's surface is then re-triangulated without
//!   the points inside the cell ([`reduce_split_cell`]).
//! * With the same switch, the surface of aligned groups of cells (4³ in one work unit, or
//!   where that fails its 2³ subgroups; split cells included, after their own reduction) is
//!   merged over the groups' faces where it stays close to the trilinear isosurface
//!   ([`Trilinear::group`], [`reduce_group`]: compact cubes, Fig. 5.15 right).
//!
//! Every lattice vertex has one value, whichever cell uses it: the raw sample of the finest
//! level among the leaf cells around it (from that level's lowest-id patch), i.e. dangling
//! nodes keep their own samples (5.3: the conforming split is what removes the cracks). The
//! cells form a conforming complex whose faces carry one set of isolines each, so the surface
//! is watertight: every surface edge on a cell face is used by the two cells sharing the face
//! (one on the domain boundary). Edge crossings are interpolated linearly from the end with
//! the smaller key, so both sides compute the same bits, and kept a millionth of the edge away
//! from its ends ([`crossing`]). A sample equal to the isovalue counts as above, and its
//! crossings lie next to it rather than on it: the surface of the value lowered by an
//! infinitesimal. That keeps the surface a manifold where such a sample is a saddle of the
//! interpolant (there `f = iso` itself is two sheets crossing, which happens with data that
//! jump between sibling patches, e.g. VTK's HierarchicalBoxDataset at a sample value); on the
//! sample, the sheets would share edges. Under `f → −f, iso → −iso` the classification of
//! every vertex not equal to the isovalue flips, the crossings are the same numbers, the
//! decider picks the same pairings and the gradients flip exactly: the same surface with the
//! opposite orientation (the sign-inversion invariance of 3.3.2), up to the side on which the
//! surface passes samples equal to the isovalue.

use super::lattice::{segments, triangulate, FaceLoop, FacePt, Loc, Positions, Rect};
use super::mesh::{cross, dot, sub, LocalMesh};
use super::polyhedra::{
    crossing, fitted_gradient, polyhedron, reduce_group, reduce_split_cell, trilinear_gradient,
    PolyScratch, Tri, CUBE_FACES, SP, TV,
};
use crate::decompose::{Block, KdTree};
use crate::interp::canonical::vertex_box;
use crate::model::{Field, Hierarchy, IndexBox};
use crate::slice::hash::WeldMap;

/// Per work unit: reusable buffers.
#[derive(Default)]
pub(super) struct Scratch {
    lp: FaceLoop,
    buf: Vec<i64>,
    segs: Vec<Rect>,
    tris: Vec<[FacePt; 3]>,
    /// Levels around and values of the lattice points on split cells' faces met so far (by
    /// this thread: results only, so reuse across units changes nothing).
    cache: WeldMap<VKey, VInfo>,
    /// The leaf blocks around the current unit, and the leaves just outside each side of its
    /// block that it reaches, indexed `2a + up` ([`Trilinear::fill_sides`]).
    near: Vec<Block>,
    sides: [Side; 6],
    /// The current unit's lattice vertices (its cells' corners, x fastest from `vlo` with
    /// strides 1, `vstride[0]`, `vstride[1]`): value, and the octants around each that hold a
    /// finer leaf ([`Trilinear::corners`]).
    vlo: [i64; 3],
    vstride: [usize; 2],
    vals: Vec<f64>,
    finer: Vec<u8>,
    /// The triangles of the current cell.
    cell_tris: Vec<Tri>,
    /// The current top group's cell triangles, cells in the groups' octant order, so that
    /// every subgroup's are a contiguous range; the subgroups as a tree; and the triangles
    /// of one isovalue being merged ([`Trilinear::group`]).
    raw: Vec<Tri>,
    nodes: Vec<GroupNode>,
    todo: Vec<usize>,
    merging: Vec<Tri>,
    /// A split cell's face pieces (upper face, range in `piece_pts`, loop corners), their
    /// lattice vertices and those as cell vertices.
    pieces: Vec<(bool, usize, usize, [usize; 4])>,
    piece_pts: Vec<[i64; 3]>,
    piece_tvs: Vec<TV>,
    poly: PolyScratch,
    /// The split-cell parts the current unit computed for its [`UnitVertices`].
    split_new: SplitMap,
}

/// Depth of the hierarchy of merge groups (5.4.3.3, compact cubes): groups of 4³ cells
/// (whose interior planes hold more than half of its lattice edges), subgroups of 2³ (the
/// smallest with interior crossings to drop, on the 6 lattice edges at its centre).
const GROUP_DEPTH: usize = 2;
/// Cells per axis of a top merge group.
const GROUP: i64 = 1 << GROUP_DEPTH;

/// How far (in cells of the group's level, along its shortest axis) a crossing dropped by the
/// group merge may lie from the new triangles: a tenth of a cell, about the deviation of the
/// marching cubes surface itself from the trilinear isosurface in a cell with a curvature
/// radius of a few cells, and invisible at the cell size (a plane, or a surface bent by
/// less than that over the group, merges; a sphere of radius below ~5 cells does not).
const MERGE_TOL: f64 = 0.1;

/// The work unit's block with its half-open finest-lattice box, and the unit's cells with
/// the split-cell parts a [`super::ContourCache`] kept for them (and whether to record new
/// ones).
struct Own<'k> {
    block: Block,
    lo: [i64; 3],
    hi: [i64; 3],
    sub: IndexBox,
    kept: Option<&'k SplitMap>,
    keep: bool,
}

/// A merge group ([`Trilinear::group`]): its cells, its depth (cells per axis at most
/// `2^depth`), its cells' triangles `raw[start..end]` and its subgroups
/// `nodes[first..first + children]`.
#[derive(Clone, Copy, Debug)]
struct GroupNode {
    gbox: IndexBox,
    depth: usize,
    start: usize,
    end: usize,
    first: usize,
    children: usize,
}

/// Marks an octant outside the domain in [`VInfo::levels`].
const OUTSIDE: u16 = u16::MAX;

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

/// A lattice vertex: the levels of the 8 leaf cells around it (octant `o` holds the cell
/// `vf − 1 + ((o >> a) & 1)` per axis) and its value. Levels as u16 (saturated below
/// [`OUTSIDE`], far beyond any hierarchy) keep the per-thread cache of these small.
#[derive(Clone, Copy, Debug)]
struct VInfo {
    levels: [u16; 8],
    val: f64,
}

/// The finest cells just outside one side `(a, up)` of a unit's block, at the octants of the
/// unit's vertices there: per in-plane axis `u = (a+1) % 3`, `w = (a+2) % 3`, position
/// `2k + e` is the cell `(vlo + k)·s − 1 + e` (the two around the unit's `k`-th vertex);
/// each entry the level and patch of the leaf holding that cell, `None` outside the domain.
#[derive(Default)]
struct Side {
    cells: Vec<Option<(usize, usize)>>,
    /// Positions along `u`.
    nu: usize,
}

impl Side {
    fn fill(
        &mut self,
        kd: &KdTree,
        own: &Own,
        vbox: &IndexBox,
        a: usize,
        up: bool,
        near: &[Block],
    ) {
        let s = kd.scale(own.block.level);
        let (u, w) = ((a + 1) % 3, (a + 2) % 3);
        let cell = if up { own.hi[a] } else { own.lo[a] - 1 };
        let n = [u, w].map(|d| 2 * vbox.extent(d) as usize);
        self.nu = n[0];
        self.cells.clear();
        self.cells.resize(n[0] * n[1], None);
        // Position i along axis d; non-decreasing in i.
        let at = |d: usize, i: usize| (vbox.lo[d] + (i / 2) as i64) * s[d] - 1 + (i % 2) as i64;
        // The positions in [from, to) on axis d (index range).
        let range = |d: usize, len: usize, from: i64, to: i64| {
            let first = |x: i64| {
                let (mut lo, mut hi) = (0, len);
                while lo < hi {
                    let mid = (lo + hi) / 2;
                    if at(d, mid) < x {
                        lo = mid + 1;
                    } else {
                        hi = mid;
                    }
                }
                lo
            };
            first(from)..first(to)
        };
        for nb in near {
            let sn = kd.scale(nb.level);
            let blo = [0, 1, 2].map(|d| nb.cells.lo[d] * sn[d]);
            let bhi = [0, 1, 2].map(|d| (nb.cells.hi[d] + 1) * sn[d]);
            if !(blo[a] <= cell && cell < bhi[a]) {
                continue;
            }
            let ru = range(u, n[0], blo[u], bhi[u]);
            for j in range(w, n[1], blo[w], bhi[w]) {
                self.cells[j * n[0] + ru.start..j * n[0] + ru.end].fill(Some((nb.level, nb.patch)));
            }
        }
    }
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

pub(super) struct Trilinear<'a> {
    pub h: &'a Hierarchy,
    pub field: &'a Field,
    pub isos: &'a [f64],
    pub pos: Positions,
    /// Re-triangulate split cells without their interior points.
    pub reduce: bool,
    pub max_level: usize,
}

/// A unit's lattice vertices as [`Trilinear::unit`] reads them: per vertex (x fastest over the
/// corners of the unit's cells) its value and the octants around it that hold a finer leaf;
/// and the parts of its split cells met so far. None of it depends on the isovalue, so a
/// [`super::ContourCache`] keeps it for the next one (the block-boundary vertices cost a kd
/// query and a rasterisation per unit, a split cell a kd query and walks over its faces).
pub(super) struct UnitVertices {
    vals: Vec<f64>,
    finer: Vec<u8>,
    /// The unit's split cells met so far (by their index in the unit's cells, x fastest).
    split: SplitMap,
}

type SplitMap = WeldMap<u32, SplitParts>;

/// What a split cell's contouring reads that does not depend on the isovalue
/// ([`Trilinear::cell`]): the bound on its values, and once an isovalue fell within it,
/// its faces' pieces with their lattice vertices and values.
#[derive(Clone)]
struct SplitParts {
    bound: (f64, f64),
    faces: Option<SplitFaces>,
}

#[derive(Clone)]
struct SplitFaces {
    pieces: Vec<(bool, usize, usize, [usize; 4])>,
    pts: Vec<[i64; 3]>,
    tvs: Vec<TV>,
    range: (f64, f64),
}

impl SplitParts {
    fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        let faces = self.faces.as_ref().map_or(0, |f| {
            f.pieces.capacity() * size_of::<(bool, usize, usize, [usize; 4])>()
                + f.pts.capacity() * size_of::<[i64; 3]>()
                + f.tvs.capacity() * size_of::<TV>()
        });
        size_of::<(u32, SplitParts)>() + faces
    }
}

impl UnitVertices {
    pub fn heap_bytes(&self) -> usize {
        self.vals.capacity() * std::mem::size_of::<f64>()
            + self.finer.capacity()
            + self
                .split
                .values()
                .map(SplitParts::heap_bytes)
                .sum::<usize>()
    }

    /// Takes in what a later contour of the unit added (split cells met for the first time,
    /// or whose faces it read first); the bytes added.
    pub fn merge(&mut self, later: UnitVertices) -> usize {
        let mut bytes = 0;
        for (k, p) in later.split {
            bytes += p.heap_bytes();
            if let Some(old) = self.split.insert(k, p) {
                bytes = bytes.saturating_sub(old.heap_bytes());
            }
        }
        bytes
    }
}

impl Trilinear<'_> {
    /// Sample of `patch` at vertex `v` of its level.
    #[inline]
    fn vertex_sample(&self, patch: usize, v: [i64; 3]) -> f64 {
        let cells = self.h.patch(patch).cells;
        let vb = vertex_box(&cells);
        self.field.data[patch].get(vb.linear_index(v))
    }

    /// Smallest and largest sample of block `b` (finest-lattice scale `sm` of its level) over
    /// its vertices in the closed finest-lattice box `[lo, hi]` (empty range if none).
    fn contact_range(&self, b: &Block, sm: [i64; 3], lo: [i64; 3], hi: [i64; 3]) -> (f64, f64) {
        // In b's vertex indices; the box's corners lie on b's lattice (a coarser level's).
        let clo = [0, 1, 2].map(|a| b.cells.lo[a].max(lo[a].div_euclid(sm[a])));
        let chi = [0, 1, 2].map(|a| (b.cells.hi[a] + 1).min(hi[a].div_euclid(sm[a])));
        let cells = self.h.patch(b.patch).cells;
        let vb = vertex_box(&cells);
        let data = &self.field.data[b.patch];
        IndexBox::new(clo, chi)
            .cells()
            .map(|v| data.get(vb.linear_index(v)))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            })
    }

    /// The leaf levels around finest-lattice vertex `vf` and its value: the sample of the
    /// finest level among the leaf cells around it, from the lowest-id patch of that level
    /// there. A corner of a level-m leaf lies on the lattice of every level ≥ m, so that
    /// level holds a sample. NaN only if no cell around it is in the domain (never for a leaf
    /// cell's vertex).
    fn vertex_info(&self, loc: &mut Loc, own: &Own, vf: [i64; 3]) -> VInfo {
        let kd = loc.kd();
        self.info_from_octants(kd, vf, |oct| {
            let c = [0, 1, 2].map(|a| vf[a] - 1 + ((oct >> a) & 1) as i64);
            // Octants in the unit's own block need no search.
            if (0..3).all(|a| own.lo[a] <= c[a] && c[a] < own.hi[a]) {
                Some((own.block.level, own.block.patch))
            } else {
                loc.locate(c).map(|b| (b.level, b.patch))
            }
        })
    }

    /// [`Trilinear::vertex_info`] of finest-lattice vertex `vf` from the level and patch of
    /// the leaf in each octant (`None` outside the domain).
    fn info_from_octants(
        &self,
        kd: &KdTree,
        vf: [i64; 3],
        mut leaf: impl FnMut(usize) -> Option<(usize, usize)>,
    ) -> VInfo {
        let mut best: Option<(usize, usize)> = None;
        let mut levels = [OUTSIDE; 8];
        for (oct, lv) in levels.iter_mut().enumerate() {
            if let Some((level, patch)) = leaf(oct) {
                *lv = u16::try_from(level).unwrap_or(OUTSIDE - 1).min(OUTSIDE - 1);
                let better = match best {
                    None => true,
                    Some((bl, bp)) => level > bl || (level == bl && patch < bp),
                };
                if better {
                    best = Some((level, patch));
                }
            }
        }
        let val = match best {
            Some((bl, p)) => {
                let sb = kd.scale(bl);
                self.vertex_sample(p, [0, 1, 2].map(|a| vf[a].div_euclid(sb[a])))
            }
            None => f64::NAN,
        };
        VInfo { levels, val }
    }

    /// [`Trilinear::vertex_info`] through the thread's cache: a block-boundary vertex is shared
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

    /// The tetrahedra of the cells `sub` (⊆ block `b`), contoured. With `self.reduce`, the
    /// cells go in aligned groups of [`GROUP`]³ (from `sub.lo`, clipped to `sub`), whose
    /// surface is merged hierarchically ([`Trilinear::group`]); otherwise cell by cell. The
    /// unit's vertices come from `kept` if given; otherwise they are computed, and returned
    /// if `keep`.
    #[allow(clippy::too_many_arguments)]
    pub fn unit(
        &self,
        loc: &mut Loc,
        b: &Block,
        sub: &IndexBox,
        kept: Option<&UnitVertices>,
        keep: bool,
        sc: &mut Scratch,
        out: &mut [LocalMesh],
    ) -> Option<UnitVertices> {
        // The cache lives per thread across units (a vertex's info does not depend on the
        // unit asking); bounded so that it stays in cache.
        if sc.cache.len() > 1 << 15 {
            sc.cache.clear();
        }
        let kd = loc.kd();
        let l = b.level;
        let s = kd.scale(l);
        let (lo, hi) = (b.cells.lo, b.cells.hi);
        let own = Own {
            block: *b,
            lo: [0, 1, 2].map(|a| lo[a] * s[a]),
            hi: [0, 1, 2].map(|a| (hi[a] + 1) * s[a]),
            sub: *sub,
            kept: kept.map(|k| &k.split),
            keep,
        };
        sc.split_new.clear();
        let mut new = match kept {
            Some(k) => {
                self.vertex_layout(sub, sc);
                sc.vals.clone_from(&k.vals);
                sc.finer.clone_from(&k.finer);
                None
            }
            None => {
                self.corners(loc, &own, sub, sc);
                keep.then(|| UnitVertices {
                    vals: sc.vals.clone(),
                    finer: sc.finer.clone(),
                    split: WeldMap::default(),
                })
            }
        };
        if !self.reduce {
            for ci in sub.cells() {
                self.cell(loc, &own, ci, sc);
                for t in sc.cell_tris.drain(..) {
                    out[t.ii].triangle(t.p, t.g, l);
                }
            }
        } else {
            // Groups: fixed by the unit's box alone, so the output stays independent of the
            // thread count, and inside one block (one level, one patch's samples).
            let n = [0, 1, 2].map(|a| (sub.extent(a) + GROUP - 1) / GROUP);
            let groups = IndexBox::new([0; 3], n.map(|x| x - 1));
            for g in groups.cells() {
                let glo = [0, 1, 2].map(|a| sub.lo[a] + GROUP * g[a]);
                let ghi = [0, 1, 2].map(|a| (glo[a] + GROUP - 1).min(sub.hi[a]));
                self.group(loc, &own, IndexBox::new(glo, ghi), sc, out);
            }
        }
        // What this contour added to the kept parts: with the new unit, or on their own for
        // a kept one (merged by the caller).
        if keep && !sc.split_new.is_empty() {
            let split = std::mem::take(&mut sc.split_new);
            match &mut new {
                Some(v) => v.split = split,
                None => {
                    new = Some(UnitVertices {
                        vals: Vec::new(),
                        finer: Vec::new(),
                        split,
                    })
                }
            }
        }
        new
    }

    /// The layout of the unit's vertex arrays: the corners of the cells of `sub`, x fastest.
    fn vertex_layout(&self, sub: &IndexBox, sc: &mut Scratch) -> IndexBox {
        let vbox = vertex_box(sub);
        sc.vlo = vbox.lo;
        let nx = vbox.extent(0) as usize;
        sc.vstride = [nx, nx * vbox.extent(1) as usize];
        vbox
    }

    /// The values of the lattice vertices of the unit (the corners of the cells of `sub`)
    /// into `sc.vals`, and per vertex the octants around it that hold a finer leaf into
    /// `sc.finer`: each vertex is read once, not once per cell corner (up to 8 times). A
    /// vertex strictly inside the block (lo < v ≤ hi) is surrounded by the block's own cells:
    /// its patch sample, no finer octant. Any other is on the block's boundary ([`Trilinear::side_info`]).
    fn corners(&self, loc: &mut Loc, own: &Own, sub: &IndexBox, sc: &mut Scratch) {
        let b = &own.block;
        let l = b.level;
        let (lo, hi) = (b.cells.lo, b.cells.hi);
        let vbox = self.vertex_layout(sub, sc);
        sc.vals.clear();
        sc.finer.clear();
        self.fill_sides(loc, own, &vbox, sc);
        let cells = self.h.patch(b.patch).cells;
        let patch_vertices = vertex_box(&cells);
        let data = &self.field.data[b.patch];
        for v in vbox.cells() {
            if (0..3).all(|a| v[a] > lo[a] && v[a] <= hi[a]) {
                sc.vals.push(data.get(patch_vertices.linear_index(v)));
                sc.finer.push(0);
                continue;
            }
            let info = self.side_info(loc.kd(), own, &vbox, v, sc);
            let finer = info.levels.iter().enumerate().fold(0u8, |m, (o, &lv)| {
                m | (u8::from(lv != OUTSIDE && usize::from(lv) > l) << o)
            });
            sc.vals.push(info.val);
            sc.finer.push(finer);
        }
    }

    /// For every side of the block that the unit's vertex box `vbox` reaches, the leaves
    /// just outside it ([`Side`]), rasterised from the blocks around the unit (one kd query
    /// per unit instead of a point location per octant of every boundary vertex).
    fn fill_sides(&self, loc: &mut Loc, own: &Own, vbox: &IndexBox, sc: &mut Scratch) {
        let kd = loc.kd();
        let b = &own.block;
        let s = kd.scale(b.level);
        let reaches = |a: usize, up: bool| {
            if up {
                vbox.hi[a] == b.cells.hi[a] + 1
            } else {
                vbox.lo[a] == b.cells.lo[a]
            }
        };
        if !(0..3).any(|a| reaches(a, false) || reaches(a, true)) {
            return;
        }
        sc.near.clear();
        kd.touching(
            [0, 1, 2].map(|a| vbox.lo[a] * s[a] - 1),
            [0, 1, 2].map(|a| vbox.hi[a] * s[a] + 1),
            self.max_level,
            &mut |_, nb| sc.near.push(*nb),
        );
        for a in 0..3 {
            for up in [false, true] {
                if reaches(a, up) {
                    let side = &mut sc.sides[2 * a + up as usize];
                    side.fill(kd, own, vbox, a, up, &sc.near);
                }
            }
        }
    }

    /// [`Trilinear::vertex_info`] of the unit's vertex `v` (a vertex index of the block's
    /// level) on the block's boundary: its octants in the block are the block's, the others
    /// are read from the side they lie beyond ([`Trilinear::fill_sides`]).
    fn side_info(
        &self,
        kd: &KdTree,
        own: &Own,
        vbox: &IndexBox,
        v: [i64; 3],
        sc: &Scratch,
    ) -> VInfo {
        let s = kd.scale(own.block.level);
        let vf = [0, 1, 2].map(|a| v[a] * s[a]);
        self.info_from_octants(kd, vf, |oct| {
            let bit = [0, 1, 2].map(|a| ((oct >> a) & 1) as i64);
            let c = [0, 1, 2].map(|a| vf[a] - 1 + bit[a]);
            match (0..3).find(|&a| c[a] < own.lo[a] || c[a] >= own.hi[a]) {
                None => Some((own.block.level, own.block.patch)),
                Some(a) => {
                    let (u, w) = ((a + 1) % 3, (a + 2) % 3);
                    let side = &sc.sides[2 * a + usize::from(c[a] >= own.hi[a])];
                    let iu = 2 * (v[u] - vbox.lo[u]) + bit[u];
                    let iw = 2 * (v[w] - vbox.lo[w]) + bit[w];
                    side.cells[iw as usize * side.nu + iu as usize]
                }
            }
        })
    }

    /// The cells of top group `gbox` (at most [`GROUP`] per axis, aligned at its `lo`),
    /// contoured into `out`, with triangle reduction across cells (compact cubes, 5.4.3.3,
    /// Fig. 5.15 right): per isovalue, the whole group's surface is merged if it can be
    /// ([`reduce_group`]: re-triangulated over its points on the group's faces where it is a
    /// disc and stays within [`MERGE_TOL`] cells of every crossing it drops), and otherwise
    /// each of its eight subgroups of half the size in turn, down to single cells. Largest
    /// first: a merge of the subgroups would only be undone by a merge of the whole. Split
    /// cells take part after their own reduction ([`reduce_split_cell`]): every point they
    /// share with a finer leaf lies on a face or edge that leaf touches, which is outside the
    /// group (its cells are this block's leaves), so on the group's faces, where points are
    /// kept; a face or edge inside the group lies between its own cells only.
    fn group(
        &self,
        loc: &mut Loc,
        own: &Own,
        gbox: IndexBox,
        sc: &mut Scratch,
        out: &mut [LocalMesh],
    ) {
        sc.raw.clear();
        sc.nodes.clear();
        sc.nodes.push(GroupNode {
            gbox,
            depth: GROUP_DEPTH,
            start: 0,
            end: 0,
            first: 0,
            children: 0,
        });
        self.collect(loc, own, 0, sc);
        if sc.raw.is_empty() {
            return;
        }
        let l = own.block.level;
        let s = loc.kd().scale(l);
        // The level's cell spacing along its shortest axis.
        let h = (0..3)
            .map(|a| 2.0 * self.pos.half_h[a] * s[a] as f64)
            .fold(f64::INFINITY, f64::min);
        let mut todo = std::mem::take(&mut sc.todo);
        for (ii, mesh) in out.iter_mut().enumerate() {
            todo.clear();
            todo.push(0);
            while let Some(n) = todo.pop() {
                let node = sc.nodes[n];
                sc.merging.clear();
                sc.merging
                    .extend(sc.raw[node.start..node.end].iter().filter(|t| t.ii == ii));
                if sc.merging.is_empty() {
                    continue;
                }
                let merged = node.children > 1 && {
                    let lo_key = [0, 1, 2].map(|a| 2 * node.gbox.lo[a] * s[a]);
                    let hi_key = [0, 1, 2].map(|a| 2 * (node.gbox.hi[a] + 1) * s[a]);
                    reduce_group(
                        &mut sc.merging,
                        ii,
                        lo_key,
                        hi_key,
                        MERGE_TOL * h,
                        &mut sc.poly,
                    )
                };
                if merged || node.children == 0 {
                    for t in &sc.merging {
                        mesh.triangle(t.p, t.g, l);
                    }
                    continue;
                }
                // The subgroups in their order (popped from the back).
                todo.extend((node.first..node.first + node.children).rev());
            }
        }
        sc.todo = todo;
    }

    /// Contours the cells of group node `n` (subgroups first, in octant order) into
    /// `sc.raw` and records its subgroups and its range of triangles.
    fn collect(&self, loc: &mut Loc, own: &Own, n: usize, sc: &mut Scratch) {
        let GroupNode { gbox, depth, .. } = sc.nodes[n];
        sc.nodes[n].start = sc.raw.len();
        if depth == 0 {
            self.cell(loc, own, gbox.lo, sc);
            sc.raw.append(&mut sc.cell_tris);
            sc.nodes[n].end = sc.raw.len();
            return;
        }
        let half = 1i64 << (depth - 1);
        let first = sc.nodes.len();
        for o in 0..8 {
            let clo = [0, 1, 2].map(|a| gbox.lo[a] + half * ((o >> a) & 1) as i64);
            if (0..3).any(|a| clo[a] > gbox.hi[a]) {
                continue;
            }
            let chi = [0, 1, 2].map(|a| (clo[a] + half - 1).min(gbox.hi[a]));
            sc.nodes.push(GroupNode {
                gbox: IndexBox::new(clo, chi),
                depth: depth - 1,
                start: 0,
                end: 0,
                first: 0,
                children: 0,
            });
        }
        let children = sc.nodes.len() - first;
        sc.nodes[n].first = first;
        sc.nodes[n].children = children;
        for c in first..first + children {
            self.collect(loc, own, c, sc);
        }
        sc.nodes[n].end = sc.raw.len();
    }

    /// The triangles of leaf cell `ci` of the unit's block into `sc.cell_tris` (a split
    /// cell's already reduced with `self.reduce`).
    fn cell(&self, loc: &mut Loc, own: &Own, ci: [i64; 3], sc: &mut Scratch) {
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
                pos: self.pos.at(key),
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
            pos: self.pos.at(apex_key),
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
                            pos: self.pos.at(key),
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
                pos: self.pos.at(centre_key),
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
        p: [SP; 3],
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
    use super::super::lattice::Key;
    use super::super::polyhedra::T_MIN;
    use super::*;

    fn tv(key: [i64; 3], val: f64) -> TV {
        TV {
            key,
            pos: key.map(|k| k as f64 * 0.5),
            val,
        }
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
