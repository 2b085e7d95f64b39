//! Value ranges of a patch array per macro-cell (8³ cells of the patch's lattice): what every
//! sample an interpolation inside a macro-cell can read lies in its range, so a consumer can
//! tell from a few ranges that a box of cells cannot hold a value — the raycaster's empty
//! space (thesis 4.4: value ranges per brick, here per macro-cell of the hierarchy's own
//! patches) and the isosurface's work units that no isovalue crosses (5.4.3).
//!
//! Conservative for what the samplers evaluate: a sample at lattice position x reads cell
//! c = clamp(⌊x⌋) only (cell data, nearest neighbour) or the 8 vertices c … c + 1 of that
//! cell (vertex data, trilinear, 5.3). So the range of a macro-cell of vertex data covers the
//! vertices of its cells, i.e. the macro-cell's vertex box grown by one sample on the high
//! side, and the interpolated value of any position whose cell lies in the macro-cell is a
//! convex combination of values in the range. Non-finite samples are left out: any
//! interpolation that touches one is non-finite.

use crate::model::{Centering, Field, Hierarchy, Samples};

/// Edge of a macro-cell in cells. 8³ keeps the range table at 1/512 of the samples (two f64
/// per macro-cell) while a ray crosses ~16 fixed steps per macro-cell at the default step.
pub const MACRO: i64 = 8;

/// [min, max] of the finite values met; `min > max` when there are none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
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
        // Also true for NaN bounds (never made here: non-finite samples are left out).
        self.min
            .partial_cmp(&self.max)
            .is_none_or(|o| o == std::cmp::Ordering::Greater)
    }
}

/// The value ranges of one patch array per macro-cell of its cell lattice, x fastest.
#[derive(Clone, Debug)]
pub struct MacroRanges {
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
