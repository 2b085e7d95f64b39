//! Benchmark (not a test): empty-space skipping in the CPU raycaster (RenderParams::
//! empty_space_skipping) on a generated hierarchy of ~26 M cells (root 64³, 4 levels, ratio 2),
//! 512² frames, with skipping on and off in the same run: field evaluations, frame time and
//! whether the images are the same bit for bit. The transfer function is transparent over
//! most of the field's range (a visible band, and the top), so most of the domain is empty
//! space, as in the frames issue 22 measured.
//!
//! Run: `cargo run --release -p samr --example bench_skip` (`RAYON_NUM_THREADS=n` sets the
//! thread count; `SAMR_BENCH_SIZE=n` renders n² frames; `SAMR_BENCH_ROOT=n` a root of n³;
//! `SAMR_BENCH_BAND`, `SAMR_BENCH_EFF`, `SAMR_BENCH_MIN` the generator's tag band, clustering
//! efficiency and minimal extent). With `--features gpu` the fixed-step frames are also
//! rendered by the GPU raycaster (wall time only; the GPU counts no evaluations).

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

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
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
            efficiency: env_f64("SAMR_BENCH_EFF", 0.95),
            min_extent: env_usize("SAMR_BENCH_MIN", 4) as i64,
        },
        band: env_f64("SAMR_BENCH_BAND", 0.4),
    })?;
    let gen_s = t.elapsed().as_secs_f64();
    let kd = KdTree::build(&h)?;
    view::describe(&format!("generated {root}³ ×4 levels"), &h, &kd);
    println!("  generated in {gen_s:.1} s");
    let (cam, diag) = view::view(&h, size, size);
    let mut cache = RenderCache::new();
    // Transparent but for the top 8 % of the range (the bump at the origin: a compact
    // feature), with or without a band at 40–48 % (a slab across the domain: the field is
    // linear plus the bump).
    let tables: [(&str, bool); 2] = [("bump", false), ("slab + bump", true)];
    for field in ["cell", "vertex"] {
        let (vmin, vmax) = h.field(field)?.range();
        for (tf_name, slab) in tables {
            let n = 50;
            let table: Vec<[f64; 4]> = (0..n)
                .map(|i| {
                    let f = i as f64 / (n - 1) as f64;
                    if slab && (0.40..=0.48).contains(&f) {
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
                let params = |skip: bool| RenderParams {
                    empty_space_skipping: skip,
                    ..base
                };
                // Warm-up frames fill the caches (vertex tables, value ranges); then three
                // rounds of off/on frames, the fastest of each reported (wall and CPU time
                // of all threads: other jobs compete for the cores).
                let mut imgs: [Option<Image>; 2] = [None, None];
                for (k, img) in imgs.iter_mut().enumerate() {
                    *img = Some(cache.render(&kd, field, &cam, &tf, &params(k == 1))?);
                }
                let mut wall = [f64::INFINITY; 2];
                let mut cpu = [f64::INFINITY; 2];
                for _ in 0..3 {
                    for k in 0..2 {
                        let (t, c) = (Instant::now(), cpu_seconds());
                        cache.render(&kd, field, &cam, &tf, &params(k == 1))?;
                        wall[k] = wall[k].min(t.elapsed().as_secs_f64());
                        cpu[k] = cpu[k].min(cpu_seconds() - c);
                    }
                }
                #[cfg(feature = "gpu")]
                if label == "fixed" {
                    gpu_frames(&kd, field, &cam, &tf, tf_name)?;
                }
                let [Some(off), Some(on)] = imgs else {
                    continue;
                };
                let same = off
                    .rgba
                    .iter()
                    .zip(&on.rgba)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                let covered = on.rgba.chunks(4).filter(|px| px[3] > 0.01).count();
                let (eoff, eon) = (off.stats.evaluations, on.stats.evaluations);
                println!(
                    "  {field:6} {tf_name:11} {label:8} off: {:.3} s ({:.3} s cpu) {eoff:9} \
                     evaluations | on: {:.3} s ({:.3} s cpu) {eon:9} evaluations | on/off: \
                     evaluations {:.3}×, time {:.3}× (cpu {:.3}×) | identical: {same}, \
                     covered px {covered}",
                    wall[0],
                    cpu[0],
                    wall[1],
                    cpu[1],
                    eon as f64 / eoff.max(1) as f64,
                    wall[1] / wall[0],
                    cpu[1] / cpu[0]
                );
            }
        }
    }
    println!("render cache: {} MiB", cache.heap_bytes() >> 20);
    Ok(())
}

/// CPU time of all the process's threads (Linux `/proc/self/task/*/schedstat`), as
/// bench_render measures it.
fn cpu_seconds() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return f64::NAN;
    };
    let ns: u64 = tasks
        .flatten()
        .filter_map(|t| std::fs::read_to_string(t.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum();
    ns as f64 * 1e-9
}

/// The GPU raycaster's frames with skipping off and on (the faster of three each, the first
/// frame of a field paying for the upload), and whether they are the same bit for bit.
#[cfg(feature = "gpu")]
fn gpu_frames(
    kd: &KdTree,
    field: &str,
    cam: &samr::render::Camera,
    tf: &TransferFunction,
    tf_name: &str,
) -> Result<(), Error> {
    use std::cell::RefCell;
    thread_local! {
        static GPU: RefCell<Option<samr::render::gpu::GpuRenderer>> = const { RefCell::new(None) };
    }
    GPU.with(|g| {
        let mut g = g.borrow_mut();
        if g.is_none() {
            *g = Some(samr::render::gpu::GpuRenderer::new()?);
        }
        let Some(gpu) = g.as_mut() else {
            return Ok(());
        };
        let mut best = [f64::INFINITY; 2];
        let mut imgs: [Option<Image>; 2] = [None, None];
        for k in 0..2 {
            let p = RenderParams {
                empty_space_skipping: k == 1,
                ..Default::default()
            };
            for _ in 0..3 {
                let t = Instant::now();
                let img = gpu.render(kd, field, cam, tf, &p)?;
                best[k] = best[k].min(t.elapsed().as_secs_f64());
                imgs[k] = Some(img);
            }
        }
        let same = match &imgs {
            [Some(a), Some(b)] => a
                .rgba
                .iter()
                .zip(&b.rgba)
                .all(|(x, y)| x.to_bits() == y.to_bits()),
            _ => false,
        };
        println!(
            "  {field:6} {tf_name:11} GPU      off: {:.3} s | on: {:.3} s | on/off: time {:.3}× | \
             identical: {same} ({})",
            best[0],
            best[1],
            best[1] / best[0],
            gpu.adapter_info()
        );
        Ok(())
    })
}
