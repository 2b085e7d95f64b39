//! Cost of turning a sparse uniform volume into a hierarchy (thesis 4.4), by phase: the
//! value pyramid (first call), the clustering for a new transfer function (later calls,
//! pyramid reused), and the octree; on a generated vessel tree.
//!
//!     cargo run --release -p samr --example bench_sparse -- [N]
use std::time::Instant;

use samr::model::{Centering, Samples};
use samr::render::TransferFunction;
use samr::sparse::{Method, OctreeParams, PyramidParams, Relevance, SparseVolume, UniformVolume};
use samr::synthetic::vessel_tree;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(512);
    let t = Instant::now();
    let samples = vessel_tree(n, 400, 3);
    println!(
        "vessel tree {n}³ generated in {:.2} s",
        t.elapsed().as_secs_f64()
    );
    let c = n as i64 - 1;
    let vol = UniformVolume::new(
        "density",
        [0.0; 3],
        [1.0 / c as f64; 3],
        [c; 3],
        Centering::Vertex,
        Samples::from_f32(samples),
    )
    .unwrap();
    let sv = SparseVolume::new(vol, &PyramidParams::default()).unwrap();
    let tf = |start: f64| {
        TransferFunction::new(
            0.0,
            1.0,
            vec![[1.0, 1.0, 1.0, 0.0], [1.0, 1.0, 1.0, 0.0], [1.0; 4]],
        )
        .unwrap()
        .with_unit_distance(1.0 / 64.0)
        .unwrap()
        .clone()
        .with_unit_distance(start)
        .unwrap()
    };
    for (what, m) in [
        ("AMR, first (pyramid built)", Method::default()),
        ("AMR, new transfer function", Method::default()),
        ("octree leaf 16", Method::Octree(OctreeParams::default())),
    ] {
        let rel = Relevance::Opacity {
            tf: tf(1.0 / 64.0),
            threshold: 0.03,
        };
        let t = Instant::now();
        let s = sv.hierarchy(&rel, &m, &mut |_| true).unwrap();
        let c = s.cover;
        println!(
            "{what}: {:.2} s; {} bricks, {:.2} % covered, {} of {} relevant",
            t.elapsed().as_secs_f64(),
            c.bricks,
            100.0 * c.covered_fraction(),
            c.enclosed_relevant,
            c.relevant_cells
        );
    }
}
