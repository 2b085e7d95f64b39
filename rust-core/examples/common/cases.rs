//! The generated hierarchies the isosurface and resampling benchmarks share: one with the
//! shared Enzo moving7 DD0010 level boxes, and AMReX-sized and large random ones.
// Included by several examples, each of which uses part of it.
#![allow(dead_code)]

use std::sync::Arc;

use samr::cluster::ClusterParams;
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};
use samr::synth::{generate, SynthParams};
use samr::Error;

/// Makes one of the hierarchies.
pub type Case = fn() -> Result<Arc<Hierarchy>, Error>;

/// Uses the thread count given as the first command-line argument, if any.
pub fn threads_from_args() -> Result<(), Error> {
    if let Some(n) = std::env::args()
        .nth(1)
        .and_then(|a| a.parse::<usize>().ok())
    {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Error::InvalidArgument(e.to_string()))?;
    }
    Ok(())
}

/// The level boxes of the shared Enzo moving7 DD0010 hierarchy (as VTK 9.1 reads them), with
/// a collapse-like field 1 / (|x − c| + 10⁻³) around the finest box, as fields `cell` and
/// `vertex`.
pub fn enzo_like() -> Result<Arc<Hierarchy>, Error> {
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
    let vertex = b.add_field("vertex", Centering::Vertex);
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
            let vv = IndexBox::new(lo, hi.map(|x| x + 1))
                .cells()
                .map(|q| f(q.map(|x| x as f64 * h)))
                .collect();
            b.set_samples(cell, l, m, bx, Samples::F64(cv))?;
            b.set_samples(vertex, l, m, bx, Samples::F64(vv))?;
        }
    }
    b.build()
}

fn synth(
    seed: u64,
    root_cells: [i64; 3],
    levels: usize,
    efficiency: f64,
    band: f64,
) -> SynthParams {
    SynthParams {
        seed,
        root_cells,
        ratios: vec![[2; 3]; levels - 1],
        spheres: if seed == 3 { 3 } else { 4 },
        cluster: ClusterParams {
            efficiency,
            min_extent: 4,
        },
        band,
    }
}

/// The raycaster benchmarks' generated hierarchy: 32³ root cells and `levels` (4 or 6).
pub fn render_case(levels: usize) -> Result<Arc<Hierarchy>, Error> {
    generate(&synth(7, [32; 3], levels, 0.8, 0.03))
}

/// 3 levels, ~2·10⁵ cells, as the shared AMReX advection plotfiles.
pub fn amrex_like() -> Result<Arc<Hierarchy>, Error> {
    generate(&synth(3, [32, 32, 16], 3, 0.7, 0.05))
}

/// 6 levels, ~1.7·10⁴ patches, 9 M cells (as bench_decompose).
pub fn large() -> Result<Arc<Hierarchy>, Error> {
    generate(&synth(7, [32; 3], 6, 0.8, 0.02))
}
