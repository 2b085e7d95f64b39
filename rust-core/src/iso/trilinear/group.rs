//! Triangle reduction across the cells of a work unit (compact cubes, thesis 5.4.3.3,
//! Fig. 5.15 right): aligned groups of cells, merged largest first.

use super::{Own, Scratch, Trilinear, GROUP_DEPTH};
use crate::iso::lattice::Loc;
use crate::iso::mesh::LocalMesh;
use crate::iso::reduce::reduce_group;
use crate::model::IndexBox;

/// How far (in cells of the group's level, along its shortest axis) a crossing dropped by the
/// group merge may lie from the new triangles: a tenth of a cell, about the deviation of the
/// marching cubes surface itself from the trilinear isosurface in a cell with a curvature
/// radius of a few cells, and invisible at the cell size (a plane, or a surface bent by
/// less than that over the group, merges; a sphere of radius below ~5 cells does not).
const MERGE_TOL: f64 = 0.1;

/// A merge group ([`Trilinear::group`]): its cells, its depth (cells per axis at most
/// `2^depth`), its cells' triangles `raw[start..end]` and its subgroups
/// `nodes[first..first + children]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct GroupNode {
    gbox: IndexBox,
    depth: usize,
    start: usize,
    end: usize,
    first: usize,
    children: usize,
}

impl Trilinear<'_> {
    /// The cells of top group `gbox` (at most [`GROUP`](super::GROUP) per axis, aligned at its `lo`),
    /// contoured into `out`, with triangle reduction across cells (compact cubes, 5.4.3.3,
    /// Fig. 5.15 right): per isovalue, the whole group's surface is merged if it can be
    /// ([`reduce_group`]: re-triangulated over its points on the group's faces where it is a
    /// disc and stays within [`MERGE_TOL`] cells of every crossing it drops), and otherwise
    /// each of its eight subgroups of half the size in turn, down to single cells. Largest
    /// first: a merge of the subgroups would only be undone by a merge of the whole. Split
    /// cells take part after their own reduction ([`reduce_split_cell`](crate::iso::reduce::reduce_split_cell)): every point they
    /// share with a finer leaf lies on a face or edge that leaf touches, which is outside the
    /// group (its cells are this block's leaves), so on the group's faces, where points are
    /// kept; a face or edge inside the group lies between its own cells only.
    pub(super) fn group(
        &self,
        loc: &mut Loc,
        own: &Own,
        gbox: IndexBox,
        sc: &mut Scratch,
        out: &mut [LocalMesh],
    ) {
        sc.raw.clear();
        sc.nodes.clear();
        sc.nodes.push(GroupNode {
            gbox,
            depth: GROUP_DEPTH,
            start: 0,
            end: 0,
            first: 0,
            children: 0,
        });
        self.collect(loc, own, 0, sc);
        if sc.raw.is_empty() {
            return;
        }
        let l = own.block.level;
        let s = loc.kd().scale(l);
        // The level's cell spacing along its shortest axis.
        let h = (0..3)
            .map(|a| 2.0 * self.pos.half_h[a] * s[a] as f64)
            .fold(f64::INFINITY, f64::min);
        let mut todo = std::mem::take(&mut sc.todo);
        for (ii, mesh) in out.iter_mut().enumerate() {
            todo.clear();
            todo.push(0);
            while let Some(n) = todo.pop() {
                let node = sc.nodes[n];
                sc.merging.clear();
                sc.merging
                    .extend(sc.raw[node.start..node.end].iter().filter(|t| t.ii == ii));
                if sc.merging.is_empty() {
                    continue;
                }
                let merged = node.children > 1 && {
                    let lo_key = [0, 1, 2].map(|a| 2 * node.gbox.lo[a] * s[a]);
                    let hi_key = [0, 1, 2].map(|a| 2 * (node.gbox.hi[a] + 1) * s[a]);
                    reduce_group(
                        &mut sc.merging,
                        ii,
                        lo_key,
                        hi_key,
                        MERGE_TOL * h,
                        &mut sc.poly,
                    )
                };
                if merged || node.children == 0 {
                    for t in &sc.merging {
                        mesh.triangle(t.p, t.g, l);
                    }
                    continue;
                }
                // The subgroups in their order (popped from the back).
                todo.extend((node.first..node.first + node.children).rev());
            }
        }
        sc.todo = todo;
    }

    /// Contours the cells of group node `n` (subgroups first, in octant order) into
    /// `sc.raw` and records its subgroups and its range of triangles.
    fn collect(&self, loc: &mut Loc, own: &Own, n: usize, sc: &mut Scratch) {
        let GroupNode { gbox, depth, .. } = sc.nodes[n];
        sc.nodes[n].start = sc.raw.len();
        if depth == 0 {
            self.cell(loc, own, gbox.lo, sc);
            sc.raw.append(&mut sc.cell_tris);
            sc.nodes[n].end = sc.raw.len();
            return;
        }
        let half = 1i64 << (depth - 1);
        let first = sc.nodes.len();
        for o in 0..8 {
            let clo = [0, 1, 2].map(|a| gbox.lo[a] + half * ((o >> a) & 1) as i64);
            if (0..3).any(|a| clo[a] > gbox.hi[a]) {
                continue;
            }
            let chi = [0, 1, 2].map(|a| (clo[a] + half - 1).min(gbox.hi[a]));
            sc.nodes.push(GroupNode {
                gbox: IndexBox::new(clo, chi),
                depth: depth - 1,
                start: 0,
                end: 0,
                first: 0,
                children: 0,
            });
        }
        let children = sc.nodes.len() - first;
        sc.nodes[n].first = first;
        sc.nodes[n].children = children;
        for c in first..first + children {
            self.collect(loc, own, c, sc);
        }
        sc.nodes[n].end = sc.raw.len();
    }
}
