//! kd-tree of disjoint same-level blocks (thesis 5.2, Fig. 5.1–5.2).
//!
//! Each level Λ_l is cut by axis-aligned planes into blocks that are either not refined at all
//! (leaves) or refined completely (their subtree continues on level l+1). Planes are chosen
//! among the boundaries of the objects inside a region — the level-l patch pieces (so that
//! every block lies in one patch) and the coarsened level-(l+1) patches — preferring free
//! planes with the most balanced split |n_low − n_up| and else the plane that cuts the fewest
//! objects. When a region holds one patch, its children are first enclosed in their minimal
//! bounding box and the outer shell is cut off (Fig. 5.2), which never adds blocks.

use std::collections::HashMap;
use std::sync::Arc;

use crate::model::{BoxTree, ChildPiece, Hierarchy, IndexBox};
use crate::Error;

/// What a kd node stands for (the three node types of 5.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// Cells not refined further.
    Leaf,
    /// Cells refined completely by the next level; the node continues there.
    Refined,
    /// A partition plane only (traversal).
    Split,
}

/// A block of same-level cells inside one patch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Block {
    pub level: usize,
    /// Cell box in the level's index space.
    pub cells: IndexBox,
    /// Global id of the patch holding the block's cells.
    pub patch: usize,
}

/// One node of the tree; ids index [`KdTree::nodes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KdNode {
    Leaf(Block),
    /// `child` is the root of the same region's tree on level `block.level + 1`.
    Refined {
        block: Block,
        child: u32,
    },
    /// `plane` is in finest-level lattice units: cells with index < plane go `lower`.
    Split {
        axis: u8,
        plane: i64,
        lower: Option<u32>,
        upper: Option<u32>,
    },
}

/// The kd decomposition of a hierarchy.
#[derive(Clone, Debug)]
pub struct KdTree {
    hierarchy: Arc<Hierarchy>,
    /// Shared by the trees of hierarchies with one layout ([`KdTree::shared_with`]).
    nodes: Arc<Vec<KdNode>>,
    root: Option<u32>,
    /// Finest-lattice scale of each level: cell index × scale = finest index.
    scale: Vec<[i64; 3]>,
}

/// An object a plane must not cut: a patch piece on the region's level or a coarsened child.
#[derive(Clone, Copy)]
struct Obj {
    b: IndexBox,
    /// Global patch id; `is_child` tells which of the two kinds it is.
    patch: usize,
    is_child: bool,
}

impl KdTree {
    pub fn build(h: &Arc<Hierarchy>) -> Result<KdTree, Error> {
        KdTree::build_with(h, CHILD_SCAN)
    }

    /// [`KdTree::build`] with the child lists longer than `child_scan` looked up through box
    /// trees (the tree is the same for any threshold; tests compare them).
    fn build_with(h: &Arc<Hierarchy>, child_scan: usize) -> Result<KdTree, Error> {
        let f = h.finest_level();
        let scale: Vec<[i64; 3]> = (0..h.num_levels()).map(|l| h.ratio_between(l, f)).collect();
        let mut b = Build {
            h,
            scale: &scale,
            nodes: Vec::new(),
            child_trees: HashMap::new(),
            child_scan,
        };
        let l0: Vec<usize> = h.level(0).patches.clone();
        let mut region = h.patch(l0[0]).cells;
        for &p in &l0 {
            region = region.union_bounds(&h.patch(p).cells);
        }
        let objs = b.objects(0, &region, &l0);
        let root = b.split_region(0, region, objs)?;
        let nodes = b.nodes;
        Ok(KdTree {
            hierarchy: h.clone(),
            nodes: Arc::new(nodes),
            root,
            scale,
        })
    }

    /// The tree of hierarchy `h`, which has this tree's levels and patches (spacings, ratios,
    /// boxes, order) but other fields, such as its cell → vertex resampling: the same blocks,
    /// so the nodes are shared, not built again. Fails if the layouts differ.
    pub fn shared_with(&self, h: &Arc<Hierarchy>) -> Result<KdTree, Error> {
        let mine = &self.hierarchy;
        let same = mine.origin() == h.origin()
            && mine.patches() == h.patches()
            && mine.num_levels() == h.num_levels()
            && mine
                .levels()
                .iter()
                .zip(h.levels())
                .all(|(a, b)| a.spacing == b.spacing && a.ratio == b.ratio);
        if !same {
            return Err(Error::InvalidArgument(
                "shared_with: the hierarchies differ in levels or patches".into(),
            ));
        }
        Ok(KdTree {
            hierarchy: h.clone(),
            ..self.clone()
        })
    }

