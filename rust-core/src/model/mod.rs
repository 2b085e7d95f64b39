//! The SAMR data model (thesis 2.2.2): boxes, levels, patches, fields, validation, and the
//! relations derived from the boxes (nesting tree, covered cells).

mod box_tree;
mod field;
mod hierarchy;
mod index_box;
mod nesting;
pub(crate) mod ranges;

pub(crate) use box_tree::BoxTree;
pub use field::{Centering, Field, SampleBuf, Samples};
pub use hierarchy::{Hierarchy, HierarchyBuilder, Level, Patch, MAX_LATTICE_COORD};
pub use index_box::{Cells, IndexBox};
pub use nesting::{ChildPiece, Nesting};
