//! Benchmark (not a test): 512² frames of the GPU raycaster (`samr::render::gpu`, thesis
//! 5.5.1–5.5.2) against the CPU raycaster (`RenderCache::render`, all rayon threads) on
//! generated hierarchies, cell and vertex data, fixed integration. Both renderers draw one
//! warm-up frame first (shader compilation, uploads, canonical vertex tables), then the
//! median of `SAMR_BENCH_FRAMES` (default 5) frames is reported; the GPU time includes the
//! per-frame upload of camera and block order and the image readback.
//!
//! Run: `cargo run --release -p samr --features gpu --example bench_gpu`;
//! `SAMR_BENCH_STEP=s` multiplies the level-0 step (default half the level-0 spacing).

use std::time::Instant;

use samr::decompose::KdTree;
use samr::render::gpu::GpuRenderer;
use samr::render::{Image, RenderCache, RenderParams};
use samr::Error;

#[path = "common/cases.rs"]
mod cases;
#[path = "common/view.rs"]
mod view;

const SIZE: usize = 512;

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// Median seconds of `n` calls of `f` after one warm-up call, and the last image.
fn time(n: usize, f: &mut dyn FnMut() -> Result<Image, Error>) -> Result<(f64, Image), Error> {
    let mut img = f()?;
    let mut t = Vec::with_capacity(n);
    for _ in 0..n {
        let s = Instant::now();
        img = f()?;
        t.push(s.elapsed().as_secs_f64());
    }
    Ok((median(t), img))
}

fn main() -> Result<(), Error> {
    let frames: usize = std::env::var("SAMR_BENCH_FRAMES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5)
        .max(1);
    let mut gpu = GpuRenderer::new()?;
    println!(
        "adapter: {}; rayon threads: {}; {SIZE}² frames, median of {frames}",
        gpu.adapter_info(),
        rayon::current_num_threads()
    );
    for (name, levels) in [
        ("generated 32³ ×4 levels", 4),
        ("generated 32³ ×6 levels", 6),
    ] {
        let h = cases::render_case(levels)?;
        let kd = KdTree::build(&h)?;
        view::describe(name, &h, &kd);
        let (cam, diag) = view::view(&h, SIZE, SIZE);
        // SAMR_BENCH_STEP scales the default level-0 step (half the level-0 spacing).
        let scale: f64 = std::env::var("SAMR_BENCH_STEP")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1.0);
        let p = RenderParams {
            step: Some(0.5 * scale * h.level(0).spacing[0]),
            ..Default::default()
        };
        let mut cache = RenderCache::new();
        for field in ["cell", "vertex"] {
            let tf = view::transfer(h.field(field)?.range(), diag)?;
            let s = Instant::now();
            gpu.render(&kd, field, &cam, &tf, &p)?;
            let first = s.elapsed().as_secs_f64();
            let (tg, ig) = time(frames, &mut || gpu.render(&kd, field, &cam, &tf, &p))?;
            let (tc, ic) = time(frames, &mut || cache.render(&kd, field, &cam, &tf, &p))?;
            let q = |x: f32| (f64::from(x).clamp(0.0, 1.0) * 255.0).round();
            let (mut sum, mut max) = (0.0, 0.0f64);
            for (a, b) in ig.rgba.iter().zip(&ic.rgba) {
                let d = (q(*a) - q(*b)).abs();
                sum += d * d;
                max = max.max(d);
            }
            let rmse = (sum / ig.rgba.len() as f64).sqrt();
            println!(
                "  {field:6}  GPU {:8.1} ms (first frame {:7.1} ms)  CPU {:8.1} ms  \
                 CPU/GPU {:5.2}  diff RMSE {rmse:.3}/255 max {max}/255",
                tg * 1e3,
                first * 1e3,
                tc * 1e3,
                tc / tg
            );
        }
    }
    Ok(())
}
