//! Benchmark (not a test): isosurface extraction (thesis 5.4.3) on generated hierarchies —
//! sized like the shared datasets (AMReX advection: 3 levels, ~2·10⁵ cells; Enzo moving7:
//! 8 levels with ratio 2) and one large one (~10⁴ patches on 6 levels, as bench_decompose).
//! Reports triangles, time, triangles/s and open (boundary) edges for cell faces, vertex data
//! and smooth (resampled) cell data; the last two with and without triangle reduction. For
//! vertex data also the triangles of plain marching cubes on the leaf cells (cracked, as
//! VTK's per-block route), the reference of the conforming split's triangle overhead, and the
//! same after the merge across cells (compact cubes), the reference after reduction.
//! Run: `cargo run --release -p samr --example bench_iso [threads]` (`BENCH_ISO_CASE=amrex`,
//! `enzo` or `large` runs one case; `BENCH_ISO_PATH=cell`, `vertex` or `cell smooth` one path;
//! `BENCH_ISO_REPEAT=n` times the best of n runs instead of 2).

use std::collections::HashMap;
use std::time::Instant;

use samr::decompose::{KdTree, NodeKind};
use samr::iso::{contour_with_progress, IsoMesh, IsoMode};
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};

#[path = "common/cases.rs"]
mod cases;