    /// Whether the nodes are shared with another tree ([`KdTree::shared_with`]).
    pub fn is_shared(&self) -> bool {
        Arc::strong_count(&self.nodes) > 1
    }

    pub fn hierarchy(&self) -> &Arc<Hierarchy> {
        &self.hierarchy
    }
    pub fn nodes(&self) -> &[KdNode] {
        &self.nodes
    }
    pub fn root(&self) -> Option<u32> {
        self.root
    }
    /// Bytes of the tree itself (nodes and level scales; the hierarchy it refers to not
    /// counted).
    pub fn heap_bytes(&self) -> usize {
        std::mem::size_of_val(self.nodes.as_slice()) + std::mem::size_of_val(self.scale.as_slice())
    }
    /// Finest-lattice scale of level `l`.
    pub fn scale(&self, l: usize) -> [i64; 3] {
        self.scale[l]
    }

    /// All blocks down to `max_level`: leaves, refined blocks, and the refined blocks at
    /// `max_level` where the tree is cut. Yields (node id, kind, block), depth first.
    pub fn blocks(&self, max_level: usize) -> Vec<(u32, NodeKind, Block)> {
        let mut out = Vec::new();
        let mut stack: Vec<u32> = self.root.into_iter().collect();
        while let Some(id) = stack.pop() {
            match self.nodes[id as usize] {
                KdNode::Leaf(b) => out.push((id, NodeKind::Leaf, b)),
                KdNode::Refined { block, child } => {
                    out.push((id, NodeKind::Refined, block));
                    if block.level < max_level {
                        stack.push(child);
                    }
                }
                KdNode::Split { lower, upper, .. } => {
                    stack.extend(upper);
                    stack.extend(lower);
                }
            }
        }
        out
    }

    /// Point location (5.2) on finest-lattice cell `c`: the unique block of level ≤ `max_level`
    /// holding the cell and not covered by a level ≤ `max_level`. `None` outside the domain.
    pub fn locate_cell(&self, c: [i64; 3], max_level: usize) -> Option<Block> {
        let mut id = self.root?;
        loop {
            match self.nodes[id as usize] {
                KdNode::Leaf(b) => return self.inside(&b, c).then_some(b),
                KdNode::Refined { block, child } => {
                    if block.level >= max_level {
                        return self.inside(&block, c).then_some(block);
                    }
                    id = child;
                }
                KdNode::Split {
                    axis,
                    plane,
                    lower,
                    upper,
                } => {
                    id = if c[axis as usize] < plane {
                        lower?
                    } else {
                        upper?
                    };
                }
            }
        }
    }

    /// Every block of the tree cut at `max_level` (leaves, and refined blocks of level
    /// `max_level`) whose closed finest-lattice box meets the closed box `[lo, hi]`
    /// (finest-lattice vertex coordinates), with its node id, depth first: the blocks whose
    /// cells touch a region, faces, edges and corners included.
    pub fn touching(
        &self,
        lo: [i64; 3],
        hi: [i64; 3],
        max_level: usize,
        f: &mut dyn FnMut(u32, &Block),
    ) {
        let mut stack: Vec<u32> = self.root.into_iter().collect();
        while let Some(id) = stack.pop() {
            match self.nodes[id as usize] {
                KdNode::Leaf(b) => {
                    if self.meets(&b, lo, hi) {
                        f(id, &b);
                    }
                }
                KdNode::Refined { block, child } => {
                    if block.level >= max_level {
                        if self.meets(&block, lo, hi) {
                            f(id, &block);
                        }
                    } else {
                        stack.push(child);
                    }
                }
                KdNode::Split {
                    axis,
                    plane,
                    lower,
                    upper,
                } => {
                    // The lower side's cells end at vertex `plane`, the upper side's start there.
                    if hi[axis as usize] >= plane {
                        stack.extend(upper);
                    }
                    if lo[axis as usize] <= plane {
                        stack.extend(lower);
                    }
                }
            }
        }
    }

