//! Inclusive integer cell boxes in one level's index space (thesis 2.2.2, eq. 2.5).

/// Inclusive cell box `[lo, hi]` in one level's integer index space.
///
/// A box with `hi < lo` along any axis is empty. Cells are ordered x fastest, then y,
/// then z (VTK's order), see [`IndexBox::linear_index`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct IndexBox {
    pub lo: [i64; 3],
    pub hi: [i64; 3],
}

impl IndexBox {
    pub fn new(lo: [i64; 3], hi: [i64; 3]) -> Self {
        Self { lo, hi }
    }

    pub fn is_empty(&self) -> bool {
        (0..3).any(|a| self.hi[a] < self.lo[a])
    }

    /// Number of cells along axis `a` (0 for an empty box).
    pub fn extent(&self, a: usize) -> i64 {
        (self.hi[a] - self.lo[a] + 1).max(0)
    }

    pub fn shape(&self) -> [i64; 3] {
        [self.extent(0), self.extent(1), self.extent(2)]
    }

    pub fn num_cells(&self) -> u64 {
        if self.is_empty() {
            0
        } else {
            (0..3).map(|a| self.extent(a) as u64).product()
        }
    }

    /// Number of cells, or vertices (`(n+1)` per axis) with `vertices`; `None` where the
    /// count or an extent does not fit in 64 bits (hostile input; `num_cells` would overflow).
    pub fn checked_count(&self, vertices: bool) -> Option<u64> {
        if self.is_empty() {
            return Some(0);
        }
        (0..3).try_fold(1u64, |n, a| {
            let e = self.hi[a]
                .checked_sub(self.lo[a])?
                .checked_add(1 + i64::from(vertices))?;
            n.checked_mul(e as u64)
        })
    }

    /// Number of vertices of the box's cells, `(n+1)` per axis.
    pub fn num_vertices(&self) -> u64 {
        if self.is_empty() {
            0
        } else {
            (0..3).map(|a| self.extent(a) as u64 + 1).product()
        }
    }

    pub fn intersect(&self, o: &IndexBox) -> Option<IndexBox> {
        let b = IndexBox {
            lo: [0, 1, 2].map(|a| self.lo[a].max(o.lo[a])),
            hi: [0, 1, 2].map(|a| self.hi[a].min(o.hi[a])),
        };
        if b.is_empty() {
            None
        } else {
            Some(b)
        }
    }

    /// Smallest box containing both.
    pub fn union_bounds(&self, o: &IndexBox) -> IndexBox {
        IndexBox {
            lo: [0, 1, 2].map(|a| self.lo[a].min(o.lo[a])),
            hi: [0, 1, 2].map(|a| self.hi[a].max(o.hi[a])),
        }
    }

    pub fn contains_cell(&self, c: [i64; 3]) -> bool {
        (0..3).all(|a| self.lo[a] <= c[a] && c[a] <= self.hi[a])
    }

    pub fn contains_box(&self, o: &IndexBox) -> bool {
        o.is_empty() || (0..3).all(|a| self.lo[a] <= o.lo[a] && o.hi[a] <= self.hi[a])
    }

    /// The same region at a level refined by `r` (eq. 2.4: each cell becomes r³ cells).
    pub fn refine(&self, r: [i64; 3]) -> IndexBox {
        IndexBox {
            lo: [0, 1, 2].map(|a| self.lo[a] * r[a]),
            hi: [0, 1, 2].map(|a| (self.hi[a] + 1) * r[a] - 1),
        }
    }

    /// The coarse cells (at a level coarser by `r`) that contain this box's cells.
    pub fn coarsen(&self, r: [i64; 3]) -> IndexBox {
        IndexBox {
            lo: [0, 1, 2].map(|a| self.lo[a].div_euclid(r[a])),
            hi: [0, 1, 2].map(|a| self.hi[a].div_euclid(r[a])),
        }
    }

