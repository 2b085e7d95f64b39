//! Classified samples along a ray inside one kd block: nearest-neighbour for cell data and
//! C0 trilinear for vertex data (5.3, 5.5.1), with post- or pre-classification (3.4.1).
//!
//! The ray already knows its block, so point location is not repeated per sample (5.5.3: the
//! block decomposition "accelerates the point location operation"): a [`Probe`] set up once
//! per ray segment maps the ray parameter to the block's lattice, so a sample is a direct
//! read of the patch array, classified through the frame's [`Tables`].
//!
//! Vertex data needs the canonical vertex values of 5.3.0.1 (dependent dangling nodes) so
//! that the interpolant is C0 across blocks and levels. Where all 8 cells around a vertex are
//! leaf cells of one patch, the canonical value is the patch sample; only vertices on patch
//! boundaries and next to covered cells need the rule itself. Those are evaluated per patch
//! and search depth into a copy of the patch's vertex array before the rays start, not once
//! per ray: a boundary cell is visited by many rays, and a canonical value costs several
//! point locations. They depend on the hierarchy alone, so a [`VertexCache`] keeps them for
//! later frames. The rule is [`crate::interp::Sampler`]'s own (`interp::canonical`), with a
//! location cache shared along a patch's vertex rows.

use std::collections::HashMap;
use std::sync::{Arc, Weak};

use glam::DVec3;
use rayon::prelude::*;

use super::skip::{FrameSkip, PatchSkip};
use super::tables::{StepTable, Tables};
use super::transfer::Coef;
use crate::decompose::Block;
use crate::decompose::KdTree;
use crate::decompose::Locator;
use crate::interp::canonical::{vertex_box, vertex_field_value};
use crate::model::ranges::MACRO;
use crate::model::{Centering, Field, Hierarchy, Samples};

use super::Classification;

/// What a frame's samples share: the field, the transfer function and, for vertex data, the
/// canonical vertex values.
pub(crate) struct Classifier<'a> {
    h: &'a Hierarchy,
    field: &'a Field,
    tables: &'a Tables,
    class: Classification,
    vertices: Option<VertexTable<'a>>,
    /// The frame's empty macro-cells (`None`: no empty-space skipping).
    skip: Option<&'a FrameSkip>,
    origin: DVec3,
    inv_spacing: Vec<DVec3>,
}

/// Canonical vertex values per field, patch and search depth. They depend on the hierarchy
/// only, not on camera or transfer function, so frames share them: each (patch, depth) pair
/// is computed the first time a frame's kd cut renders it. Bound to one hierarchy: given
/// another, it starts over (the [`Weak`] keeps the old allocation's address from being
/// reused, so the identity test cannot be fooled).
#[derive(Default)]
pub(crate) struct VertexCache {
    hierarchy: Weak<Hierarchy>,
    fields: HashMap<String, HashMap<(usize, usize), Canonical>>,
}

/// The canonical values of one (patch, depth) pair.
enum Canonical {
    /// Equal, bit for bit, to the patch's own f64 samples, which are read instead of a copy:
    /// so it is wherever the field is already C0 across levels and patches, as the output of
    /// the cell → vertex resampling (5.3.0.2) is at full depth.
    Samples,
    Own(Vec<f64>),
}

impl VertexCache {
    /// Computes the missing (patch, search depth) tables of `needed`, patches in parallel.
    pub fn fill(
        &mut self,
        kd: &KdTree,
        field: &str,
        needed: &[(usize, usize)],
    ) -> Result<(), crate::Error> {
        let h = kd.hierarchy();
        if !Weak::ptr_eq(&self.hierarchy, &Arc::downgrade(h)) {
            self.fields.clear();
            self.hierarchy = Arc::downgrade(h);
        }
        let fld = h.field(field)?;
        let have = self.fields.entry(field.to_string()).or_default();
        let mut missing: Vec<(usize, usize)> = needed
            .iter()
            .copied()
            .filter(|k| !have.contains_key(k))
            .collect();
        missing.sort_unstable();
        missing.dedup();
        let filled: Vec<Canonical> = missing
            .par_iter()
            .map(|&(p, d)| match &fld.data[p] {
                // The resampling's samples are canonical at full depth by construction.
                Samples::F64(_) if fld.canonical && d == h.finest_level() => Canonical::Samples,
                own => {
                    let values = canonical_values(kd, fld, p, d);
                    match own {
                        Samples::F64(own) if same_bits(own, &values) => Canonical::Samples,
                        _ => Canonical::Own(values),
                    }
                }
            })
            .collect();
        have.extend(missing.into_iter().zip(filled));
        Ok(())
    }

