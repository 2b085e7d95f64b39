//! Sparse uniform volumes turned into AMR hierarchies (thesis 4.4).
//!
//! A microscopy stack, a vessel tree or a density cube in which a few percent of the voxels
//! matter is covered by blocks that enclose the relevant voxels tightly; everything else is
//! kept only at the coarse resolution of a pyramid, so a renderer spends its samples where the
//! image is made (and, with empty-space skipping, none on transparent coarse blocks).
//!
//! Why it is built this way:
//! * **Pyramid, then clustering** (4.4.5): the volume is subsampled by integer factors per
//!   axis ([`pyramid`]); Berger–Rigoutsos then clusters, subgrid by subgrid from the root
//!   down, the cells of each level that hold relevant voxels ([`cluster`]). Clustering per
//!   parent keeps the cost near the number of relevant cells and makes the blocks an adaptive
//!   kd-tree, free of visibility cycles (4.4.3).
//! * **Ranges, not tags** (4.4.6): the pyramid stores each coarse cell's `[min, max]`, so a
//!   new transfer function re-runs only the clustering ([`SparseVolume::hierarchy`] reuses the
//!   pyramid). Relevance is a property of the voxels, with the diagonal correction of 4.4.6
//!   for a voxel's diagonal; a coarse cell is tagged when its range says a voxel below it may
//!   be relevant, so every relevant voxel ends in a block of the original resolution.
//! * **The hierarchy is an ordinary [`Hierarchy`]**: vertex data keeps its samples (coarse
//!   vertices are the voxels they sit on, so the levels share one row of samples at common
//!   faces as 4.4.4 asks), cell data takes the mean of the voxels a coarse cell covers. Every
//!   consumer of the crate takes it unchanged.
//! * **Padding**: SAMR levels are made of whole coarse cells (eq. 2.4), so an axis whose cells
//!   are not a multiple of the factors is rounded up to whole root cells; the padding repeats
//!   the volume's border samples (clamp to edge, as texture hardware does), less than one
//!   root cell at the high end. Subsampling stops once no axis has more than 32 cells
//!   ([`PyramidParams::per_axis`] spares thin axes, with per-axis ratios).
//! * **The octree** of 4.4.4 ([`Method::Octree`]) is built for comparison: same relevance,
//!   power-of-two leaves at the original resolution over one coarse root level.

mod cluster;
mod octree;
mod pyramid;
mod relevance;
mod volume;

use std::sync::{Arc, OnceLock};

use rayon::prelude::*;

use crate::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};
use crate::regrid::ClusterParams;
use crate::Error;

pub use octree::OctreeParams;
pub use relevance::{Relevance, DEFAULT_OPACITY_THRESHOLD};
pub use volume::UniformVolume;

use pyramid::{RangePyramid, Shape};
use relevance::Criterion;

/// How the pyramid subsamples the volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PyramidParams {
    /// Integer subsampling factor per axis (≥ 1; the thesis uses 2, larger factors save the
    /// pyramid's memory).
    pub factor: [i64; 3],
    /// Number of levels including the original resolution; `None` subsamples while an axis
    /// has more than 32 cells.
    pub levels: Option<usize>,
    /// Subsample each axis only while it is long enough, so that thin axes are not padded:
    /// the ratio of a level may then differ per axis, which vtkOverlappingAMR cannot store
    /// (off by default).
    pub per_axis: bool,
}

impl Default for PyramidParams {
    fn default() -> Self {
        PyramidParams {
            factor: [2; 3],
            levels: None,
            per_axis: false,
        }
    }
}

/// Which cover of the relevant cells is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// The AMR hierarchy of 4.4.5, clustered with these parameters (thesis defaults:
    /// efficiency 0.85, minimal extent 8).
    Amr(ClusterParams),
    /// The octree of 4.4.4.
    Octree(OctreeParams),
}

impl Default for Method {
    fn default() -> Self {
        Method::Amr(ClusterParams::default())
    }
}

/// A uniform volume with its pyramid, ready to be covered for any relevance criterion.
pub struct SparseVolume {
    volume: UniformVolume,
    shape: Shape,
    /// The range pyramid of the values, built on first use and kept for every transfer
    /// function (4.4.6).
    values: OnceLock<RangePyramid>,
}

