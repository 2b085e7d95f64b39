//! The value ranges of the rendered patches per macro-cell ([`MacroRanges`]), the data side
//! of empty-space skipping: computed once per array (and, for vertex data, per search depth of
//! the canonical values, 5.3), independent of camera and transfer function, so a transfer-function change
//! costs no pass over the data (the classification side is [`super::skip`]).
//!
//! The ranges are those of the patch lattice, not of each kd block: the raycaster marches the
//! consecutive kd blocks of one patch as one segment over the patch's lattice (see
//! `pixel.rs`), so the patch lattice is the grid a sample position is located in. For vertex
//! data they are taken over the canonical values the frame reads, not the input samples.

use std::collections::HashMap;
use std::sync::{Arc, Weak};

use rayon::prelude::*;

use super::sample::VertexTable;
use crate::model::ranges::MacroRanges;
use crate::model::{Centering, Field, Hierarchy};

/// Macro-cell ranges per field, patch and search depth (cell data: depth 0, its samples do
/// not depend on it; vertex data: the depth of the canonical values the frame reads), kept
/// from frame to frame like the canonical values themselves, and bound to one hierarchy in
/// the same way (a [`Weak`] identity).
#[derive(Default)]
pub(crate) struct RangeCache {
    hierarchy: Weak<Hierarchy>,
    fields: HashMap<String, HashMap<(usize, usize), MacroRanges>>,
}

impl RangeCache {
    /// The key a (patch, depth) pair of `field` is kept under.
    fn key(field: &Field, (p, d): (usize, usize)) -> (usize, usize) {
        match field.centering {
            Centering::Cell => (p, 0),
            Centering::Vertex => (p, d),
        }
    }

    /// Computes the missing ranges of the (patch, depth) pairs `needed` of `field`, patches in
    /// parallel (a patch's ranges depend on its samples only, so nothing depends on the
    /// thread count). Vertex data reads the frame's canonical values `vertices`.
    pub fn fill(
        &mut self,
        h: &Arc<Hierarchy>,
        field: &Field,
        needed: &[(usize, usize)],
        vertices: Option<&VertexTable>,
    ) {
        if !Weak::ptr_eq(&self.hierarchy, &Arc::downgrade(h)) {
            self.fields.clear();
            self.hierarchy = Arc::downgrade(h);
        }
        let have = self.fields.entry(field.name.clone()).or_default();
        let mut missing: Vec<(usize, usize)> = needed
            .iter()
            .map(|&k| Self::key(field, k))
            .filter(|k| !have.contains_key(k))
            .collect();
        missing.sort_unstable();
        missing.dedup();
        let made: Vec<MacroRanges> = missing
            .par_iter()
            .map(|&(p, d)| match (field.centering, vertices) {
                (Centering::Vertex, Some(t)) => {
                    MacroRanges::of_vertices(h.patch(p).cells.shape(), t.values(p, d))
                }
                _ => MacroRanges::of_samples(h, field, p),
            })
            .collect();
        have.extend(missing.into_iter().zip(made));
    }

    /// The ranges of (patch, depth) of `field`, if filled.
    pub fn get(&self, field: &Field, k: (usize, usize)) -> Option<&MacroRanges> {
        self.fields.get(&field.name)?.get(&Self::key(field, k))
    }

    /// Bytes of the ranges held.
    pub fn heap_bytes(&self) -> usize {
        self.fields
            .values()
            .flat_map(|m| m.values())
            .map(|r| std::mem::size_of_val(r.ranges.as_slice()))
            .sum()
    }
}
