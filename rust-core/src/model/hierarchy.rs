//! The SAMR hierarchy H = ∪ Λ_l (thesis 2.2.2, Definition 3): levels of disjoint uniform
//! patches, each level refining the one below by an integer ratio per axis.
//!
//! A [`Hierarchy`] is built once through [`HierarchyBuilder`], validated, and then immutable;
//! algorithms share it behind an `Arc`. Everything derived (nesting tree, covered cells) is
//! computed from the boxes, never trusted from input blanking or ghost arrays.

use std::sync::Arc;

use super::field::{Centering, Field, Samples};
use super::index_box::IndexBox;
use super::nesting::Nesting;
use crate::Error;

/// One refinement level Λ_l.
#[derive(Clone, Debug)]
pub struct Level {
    /// Cell size h_l.
    pub spacing: [f64; 3],
    /// Refinement ratio from level l−1 to l per axis (`[1, 1, 1]` on level 0).
    pub ratio: [i64; 3],
    /// Global ids of the patches on this level.
    pub patches: Vec<usize>,
}

/// One patch Γ^l_m: an inclusive cell box in its level's index space.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Patch {
    pub level: usize,
    /// Position among the patches of its level (VTK's block index).
    pub index_in_level: usize,
    pub cells: IndexBox,
}

/// A validated, immutable SAMR hierarchy.
#[derive(Debug)]
pub struct Hierarchy {
    origin: [f64; 3],
    levels: Vec<Level>,
    patches: Vec<Patch>,
    fields: Vec<Field>,
    /// Fields whose arrays failed validation, with the reason: left out of `fields`, so that
    /// one bad array does not make the others unusable, and named by [`Hierarchy::field`].
    rejected: Vec<(String, Error)>,
    nesting: Nesting,
    /// Per global patch id, for a distributed hierarchy (crate::distribute): whether the
    /// patch lives on another process, and whether any of its samples were copied in.
    remote: Vec<Remote>,
}

