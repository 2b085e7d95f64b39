//! Benchmark (not a test): 512² frames of the CPU raycaster (thesis 5.5) on generated
//! hierarchies and on hierarchies with the box layouts of the shared datasets (levels and boxes
//! read from their `vtk_inspect.txt`, field [`samr::synthetic::analytic`] over the domain, since
//! the crate has no file readers). Fixed and adaptive integration, cell and vertex data, with
//! and without a 1-pixel LOD cut.
//!
//! Run: `cargo run --release -p samr --example bench_render [-- DATA_DIR]` (default
//! `../shared/data` next to the repository). `RAYON_NUM_THREADS=n` sets the thread count;
//! `SAMR_BENCH_DUMP=DIR` writes every frame to DIR as a PPM image; `SAMR_BENCH_ONLY=a,b` runs
//! only the frames whose "case field mode" name contains all of the comma-separated substrings
//! (for profiling, e.g. `SAMR_BENCH_ONLY='6 levels,cell,fixed'`). `SAMR_BENCH_REF=k` also
//! renders a fixed-step reference with step Δ_0/k per case and field and reports each frame's
//! image error against it (max and mean |Δ| over the premultiplied RGBA channels): the check
//! that adaptive integration (4.3) saves evaluations at comparable quality, not by being
//! coarser. `SAMR_BENCH_SIZE=n` renders n² frames instead of 512². `SAMR_BENCH_ADAPTIVE=
//! c_tol,initial_step,max_refinements` replaces the default [`AdaptiveParams`] (for sweeps);
//! `SAMR_BENCH_ET=x` sets the early ray termination opacity of every frame (1 measures the
//! quadrature error alone).
//! `ns/eval` is frame wall time per field evaluation (all threads together), `cpu ns/eval` the
//! CPU time of all the process's threads per evaluation (Linux `/proc/self/task/*/schedstat`;
//! steadier than wall time when other jobs compete for the cores). Frames render
//! through one [`RenderCache`] per case, as an interactive caller would: the vertex set-up
//! line is a 1×1 frame with a fresh cache (LOD cut and canonical vertex tables), later frames
//! reuse its tables.

use std::sync::Arc;
use std::time::Instant;

use samr::decompose::KdTree;
use samr::model::Hierarchy;
use samr::render::{AdaptiveParams, Camera, Integration, RenderCache, RenderParams};
use samr::Error;

#[path = "common/cases.rs"]
mod cases;
#[path = "common/view.rs"]
mod view;

const SIZE: usize = 512;

