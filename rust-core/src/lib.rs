//! `samr`: visualisation algorithms that work on block-structured AMR hierarchies directly.
//!
//! Data flow: [`model`] (validated hierarchy) → [`cluster`] (Berger–Rigoutsos boxes) →
//! [`decompose`] (kd-tree of same-level blocks, point location, node classes).
#![deny(unsafe_op_in_unsafe_fn)]

pub mod cluster;
pub mod decompose;
pub mod model;
pub mod synth;

mod error;
pub use error::Error;