impl Hierarchy {
    /// Whether patch `id` belongs to this process. A remote patch (crate::distribute) holds
    /// another process' samples only where this process' patches need them (zeros elsewhere):
    /// algorithms read it as a neighbour but make no output from its leaf cells.
    pub fn is_local(&self, id: usize) -> bool {
        self.remote.get(id).is_none_or(|r| *r == Remote::Local)
    }
    /// Whether patch `id` holds samples: false for a remote patch of which nothing was copied
    /// in (it lies outside this process' halo, so no local output reads it).
    pub fn has_samples(&self, id: usize) -> bool {
        self.remote.get(id).is_none_or(|r| *r != Remote::Empty)
    }
    /// Whether some patch is remote: the hierarchy is one process' part of a distributed one.
    pub fn is_distributed(&self) -> bool {
        self.remote.iter().any(|r| *r != Remote::Local)
    }
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }
    pub fn num_levels(&self) -> usize {
        self.levels.len()
    }
    pub fn finest_level(&self) -> usize {
        self.levels.len() - 1
    }
    pub fn level(&self, l: usize) -> &Level {
        &self.levels[l]
    }
    pub fn levels(&self) -> &[Level] {
        &self.levels
    }
    pub fn num_patches(&self) -> usize {
        self.patches.len()
    }
    /// Zeros as many as the most samples a patch's field can have (its vertex count): one
    /// buffer that every patch without samples of its own reads
    /// ([`SampleBuf::shared`](crate::model::SampleBuf::shared)).
    pub(crate) fn shared_zeros(&self) -> Arc<[f64]> {
        let most = self.patches.iter().map(|p| p.cells.num_vertices()).max();
        vec![0.0; most.unwrap_or(0) as usize].into()
    }
    pub fn patch(&self, id: usize) -> &Patch {
        &self.patches[id]
    }
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }
    /// The valid fields (see [`Hierarchy::rejected_fields`] for the others).
    pub fn fields(&self) -> &[Field] {
        &self.fields
    }
    /// The fields given to the builder whose arrays failed validation (wrong length, samples
    /// missing or not finite…), each with the error that names level, patch and rule.
    pub fn rejected_fields(&self) -> &[(String, Error)] {
        &self.rejected
    }
    /// The field called `name`; for a rejected one its validation error, for an unknown name
    /// an error listing the fields there are.
    pub fn field(&self, name: &str) -> Result<&Field, Error> {
        if let Some(f) = self.fields.iter().find(|f| f.name == name) {
            return Ok(f);
        }
        if let Some((_, e)) = self.rejected.iter().find(|(n, _)| n == name) {
            return Err(e.clone());
        }
        let names: Vec<&str> = self.fields.iter().map(|f| f.name.as_str()).collect();
        Err(Error::InvalidArgument(format!(
            "no field named '{name}' (available: {})",
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        )))
    }
    /// Parent/child/sibling relations (Definition 3 (ii), (iii)) and the induced tree of 5.2.
    pub fn nesting(&self) -> &Nesting {
        &self.nesting
    }

    /// Product of the ratios from level `coarse` up to level `fine` (fine ≥ coarse).
    pub fn ratio_between(&self, coarse: usize, fine: usize) -> [i64; 3] {
        let mut r = [1i64; 3];
        for l in coarse + 1..=fine {
            for (a, ra) in r.iter_mut().enumerate() {
                *ra *= self.levels[l].ratio[a];
            }
        }
        r
    }

    /// Physical lower and upper corners of a cell box at level `l`.
    #[inline]
    pub fn box_bounds(&self, l: usize, b: &IndexBox) -> ([f64; 3], [f64; 3]) {
        let h = self.levels[l].spacing;
        (
            [0, 1, 2].map(|a| self.origin[a] + b.lo[a] as f64 * h[a]),
            [0, 1, 2].map(|a| self.origin[a] + (b.hi[a] + 1) as f64 * h[a]),
        )
    }

    /// Physical bounds of the whole domain (the level-0 patches).
    pub fn domain_bounds(&self) -> ([f64; 3], [f64; 3]) {
        let mut bb = self.patches[self.levels[0].patches[0]].cells;
        for &p in &self.levels[0].patches {
            bb = bb.union_bounds(&self.patches[p].cells);
        }
        self.box_bounds(0, &bb)
    }

    /// Per cell of `patch`, whether a finer level covers it (derived from the child boxes).
    pub fn covered_mask(&self, patch: usize) -> Vec<bool> {
        let p = &self.patches[patch];
        let mut mask = vec![false; p.cells.num_cells() as usize];
        let r = self
            .levels
            .get(p.level + 1)
            .map(|l| l.ratio)
            .unwrap_or([1; 3]);
        for child in self.nesting.children(patch) {
            let coarse = child.piece.coarsen(r);
            for c in coarse.cells() {
                mask[p.cells.linear_index(c)] = true;
            }
        }
        mask
    }

    /// Number of cells not covered by a finer level, summed over all patches.
    pub fn leaf_cell_count(&self) -> u64 {
        (0..self.patches.len())
            .map(|p| self.covered_mask(p).iter().filter(|c| !**c).count() as u64)
            .sum()
    }
}

/// Whose a patch is, in one process' part of a distributed hierarchy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Remote {
    Local,
    /// Another process', with the samples of this process' halo copied in.
    Halo,
    /// Another process', nothing copied in (zeros).
    Empty,
}

/// Collects levels, patches and fields and validates them into a [`Hierarchy`].
#[derive(Default)]
pub struct HierarchyBuilder {
    origin: [f64; 3],
    levels: Vec<(IndexSpacing, Vec<IndexBox>)>,
    fields: Vec<FieldInput>,
    /// (level, index in level, samples copied in) of the patches marked remote.
    remote: Vec<(usize, usize, bool)>,
}

type IndexSpacing = ([f64; 3], [i64; 3]);

struct FieldInput {
    name: String,
    centering: Centering,
    canonical: bool,
    /// Per (level, patch in level): the box the samples span (⊇ the patch box when the
    /// input carries ghost layers) and the samples.
    data: Vec<Vec<Option<(IndexBox, Samples)>>>,
}

impl HierarchyBuilder {
    pub fn new(origin: [f64; 3]) -> Self {
        Self {
            origin,
            ..Default::default()
        }
    }

