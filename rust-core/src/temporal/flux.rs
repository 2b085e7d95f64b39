//! Time derivatives of a conserved density from its current (thesis 5.6.2, eq. 5.9–5.10).
//!
//! Mass conservation, ∂ρ/∂t + div(ρv) = 0, gives the derivative of the density from fields
//! the simulation stores anyway; with it the cubic Hermite interpolant of eq. 5.7–5.8 needs
//! only the two key frames around t, and follows moving features instead of oscillating
//! (Fig. 5.25). The divergence is the flux through the six faces of each cell (eq. 5.10) with
//! face values averaged from the two cells sharing the face:
//! Σ_faces A·n·(q_c + q_n)/2 / V = Σ_a (q(c+e_a) − q(c−e_a)) / 2h_a, q = ρv.
//! A neighbour inside the same subgrid is read directly; one across a subgrid face comes from
//! point location on the merged grid (same level, else the coarser cell that covers it).

use rayon::prelude::*;

use super::merge::MergedGrid;
use crate::decompose::KdTree;
use crate::interp::Sampler;
use crate::model::{Centering, IndexBox, Samples};
use crate::Error;

/// −div(ρv) per merged cell, from one key frame's projected density and velocity components
/// (cell data, in merged patch order).
pub(crate) fn density_rate(
    grid: &MergedGrid,
    rho: &[Samples],
    velocity: [&[Samples]; 3],
) -> Result<Vec<Samples>, Error> {
    // The current q_a = ρ v_a as cell fields of the merged grid, for point location across
    // subgrid faces.
    let mut b = grid.builder()?;
    let names = ["q0", "q1", "q2"];
    let ids = names.map(|n| b.add_field(n, Centering::Cell));
    let mut pid = 0;
    let mut currents: Vec<[Vec<f64>; 3]> = Vec::with_capacity(rho.len());
    for (l, lv) in grid.levels.iter().enumerate() {
        for (m, g) in lv.boxes.iter().enumerate() {
            let q = [0, 1, 2].map(|a| {
                (0..rho[pid].len())
                    .map(|i| rho[pid].get(i) * velocity[a][pid].get(i))
                    .collect::<Vec<f64>>()
            });
            for a in 0..3 {
                b.set_samples(ids[a], l, m, *g, Samples::from_f64(q[a].clone()))?;
            }
            currents.push(q);
            pid += 1;
        }
    }
    let h = b.build()?;
    let kd = KdTree::build(&h)?;
    let samplers: Vec<[Sampler; 3]> = (0..grid.levels.len())
        .map(|l| -> Result<[Sampler; 3], Error> {
            Ok([
                Sampler::new(&kd, names[0], l)?,
                Sampler::new(&kd, names[1], l)?,
                Sampler::new(&kd, names[2], l)?,
            ])
        })
        .collect::<Result<_, Error>>()?;
    let patches: Vec<(usize, IndexBox)> = grid
        .levels
        .iter()
        .enumerate()
        .flat_map(|(l, lv)| lv.boxes.iter().map(move |g| (l, *g)))
        .collect();
    Ok(patches
        .par_iter()
        .zip(currents.par_iter())
        .map(|((l, g), q)| Samples::from_f64(patch_rate(grid, *l, g, q, &samplers[*l])))
        .collect())
}

/// −div q on the cells of subgrid `g` of level `l`.
fn patch_rate(
    grid: &MergedGrid,
    l: usize,
    g: &IndexBox,
    q: &[Vec<f64>; 3],
    samplers: &[Sampler; 3],
) -> Vec<f64> {
    let h = grid.levels[l].spacing;
    let o = grid.origin;
    g.cells()
        .enumerate()
        .map(|(i, c)| {
            let mut div = 0.0;
            for a in 0..3 {
                let side = |d: i64| -> Option<f64> {
                    let mut n = c;
                    n[a] += d;
                    if g.contains_cell(n) {
                        return Some(q[a][g.linear_index(n)]);
                    }
                    let p = [0, 1, 2].map(|b| o[b] + (n[b] as f64 + 0.5) * h[b]);
                    samplers[a].sample(p)
                };
                div += match (side(1), side(-1)) {
                    (Some(up), Some(down)) => (up - down) / (2.0 * h[a]),
                    (Some(up), None) => (up - q[a][i]) / h[a],
                    (None, Some(down)) => (q[a][i] - down) / h[a],
                    (None, None) => 0.0,
                };
            }
            -div
        })
        .collect()
}