    fn meets(&self, b: &Block, lo: [i64; 3], hi: [i64; 3]) -> bool {
        let s = self.scale[b.level];
        (0..3).all(|a| b.cells.lo[a] * s[a] <= hi[a] && lo[a] <= (b.cells.hi[a] + 1) * s[a])
    }

    fn inside(&self, b: &Block, c: [i64; 3]) -> bool {
        let s = self.scale[b.level];
        (0..3).all(|a| c[a] >= b.cells.lo[a] * s[a] && c[a] < (b.cells.hi[a] + 1) * s[a])
    }

    /// Finest-lattice cell holding physical point `p` (cells are half-open [i, i+1)).
    pub fn finest_cell(&self, p: [f64; 3]) -> [i64; 3] {
        let h = &self.hierarchy;
        let hf = h.level(h.finest_level()).spacing;
        let o = h.origin();
        [0, 1, 2].map(|a| ((p[a] - o[a]) / hf[a]).floor() as i64)
    }

    /// Point location for a physical point.
    pub fn locate(&self, p: [f64; 3], max_level: usize) -> Option<Block> {
        if p.iter().any(|v| !v.is_finite()) {
            return None;
        }
        self.locate_cell(self.finest_cell(p), max_level)
    }

    /// Blocks (leaves, and refined blocks where the tree is cut at `max_level`) in an order in
    /// which no block comes after one it occludes as seen from `eye` (4.4.9): at every split
    /// the half containing the eye first. `back_to_front` reverses it.
    pub fn visibility_order(
        &self,
        eye: [f64; 3],
        max_level: usize,
        back_to_front: bool,
    ) -> Vec<Block> {
        let h = &self.hierarchy;
        let hf = h.level(h.finest_level()).spacing;
        let o = h.origin();
        let e = [0, 1, 2].map(|a| (eye[a] - o[a]) / hf[a]);
        let mut out = Vec::new();
        let mut stack: Vec<u32> = self.root.into_iter().collect();
        while let Some(id) = stack.pop() {
            match self.nodes[id as usize] {
                KdNode::Leaf(b) => out.push(b),
                KdNode::Refined { block, child } => {
                    if block.level < max_level {
                        stack.push(child);
                    } else {
                        out.push(block);
                    }
                }
                KdNode::Split {
                    axis,
                    plane,
                    lower,
                    upper,
                } => {
                    let eye_low = e[axis as usize] < plane as f64;
                    let (near, far) = if eye_low {
                        (lower, upper)
                    } else {
                        (upper, lower)
                    };
                    stack.extend(far);
                    stack.extend(near);
                }
            }
        }
        if back_to_front {
            out.reverse();
        }
        out
    }
}

/// The state of one [`KdTree::build`].
struct Build<'a> {
    h: &'a Hierarchy,
    scale: &'a [[i64; 3]],
    nodes: Vec<KdNode>,
    /// Per patch with many children, a box tree over their coarsened pieces (ids: positions
    /// in [`crate::model::Nesting::children`]), so that a region meeting a small part of a
    /// large patch finds its few children without scanning them all.
    child_trees: HashMap<usize, BoxTree>,
    /// Child lists up to this length are scanned.
    child_scan: usize,
}

/// Patches with more children than this get a box tree for the child lookup.
const CHILD_SCAN: usize = 32;

