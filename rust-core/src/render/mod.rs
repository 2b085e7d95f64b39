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

mod camera;
#[cfg(feature = "gpu")]
pub mod gpu;
mod integrate;
mod sample;
mod transfer;
mod traverse;

use glam::DVec3;
use rayon::prelude::*;

pub use camera::{Camera, Projection};
pub use transfer::{Classification, TransferFunction};

use crate::decompose::{Block, KdTree};
use crate::model::Centering;
use crate::Error;
use integrate::{AdaptiveRay, Counts, RayState};
use sample::{BlockCtx, Classifier, VertexCache};
use transfer::Tables;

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
    fn add(&mut self, o: &RenderStats) {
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

/// Renders `field` of `kd`'s hierarchy as seen by `camera`.
pub fn render(
    kd: &KdTree,
    field: &str,
    camera: &Camera,
    tf: &TransferFunction,
    params: &RenderParams,
) -> Result<Image, Error> {
    render_with_progress(kd, field, camera, tf, params, &mut |_| true)
}

/// [`render`] reporting the finished fraction in [0, 1] to `progress` on the calling thread
/// between batches of tiles; `progress` returning false aborts with [`Error::Aborted`]. Only
/// the calling thread calls it (VTK's progress and abort are not thread-safe).
pub fn render_with_progress(
    kd: &KdTree,
    field: &str,
    camera: &Camera,
    tf: &TransferFunction,
    params: &RenderParams,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Image, Error> {
    render_with_stops(kd, field, camera, tf, params, None, progress)
}

/// [`render_with_progress`] with rays stopped at opaque geometry: `stops[y · width + x]` (rows
/// top to bottom) is the world point where an opaque surface hides everything behind it on
/// pixel (x, y)'s ray, or non-finite where there is none. This is how a volume intermixes with
/// the depth buffer of a scene: the volume in front of the surface is integrated, nothing
/// behind it.
pub fn render_with_stops(
    kd: &KdTree,
    field: &str,
    camera: &Camera,
    tf: &TransferFunction,
    params: &RenderParams,
    stops: Option<&[[f64; 3]]>,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Image, Error> {
    RenderCache::default().render_with_stops(kd, field, camera, tf, params, stops, progress)
}

/// What the frames of one hierarchy share that does not depend on the camera: the canonical
/// vertex values of vertex fields (5.3), per patch and search depth, filled as frames' kd
/// cuts first render them, and the last transfer function's tables. The free functions start from
/// an empty cache every frame; a caller rendering a hierarchy repeatedly (interaction,
/// animation, several views) keeps one and renders through it, so only the first frame pays
/// for the vertex tables (seconds on hierarchies with ~10⁴ patches). The image is the same
/// either way. A cache used with another hierarchy drops what it holds and starts over.
/// Memory: one f64 per vertex of every rendered (patch, depth) pair of a vertex field, none
/// where a patch's own f64 samples are its canonical values (the cell → vertex resampling at
/// full depth), which are read in place.
#[derive(Default)]
pub struct RenderCache {
    vertices: VertexCache,
    /// The last frame's transfer-function tables, reused while the transfer function and
    /// the level steps stay the same (building them classifies ~10⁴–10⁵ values exactly).
    tables: Option<Tables>,
    /// The GPU renderer, made on the first frame that asks for it; `Err` keeps why no
    /// adapter was found, so later frames do not search again.
    #[cfg(feature = "gpu")]
    gpu: Option<Result<gpu::GpuRenderer, String>>,
}

impl RenderCache {
    pub fn new() -> RenderCache {
        RenderCache::default()
    }

    /// Bytes of the vertex tables held (the GPU's device buffers not counted).
    pub fn heap_bytes(&self) -> usize {
        self.vertices.heap_bytes()
    }

    /// [`render`] through this cache.
    pub fn render(
        &mut self,
        kd: &KdTree,
        field: &str,
        camera: &Camera,
        tf: &TransferFunction,
        params: &RenderParams,
    ) -> Result<Image, Error> {
        self.render_with_stops(kd, field, camera, tf, params, None, &mut |_| true)
    }

    /// [`RenderCache::render_with_stops`], with `use_gpu` on the GPU where it can
    /// ([`gpu::GpuRenderer`]: fixed steps and an adapter found), else on the CPU;
    /// also says which ran.
    #[cfg(feature = "gpu")]
    #[allow(clippy::too_many_arguments)]
    pub fn render_preferring_gpu(
        &mut self,
        use_gpu: bool,
        kd: &KdTree,
        field: &str,
        camera: &Camera,
        tf: &TransferFunction,
        params: &RenderParams,
        stops: Option<&[[f64; 3]]>,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<(Image, bool), Error> {
        if use_gpu && params.integration == Integration::Fixed {
            let slot = self
                .gpu
                .get_or_insert_with(|| gpu::GpuRenderer::new().map_err(|e| e.to_string()));
            if let Ok(g) = slot {
                return Ok((
                    g.render_with_stops(kd, field, camera, tf, params, stops)?,
                    true,
                ));
            }
        }
        let img = self.render_with_stops(kd, field, camera, tf, params, stops, progress)?;
        Ok((img, false))
    }

    /// [`render_with_stops`] through this cache.
    #[allow(clippy::too_many_arguments)]
    pub fn render_with_stops(
        &mut self,
        kd: &KdTree,
        field: &str,
        camera: &Camera,
        tf: &TransferFunction,
        params: &RenderParams,
        stops: Option<&[[f64; 3]]>,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<Image, Error> {
        render_frame(
            kd,
            &mut self.vertices,
            &mut self.tables,
            field,
            camera,
            tf,
            params,
            stops,
            progress,
        )
    }
}

/// The step Δ_l of every level (5.5.2): `step` (default half the root spacing) on level 0,
/// scaled by the levels' spacings, so Δ_l = Δ_0 / r^l for ratio r. Fails where the steps
/// could make one ray take more than `MAX_STEPS_PER_RAY` samples (a step from input must not
/// make the work unbounded). The bound sums, over the levels up to `max_level`, the longest
/// chord through the bounding box of the level's patches over its step: a ray samples level
/// l only inside its patches. So a deep zoom-in hierarchy (cosmology runs refine 20–30 levels
/// around one halo) renders with the default step, which the domain's diagonal over the
/// finest step would refuse.
pub(crate) fn level_steps(
    h: &crate::model::Hierarchy,
    step: Option<f64>,
    max_level: usize,
) -> Result<Vec<f64>, Error> {
    let min_h = |l: usize| {
        h.level(l)
            .spacing
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    };
    let step0 = step.unwrap_or(0.5 * min_h(0));
    // Level 0 keeps `step0` itself (step0 · h/h may round an ulp away).
    let steps: Vec<f64> = (0..h.num_levels())
        .map(|l| {
            if l == 0 {
                step0
            } else {
                step0 * min_h(l) / min_h(0)
            }
        })
        .collect();
    let per_ray: f64 = (0..=max_level)
        .map(|l| {
            let patches = h.level(l).patches.iter().map(|&p| h.patch(p).cells);
            patches.reduce(|a, b| a.union_bounds(&b)).map_or(0.0, |bb| {
                let (lo, hi) = h.box_bounds(l, &bb);
                (DVec3::from(hi) - DVec3::from(lo)).length() / steps[l]
            })
        })
        .sum();
    if per_ray.is_nan() || per_ray > MAX_STEPS_PER_RAY {
        return Err(Error::InvalidArgument(format!(
            "sample distance {step0} gives up to {per_ray:.3e} steps per ray through levels \
             0..={max_level} (at most {MAX_STEPS_PER_RAY:e}): a larger sample distance or a \
             lower maximal level renders it"
        )));
    }
    Ok(steps)
}

/// One frame, the work of [`RenderCache::render_with_stops`].
#[allow(clippy::too_many_arguments)]
fn render_frame(
    kd: &KdTree,
    cache: &mut VertexCache,
    tables: &mut Option<Tables>,
    field: &str,
    camera: &Camera,
    tf: &TransferFunction,
    params: &RenderParams,
    stops: Option<&[[f64; 3]]>,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Image, Error> {
    let frame = camera.frame()?;
    if let Some(s) = stops {
        if s.len() != frame.width * frame.height {
            return Err(Error::InvalidArgument(format!(
                "{} stop points for a {}×{} image",
                s.len(),
                frame.width,
                frame.height
            )));
        }
    }
    let h = kd.hierarchy();
    let fld = h.field(field)?;
    let p = validate(params)?;
    let max_level = params.max_level.min(h.finest_level());
    let steps = level_steps(h, params.step, max_level)?;
    let (dlo, dhi) = h.domain_bounds();
    let (dlo, dhi) = (DVec3::from(dlo), DVec3::from(dhi));
    if !progress(0.0) {
        return Err(Error::Aborted);
    }
    let cut = traverse::lod_cut(kd, &frame, max_level, params.lod_pixels);
    let tree = traverse::WalkTree::new(kd, &cut);
    let vertices = match fld.centering {
        Centering::Cell => None,
        Centering::Vertex => {
            let needed = traverse::rendered_patches(kd, &cut, max_level);
            cache.fill(kd, field, &needed)?;
            Some(cache.table(fld, max_level, &needed))
        }
    };
    let steps = &steps[..=max_level];
    if !tables.as_ref().is_some_and(|t| t.is_for(tf, steps)) {
        *tables = None;
    }
    let tables = tables.get_or_insert_with(|| Tables::new(tf, steps));
    let cls = Classifier::new(h, fld, tables, params.classification, vertices);
    let bg = params.background;
    let ctx = Ctx {
        kd,
        frame,
        cls,
        tree: &tree,
        max_level,
        domain: (dlo, dhi),
        params: p,
        cell_data: fld.centering == Centering::Cell,
        bg_premult: [bg[0] * bg[3], bg[1] * bg[3], bg[2] * bg[3], bg[3]],
        stops,
    };

    let (w, hgt, ts) = (frame.width, frame.height, p.tile);
    let (tx, ty) = (w.div_ceil(ts), hgt.div_ceil(ts));
    let tiles: Vec<(usize, usize)> = (0..ty)
        .flat_map(|j| (0..tx).map(move |i| (i * ts, j * ts)))
        .collect();
    let mut img = Image {
        width: w,
        height: hgt,
        rgba: vec![0.0; 4 * w * hgt],
        stats: RenderStats {
            lod_blocks: cut.lod_blocks,
            ..Default::default()
        },
    };
    // Batches let the calling thread report progress and honour abort; their size only
    // changes how often it is asked, never a pixel. About 16 per frame: every batch ends in
    // a join, where the workers wait for the slowest tile and the copy below, so 64 small
    // ones cost a 512² frame 10–30 % (examples/bench_render.rs).
    let batch = (8 * rayon::current_num_threads().max(1)).max(tiles.len().div_ceil(16));
    for (bi, chunk) in tiles.chunks(batch).enumerate() {
        let done: Vec<(Vec<[f32; 4]>, RenderStats)> = chunk
            .par_iter()
            .map_init(Scratch::default, |sc, &(x0, y0)| ctx.tile(sc, x0, y0))
            .collect();
        for (&(x0, y0), (px, st)) in chunk.iter().zip(&done) {
            img.stats.add(st);
            let (x1, y1) = ((x0 + ts).min(w), (y0 + ts).min(hgt));
            let mut k = 0;
            for y in y0..y1 {
                for x in x0..x1 {
                    let i = 4 * (y * w + x);
                    img.rgba[i..i + 4].copy_from_slice(&px[k]);
                    k += 1;
                }
            }
        }
        let frac = ((bi + 1) * batch).min(tiles.len()) as f64 / tiles.len() as f64;
        if !progress(frac) {
            return Err(Error::Aborted);
        }
    }
    Ok(img)
}

/// The ray parameter where the ray o + t·d meets the plane through opaque-geometry point
/// `stop` orthogonal to it (the stop's depth along the ray); +∞ for a non-finite stop (no
/// geometry on that pixel).
pub(crate) fn stop_parameter(o: DVec3, d: DVec3, stop: [f64; 3]) -> f64 {
    let stop = DVec3::from(stop);
    if stop.is_finite() {
        (stop - o).dot(d) / d.length_squared()
    } else {
        f64::INFINITY
    }
}

/// Most steps one ray may take at the rendered finest level.
const MAX_STEPS_PER_RAY: f64 = 1e7;

/// Checks the parameters that come from outside; returns them unchanged.
fn validate(p: &RenderParams) -> Result<RenderParams, Error> {
    let bad = |m: String| Err(Error::InvalidArgument(m));
    if let Some(s) = p.step {
        if !(s.is_finite() && s > 0.0) {
            return bad(format!("sample distance {s} must be finite and positive"));
        }
    }
    if !(p.lod_pixels.is_finite() && p.lod_pixels >= 0.0) {
        return bad(format!(
            "LOD pixel threshold {} must be finite and ≥ 0",
            p.lod_pixels
        ));
    }
    if !(p.early_termination > 0.0 && p.early_termination <= 1.0) {
        return bad(format!(
            "early ray termination opacity {} is not in (0, 1]",
            p.early_termination
        ));
    }
    if p.background.iter().any(|x| !(0.0..=1.0).contains(x)) {
        return bad(format!("background {:?} is not in [0, 1]", p.background));
    }
    if p.tile == 0 {
        return bad("tile size 0".into());
    }
    if let Integration::Adaptive(a) = p.integration {
        if !(a.c_tol.is_finite() && a.c_tol > 0.0) {
            return bad(format!("c_tol {} must be finite and positive", a.c_tol));
        }
        if !(a.initial_step.is_finite() && a.initial_step > 0.0 && a.initial_step <= 1e6) {
            return bad(format!(
                "adaptive initial step {} must be in (0, 1e6]",
                a.initial_step
            ));
        }
        if a.max_refinements > 30 {
            return bad(format!(
                "adaptive max_refinements {} exceeds 30",
                a.max_refinements
            ));
        }
        if !p.opacity_correction {
            return bad(
                "opacity_correction = false applies to fixed steps only; adaptive \
                 integration always integrates κ per unit length"
                    .into(),
            );
        }
    }
    Ok(*p)
}

/// Per-thread scratch: reused buffers, never part of a result.
#[derive(Default)]
struct Scratch<'a> {
    stack: Vec<(u32, f64, f64)>,
    adaptive: AdaptiveRay<'a>,
}

/// What every ray of a frame shares.
struct Ctx<'a> {
    kd: &'a KdTree,
    frame: camera::Frame,
    cls: Classifier<'a>,
    tree: &'a traverse::WalkTree,
    max_level: usize,
    domain: (DVec3, DVec3),
    params: RenderParams,
    /// Cell-centred field (nearest neighbour, piecewise constant along a ray).
    cell_data: bool,
    bg_premult: [f64; 4],
    /// Per pixel, where opaque geometry ends the ray (see [`render_with_stops`]).
    stops: Option<&'a [[f64; 3]]>,
}

impl Ctx<'_> {
    fn tile<'s>(
        &'s self,
        sc: &mut Scratch<'s>,
        x0: usize,
        y0: usize,
    ) -> (Vec<[f32; 4]>, RenderStats) {
        let ts = self.params.tile;
        let (x1, y1) = (
            (x0 + ts).min(self.frame.width),
            (y0 + ts).min(self.frame.height),
        );
        let mut st = RenderStats::default();
        let mut out = Vec::with_capacity((x1 - x0) * (y1 - y0));
        for y in y0..y1 {
            for x in x0..x1 {
                out.push(self.pixel(sc, x, y, &mut st));
            }
        }
        (out, st)
    }

    fn pixel<'s>(
        &'s self,
        sc: &mut Scratch<'s>,
        x: usize,
        y: usize,
        st: &mut RenderStats,
    ) -> [f32; 4] {
        let (o, d) = self.frame.ray(x, y);
        let path = traverse::Ray::new(o, d);
        let (a, mut b) = path.slab(self.domain.0, self.domain.1);
        let a = a.max(0.0);
        if let Some(stops) = self.stops {
            b = b.min(stop_parameter(o, d, stops[y * self.frame.width + x]));
        }
        let p = &self.params;
        let mut ray = RayState {
            c: [0.0; 3],
            t: 1.0,
            f32: p.accumulation == Accumulation::F32,
            stop_alpha: p.early_termination,
        };
        if a < b {
            st.rays += 1;
            let mut n = Counts::default();
            let Scratch { stack, adaptive } = sc;
            adaptive.clear();
            // Consecutive blocks of one patch (and search depth, for vertex data) are
            // integrated as one segment over the patch's lattice: they are pieces of one
            // uniform grid that the kd planes of other patches cut apart, and a segment per
            // piece would restart the step grid and take a partial step at every cut (half
            // of all segments on the synthetic data set). The walk never visits another
            // block between two such pieces: a ray leaves a patch box once (it is convex),
            // and cells a finer level covers are other blocks.
            let mut pending: Option<(BlockCtx, f64, f64)> = None;
            traverse::walk_ray(self.tree, &path, (a, b), stack, |seg| {
                let depth = if seg.coarse {
                    seg.block.level
                } else {
                    self.max_level
                };
                if let Some((bc, _, t1)) = &mut pending {
                    // The search depth selects canonical vertex values; cell data has none.
                    if bc.block.patch == seg.block.patch && (self.cell_data || bc.depth == depth) {
                        *t1 = seg.t1;
                        return true;
                    }
                }
                if let Some((bc, t0, t1)) = pending.take() {
                    st.segments += 1;
                    if !self.segment(adaptive, bc, &path, (t0, t1), &mut ray, &mut n) {
                        return false;
                    }
                }
                let patch = self.kd.hierarchy().patch(seg.block.patch);
                let block = Block {
                    cells: patch.cells,
                    ..seg.block
                };
                pending = Some((BlockCtx { block, depth }, seg.t0, seg.t1));
                true
            });
            if let Some((bc, t0, t1)) = pending {
                st.segments += 1;
                self.segment(adaptive, bc, &path, (t0, t1), &mut ray, &mut n);
            }
            if let Integration::Adaptive(ap) = p.integration {
                adaptive.finish(&ap, &mut ray, &mut n);
            }
            st.evaluations += n.evaluations;
            st.intervals += n.intervals;
            if ray.done() {
                st.terminated += 1;
            }
        }
        let bg = self.bg_premult;
        let t = ray.t;
        [
            (ray.c[0] + t * bg[0]) as f32,
            (ray.c[1] + t * bg[1]) as f32,
            (ray.c[2] + t * bg[2]) as f32,
            (1.0 - t + t * bg[3]) as f32,
        ]
    }

    /// Integrates the ray `path` over [t0, t1] inside the patch block `bc`; false once the
    /// ray is opaque enough to stop.
    fn segment<'s>(
        &'s self,
        adaptive: &mut AdaptiveRay<'s>,
        bc: BlockCtx,
        path: &traverse::Ray,
        (t0, t1): (f64, f64),
        ray: &mut RayState,
        n: &mut Counts,
    ) -> bool {
        let p = &self.params;
        let (o, d) = (path.o, path.d);
        let tables = self.cls.tables();
        let step = tables.step_table(bc.block.level);
        match p.integration {
            Integration::Fixed => {
                // Without the correction every level steps Δ_l with level-0 opacity.
                let opacity = if p.opacity_correction {
                    step
                } else {
                    tables.step_table(0)
                };
                integrate::fixed(
                    &self.cls.probe(&bc, o, d),
                    opacity,
                    step.len,
                    (t0, t1),
                    !p.opacity_correction,
                    ray,
                    n,
                );
                !ray.done()
            }
            Integration::Adaptive(_) if self.cell_data => {
                // Piecewise constant: each cell's chord integrated exactly (see
                // integrate::cells_exact for why not the bisection of 4.3).
                integrate::cells_exact(&self.cls.probe(&bc, o, d), (t0, t1), ray, n);
                !ray.done()
            }
            Integration::Adaptive(ap) => {
                adaptive.push_segment(
                    &self.cls,
                    bc,
                    (o, d),
                    (t0, t1),
                    step.len,
                    &ap,
                    p.early_termination,
                    n,
                );
                1.0 - adaptive.transparency() < p.early_termination
            }
        }
    }
}
