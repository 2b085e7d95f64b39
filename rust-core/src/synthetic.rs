//! Generated hierarchies for tests and benchmarks: random, properly nested, unrestricted
//! (neighbouring cells may differ by several levels), with cell and vertex fields.
//!
//! Refinement follows the SAMR recipe of 2.2.3: tag cells near random spheres on each patch,
//! cluster the tags with Berger–Rigoutsos, refine the boxes by the level's ratio.

use std::sync::Arc;

use crate::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};
use crate::regrid::{berger_rigoutsos, ClusterParams, TagMask};
use crate::Error;

/// Small deterministic PRNG (xorshift64*): tests must not depend on a crate's stream.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n.max(1)
    }
}

/// Parameters of a generated hierarchy.
#[derive(Clone, Debug)]
pub struct SynthParams {
    pub seed: u64,
    /// Level-0 cells per axis.
    pub root_cells: [i64; 3],
    /// Ratio refining level l−1 into l, for l = 1..; its length + 1 is the number of levels.
    pub ratios: Vec<[i64; 3]>,
    /// Spheres whose surfaces are tagged for refinement on every level.
    pub spheres: usize,
    /// Berger–Rigoutsos parameters for the clustering of each level's tags.
    pub cluster: ClusterParams,
    /// Fraction of a patch's cells considered near a sphere surface (tag band width).
    pub band: f64,
}

impl Default for SynthParams {
    fn default() -> Self {
        SynthParams {
            seed: 1,
            root_cells: [16, 16, 16],
            ratios: vec![[2; 3], [2; 3]],
            spheres: 2,
            cluster: ClusterParams {
                efficiency: 0.7,
                min_extent: 2,
            },
            band: 0.08,
        }
    }
}

/// The analytic field sampled by generated hierarchies: linear plus a smooth bump, in
/// physical coordinates, so tests can compare against exact values.
pub fn analytic(p: [f64; 3]) -> f64 {
    1.0 + 0.5 * p[0] - 0.25 * p[1]
        + 0.125 * p[2]
        + (-(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) * 4.0).exp()
}

/// Builds a random hierarchy over \[0,1\]³ with a cell field `cell` and a vertex field `vertex`
/// sampling [`analytic`] (cell centres and vertices).
pub fn generate(p: &SynthParams) -> Result<Arc<Hierarchy>, Error> {
    generate_builder(p)?.build()
}

/// The unvalidated input of [`generate`] (benchmarks time `build` separately).
pub fn generate_builder(p: &SynthParams) -> Result<HierarchyBuilder, Error> {
    let mut rng = Rng::new(p.seed);
    let spheres: Vec<([f64; 3], f64)> = (0..p.spheres.max(1))
        .map(|_| ([rng.unit(), rng.unit(), rng.unit()], 0.1 + 0.3 * rng.unit()))
        .collect();
    let h0 = p.root_cells.map(|n| 1.0 / n as f64);
    let mut levels: Vec<([f64; 3], [i64; 3], Vec<IndexBox>)> = vec![(
        h0,
        [1; 3],
        vec![IndexBox::new([0; 3], p.root_cells.map(|n| n - 1))],
    )];
    for r in &p.ratios {
        let (h, _, boxes) = levels.last().cloned().unwrap_or((h0, [1; 3], Vec::new()));
        let band = p.band
            * h.iter().cloned().fold(0.0, f64::max)
            * p.root_cells.iter().copied().max().unwrap_or(1) as f64;
        let mut fine = Vec::new();
        for b in &boxes {
            // Tag cells whose centre lies within `band` (scaled per level) of a sphere surface.
            let w = band / (levels.len() as f64).sqrt();
            let tags: Vec<bool> = b
                .cells()
                .map(|c| {
                    let x = [0, 1, 2].map(|a| (c[a] as f64 + 0.5) * h[a]);
                    spheres.iter().any(|(s, rad)| {
                        let d =
                            ((x[0] - s[0]).powi(2) + (x[1] - s[1]).powi(2) + (x[2] - s[2]).powi(2))
                                .sqrt();
                        (d - rad).abs() < w
                    })
                })
                .collect();
            let mask = TagMask::new(*b, tags)?;
            for cb in berger_rigoutsos(&mask, &p.cluster)? {
                fine.push(cb.refine(*r));
            }
        }
        if fine.is_empty() {
            break;
        }
        let hf = [0, 1, 2].map(|a| h[a] / r[a] as f64);
        levels.push((hf, *r, fine));
    }
    let mut b = HierarchyBuilder::new([0.0; 3]);
    let cell = b.add_field("cell", Centering::Cell);
    let vertex = b.add_field("vertex", Centering::Vertex);
    for (l, (h, r, boxes)) in levels.iter().enumerate() {
        b.add_level(*h, *r);
        for bx in boxes {
            let m = b.add_patch(l, *bx)?;
            let cv: Vec<f64> = bx
                .cells()
                .map(|c| analytic([0, 1, 2].map(|a| (c[a] as f64 + 0.5) * h[a])))
                .collect();
            let vb = IndexBox::new(bx.lo, bx.hi.map(|v| v + 1));
            let vv: Vec<f64> = vb
                .cells()
                .map(|c| analytic([0, 1, 2].map(|a| c[a] as f64 * h[a])))
                .collect();
            b.set_samples(cell, l, m, *bx, Samples::from_f64(cv))?;
            b.set_samples(
                vertex,
                l,
                m,
                *bx,
                Samples::from_f32(vv.iter().map(|v| *v as f32).collect()),
            )?;
        }
    }
    Ok(b)
}

