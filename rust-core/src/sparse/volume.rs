//! A uniform volume: the input of the sparse → AMR conversion (thesis 4.4).

use crate::model::{Centering, Samples};
use crate::Error;

/// Samples on one uniform grid of `cells` cells: one per vertex (VTK point data, `cells + 1`
/// per axis: a voxel image whose dual cells are the cells here, 4.4.2) or one per cell (VTK
/// cell data), x fastest.
#[derive(Clone, Debug)]
pub struct UniformVolume {
    name: String,
    origin: [f64; 3],
    spacing: [f64; 3],
    cells: [i64; 3],
    centering: Centering,
    samples: Samples,
}

impl UniformVolume {
    /// Checks the grid and the samples: a 3-D grid (at least one cell along every axis, so
    /// 2-D images are refused), finite positive spacing, finite origin, one finite sample per
    /// vertex or cell. The error names what is wrong.
    pub fn new(
        name: &str,
        origin: [f64; 3],
        spacing: [f64; 3],
        cells: [i64; 3],
        centering: Centering,
        samples: Samples,
    ) -> Result<Self, Error> {
        let bad = |m: String| Err(Error::InvalidArgument(m));
        if cells.iter().any(|&n| n < 1) {
            return bad(format!(
                "volume '{name}' has {cells:?} cells: a sparse hierarchy needs a 3-D volume with \
                 at least one cell along every axis (a 2-D image or an empty volume has none)"
            ));
        }
        if origin.iter().any(|o| !o.is_finite()) {
            return bad(format!("volume '{name}': origin {origin:?} is not finite"));
        }
        if spacing.iter().any(|h| !(h.is_finite() && *h > 0.0)) {
            return bad(format!(
                "volume '{name}': spacing {spacing:?} is not finite and positive"
            ));
        }
        let dims = sample_dims(cells, centering);
        let want = dims
            .iter()
            .try_fold(1usize, |n, &d| n.checked_mul(usize::try_from(d).ok()?));
        if want != Some(samples.len()) {
            return Err(Error::InvalidField(format!(
                "volume '{name}': {} samples given, but {dims:?} {} of {cells:?} cells need {}",
                samples.len(),
                match centering {
                    Centering::Cell => "cells",
                    Centering::Vertex => "vertices",
                },
                want.map_or("more than fit in memory".to_string(), |n| n.to_string())
            )));
        }
        if let Some(i) = samples.first_non_finite() {
            let (nx, ny) = (dims[0] as usize, dims[1] as usize);
            return Err(Error::InvalidField(format!(
                "volume '{name}': sample {i} at ({}, {}, {}) is not finite",
                i % nx,
                (i / nx) % ny,
                i / (nx * ny)
            )));
        }
        Ok(Self {
            name: name.to_string(),
            origin,
            spacing,
            cells,
            centering,
            samples,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }
    pub fn spacing(&self) -> [f64; 3] {
        self.spacing
    }
    /// Cells per axis.
    pub fn cells(&self) -> [i64; 3] {
        self.cells
    }
    pub fn num_cells(&self) -> u64 {
        self.cells.iter().map(|&n| n as u64).product()
    }
    pub fn centering(&self) -> Centering {
        self.centering
    }
    pub fn samples(&self) -> &Samples {
        &self.samples
    }

    /// Samples per axis.
    pub(crate) fn dims(&self) -> [i64; 3] {
        sample_dims(self.cells, self.centering)
    }

    /// The `[min, max]` of `map` over the samples that the interpolant of the finest cells
    /// `lo..=hi` reads — their vertices, or the cells themselves for nearest-neighbour cell
    /// data — clamped to the volume (the grid beyond it repeats its border, see
    /// [`super`]'s padding). For trilinear vertex data this is the range of the interpolant
    /// over those cells (4.4.6).
    pub(crate) fn range_over(
        &self,
        lo: [i64; 3],
        hi: [i64; 3],
        map: &impl Fn(f64) -> f64,
    ) -> [f64; 2] {
        let extra = match self.centering {
            Centering::Vertex => 1,
            Centering::Cell => 0,
        };
        let dims = self.dims();
        let clamp = |a: usize, v: i64| v.clamp(0, dims[a] - 1) as usize;
        let (x0, x1) = (clamp(0, lo[0]), clamp(0, hi[0] + extra));
        let (nx, ny) = (dims[0] as usize, dims[1] as usize);
        let ys = clamp(1, lo[1])..=clamp(1, hi[1] + extra);
        let zs = clamp(2, lo[2])..=clamp(2, hi[2] + extra);
        match &self.samples {
            Samples::F32(v) => range_of_rows(v, (nx, ny), x0..=x1, ys, zs, map),
            Samples::F64(v) => range_of_rows(v, (nx, ny), x0..=x1, ys, zs, map),
        }
    }

    /// The sample at grid point `p` (vertex or cell index), clamped to the volume.
    #[inline]
    pub(crate) fn at(&self, p: [i64; 3]) -> f64 {
        let d = self.dims();
        let c = |a: usize| p[a].clamp(0, d[a] - 1) as usize;
        self.samples
            .get((c(2) * d[1] as usize + c(1)) * d[0] as usize + c(0))
    }
}

/// `[min, max]` of `map` over the rows `ys × zs` of `v` (row length `nx`, `ny` rows per z),
/// columns `xs`: one monomorphic loop per precision.
fn range_of_rows<T: Copy + Into<f64>>(
    v: &[T],
    (nx, ny): (usize, usize),
    xs: std::ops::RangeInclusive<usize>,
    ys: std::ops::RangeInclusive<usize>,
    zs: std::ops::RangeInclusive<usize>,
    map: &impl Fn(f64) -> f64,
) -> [f64; 2] {
    let mut r = [f64::INFINITY, f64::NEG_INFINITY];
    for z in zs {
        for y in ys.clone() {
            let base = (z * ny + y) * nx;
            for s in &v[base + xs.start()..=base + xs.end()] {
                let m = map((*s).into());
                r[0] = r[0].min(m);
                r[1] = r[1].max(m);
            }
        }
    }
    r
}

fn sample_dims(cells: [i64; 3], centering: Centering) -> [i64; 3] {
    match centering {
        Centering::Cell => cells,
        Centering::Vertex => cells.map(|n| n.saturating_add(1)),
    }
}
