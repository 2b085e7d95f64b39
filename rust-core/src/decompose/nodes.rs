//! Vertex classes at level boundaries (thesis 5.3, Fig. 5.4), derived from point location on
//! the kd-tree, so they hold for unrestricted hierarchies (neighbours several levels apart).

use super::kdtree::KdTree;

/// The class of a vertex of a leaf cell (Fig. 5.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexKind {
    /// Every leaf cell around the vertex is on the vertex's level.
    Interior,
    /// On a level boundary, and a corner of every leaf cell around it (white circles).
    LevelBoundary,
    /// Inside a face or edge of a coarser leaf cell around it (black circles): its value must
    /// be made dependent (5.3) or the cell split conformingly (5.4.3.3).
    Dangling,
}

/// A vertex's class plus the levels of the leaf cells around it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NodeClass {
    pub kind: VertexKind,
    /// Some of the 8 cells around the vertex lie outside the domain.
    pub on_domain_boundary: bool,
    pub coarsest_level: usize,
    pub finest_level: usize,
}

/// Classifies vertex `v` (in level `level`'s vertex index space) among the leaf cells of
/// levels ≤ `max_level`. `None` if no cell around it is inside the domain.
pub fn classify_vertex(
    kd: &KdTree,
    level: usize,
    v: [i64; 3],
    max_level: usize,
) -> Option<NodeClass> {
    let s = kd.scale(level);
    let vf = [0, 1, 2].map(|a| v[a] * s[a]);
    let (mut lo, mut hi, mut outside, mut dangling) = (usize::MAX, 0usize, false, false);
    for oct in 0..8 {
        let c = [0, 1, 2].map(|a| vf[a] - 1 + ((oct >> a) & 1) as i64);
        match kd.locate_cell(c, max_level) {
            None => outside = true,
            Some(b) => {
                lo = lo.min(b.level);
                hi = hi.max(b.level);
                let sc = kd.scale(b.level);
                // A vertex not on the coarse lattice sits inside that cell's face or edge.
                if (0..3).any(|a| vf[a].rem_euclid(sc[a]) != 0) {
                    dangling = true;
                }
            }
        }
    }
    if lo == usize::MAX {
        return None;
    }
    let kind = if dangling {
        VertexKind::Dangling
    } else if lo == hi && lo == level.min(max_level) {
        VertexKind::Interior
    } else {
        VertexKind::LevelBoundary
    };
    Some(NodeClass {
        kind,
        on_domain_boundary: outside,
        coarsest_level: lo,
        finest_level: hi,
    })
}
