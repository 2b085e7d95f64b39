//! Relations between patches derived from their boxes (thesis Definition 3 (ii)–(iii) and the
//! induced tree of 5.2), plus the structural checks that need them: no overlap on a level and
//! every fine patch covered by the next coarser level (Λ_{l+1} ⊆ Λ_l).

use super::box_tree::BoxTree;
use super::hierarchy::{Level, Patch};
use super::index_box::IndexBox;
use crate::Error;

/// The part of a child patch that lies over one parent patch (5.2: "set Γ^l_i ∩ Γ^{l+1}_j as
/// C(Γ^l_i)"), in the child level's index space.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChildPiece {
    pub patch: usize,
    pub piece: IndexBox,
}

/// Parent, child and sibling lists per global patch id.
#[derive(Clone, Debug, Default)]
pub struct Nesting {
    children: Vec<Vec<ChildPiece>>,
    parents: Vec<Vec<usize>>,
    siblings: Vec<Vec<usize>>,
}

impl Nesting {
    /// Children of `patch` on the next finer level, each clipped to `patch`.
    pub fn children(&self, patch: usize) -> &[ChildPiece] {
        &self.children[patch]
    }
    /// Patches on the next coarser level whose interiors overlap `patch`.
    pub fn parents(&self, patch: usize) -> &[usize] {
        &self.parents[patch]
    }
    /// Patches on the same level that touch `patch` along a face, edge or corner.
    pub fn siblings(&self, patch: usize) -> &[usize] {
        &self.siblings[patch]
    }

    pub(crate) fn derive(levels: &[Level], patches: &[Patch]) -> Result<Nesting, Error> {
        let n = patches.len();
        let mut nest = Nesting {
            children: vec![Vec::new(); n],
            parents: vec![Vec::new(); n],
            siblings: vec![Vec::new(); n],
        };
        for (l, lv) in levels.iter().enumerate() {
            let boxes: Vec<IndexBox> = lv.patches.iter().map(|&p| patches[p].cells).collect();
            // Same level: interiors must be disjoint; touching boxes are siblings.
            for (i, j) in touching_pairs(&boxes, &boxes, 1) {
                if i >= j {
                    continue;
                }
                if let Some(ov) = boxes[i].intersect(&boxes[j]) {
                    return Err(Error::InvalidHierarchy(format!(
                        "level {l}: patches {i} {} and {j} {} overlap in {ov}",
                        boxes[i], boxes[j]
                    )));
                }
                let (pi, pj) = (lv.patches[i], lv.patches[j]);
                nest.siblings[pi].push(pj);
                nest.siblings[pj].push(pi);
            }
            if l == 0 {
                continue;
            }
            check_union_aligned(l, lv.ratio, &boxes)?;
            let coarse_lv = &levels[l - 1];
            let coarse: Vec<IndexBox> = coarse_lv
                .patches
                .iter()
                .map(|&p| patches[p].cells)
                .collect();
            let fine_as_coarse: Vec<IndexBox> = boxes.iter().map(|b| b.coarsen(lv.ratio)).collect();
            let mut covered = vec![0u64; boxes.len()];
            for (i, j) in touching_pairs(&fine_as_coarse, &coarse, 0) {
                let Some(ov) = fine_as_coarse[i].intersect(&coarse[j]) else {
                    continue;
                };
                covered[i] += ov.num_cells();
                let (child, parent) = (lv.patches[i], coarse_lv.patches[j]);
                nest.parents[child].push(parent);
                // The child's own cells over this parent (a child need not be aligned to the
                // ratio when siblings complete its coarse cells).
                let Some(piece) = boxes[i].intersect(&coarse[j].refine(lv.ratio)) else {
                    continue;
                };
                nest.children[parent].push(ChildPiece {
                    patch: child,
                    piece,
                });
            }
            for (i, b) in fine_as_coarse.iter().enumerate() {
                if covered[i] != b.num_cells() {
                    return Err(Error::InvalidHierarchy(format!(
                        "level {l}, patch {i} {}: not covered by level {} ({} of its {} coarse \
                         cells lie outside every level-{} patch)",
                        boxes[i],
                        l - 1,
                        b.num_cells() - covered[i],
                        b.num_cells(),
                        l - 1
                    )));
                }
            }
        }
        for v in nest.children.iter_mut() {
            v.sort_by_key(|c| c.patch);
        }
        for v in nest.parents.iter_mut().chain(nest.siblings.iter_mut()) {
            v.sort_unstable();
        }
        Ok(nest)
    }
}

/// Cells are refined completely or not at all (eq. 2.4): the union of the level's patches is
/// made of whole coarse cells. A single patch may be unaligned (VTK's test data has such
/// patches) as long as its siblings complete every coarse cell it touches.
fn check_union_aligned(l: usize, r: [i64; 3], boxes: &[IndexBox]) -> Result<(), Error> {
    let hulls: Vec<IndexBox> = boxes.iter().map(|b| b.coarsen(r).refine(r)).collect();
    let mut filled: Vec<u64> = vec![0; boxes.len()];
    for (i, j) in touching_pairs(&hulls, boxes, 0) {
        if let Some(ov) = hulls[i].intersect(&boxes[j]) {
            filled[i] += ov.num_cells();
        }
    }
    for (i, h) in hulls.iter().enumerate() {
        if filled[i] != h.num_cells() {
            return Err(Error::InvalidHierarchy(format!(
                "level {l}, patch {i} {}: not aligned to the refinement ratio {r:?} (it covers \
                 part of a coarse cell that no other level-{l} patch completes)",
                boxes[i]
            )));
        }
    }
    Ok(())
}

/// All pairs (i, j) with `a[i]` grown by `grow` cells intersecting `b[j]`, ascending, from a
/// box tree over `b`: O((n + k) log n) instead of all pairs, also for 10⁵-patch levels whose
/// patches share every x slab.
pub(crate) fn touching_pairs(a: &[IndexBox], b: &[IndexBox], grow: i64) -> Vec<(usize, usize)> {
    let tree = BoxTree::over(b);
    let mut out = Vec::new();
    for (i, ai) in a.iter().enumerate() {
        let g = IndexBox::new(ai.lo.map(|v| v - grow), ai.hi.map(|v| v + grow));
        let start = out.len();
        tree.for_each_meeting(&g, |_, j| out.push((i, j)));
        out[start..].sort_unstable();
    }
    out
}
