//! Scalar fields on the patches: cell- or vertex-centred, kept as f32 or f64 without loss.

use std::sync::Arc;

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
    F32(SampleBuf<f32>),
    F64(SampleBuf<f64>),
}

/// Sample storage: a vector of its own, or an array another library owns (a VTK data array
/// as the reader made it), read in place. Issue 18's memory bound: a filter on a 10⁸-cell
/// hierarchy must not hold a second copy of the input's 0.8 GB beside VTK's.
pub struct SampleBuf<T: 'static> {
    store: Store<T>,
}

enum Store<T: 'static> {
    Owned(Vec<T>),
    /// `len` values at `ptr`, valid and unchanged while `keep` lives.
    External {
        ptr: *const T,
        len: usize,
        keep: Arc<dyn Send + Sync>,
    },
}

// SAFETY: an owned buffer is a Vec<T> (Send and Sync for such T); an external one is only
// ever read through shared references, and `keep`, its other state, is Send + Sync itself.
unsafe impl<T: Send + Sync> Send for SampleBuf<T> {}
unsafe impl<T: Send + Sync> Sync for SampleBuf<T> {}

impl<T> SampleBuf<T> {
    /// Reads `len` values at `ptr` in place, without copying them.
    ///
    /// # Safety
    /// `ptr` must point to `len` initialised values (or `len` be 0) that stay allocated and
    /// are not written while `keep` (or a clone of the buffer) lives.
    pub unsafe fn external(ptr: *const T, len: usize, keep: Arc<dyn Send + Sync>) -> Self {
        let ptr = if len == 0 {
            std::ptr::NonNull::dangling().as_ptr()
        } else {
            ptr
        };
        SampleBuf {
            store: Store::External { ptr, len, keep },
        }
    }

    /// The first `len` values of `values` (all if it has fewer), shared rather than copied:
    /// one buffer of zeros serves every patch a process holds no samples for
    /// (crate::distribute), so that those cost no memory of their own.
    pub fn shared(values: Arc<[T]>, len: usize) -> Self
    where
        T: Send + Sync,
    {
        let len = len.min(values.len());
        let ptr = values.as_ptr();
        // SAFETY: an `Arc<[T]>` is never written and lives as long as `keep`.
        unsafe { Self::external(ptr, len, Arc::new(values)) }
    }

    /// Whether the values are another library's, read in place.
    pub fn is_external(&self) -> bool {
        matches!(self.store, Store::External { .. })
    }

    pub fn as_slice(&self) -> &[T] {
        match &self.store {
            Store::Owned(v) => v,
            // SAFETY: the contract of `external`: valid and unchanged while `keep` lives,
            // which it does as long as `self`.
            Store::External { ptr, len, .. } => unsafe { std::slice::from_raw_parts(*ptr, *len) },
        }
    }
}

impl<T> std::ops::Deref for SampleBuf<T> {
    type Target = [T];
    #[inline]
    fn deref(&self) -> &[T] {
        self.as_slice()
    }
}

impl<T> From<Vec<T>> for SampleBuf<T> {
    fn from(v: Vec<T>) -> Self {
        SampleBuf {
            store: Store::Owned(v),
        }
    }
}

impl<T: Clone> Clone for SampleBuf<T> {
    fn clone(&self) -> Self {
        match &self.store {
            Store::Owned(v) => v.clone().into(),
            Store::External { ptr, len, keep } => SampleBuf {
                store: Store::External {
                    ptr: *ptr,
                    len: *len,
                    keep: Arc::clone(keep),
                },
            },
        }
    }
}

impl<T: PartialEq> PartialEq for SampleBuf<T> {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl<T: std::fmt::Debug> std::fmt::Debug for SampleBuf<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.as_slice().fmt(f)
    }
}

impl Samples {
    pub fn from_f32(v: Vec<f32>) -> Samples {
        Samples::F32(v.into())
    }
    pub fn from_f64(v: Vec<f64>) -> Samples {
        Samples::F64(v.into())
    }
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
            Samples::F32(v) => Samples::from_f32(idx.iter().map(|&i| v[i]).collect()),
            Samples::F64(v) => Samples::from_f64(idx.iter().map(|&i| v[i]).collect()),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn external_samples_are_read_in_place_and_released_with_the_last_clone() {
        let owner = Arc::new(vec![1.0f64, 2.0, 3.0]);
        // SAFETY: `owner` is kept by the buffer and never written.
        let b = unsafe { SampleBuf::external(owner.as_ptr(), 3, owner.clone()) };
        let c = b.clone();
        assert_eq!(Arc::strong_count(&owner), 3);
        assert!(c.is_external() && !SampleBuf::from(vec![1.0]).is_external());
        assert_eq!(
            c.as_ptr(),
            owner.as_ptr(),
            "a clone shares, it does not copy"
        );
        assert_eq!(
            Samples::F64(c.clone()),
            Samples::from_f64(vec![1.0, 2.0, 3.0])
        );
        assert_eq!(Samples::F64(c).get(2), 3.0);
        drop(b);
        assert_eq!(Arc::strong_count(&owner), 1);
        // SAFETY: no values to read.
        let empty = unsafe { SampleBuf::<f32>::external(std::ptr::null(), 0, Arc::new(())) };
        assert!(empty.is_empty());
        let zeros: Arc<[f64]> = vec![0.0; 5].into();
        let (a, b) = (
            SampleBuf::shared(zeros.clone(), 3),
            SampleBuf::shared(zeros.clone(), 9),
        );
        assert_eq!((&*a, b.len()), (&[0.0; 3][..], 5));
        assert_eq!(a.as_ptr(), b.as_ptr());
    }
}