    /// Appends level `l = num_levels` with cell size `spacing`; `ratio` refines level l−1 into
    /// level l (ignored for level 0). Returns the level index.
    pub fn add_level(&mut self, spacing: [f64; 3], ratio: [i64; 3]) -> usize {
        let ratio = if self.levels.is_empty() {
            [1; 3]
        } else {
            ratio
        };
        self.levels.push(((spacing, ratio), Vec::new()));
        self.levels.len() - 1
    }

    /// Adds a patch to `level`; returns its index within the level.
    pub fn add_patch(&mut self, level: usize, cells: IndexBox) -> Result<usize, Error> {
        let n = self.levels.len();
        let lv = self.levels.get_mut(level).ok_or_else(|| {
            Error::InvalidHierarchy(format!(
                "patch added to level {level}, but only {n} levels exist"
            ))
        })?;
        lv.1.push(cells);
        Ok(lv.1.len() - 1)
    }

    /// Marks patch `index` of `level` as remote ([`Hierarchy::is_local`]): its samples are
    /// another process' copy, complete only near this process' patches, and `with_samples`
    /// says whether any were copied in ([`Hierarchy::has_samples`]).
    pub fn set_remote(&mut self, level: usize, index: usize, with_samples: bool) {
        self.remote.push((level, index, with_samples));
    }

    /// Marks patches as [`Hierarchy`] `h` has them (for a hierarchy derived from `h` with
    /// the same levels and patches).
    pub(crate) fn remote_as(&mut self, h: &Hierarchy) {
        for (id, p) in h.patches().iter().enumerate() {
            if !h.is_local(id) {
                self.set_remote(p.level, p.index_in_level, h.has_samples(id));
            }
        }
    }

    /// The levels and patches alone, validated (no fields): what every process of a
    /// distributed hierarchy knows.
    pub fn structure(&self) -> Result<Arc<Hierarchy>, Error> {
        HierarchyBuilder {
            origin: self.origin,
            levels: self.levels.clone(),
            fields: Vec::new(),
            remote: Vec::new(),
        }
        .build()
    }

    /// Declared fields: (name, centering), in declaration order.
    pub fn declared_fields(&self) -> Vec<(String, Centering)> {
        self.fields
            .iter()
            .map(|f| (f.name.clone(), f.centering))
            .collect()
    }

    /// The samples of `field` on the cells `sub` (or their vertices, for vertex data) of patch
    /// `index` of `level`, widened to f64, x fastest; `None` when no samples were set there or
    /// they do not span `sub`.
    pub(crate) fn samples_of(
        &self,
        field: usize,
        level: usize,
        index: usize,
        sub: &IndexBox,
    ) -> Result<Vec<f64>, String> {
        let (from, samples) = self
            .fields
            .get(field)
            .and_then(|f| f.data.get(level)?.get(index)?.as_ref())
            .ok_or("no samples")?;
        let centering = self.fields[field].centering;
        let (from, keep) = (centering.sample_box(from), centering.sample_box(sub));
        if samples.len() as u64 != from.num_cells() {
            return Err(format!(
                "{} samples for the {} of its box {from}",
                samples.len(),
                from.num_cells()
            ));
        }
        if !from.contains_box(&keep) {
            return Err(format!("samples over {from}, which does not hold {keep}"));
        }
        Ok(keep
            .cells()
            .map(|c| samples.get(from.linear_index(c)))
            .collect())
    }

    /// Declares a field; samples are set per patch with [`HierarchyBuilder::set_samples`].
    pub fn add_field(&mut self, name: &str, centering: Centering) -> usize {
        self.fields.push(FieldInput {
            name: name.to_string(),
            centering,
            canonical: false,
            data: Vec::new(),
        });
        self.fields.len() - 1
    }

    /// Marks vertex field `field` as canonical at full depth ([`Field`]); for the crate's own
    /// resampling only, which guarantees it.
    pub(crate) fn mark_canonical(&mut self, field: usize) {
        if let Some(f) = self.fields.get_mut(field) {
            f.canonical = f.centering == Centering::Vertex;
        }
    }

