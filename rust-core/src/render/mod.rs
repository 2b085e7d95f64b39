//! CPU raycasting of SAMR hierarchies (thesis 5.5.3–5.5.4) with the emission–absorption model
//! of 3.4.2 and the fixed or adaptive (4.3) ray integration.
//!
//! Why it is built this way:
//! * **Optical model.** Emission–absorption without scattering (eq. 3.7): η and κ come from
//!   the [`TransferFunction`] (3.4.1); the table's opacity refers to a unit distance u, so κ is
//!   a property of the material, not of the sampling.
//! * **Front to back.** Every ray composites I ← I + T·b_k, T ← T·T_k (eq. 3.12, 3.13) so it
//!   can stop once its opacity reaches [`RenderParams::early_termination`] (3.4.3).
//! * **Hierarchy traversal.** The kd decomposition of 5.2 gives disjoint same-level blocks;
//!   each ray walks them front to back and integrates the segment inside each (slab
//!   intersection) at that block's resolution (5.5.3), so no region is integrated twice and
//!   point location is one kd descent per block, not per sample. Consecutive blocks of one
//!   patch are one segment: the kd planes that cut a patch into blocks are not level
//!   boundaries.
//! * **Step per level.** Blocks of level l are sampled with Δ_l = Δ_0 · h_l/h_0 (5.5.2, Δ_0 the
//!   level-0 step, h the smallest spacing: Δ_0/r^l for ratio products r^l), and the opacity of
//!   a step of length Δ is 1 − (1 − α_0)^{Δ/u} (eq. 5.2 with the table's unit distance u in
//!   place of Δ_0; u = Δ_0 gives the thesis' form), so a constant field renders the same over
//!   any number of levels ([`RenderParams::opacity_correction`] switches it off to show the
//!   difference).
//! * **Adaptive integration.** [`Integration::Adaptive`] replaces fixed steps by the
//!   trapezoid/Simpson scheme with transparency-weighted local errors (4.3, eq. 4.1–4.13),
//!   with the stopping criterion (eq. 4.10) on the whole ray so that it bounds the error
//!   relative to the pixel, from a coarse initial discretisation that does not restart at
//!   every kd block; cell data, piecewise constant, is integrated exactly cell by cell.
//! * **Vertex data.** Trilinear with the canonical (dependent dangling node) values of 5.3 —
//!   the interpolant of [`crate::interp::Sampler`] — computed before the rays start for the
//!   vertices where levels or patches meet, so a ray sample costs a lookup in its block. They
//!   depend on the hierarchy only: a [`RenderCache`] keeps them from frame to frame.
//! * **Per-sample cost.** Each ray segment sets up its block's lattice coordinates and patch
//!   strides once (a sample is a direct array read, no point location), and the transfer
//!   function is resampled into tables holding, per level, the colour and opacity of a
//!   full step with eq. 5.2 applied, so a full step costs no logarithm or exponential
//!   (rebuilt when the transfer function or the steps change).
//! * **Level of detail.** [`RenderParams::max_level`] and [`RenderParams::lod_pixels`] cut the
//!   kd tree once per frame (5.5.4): a refined block is rendered with its own cells when its
//!   subgrid cells would project below the pixel threshold.
//! * **Empty-space skipping.** Value ranges per macro-cell of 8³ cells of every patch
//!   (`ranges`, once per array) and a prefix count over the transfer function's transparent
//!   value intervals (`skip`, once per transfer function) tell each ray segment which
//!   stretches classify to zero opacity; their steps are left out without moving the others,
//!   so the image is bit for bit the one without skipping
//!   ([`RenderParams::empty_space_skipping`]; the leaping of 4.4 over what the transfer
//!   function hides, done on the hierarchy's own bricks).
//! * **Parallel and deterministic.** Tiles of pixels are rendered in parallel with rayon; a
//!   pixel's value depends only on its ray, never on the tile schedule, so the image is bit
//!   for bit the same for any number of threads.
//!
//! Output: [`Image::rgba`] holds premultiplied RGBA as f32, row 0 at the top, composited over
//! [`RenderParams::background`]; [`Image::to_rgba8`] gives straight-alpha 8-bit pixels. Parallel
//! rays start in the plane through the eye, perspective rays at the eye: nothing behind it is
//! drawn. There is no depth output.
//!
//! GPU: with the cargo feature `gpu`, `gpu::GpuRenderer` renders the same frames with wgpu
//! (5.5.1–5.5.2): the patches of the cut uploaded once, one compute invocation per pixel
//! walking the kd tree front to back — fixed steps only (no adaptive integration). Tested
//! against this CPU path on lavapipe (Mesa's software Vulkan).

mod cache;
mod camera;
mod checks;
mod exp;
mod frame;
#[cfg(feature = "gpu")]
pub mod gpu;
mod integrate;
mod params;
mod pixel;
mod ranges;
mod sample;
mod skip;
mod tables;
mod transfer;
mod traverse;

pub use cache::RenderCache;
pub use camera::{Camera, Projection};
pub use frame::{render, render_with_progress, render_with_stops};
pub use params::{
    Accumulation, AdaptiveParams, Image, Integration, RenderParams, RenderRequest, RenderStats,
};
pub use transfer::{Classification, TransferFunction};