    /// Bytes of the tables held.
    pub fn heap_bytes(&self) -> usize {
        let table = |c: &Canonical| match c {
            Canonical::Samples => 0,
            Canonical::Own(v) => std::mem::size_of_val(v.as_slice()),
        };
        self.fields
            .values()
            .flat_map(|m| m.values())
            .map(table)
            .sum()
    }

    /// The frame's view of `field`'s tables for the pairs in `needed` (filled before).
    pub fn table<'a>(
        &'a self,
        field: &'a Field,
        max_level: usize,
        needed: &[(usize, usize)],
    ) -> VertexTable<'a> {
        let mut slots: Vec<[Option<&[f64]>; 2]> = Vec::new();
        if let Some(have) = self.fields.get(&field.name) {
            for &(p, d) in needed {
                if slots.len() <= p {
                    slots.resize(p + 1, [None; 2]);
                }
                slots[p][usize::from(d != max_level)] = match have.get(&(p, d)) {
                    Some(Canonical::Own(v)) => Some(v.as_slice()),
                    Some(Canonical::Samples) => match field.data.get(p) {
                        Some(Samples::F64(v)) => Some(v.as_slice()),
                        _ => None,
                    },
                    None => None,
                };
            }
        }
        VertexTable { max_level, slots }
    }
}

/// One frame's canonical vertex values per patch, for the patches its kd cut renders. Leaf
/// blocks use the frame's depth; refined blocks the LOD cut renders with their own cells use
/// their own level, so their values come from the level rendered (slot 1).
pub(crate) struct VertexTable<'a> {
    max_level: usize,
    /// Per patch: values at depth `max_level`, and at the patch's own level.
    slots: Vec<[Option<&'a [f64]>; 2]>,
}

impl VertexTable<'_> {
    /// The canonical values over the vertex box of `patch` at search depth `depth` (empty if
    /// the frame's cut does not render it).
    pub(crate) fn values(&self, patch: usize, depth: usize) -> &[f64] {
        let slot = usize::from(depth != self.max_level);
        self.slots.get(patch).and_then(|s| s[slot]).unwrap_or(&[])
    }
}

/// Whether `a` and `b` hold the same values bit for bit (NaN included).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The vertex samples of `patch`, with the canonical value wherever it can differ: on the
/// patch boundary (siblings, coarser or finer neighbours) and next to cells a finer level
/// covers (when the search depth reaches it). Elsewhere all 8 cells around the vertex are
/// leaf cells of this patch, and the canonical value is the patch sample (5.3.0.1: the finest
/// level around a non-dangling vertex gives it). Vertices whose in-patch cells are all
/// covered are never read at this depth and keep the patch sample.
fn canonical_values(kd: &KdTree, field: &Field, patch: usize, depth: usize) -> Vec<f64> {
    let h = kd.hierarchy();
    let p = h.patch(patch);
    let cells = p.cells;
    let vb = vertex_box(&cells);
    let data = &field.data[patch];
    let mut out: Vec<f64> = (0..data.len()).map(|i| data.get(i)).collect();
    let covered = if p.level < depth {
        h.covered_mask(patch)
    } else {
        vec![false; cells.num_cells() as usize]
    };
    let sl = kd.scale(p.level);
    let mut loc = Locator::new(kd, depth);
    for (i, v) in vb.cells().enumerate() {
        let (mut inside, mut any_cov, mut all_cov) = (0, false, true);
        for oct in 0..8 {
            let c = [0, 1, 2].map(|a| v[a] - 1 + ((oct >> a) & 1) as i64);
            if cells.contains_cell(c) {
                inside += 1;
                let cv = covered[cells.linear_index(c)];
                any_cov |= cv;
                all_cov &= cv;
            }
        }
        if all_cov || (inside == 8 && !any_cov) {
            continue;
        }
        let vf = [0, 1, 2].map(|a| v[a] * sl[a]);
        out[i] = vertex_field_value(&mut loc, field, vf).unwrap_or(f64::NAN);
    }
    out
}

