//! Rendering a frame on the CPU: the entry points, and the frame's tiles rendered in
//! parallel batches between which the calling thread reports progress.

use glam::DVec3;
use rayon::prelude::*;

use super::cache::RenderCache;
use super::camera::Camera;
use super::checks::{level_steps, validate};
use super::params::{Image, RenderParams, RenderRequest, RenderStats};
use super::pixel::{Ctx, Scratch};
use super::ranges::RangeCache;
use super::sample::{Classifier, VertexCache};
use super::skip::FrameSkip;
use super::tables::Tables;
use super::transfer::TransferFunction;
use super::traverse;
use crate::decompose::KdTree;
use crate::model::Centering;
use crate::Error;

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
    let req = RenderRequest {
        field,
        camera,
        tf,
        params,
        stops,
    };
    RenderCache::default().render_with_stops(kd, &req, progress)
}

/// One frame, the work of [`RenderCache::render_with_stops`].
pub(super) fn render_frame(
    kd: &KdTree,
    cache: &mut VertexCache,
    ranges: &mut RangeCache,
    tables: &mut Option<Tables>,
    req: &RenderRequest,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Image, Error> {
    let &RenderRequest {
        field,
        camera,
        tf,
        params,
        stops,
    } = req;
    if kd.hierarchy().is_distributed() {
        // Each process would render its own blocks and the images be composited in kd
        // order; that compositing is not built yet, and a partial image must not pass for
        // the whole one.
        return Err(Error::InvalidArgument(
            "volume rendering of a hierarchy distributed over processes is not supported yet"
                .into(),
        ));
    }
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
    let needed = traverse::rendered_patches(kd, &cut, max_level);
    let vertices = match fld.centering {
        Centering::Cell => None,
        Centering::Vertex => {
            cache.fill(kd, field, &needed)?;
            Some(cache.table(fld, max_level, &needed))
        }
    };
    let steps = &steps[..=max_level];
    if !tables.as_ref().is_some_and(|t| t.is_for(tf, steps)) {
        *tables = None;
    }
    let tables = tables.get_or_insert_with(|| Tables::new(tf, steps));
    // Empty-space skipping: the value ranges once per array (and depth), the empty
    // macro-cells per frame from the transfer function's prefix table (no pass over the data).
    let skip = params.empty_space_skipping.then(|| {
        ranges.fill(h, fld, &needed, vertices.as_ref());
        FrameSkip::new(h, ranges, fld, &needed, tables.opacity(), max_level)
    });
    let cls = Classifier::new(
        h,
        fld,
        tables,
        params.classification,
        vertices,
        skip.as_ref(),
    );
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
