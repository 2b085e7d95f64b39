//! The hierarchies the benchmarks share: one with the shared Enzo moving7 DD0010 level
//! boxes, AMReX-sized and large random ones, and the box layouts of the shared datasets.
// Included by several examples, each of which uses part of it.
#![allow(dead_code)]

use std::sync::Arc;

use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};
use samr::regrid::ClusterParams;
use samr::synthetic::{analytic, generate, SynthParams};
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
            b.set_samples(cell, l, m, bx, Samples::from_f64(cv))?;
            b.set_samples(vertex, l, m, bx, Samples::from_f64(vv))?;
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

/// The box layouts of the shared datasets under `dir` (levels and boxes of the largest
/// section of each `vtk_inspect.txt`, field [`samr::synthetic::analytic`] over the domain as
/// cell and vertex data: the crate has no file readers), named "<section> layout". Data sets
/// whose file is missing or has no usable layout are reported and skipped.
pub fn shared_layouts(dir: &str) -> Vec<(String, Arc<Hierarchy>)> {
    let mut out = Vec::new();
    for folder in [
        "amrex_advection_amrcore_3d",
        "enzo_moving7",
        "chombo3d",
        "vtk_hierarchicalbox_synthetic",
    ] {
        let path = format!("{dir}/{folder}/vtk_inspect.txt");
        match std::fs::read_to_string(&path) {
            Ok(text) => match largest_layout(&text) {
                Some((name, h)) => out.push((format!("{name} layout"), h)),
                None => println!("{path}: no usable box layout"),
            },
            Err(e) => println!("{path}: {e} (skipped)"),
        }
    }
    out
}

/// The section of a `vtk_inspect.txt` with the most cells, as a hierarchy over its box layout.
fn largest_layout(text: &str) -> Option<(String, Arc<Hierarchy>)> {
    let mut best: Option<(u64, String, Arc<Hierarchy>)> = None;
    for section in text.split("##### ").skip(1) {
        let name = section.lines().next().unwrap_or("").trim().to_string();
        let Some((h, cells)) = layout(section) else {
            continue;
        };
        if best.as_ref().is_none_or(|b| cells > b.0) {
            best = Some((cells, name, h));
        }
    }
    best.map(|(_, n, h)| (n, h))
}

/// Levels (`level l: … refratio(to next)=r spacing=['a', 'b', 'c']`), boxes
/// (`box i lo=[…] hi=[…]`) and `bounds: [...]` of one section.
fn layout(section: &str) -> Option<(Arc<Hierarchy>, u64)> {
    let mut levels: Vec<([f64; 3], i64, Vec<IndexBox>)> = Vec::new();
    let mut origin = [0.0; 3];
    let mut hi_bound = [1.0; 3];
    for line in section.lines().map(str::trim) {
        if let Some(rest) = line.strip_prefix("level ") {
            let ratio = field_after(rest, "refratio(to next)=")?
                .split_whitespace()
                .next()?
                .parse()
                .ok()?;
            let sp = list_after(rest, "spacing=")?;
            levels.push(([sp[0], sp[1], sp[2]], ratio, Vec::new()));
        } else if let Some(rest) = line.strip_prefix("box ") {
            let lo = list_after(rest, "lo=")?;
            let hi = list_after(rest, "hi=")?;
            let b = IndexBox::new(
                [lo[0] as i64, lo[1] as i64, lo[2] as i64],
                [hi[0] as i64, hi[1] as i64, hi[2] as i64],
            );
            levels.last_mut()?.2.push(b);
        } else if let Some(rest) = line.strip_prefix("bounds:") {
            let b = list_after(rest, "")?;
            if b.len() == 6 {
                origin = [b[0], b[2], b[4]];
                hi_bound = [b[1], b[3], b[5]];
            }
        }
    }
    if levels.is_empty() || levels.iter().any(|l| l.2.is_empty()) {
        return None;
    }
    let mut b = HierarchyBuilder::new(origin);
    let cf = b.add_field("cell", Centering::Cell);
    let vf = b.add_field("vertex", Centering::Vertex);
    let ext = [0, 1, 2].map(|a| (hi_bound[a] - origin[a]).max(1e-300));
    let f = |p: [f64; 3]| analytic([0, 1, 2].map(|a| (p[a] - origin[a]) / ext[a]));
    let mut cells = 0;
    let mut prev_ratio = 1;
    for (l, (h, ratio, boxes)) in levels.iter().enumerate() {
        b.add_level(*h, [prev_ratio; 3]);
        prev_ratio = *ratio;
        for bx in boxes {
            cells += bx.num_cells();
            let m = b.add_patch(l, *bx).ok()?;
            let at = |c: [i64; 3], off: f64| {
                f([0, 1, 2].map(|a| origin[a] + (c[a] as f64 + off) * h[a]))
            };
            let cv: Vec<f64> = bx.cells().map(|c| at(c, 0.5)).collect();
            let vb = IndexBox::new(bx.lo, bx.hi.map(|x| x + 1));
            let vv: Vec<f64> = vb.cells().map(|c| at(c, 0.0)).collect();
            b.set_samples(cf, l, m, *bx, Samples::from_f64(cv)).ok()?;
            b.set_samples(vf, l, m, *bx, Samples::from_f64(vv)).ok()?;
        }
    }
    match b.build() {
        Ok(h) => Some((h, cells)),
        Err(e) => {
            println!("layout rejected: {e}");
            None
        }
    }
}

fn field_after<'a>(s: &'a str, key: &str) -> Option<&'a str> {
    s.find(key).map(|i| &s[i + key.len()..])
}

/// The numbers in the first `[...]` after `key` (quotes allowed).
fn list_after(s: &str, key: &str) -> Option<Vec<f64>> {
    let rest = field_after(s, key)?;
    let open = rest.find('[')?;
    let close = rest[open..].find(']')? + open;
    rest[open + 1..close]
        .split(',')
        .map(|x| x.trim().trim_matches('\'').parse().ok())
        .collect()
}
