//! Benchmark (not a test): cell → vertex resampling (thesis 5.3.0.2, eq. 5.1) alone, on the
//! hierarchies of bench_iso (enzo-, amrex-sized and large) and the test set.
//! Run: `cargo run --release -p samr --example bench_resample [threads]`
//! (`BENCH_RESAMPLE_CASE=enzo`, `amrex`, `large` or `test` runs one case).
//! `BENCH_RESAMPLE_DUMP=file` writes the bits of every resampled vertex value (all cases, patch
//! order, little-endian u64), so that two implementations can be compared byte for byte.

use std::io::Write;
use std::sync::Arc;
use std::time::Instant;

use samr::cluster::ClusterParams;
use samr::decompose::KdTree;
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};
use samr::synth::{generate, SynthParams};
use samr::Error;

/// bench_iso's Enzo moving7-like hierarchy: its level boxes with 1 / (|x − c| + 10⁻³).
fn enzo_like() -> Result<Arc<Hierarchy>, Error> {
    let levels: [&[([i64; 3], [i64; 3])]; 8] = [
        &[([0; 3], [15; 3])],
        &[
            ([6; 3], [15; 3]),
            ([18, 16, 16], [27; 3]),
            ([16, 18, 18], [17, 27, 27]),
        ],
        &[([36; 3], [55; 3])],
        &[([86; 3], [105; 3])],
        &[([184; 3], [199; 3])],
        &[([378; 3], [389; 3])],
        &[([764; 3], [773; 3])],
        &[([1534, 1532, 1532], [1541; 3])],
    ];
    let c = [1538.0 / 2048.0, 1537.0 / 2048.0, 1537.0 / 2048.0];
    let f = |p: [f64; 3]| {
        1.0 / (((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt()
            + 1e-3)
    };
    let mut b = HierarchyBuilder::new([0.0; 3]);
    let cell = b.add_field("cell", Centering::Cell);
    for (l, boxes) in levels.iter().enumerate() {
        let h = 1.0 / (16 << l) as f64;
        b.add_level([h; 3], [2; 3]);
        for &(lo, hi) in boxes.iter() {
            let bx = IndexBox::new(lo, hi);
            let m = b.add_patch(l, bx)?;
            let cv = bx
                .cells()
                .map(|q| f(q.map(|x| (x as f64 + 0.5) * h)))
                .collect();
            b.set_samples(cell, l, m, bx, Samples::F64(cv))?;
        }
    }
    b.build()
}

fn main() -> Result<(), Error> {
    if let Some(n) = std::env::args()
        .nth(1)
        .and_then(|a| a.parse::<usize>().ok())
    {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Error::InvalidArgument(e.to_string()))?;
    }
    let synth = |seed, root_cells, levels, efficiency, band| SynthParams {
        seed,
        root_cells,
        ratios: vec![[2; 3]; levels],
        spheres: if seed == 3 { 3 } else { 4 },
        cluster: ClusterParams {
            efficiency,
            min_extent: 4,
        },
        band,
    };
    let only = std::env::var("BENCH_RESAMPLE_CASE").ok();
    let wanted = |name: &str| only.as_deref().is_none_or(|o| name.starts_with(o));
    let mut inputs: Vec<(String, Arc<Hierarchy>)> = Vec::new();
    if wanted("test") {
        for (i, h) in samr::synth::test_set()?.into_iter().enumerate() {
            inputs.push((format!("test set #{i}"), h));
        }
    }
    if wanted("enzo") {
        inputs.push(("enzo-sized (8 levels)".into(), enzo_like()?));
    }
    if wanted("amrex") {
        let h = generate(&synth(3, [32, 32, 16], 2, 0.7, 0.05))?;
        inputs.push(("amrex-sized (3 levels)".into(), h));
    }
    if wanted("large") {
        let h = generate(&synth(7, [32; 3], 5, 0.8, 0.02))?;
        inputs.push(("large (6 levels)".into(), h));
    }
    let mut dump = match std::env::var("BENCH_RESAMPLE_DUMP") {
        Ok(p) => Some(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(|e| Error::InvalidArgument(e.to_string()))?,
        )),
        Err(_) => None,
    };
    println!("threads: {}", rayon::current_num_threads());
    for (name, h) in inputs {
        let kd = KdTree::build(&h)?;
        let t = Instant::now();
        let r = samr::interp::cell_to_vertex(&kd, "cell")?;
        println!(
            "{name}: patches {} cells {}: {:.4} s",
            h.num_patches(),
            h.patches().iter().map(|p| p.cells.num_cells()).sum::<u64>(),
            t.elapsed().as_secs_f64()
        );
        if let Some(w) = dump.as_mut() {
            for s in &r.field("cell")?.data {
                for i in 0..s.len() {
                    w.write_all(&s.get(i).to_bits().to_le_bytes())
                        .map_err(|e| Error::InvalidArgument(e.to_string()))?;
                }
            }
        }
    }
    if let Some(mut w) = dump {
        w.flush()
            .map_err(|e| Error::InvalidArgument(e.to_string()))?;
    }
    Ok(())
}
