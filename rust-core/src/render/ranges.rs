//! Value ranges of a patch's samples per macro-cell (8³ cells), the data side of empty-space
//! skipping: computed once per array (and, for vertex data, per search depth of the canonical
//! values, 5.3), independent of camera and transfer function, so a transfer-function change
//! costs no pass over the data (the classification side is [`super::skip`]).
//!
//! Why macro-cells of the patch lattice and not of each kd block: the raycaster marches the
//! consecutive kd blocks of one patch as one segment over the patch's lattice (see
//! `pixel.rs`), so the patch lattice is the grid a sample position is located in; a kd block
//! is a box of that lattice and its range is the union of the macro-cells it meets
//! ([`MacroRanges::box_range`]), which is how the contour skips blocks (thesis 4.4.1: the
//! "min–max" information per brick).
//!
//! Conservative for what the sampler evaluates: a sample at lattice position x reads cell
//! c = clamp(⌊x⌋) only (cell data, nearest neighbour) or the 8 vertices c … c + 1 of that
//! cell (vertex data, trilinear on the canonical values, 5.3). So the range of a macro-cell
//! of vertex data covers the vertices of its cells, i.e. the macro-cell's vertex box grown by
//! one sample on the high side, and the interpolated value of any position whose cell lies in
//! the macro-cell is a convex combination of values in the range. Non-finite samples are left
//! out: any interpolation that touches one is non-finite, which the classification makes
//! transparent.

use std::collections::HashMap;
use std::sync::{Arc, Weak};

use rayon::prelude::*;

use super::sample::VertexTable;
use crate::model::{Centering, Field, Hierarchy, Samples};

/// Edge of a macro-cell in cells. 8³ keeps the range table at 1/512 of the samples (two f64
/// per macro-cell) while a ray crosses ~16 fixed steps per macro-cell at the default step.
pub(crate) const MACRO: i64 = 8;

/// [min, max] of the finite values met; `min > max` when there are none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Range {
    pub min: f64,
    pub max: f64,
}

impl Range {
    pub const EMPTY: Range = Range {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
    };

