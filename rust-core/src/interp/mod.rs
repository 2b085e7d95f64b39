//! Interpolation of SAMR fields (thesis 5.3): point evaluation with a maximal search depth,
//! nearest-neighbour for cell data and C0 trilinear interpolation for vertex data (dangling
//! nodes made dependent), and the resampling of cell data to the vertices (Fig. 5.5).
//!
//! * `canonical`: the one value per lattice vertex that every cell around it uses.
//! * `sampler`: [`Sampler`], evaluation at points, single or in parallel batches.
//! * `resample`: [`cell_to_vertex`] (or [`cell_to_vertex_into`] the caller's buffers), eq. 5.1
//!   with the level-boundary rules of 5.3.0.2.

pub(crate) mod canonical;
mod resample;
mod sampler;

pub use resample::{cell_to_vertex, cell_to_vertex_into};
pub use sampler::Sampler;
