//! The intermediate grid hierarchy of a set of key frames (thesis 5.6.1, eq. 5.3–5.5).
//!
//! Per level, the merged hierarchy holds the union of the key frames' level-l cells (eq. 5.4).
//! That union is generally no set of disjoint boxes, so a subgrid structure is re-induced on
//! it: every merged level-l subgrid tags its cells that some key frame refines (eq. 5.5), and
//! Berger–Rigoutsos clusters those tags into the level-(l+1) subgrids — per parent subgrid,
//! not per level, because the signatures of a whole level's bounding box would cost far more
//! (5.6.1). Recursion ends at the deepest level of any key frame.

use rayon::prelude::*;

use crate::model::{BoxTree, Hierarchy, HierarchyBuilder, IndexBox};
use crate::regrid::{berger_rigoutsos, ClusterParams, TagMask};
use crate::Error;

/// One level of a [`MergedGrid`].
#[derive(Clone, Debug, PartialEq)]
pub struct MergedLevel {
    /// Cell size h_l.
    pub spacing: [f64; 3],
    /// Ratio refining level l−1 into l (`[1, 1, 1]` on level 0).
    pub ratio: [i64; 3],
    /// Disjoint subgrids, in a deterministic order (parent by parent, each parent's children
    /// in Berger–Rigoutsos order).
    pub boxes: Vec<IndexBox>,
}

/// Cell and patch counts of one level of a merge, beside those of the key frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LevelCounts {
    /// Cells of the merged level's subgrids.
    pub merged_cells: u64,
    /// Cells in the union of the key frames' level-l cells (what the subgrids must cover).
    pub union_cells: u64,
    /// The most level-l cells of any one key frame.
    pub max_frame_cells: u64,
    pub merged_patches: usize,
    /// The most level-l patches of any one key frame.
    pub max_frame_patches: usize,
}

/// The merged (intermediate) grid hierarchy of a set of key frames: the boxes only.
#[derive(Clone, Debug)]
pub struct MergedGrid {
    pub origin: [f64; 3],
    pub levels: Vec<MergedLevel>,
    /// Per level, the counts that say what the merge cost (thesis Fig. 5.26).
    pub counts: Vec<LevelCounts>,
}

impl MergedGrid {
    pub fn num_patches(&self) -> usize {
        self.levels.iter().map(|l| l.boxes.len()).sum()
    }

    pub fn num_cells(&self) -> u64 {
        self.counts.iter().map(|c| c.merged_cells).sum()
    }

    /// A builder holding the merged levels and patches (fields still to be added).
    pub(crate) fn builder(&self) -> Result<HierarchyBuilder, Error> {
        let mut b = HierarchyBuilder::new(self.origin);
        for (l, lv) in self.levels.iter().enumerate() {
            b.add_level(lv.spacing, lv.ratio);
            for bx in &lv.boxes {
                b.add_patch(l, *bx)?;
            }
        }
        Ok(b)
    }
}

