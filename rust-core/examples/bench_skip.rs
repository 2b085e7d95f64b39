//! Benchmark (not a test): empty-space skipping in the CPU raycaster (RenderParams::
//! empty_space_skipping) on a generated hierarchy of ~26 M cells (root 64³, 4 levels, ratio 2),
//! 512² frames, with skipping on and off in the same run: field evaluations, frame time and
//! whether the images are the same bit for bit. The transfer function is transparent over
//! most of the field's range (a visible band in the upper part, and the top), so most of the
//! domain is empty space, as in the frames issue 22 measured.
//!
//! Run: `cargo run --release -p samr --example bench_skip` (`RAYON_NUM_THREADS=n` sets the
//! thread count; `SAMR_BENCH_SIZE=n` renders n² frames; `SAMR_BENCH_ROOT=n` a root of n³).

use std::time::Instant;

use samr::decompose::KdTree;
use samr::regrid::ClusterParams;
use samr::render::{
    AdaptiveParams, Image, Integration, RenderCache, RenderParams, TransferFunction,
};
use samr::synthetic::{generate, SynthParams};
use samr::Error;

#[path = "common/view.rs"]
mod view;

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(default)
}

fn main() -> Result<(), Error> {
    println!("rayon threads: {}", rayon::current_num_threads());
    let size = env_usize("SAMR_BENCH_SIZE", 512);
    let root = env_usize("SAMR_BENCH_ROOT", 64) as i64;
    let t = Instant::now();
    let h = generate(&SynthParams {
        seed: 7,
        root_cells: [root; 3],
        ratios: vec![[2; 3]; 3],
        spheres: 4,
        cluster: ClusterParams {
            efficiency: 0.8,
            min_extent: 4,
        },
        band: 0.03,
    })?;
    let gen_s = t.elapsed().as_secs_f64();
    let kd = KdTree::build(&h)?;
    view::describe(&format!("generated {root}³ ×4 levels"), &h, &kd);
    println!("  generated in {gen_s:.1} s");
    let (cam, diag) = view::view(&h, size, size);
    let mut cache = RenderCache::new();
    for field in ["cell", "vertex"] {
        let (vmin, vmax) = h.field(field)?.range();
        // Transparent below 70 % of the range; a visible band at 72–78 % and the top 8 %.
        let n = 50;
        let table: Vec<[f64; 4]> = (0..n)
            .map(|i| {
                let f = i as f64 / (n - 1) as f64;
                if (0.72..=0.78).contains(&f) {
                    [0.2, 0.8, 0.4, 0.3]
                } else if f >= 0.92 {
                    [1.0, 0.3, 0.1, 0.8]
                } else {
                    [0.0; 4]
                }
            })
            .collect();
        let tf = TransferFunction::new(vmin, vmax, table)?.with_unit_distance(0.05 * diag)?;
        let modes = [
            ("fixed", RenderParams::default()),
            (
                "adaptive",
                RenderParams {
                    integration: Integration::Adaptive(AdaptiveParams::default()),
                    ..Default::default()
                },
            ),
        ];
        for (label, base) in modes {
            let mut frames: Vec<(bool, f64, Image)> = Vec::new();
            for skip in [false, true] {
                let p = RenderParams {
                    empty_space_skipping: skip,
                    ..base
                };
                // The first frame fills the caches (vertex tables, value ranges): the faster
                // of two frames is reported, the first one's time too.
                let mut best = f64::INFINITY;
                let mut first = 0.0;
                let mut img = None;
                for k in 0..2 {
                    let t = Instant::now();
                    let i = cache.render(&kd, field, &cam, &tf, &p)?;
                    let s = t.elapsed().as_secs_f64();
                    if k == 0 {
                        first = s;
                    }
                    best = best.min(s);
                    img = Some(i);
                }
                let Some(img) = img else { continue };
                println!(
                    "  {field:6} {label:8} skipping {:3}: frame {best:7.3} s (first {first:.3} s) \
                     evaluations {:10} rays {:7}",
                    if skip { "on" } else { "off" },
                    img.stats.evaluations,
                    img.stats.rays
                );
                frames.push((skip, best, img));
            }
            if let [(_, t_off, off), (_, t_on, on)] = &frames[..] {
                let same = off
                    .rgba
                    .iter()
                    .zip(&on.rgba)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                let covered = on.rgba.chunks(4).filter(|px| px[3] > 0.01).count();
                println!(
                    "  {field:6} {label:8} on/off: evaluations {:.3}×, time {:.3}×, images \
                     identical: {same}, covered px {covered}",
                    on.stats.evaluations as f64 / off.stats.evaluations.max(1) as f64,
                    t_on / t_off
                );
            }
        }
    }
    println!("render cache: {} MiB", cache.heap_bytes() >> 20);
    Ok(())
}
