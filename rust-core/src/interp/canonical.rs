//! The canonical value of a lattice vertex: one value per vertex, whichever cell asks, so that
//! piecewise trilinear interpolation is C0 across level boundaries (thesis 5.3.0.1, Fig. 5.4).
//!
//! * A dangling vertex (inside a face or edge of a coarser leaf cell around it) is made a
//!   *dependent node*: its value is the trilinear interpolant of the coarsest such cell at the
//!   vertex, whose corners are canonical values again. The coarse interpolant restricted to the
//!   face is bilinear, so the fine cells' face interpolants reproduce it and no crack opens.
//!   Recursion ends because every step goes to a strictly coarser level.
//! * Any other vertex is a corner of every leaf cell around it; its value comes from one
//!   source chosen by the caller ([`canonical`]'s `leaf`), e.g. the finest level's sample (the
//!   white circles of Fig. 5.4, which restriction makes agree between levels).
//!
//! Vertices are given in finest-lattice units (vertex index × [`KdTree::scale`]), so vertices of
//! all levels share one integer space and the classification is exact.

use crate::decompose::{Block, KdTree, Locator};
use crate::model::{Field, IndexBox};

/// The leaf blocks (of levels ≤ a maximal search depth) holding the 8 finest-lattice cells
/// around a finest-lattice vertex — the same point locations as
/// [`crate::decompose::classify_vertex`], but keeping the blocks, because the canonical rule
/// needs their patches and cells, not only the vertex class.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Around {
    /// Octant `o` holds the cell `vf − 1 + ((o >> a) & 1)` per axis `a`; `None` outside the
    /// domain.
    pub blocks: [Option<Block>; 8],
}

impl Around {
    pub fn gather(loc: &mut Locator, vf: [i64; 3]) -> Around {
        let kd = loc.kd();
        let mut blocks: [Option<Block>; 8] = [None; 8];
        for oct in 0..8 {
            let c = octant_cell(vf, oct);
            // The 8 cells mostly lie in 1–4 blocks, so the blocks of the octants before this
            // one (differing on one axis) are tried first. The blocks of one search depth
            // partition the domain, so one holding the cell is the located block (speed only).
            let near = [1, 2, 4]
                .into_iter()
                .filter(|&bit| oct & bit != 0)
                .filter_map(|bit| blocks[oct ^ bit])
                .find(|b| {
                    let s = kd.scale(b.level);
                    (0..3)
                        .all(|a| b.cells.lo[a] * s[a] <= c[a] && c[a] < (b.cells.hi[a] + 1) * s[a])
                });
            blocks[oct] = near.or_else(|| loc.locate(c));
        }
        Around { blocks }
    }
    /// Finest level among the leaf cells around the vertex; `None` outside the domain.
    pub fn finest(&self) -> Option<usize> {
        self.blocks.iter().flatten().map(|b| b.level).max()
    }

    /// Coarsest level among the leaf cells around the vertex.
    pub fn coarsest(&self) -> Option<usize> {
        self.blocks.iter().flatten().map(|b| b.level).min()
    }

    /// Lowest global patch id among the blocks of `level` around the vertex. Patches of one
    /// level are disjoint, so every level-`level` patch having the vertex on its box contains
    /// one of these cells: this is the lowest-id such patch.
    pub fn lowest_patch(&self, level: usize) -> Option<usize> {
        self.blocks
            .iter()
            .flatten()
            .filter(|b| b.level == level)
            .map(|b| b.patch)
            .min()
    }

    /// The coarsest leaf cell around the vertex for which it is dangling (not on that level's
    /// lattice): its block and its cell index on the block's level. Several cells of that
    /// level may qualify; they share the face or edge holding the vertex, so their
    /// interpolants agree there and the first octant is taken for determinism.
    pub fn coarsest_dangling(&self, kd: &KdTree, vf: [i64; 3]) -> Option<(Block, [i64; 3])> {
        let coarsest = self.coarsest()?;
        // Lattices nest, so the vertex is dangling for exactly the cells coarser than the
        // coarsest level whose lattice holds it; one lattice test per level, not per cell.
        let on_lattice = |l: usize| {
            let s = kd.scale(l);
            (0..3).all(|a| vf[a].rem_euclid(s[a]) == 0)
        };
        if on_lattice(coarsest) {
            return None;
        }
        let (oct, b) = self
            .blocks
            .iter()
            .enumerate()
            .filter_map(|(o, b)| b.map(|b| (o, b)))
            .find(|(_, b)| b.level == coarsest)?;
        let s = kd.scale(b.level);
        let c = octant_cell(vf, oct);
        Some((b, [0, 1, 2].map(|a| c[a].div_euclid(s[a]))))
    }
}

