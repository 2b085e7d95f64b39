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
//!   as a cube ([`polyhedron`](super::polyhedra::polyhedron): marching cubes with the asymptotic decider on ambiguous
//!   faces). Its corners may be dangling nodes of a coarser neighbour: that neighbour is split
//!   and uses them too.
//! * Every other leaf cell (a finer leaf touches a face, or only an edge — "necessary also for
//!   coarse cells that share only an edge with a refined cell") gets a new vertex at its
//!   centre with the trilinear interpolant's value there (the mean of its 8 corners), and a
//!   pyramid per face with that apex (Fig. 5.13). The pyramid base is the face as the other
//!   side sees it: the finer neighbours' faces tiling it ([`segments`](super::lattice::segments)). A base with no
//!   lattice vertex inside its edges is a plain quad, contoured with the same face rule as the
//!   cube on the other side (so the two agree); any other base is triangulated over all
//!   lattice vertices on its edges, dangling ones included ([`triangulate`](super::lattice::triangulate)), and every base
//!   triangle plus the apex is a tetrahedron (the cells on the other side are split too and
//!   triangulate it the same way). The split cell's surface is then re-triangulated without
//!   the points inside the cell ([`reduce_split_cell`](super::reduce::reduce_split_cell)).
//! * With the same switch, the surface of aligned groups of cells (4³ in one work unit, or
//!   where that fails its 2³ subgroups; split cells included, after their own reduction) is
//!   merged over the groups' faces where it stays close to the trilinear isosurface
//!   ([`Trilinear::group`], [`reduce_group`](super::reduce::reduce_group): compact cubes, Fig. 5.15 right).
//!
//! Every lattice vertex has one value, whichever cell uses it: the raw sample of the finest
//! level among the leaf cells around it (from that level's lowest-id patch), i.e. dangling
//! nodes keep their own samples (5.3: the conforming split is what removes the cracks). The
//! cells form a conforming complex whose faces carry one set of isolines each, so the surface
//! is watertight: every surface edge on a cell face is used by the two cells sharing the face
//! (one on the domain boundary). Edge crossings are interpolated linearly from the end with
//! the smaller key, so both sides compute the same bits, and kept a millionth of the edge away
//! from its ends ([`crossing`](super::polyhedra::crossing)). A sample equal to the isovalue counts as above, and its
//! crossings lie next to it rather than on it: the surface of the value lowered by an
//! infinitesimal. That keeps the surface a manifold where such a sample is a saddle of the
//! interpolant (there `f = iso` itself is two sheets crossing, which happens with data that
//! jump between sibling patches, e.g. VTK's HierarchicalBoxDataset at a sample value); on the
//! sample, the sheets would share edges. Under `f → −f, iso → −iso` the classification of
//! every vertex not equal to the isovalue flips, the crossings are the same numbers, the
//! decider picks the same pairings and the gradients flip exactly: the same surface with the
//! opposite orientation (the sign-inversion invariance of 3.3.2), up to the side on which the
//! surface passes samples equal to the isovalue.

use super::lattice::{FaceLoop, FacePt, Loc, Rect};
use super::mesh::LocalMesh;
use super::polyhedra::{PolyScratch, Tri, TV};
use super::Unit;
use crate::decompose::{Block, FinestLattice};
use crate::interp::canonical::vertex_box;
use crate::model::{Field, Hierarchy, IndexBox};
use crate::weld::WeldMap;

mod group;
mod split;
mod tetrahedra;
mod vertices;

use group::GroupNode;
use vertices::{Side, VInfo, VKey};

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

pub(super) struct Trilinear<'a> {
    pub h: &'a Hierarchy,
    pub field: &'a Field,
    pub isos: &'a [f64],
    pub pos: FinestLattice,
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
    /// The tetrahedra of the unit's cells `sub` (⊆ block `b`), contoured. With `self.reduce`,
    /// the cells go in aligned groups of [`GROUP`]³ (from `sub.lo`, clipped to `sub`), whose
    /// surface is merged hierarchically ([`Trilinear::group`]); otherwise cell by cell. The
    /// unit's vertices come from its `kept` if given; otherwise they are computed, and
    /// returned if it asks to `keep` them.
    pub fn unit(
        &self,
        loc: &mut Loc,
        unit: &Unit,
        sc: &mut Scratch,
        out: &mut [LocalMesh],
    ) -> Option<UnitVertices> {
        let &Unit {
            block: b,
            cells: sub,
            kept,
            keep,
        } = unit;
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
}
