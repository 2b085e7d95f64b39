//! Which boxes of one level meet a query box: the box queries of grid merging and key-frame
//! projection (5.6.1–5.6.2) without testing every pair of patches.
//!
//! The boxes of one level are disjoint, so sorting them by their low x corner and bounding
//! their x extent bounds the candidates of a query to a window of that sort order. A kd-tree
//! or an R-tree would bound the worst case better; AMR patches of one level have similar
//! sizes (a blocking factor and a maximal grid size), where this window is as tight and
//! needs no crate.

use crate::model::IndexBox;

pub(crate) struct BoxIndex {
    /// (box, caller's id), sorted by `lo[0]`.
    sorted: Vec<(IndexBox, usize)>,
    /// The largest x extent of any box, minus one.
    reach: i64,
}

impl BoxIndex {
    pub(crate) fn new(boxes: impl IntoIterator<Item = (IndexBox, usize)>) -> Self {
        let mut sorted: Vec<(IndexBox, usize)> = boxes.into_iter().collect();
        sorted.sort_by_key(|(b, id)| (b.lo[0], *id));
        let reach = sorted
            .iter()
            .map(|(b, _)| b.hi[0] - b.lo[0])
            .max()
            .unwrap_or(0);
        BoxIndex { sorted, reach }
    }

    /// The (box, id) pairs that intersect `q`, with the intersection, in ascending `lo[0]`
    /// order (deterministic).
    pub(crate) fn overlapping<'a>(
        &'a self,
        q: &'a IndexBox,
    ) -> impl Iterator<Item = (IndexBox, usize, IndexBox)> + 'a {
        // A box can reach q only if lo[0] ≥ q.lo[0] − reach and lo[0] ≤ q.hi[0].
        let start = self
            .sorted
            .partition_point(|(b, _)| b.lo[0] < q.lo[0].saturating_sub(self.reach));
        self.sorted[start..]
            .iter()
            .take_while(move |(b, _)| b.lo[0] <= q.hi[0])
            .filter_map(move |(b, id)| b.intersect(q).map(|i| (*b, *id, i)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exactly_the_overlapping_boxes() {
        let boxes: Vec<(IndexBox, usize)> = (0..6)
            .flat_map(|i| {
                (0..3).map(move |j| {
                    let w = 1 + (i + j) % 3;
                    (
                        IndexBox::new([4 * i, 4 * j, 0], [4 * i + w, 4 * j + 2, 3]),
                        3 * i + j,
                    )
                })
            })
            .map(|(b, id)| (b, id as usize))
            .collect();
        let index = BoxIndex::new(boxes.clone());
        for q in [
            IndexBox::new([0, 0, 0], [30, 30, 3]),
            IndexBox::new([5, 3, 1], [9, 6, 1]),
            IndexBox::new([22, 0, 0], [22, 0, 0]),
            IndexBox::new([-5, -5, -5], [-1, 10, 10]),
        ] {
            let mut got: Vec<usize> = index.overlapping(&q).map(|(_, id, _)| id).collect();
            got.sort();
            let mut want: Vec<usize> = boxes
                .iter()
                .filter(|(b, _)| b.intersect(&q).is_some())
                .map(|(_, id)| *id)
                .collect();
            want.sort();
            assert_eq!(got, want, "query {q:?}");
        }
    }
}