fn main() -> Result<(), Error> {
    println!("rayon threads: {}", rayon::current_num_threads());
    let size: usize = std::env::var("SAMR_BENCH_SIZE")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(SIZE);
    let ref_factor: Option<f64> = std::env::var("SAMR_BENCH_REF")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&k: &f64| k.is_finite() && k >= 1.0);
    let mut adaptive = AdaptiveParams::default();
    if let Ok(v) = std::env::var("SAMR_BENCH_ADAPTIVE") {
        let x: Vec<f64> = v.split(',').filter_map(|x| x.trim().parse().ok()).collect();
        if let [c_tol, initial_step, max_refinements] = x[..] {
            adaptive = AdaptiveParams {
                c_tol,
                initial_step,
                max_refinements: max_refinements as u32,
            };
        }
        println!("adaptive parameters {adaptive:?}");
    }
    let base = RenderParams {
        early_termination: std::env::var("SAMR_BENCH_ET")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(RenderParams::default().early_termination),
        ..Default::default()
    };
    let only = std::env::var("SAMR_BENCH_ONLY").unwrap_or_default();
    let wanted = |name: &str| only.split(',').all(|w| name.contains(w));
    // A generated case is skipped when a term names neither it nor a field or mode (its
    // generation takes seconds and would dominate a profile of another case).
    let frame_words = "cell vertex set-up fixed, LOD 1 px adaptive";
    let may_want = |case: &str| {
        only.split(',')
            .all(|w| case.contains(w) || frame_words.contains(w))
    };
    let mut cases: Vec<(String, Arc<Hierarchy>)> = Vec::new();
    for (name, levels) in [
        ("generated 32³ ×4 levels", 4),
        ("generated 32³ ×6 levels", 6),
    ] {
        if !may_want(name) {
            continue;
        }
        cases.push((name.to_string(), cases::render_case(levels)?));
    }
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/data").to_string());
    cases.extend(cases::shared_layouts(&dir));
    for (name, h) in &cases {
        let kd = KdTree::build(h)?;
        view::describe(name, h, &kd);
        let (cam, diag) = view::view(h, size, size);
        let mut cache = RenderCache::new();
        for field in ["cell", "vertex"] {
            let tf = view::transfer(h.field(field)?.range(), diag)?;
            if field == "vertex" && wanted(&format!("{name} {field} set-up")) {
                // A 1×1 frame costs the per-frame set-up: kd cut and canonical vertex tables.
                let tiny = Camera {
                    width: 1,
                    height: 1,
                    ..cam
                };
                let t = Instant::now();
                cache.render(&kd, field, &tiny, &tf, &RenderParams::default())?;
                println!(
                    "  vertex set-up (1×1 frame: LOD cut + canonical vertex tables) {:.3} s",
                    t.elapsed().as_secs_f64()
                );
            }
            let modes = [
                ("fixed", base),
                (
                    "fixed, LOD 1 px",
                    RenderParams {
                        lod_pixels: 1.0,
                        ..base
                    },
                ),
                (
                    "adaptive",
                    RenderParams {
                        integration: Integration::Adaptive(adaptive),
                        ..base
                    },
                ),
            ];
            let any = modes
                .iter()
                .any(|(label, _)| wanted(&format!("{name} {field} {label}")));
            // The reference: fixed steps of Δ_0/k (the default Δ_0 is half the smallest
            // level-0 spacing, see RenderParams::step).
            let reference = match ref_factor {
                Some(k) if any => {
                    let h0 = h
                        .level(0)
                        .spacing
                        .iter()
                        .copied()
                        .fold(f64::INFINITY, f64::min);
                    let p = RenderParams {
                        step: Some(0.5 * h0 / k),
                        ..base
                    };
                    let r = cache.render(&kd, field, &cam, &tf, &p)?;
                    println!(
                        "  {field:6} reference Δ_0/{k}: evaluations {}",
                        r.stats.evaluations
                    );
                    Some(r)
                }
                _ => None,
            };
            for (label, p) in modes {
                if !wanted(&format!("{name} {field} {label}")) {
                    continue;
                }
                // The first frame warms caches; report the faster of two.
                let (mut best, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
                let mut img = None;
                for _ in 0..2 {
                    let (t, c) = (Instant::now(), cpu_seconds());
                    let i = cache.render(&kd, field, &cam, &tf, &p)?;
                    best = best.min(t.elapsed().as_secs_f64());
                    best_cpu = best_cpu.min(cpu_seconds() - c);
                    img = Some(i);
                }
                let Some(img) = img else { continue };
                if let Ok(dir) = std::env::var("SAMR_BENCH_DUMP") {
                    dump_ppm(&dir, &format!("{name} {field} {label}"), &img);
                }
                let s = img.stats;
                let cover = img.rgba.chunks(4).filter(|px| px[3] > 0.01).count();
                println!(
                    "  {field:6} {label:20} {:7.3} s {:6.1} ns/eval {:6.1} cpu ns/eval  rays {:6} \
                     segments {:8} evaluations {:9} ({:.1}/ray) terminated {:6} lod blocks {:4} \
                     covered px {cover}",
                    best,
                    best * 1e9 / s.evaluations.max(1) as f64,
                    best_cpu * 1e9 / s.evaluations.max(1) as f64,
                    s.rays,
                    s.segments,
                    s.evaluations,
                    s.evaluations as f64 / s.rays.max(1) as f64,
                    s.terminated,
                    s.lod_blocks
                );
                if let Some(r) = &reference {
                    let (mut max, mut sum) = (0.0f64, 0.0f64);
                    for (a, b) in img.rgba.iter().zip(&r.rgba) {
                        let d = f64::from((a - b).abs());
                        max = max.max(d);
                        sum += d;
                    }
                    println!(
                        "  {field:6} {label:20} error vs reference: max {max:.2e} mean {:.2e}",
                        sum / img.rgba.len().max(1) as f64
                    );
                }
            }
        }
    }
    Ok(())
}

/// CPU time of all threads of this process so far (NaN where `/proc` does not tell).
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

/// Writes the frame over black as a binary PPM named after `what` into `dir` (inspection only;
/// errors are reported and ignored).
fn dump_ppm(dir: &str, what: &str, img: &samr::render::Image) {
    let name: String = what
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    let mut bytes = format!("P6 {} {} 255\n", img.width, img.height).into_bytes();
    for px in img.rgba.chunks_exact(4) {
        bytes.extend(
            px[..3]
                .iter()
                .map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8),
        );
    }
    if let Err(e) = std::fs::write(format!("{dir}/{name}.ppm"), bytes) {
        println!("cannot write {dir}/{name}.ppm: {e}");
    }
}