    /// Sets the samples of `field` on patch `index` of `level`. `data_box` is the cell box the
    /// samples span: the patch box itself, or a larger one when the input carries ghost layers,
    /// which are stripped. Vertex fields hold the vertices of `data_box`'s cells.
    pub fn set_samples(
        &mut self,
        field: usize,
        level: usize,
        index: usize,
        data_box: IndexBox,
        samples: Samples,
    ) -> Result<(), Error> {
        let f = self
            .fields
            .get_mut(field)
            .ok_or_else(|| Error::InvalidArgument(format!("field {field} was not declared")))?;
        if f.data.len() <= level {
            f.data.resize_with(level + 1, Vec::new);
        }
        let lv = &mut f.data[level];
        if lv.len() <= index {
            lv.resize_with(index + 1, || None);
        }
        lv[index] = Some((data_box, samples));
        Ok(())
    }

    /// Validates everything and freezes the hierarchy. Fails if the levels or boxes break a
    /// SAMR rule. A field whose arrays fail their checks does not fail the build: it is left
    /// out and kept with its error ([`Hierarchy::rejected_fields`], [`Hierarchy::field`]), so
    /// that the other fields stay usable.
    pub fn build(self) -> Result<Arc<Hierarchy>, Error> {
        let HierarchyBuilder {
            origin,
            levels: level_inputs,
            fields: field_inputs,
            remote: remote_inputs,
        } = self;
        let bad = |m: String| Err(Error::InvalidHierarchy(m));
        if level_inputs.is_empty() {
            return bad("empty hierarchy: no levels".into());
        }
        if origin.iter().any(|v| !v.is_finite()) {
            return bad(format!("non-finite origin {origin:?}"));
        }
        let mut levels = Vec::with_capacity(level_inputs.len());
        let mut patches = Vec::new();
        for (l, ((spacing, ratio), boxes)) in level_inputs.into_iter().enumerate() {
            if spacing.iter().any(|h| !h.is_finite() || *h <= 0.0) {
                return bad(format!(
                    "level {l}: spacing {spacing:?} is not finite and positive"
                ));
            }
            if ratio.iter().any(|r| *r < 1) {
                return bad(format!(
                    "level {l}: refinement ratio {ratio:?} must be ≥ 1 on every axis"
                ));
            }
            if l > 0 {
                let hc: [f64; 3] = levels
                    .last()
                    .map(|lv: &Level| lv.spacing)
                    .unwrap_or(spacing);
                for a in 0..3 {
                    let expect = hc[a] / ratio[a] as f64;
                    if ((spacing[a] - expect) / expect).abs() > 1e-4 {
                        return bad(format!(
                            "level {l}: spacing {} on axis {a} is inconsistent with ratio {} \
                             (level {} spacing {} / ratio = {expect})",
                            spacing[a],
                            ratio[a],
                            l - 1,
                            hc[a]
                        ));
                    }
                }
            }
            // Files round spacings (VTK .vthb keeps 6 digits); deriving h_l = h_{l-1}/r from the
            // validated input keeps coarse and fine faces exactly on top of each other.
            let spacing = match levels.last() {
                Some(c) => [0, 1, 2].map(|a| c.spacing[a] / ratio[a] as f64),
                None => spacing,
            };
            if boxes.is_empty() {
                return bad(format!("level {l} has no patches"));
            }
            let mut ids = Vec::with_capacity(boxes.len());
            for (m, b) in boxes.into_iter().enumerate() {
                if b.is_empty() {
                    return bad(format!("level {l}, patch {m}: empty box {b}"));
                }
                ids.push(patches.len());
                patches.push(Patch {
                    level: l,
                    index_in_level: m,
                    cells: b,
                });
            }
            levels.push(Level {
                spacing,
                ratio,
                patches: ids,
            });
        }
        check_lattice(&levels, &patches)?;
        let nesting = Nesting::derive(&levels, &patches)?;
        let mut remote = vec![Remote::Local; patches.len()];
        for (l, m, with_samples) in remote_inputs {
            match levels.get(l).and_then(|lv| lv.patches.get(m)) {
                Some(&id) => {
                    remote[id] = if with_samples {
                        Remote::Halo
                    } else {
                        Remote::Empty
                    }
                }
                None => return bad(format!("remote patch {m} of level {l} does not exist")),
            }
        }
        let (mut fields, mut rejected) = (Vec::new(), Vec::new());
        for f in field_inputs {
            let name = f.name.clone();
            match strip_field(f, &levels, &patches) {
                Ok(f) => fields.push(f),
                Err(e) => rejected.push((name, e)),
            }
        }
        Ok(Arc::new(Hierarchy {
            origin,
            levels,
            patches,
            fields,
            rejected,
            nesting,
            remote,
        }))
    }
}