impl Build<'_> {
    /// Level-l patch pieces and coarsened level-(l+1) patches inside `region`, from the level-l
    /// candidates `patches` (the children of those are the only possible finer objects).
    fn objects(&mut self, l: usize, region: &IndexBox, patches: &[usize]) -> Vec<Obj> {
        let h = self.h;
        let mut out = Vec::new();
        let r = h.levels().get(l + 1).map(|lv| lv.ratio);
        for &p in patches {
            let Some(piece) = h.patch(p).cells.intersect(region) else {
                continue;
            };
            out.push(Obj {
                b: piece,
                patch: p,
                is_child: false,
            });
            let Some(r) = r else { continue };
            let children = h.nesting().children(p);
            let mut add = |c: &ChildPiece| {
                if let Some(cb) = c.piece.coarsen(r).intersect(&piece) {
                    out.push(Obj {
                        b: cb,
                        patch: c.patch,
                        is_child: true,
                    });
                }
            };
            if children.len() <= self.child_scan || piece == h.patch(p).cells {
                children.iter().for_each(add);
            } else {
                // The children meeting the piece, in the order of the list.
                let tree = self.child_trees.entry(p).or_insert_with(|| {
                    BoxTree::new(
                        children
                            .iter()
                            .enumerate()
                            .map(|(i, c)| (c.piece.coarsen(r), i)),
                    )
                });
                for i in tree.meeting(&piece) {
                    add(&children[i]);
                }
            }
        }
        out
    }

    fn push(&mut self, n: KdNode) -> Result<u32, Error> {
        let id = u32::try_from(self.nodes.len())
            .map_err(|_| Error::InvalidHierarchy("more than 2³² kd nodes".into()))?;
        self.nodes.push(n);
        Ok(id)
    }

    /// Builds the subtree of `region` on level `l`. Recursion depth is bounded by the number
    /// of distinct object boundaries, each split consuming at least one.
    fn split_region(
        &mut self,
        l: usize,
        region: IndexBox,
        objs: Vec<Obj>,
    ) -> Result<Option<u32>, Error> {
        let pieces: Vec<&Obj> = objs.iter().filter(|o| !o.is_child).collect();
        if pieces.is_empty() {
            return Ok(None); // outside the domain (only possible on level 0)
        }
        if pieces.len() == 1 {
            let patch = pieces[0].patch;
            let piece = pieces[0].b;
            if piece != region {
                // Only on level 0: shrink to the part inside the domain.
                return self.split_region(l, piece, objs);
            }
            let children: Vec<&Obj> = objs.iter().filter(|o| o.is_child).collect();
            if children.is_empty() {
                return Ok(Some(self.push(KdNode::Leaf(Block {
                    level: l,
                    cells: region,
                    patch,
                }))?));
            }
            if children.iter().all(|c| c.b == region) {
                // The level-(l+1) patches over the region are those children (each child
                // piece of `patch` meeting the region is among the objects, once).
                let cands: Vec<usize> = children.iter().map(|c| c.patch).collect();
                return self.refined(l, region, patch, &cands).map(Some);
            }
            // Fig. 5.2: cut the shell outside the children's minimal bounding box first.
            let mut bb = children[0].b;
            for c in &children {
                bb = bb.union_bounds(&c.b);
            }
            for a in 0..3 {
                if bb.lo[a] > region.lo[a] {
                    return self.cut(l, region, objs, a, bb.lo[a]).map(Some);
                }
                if bb.hi[a] < region.hi[a] {
                    return self.cut(l, region, objs, a, bb.hi[a] + 1).map(Some);
                }
            }
        }
        let (axis, plane) = best_plane(&region, &objs).ok_or_else(|| {
            Error::InvalidHierarchy(format!(
                "level {l}: region {region} cannot be split into same-level blocks (patches overlap?)"
            ))
        })?;
        self.cut(l, region, objs, axis, plane).map(Some)
    }

    /// A split node at cell index `plane` of level `l` along `axis`.
    fn cut(
        &mut self,
        l: usize,
        region: IndexBox,
        objs: Vec<Obj>,
        axis: usize,
        plane: i64,
    ) -> Result<u32, Error> {
        let mut lo_r = region;
        lo_r.hi[axis] = plane - 1;
        let mut hi_r = region;
        hi_r.lo[axis] = plane;
        let clip = |r: &IndexBox| -> Vec<Obj> {
            objs.iter()
                .filter_map(|o| o.b.intersect(r).map(|b| Obj { b, ..*o }))
                .collect()
        };
        let (lo_o, hi_o) = (clip(&lo_r), clip(&hi_r));
        drop(objs);
        let lower = self.split_region(l, lo_r, lo_o)?;
        let upper = self.split_region(l, hi_r, hi_o)?;
        let plane = plane * self.scale[l][axis];
        self.push(KdNode::Split {
            axis: axis as u8,
            plane,
            lower,
            upper,
        })
    }

    /// A refined block and the subtree of its cells on level l+1.
    /// `cands` are the children of `patch` meeting the region, in the order of its child list.
    fn refined(
        &mut self,
        l: usize,
        region: IndexBox,
        patch: usize,
        cands: &[usize],
    ) -> Result<u32, Error> {
        let h = self.h;
        let r = h.level(l + 1).ratio;
        let fine = region.refine(r);
        let objs = self.objects(l + 1, &fine, cands);
        let child = self.split_region(l + 1, fine, objs)?.ok_or_else(|| {
            Error::InvalidHierarchy(format!(
                "level {}: refined region {fine} has no patch",
                l + 1
            ))
        })?;
        self.push(KdNode::Refined {
            block: Block {
                level: l,
                cells: region,
                patch,
            },
            child,
        })
    }
}

