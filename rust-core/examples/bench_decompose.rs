//! Benchmark (not a test): model validation + kd-tree build for a generated hierarchy of
//! about 10⁴ patches on 6 levels, then the "many patches" cases: level 0 one patch, level 1
//! one 2³ patch per coarse cell (10⁴, 2.5·10⁴ and 10⁵ patches), and a 30-level deep zoom,
//! each with model build, kd build, cell → vertex resampling and contours (cell faces on
//! the cell field, trilinear on the vertex field) and a 256² volume rendering of the cell
//! field, and a fingerprint of each result (equal
//! fingerprints: bit-identical output).
//! Run: `cargo run --release -p samr --example bench_decompose [threads]`
//! (`BENCH_MANY=1e4,2.5e4,1e5,zoom` picks the many-patch cases (also `1e6` and `zoom40`,
//! a 40-level zoom), `none` skips them;
//! `BENCH_MANY_STEPS=kd` stops each case after the kd build).

use std::time::Instant;

use samr::decompose::{leaf_blocks_per_patch, KdNode, KdTree};
use samr::interp::cell_to_vertex;
use samr::iso::{contour, IsoMesh, IsoMode};
use samr::model::{HierarchyBuilder, Samples};
use samr::regrid::ClusterParams;
use samr::render::{render, RenderParams};
use samr::synthetic::{deep_zoom_builder, generate_builder, patch_per_cell_builder, SynthParams};

#[path = "common/cases.rs"]
mod cases;
#[path = "common/view.rs"]
mod view;

/// FNV-1a over a stream of words.
fn fnv(words: impl Iterator<Item = u64>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for w in words {
        for b in w.to_le_bytes() {
            h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    h
}

fn kd_fingerprint(kd: &KdTree) -> u64 {
    fnv(kd.nodes().iter().flat_map(|n| {
        let w: Vec<u64> = match *n {
            KdNode::Leaf(b) => [0, b.level as u64, b.patch as u64]
                .into_iter()
                .chain(b.cells.lo.iter().chain(&b.cells.hi).map(|&x| x as u64))
                .collect(),
            KdNode::Refined { block: b, child } => {
                [1, b.level as u64, b.patch as u64, child as u64]
                    .into_iter()
                    .chain(b.cells.lo.iter().chain(&b.cells.hi).map(|&x| x as u64))
                    .collect()
            }
            KdNode::Split {
                axis,
                plane,
                lower,
                upper,
            } => vec![
                2,
                axis as u64,
                plane as u64,
                lower.map_or(u64::MAX, u64::from),
                upper.map_or(u64::MAX, u64::from),
            ],
        };
        w
    }))
}

fn mesh_fingerprint(m: &IsoMesh) -> u64 {
    fnv(m
        .points
        .iter()
        .flatten()
        .map(|x| x.to_bits())
        .chain(m.triangles.iter().flatten().map(|&i| i as u64)))
}

fn many(name: &str, builder: HierarchyBuilder, kd_only: bool) -> Result<(), samr::Error> {
    let t = Instant::now();
    let h = builder.build()?;
    let t_model = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let kd = KdTree::build(&h)?;
    let t_kd = t.elapsed().as_secs_f64();
    let cells: u64 = h.patches().iter().map(|p| p.cells.num_cells()).sum();
    print!(
        "{name}: levels {} patches {} cells {cells} | model {t_model:.3}s | kd {t_kd:.3}s ({} nodes, {:016x})",
        h.num_levels(),
        h.num_patches(),
        kd.nodes().len(),
        kd_fingerprint(&kd)
    );
    if kd_only {
        println!();
        return Ok(());
    }
    let t = Instant::now();
    let rh = cell_to_vertex(&kd, "cell")?;
    let t_c2v = t.elapsed().as_secs_f64();
    let c2v_fp = fnv(rh.field("cell")?.data.iter().flat_map(|s| match s {
        Samples::F64(v) => v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        Samples::F32(v) => v.iter().map(|x| x.to_bits() as u64).collect(),
    }));
    let max = h.finest_level();
    let t = Instant::now();
    let faces = contour(&kd, "cell", &[1.2], IsoMode::Faces, max)?;
    let t_faces = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let tri = contour(&kd, "vertex", &[1.2], IsoMode::Smooth, max)?;
    let t_tri = t.elapsed().as_secs_f64();
    let (cam, diag) = view::view(&h, 256, 256);
    let tf = view::transfer(h.field("cell")?.range(), diag)?;
    let t = Instant::now();
    let img = render(&kd, "cell", &cam, &tf, &RenderParams::default())?;
    let t_render = t.elapsed().as_secs_f64();
    let img_fp = fnv(img.rgba.iter().map(|x| x.to_bits() as u64));
    println!();
    println!(
        "    cell_to_vertex {t_c2v:.3}s ({c2v_fp:016x}) | contour faces {t_faces:.3}s ({} tris, {:016x}) | contour vertex {t_tri:.3}s ({} tris, {:016x}) | render 256² {t_render:.3}s ({img_fp:016x})",
        faces.triangles.len(),
        mesh_fingerprint(&faces),
        tri.triangles.len(),
        mesh_fingerprint(&tri)
    );
    Ok(())
}

fn main() -> Result<(), samr::Error> {
    cases::threads_from_args()?;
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
        "levels {} patches {} cells {cells} | generate {:.3}s | model build+validate {:.3}s | kd build {:.3}s | total {:.3}s | kd nodes {} leaf blocks/patch {:.2} ({:016x})",
        h.num_levels(),
        h.num_patches(),
        t_gen.as_secs_f64(),
        t_model.as_secs_f64(),
        t_kd.as_secs_f64(),
        (t_model + t_kd).as_secs_f64(),
        kd.nodes().len(),
        leaf_blocks_per_patch(&kd),
        kd_fingerprint(&kd)
    );
    for (l, lv) in h.levels().iter().enumerate() {
        println!("  level {l}: {} patches", lv.patches.len());
    }

    let pick = std::env::var("BENCH_MANY").unwrap_or_else(|_| "1e4,2.5e4,1e5,zoom".into());
    let kd_only = std::env::var("BENCH_MANY_STEPS").is_ok_and(|s| s == "kd");
    for case in pick.split(',') {
        match case.trim() {
            "1e4" => many(
                "1e4 patches",
                patch_per_cell_builder([25, 20, 20])?,
                kd_only,
            )?,
            "2.5e4" => many(
                "2.5e4 patches",
                patch_per_cell_builder([50, 25, 20])?,
                kd_only,
            )?,
            "1e5" => many(
                "1e5 patches",
                patch_per_cell_builder([50, 50, 40])?,
                kd_only,
            )?,
            "1e6" => many("1e6 patches", patch_per_cell_builder([100; 3])?, kd_only)?,
            "zoom" => many("30-level zoom", deep_zoom_builder(30, 16)?, kd_only)?,
            "zoom40" => many("40-level zoom", deep_zoom_builder(40, 16)?, kd_only)?,
            _ => {}
        }
    }
    Ok(())
}