/// The finest-lattice cell of octant `oct` around finest-lattice vertex `vf`.
#[inline]
pub(crate) fn octant_cell(vf: [i64; 3], oct: usize) -> [i64; 3] {
    [0, 1, 2].map(|a| vf[a] - 1 + ((oct >> a) & 1) as i64)
}

/// The canonical value at finest-lattice vertex `vf` among leaf cells of levels ≤ the
/// locator's search depth. `leaf(vf, around)` supplies the value of a non-dangling vertex.
/// `None` outside the domain.
pub(crate) fn canonical<F>(loc: &mut Locator, vf: [i64; 3], leaf: &F) -> Option<f64>
where
    F: Fn([i64; 3], &Around) -> f64,
{
    let around = Around::gather(loc, vf);
    canonical_with(loc, vf, &around, leaf)
}

/// The value of a non-dangling vertex of vertex field `field`: the sample of the finest level
/// among the leaf cells around it, from that level's lowest-id patch there, so that every cell
/// sharing the vertex uses the same number (5.3.0.1: the white circles must coincide).
pub(crate) fn finest_sample(kd: &KdTree, field: &Field, vf: [i64; 3], around: &Around) -> f64 {
    let Some((l, patch)) = around
        .finest()
        .and_then(|l| around.lowest_patch(l).map(|p| (l, p)))
    else {
        return f64::NAN;
    };
    let s = kd.scale(l);
    let vb = vertex_box(&kd.hierarchy().patch(patch).cells);
    // Not dangling, so `vf` lies on level l's lattice and the division is exact.
    field.data[patch].get(vb.linear_index([0, 1, 2].map(|a| vf[a] / s[a])))
}

/// The vertex box of cell box `cells`: vertex fields store one sample per cell corner.
pub(crate) fn vertex_box(cells: &IndexBox) -> IndexBox {
    IndexBox::new(cells.lo, cells.hi.map(|x| x + 1))
}

/// The canonical value of vertex field `field` at finest-lattice vertex `vf` (what
/// [`crate::interp::Sampler`] interpolates between); `None` outside the domain.
pub(crate) fn vertex_field_value(loc: &mut Locator, field: &Field, vf: [i64; 3]) -> Option<f64> {
    let kd = loc.kd();
    canonical(loc, vf, &|v: [i64; 3], around: &Around| {
        finest_sample(kd, field, v, around)
    })
}

/// [`canonical`] with the vertex's surroundings already located (with the same depth).
pub(crate) fn canonical_with<F>(
    loc: &mut Locator,
    vf: [i64; 3],
    around: &Around,
    leaf: &F,
) -> Option<f64>
where
    F: Fn([i64; 3], &Around) -> f64,
{
    let kd = loc.kd();
    // A corner of an in-domain cell is in the domain; NaN would only flag a broken tree.
    dependent_or_leaf(kd, vf, around, leaf, |_, cv| {
        canonical(loc, cv, leaf).unwrap_or(f64::NAN)
    })
}

/// The canonical rule at finest-lattice vertex `vf` with located surroundings `around`: the
/// dependent value of the coarsest leaf cell for which the vertex dangles, or else
/// `leaf(vf, around)`; `None` outside the domain. `corner(block, cv)` supplies the canonical
/// value of that cell's corner `cv` (finest-lattice units; `block` holds the cell), so that a
/// caller holding those values already need not classify the corners again.
pub(crate) fn dependent_or_leaf<F, C>(
    kd: &KdTree,
    vf: [i64; 3],
    around: &Around,
    leaf: &F,
    mut corner: C,
) -> Option<f64>
where
    F: Fn([i64; 3], &Around) -> f64,
    C: FnMut(&Block, [i64; 3]) -> f64,
{
    around.finest()?;
    match around.coarsest_dangling(kd, vf) {
        Some((b, cell)) => Some(cell_interpolant(kd, b.level, cell, vf, |cv| corner(&b, cv))),
        None => Some(leaf(vf, around)),
    }
}