/// The block a segment samples, with the search depth of its canonical vertex values.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BlockCtx {
    pub block: Block,
    /// Search depth of the sampler for boundary cells.
    pub depth: usize,
}

/// The samples of one kd block in the field's patch array.
#[derive(Clone, Copy)]
enum Data<'a> {
    CellF32(&'a [f32]),
    CellF64(&'a [f64]),
    /// Canonical vertex values over the patch's vertex box.
    Vertex(&'a [f64], Classification),
}

/// A ray's view of one block, set up once per segment (5.5.3: the block decomposition makes
/// point location a per-block, not a per-sample, operation): lattice coordinates x(t) =
/// x0 + t·dx relative to the block's lower cell, the block's cell extent and the strides of
/// the patch array. A sample is then a truncation, a clamp and a direct indexed read.
#[derive(Clone, Copy)]
pub(crate) struct Probe<'a> {
    x0: DVec3,
    dx: DVec3,
    /// Largest cell offset per axis inside the block.
    last: [i64; 3],
    /// Strides of the patch array (x fastest) and the index of the block's lower cell.
    stride: [i64; 2],
    offset: i64,
    data: Data<'a>,
    tables: &'a Tables,
    /// The patch's empty macro-cells, if it has any and skipping is on, and the block's lower
    /// cell relative to the patch's (the macro-cells are the patch lattice's).
    skip: Option<&'a PatchSkip>,
    rel: [i64; 3],
}

impl<'a> Probe<'a> {
    /// Lattice position of ray parameter `t`.
    #[inline(always)]
    pub fn at(&self, t: f64) -> DVec3 {
        self.x0 + self.dx * t
    }

    /// Cell offsets of lattice position `x` in the block. Truncation equals floor here:
    /// offsets below 0 (rounding at the lower face, x in (−1, 0)) clamp to 0 either way, and
    /// rounding may also put a point on a block face one cell outside, hence the clamp.
    #[inline(always)]
    fn cell(&self, x: DVec3) -> [i64; 3] {
        // Spelled out: `[_; 3].map` is not always inlined, and this runs once per sample.
        let c = |v: f64, last: i64| (v as i64).clamp(0, last);
        [
            c(x.x, self.last[0]),
            c(x.y, self.last[1]),
            c(x.z, self.last[2]),
        ]
    }

    #[inline(always)]
    fn index(&self, c: [i64; 3]) -> usize {
        (self.offset + c[0] + self.stride[0] * c[1] + self.stride[1] * c[2]) as usize
    }

    /// Empty-space skipping: `Some(te)` when the sample at ray parameter `t` lies in a
    /// macro-cell that no sample can make visible (so it composites b = 0, T = 1), with `te`
    /// the ray parameter before which every sample stays in that macro-cell
    /// ([`PatchSkip::exit`]); `None` where it may be visible or there is no skipping.
    #[inline(always)]
    pub fn empty_until(&self, t: f64) -> Option<f64> {
        match self.macro_run(t) {
            Some((true, te)) => Some(te),
            _ => None,
        }
    }

    /// Empty-space skipping: whether the sample at ray parameter `t` lies in an empty
    /// macro-cell, and the ray parameter before which the ray stays in that macro-cell
    /// ([`PatchSkip::exit`]), so that the samples up to there need no test of their own;
    /// `None` without skipping.
    #[inline(always)]
    pub fn macro_run(&self, t: f64) -> Option<(bool, f64)> {
        let s = self.skip?;
        let c = self.cell(self.at(t));
        let r = self.rel;
        let pc = [c[0] + r[0], c[1] + r[1], c[2] + r[2]];
        let x0 = [
            self.x0.x + r[0] as f64,
            self.x0.y + r[1] as f64,
            self.x0.z + r[2] as f64,
        ];
        Some((s.cell_empty(pc), s.exit(pc, x0, self.dx.to_array())))
    }

    /// Whether no sample of the block can be visible (its whole patch is empty).
    #[inline]
    pub fn all_empty(&self) -> bool {
        self.skip.is_some_and(|s| s.all_empty)
    }

    /// Whether cell offset `c` of the block lies in an empty macro-cell.
    #[inline(always)]
    fn cell_skipped(&self, c: [i64; 3]) -> bool {
        let r = self.rel;
        self.skip
            .is_some_and(|s| s.cell_empty([c[0] + r[0], c[1] + r[1], c[2] + r[2]]))
    }

    /// The 8 corner values of the vertex cell at `x` (corner bit a = upper side on axis a)
    /// and the local coordinates of `x` in it; NaN where the table lacks them.
    #[inline(always)]
    fn corners(&self, vals: &[f64], x: DVec3) -> ([f64; 8], DVec3) {
        let c = self.cell(x);
        let t =
            (x - DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64)).clamp(DVec3::ZERO, DVec3::ONE);
        let (sy, sz) = (self.stride[0] as usize, self.stride[1] as usize);
        let base = self.index(c);
        let v = match vals.get(base..=base + sz + sy + 1) {
            Some(w) => [
                w[0],
                w[1],
                w[sy],
                w[sy + 1],
                w[sz],
                w[sz + 1],
                w[sz + sy],
                w[sz + sy + 1],
            ],
            None => [f64::NAN; 8],
        };
        (v, t)
    }

    /// The field value at lattice position `x`: the cell's sample (nearest neighbour) or the
    /// trilinear interpolant of the canonical vertex values; NaN where the arrays lack it.
    #[inline(always)]
    fn value(&self, x: DVec3) -> f64 {
        match self.data {
            Data::CellF32(d) => d
                .get(self.index(self.cell(x)))
                .map_or(f64::NAN, |&v| f64::from(v)),
            Data::CellF64(d) => d.get(self.index(self.cell(x))).map_or(f64::NAN, |&v| v),
            Data::Vertex(vals, _) => {
                let (v, t) = self.corners(vals, x);
                trilinear(&v, t)
            }
        }
    }

    /// Emission and transparency of a full step of `table` sampled at lattice position `x`:
    /// a table read under post-classification; pre-classification blends the corners'
    /// coefficients, which no value table can give.
    #[inline(always)]
    pub fn step(&self, table: &StepTable, x: DVec3) -> ([f64; 3], f64) {
        match self.data {
            Data::Vertex(_, Classification::Pre) => self.coef(x).homogeneous(table.len),
            _ => table.at(self.tables, self.value(x)),
        }
    }

    /// Whether the block holds cell data (nearest neighbour: constant inside each cell).
    pub fn is_cell(&self) -> bool {
        matches!(self.data, Data::CellF32(_) | Data::CellF64(_))
    }

    /// Cell data: calls `f(ℓ, coef)` for the chord of length ℓ (ray parameter units) and
    /// the coefficients of every cell the ray crosses in [t0, t1], front to back, until `f`
    /// returns false (cells of empty macro-cells, whose chords composite nothing, are left
    /// out): a 3-D DDA (the cell boundaries are the integer planes of the block's
    /// lattice, x(t) = x0 + t·dx). Chords of zero length (a ray through an edge or corner)
    /// are skipped. Each boundary crossing is recomputed from the cell index, so rounding
    /// does not accumulate; a crossing that would leave the block (rounding at its faces)
    /// ends that axis, and at most one call per cell of each axis is made, so the walk is
    /// bounded whatever the input. Does nothing for vertex data.
    pub fn cell_chords(&self, (t0, t1): (f64, f64), mut f: impl FnMut(f64, Coef) -> bool) {
        if !self.is_cell() {
            return;
        }
        let (x0, dx) = (self.x0.to_array(), self.dx.to_array());
        let xs = self.at(t0).to_array();
        let mut c = [0i64; 3];
        let mut next = [f64::INFINITY; 3];
        let mut up = [false; 3];
        for a in 0..3 {
            // floor by truncation (no libm call): x in (−1, 0) truncates to 0, clamped anyway.
            let tr = xs[a] as i64;
            let mut ca = tr - i64::from((tr as f64) > xs[a]);
            // On a boundary plane, a ray going down starts in the lower cell.
            if dx[a] < 0.0 && ca as f64 == xs[a] {
                ca -= 1;
            }
            c[a] = ca.clamp(0, self.last[a]);
            up[a] = dx[a] > 0.0;
            next[a] = crossing(c[a], up[a], x0[a], dx[a]);
        }
        let mut t = t0;
        let mut left = self.last.iter().map(|&l| l + 2).sum::<i64>();
        while left > 0 {
            left -= 1;
            // An empty macro-cell is left in one move to the cell the walk would reach.
            if self.cell_skipped(c) {
                let tx = self.leave_macro(&mut c, &mut next, up, x0, dx);
                if tx >= t1 || t1.is_nan() {
                    return;
                }
                t = t.max(tx);
                continue;
            }
            let a = if next[0] <= next[1] && next[0] <= next[2] {
                0
            } else if next[1] <= next[2] {
                1
            } else {
                2
            };
            let te = next[a].min(t1);
            if te > t {
                // An empty macro-cell's cells composite nothing: not evaluated.
                if !self.cell_skipped(c) && !f(te - t, self.tables.coef(self.value_at_cell(c))) {
                    return;
                }
                t = te;
            }
            // Also ends the walk when t1 is NaN (te < t1 fails).
            if te >= t1 || t1.is_nan() {
                return;
            }
            let ca = c[a] + if up[a] { 1 } else { -1 };
            if (0..=self.last[a]).contains(&ca) {
                c[a] = ca;
                next[a] = crossing(ca, up[a], x0[a], dx[a]);
            } else {
                next[a] = f64::INFINITY;
            }
        }
    }

    /// [`Probe::cell_chords`]'s walk from cell `c` (in an empty macro-cell, `next` its
    /// crossings) to the cell it is in when it leaves the macro-cell: returns the ray parameter
    /// of that crossing and updates `c` and `next` to what the cell-by-cell walk would hold
    /// there, so that the chords after it are the same bit for bit (a crossing is a function
    /// of its cell index alone). The walk takes the crossings in the order of their ray
    /// parameters, the lowest axis first at ties: it leaves the macro-cell at the earliest
    /// crossing of one of its faces (faces on the patch boundary are none); on the other axes
    /// it has crossed every plane before that (found from the position there and checked
    /// against the crossings; ties with the exit, zero-length chords either way, are left to
    /// the walk). +∞ when the ray does not leave it.
    fn leave_macro(
        &self,
        c: &mut [i64; 3],
        next: &mut [f64; 3],
        up: [bool; 3],
        x0: [f64; 3],
        dx: [f64; 3],
    ) -> f64 {
        let r = self.rel;
        // The macro-cell's cells per axis, in block offsets, clamped to the block.
        let span = |a: usize| {
            let m = (c[a] + r[a]) / MACRO;
            let lo = (m * MACRO - r[a]).max(0);
            let hi = ((m + 1) * MACRO - 1 - r[a]).min(self.last[a]);
            (lo, hi)
        };
        let spans = [span(0), span(1), span(2)];
        // The crossing of the macro-cell's face the ray goes towards, per axis.
        let exit = |a: usize| {
            let (lo, hi) = spans[a];
            let (cell, inside) = if up[a] {
                (hi, hi < self.last[a])
            } else {
                (lo, lo > 0)
            };
            if inside && dx[a] != 0.0 {
                crossing(cell, up[a], x0[a], dx[a])
            } else {
                f64::INFINITY
            }
        };
        let te = [exit(0), exit(1), exit(2)];
        let ae = if te[0] <= te[1] && te[0] <= te[2] {
            0
        } else if te[1] <= te[2] {
            1
        } else {
            2
        };
        let tx = te[ae];
        if !tx.is_finite() {
            return tx;
        }
        for b in 0..3 {
            if b == ae {
                let (lo, hi) = spans[b];
                c[b] = if up[b] { hi + 1 } else { lo - 1 };
                next[b] = crossing(c[b], up[b], x0[b], dx[b]);
                continue;
            }
            if dx[b] == 0.0 {
                continue;
            }
            // The first cell (in the direction of travel) whose crossing is not before tx.
            let (lo, hi) = if up[b] {
                (c[b], spans[b].1)
            } else {
                (spans[b].0, c[b])
            };
            let x = x0[b] + tx * dx[b];
            let tr = x as i64;
            let mut g = (tr - i64::from((tr as f64) > x)).clamp(lo, hi);
            let step = if up[b] { 1 } else { -1 };
            let cr = |g: i64| crossing(g, up[b], x0[b], dx[b]);
            let last = if up[b] { hi } else { lo };
            let first = if up[b] { lo } else { hi };
            while g != last && cr(g) < tx {
                g += step;
            }
            while g != first && cr(g - step) >= tx {
                g -= step;
            }
            c[b] = g;
            // Past the patch's last plane the walk stops that axis.
            next[b] = if cr(g) < tx { f64::INFINITY } else { cr(g) };
        }
        tx
    }

    /// The sample of cell offset `c` of cell data (NaN where the array lacks it).
    #[inline(always)]
    fn value_at_cell(&self, c: [i64; 3]) -> f64 {
        match self.data {
            Data::CellF32(d) => d.get(self.index(c)).map_or(f64::NAN, |&v| f64::from(v)),
            Data::CellF64(d) => d.get(self.index(c)).map_or(f64::NAN, |&v| v),
            Data::Vertex(..) => f64::NAN,
        }
    }

    /// Emission and absorption per unit length at lattice position `x`.
    #[inline(always)]
    pub fn coef(&self, x: DVec3) -> Coef {
        match self.data {
            Data::Vertex(vals, Classification::Pre) => {
                let (v, t) = self.corners(vals, x);
                Coef::blend(&v.map(|v| self.tables.coef(v)), &trilinear_weights(t))
            }
            _ => self.tables.coef(self.value(x)),
        }
    }
}

