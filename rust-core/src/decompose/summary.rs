//! A text report of a hierarchy and its kd decomposition (the `samrvis info` output).

use std::fmt::Write;

use super::kdtree::{KdTree, NodeKind};
use crate::model::{Centering, Hierarchy};

/// Leaf blocks divided by patches (the thesis reports 3–4, Table 5.1).
pub fn leaf_blocks_per_patch(kd: &KdTree) -> f64 {
    let h = kd.hierarchy();
    let leaves = kd
        .blocks(h.finest_level())
        .iter()
        .filter(|b| b.1 == NodeKind::Leaf)
        .count();
    leaves as f64 / h.num_patches() as f64
}

/// Levels, patches, ratios, fields and kd block counts, one line each.
pub fn summary(h: &Hierarchy, kd: &KdTree) -> String {
    let mut s = String::new();
    let (lo, hi) = h.domain_bounds();
    let _ = writeln!(
        s,
        "levels: {}  patches: {}",
        h.num_levels(),
        h.num_patches()
    );
    let _ = writeln!(
        s,
        "bounds: [{:.6}, {:.6}] x [{:.6}, {:.6}] x [{:.6}, {:.6}]",
        lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]
    );
    // Leaf and refined blocks per level, in one pass.
    let mut per_level = vec![(0usize, 0usize); h.num_levels()];
    for (_, kind, b) in kd.blocks(h.finest_level()) {
        match kind {
            NodeKind::Leaf => per_level[b.level].0 += 1,
            NodeKind::Refined => per_level[b.level].1 += 1,
            NodeKind::Split => {}
        }
    }
    for (l, lv) in h.levels().iter().enumerate() {
        let cells: u64 = lv
            .patches
            .iter()
            .map(|&p| h.patch(p).cells.num_cells())
            .sum();
        let (leaves, refined) = per_level[l];
        let _ = writeln!(
            s,
            "level {l}: patches {} ratio {:?} spacing [{:.6e}, {:.6e}, {:.6e}] cells {cells} kd leaf blocks {leaves} refined blocks {refined}",
            lv.patches.len(),
            lv.ratio,
            lv.spacing[0],
            lv.spacing[1],
            lv.spacing[2]
        );
    }
    for f in h.fields() {
        let (a, b) = f.range();
        let c = match f.centering {
            Centering::Cell => "cell",
            Centering::Vertex => "point",
        };
        let _ = writeln!(s, "array {} ({c}) range [{a:.6e}, {b:.6e}]", f.name);
    }
    for (name, e) in h.rejected_fields() {
        let _ = writeln!(s, "array {name} rejected: {e}");
    }
    let _ = writeln!(s, "leaf cells: {}", h.leaf_cell_count());
    let _ = writeln!(
        s,
        "kd nodes: {}  leaf blocks per patch: {:.2}",
        kd.nodes().len(),
        leaf_blocks_per_patch(kd)
    );
    s
}
