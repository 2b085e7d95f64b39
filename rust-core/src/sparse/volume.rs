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

    /// For each finest cell `x0..=x1` of row (y, z), into `out` (cleared first): the
    /// `[min, max]` of `map` over the samples its interpolant reads — its 8 vertices, or the
    /// cell itself for nearest-neighbour cell data — clamped to the volume (the grid beyond it
    /// repeats its border, see [`super`]'s padding). For trilinear vertex data this is the
    /// range of the interpolant over the cell (4.4.6). One pass over the 4 sample rows of
    /// vertex data (column ranges, then pairs of columns), not 8 reads per cell.
    pub(crate) fn row_ranges(
        &self,
        [x0, x1]: [i64; 2],
        y: i64,
        z: i64,
        map: &impl Fn(f64) -> f64,
        out: &mut Vec<[f64; 2]>,
    ) {
        match &self.samples {
            Samples::F32(v) => self.row_ranges_of(v, [x0, x1], y, z, map, out),
            Samples::F64(v) => self.row_ranges_of(v, [x0, x1], y, z, map, out),
        }
    }

    fn row_ranges_of<T: Copy + Into<f64>>(
        &self,
        v: &[T],
        [x0, x1]: [i64; 2],
        y: i64,
        z: i64,
        map: &impl Fn(f64) -> f64,
        out: &mut Vec<[f64; 2]>,
    ) {
        out.clear();
        let d = self.dims();
        let c = |a: usize, i: i64| i.clamp(0, d[a] - 1) as usize;
        let (nx, ny) = (d[0] as usize, d[1] as usize);
        let row = |y: usize, z: usize| &v[(z * ny + y) * nx..(z * ny + y + 1) * nx];
        match self.centering {
            Centering::Cell => {
                let r = row(c(1, y), c(2, z));
                out.extend((x0..=x1).map(|x| {
                    let m = map(r[c(0, x)].into());
                    [m, m]
                }));
            }
            Centering::Vertex => {
                let rows = [
                    row(c(1, y), c(2, z)),
                    row(c(1, y + 1), c(2, z)),
                    row(c(1, y), c(2, z + 1)),
                    row(c(1, y + 1), c(2, z + 1)),
                ];
                let (s0, s1) = (c(0, x0), c(0, x1 + 1));
                let cols: Vec<[f64; 2]> = (s0..=s1)
                    .map(|i| {
                        let mut r = [f64::INFINITY, f64::NEG_INFINITY];
                        for row in &rows {
                            let m = map(row[i].into());
                            r = [r[0].min(m), r[1].max(m)];
                        }
                        r
                    })
                    .collect();
                out.extend((x0..=x1).map(|x| {
                    let (a, b) = (cols[c(0, x) - s0], cols[c(0, x + 1) - s0]);
                    [a[0].min(b[0]), a[1].max(b[1])]
                }));
            }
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

fn sample_dims(cells: [i64; 3], centering: Centering) -> [i64; 3] {
    match centering {
        Centering::Cell => cells,
        Centering::Vertex => cells.map(|n| n.saturating_add(1)),
    }
}