    /// True if the box is a union of whole coarse cells of a level coarser by `r`.
    pub fn is_aligned(&self, r: [i64; 3]) -> bool {
        (0..3).all(|a| self.lo[a].rem_euclid(r[a]) == 0 && (self.hi[a] + 1).rem_euclid(r[a]) == 0)
    }

    /// Position of cell `c` in an x-fastest array over this box.
    pub fn linear_index(&self, c: [i64; 3]) -> usize {
        let s = self.shape();
        ((c[0] - self.lo[0]) + s[0] * ((c[1] - self.lo[1]) + s[1] * (c[2] - self.lo[2]))) as usize
    }

    /// Iterates over the cells, x fastest.
    pub fn cells(&self) -> Cells {
        Cells {
            b: *self,
            next: (!self.is_empty()).then_some(self.lo),
        }
    }
}

/// The cells of an [`IndexBox`], x fastest ([`IndexBox::cells`]). Advanced by carrying from
/// x to y to z, not by dividing a linear index: the integer divisions cost more than the
/// loop bodies of the hot per-cell passes (isosurfaces, resampling) that use it.
#[derive(Clone, Debug)]
pub struct Cells {
    b: IndexBox,
    next: Option<[i64; 3]>,
}

impl Iterator for Cells {
    type Item = [i64; 3];

    #[inline]
    fn next(&mut self) -> Option<[i64; 3]> {
        let c = self.next?;
        let mut n = c;
        self.next = 'carry: {
            for a in 0..3 {
                if n[a] < self.b.hi[a] {
                    n[a] += 1;
                    break 'carry Some(n);
                }
                n[a] = self.b.lo[a];
            }
            None
        };
        Some(c)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = match self.next {
            None => 0,
            Some(c) => self.b.num_cells() as usize - self.b.linear_index(c),
        };
        (n, Some(n))
    }
}

impl ExactSizeIterator for Cells {}

impl std::fmt::Display for IndexBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{},{},{}]..[{},{},{}]",
            self.lo[0], self.lo[1], self.lo[2], self.hi[0], self.hi[1], self.hi[2]
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_run_x_fastest_in_linear_index_order() {
        for b in [
            IndexBox::new([-2, 0, 3], [1, 4, 5]),
            IndexBox::new([7, 7, 7], [7, 7, 7]),
            IndexBox::new([0, 0, 0], [0, 3, 0]),
            IndexBox::new([0, 0, 0], [-1, 3, 2]),
        ] {
            let cells: Vec<[i64; 3]> = b.cells().collect();
            assert_eq!(cells.len() as u64, b.num_cells());
            assert_eq!(b.cells().len(), cells.len());
            for (i, c) in cells.iter().enumerate() {
                assert!(b.contains_cell(*c));
                assert_eq!(b.linear_index(*c), i);
            }
            let mut it = b.cells();
            it.next();
            assert_eq!(it.len(), cells.len().saturating_sub(1));
        }
    }

    #[test]
    fn refine_coarsen_roundtrip_and_alignment() {
        let b = IndexBox::new([-2, 0, 3], [1, 4, 3]);
        let f = b.refine([2, 4, 2]);
        assert_eq!(f, IndexBox::new([-4, 0, 6], [3, 19, 7]));
        assert!(f.is_aligned([2, 4, 2]));
        assert_eq!(f.coarsen([2, 4, 2]), b);
        assert!(!IndexBox::new([1, 0, 0], [2, 1, 1]).is_aligned([2, 2, 2]));
        assert_eq!(f.num_cells(), b.num_cells() * 16);
    }

    #[test]
    fn cells_iterate_in_linear_order() {
        let b = IndexBox::new([1, -1, 2], [3, 0, 4]);
        for (n, c) in b.cells().enumerate() {
            assert_eq!(b.linear_index(c), n);
            assert!(b.contains_cell(c));
        }
        assert_eq!(b.cells().count() as u64, b.num_cells());
        assert!(IndexBox::new([0, 0, 0], [-1, 0, 0]).is_empty());
        assert_eq!(IndexBox::new([0, 0, 0], [-1, 0, 0]).cells().count(), 0);
    }
}
