//! Decomposition of the hierarchy into disjoint same-level blocks (thesis 5.2): the kd-tree,
//! point location on it, visibility order, and the vertex classes of Fig. 5.4 derived from it.

mod kdtree;
mod lattice;
mod locator;
mod nodes;
mod summary;

pub use kdtree::{Block, KdNode, KdTree, NodeKind};
pub(crate) use lattice::FinestLattice;
pub use locator::Locator;
pub use nodes::{classify_vertex, NodeClass, VertexKind};
pub use summary::{leaf_blocks_per_patch, summary};
