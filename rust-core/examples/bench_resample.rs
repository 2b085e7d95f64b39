//! Benchmark (not a test): cell → vertex resampling (thesis 5.3.0.2, eq. 5.1) alone, on the
//! hierarchies of bench_iso (enzo-, amrex-sized and large), the test set, and the box layouts
//! of the shared datasets (`layout`).
//! Run: `cargo run --release -p samr --example bench_resample [threads]`
//! (`BENCH_RESAMPLE_CASE=enzo`, `amrex`, `large`, `test` or `layout` runs one case).
//! `BENCH_RESAMPLE_DUMP=file` writes the bits of every resampled vertex value (all cases, patch
//! order, little-endian u64), so that two implementations can be compared byte for byte.

use std::io::Write;
use std::sync::Arc;
use std::time::Instant;

use samr::decompose::KdTree;
use samr::model::Hierarchy;
use samr::Error;

#[path = "common/cases.rs"]
mod cases;

fn main() -> Result<(), Error> {
    cases::threads_from_args()?;
    let only = std::env::var("BENCH_RESAMPLE_CASE").ok();
    let wanted = |name: &str| only.as_deref().is_none_or(|o| name.starts_with(o));
    let mut inputs: Vec<(String, Arc<Hierarchy>)> = Vec::new();
    if wanted("test") {
        for (i, h) in samr::synthetic::test_set()?.into_iter().enumerate() {
            inputs.push((format!("test set #{i}"), h));
        }
    }
    if wanted("enzo") {
        inputs.push(("enzo-sized (8 levels)".into(), cases::enzo_like()?));
    }
    if wanted("amrex") {
        inputs.push(("amrex-sized (3 levels)".into(), cases::amrex_like()?));
    }
    if wanted("large") {
        inputs.push(("large (6 levels)".into(), cases::large()?));
    }
    if wanted("layout") {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/data");
        inputs.extend(cases::shared_layouts(dir));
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
