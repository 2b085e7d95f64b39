//! The view and transfer function the raycaster benchmarks share, so that their frames are
//! comparable, and the line that introduces each case.
// Included by several examples, each of which uses part of it.
#![allow(dead_code)]

use samr::decompose::KdTree;
use samr::model::Hierarchy;
use samr::render::{Camera, TransferFunction};
use samr::Error;

/// A perspective camera (30°, z up) looking at the domain centre from 2.2 domain diagonals
/// along (1, 0.7, 0.6), and the diagonal.
pub fn view(h: &Hierarchy, width: usize, height: usize) -> (Camera, f64) {
    let (lo, hi) = h.domain_bounds();
    let c = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let diag = (0..3).map(|a| (hi[a] - lo[a]).powi(2)).sum::<f64>().sqrt();
    let dir = [1.0, 0.7, 0.6];
    let n = (dir.iter().map(|x| x * x).sum::<f64>()).sqrt();
    let eye = [0, 1, 2].map(|a| c[a] + 2.2 * diag * dir[a] / n);
    let cam = Camera::perspective(eye, c, [0.0, 0.0, 1.0], 30.0, width, height);
    (cam, diag)
}

/// Transparent at the low end, blue → green → yellow → red above, over the field range
/// `(vmin, vmax)`, opacities per 1/20 of the domain diagonal.
pub fn transfer((vmin, vmax): (f64, f64), diag: f64) -> Result<TransferFunction, Error> {
    TransferFunction::new(
        vmin,
        vmax + 1e-9 * (1.0 + vmax.abs()),
        vec![
            [0.0, 0.0, 0.0, 0.0],
            [0.1, 0.3, 0.9, 0.05],
            [0.3, 0.9, 0.3, 0.2],
            [1.0, 0.8, 0.1, 0.4],
            [1.0, 0.2, 0.1, 0.8],
        ],
    )?
    .with_unit_distance(0.05 * diag)
}

/// Prints the heading line of case `name`: levels, patches, cells and kd nodes.
pub fn describe(name: &str, h: &Hierarchy, kd: &KdTree) {
    let cells: u64 = h.patches().iter().map(|p| p.cells.num_cells()).sum();
    println!(
        "\n{name}: levels {} patches {} cells {cells} kd nodes {}",
        h.num_levels(),
        h.num_patches(),
        kd.nodes().len()
    );
}