/// The trilinear interpolant of level-`level` cell `cell`, whose corners carry the canonical
/// values `corner(cv)`, at finest-lattice vertex `vf` on the cell's closure (the dependent-node
/// rule of 5.3). Only corners of the face or edge holding `vf` have non-zero weight; the others
/// are not visited, which keeps the recursion to 4 (face) or 2 (edge) corners per step.
fn cell_interpolant<C>(
    kd: &KdTree,
    level: usize,
    cell: [i64; 3],
    vf: [i64; 3],
    mut corner: C,
) -> f64
where
    C: FnMut([i64; 3]) -> f64,
{
    let s = kd.scale(level);
    // Exact local coordinates num/s ∈ [0, 1] per axis.
    let num = [0, 1, 2].map(|a| vf[a] - cell[a] * s[a]);
    let mut acc = 0.0;
    for c in 0..8 {
        let mut w = 1.0;
        for a in 0..3 {
            let n = if (c >> a) & 1 == 1 {
                num[a]
            } else {
                s[a] - num[a]
            };
            w *= n as f64 / s[a] as f64;
        }
        if w == 0.0 {
            continue;
        }
        acc += w * corner([0, 1, 2].map(|a| (cell[a] + ((c >> a) & 1) as i64) * s[a]));
    }
    acc
}

/// Trilinear weights of the 8 corners of a cell at local coordinates `t`, corner bit `a` set
/// meaning the upper side on axis `a` (the ordering [`octant_cell`] uses too).
#[inline]
pub(crate) fn trilinear_weights(t: [f64; 3]) -> [f64; 8] {
    let mut w = [0.0; 8];
    for (c, wc) in w.iter_mut().enumerate() {
        let mut x = 1.0;
        for (a, ta) in t.iter().enumerate() {
            x *= if (c >> a) & 1 == 1 { *ta } else { 1.0 - ta };
        }
        *wc = x;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_sum_to_one_and_pick_corners() {
        let w = trilinear_weights([0.25, 0.5, 1.0]);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        // z = 1: only upper-z corners.
        assert!(w[..4].iter().all(|x| *x == 0.0));
        let w = trilinear_weights([1.0, 0.0, 1.0]);
        assert_eq!(w[0b101], 1.0);
    }

    #[test]
    fn cached_location_equals_kd_location() {
        let h = crate::synthetic::generate(&crate::synthetic::SynthParams::default()).unwrap();
        let kd = KdTree::build(&h).unwrap();
        let n = 16 * kd.scale(0)[0];
        let mut rng = crate::synthetic::Rng::new(11);
        for m in 0..h.num_levels() {
            let mut loc = Locator::new(&kd, m);
            let mut c = [0i64; 3];
            for _ in 0..20_000 {
                // A random walk (cache hits) with jumps (misses), partly outside the domain.
                if rng.below(50) == 0 {
                    c = [0, 1, 2].map(|_| rng.below(n as u64 + 4) as i64 - 2);
                } else {
                    c[rng.below(3) as usize] += rng.below(3) as i64 - 1;
                }
                assert_eq!(loc.locate(c), kd.locate_cell(c, m), "cell {c:?} depth {m}");
            }
        }
    }

    #[test]
    fn gathered_blocks_equal_kd_location() {
        let h = crate::synthetic::generate(&crate::synthetic::SynthParams::default()).unwrap();
        let kd = KdTree::build(&h).unwrap();
        let n = 16 * kd.scale(0)[0];
        let mut rng = crate::synthetic::Rng::new(5);
        for m in 0..h.num_levels() {
            let mut loc = Locator::new(&kd, m);
            for _ in 0..5_000 {
                // Vertices on coarse lattices lie on block faces, edges and corners more often.
                let s = kd.scale(rng.below(h.num_levels() as u64) as usize);
                let v = [0, 1, 2].map(|a| (rng.below((n / s[a] + 2) as u64) as i64 - 1) * s[a]);
                let around = Around::gather(&mut loc, v);
                for (oct, b) in around.blocks.iter().enumerate() {
                    assert_eq!(*b, kd.locate_cell(octant_cell(v, oct), m), "{v:?} {oct}");
                }
            }
        }
    }

    #[test]
    fn octant_cells_surround_the_vertex() {
        let v = [4, -2, 0];
        let cells: Vec<_> = (0..8).map(|o| octant_cell(v, o)).collect();
        assert_eq!(cells[0], [3, -3, -1]);
        assert_eq!(cells[7], [4, -2, 0]);
    }
}