/// Edges used by one triangle (after merging exactly coincident points), and by more than 2.
fn edge_stats(m: &IsoMesh) -> (usize, usize) {
    let mut ids: HashMap<[u64; 4], u32> = HashMap::new();
    let merged: Vec<u32> = m
        .points
        .iter()
        .zip(&m.values)
        .map(|(p, v)| {
            let k = [p[0].to_bits(), p[1].to_bits(), p[2].to_bits(), v.to_bits()];
            let n = ids.len() as u32;
            *ids.entry(k).or_insert(n)
        })
        .collect();
    let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &m.triangles {
        let g = t.map(|i| merged[i as usize]);
        for k in 0..3 {
            let (a, b) = (g[k], g[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    (
        uses.values().filter(|&&n| n == 1).count(),
        uses.values().filter(|&&n| n > 2).count(),
    )
}

/// A fingerprint of the whole mesh (FNV-1a over every coordinate, index, normal, value and
/// level), so that a change meant to keep the output bit for bit can be checked.
fn fingerprint(m: &IsoMesh) -> u64 {
    let words = m
        .points
        .iter()
        .flatten()
        .chain(&m.values)
        .map(|x| x.to_bits())
        .chain(m.normals.iter().flatten().map(|x| x.to_bits() as u64))
        .chain(
            m.triangles
                .iter()
                .flatten()
                .chain(&m.level)
                .map(|&i| i as u64),
        );
    words.fold(0xcbf2_9ce4_8422_2325, |h, w| {
        (h ^ w).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Triangles of plain marching cubes on the leaf cells of vertex field `field`: every leaf
/// block contoured alone with its patch's own samples (a one-patch hierarchy, so every cell
/// is a regular cube), as VTK's per-block route does on the uncovered cells. The reference
/// the conforming split's triangle overhead is measured against (thesis Fig. 5.16); with
/// `reduce`, after the same merge across groups of cells (compact cubes: the thesis' "standard
/// CC", the reference of its +25 % after reduction).
fn plain_mc_triangles(
    kd: &KdTree,
    field: &str,
    isos: &[f64],
    reduce: bool,
) -> Result<usize, samr::Error> {
    let h = kd.hierarchy();
    let data = &h.field(field)?.data;
    let mut n = 0;
    for (_, kind, b) in kd.blocks(h.finest_level()) {
        if kind != NodeKind::Leaf {
            continue;
        }
        let pc = h.patch(b.patch).cells;
        let vbox = |c: &IndexBox| IndexBox::new(c.lo, [c.hi[0] + 1, c.hi[1] + 1, c.hi[2] + 1]);
        let (pv, bv) = (vbox(&pc), vbox(&b.cells));
        let mut vals = Vec::with_capacity(bv.num_cells() as usize);
        for z in bv.lo[2]..=bv.hi[2] {
            for y in bv.lo[1]..=bv.hi[1] {
                for x in bv.lo[0]..=bv.hi[0] {
                    vals.push(data[b.patch].get(pv.linear_index([x, y, z])));
                }
            }
        }
        let mut one = HierarchyBuilder::new(h.origin());
        let l0 = one.add_level(h.level(b.level).spacing, [1; 3]);
        one.add_patch(l0, b.cells)?;
        let f = one.add_field(field, Centering::Vertex);
        one.set_samples(f, l0, 0, b.cells, Samples::from_f64(vals))?;
        let one: std::sync::Arc<Hierarchy> = one.build()?;
        let m = contour_with_progress(
            &KdTree::build(&one)?,
            field,
            isos,
            IsoMode::Faces,
            0,
            reduce,
            &mut |_| true,
        )?;
        n += m.triangles.len();
    }
    Ok(n)
}

fn main() -> Result<(), samr::Error> {
    cases::threads_from_args()?;
    let cases: [(&str, cases::Case); 2] = [
        ("amrex-sized (3 levels)", cases::amrex_like),
        ("large (6 levels)", cases::large),
    ];
    println!("threads: {}", rayon::current_num_threads());
    let only = std::env::var("BENCH_ISO_CASE").ok();
    let mut inputs = Vec::new();
    if only.as_deref().is_none_or(|o| "enzo".starts_with(o)) {
        inputs.push((
            "enzo-sized (8 levels, moving7's boxes)",
            cases::enzo_like()?,
        ));
    }
    for (name, make) in cases {
        if only.as_deref().is_some_and(|o| !name.starts_with(o)) {
            continue;
        }
        inputs.push((name, make()?));
    }
    for (name, h) in inputs {
        let kd = KdTree::build(&h)?;
        let cells: u64 = h.patches().iter().map(|p| p.cells.num_cells()).sum();
        println!(
            "{name}: levels {} patches {} cells {cells} leaf cells {}",
            h.num_levels(),
            h.num_patches(),
            h.leaf_cell_count()
        );
        let path = std::env::var("BENCH_ISO_PATH").ok();
        let repeat: usize = std::env::var("BENCH_ISO_REPEAT")
            .ok()
            .and_then(|r| r.parse().ok())
            .unwrap_or(2);
        for (field, mode, label) in [
            ("cell", IsoMode::Faces, "cell faces"),
            ("vertex", IsoMode::Faces, "vertex (trilinear)"),
            ("cell", IsoMode::Smooth, "cell smooth"),
        ] {
            if path.as_deref().is_some_and(|p| !label.starts_with(p)) {
                continue;
            }
            if mode == IsoMode::Smooth {
                let t = Instant::now();
                let _ = samr::interp::cell_to_vertex(&kd, "cell")?;
                println!(
                    "  (cell → vertex resampling alone, part of smooth: {:.4} s)",
                    t.elapsed().as_secs_f64()
                );
            }
            let (a, b) = h.field(field)?.range();
            // Geometric spacing for positive ranges (the density-like enzo field spans 10³).
            let isos: Vec<f64> = (1..=3)
                .map(|i| {
                    let t = i as f64 / 4.0;
                    if a > 0.0 {
                        a * (b / a).powf(t)
                    } else {
                        a + (b - a) * t
                    }
                })
                .collect();
            // The trilinear paths with and without triangle reduction (split cells and the
            // merge across cells); cell faces have none.
            let reductions: &[bool] = if field == "cell" && mode == IsoMode::Faces {
                &[true]
            } else {
                &[true, false]
            };
            if field == "vertex" {
                for (reduce, what) in [(false, ""), (true, ", reduced")] {
                    println!(
                        "  {:<29} 3 isovalues: {:>9} triangles",
                        format!("plain MC on the leaf cells{what}"),
                        plain_mc_triangles(&kd, field, &isos, reduce)?
                    );
                }
            }
            for &reduce in reductions {
                let run = || {
                    let top = h.finest_level();
                    contour_with_progress(&kd, field, &isos, mode, top, reduce, &mut |_| true)
                };
                // Warm-up, then the best of `repeat`.
                let mut m = run()?;
                let mut best = f64::INFINITY;
                for _ in 0..repeat {
                    let t = Instant::now();
                    m = run()?;
                    best = best.min(t.elapsed().as_secs_f64());
                }
                let (open, over) = edge_stats(&m);
                let label = if reduce {
                    label.to_string()
                } else {
                    format!("{label}, no red.")
                };
                println!(
                    "  {label:<29} 3 isovalues: {:>9} triangles {:>9} points {:>8.4} s {:>6.2} Mtri/s | open edges {open} (domain boundary), edges used > 2×: {over} | {:016x}",
                    m.triangles.len(),
                    m.points.len(),
                    best,
                    m.triangles.len() as f64 / best / 1e6,
                    fingerprint(&m)
                );
            }
        }
    }
    Ok(())
}
