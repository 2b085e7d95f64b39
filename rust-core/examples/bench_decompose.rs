//! Benchmark (not a test): model validation + kd-tree build for a generated hierarchy of
//! about 10⁴ patches on 6 levels. Run: `cargo run --release -p samr --example bench_decompose`.

use std::time::Instant;

use samr::decompose::{leaf_blocks_per_patch, KdTree};
use samr::regrid::ClusterParams;
use samr::synthetic::{generate_builder, SynthParams};

fn main() -> Result<(), samr::Error> {
    let p = SynthParams {
        seed: 7,
        root_cells: [32, 32, 32],
        ratios: vec![[2; 3]; 5],
        spheres: 4,
        cluster: ClusterParams {
            efficiency: 0.8,
            min_extent: 4,
        },
        band: 0.02,
    };
    let t = Instant::now();
    let builder = generate_builder(&p)?;
    let t_gen = t.elapsed();
    let t = Instant::now();
    let h = builder.build()?;
    let t_model = t.elapsed();
    let t = Instant::now();
    let kd = KdTree::build(&h)?;
    let t_kd = t.elapsed();
    let cells: u64 = h.patches().iter().map(|p| p.cells.num_cells()).sum();
    println!(
        "levels {} patches {} cells {cells} | generate {:.3}s | model build+validate {:.3}s | kd build {:.3}s | total {:.3}s | kd nodes {} leaf blocks/patch {:.2}",
        h.num_levels(),
        h.num_patches(),
        t_gen.as_secs_f64(),
        t_model.as_secs_f64(),
        t_kd.as_secs_f64(),
        (t_model + t_kd).as_secs_f64(),
        kd.nodes().len(),
        leaf_blocks_per_patch(&kd)
    );
    for (l, lv) in h.levels().iter().enumerate() {
        println!("  level {l}: {} patches", lv.patches.len());
    }
    Ok(())
}