/// What a cover holds, against the volume it came from (the quantities of the thesis' tables
/// 4.2–4.6). Cells are cells of the original resolution inside the volume; padding is not
/// counted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cover {
    /// Blocks at the original resolution (the bricks holding the relevant voxels).
    pub bricks: usize,
    pub levels: usize,
    pub patches: usize,
    pub volume_cells: u64,
    /// Cells of the volume inside a brick.
    pub covered_cells: u64,
    /// Relevant cells of the volume (by the criterion at the original resolution).
    pub relevant_cells: u64,
    /// Relevant cells inside a brick (equal to `relevant_cells` for a complete cover).
    pub enclosed_relevant: u64,
    /// Bytes of the hierarchy's samples, all levels.
    pub hierarchy_bytes: usize,
    /// Bytes of the volume's samples.
    pub volume_bytes: usize,
    /// Bytes of the range pyramid kept for later transfer functions (0 for the octree and for
    /// label sets, which keep none).
    pub pyramid_bytes: usize,
}

impl Cover {
    /// Cells inside bricks that are not relevant (the numerator of V(B_m) summed over bricks).
    pub fn irrelevant_covered(&self) -> u64 {
        self.covered_cells - self.enclosed_relevant
    }
    /// Fraction of the volume inside bricks.
    pub fn covered_fraction(&self) -> f64 {
        self.covered_cells as f64 / self.volume_cells as f64
    }
}

/// A sparse volume's hierarchy and what its cover holds.
#[derive(Debug)]
pub struct SparseHierarchy {
    pub hierarchy: Arc<Hierarchy>,
    pub cover: Cover,
}

impl SparseVolume {
    /// Lays out the pyramid of `volume` (its ranges are computed on the first
    /// [`SparseVolume::hierarchy`] that needs them).
    pub fn new(volume: UniformVolume, pyramid: &PyramidParams) -> Result<SparseVolume, Error> {
        let shape = Shape::new(
            volume.cells(),
            pyramid.factor,
            pyramid.levels,
            pyramid.per_axis,
        )?;
        Ok(SparseVolume {
            volume,
            shape,
            values: OnceLock::new(),
        })
    }

    pub fn volume(&self) -> &UniformVolume {
        &self.volume
    }

    /// Levels of the pyramid, the original resolution included.
    pub fn num_levels(&self) -> usize {
        self.shape.num_levels()
    }