/// The plane to split `region` at: a free plane (cutting no object) with the most balanced
/// object count, else the plane cutting the fewest objects (5.2). Candidates are object
/// boundaries strictly inside the region; `None` if every object spans the whole region.
fn best_plane(region: &IndexBox, objs: &[Obj]) -> Option<(usize, i64)> {
    // (cut count, imbalance, axis, plane): smallest wins, deterministic tie-break.
    let mut best: Option<(usize, usize, usize, i64)> = None;
    for a in 0..3 {
        let mut los: Vec<i64> = objs.iter().map(|o| o.b.lo[a]).collect();
        let mut his: Vec<i64> = objs.iter().map(|o| o.b.hi[a]).collect();
        los.sort_unstable();
        his.sort_unstable();
        let mut cands: Vec<i64> = los
            .iter()
            .copied()
            .chain(his.iter().map(|h| h + 1))
            .collect();
        cands.sort_unstable();
        cands.dedup();
        for &c in cands
            .iter()
            .filter(|&&c| c > region.lo[a] && c <= region.hi[a])
        {
            let below = his.partition_point(|&h| h < c); // entirely below: hi ≤ c−1
            let above = objs.len() - los.partition_point(|&l| l < c); // entirely above: lo ≥ c
            let cut = objs.len() - below - above;
            let key = (cut, below.abs_diff(above), a, c);
            if best.is_none_or(|b| key < b) {
                best = Some(key);
            }
        }
    }
    best.map(|(_, _, a, c)| (a, c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::HierarchyBuilder;

    /// Level 0: 6×5×4 patches of 4³; level 1: one patch over all of them; level 2: a 2³ patch
    /// on every other level-1 cell of a band, so that the level-1 patch is cut into many
    /// refined regions each meeting a few of its hundreds of children.
    fn many_children() -> Arc<Hierarchy> {
        let mut b = HierarchyBuilder::new([0.0; 3]);
        b.add_level([1.0 / 24.0; 3], [1; 3]);
        for k in 0..4 {
            for j in 0..5 {
                for i in 0..6 {
                    let lo = [4 * i, 4 * j, 4 * k];
                    b.add_patch(0, IndexBox::new(lo, lo.map(|x| x + 3)))
                        .unwrap();
                }
            }
        }
        b.add_level([1.0 / 48.0; 3], [2; 3]);
        b.add_patch(1, IndexBox::new([2; 3], [45, 37, 29])).unwrap();
        b.add_level([1.0 / 96.0; 3], [2; 3]);
        for c in IndexBox::new([2, 2, 6], [45, 37, 9]).cells() {
            if (c[0] + c[1]) % 2 == 0 {
                b.add_patch(2, IndexBox::new(c.map(|x| 2 * x), c.map(|x| 2 * x + 1)))
                    .unwrap();
            }
        }
        b.build().unwrap()
    }

    #[test]
    fn child_lookup_through_box_trees_gives_the_same_tree() {
        let mut hs = crate::synthetic::test_set().unwrap();
        hs.push(many_children());
        assert!(hs[hs.len() - 1].nesting().children(120).len() > 300);
        for h in hs {
            let scan = KdTree::build_with(&h, usize::MAX).unwrap();
            for t in [0, 4, CHILD_SCAN] {
                let tree = KdTree::build_with(&h, t).unwrap();
                assert_eq!(tree.nodes(), scan.nodes(), "threshold {t}");
                assert_eq!(tree.root(), scan.root());
            }
        }
    }
}