/// The generator settings of the standard test hierarchies: a 12×10×8 root over \[0,1\]³,
/// tags near 3 sphere surfaces, Berger–Rigoutsos with efficiency 0.7 and minimal extent 2 —
/// small boxes, so that neighbouring cells differ by up to 3 levels.
pub fn test_params(seed: u64, ratios: Vec<[i64; 3]>) -> SynthParams {
    SynthParams {
        seed,
        root_cells: [12, 10, 8],
        ratios,
        spheres: 3,
        cluster: ClusterParams {
            efficiency: 0.7,
            min_extent: 2,
        },
        band: 0.1,
    }
}

/// The hierarchies every algorithm's tests run on: unrestricted (level jumps ≥ 2), ratios 2,
/// 4 and mixed per axis, 2–4 refinements.
pub fn test_set() -> Result<Vec<Arc<Hierarchy>>, Error> {
    [
        (1, vec![[2; 3], [2; 3], [2; 3]]),
        (2, vec![[4; 3], [2; 3]]),
        (3, vec![[4; 3], [4; 3]]),
        (4, vec![[2, 4, 2], [2; 3], [4; 3]]),
        (5, vec![[2; 3]; 4]),
    ]
    .into_iter()
    .map(|(seed, ratios)| generate(&test_params(seed, ratios)))
    .collect()
}

/// The damped cosine wave packet of the thesis' dataset III (5.6.3), travelling along x at
/// [`WavePacket::speed`]: ρ(x, t) = 1 + ½ cos(2π ξ/λ) e^{−r²/w²}, ξ = x − ½ − speed·t, r the
/// distance to the packet's centre (½ + speed·t, ½, ½).
#[derive(Clone, Copy, Debug)]
pub struct WavePacket {
    pub speed: f64,
    pub wavelength: f64,
    pub width: f64,
}

impl Default for WavePacket {
    fn default() -> Self {
        WavePacket {
            speed: 1.0,
            wavelength: 0.3,
            width: 0.25,
        }
    }
}

impl WavePacket {
    pub fn value(&self, p: [f64; 3], t: f64) -> f64 {
        let xi = p[0] - 0.5 - self.speed * t;
        1.0 + 0.5 * (2.0 * std::f64::consts::PI * xi / self.wavelength).cos() * self.envelope(p, t)
    }

    pub fn envelope(&self, p: [f64; 3], t: f64) -> f64 {
        let xi = p[0] - 0.5 - self.speed * t;
        (-(xi * xi + (p[1] - 0.5).powi(2) + (p[2] - 0.5).powi(2)) / (self.width * self.width)).exp()
    }