    /// The hierarchy covering the cells relevant under `relevance` with `method`, with its
    /// [`Cover`]. `progress` gets the finished fraction on the calling thread and may abort.
    /// A volume without relevant cells gives the root level alone (renders blank).
    pub fn hierarchy(
        &self,
        relevance: &Relevance,
        method: &Method,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<SparseHierarchy, Error> {
        let criterion = Criterion::new(relevance, self.volume.spacing())?;
        let (levels, scales, pyramid_bytes) = match method {
            Method::Amr(cluster) => {
                cluster.validate()?;
                let labels;
                let pyramid = if criterion.on_values() {
                    self.values
                        .get_or_init(|| RangePyramid::new(&self.volume, &self.shape, &|v| v))
                } else {
                    labels = RangePyramid::new(&self.volume, &self.shape, &|v| criterion.map(v));
                    &labels
                };
                let boxes =
                    cluster::cluster_levels(&self.shape, pyramid, &criterion, cluster, progress)?;
                let scales: Vec<[i64; 3]> = (0..boxes.len()).map(|l| self.shape.scale(l)).collect();
                let kept = if criterion.on_values() {
                    pyramid.bytes()
                } else {
                    0
                };
                (boxes, scales, kept)
            }
            Method::Octree(p) => {
                let leaves = octree::octree_leaves(&self.volume, &criterion, p)?;
                let g = self.volume.cells().map(|n| (n + p.leaf - 1) / p.leaf);
                let root = vec![IndexBox::new([0; 3], g.map(|x| x - 1))];
                let levels = if leaves.is_empty() {
                    vec![root]
                } else {
                    vec![root, leaves]
                };
                let scales = vec![[p.leaf; 3], [1; 3]][..levels.len()].to_vec();
                (levels, scales, 0)
            }
        };
        if !progress(0.8) {
            return Err(Error::Aborted);
        }
        let hierarchy = self.assemble(&levels, &scales)?;
        let bricks: &[IndexBox] = match levels.last() {
            Some(b) if scales.last() == Some(&[1; 3]) => b,
            _ => &[],
        };
        let cover = self.cover(&hierarchy, bricks, &criterion, pyramid_bytes);
        if !progress(1.0) {
            return Err(Error::Aborted);
        }
        Ok(SparseHierarchy { hierarchy, cover })
    }

    /// The hierarchy of `levels` (level-l boxes, finest cells per level-l cell `scales[l]`)
    /// with the volume's field on every patch.
    fn assemble(
        &self,
        levels: &[Vec<IndexBox>],
        scales: &[[i64; 3]],
    ) -> Result<Arc<Hierarchy>, Error> {
        let vol = &self.volume;
        let h = vol.spacing();
        let mut b = HierarchyBuilder::new(vol.origin());
        let field = b.add_field(vol.name(), vol.centering());
        for (l, boxes) in levels.iter().enumerate() {
            let s = scales[l];
            let ratio = match l {
                0 => [1; 3],
                _ => [0, 1, 2].map(|a| scales[l - 1][a] / s[a]),
            };
            b.add_level([0, 1, 2].map(|a| h[a] * s[a] as f64), ratio);
            let samples: Vec<Samples> = boxes
                .par_iter()
                .map(|bx| self.patch_samples(bx, s))
                .collect();
            for (m, (bx, smp)) in boxes.iter().zip(samples).enumerate() {
                b.add_patch(l, *bx)?;
                b.set_samples(field, l, m, *bx, smp)?;
            }
        }
        b.build()
    }

    /// The samples of a patch whose cells are `s` finest cells each: vertex data at the voxels
    /// the vertices sit on, cell data the mean of the voxels a cell covers (clamped to the
    /// volume), in the volume's precision.
    fn patch_samples(&self, bx: &IndexBox, s: [i64; 3]) -> Samples {
        let vol = &self.volume;
        let values: Vec<f64> = match vol.centering() {
            Centering::Vertex => IndexBox::new(bx.lo, bx.hi.map(|x| x + 1))
                .cells()
                .map(|v| vol.at([0, 1, 2].map(|a| v[a] * s[a])))
                .collect(),
            Centering::Cell if s == [1; 3] => bx.cells().map(|c| vol.at(c)).collect(),
            Centering::Cell => {
                let n = (s[0] * s[1] * s[2]) as f64;
                bx.cells()
                    .map(|c| {
                        let lo = [0, 1, 2].map(|a| c[a] * s[a]);
                        let fine = IndexBox::new(lo, [0, 1, 2].map(|a| lo[a] + s[a] - 1));
                        fine.cells().map(|f| vol.at(f)).sum::<f64>() / n
                    })
                    .collect()
            }
        };
        match vol.samples() {
            Samples::F32(_) => Samples::from_f32(values.into_iter().map(|v| v as f32).collect()),
            Samples::F64(_) => Samples::from_f64(values),
        }
    }

    /// Counts of [`Cover`]: relevant cells of the volume (a pass over it), those inside the
    /// bricks, and the bytes.
    fn cover(
        &self,
        h: &Hierarchy,
        bricks: &[IndexBox],
        criterion: &Criterion,
        pyramid_bytes: usize,
    ) -> Cover {
        let vol = &self.volume;
        let n = vol.cells();
        let map = |v: f64| criterion.map(v);
        let domain = IndexBox::new([0; 3], n.map(|x| x - 1));
        // Relevant cells of a box (clipped to the volume), a row at a time.
        let relevant_in = |b: &IndexBox| -> u64 {
            let Some(b) = b.intersect(&domain) else {
                return 0;
            };
            let mut row = Vec::new();
            let mut count = 0;
            for z in b.lo[2]..=b.hi[2] {
                for y in b.lo[1]..=b.hi[1] {
                    vol.row_ranges([b.lo[0], b.hi[0]], y, z, &map, &mut row);
                    count += row.iter().filter(|r| criterion.relevant(**r)).count() as u64;
                }
            }
            count
        };
        let slab = |z: i64| IndexBox::new([0, 0, z], [n[0] - 1, n[1] - 1, z]);
        let relevant_cells = (0..n[2])
            .into_par_iter()
            .map(|z| relevant_in(&slab(z)))
            .sum();
        let enclosed_relevant = bricks.par_iter().map(relevant_in).sum();
        let inside = |b: &IndexBox| b.intersect(&domain).map_or(0, |b| b.num_cells());
        Cover {
            bricks: bricks.len(),
            levels: h.num_levels(),
            patches: h.num_patches(),
            volume_cells: vol.num_cells(),
            covered_cells: bricks.iter().map(inside).sum(),
            relevant_cells,
            enclosed_relevant,
            hierarchy_bytes: h.fields().iter().map(|f| f.bytes()).sum(),
            volume_bytes: vol.samples().bytes(),
            pyramid_bytes,
        }
    }
}