impl<'a> Classifier<'a> {
    pub fn new(
        h: &'a Hierarchy,
        field: &'a Field,
        tables: &'a Tables,
        class: Classification,
        vertices: Option<VertexTable<'a>>,
        skip: Option<&'a FrameSkip>,
    ) -> Self {
        Classifier {
            h,
            field,
            tables,
            class,
            vertices,
            skip,
            origin: DVec3::from(h.origin()),
            inv_spacing: h
                .levels()
                .iter()
                .map(|lv| DVec3::from(lv.spacing).recip())
                .collect(),
        }
    }

    pub fn tables(&self) -> &Tables {
        self.tables
    }

    /// Block `b` seen from the ray o + t·d.
    #[inline]
    pub fn probe(&self, b: &BlockCtx, o: DVec3, d: DVec3) -> Probe<'_> {
        let (level, cells) = (b.block.level, b.block.cells);
        let inv = self.inv_spacing[level];
        let lo = DVec3::from(cells.lo.map(|x| x as f64));
        let patch = self.h.patch(b.block.patch).cells;
        // Vertex samples cover the cell box grown by one on the high side.
        let grow = i64::from(self.field.centering == Centering::Vertex);
        let shape = [0, 1].map(|a| patch.hi[a] - patch.lo[a] + 1 + grow);
        let stride = [shape[0], shape[0] * shape[1]];
        let rel = [0, 1, 2].map(|a| cells.lo[a] - patch.lo[a]);
        let data = match (self.field.centering, &self.field.data[b.block.patch]) {
            (Centering::Cell, Samples::F32(v)) => Data::CellF32(v),
            (Centering::Cell, Samples::F64(v)) => Data::CellF64(v),
            (Centering::Vertex, _) => Data::Vertex(
                self.vertices
                    .as_ref()
                    .map_or(&[][..], |t| t.values(b.block.patch, b.depth)),
                self.class,
            ),
        };
        Probe {
            x0: (o - self.origin) * inv - lo,
            dx: d * inv,
            last: [0, 1, 2].map(|a| cells.hi[a] - cells.lo[a]),
            stride,
            offset: rel[0] + stride[0] * rel[1] + stride[1] * rel[2],
            data,
            tables: self.tables,
            skip: self.skip.and_then(|s| s.get(b.block.patch, b.depth)),
            rel,
        }
    }
}