    /// The packet at time `t` as a hierarchy over [0, 2]×[0, 1]×[0, 1] with `root` cells:
    /// up to `levels` levels refining by `ratio` where the envelope exceeds 0.1, 0.35, 0.6, …
    /// (Berger–Rigoutsos per patch, efficiency 0.7, minimal extent 2), so the patches move with
    /// the packet. Cell fields `density` (f64) and the constant velocity `vx`, `vy`, `vz`;
    /// vertex field `phi` (f32), both the packet.
    pub fn frame(
        &self,
        t: f64,
        root: [i64; 3],
        ratio: i64,
        levels: usize,
    ) -> Result<Arc<Hierarchy>, Error> {
        let h0 = [
            2.0 / root[0] as f64,
            1.0 / root[1] as f64,
            1.0 / root[2] as f64,
        ];
        let mut grid: Vec<([f64; 3], Vec<IndexBox>)> =
            vec![(h0, vec![IndexBox::new([0; 3], root.map(|n| n - 1))])];
        let params = ClusterParams {
            efficiency: 0.7,
            min_extent: 2,
        };
        for l in 0..levels.saturating_sub(1) {
            let (h, boxes) = grid[l].clone();
            let threshold = 0.1 + 0.25 * l as f64;
            let mut fine = Vec::new();
            for b in &boxes {
                let tags = b
                    .cells()
                    .map(|c| {
                        self.envelope([0, 1, 2].map(|a| (c[a] as f64 + 0.5) * h[a]), t) > threshold
                    })
                    .collect();
                let mask = TagMask::new(*b, tags)?;
                fine.extend(
                    berger_rigoutsos(&mask, &params)?
                        .into_iter()
                        .map(|c| c.refine([ratio; 3])),
                );
            }
            if fine.is_empty() {
                break;
            }
            grid.push((h.map(|x| x / ratio as f64), fine));
        }
        let mut b = HierarchyBuilder::new([0.0; 3]);
        let density = b.add_field("density", Centering::Cell);
        let vel = ["vx", "vy", "vz"].map(|n| b.add_field(n, Centering::Cell));
        let phi = b.add_field("phi", Centering::Vertex);
        for (l, (h, boxes)) in grid.iter().enumerate() {
            b.add_level(*h, [ratio; 3]);
            for bx in boxes {
                let m = b.add_patch(l, *bx)?;
                let centre = |c: [i64; 3]| [0, 1, 2].map(|a| (c[a] as f64 + 0.5) * h[a]);
                let rho: Vec<f64> = bx.cells().map(|c| self.value(centre(c), t)).collect();
                b.set_samples(density, l, m, *bx, Samples::from_f64(rho))?;
                let n = bx.num_cells() as usize;
                for (a, id) in vel.iter().enumerate() {
                    let v = if a == 0 { self.speed } else { 0.0 };
                    b.set_samples(*id, l, m, *bx, Samples::from_f64(vec![v; n]))?;
                }
                let vb = IndexBox::new(bx.lo, bx.hi.map(|v| v + 1));
                let pv: Vec<f32> = vb
                    .cells()
                    .map(|c| self.value([0, 1, 2].map(|a| c[a] as f64 * h[a]), t) as f32)
                    .collect();
                b.set_samples(phi, l, m, *bx, Samples::from_f32(pv))?;
            }
        }
        b.build()
    }
}

/// Cell field `cell` and vertex field `vertex` sampling [`analytic`] on the given levels
/// (spacing, ratio, boxes), over origin 0.
fn with_analytic_fields(
    levels: &[([f64; 3], [i64; 3], Vec<IndexBox>)],
) -> Result<HierarchyBuilder, Error> {
    let mut b = HierarchyBuilder::new([0.0; 3]);
    let cell = b.add_field("cell", Centering::Cell);
    let vertex = b.add_field("vertex", Centering::Vertex);
    for (l, (h, r, boxes)) in levels.iter().enumerate() {
        b.add_level(*h, *r);
        for bx in boxes {
            let m = b.add_patch(l, *bx)?;
            let at =
                |c: [i64; 3], off: f64| analytic([0, 1, 2].map(|a| (c[a] as f64 + off) * h[a]));
            let cv: Vec<f64> = bx.cells().map(|c| at(c, 0.5)).collect();
            let vb = IndexBox::new(bx.lo, bx.hi.map(|v| v + 1));
            let vv: Vec<f64> = vb.cells().map(|c| at(c, 0.0)).collect();
            b.set_samples(cell, l, m, *bx, Samples::from_f64(cv))?;
            b.set_samples(vertex, l, m, *bx, Samples::from_f64(vv))?;
        }
    }
    Ok(b)
}

/// Many small patches (the shape of issue 19's cost probe): level 0 one patch of
/// `root_cells` over \[0,1\]³, level 1 (ratio 2) one 2³ patch per coarse cell, so
/// `root_cells` multiplied out is the number of level-1 patches (50×50×40: 10⁵). Fields as
/// [`generate`]'s (both f64). Unvalidated; `build` validates.
pub fn patch_per_cell_builder(root_cells: [i64; 3]) -> Result<HierarchyBuilder, Error> {
    let h0 = root_cells.map(|n| 1.0 / n as f64);
    let root = IndexBox::new([0; 3], root_cells.map(|n| n - 1));
    let fine: Vec<IndexBox> = root
        .cells()
        .map(|c| IndexBox::new(c.map(|x| 2 * x), c.map(|x| 2 * x + 1)))
        .collect();
    with_analytic_fields(&[
        (h0, [1; 3], vec![root]),
        (h0.map(|h| h / 2.0), [2; 3], fine),
    ])
}

