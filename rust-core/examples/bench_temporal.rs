//! Benchmark (not a test): temporal interpolation (thesis 5.6) — grid merging, key-frame
//! projection and the per-frame blend — on pairs and quadruples of the travelling wave packet
//! (dataset III, 5.6.3) at the thesis' size (64×32×32 root, 2 levels) and at 10⁷ cells
//! (160×80×80 root, 4 levels).
//! Run: `cargo run --release -p samr --example bench_temporal [threads]`
//! (`BENCH_TEMPORAL_CASE=small` or `large` runs one case).

use std::sync::Arc;
use std::time::Instant;

use samr::model::Hierarchy;
use samr::synthetic::WavePacket;
use samr::temporal::{Interpolant, KeyFrameRequest, KeyFrames};
use samr::Error;

#[path = "common/cases.rs"]
mod cases;

fn main() -> Result<(), Error> {
    cases::threads_from_args()?;
    let only = std::env::var("BENCH_TEMPORAL_CASE").ok();
    let wanted = |name: &str| only.as_deref().is_none_or(|o| name.starts_with(o));
    let wave = WavePacket::default();
    let dt = 0.08;
    for (name, root, levels) in [("small", [64, 32, 32], 3), ("large", [160, 80, 80], 4)] {
        if !wanted(name) {
            continue;
        }
        let t0 = Instant::now();
        let frames: Vec<(f64, Arc<Hierarchy>)> = (0..4)
            .map(|k| Ok((dt * k as f64, wave.frame(dt * k as f64, root, 2, levels)?)))
            .collect::<Result<_, Error>>()?;
        let cells: Vec<u64> = frames.iter().map(|(_, h)| cells_of(h)).collect();
        let patches: Vec<usize> = frames.iter().map(|(_, h)| h.num_patches()).collect();
        println!(
            "{name}: key frames {cells:?} cells, {patches:?} patches (generated in {:.1} s)",
            t0.elapsed().as_secs_f64()
        );
        for (label, window, method, fields) in [
            (
                "linear, cell data",
                &frames[1..3],
                Interpolant::Linear,
                vec!["density"],
            ),
            (
                "linear, vertex data",
                &frames[1..3],
                Interpolant::Linear,
                vec!["phi"],
            ),
            (
                "Hermite, cell data",
                &frames[0..4],
                Interpolant::Hermite,
                vec!["density"],
            ),
        ] {
            let request = KeyFrameRequest {
                fields: fields.iter().map(|s| s.to_string()).collect(),
                ..Default::default()
            };
            let t = Instant::now();
            let kf = KeyFrames::new(window, &request)?;
            let setup = t.elapsed().as_secs_f64();
            let grid = kf.grid();
            let max_cells = window.iter().map(|(_, h)| cells_of(h)).max().unwrap_or(0);
            let max_patches = window
                .iter()
                .map(|(_, h)| h.num_patches())
                .max()
                .unwrap_or(0);
            // Warm, then time the blend alone (the hierarchy's validation included).
            let mid = 0.5 * (frames[1].0 + frames[2].0);
            kf.interpolate(mid, method)?;
            let runs = 5;
            let t = Instant::now();
            let mut bytes = 0usize;
            for r in 0..runs {
                let h =
                    kf.interpolate(frames[1].0 + (r as f64 + 0.5) / runs as f64 * dt, method)?;
                let out: usize = h.fields().iter().map(|f| f.bytes()).sum();
                let read: usize = out
                    * window
                        .len()
                        .min(if method == Interpolant::Linear { 2 } else { 4 });
                bytes += out + read;
            }
            let blend = t.elapsed().as_secs_f64() / runs as f64;
            let peer = stream_rate(bytes / runs);
            println!(
                "  {label}, {} key frames: merged {} cells (+{:.1} % over the largest key frame), {} \
                 patches (key frames up to {max_patches}); merge + projection {setup:.2} s; \
                 blend {blend:.3} s per frame = {:.2} GB/s (a parallel w·a + b stream of the \
                 same bytes here: {peer:.2} GB/s)",
                window.len(),
                grid.num_cells(),
                100.0 * (grid.num_cells() as f64 / max_cells as f64 - 1.0),
                grid.num_patches(),
                bytes as f64 / runs as f64 / blend / 1e9,
            );
        }
    }
    Ok(())
}

/// GB/s of a parallel `out = w·a + b` over f64 arrays (fresh output, as a blend allocates
/// one) moving `bytes` in all: the memory-speed reference for the blend.
fn stream_rate(bytes: usize) -> f64 {
    use rayon::prelude::*;
    let n = (bytes / 24).max(1);
    let (a, b) = (vec![1.0f64; n], vec![2.0f64; n]);
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let out: Vec<f64> = a.par_iter().zip(&b).map(|(x, y)| 0.5 * x + y).collect();
        std::hint::black_box(&out);
        best = best.min(t.elapsed().as_secs_f64());
    }
    (24 * n) as f64 / best / 1e9
}

fn cells_of(h: &Hierarchy) -> u64 {
    h.patches().iter().map(|p| p.cells.num_cells()).sum()
}
