//! Regridding: the boxes that refine a level, made from the cells tagged for refinement.
//!
//! Not a stage of the visualisation data flow — the algorithms take the hierarchy a
//! simulation wrote — but the step that gives SAMR hierarchies their shape (thesis 2.2.3):
//! [`crate::temporal`] uses it for the merged grids of key frames (5.6.1), and
//! [`crate::synthetic`] to generate test and benchmark hierarchies the way a simulation
//! would.

mod berger_rigoutsos;

pub use berger_rigoutsos::{berger_rigoutsos, ClusterParams, TagMask};
