//! The parameters of a frame (integration, level of detail, background, tiles), the request
//! that names everything one frame renders, and its result (the image and what rendering it
//! took).

use rayon::prelude::*;

use super::camera::Camera;
use super::transfer::{Classification, TransferFunction};

/// One frame to render: the field, the view, the colours and the options, and where opaque
/// geometry stops the rays. `stops[y · width + x]` (rows top to bottom) is the world point
/// where an opaque surface hides everything behind it on pixel (x, y)'s ray, or non-finite
/// where there is none (see [`render_with_stops`](super::render_with_stops)); `None` stops no
/// ray.
#[derive(Clone, Copy, Debug)]
pub struct RenderRequest<'a> {
    pub field: &'a str,
    pub camera: &'a Camera,
    pub tf: &'a TransferFunction,
    pub params: &'a RenderParams,
    pub stops: Option<&'a [[f64; 3]]>,
}

/// How each ray segment is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integration {
    /// Midpoint steps per block segment, each treated as homogeneous: ⌈length/Δ_l⌉ steps, all
    /// of length Δ_l but the last, which takes the rest (so full steps read their colour and
    /// eq. 5.2 opacity from per-level tables).
    Fixed,
    /// Error-controlled trapezoid/Simpson bisection (4.3) over the whole ray for vertex data
    /// (C0 trilinear, the integrand 4.3 is designed for): a coarse initial discretisation of
    /// `initial_step`·Δ_l intervals that run on across blocks where the interpolant is
    /// continuous, refined only where the transparency-weighted error (eq. 4.13) asks. Cell
    /// data (nearest neighbour, a jump at every cell face) is integrated exactly instead,
    /// one evaluation per cell crossed with the homogeneous formula, since bisection cannot
    /// resolve jumps. Either way the ray ends exactly where T reaches the early-termination
    /// threshold.
    Adaptive(AdaptiveParams),
}

/// Parameters of the adaptive integration of 4.3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveParams {
    /// Relative precision c_tol of the stopping criterion e_glob ≤ c_tol·|S(G)| (eq. 4.10). The
    /// default 3·10⁻³ (the thesis measured at 10⁻², 4.3.3) keeps the image error of the
    /// bench's hierarchies (`examples/bench_render.rs`) at or below that of default fixed
    /// steps; 10⁻² saves more evaluations at up to twice fixed stepping's mean error.
    pub c_tol: f64,
    /// Length of the initial intervals in units of the block's step Δ_l (> 0). Each interval
    /// costs two evaluations, so 6 starts with a third of the evaluations of fixed stepping
    /// and leaves the rest to the refinement. Much coarser initial grids miss thin features
    /// whose samples all fall in zero-opacity regions (the limitation 4.3.3 reports).
    pub initial_step: f64,
    /// Most bisections of an initial interval (≤ 30): bounds the work where the
    /// trapezoid–Simpson difference does not vanish under refinement.
    pub max_refinements: u32,
}

impl Default for AdaptiveParams {
    fn default() -> Self {
        AdaptiveParams {
            c_tol: 3e-3,
            initial_step: 6.0,
            max_refinements: 6,
        }
    }
}

/// Precision of the per-ray accumulators I and T.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Accumulation {
    /// Round I and T to f32 after every compositing step (what an f32 frame buffer gives).
    F32,
    #[default]
    F64,
}

/// Everything of a frame besides camera, field and transfer function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderParams {
    /// Deepest level rendered (5.5.4 "a maximal level at which the hierarchy traversal is
    /// stopped"); clamped to the finest level.
    pub max_level: usize,
    /// Refined blocks whose subgrid cells project to fewer pixels than this are rendered with
    /// their own cells (5.5.4); 0 disables the test.
    pub lod_pixels: f64,
    /// Level-0 sample distance Δ_0 in world units; `None` takes half the smallest level-0
    /// spacing. Level l uses Δ_0 · h_l/h_0.
    pub step: Option<f64>,
    /// Opacity correction of eq. 5.2 for fixed steps (always on for adaptive integration,
    /// which integrates κ per unit length).
    pub opacity_correction: bool,
    pub classification: Classification,
    pub integration: Integration,
    /// Early ray termination once the ray's opacity reaches this value, in (0, 1]; 1 keeps
    /// going until T is exactly 0 or the ray leaves the domain.
    pub early_termination: f64,
    pub accumulation: Accumulation,
    /// Straight-alpha RGBA behind the volume, each in [0, 1].
    pub background: [f64; 4],
    /// Tile edge in pixels for the parallel schedule (≥ 1); does not change the image.
    pub tile: usize,
    /// Leave out the samples of macro-cells (8³ cells of a patch) whose values the transfer
    /// function maps to zero opacity (on by default). Only samples that would composite
    /// nothing are left out and the others keep their positions, so the image is the same;
    /// off evaluates every step, for comparison.
    pub empty_space_skipping: bool,
}

impl Default for RenderParams {
    fn default() -> Self {
        RenderParams {
            max_level: usize::MAX,
            lod_pixels: 0.0,
            step: None,
            opacity_correction: true,
            classification: Classification::Post,
            integration: Integration::Fixed,
            early_termination: 0.99,
            accumulation: Accumulation::F64,
            background: [0.0; 4],
            tile: 16,
            empty_space_skipping: true,
        }
    }
}

/// Work counters of a frame (sums over pixels, so independent of the schedule).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Rays that hit the domain.
    pub rays: u64,
    /// Ray–block segments integrated.
    pub segments: u64,
    /// Field evaluations (classified samples) — what adaptive integration saves.
    pub evaluations: u64,
    /// Integration intervals composited.
    pub intervals: u64,
    /// Rays stopped by early ray termination.
    pub terminated: u64,
    /// Refined blocks the LOD cut renders with their own cells because of `lod_pixels`.
    pub lod_blocks: u64,
}

impl RenderStats {
    pub(super) fn add(&mut self, o: &RenderStats) {
        self.rays += o.rays;
        self.segments += o.segments;
        self.evaluations += o.evaluations;
        self.intervals += o.intervals;
        self.terminated += o.terminated;
    }
}

/// A rendered frame: `rgba` is premultiplied RGBA, 4 floats per pixel, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<f32>,
    pub stats: RenderStats,
}

impl Image {
    /// Premultiplied RGBA of pixel (x, y); `None` outside the image.
    pub fn pixel(&self, x: usize, y: usize) -> Option<[f32; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 4 * (y * self.width + x);
        let p = self.rgba.get(i..i + 4)?;
        Some([p[0], p[1], p[2], p[3]])
    }

    /// Straight-alpha 8-bit RGBA (what PNG and VTK image data expect), rows top to bottom.
    /// Rows in parallel: serially this was 6 % of a 512² frame.
    pub fn to_rgba8(&self) -> Vec<u8> {
        // Clamped to [0, 1], so + 0.5 and truncation round to nearest (`round` is a libm
        // call on baseline x86-64).
        let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
        let mut out = vec![0u8; self.rgba.len()];
        let row = 4 * self.width.max(1);
        out.par_chunks_mut(row)
            .zip(self.rgba.par_chunks(row))
            .for_each(|(o, px)| {
                for (o, p) in o.chunks_exact_mut(4).zip(px.chunks_exact(4)) {
                    let a = p[3];
                    let s = if a > 0.0 { 1.0 / a } else { 0.0 };
                    o.copy_from_slice(&[q(p[0] * s), q(p[1] * s), q(p[2] * s), q(a)]);
                }
            });
        out
    }
}