/// Checks the assumptions of 5.6.1 — one root grid (same origin, root spacing and level-0
/// cells) and the same refinement ratio between the same two levels in every key frame —
/// naming the key frame and what differs.
pub(crate) fn check_compatible(frames: &[&Hierarchy]) -> Result<(), Error> {
    let Some(first) = frames.first() else {
        return Err(Error::InvalidArgument("no key frames given".into()));
    };
    let bad = |m: String| Err(Error::InvalidHierarchy(m));
    let h0 = first.level(0).spacing;
    let root0: Vec<IndexBox> = level_boxes(first, 0);
    let root_index = BoxTree::new(root0.iter().copied().zip(0..));
    let root_cells: u64 = root0.iter().map(IndexBox::num_cells).sum();
    for (k, f) in frames.iter().enumerate().skip(1) {
        let (o0, o) = (first.origin(), f.origin());
        if (0..3).any(|a| (o[a] - o0[a]).abs() > 1e-6 * h0[a]) {
            return bad(format!(
                "key frame {k}: origin {o:?} differs from key frame 0's {o0:?} (the root grid \
                 must stay in place between key frames)"
            ));
        }
        let h = f.level(0).spacing;
        if (0..3).any(|a| ((h[a] - h0[a]) / h0[a]).abs() > 1e-6) {
            return bad(format!(
                "key frame {k}: level-0 spacing {h:?} differs from key frame 0's {h0:?}"
            ));
        }
        let root = level_boxes(f, 0);
        let cells: u64 = root.iter().map(IndexBox::num_cells).sum();
        let covered = |b: &IndexBox| {
            root_index
                .overlapping(b)
                .into_iter()
                .map(|(_, _, i)| i.num_cells())
                .sum::<u64>()
                == b.num_cells()
        };
        if cells != root_cells || !root.iter().all(covered) {
            return bad(format!(
                "key frame {k}: its level-0 cells ({cells} in {} patches) are not those of key \
                 frame 0 ({root_cells} in {} patches); the root grid must not change between key \
                 frames",
                root.len(),
                root0.len()
            ));
        }
        for l in 1..f.num_levels().min(first.num_levels()) {
            let (r0, r) = (first.level(l).ratio, f.level(l).ratio);
            if r != r0 {
                return bad(format!(
                    "key frame {k}: level {l} refines level {} by {r:?}, key frame 0 by {r0:?} \
                     (ratios must not change between key frames)",
                    l - 1
                ));
            }
        }
    }
    // Frames deeper than the first must agree among themselves too.
    for l in first.num_levels()..frames.iter().map(|f| f.num_levels()).max().unwrap_or(0) {
        let mut with = frames
            .iter()
            .enumerate()
            .filter(|(_, f)| f.num_levels() > l);
        if let Some((k0, f0)) = with.next() {
            for (k, f) in with {
                if f.level(l).ratio != f0.level(l).ratio {
                    return bad(format!(
                        "key frame {k}: level {l} refines level {} by {:?}, key frame {k0} by {:?}",
                        l - 1,
                        f.level(l).ratio,
                        f0.level(l).ratio
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The boxes of level `l` of `h`, in level order.
pub(crate) fn level_boxes(h: &Hierarchy, l: usize) -> Vec<IndexBox> {
    h.level(l)
        .patches
        .iter()
        .map(|&p| h.patch(p).cells)
        .collect()
}

/// Merges the grids of `frames` (eq. 5.3–5.5). Fails, naming the frame, if the root grids or
/// the ratios differ or if `cluster` is invalid.
pub fn merge_grids(frames: &[&Hierarchy], cluster: &ClusterParams) -> Result<MergedGrid, Error> {
    cluster.validate()?;
    check_compatible(frames)?;
    let first = frames[0];
    let root = level_boxes(first, 0);
    let root_cells: u64 = root.iter().map(IndexBox::num_cells).sum();
    let mut levels = vec![MergedLevel {
        spacing: first.level(0).spacing,
        ratio: [1; 3],
        boxes: root,
    }];
    let mut counts = vec![LevelCounts {
        merged_cells: root_cells,
        union_cells: root_cells,
        max_frame_cells: root_cells,
        merged_patches: levels[0].boxes.len(),
        max_frame_patches: frames
            .iter()
            .map(|f| f.level(0).patches.len())
            .max()
            .unwrap_or(0),
    }];
    let deepest = frames.iter().map(|f| f.num_levels()).max().unwrap_or(1);
    for fine in 1..deepest {
        let with: Vec<&Hierarchy> = frames
            .iter()
            .copied()
            .filter(|f| f.num_levels() > fine)
            .collect();
        let (spacing, ratio) = (with[0].level(fine).spacing, with[0].level(fine).ratio);
        // Every key frame's level-`fine` cells, as coarse cells of level fine − 1 (boxes are
        // aligned to the ratio, so a coarse cell is refined entirely or not at all).
        let refined = BoxTree::new(
            with.iter()
                .flat_map(|f| level_boxes(f, fine))
                .map(|b| b.coarsen(ratio))
                .zip(0..),
        );
        let parents = &levels[fine - 1].boxes;
        let per_parent: Vec<(Vec<IndexBox>, u64)> = parents
            .par_iter()
            .map(|g| cluster_parent(g, &refined, cluster))
            .collect::<Result<_, Error>>()?;
        let mut boxes = Vec::new();
        let mut tagged = 0u64;
        for (children, t) in per_parent {
            tagged += t;
            boxes.extend(children.into_iter().map(|b| b.refine(ratio)));
        }
        let cells_per_coarse: u64 = ratio.iter().map(|r| *r as u64).product();
        counts.push(LevelCounts {
            merged_cells: boxes.iter().map(IndexBox::num_cells).sum(),
            union_cells: tagged * cells_per_coarse,
            max_frame_cells: with
                .iter()
                .map(|f| level_boxes(f, fine).iter().map(IndexBox::num_cells).sum())
                .max()
                .unwrap_or(0),
            merged_patches: boxes.len(),
            max_frame_patches: with
                .iter()
                .map(|f| f.level(fine).patches.len())
                .max()
                .unwrap_or(0),
        });
        levels.push(MergedLevel {
            spacing,
            ratio,
            boxes,
        });
    }
    Ok(MergedGrid {
        origin: first.origin(),
        levels,
        counts,
    })
}

/// The children of merged subgrid `g` (in its own level's cells) and how many of its cells
/// were tagged: eq. 5.5's signature — refined by the next level in at least one key frame —
/// clustered by Berger–Rigoutsos.
fn cluster_parent(
    g: &IndexBox,
    refined: &BoxTree,
    cluster: &ClusterParams,
) -> Result<(Vec<IndexBox>, u64), Error> {
    let mut tags = vec![false; g.num_cells() as usize];
    let mut any = false;
    for (_, _, piece) in refined.overlapping(g) {
        any = true;
        for c in piece.cells() {
            tags[g.linear_index(c)] = true;
        }
    }
    if !any {
        return Ok((Vec::new(), 0));
    }
    let tagged = tags.iter().filter(|t| **t).count() as u64;
    let mask = TagMask::new(*g, tags)?;
    Ok((berger_rigoutsos(&mask, cluster)?, tagged))
}
