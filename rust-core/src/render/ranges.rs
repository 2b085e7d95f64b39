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
    /// The key a (patch, depth) pair of `field` is kept under: vertex data by depth (its
    /// canonical values depend on it), cell data by whether the depth reaches below the
    /// patch's level (then its covered cells are drawn by the finer levels, never by it).
    fn key(h: &Hierarchy, field: &Field, (p, d): (usize, usize)) -> (usize, usize) {
        match field.centering {
            Centering::Cell => (p, usize::from(d > h.patch(p).level)),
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
            .map(|&k| Self::key(h, field, k))
            .filter(|k| !have.contains_key(k))
            .collect();
        missing.sort_unstable();
        missing.dedup();
        let made: Vec<MacroRanges> = missing
            .par_iter()
            .map(|&(p, d)| {
                // Rendered below its own level, a patch is sampled only in its leaf cells:
                // covered cells (cell data) and the vertices of covered cells alone (vertex
                // data) are left out of the ranges, so that a coarse block next to a refined
                // region is not kept visible by the samples the finer level draws.
                let level = h.patch(p).level;
                let leaf_only = match field.centering {
                    Centering::Cell => d == 1,
                    Centering::Vertex => d > level,
                };
                let covered = leaf_only
                    .then(|| h.covered_mask(p))
                    .filter(|m| m.iter().any(|c| *c));
                let cells = h.patch(p).cells.shape();
                match (field.centering, vertices) {
                    (Centering::Vertex, Some(t)) => {
                        let vals = t.values(p, d);
                        match covered.map(|m| leaf_vertices(cells, &m)) {
                            Some(read) => {
                                MacroRanges::new(cells, Centering::Vertex, vals.len(), |i| {
                                    if read[i] {
                                        vals[i]
                                    } else {
                                        f64::NAN
                                    }
                                })
                            }
                            None => MacroRanges::of_vertices(cells, vals),
                        }
                    }
                    _ => match covered {
                        Some(m) => {
                            let data = &field.data[p];
                            MacroRanges::new(cells, field.centering, data.len(), |i| {
                                if m[i] {
                                    f64::NAN
                                } else {
                                    data.get(i)
                                }
                            })
                        }
                        None => MacroRanges::of_samples(h, field, p),
                    },
                }
            })
            .collect();
        have.extend(missing.into_iter().zip(made));
    }

    /// The ranges of (patch, depth) of `field`, if filled.
    pub fn get(&self, h: &Hierarchy, field: &Field, k: (usize, usize)) -> Option<&MacroRanges> {
        self.fields.get(&field.name)?.get(&Self::key(h, field, k))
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

/// Per vertex of a patch of `cells` cells (x fastest), whether a cell around it in the patch
/// is not `covered`: the vertices a leaf cell's trilinear interpolation reads.
fn leaf_vertices(cells: [i64; 3], covered: &[bool]) -> Vec<bool> {
    let [nx, ny, nz] = cells;
    let (vx, vy) = (nx + 1, ny + 1);
    let mut read = vec![false; (vx * vy * (nz + 1)) as usize];
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                if covered[(x + nx * (y + ny * z)) as usize] {
                    continue;
                }
                for o in 0..8 {
                    let v = [x + (o & 1), y + ((o >> 1) & 1), z + ((o >> 2) & 1)];
                    read[(v[0] + vx * (v[1] + vy * v[2])) as usize] = true;
                }
            }
        }
    }
    read
}
