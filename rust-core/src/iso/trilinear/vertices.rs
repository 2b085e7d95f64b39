//! The values of the trilinear path's lattice vertices and the leaf levels around them
//! (thesis 5.4.3.2): every lattice vertex has one value, whichever cell uses it — the raw
//! sample of the finest level among the leaf cells around it — read once per work unit.

use super::{Own, Scratch, Trilinear};
use crate::decompose::{Block, KdTree};
use crate::interp::canonical::vertex_box;
use crate::iso::lattice::Loc;
use crate::model::IndexBox;
use crate::weld::WeldMap;

/// Marks an octant outside the domain in [`VInfo::levels`].
pub(super) const OUTSIDE: u16 = u16::MAX;

/// A lattice vertex: the levels of the 8 leaf cells around it (octant `o` holds the cell
/// `vf − 1 + ((o >> a) & 1)` per axis) and its value. Levels as u16 (saturated below
/// [`OUTSIDE`], far beyond any hierarchy) keep the per-thread cache of these small.
#[derive(Clone, Copy, Debug)]
pub(super) struct VInfo {
    levels: [u16; 8],
    pub(super) val: f64,
}

/// The finest cells just outside one side `(a, up)` of a unit's block, at the octants of the
/// unit's vertices there: per in-plane axis `u = (a+1) % 3`, `w = (a+2) % 3`, position
/// `2k + e` is the cell `(vlo + k)·s − 1 + e` (the two around the unit's `k`-th vertex);
/// each entry the level and patch of the leaf holding that cell, `None` outside the domain.
#[derive(Default)]
pub(super) struct Side {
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
pub(super) struct VKey([i64; 3]);

impl std::hash::Hash for VKey {
    #[inline]
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        for x in self.0 {
            state.write_u64(x as u64);
        }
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
    pub(super) fn contact_range(
        &self,
        b: &Block,
        sm: [i64; 3],
        lo: [i64; 3],
        hi: [i64; 3],
    ) -> (f64, f64) {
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
    pub(super) fn cached_info(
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

    /// The values of the lattice vertices of the unit (the corners of the cells of `sub`)
    /// into `sc.vals`, and per vertex the octants around it that hold a finer leaf into
    /// `sc.finer`: each vertex is read once, not once per cell corner (up to 8 times). A
    /// vertex strictly inside the block (lo < v ≤ hi) is surrounded by the block's own cells:
    /// its patch sample, no finer octant. Any other is on the block's boundary ([`Trilinear::side_info`]).
    pub(super) fn corners(&self, loc: &mut Loc, own: &Own, sub: &IndexBox, sc: &mut Scratch) {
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
}
