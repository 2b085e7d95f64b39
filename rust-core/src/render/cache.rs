//! What the frames of one hierarchy share ([`RenderCache`]), and the choice between the
//! CPU and the GPU raycaster.

use super::camera::Camera;
use super::frame::render_frame;
#[cfg(feature = "gpu")]
use super::gpu;
#[cfg(feature = "gpu")]
use super::params::Integration;
use super::params::{Image, RenderParams, RenderRequest};
use super::ranges::RangeCache;
use super::sample::VertexCache;
use super::tables::Tables;
use super::transfer::TransferFunction;
use crate::decompose::KdTree;
use crate::Error;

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
    /// Value ranges per patch macro-cell (empty-space skipping), per field and depth.
    ranges: RangeCache,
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

    /// Bytes of the vertex tables and value ranges held (the GPU's device buffers not
    /// counted).
    pub fn heap_bytes(&self) -> usize {
        self.vertices.heap_bytes() + self.ranges.heap_bytes()
    }

    /// [`render`](super::render) through this cache.
    pub fn render(
        &mut self,
        kd: &KdTree,
        field: &str,
        camera: &Camera,
        tf: &TransferFunction,
        params: &RenderParams,
    ) -> Result<Image, Error> {
        let req = RenderRequest {
            field,
            camera,
            tf,
            params,
            stops: None,
        };
        self.render_with_stops(kd, &req, &mut |_| true)
    }

    /// [`RenderCache::render_with_stops`], with `use_gpu` on the GPU where it can
    /// ([`gpu::GpuRenderer`]: fixed steps and an adapter found), else on the CPU;
    /// also says which ran.
    #[cfg(feature = "gpu")]
    pub fn render_preferring_gpu(
        &mut self,
        use_gpu: bool,
        kd: &KdTree,
        req: &RenderRequest,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<(Image, bool), Error> {
        if use_gpu && req.params.integration == Integration::Fixed {
            let slot = self
                .gpu
                .get_or_insert_with(|| gpu::GpuRenderer::new().map_err(|e| e.to_string()));
            if let Ok(g) = slot {
                return Ok((
                    g.render_with_stops(kd, req.field, req.camera, req.tf, req.params, req.stops)?,
                    true,
                ));
            }
        }
        let img = self.render_with_stops(kd, req, progress)?;
        Ok((img, false))
    }

    /// [`render_with_stops`](super::render_with_stops) through this cache.
    pub fn render_with_stops(
        &mut self,
        kd: &KdTree,
        req: &RenderRequest,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<Image, Error> {
        render_frame(
            kd,
            &mut self.vertices,
            &mut self.ranges,
            &mut self.tables,
            req,
            progress,
        )
    }
}