    #[inline]
    fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.min = self.min.min(v);
            self.max = self.max.max(v);
        }
    }

    pub fn union(self, o: Range) -> Range {
        Range {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    pub fn is_empty(&self) -> bool {
        !(self.min <= self.max)
    }
}

/// The value ranges of one patch array per macro-cell of its cell lattice, x fastest.
#[derive(Clone, Debug)]
pub(crate) struct MacroRanges {
    /// Macro-cells per axis, ⌈cells / 8⌉.
    pub dims: [i64; 3],
    pub ranges: Vec<Range>,
    /// Union of all.
    pub whole: Range,
}

impl MacroRanges {
    /// Ranges of an array over a patch of `cells` cells per axis, with `centering` telling
    /// whether `value(i)` (linear index, x fastest) runs over the cells or the vertices
    /// (`cells + 1` per axis). Indices past `len` read as missing (non-finite): the
    /// sampler reads NaN there too.
    pub fn new(
        cells: [i64; 3],
        centering: Centering,
        len: usize,
        value: impl Fn(usize) -> f64,
    ) -> MacroRanges {
        let dims = cells.map(|n| (n.max(0) + MACRO - 1) / MACRO);
        let count = (dims[0] * dims[1] * dims[2]).max(0) as usize;
        let mut ranges = vec![Range::EMPTY; count];
        let grow = i64::from(centering == Centering::Vertex);
        let shape = cells.map(|n| n.max(0) + grow);
        let (sx, sy) = (shape[0], shape[0] * shape[1]);
        // Macro-cells holding sample index v along one axis: its cell's (v / 8) for cells;
        // for vertices also the macro-cell below when v is on a macro-cell face (a vertex
        // on the face belongs to the cells on both sides).
        let holders = |v: i64, a: usize| -> ([i64; 2], usize) {
            let m = (v / MACRO).min(dims[a] - 1);
            if grow == 1 && v % MACRO == 0 && v > 0 && m != v / MACRO - 1 {
                ([m, v / MACRO - 1], 2)
            } else {
                ([m, m], 1)
            }
        };
        for z in 0..shape[2] {
            let (hz, nz) = holders(z, 2);
            for y in 0..shape[1] {
                let (hy, ny) = holders(y, 1);
                for x in 0..shape[0] {
                    let i = (x + sx * y + sy * z) as usize;
                    let v = if i < len { value(i) } else { f64::NAN };
                    if !v.is_finite() {
                        continue;
                    }
                    let (hx, nx) = holders(x, 0);
                    for &mz in &hz[..nz] {
                        for &my in &hy[..ny] {
                            for &mx in &hx[..nx] {
                                let m = (mx + dims[0] * (my + dims[1] * mz)) as usize;
                                ranges[m].add(v);
                            }
                        }
                    }
                }
            }
        }
        let whole = ranges.iter().fold(Range::EMPTY, |a, &r| a.union(r));
        MacroRanges {
            dims,
            ranges,
            whole,
        }
    }

    /// Ranges of `field`'s own samples of `patch`.
    pub fn of_samples(h: &Hierarchy, field: &Field, patch: usize) -> MacroRanges {
        let cells = h.patch(patch).cells.shape();
        match &field.data[patch] {
            Samples::F32(v) => {
                MacroRanges::new(cells, field.centering, v.len(), |i| f64::from(v[i]))
            }
            Samples::F64(v) => MacroRanges::new(cells, field.centering, v.len(), |i| v[i]),
        }
    }

    /// Ranges of vertex values `vals` over a patch of `cells` cells (the canonical values of
    /// one search depth).
    pub fn of_vertices(cells: [i64; 3], vals: &[f64]) -> MacroRanges {
        MacroRanges::new(cells, Centering::Vertex, vals.len(), |i| vals[i])
    }

    /// The macro-cell index of macro coordinates `m` (each in 0..dims).
    #[inline(always)]
    pub fn index(&self, m: [i64; 3]) -> usize {
        (m[0] + self.dims[0] * (m[1] + self.dims[1] * m[2])) as usize
    }

    /// The union of the ranges of the macro-cells meeting the cell box [lo, hi] (offsets in
    /// the patch, inclusive; clamped to the patch): what any sample inside the box can be.
    pub fn box_range(&self, lo: [i64; 3], hi: [i64; 3]) -> Range {
        let m0 = [0, 1, 2].map(|a| (lo[a] / MACRO).clamp(0, self.dims[a] - 1));
        let m1 = [0, 1, 2].map(|a| (hi[a] / MACRO).clamp(0, self.dims[a] - 1));
        let mut r = Range::EMPTY;
        if self.ranges.is_empty() {
            return r;
        }
        for z in m0[2]..=m1[2] {
            for y in m0[1]..=m1[1] {
                for x in m0[0]..=m1[0] {
                    r = r.union(self.ranges[self.index([x, y, z])]);
                }
            }
        }
        r
    }
}

/// Macro-cell ranges per field, patch and search depth (cell data: depth 0, its samples do
/// not depend on it; vertex data: the depth of the canonical values the frame reads), kept
/// from frame to frame like the canonical values themselves, and bound to one hierarchy in
/// the same way (a [`Weak`] identity).
#[derive(Default)]
pub(crate) struct RangeCache {
    hierarchy: Weak<Hierarchy>,
    fields: HashMap<String, HashMap<(usize, usize), MacroRanges>>,
}

impl RangeCache {
    /// The key a (patch, depth) pair of `field` is kept under.
    fn key(field: &Field, (p, d): (usize, usize)) -> (usize, usize) {
        match field.centering {
            Centering::Cell => (p, 0),
            Centering::Vertex => (p, d),
        }
    }

    /// Computes the missing ranges of the (patch, depth) pairs `needed` of `field`, patches in
    /// parallel (a patch's ranges depend on its samples only, so nothing depends on the
    /// thread count). Vertex data reads the frame's canonical values `vertices`.
    pub fn fill(
        &mut self,
        h: &Arc<Hierarchy>,
        field: &Field,
        needed: &[(usize, usize)],
        vertices: Option<&VertexTable>,
    ) {
        if !Weak::ptr_eq(&self.hierarchy, &Arc::downgrade(h)) {
            self.fields.clear();
            self.hierarchy = Arc::downgrade(h);
        }
        let have = self.fields.entry(field.name.clone()).or_default();
        let mut missing: Vec<(usize, usize)> = needed
            .iter()
            .map(|&k| Self::key(field, k))
            .filter(|k| !have.contains_key(k))
            .collect();
        missing.sort_unstable();
        missing.dedup();
        let made: Vec<MacroRanges> = missing
            .par_iter()
            .map(|&(p, d)| match (field.centering, vertices) {
                (Centering::Vertex, Some(t)) => {
                    MacroRanges::of_vertices(h.patch(p).cells.shape(), t.values(p, d))
                }
                _ => MacroRanges::of_samples(h, field, p),
            })
            .collect();
        have.extend(missing.into_iter().zip(made));
    }

    /// The ranges of (patch, depth) of `field`, if filled.
    pub fn get(&self, field: &Field, k: (usize, usize)) -> Option<&MacroRanges> {
        self.fields.get(&field.name)?.get(&Self::key(field, k))
    }

    /// Bytes of the ranges held.
    pub fn heap_bytes(&self) -> usize {
        self.fields
            .values()
            .flat_map(|m| m.values())
            .map(|r| std::mem::size_of_val(r.ranges.as_slice()))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: the range of a macro-cell is that of every sample any position in it
    /// reads (cells of the macro-cell; for vertex data their 8 corners).
    fn brute(cells: [i64; 3], c: Centering, vals: &[f64], m: [i64; 3]) -> Range {
        let grow = i64::from(c == Centering::Vertex);
        let shape = cells.map(|n| n + grow);
        let mut r = Range::EMPTY;
        for z in m[2] * MACRO..((m[2] + 1) * MACRO).min(cells[2]) {
            for y in m[1] * MACRO..((m[1] + 1) * MACRO).min(cells[1]) {
                for x in m[0] * MACRO..((m[0] + 1) * MACRO).min(cells[0]) {
                    for o in 0..(1 << (3 * grow)) {
                        let v = [x + (o & 1), y + ((o >> 1) & 1), z + ((o >> 2) & 1)];
                        r.add(vals[(v[0] + shape[0] * (v[1] + shape[1] * v[2])) as usize]);
                    }
                }
            }
        }
        r
    }

    #[test]
    fn macro_ranges_hold_every_sample_an_interpolation_reads() {
        let mut rng = crate::synthetic::Rng::new(5);
        for cells in [[1, 1, 1], [8, 8, 8], [9, 17, 3], [16, 7, 24], [20, 20, 20]] {
            for c in [Centering::Cell, Centering::Vertex] {
                let grow = i64::from(c == Centering::Vertex);
                let n = cells.map(|x| x + grow).iter().product::<i64>() as usize;
                let mut vals: Vec<f64> = (0..n).map(|_| rng.unit() * 10.0 - 5.0).collect();
                // A few non-finite samples are left out of the ranges.
                vals[n / 3] = f64::NAN;
                vals[n / 2] = f64::INFINITY;
                let mr = MacroRanges::new(cells, c, n, |i| vals[i]);
                let mut whole = Range::EMPTY;
                for z in 0..mr.dims[2] {
                    for y in 0..mr.dims[1] {
                        for x in 0..mr.dims[0] {
                            let want = brute(cells, c, &vals, [x, y, z]);
                            assert_eq!(mr.ranges[mr.index([x, y, z])], want, "{cells:?} {c:?}");
                            whole = whole.union(want);
                        }
                    }
                }
                assert_eq!(mr.whole, whole);
                assert_eq!(mr.box_range([0; 3], cells.map(|x| x - 1)), whole);
            }
        }
        // A short array reads as missing samples, not out of bounds.
        let mr = MacroRanges::new([4, 4, 4], Centering::Vertex, 0, |_| 1.0);
        assert!(mr.whole.is_empty());
    }
}
