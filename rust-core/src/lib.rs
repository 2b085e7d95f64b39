//! `samr`: visualisation algorithms that work on block-structured AMR hierarchies directly.
//!
//! Data flow: [`model`] (validated hierarchy) → [`decompose`] (kd-tree of same-level blocks,
//! point location, node classes) → [`interp`] (C0 sampling of cell and vertex data, cell →
//! vertex resampling) → [`slice`](mod@slice) (planar slices of the leaf cells, 5.4.1) →
//! [`heightfield`] (bars and transition-fan surfaces over axis slices, 5.4.2), [`iso`]
//! (crack-free isosurfaces of cell and vertex data, 5.4.3) and [`render`] (front-to-back
//! raycasting of the kd blocks with opacity correction, adaptive integration and level of
//! detail, 5.5); [`temporal`] (hierarchies between key frames, 5.6) and [`sparse`] (sparse
//! uniform volumes turned into hierarchies, 4.4) feed any of them.
//!
//! Beside the data flow: [`regrid`] (Berger–Rigoutsos clustering of tagged cells into
//! refinement boxes, 2.2.3; [`temporal`] merges key frames' grids with it) and [`synthetic`]
//! (generated hierarchies for tests and benchmarks, refined with [`regrid`]).
#![deny(unsafe_op_in_unsafe_fn)]

pub mod decompose;
pub mod distribute;
pub mod heightfield;
pub mod interp;
pub mod iso;
pub mod model;
pub mod regrid;
pub mod render;
pub mod slice;
pub mod sparse;
pub mod synthetic;
pub mod temporal;

mod error;
mod weld;
pub use error::Error;
