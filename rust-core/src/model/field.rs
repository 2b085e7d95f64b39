//! Scalar fields on the patches: cell- or vertex-centred, kept as f32 or f64 without loss.

use super::index_box::IndexBox;

/// Where a field's samples sit (thesis 5.3: vertex-centred vs cell-centred data).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Centering {
    /// One sample per cell (VTK cell data).
    Cell,
    /// One sample per cell vertex, `(n+1)` per axis (VTK point data).
    Vertex,
}

impl Centering {
    /// The box the samples of cell box `b` span, x fastest: `b` itself for cell data, for
    /// vertex data its vertices, the cells of `b` grown by one on the high side.
    pub fn sample_box(self, b: &IndexBox) -> IndexBox {
        match self {
            Centering::Cell => *b,
            Centering::Vertex => IndexBox::new(b.lo, b.hi.map(|h| h + 1)),
        }
    }
}

/// The samples of one field on one patch, x fastest, in the input's precision.
#[derive(Clone, Debug, PartialEq)]
pub enum Samples {
    F32(Vec<f32>),
    F64(Vec<f64>),
}

impl Samples {
    pub fn len(&self) -> usize {
        match self {
            Samples::F32(v) => v.len(),
            Samples::F64(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Bytes the samples occupy (4 or 8 per sample).
    pub fn bytes(&self) -> usize {
        match self {
            Samples::F32(v) => std::mem::size_of_val(v.as_slice()),
            Samples::F64(v) => std::mem::size_of_val(v.as_slice()),
        }
    }
    /// Sample `i` widened to f64 (exact for both precisions).
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Samples::F32(v) => v[i] as f64,
            Samples::F64(v) => v[i],
        }
    }
    pub(crate) fn first_non_finite(&self) -> Option<usize> {
        match self {
            Samples::F32(v) => v.iter().position(|x| !x.is_finite()),
            Samples::F64(v) => v.iter().position(|x| !x.is_finite()),
        }
    }
    /// The samples of `keep` (⊆ `from`), dropping ghost layers.
    pub(crate) fn crop(&self, centering: Centering, from: &IndexBox, keep: &IndexBox) -> Samples {
        let (from, keep) = (centering.sample_box(from), centering.sample_box(keep));
        let idx: Vec<usize> = keep.cells().map(|c| from.linear_index(c)).collect();
        match self {
            Samples::F32(v) => Samples::F32(idx.iter().map(|&i| v[i]).collect()),
            Samples::F64(v) => Samples::F64(idx.iter().map(|&i| v[i]).collect()),
        }
    }
}

/// A named scalar field: samples for every patch, indexed by global patch id.
#[derive(Clone, Debug)]
pub struct Field {
    pub name: String,
    pub centering: Centering,
    pub data: Vec<Samples>,
    /// Vertex data that is C0 across patches and levels by construction: every patch's
    /// sample at a vertex is the canonical value there (5.3) at full search depth, as the
    /// cell → vertex resampling makes it. Set by the crate only.
    pub(crate) canonical: bool,
}

impl Field {
    /// Bytes of the samples over all patches.
    pub fn bytes(&self) -> usize {
        self.data.iter().map(Samples::bytes).sum()
    }

    /// Smallest and largest sample over all patches.
    pub fn range(&self) -> (f64, f64) {
        let mut r = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.data {
            for i in 0..s.len() {
                let v = s.get(i);
                r = (r.0.min(v), r.1.max(v));
            }
        }
        r
    }
}
