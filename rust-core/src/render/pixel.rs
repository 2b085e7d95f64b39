//! One pixel's ray: what every ray of a frame shares, a tile of pixels, the ray's walk
//! over the kd blocks front to back and the integration of each segment.

use glam::DVec3;

use super::camera;
use super::integrate::{self, AdaptiveRay, Counts, RayState};
use super::params::{Accumulation, Integration, RenderParams, RenderStats};
use super::sample::{BlockCtx, Classifier};
use super::traverse;
use crate::decompose::{Block, KdTree};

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

/// Per-thread scratch: reused buffers, never part of a result.
#[derive(Default)]
pub(super) struct Scratch<'a> {
    stack: Vec<(u32, f64, f64)>,
    adaptive: AdaptiveRay<'a>,
}

/// What every ray of a frame shares.
pub(super) struct Ctx<'a> {
    pub(super) kd: &'a KdTree,
    pub(super) frame: camera::Frame,
    pub(super) cls: Classifier<'a>,
    pub(super) tree: &'a traverse::WalkTree,
    pub(super) max_level: usize,
    pub(super) domain: (DVec3, DVec3),
    pub(super) params: RenderParams,
    /// Cell-centred field (nearest neighbour, piecewise constant along a ray).
    pub(super) cell_data: bool,
    pub(super) bg_premult: [f64; 4],
    /// Per pixel, where opaque geometry ends the ray (see [`render_with_stops`](super::render_with_stops)).
    pub(super) stops: Option<&'a [[f64; 3]]>,
}

impl Ctx<'_> {
    pub(super) fn tile<'s>(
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
                let segment = integrate::Segment {
                    block: bc,
                    ray: (o, d),
                    t: (t0, t1),
                    step: step.len,
                };
                adaptive.push_segment(&self.cls, segment, &ap, p.early_termination, n);
                1.0 - adaptive.transparency() < p.early_termination
            }
        }
    }
}