/// Largest magnitude of a vertex coordinate on the finest level's lattice: the index
/// arithmetic (refining, scaling to the finest level, extents, cell counts of a patch) stays
/// far from `i64` overflow, and lattice coordinates are exact as `f64`.
pub const MAX_LATTICE_COORD: i64 = 1 << 52;

/// Checks that every patch, refined to the finest level, has its vertex coordinates within
/// ±[`MAX_LATTICE_COORD`] (so that the ratios' products fit as well), and that its cells and
/// vertices can be counted in 64 bits: hostile boxes and ratios fail here instead of
/// overflowing later.
fn check_lattice(levels: &[Level], patches: &[Patch]) -> Result<(), Error> {
    let finest = levels.len() - 1;
    for p in patches {
        let mut scale = [1i64; 3];
        let mut fits = true;
        for lv in &levels[p.level + 1..=finest] {
            for (s, r) in scale.iter_mut().zip(lv.ratio) {
                match s.checked_mul(r) {
                    Some(v) if v <= MAX_LATTICE_COORD => *s = v,
                    _ => fits = false,
                }
            }
        }
        let b = p.cells;
        fits =
            fits && (0..3).all(|a| {
                let lo = b.lo[a].checked_mul(scale[a]);
                let hi = b.hi[a].checked_add(1).and_then(|h| h.checked_mul(scale[a]));
                matches!((lo, hi), (Some(lo), Some(hi))
                    if lo.abs() <= MAX_LATTICE_COORD && hi.abs() <= MAX_LATTICE_COORD)
            }) && b.checked_count(true).is_some_and(|n| n <= i64::MAX as u64);
        if !fits {
            return Err(Error::InvalidHierarchy(format!(
                "level {}, patch {}: box {b} scaled by the refinement ratios to the finest \
                 level {finest} leaves the index range ±2^52 (or has too many cells)",
                p.level, p.index_in_level
            )));
        }
    }
    Ok(())
}

/// Checks a field's arrays against the patch boxes and crops ghost layers away.
fn strip_field(f: FieldInput, levels: &[Level], patches: &[Patch]) -> Result<Field, Error> {
    let FieldInput {
        name,
        centering,
        canonical,
        mut data,
    } = f;
    let mut out = Vec::with_capacity(patches.len());
    for (l, lv) in levels.iter().enumerate() {
        for (m, &pid) in lv.patches.iter().enumerate() {
            let cells = patches[pid].cells;
            let slot = data
                .get_mut(l)
                .and_then(|v| v.get_mut(m))
                .and_then(Option::take);
            let Some((data_box, samples)) = slot else {
                return Err(Error::InvalidField(format!(
                    "field '{name}': level {l}, patch {m} has no samples"
                )));
            };
            if !data_box.contains_box(&cells) {
                return Err(Error::InvalidField(format!(
                    "field '{name}': level {l}, patch {m}: samples span {data_box}, which does \
                     not contain the patch box {cells}"
                )));
            }
            let keep_box = cells;
            let Some(want) = data_box.checked_count(centering == Centering::Vertex) else {
                return Err(Error::InvalidField(format!(
                    "field '{name}': level {l}, patch {m}: samples span {data_box}, whose \
                     size does not fit in 64 bits"
                )));
            };
            if samples.len() as u64 != want {
                return Err(Error::InvalidField(format!(
                    "field '{name}': level {l}, patch {m}: array length {} ≠ {} {} of box {data_box}",
                    samples.len(),
                    want,
                    match centering {
                        Centering::Cell => "cells",
                        Centering::Vertex => "vertices",
                    }
                )));
            }
            if let Some(i) = samples.first_non_finite() {
                return Err(Error::InvalidField(format!(
                    "field '{name}': level {l}, patch {m}: sample {i} is not finite"
                )));
            }
            let samples = if data_box == keep_box {
                samples
            } else {
                samples.crop(centering, &data_box, &keep_box)
            };
            out.push(samples);
        }
    }
    Ok(Field {
        name,
        centering,
        data: out,
        canonical,
    })
}