/// Ray parameter where the ray x0 + t·dx leaves cell `c` on one axis: the plane c + 1 going
/// up, c going down; never for a ray parallel to the axis.
#[inline(always)]
fn crossing(c: i64, up: bool, x0: f64, dx: f64) -> f64 {
    if dx == 0.0 {
        return f64::INFINITY;
    }
    let plane = if up { c + 1 } else { c } as f64;
    (plane - x0) / dx
}

/// The trilinear interpolant of corner values `v` (corner bit a = upper side on axis a) at
/// local coordinates `t`, as nested linear interpolations (7 instead of the 8 weighted terms
/// of [`trilinear_weights`], and no weight array).
#[inline(always)]
fn trilinear(v: &[f64; 8], t: DVec3) -> f64 {
    let l = |a: f64, b: f64, f: f64| a + f * (b - a);
    let (c0, c1) = (
        l(l(v[0], v[1], t.x), l(v[2], v[3], t.x), t.y),
        l(l(v[4], v[5], t.x), l(v[6], v[7], t.x), t.y),
    );
    l(c0, c1, t.z)
}

/// Trilinear weights of the 8 corners at local coordinates `t` (corner bit a = upper side on
/// axis a).
#[inline]
fn trilinear_weights(t: DVec3) -> [f64; 8] {
    let (x1, y1, z1) = (t.x, t.y, t.z);
    let (x0, y0, z0) = (1.0 - x1, 1.0 - y1, 1.0 - z1);
    let (a, b, c, d) = (x0 * y0, x1 * y0, x0 * y1, x1 * y1);
    [
        a * z0,
        b * z0,
        c * z0,
        d * z0,
        a * z1,
        b * z1,
        c * z1,
        d * z1,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interp::Sampler;
    use crate::model::{HierarchyBuilder, Samples};
    use crate::synthetic::{generate, SynthParams};

    /// The generated boxes with a vertex field that differs between patches at shared
    /// vertices (offset by patch id and level), so that the choice of the canonical source
    /// patch and level shows.
    fn inconsistent() -> std::sync::Arc<Hierarchy> {
        let like = generate(&SynthParams {
            seed: 4,
            root_cells: [12, 10, 8],
            ratios: vec![[2; 3], [4; 3]],
            spheres: 3,
            band: 0.1,
            ..Default::default()
        })
        .unwrap();
        let mut b = HierarchyBuilder::new(like.origin());
        let f = b.add_field("v", Centering::Vertex);
        for (l, lv) in like.levels().iter().enumerate() {
            b.add_level(lv.spacing, lv.ratio);
            for &p in &lv.patches {
                let bx = like.patch(p).cells;
                let m = b.add_patch(l, bx).unwrap();
                let vb = vertex_box(&bx);
                let vals = vb
                    .cells()
                    .map(|v| {
                        let x = [0, 1, 2].map(|a| v[a] as f64 * lv.spacing[a]);
                        x[0] - 0.5 * x[1] + x[2] * x[2] + 0.01 * p as f64 + 0.1 * l as f64
                    })
                    .collect();
                b.set_samples(f, l, m, bx, Samples::from_f64(vals)).unwrap();
            }
        }
        b.build().unwrap()
    }

    #[test]
    fn vertex_table_equals_sampler_at_every_used_vertex() {
        let h = inconsistent();
        let kd = KdTree::build(&h).unwrap();
        let mut checked = 0;
        for max_level in [h.finest_level(), 1, 0] {
            let all: Vec<(usize, usize)> = (0..h.num_patches())
                .filter(|&p| h.patch(p).level <= max_level)
                .flat_map(|p| [(p, max_level), (p, h.patch(p).level)])
                .collect();
            let mut cache = VertexCache::default();
            cache.fill(&kd, "v", &all).unwrap();
            let t = cache.table(h.field("v").unwrap(), max_level, &all);
            for pid in 0..h.num_patches() {
                let p = h.patch(pid);
                if p.level > max_level {
                    continue;
                }
                // Slot 0 (leaf blocks at depth max_level) and slot 1 (the patch's own level).
                for depth in [max_level, p.level] {
                    let vals = t.values(pid, depth);
                    let s = Sampler::new(&kd, "v", depth).unwrap();
                    let covered = if p.level < depth {
                        h.covered_mask(pid)
                    } else {
                        vec![false; p.cells.num_cells() as usize]
                    };
                    let vb = vertex_box(&p.cells);
                    let hl = h.level(p.level).spacing;
                    for (i, v) in vb.cells().enumerate() {
                        // Vertices of uncovered cells only (the ones rays read).
                        let used = (0..8).any(|oct| {
                            let c = [0, 1, 2].map(|a| v[a] - 1 + ((oct >> a) & 1) as i64);
                            p.cells.contains_cell(c) && !covered[p.cells.linear_index(c)]
                        });
                        if !used {
                            continue;
                        }
                        // (No cell holds a vertex on the upper domain faces.)
                        let x = [0, 1, 2].map(|a| v[a] as f64 * hl[a]);
                        let Some(want) = s.sample(x) else {
                            continue;
                        };
                        assert!(
                            (vals[i] - want).abs() < 1e-12,
                            "patch {pid} vertex {v:?} depth {depth}: {} vs {want}",
                            vals[i]
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 1000);
    }

    /// The cell → vertex resampling is C0 already: at full depth its canonical values are its
    /// samples bit for bit (what lets the cache skip computing them for a field marked
    /// canonical), so the cache keeps no copies and reads the samples themselves.
    #[test]
    fn resampled_fields_are_read_without_copies() {
        for h in crate::synthetic::test_set().unwrap() {
            let kd = KdTree::build(&h).unwrap();
            let rh = crate::interp::cell_to_vertex(&kd, "cell").unwrap();
            let rkd = kd.shared_with(&rh).unwrap();
            let f = rh.field("cell").unwrap();
            assert!(f.canonical && !h.field("vertex").unwrap().canonical);
            let max_level = rh.finest_level();
            for (p, samples) in f.data.iter().enumerate() {
                let Samples::F64(own) = samples else {
                    panic!("resampled samples are f64")
                };
                assert!(same_bits(own, &canonical_values(&rkd, f, p, max_level)));
            }
            let all: Vec<(usize, usize)> = (0..rh.num_patches()).map(|p| (p, max_level)).collect();
            let mut cache = VertexCache::default();
            cache.fill(&rkd, "cell", &all).unwrap();
            assert_eq!(cache.heap_bytes(), 0);
            let t = cache.table(f, max_level, &all);
            for (p, samples) in f.data.iter().enumerate() {
                let Samples::F64(own) = samples else {
                    panic!("resampled samples are f64")
                };
                assert_eq!(t.values(p, max_level), own.as_slice());
            }
            // The vertex field of the test set is not C0 across patches: copies are kept.
            let mut other = VertexCache::default();
            let all: Vec<(usize, usize)> = (0..h.num_patches()).map(|p| (p, max_level)).collect();
            other.fill(&kd, "vertex", &all).unwrap();
            assert!(other.heap_bytes() > 0);
        }
    }
}
