//! Bytes → levels, ratios, boxes and arrays → `HierarchyBuilder::build` → on `Ok`, the kd
//! decomposition, slice, contour, height field, cell_to_vertex and a tiny render.
#![no_main]

use libfuzzer_sys::fuzz_target;
use samr_fuzz::{cases, Bytes};

fuzz_target!(|data: &[u8]| {
    cases::hierarchy_case(&mut Bytes(data));
});
