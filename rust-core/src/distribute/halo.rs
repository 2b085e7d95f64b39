//! Which cells of its patches a process must copy to another one: the halo around the other
//! process' patches.
//!
//! The algorithms are local stencils (5.3, 5.4): an output made in a leaf cell reads the
//! samples of the cells around its vertices, the corners of a coarser cell a dangling vertex
//! hangs on (and, for cell data resampled to the vertices, the cells around those corners),
//! and the finer cells tiling its faces. Each reaches one cell of the coarsest level it meets,
//! two when chained (the Smooth contour of cell data: resampling, then contouring), and no
//! level is coarser than level 0. The halo of a process is therefore its patches' footprint on
//! level 0 grown by `width` level-0 cells ([`HALO_WIDTH`](super::HALO_WIDTH) = 2; the tests
//! of `tests/distribute.rs` fail with 0 and pass with 1), at every level: a region of whole
//! level-0 cells, so that it is nested like the levels are.

use crate::model::{BoxTree, Hierarchy, IndexBox};

/// The level-0 boxes around the patches `owned(p)` selects, grown by `width` cells.
pub(super) fn region(h: &Hierarchy, owned: impl Fn(usize) -> bool, width: i64) -> BoxTree {
    let boxes: Vec<IndexBox> = (0..h.num_patches())
        .filter(|&p| owned(p))
        .map(|p| {
            let patch = h.patch(p);
            let b = patch.cells.coarsen(h.ratio_between(0, patch.level));
            IndexBox::new(b.lo.map(|v| v - width), b.hi.map(|v| v + width))
        })
        .collect();
    BoxTree::over(&boxes)
}

/// The cells of patch `p` inside `region`, as disjoint boxes in `p`'s level, in a fixed order
/// (z, then y, then x of their level-0 rows), so that both processes list the same pieces.
pub(super) fn pieces(h: &Hierarchy, p: usize, region: &BoxTree) -> Vec<IndexBox> {
    let patch = h.patch(p);
    let r = h.ratio_between(0, patch.level);
    // The patch's footprint on level 0, and which of its level-0 cells the region holds.
    let foot = patch.cells.coarsen(r);
    let hits = region.overlapping(&foot);
    if hits.is_empty() {
        return Vec::new();
    }
    let s = foot.shape();
    let mut mask = vec![false; foot.num_cells() as usize];
    for (_, _, b) in &hits {
        for c in b.cells() {
            mask[foot.linear_index(c)] = true;
        }
    }
    // Runs along x, merged along y while the run stays the same: few boxes for the slabs
    // a halo is made of.
    let mut rows: Vec<IndexBox> = Vec::new();
    for z in 0..s[2] {
        let mut open: Vec<IndexBox> = Vec::new();
        for y in 0..s[1] {
            let row = |x: i64| mask[(x + s[0] * (y + s[1] * z)) as usize];
            let mut runs = Vec::new();
            let mut x = 0;
            while x < s[0] {
                if !row(x) {
                    x += 1;
                    continue;
                }
                let x0 = x;
                while x < s[0] && row(x) {
                    x += 1;
                }
                runs.push((x0, x - 1));
            }
            let yy = foot.lo[1] + y;
            let mut next = Vec::with_capacity(runs.len());
            for (x0, x1) in runs {
                let (lo, hi) = (foot.lo[0] + x0, foot.lo[0] + x1);
                match open
                    .iter()
                    .position(|b| b.lo[0] == lo && b.hi[0] == hi && b.hi[1] == yy - 1)
                {
                    Some(i) => {
                        let mut b = open.swap_remove(i);
                        b.hi[1] = yy;
                        next.push(b);
                    }
                    None => next.push(IndexBox::new(
                        [lo, yy, foot.lo[2] + z],
                        [hi, yy, foot.lo[2] + z],
                    )),
                }
            }
            rows.append(&mut open);
            open = next;
        }
        rows.append(&mut open);
    }
    rows.sort_by_key(|b| (b.lo[2], b.lo[1], b.lo[0]));
    rows.iter()
        .filter_map(|b| b.refine(r).intersect(&patch.cells))
        .collect()
}