/// A deep zoom (as yt's DeeplyNestedZoom sample): `levels` levels of one patch of `cells`³
/// cells each (`cells` a multiple of 4), each covering the central half of the one below at
/// ratio 2, over \[0,1\]³. Fields as [`generate`]'s (both f64). Unvalidated.
pub fn deep_zoom_builder(levels: usize, cells: i64) -> Result<HierarchyBuilder, Error> {
    let mut lv = vec![(
        [1.0 / cells as f64; 3],
        [1; 3],
        vec![IndexBox::new([0; 3], [cells - 1; 3])],
    )];
    for _ in 1..levels {
        let (h, _, b) = &lv[lv.len() - 1];
        let lo = b[0].lo.map(|x| 2 * (x + cells / 4));
        let next = (
            [0, 1, 2].map(|a| h[a] / 2.0),
            [2; 3],
            vec![IndexBox::new(lo, lo.map(|x| x + cells - 1))],
        );
        lv.push(next);
    }
    with_analytic_fields(&lv)
}

/// A branching tube tree in a cube of `n`³ voxel samples, the sparse volume of thesis 4.4
/// (vessel and neuron trees): `segments` straight tubes, each starting on a random point of
/// an earlier one (the first at the centre of the bottom face) and heading on with a random
/// bend, radius shrinking from `n`/40 at the root. A voxel holds 1 − (d/r)² within distance
/// r of a tube axis (the largest over tubes), 0 elsewhere; x fastest. Less than 2 % of the
/// voxels are non-zero for 200 segments at n ≥ 128.
pub fn vessel_tree(n: usize, segments: usize, seed: u64) -> Vec<f32> {
    let mut rng = Rng::new(seed);
    let mut v = vec![0f32; n * n * n];
    let nf = n as f64;
    // (start, end, radius) in voxel units.
    let mut tubes: Vec<([f64; 3], [f64; 3], f64)> = Vec::with_capacity(segments);
    for k in 0..segments {
        let (start, dir0, r0) = match tubes.len() {
            0 => ([nf / 2.0, nf / 2.0, 0.0], [0.0, 0.0, 1.0], nf / 40.0),
            m => {
                let (a, b, r) = tubes[rng.below(m as u64) as usize];
                let t = rng.unit();
                let p = [0, 1, 2].map(|i| a[i] + t * (b[i] - a[i]));
                let d = [0, 1, 2].map(|i| b[i] - a[i]);
                (p, d, (r * 0.8).max(1.2))
            }
        };
        let len0 = (dir0[0] * dir0[0] + dir0[1] * dir0[1] + dir0[2] * dir0[2]).sqrt();
        let mut dir = [0, 1, 2].map(|i| dir0[i] / len0 + (rng.unit() - 0.5) * 1.6);
        let len = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        let seg = nf * (0.12 + 0.18 * rng.unit()) * if k == 0 { 2.0 } else { 1.0 };
        dir = dir.map(|x| x / len * seg);
        let end = [0, 1, 2].map(|i| (start[i] + dir[i]).clamp(1.0, nf - 2.0));
        tubes.push((start, end, r0));
        // Rasterise the tube over its bounding box.
        let lo = [0, 1, 2].map(|i| ((start[i].min(end[i]) - r0).floor().max(0.0)) as usize);
        let hi = [0, 1, 2].map(|i| ((start[i].max(end[i]) + r0).ceil() as usize).min(n - 1));
        let ab = [0, 1, 2].map(|i| end[i] - start[i]);
        let ab2 = (ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]).max(1e-12);
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    let p = [x as f64, y as f64, z as f64];
                    let ap = [0, 1, 2].map(|i| p[i] - start[i]);
                    let t = ((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / ab2).clamp(0.0, 1.0);
                    let d2: f64 = (0..3).map(|i| (ap[i] - t * ab[i]).powi(2)).sum();
                    let f = 1.0 - d2 / (r0 * r0);
                    let slot = &mut v[(z * n + y) * n + x];
                    if f > *slot as f64 {
                        *slot = f as f32;
                    }
                }
            }
        }
    }
    v
}
