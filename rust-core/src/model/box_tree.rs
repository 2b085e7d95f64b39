//! Which of many boxes meet a query box, in O(log n + k) per query: a bounding-volume tree
//! over the boxes, built once by median splits. The nesting relations of 10⁵-patch levels and
//! the kd decomposition's child lookups use it instead of scanning every box.
//!
//! Queries report ids in no particular order; callers that need an order sort them, so that
//! results never depend on the tree's shape.

use super::index_box::IndexBox;

/// Boxes per leaf node.
const LEAF: usize = 8;

#[derive(Clone, Copy, Debug)]
struct Node {
    /// Bounds of every box below the node.
    bounds: IndexBox,
    /// Range of `items` below the node.
    start: u32,
    end: u32,
    /// Index of the second child (the first follows the node); 0 for a leaf.
    right: u32,
}

/// A static tree over (box, id) pairs.
#[derive(Clone, Debug, Default)]
pub(crate) struct BoxTree {
    items: Vec<(IndexBox, usize)>,
    nodes: Vec<Node>,
}

impl BoxTree {
    /// The tree over `boxes`, each with the caller's id.
    pub(crate) fn new(boxes: impl IntoIterator<Item = (IndexBox, usize)>) -> BoxTree {
        let mut t = BoxTree {
            items: boxes.into_iter().collect(),
            nodes: Vec::new(),
        };
        if !t.items.is_empty() {
            t.nodes.reserve(2 * t.items.len() / LEAF + 1);
            t.build(0, t.items.len());
        }
        t
    }

    /// The tree over `boxes`, ids being their positions.
    pub(crate) fn over(boxes: &[IndexBox]) -> BoxTree {
        BoxTree::new(boxes.iter().copied().zip(0..))
    }

    fn build(&mut self, start: usize, end: usize) -> usize {
        let items = &mut self.items[start..end];
        let mut bounds = items[0].0;
        for (b, _) in items.iter() {
            bounds = bounds.union_bounds(b);
        }
        let id = self.nodes.len();
        self.nodes.push(Node {
            bounds,
            start: start as u32,
            end: end as u32,
            right: 0,
        });
        if end - start <= LEAF {
            return id;
        }
        // Median split of the box centres (doubled: lo + hi) along the widest axis of the
        // bounds.
        let axis = (0..3).max_by_key(|&a| bounds.extent(a)).unwrap_or(0);
        let mid = items.len() / 2;
        items.select_nth_unstable_by_key(mid, |(b, id)| (b.lo[axis] + b.hi[axis], *id));
        self.build(start, start + mid);
        let right = self.build(start + mid, end);
        self.nodes[id].right = right as u32;
        id
    }

    /// Calls `f(box, id)` for every box meeting `q` (sharing at least one cell).
    pub(crate) fn for_each_meeting(&self, q: &IndexBox, mut f: impl FnMut(&IndexBox, usize)) {
        if self.nodes.is_empty() || q.is_empty() {
            return;
        }
        let meets = |b: &IndexBox| (0..3).all(|a| b.lo[a] <= q.hi[a] && q.lo[a] <= b.hi[a]);
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            if !meets(&node.bounds) {
                continue;
            }
            if node.right == 0 {
                for (b, id) in &self.items[node.start as usize..node.end as usize] {
                    if meets(b) {
                        f(b, *id);
                    }
                }
            } else {
                stack.push(node.right as usize);
                stack.push(n + 1);
            }
        }
    }

    /// The (box, id, intersection with `q`) of every box meeting `q`, ascending by id.
    pub(crate) fn overlapping(&self, q: &IndexBox) -> Vec<(IndexBox, usize, IndexBox)> {
        let mut out = Vec::new();
        self.for_each_meeting(q, |b, id| {
            if let Some(i) = b.intersect(q) {
                out.push((*b, id, i));
            }
        });
        out.sort_by_key(|(_, id, _)| *id);
        out
    }

    /// The ids of the boxes meeting `q`, ascending.
    pub(crate) fn meeting(&self, q: &IndexBox) -> Vec<usize> {
        let mut out = Vec::new();
        self.for_each_meeting(q, |_, id| out.push(id));
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::Rng;

    #[test]
    fn finds_exactly_the_meeting_boxes() {
        let mut rng = Rng::new(11);
        let mut rand_box = |span: u64, size: u64| {
            let lo = [0; 3].map(|_: i64| rng.below(span) as i64 - 5);
            let ext = [0; 3].map(|_: i64| rng.below(size) as i64);
            IndexBox::new(lo, [0, 1, 2].map(|a| lo[a] + ext[a]))
        };
        for n in [0, 1, 7, 8, 9, 100, 1000] {
            let boxes: Vec<IndexBox> = (0..n).map(|_| rand_box(60, 12)).collect();
            let t = BoxTree::over(&boxes);
            assert_eq!(t.items.len(), n);
            for _ in 0..200 {
                let q = rand_box(70, 20);
                let want: Vec<usize> = (0..n)
                    .filter(|&i| boxes[i].intersect(&q).is_some())
                    .collect();
                assert_eq!(t.meeting(&q), want, "{n} boxes, query {q:?}");
            }
        }
    }
}
