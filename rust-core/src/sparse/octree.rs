//! The octree cover of the relevant cells (thesis 4.4.4), built for comparison with the AMR
//! cover: blocks of a fixed power-of-two edge that hold a relevant cell are the leaves;
//! bottom-up, a node whose sub-branch covers at least `fill` of its volume becomes one leaf
//! (`fill` = 1 is the thesis' "all its subnodes are leaves" rule; smaller values are the
//! ratio threshold r(B_m), read as: prune a sub-branch that covers most of its node).

use rayon::prelude::*;

use super::relevance::Criterion;
use super::volume::UniformVolume;
use crate::model::IndexBox;
use crate::Error;

/// Octree parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OctreeParams {
    /// Edge of the smallest leaves in cells, a power of two ≥ 2 (what texture bricks need).
    pub leaf: i64,
    /// Ratio threshold in (0, 1]: a node whose leaves cover at least this fraction of it
    /// becomes a leaf.
    pub fill: f64,
}

impl Default for OctreeParams {
    fn default() -> Self {
        OctreeParams {
            leaf: 16,
            fill: 1.0,
        }
    }
}

impl OctreeParams {
    pub(crate) fn validate(&self) -> Result<(), Error> {
        if !(self.leaf >= 2 && (self.leaf as u64).is_power_of_two() && self.leaf <= 1 << 12) {
            return Err(Error::InvalidArgument(format!(
                "octree leaf edge {} must be a power of two in 2..=4096",
                self.leaf
            )));
        }
        if !(self.fill > 0.0 && self.fill <= 1.0) {
            return Err(Error::InvalidArgument(format!(
                "octree fill ratio {} must lie in (0, 1]",
                self.fill
            )));
        }
        Ok(())
    }
}

/// The octree's leaves as boxes of finest cells, in depth-first order (aligned to
/// `params.leaf`; the last ones along an axis may reach past the volume into its padding).
pub(crate) fn octree_leaves(
    vol: &UniformVolume,
    criterion: &Criterion,
    params: &OctreeParams,
) -> Result<Vec<IndexBox>, Error> {
    params.validate()?;
    let (n, s) = (vol.cells(), params.leaf);
    let g = n.map(|c| (c + s - 1) / s);
    let map = |v: f64| criterion.map(v);
    // Which leaf blocks hold a relevant cell of the volume: per slab of blocks along z, the
    // relevance of each cell row marks the blocks it passes through.
    let occupied: Vec<bool> = (0..g[2])
        .into_par_iter()
        .flat_map_iter(|bz| {
            let mut marks = vec![false; (g[0] * g[1]) as usize];
            let mut row = Vec::new();
            for z in bz * s..((bz + 1) * s).min(n[2]) {
                for y in 0..n[1] {
                    vol.row_ranges([0, n[0] - 1], y, z, &map, &mut row);
                    let by = (y / s) * g[0];
                    for (x, r) in row.iter().enumerate() {
                        if criterion.relevant(*r) {
                            marks[(by + x as i64 / s) as usize] = true;
                        }
                    }
                }
            }
            marks
        })
        .collect();
    let size = g.iter().copied().max().unwrap_or(1).max(1) as u64;
    let root = size.next_power_of_two() as i64;
    let mut leaves = Vec::new();
    node([0; 3], root, g, &occupied, params.fill, &mut leaves);
    Ok(leaves
        .into_iter()
        .map(|b| IndexBox::new(b.lo.map(|x| x * s), b.hi.map(|x| (x + 1) * s - 1)))
        .collect())
}

/// Appends the leaves of the node at `o` (in leaf blocks) with edge `size` to `out`; returns
/// the blocks they cover.
fn node(
    o: [i64; 3],
    size: i64,
    g: [i64; 3],
    occupied: &[bool],
    fill: f64,
    out: &mut Vec<IndexBox>,
) -> u64 {
    let hi = [0, 1, 2].map(|a| (o[a] + size).min(g[a]) - 1);
    let b = IndexBox::new(o, hi);
    if b.is_empty() {
        return 0;
    }
    if size == 1 {
        let i = ((o[2] * g[1] + o[1]) * g[0] + o[0]) as usize;
        if occupied[i] {
            out.push(b);
            return 1;
        }
        return 0;
    }
    let start = out.len();
    let h = size / 2;
    let mut covered = 0;
    for k in 0..8 {
        let c = [0, 1, 2].map(|a| o[a] + if k >> a & 1 == 1 { h } else { 0 });
        covered += node(c, h, g, occupied, fill, out);
    }
    if covered > 0 && covered as f64 >= fill * b.num_cells() as f64 {
        out.truncate(start);
        out.push(b);
        return b.num_cells();
    }
    covered
}
