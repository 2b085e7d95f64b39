//! Bytes → a uniform volume, pyramid, relevance (transfer function or labels) and cover
//! parameters → `SparseVolume::new` and `SparseVolume::hierarchy`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use samr_fuzz::{cases, Bytes};

fuzz_target!(|data: &[u8]| {
    cases::sparse_case(&mut Bytes(data));
});
