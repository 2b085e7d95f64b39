//! Isosurfaces of SAMR fields on the leaf cells of the kd decomposition (thesis 3.3.2, 5.4.3).
//!
//! The requirements of 3.3.2 drive the design: the approximating surface must be C0 for a
//! continuous interpolant (no cracks at level boundaries), topologically consistent with the
//! interpolant's level set, invariant under `f → −f, iso → −iso`, and — for shading — free of
//! T-vertices (5.4.3.3). Three paths:
//!
//! * Cell data, [`IsoMode::Faces`]: nearest-neighbour interpolation, the surface made of cell
//!   faces between cells below and above the isovalue (5.4.3.1, Fig. 5.10), see `faces`.
//! * Vertex data (any mode): the C0 trilinear interpolant, contoured by marching cubes with
//!   the asymptotic decider on the regular leaf cells and by a conforming split into pyramids
//!   and tetrahedra of the cells at level boundaries (5.4.3.2–5.4.3.3, Fig. 5.11–5.14), see
//!   `trilinear` (with its steps in `trilinear/`), `polyhedra`, `reduce`, `geometry` and
//!   `triangulator`.
//! * Cell data, [`IsoMode::Smooth`]: the cell data resampled to the vertices
//!   ([`crate::interp::cell_to_vertex`], 5.3.0.2) and contoured like vertex data.
//!
//! All positions are exact integers on the finest lattice (doubled, so centres are integral)
//! until the very end, so the surface is welded exactly: away from the domain boundary every
//! edge is used by exactly two triangles, once in each direction (for [`IsoMode::Faces`]
//! except at discrete saddles, where four faces share one cell edge — the nearest-neighbour
//! level set itself is not a manifold there; those edges are used twice in each direction).
//!
//! Work: the leaf blocks are cut into fixed work units that run in parallel and are welded in
//! unit order (identical output for any thread count). A block is skipped when no isovalue
//! lies within the value range of it and the blocks touching it, which bounds every value its
//! cells can use (most blocks, for the thin surfaces of AMR data); inside a block, a work unit
//! away from the block's faces is skipped by the value ranges of the 8³ macro-cells around it
//! (`model::ranges`, the raycaster's empty-space ranges), since its cells read only samples of
//! its own patch within one cell of it. What does not depend on the isovalue — those ranges, the units' vertex tables, the split cells' face pieces — a
//! [`ContourCache`] keeps for callers that contour the same data again (a moving isovalue).
//!
//! Orientation, all paths: a triangle is counter-clockwise seen from the side where the field
//! is larger, i.e. its right-hand normal points from values `< iso` towards values `≥ iso`
//! (along the gradient). A sample equal to the isovalue counts as above; for vertex data the
//! surface then passes next to that sample, a millionth of an edge on the side of its
//! neighbours below (the surface of the value lowered by an infinitesimal), so that it stays
//! a manifold even where the sample is a saddle and the level set itself pinches
//! (`polyhedra::crossing`).
//!
//! Topological consistency (3.3.2) holds for the trilinear path: every cell face carries the
//! isolines of the bilinear interpolant on it, ambiguous faces resolved by the asymptotic
//! decider, whichever cell — cube or pyramid — contours it (`polyhedra`).
//!
//! Triangle reduction (5.4.3.3 uses compact cubes, Fig. 5.15 right; [`contour_with_progress`]'s
//! `reduce`), trilinear path only: the surface inside a split cell is re-triangulated over its
//! boundary on the cell's faces, without the points on the edges to the cell's centre. Across
//! cells (compact cubes proper): the cells of a work unit go in aligned groups of 4³ cells
//! (from the unit's low corner, so the groups do not depend on the thread count, and inside
//! one kd block), and where a group cannot merge, in its 2³ subgroups; a group has the
//! surface of each isovalue re-triangulated over its
//! points on the group's outer faces, dropping the points on the faces and edges inside the
//! group (used by its cells only: a finer leaf touching a split cell of the group lies
//! outside it, so the points it shares are on the group's faces), where that is safe: the
//! surface in the group is one piece, a disc (one boundary cycle, Euler characteristic 1),
//! no new edge lies in a face plane of the group (a neighbour may draw it),
//! no new triangle folds against the summed gradient or lacks an area, and every crossing
//! dropped in the group — a point of the trilinear isosurface — lies within a tenth of the
//! level's cell spacing of the new triangles; otherwise the group keeps its triangles. The
//! neighbours see the same points and segments on the shared faces, so the welding and the
//! invariants above hold as before. A plane loses about half of its marching cubes
//! triangles; curved surfaces merge less, as the distance bound allows. Not done: any
//! reduction of the cell-face surfaces ([`IsoMode::Faces`] on cell data).

mod faces;
mod geometry;
mod lattice;
mod mesh;
mod polyhedra;
mod reduce;
mod triangulator;
mod trilinear;

use rayon::prelude::*;

use crate::decompose::{Block, FinestLattice, KdTree};
use crate::interp::canonical::vertex_box;
use crate::interp::cell_to_vertex;
use crate::model::ranges::MacroRanges;
use crate::model::{Centering, Hierarchy, IndexBox, Samples};
use crate::Error;
use lattice::{neighbourhood_ranges, Leaves, Loc};
use mesh::{GlobalMesh, LocalMesh};
use std::collections::HashMap;
use std::sync::{Arc, Weak};

/// A welded triangle mesh of one or more isosurfaces.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IsoMesh {
    pub points: Vec<[f64; 3]>,
    /// Counter-clockwise seen from the side where the field is larger (module docs).
    pub triangles: Vec<[u32; 3]>,
    /// Unit normal per point, pointing towards larger values: for vertex data the mean of the
    /// gradients of the tetrahedra around it, for [`IsoMode::Faces`] the mean of the face
    /// normals; where that mean cancels, the mean of the triangles' area vectors.
    pub normals: Vec<[f32; 3]>,
    /// The isovalue each point belongs to (the surfaces of several isovalues are not welded
    /// to each other; points come grouped by isovalue, in the order given).
    pub values: Vec<f64>,
    /// Level of the leaf cell each triangle was made in.
    pub level: Vec<u32>,
}

/// How cell data is contoured; vertex data always takes the trilinear path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IsoMode {
    /// Nearest-neighbour: the cell faces between cells below and above the value (5.4.3.1).
    Faces,
    /// Resampled to the vertices (5.3.0.2), then trilinear like vertex data.
    Smooth,
}

/// One contour to compute: the isosurfaces of `field` for every value in `isovalues`, cell
/// data taken by `mode`, on the leaf cells of the kd tree cut at `max_level` (clamped to the
/// finest level), with the triangle reduction if `reduce` (see [`contour_with_progress`]).
#[derive(Clone, Copy, Debug)]
pub struct IsoRequest<'a> {
    pub field: &'a str,
    pub isovalues: &'a [f64],
    pub mode: IsoMode,
    pub max_level: usize,
    pub reduce: bool,
}

/// The isosurfaces of `field` for every value in `isovalues` on the leaf cells of the kd
/// tree cut at `max_level` (clamped to the finest level). See the module docs for the paths.
///
/// Fails for an unknown field or a non-finite isovalue. Parallel over fixed work units, so the
/// result is identical for any number of threads.
pub fn contour(
    kd: &KdTree,
    field: &str,
    isovalues: &[f64],
    mode: IsoMode,
    max_level: usize,
) -> Result<IsoMesh, Error> {
    contour_with_progress(kd, field, isovalues, mode, max_level, true, &mut |_| true)
}

/// [`contour`] with progress reports and the triangle reduction switchable: `progress(fraction
/// done)` is called on the calling thread between parallel chunks; returning `false` stops
/// the work with [`Error::Aborted`]. `reduce` re-triangulates the split cells of the
/// trilinear path without their interior points and merges the surface across groups of
/// regular cells (module docs; no effect on cell faces); `false` gives the surface of the
/// single cells.
pub fn contour_with_progress(
    kd: &KdTree,
    field: &str,
    isovalues: &[f64],
    mode: IsoMode,
    max_level: usize,
    reduce: bool,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<IsoMesh, Error> {
    let req = IsoRequest {
        field,
        isovalues,
        mode,
        max_level,
        reduce,
    };
    ContourCache::once().contour(kd, &req, progress)
}

fn sample_bytes(d: &Samples) -> usize {
    match d {
        Samples::F32(v) => 4 * v.len(),
        Samples::F64(v) => 8 * v.len(),
    }
}

/// What the isosurfaces of one hierarchy share across isovalues, per field and maximal level:
/// the leaf blocks with the value range of each and of its neighbourhood, which tell the
/// blocks no surface can cross (finding them reads every sample, about a tenth of a Faces
/// contour), and for vertex data the vertex tables of the work units contoured so far (their
/// values and the octants holding finer leaves, and the isovalue-independent parts of its
/// split cells: together about a quarter of a trilinear unit's work), kept up to a quarter
/// of the field's sample bytes plus 16 MiB. A caller contouring the same data
/// repeatedly, as ParaView does while the isovalue moves, keeps a cache and contours through
/// it. The surface is the same either way.
/// A cache used with another hierarchy drops what it holds. Cell data in
/// [`IsoMode::Smooth`] is resampled on every call, and its ranges are not kept: a caller that
/// contours it repeatedly keeps the resampling ([`crate::interp::cell_to_vertex`]) instead,
/// and contours that (vertex data) through a cache of its own.
pub struct ContourCache {
    hierarchy: Weak<Hierarchy>,
    tree: usize,
    ranges: HashMap<(String, usize), Ranges>,
    /// Whether to keep the trilinear path's unit vertices (not for a single contour).
    keep_units: bool,
    /// Whether to skip work units inside blocks by their macro-cell ranges (off only to
    /// check that it changes nothing).
    skip_units: bool,
}

impl Default for ContourCache {
    fn default() -> Self {
        ContourCache {
            hierarchy: Weak::new(),
            tree: 0,
            ranges: HashMap::new(),
            keep_units: true,
            skip_units: true,
        }
    }
}

/// The leaf blocks of a field and maximal level, with their neighbourhood value ranges, and
/// the vertices of the trilinear path's work units met so far (by block and unit corner),
/// kept while they take no more bytes than the budget.
struct Ranges {
    leaves: Leaves,
    near: Vec<(f64, f64)>,
    /// Per patch, the value ranges of its macro-cells (the samples a unit's cells read).
    macro_ranges: Vec<MacroRanges>,
    /// Skip units by them, and how many units that skipped (last contour).
    skip_units: bool,
    skipped_units: usize,
    units: HashMap<(usize, [i64; 3]), trilinear::UnitVertices>,
    unit_bytes: usize,
    unit_budget: usize,
}

impl ContourCache {
    /// A cache for one contour: nothing kept beyond what the call needs.
    fn once() -> Self {
        ContourCache {
            keep_units: false,
            ..Default::default()
        }
    }

    /// [`contour_with_progress`], with the block ranges kept in the cache.
    pub fn contour(
        &mut self,
        kd: &KdTree,
        req: &IsoRequest,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<IsoMesh, Error> {
        let &IsoRequest {
            field,
            isovalues,
            mode,
            max_level,
            reduce,
        } = req;
        let h = kd.hierarchy();
        let f = h.field(field)?;
        if let Some(v) = isovalues.iter().find(|v| !v.is_finite()) {
            return Err(Error::InvalidArgument(format!(
                "isovalue {v} is not finite"
            )));
        }
        let max_level = max_level.min(h.finest_level());
        match (f.centering, mode) {
            (Centering::Cell, IsoMode::Faces) => {
                let job = faces::Faces {
                    h,
                    field: f,
                    isos: isovalues,
                    pos: FinestLattice::of(kd),
                    kd,
                    max_level,
                };
                drive(
                    kd,
                    max_level,
                    self.ranges(kd, field, max_level)?,
                    isovalues,
                    progress,
                    |loc, sc: &mut faces::Scratch, u, out| {
                        job.unit(loc, u.block, u.cells, sc, out);
                        None
                    },
                )
            }
            (Centering::Vertex, _) => {
                let ranges = self.ranges(kd, field, max_level)?;
                vertex_path(kd, ranges, field, isovalues, max_level, reduce, progress)
            }
            (Centering::Cell, IsoMode::Smooth) => {
                let hv = cell_to_vertex(kd, field)?;
                let kdv = kd.shared_with(&hv)?;
                if !progress(0.0) {
                    return Err(Error::Aborted);
                }
                let mut fresh = ContourCache {
                    skip_units: self.skip_units,
                    ..ContourCache::once()
                };
                let ranges = fresh.ranges(&kdv, field, max_level)?;
                vertex_path(&kdv, ranges, field, isovalues, max_level, reduce, progress)
            }
        }
    }

    /// The ranges of `field` (cut at `max_level`), computed on first use.
    fn ranges(&mut self, kd: &KdTree, field: &str, max_level: usize) -> Result<&mut Ranges, Error> {
        let h = kd.hierarchy();
        // The leaves name kd nodes: same hierarchy, and the same tree.
        let tree = kd.nodes().as_ptr() as usize;
        if !Weak::ptr_eq(&self.hierarchy, &Arc::downgrade(h)) || self.tree != tree {
            self.ranges.clear();
            self.hierarchy = Arc::downgrade(h);
            self.tree = tree;
        }
        let f = h.field(field)?;
        let keep_units = self.keep_units;
        let skip_units = self.skip_units;
        Ok(self
            .ranges
            .entry((field.to_string(), max_level))
            .or_insert_with(|| {
                let vertices = f.centering == Centering::Vertex;
                let leaves = Leaves::new(kd, max_level, &|b| {
                    sample_range(
                        &f.data[b.patch],
                        &h.patch(b.patch).cells,
                        &b.cells,
                        vertices,
                    )
                });
                let near = neighbourhood_ranges(kd, max_level, &leaves);
                let macro_ranges = (0..h.num_patches())
                    .into_par_iter()
                    .map(|p| MacroRanges::of_samples(h, f, p))
                    .collect();
                // A quarter of the field's sample bytes (issue 18: acceleration structures
                // within 0.3× the array; the units beyond it are contoured afresh), and a few
                // MiB for small data (whose split cells' parts outweigh its samples).
                let unit_budget = if keep_units {
                    f.data.iter().map(sample_bytes).sum::<usize>() / 4 + (16 << 20)
                } else {
                    0
                };
                Ranges {
                    leaves,
                    near,
                    macro_ranges,
                    skip_units,
                    skipped_units: 0,
                    units: HashMap::new(),
                    unit_bytes: 0,
                    unit_budget,
                }
            }))
    }
}

fn vertex_path(
    kd: &KdTree,
    ranges: &mut Ranges,
    field: &str,
    isovalues: &[f64],
    max_level: usize,
    reduce: bool,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<IsoMesh, Error> {
    let h = kd.hierarchy();
    let f = h.field(field)?;
    let job = trilinear::Trilinear {
        h,
        field: f,
        isos: isovalues,
        pos: FinestLattice::of(kd),
        reduce,
        max_level,
    };
    drive(
        kd,
        max_level,
        ranges,
        isovalues,
        progress,
        |loc, sc: &mut trilinear::Scratch, u, out| job.unit(loc, u, sc, out),
    )
}

/// Smallest and largest sample of the cells (or, with `vertices`, the cell vertices) of
/// `part` in a patch with box `patch`, row by row over the patch's array.
fn sample_range(data: &Samples, patch: &IndexBox, part: &IndexBox, vertices: bool) -> (f64, f64) {
    let (whole, part) = if vertices {
        (vertex_box(patch), vertex_box(part))
    } else {
        (*patch, *part)
    };
    match data {
        Samples::F32(d) => rows_range(d, &whole, &part),
        Samples::F64(d) => rows_range(d, &whole, &part),
    }
}

fn rows_range<T: Copy + Into<f64>>(d: &[T], whole: &IndexBox, part: &IndexBox) -> (f64, f64) {
    let n = part.extent(0) as usize;
    let mut r = (f64::INFINITY, f64::NEG_INFINITY);
    for z in part.lo[2]..=part.hi[2] {
        for y in part.lo[1]..=part.hi[1] {
            let i = whole.linear_index([part.lo[0], y, z]);
            r = d[i..i + n].iter().fold(r, |(a, b), &v| {
                let v: f64 = v.into();
                (a.min(v), b.max(v))
            });
        }
    }
    r
}

/// Cells per work unit: enough to amortise the per-unit weld map, small enough to balance.
const UNIT_CELLS: u64 = 4096;
/// Progress reports (and abort checks) per run, at most.
const CHUNKS: u64 = 32;
/// Cells per progress chunk, at least: each chunk is a parallel call that wakes the threads and
/// waits for them (some 10 µs), which small data would otherwise pay 32 times for reports
/// nobody sees.
const MIN_CHUNK_CELLS: u64 = 1 << 16;

/// One work unit handed to a job by [`drive`]: the cells `cells` of leaf block `block`, the
/// vertices an earlier contour kept for it, and whether to keep this contour's.
struct Unit<'a> {
    block: &'a Block,
    cells: &'a IndexBox,
    kept: Option<&'a trilinear::UnitVertices>,
    keep: bool,
}

/// Cuts the leaf blocks into work units (halving the longest axis, a fixed rule), runs `work`
/// on them in parallel chunks, and welds the unit meshes in unit order.
fn drive<S, W>(
    kd: &KdTree,
    max_level: usize,
    ranges: &mut Ranges,
    isovalues: &[f64],
    progress: &mut dyn FnMut(f64) -> bool,
    work: W,
) -> Result<IsoMesh, Error>
where
    S: Default,
    W: Fn(&mut Loc, &mut S, &Unit, &mut [LocalMesh]) -> Option<trilinear::UnitVertices> + Sync,
{
    // (index of the block in the leaves, block, unit)
    let mut units: Vec<(usize, Block, IndexBox)> = Vec::new();
    let crosses = |lo: f64, hi: f64| isovalues.iter().any(|&iso| lo < iso && iso <= hi);
    ranges.skipped_units = 0;
    for (bi, (&b, &(lo, hi))) in ranges.leaves.blocks.iter().zip(&ranges.near).enumerate() {
        // Every value the block's cells use lies in [lo, hi]: nothing crosses an isovalue
        // outside it (v ≥ iso for all, or v < iso for all). A remote block's surface is
        // another process' output (crate::distribute).
        if !crosses(lo, hi) || !kd.hierarchy().is_local(b.patch) {
            continue;
        }
        let mut stack = vec![b.cells];
        while let Some(bx) = stack.pop() {
            if bx.num_cells() <= UNIT_CELLS {
                // A unit off the block's faces has no finer leaf, other block or dangling
                // vertex next to it: its cells (faces to their neighbours, canonical vertex
                // values, groups of the reduction) read samples of its own patch only, within
                // one cell of the unit, all inside the macro-cells around it.
                let inside = (0..3).all(|a| b.cells.lo[a] < bx.lo[a] && bx.hi[a] < b.cells.hi[a]);
                if inside && ranges.skip_units {
                    if let Some(m) = ranges.macro_ranges.get(b.patch) {
                        let plo = kd.hierarchy().patch(b.patch).cells.lo;
                        let r = m.box_range(
                            [0, 1, 2].map(|a| bx.lo[a] - 1 - plo[a]),
                            [0, 1, 2].map(|a| bx.hi[a] + 1 - plo[a]),
                        );
                        if r.is_empty() || !crosses(r.min, r.max) {
                            ranges.skipped_units += 1;
                            continue;
                        }
                    }
                }
                units.push((bi, b, bx));
                continue;
            }
            let a = (0..3).max_by_key(|&a| (bx.extent(a), 2 - a)).unwrap_or(0);
            let mid = bx.lo[a] + bx.extent(a) / 2;
            let (mut lo, mut hi) = (bx, bx);
            lo.hi[a] = mid - 1;
            hi.lo[a] = mid;
            stack.push(hi);
            stack.push(lo);
        }
    }
    let total: u64 = units.iter().map(|u| u.2.num_cells()).sum::<u64>().max(1);
    let per_chunk = total.div_ceil(CHUNKS).max(MIN_CHUNK_CELLS);
    // A chunk also holds a few units per thread: one unit per chunk (small data, whose units
    // are bigger than a 1/CHUNKS share) would run the threads one at a time. Chunks only pace
    // the progress reports; the units and their welding order fix the output.
    let min_units = 16 * rayon::current_num_threads();
    let mut global: Vec<GlobalMesh> = isovalues.iter().map(|_| GlobalMesh::default()).collect();
    let (mut start, mut done) = (0usize, 0u64);
    while start < units.len() {
        let mut end = start;
        let mut cells = 0;
        while end < units.len() && (cells < per_chunk || end - start < min_units) {
            cells += units[end].2.num_cells();
            end += 1;
        }
        let keep = ranges.unit_bytes < ranges.unit_budget;
        let kept = &ranges.units;
        let outs: Vec<(Vec<LocalMesh>, Option<trilinear::UnitVertices>)> = units[start..end]
            .par_iter()
            // Locator and scratch per thread: caches only, the result of a unit does not
            // depend on what ran before it on the same thread.
            .map_init(
                || (Loc::new(kd, max_level), S::default()),
                |(loc, sc), (bi, b, sub)| {
                    let mut out: Vec<LocalMesh> =
                        isovalues.iter().map(|_| LocalMesh::default()).collect();
                    let unit = Unit {
                        block: b,
                        cells: sub,
                        kept: kept.get(&(*bi, sub.lo)),
                        keep,
                    };
                    let new = work(loc, sc, &unit, &mut out);
                    (out, new)
                },
            )
            .collect();
        for ((unit, new), (bi, b, sub)) in outs.into_iter().zip(&units[start..end]) {
            if let Some(v) = new.filter(|_| ranges.unit_bytes < ranges.unit_budget) {
                ranges.unit_bytes += match ranges.units.entry((*bi, sub.lo)) {
                    std::collections::hash_map::Entry::Occupied(mut e) => e.get_mut().merge(v),
                    std::collections::hash_map::Entry::Vacant(e) => e.insert(v).heap_bytes(),
                };
            }
            // The unit's box in doubled finest-lattice units, the keys' units.
            let s = kd.scale(b.level);
            let lo = [0, 1, 2].map(|a| 2 * sub.lo[a] * s[a]);
            let hi = [0, 1, 2].map(|a| 2 * (sub.hi[a] + 1) * s[a]);
            let strictly_in = |p: &[i64; 3]| (0..3).all(|a| lo[a] < p[a] && p[a] < hi[a]);
            for (g, m) in global.iter_mut().zip(unit) {
                g.append(m, |k| strictly_in(&k.a) && strictly_in(&k.b));
            }
        }
        done += cells;
        start = end;
        if !progress(done as f64 / total as f64) {
            return Err(Error::Aborted);
        }
    }
    let mut mesh = IsoMesh::default();
    let n: usize = global.iter().map(|g| g.num_points()).sum();
    if u32::try_from(n).is_err() {
        return Err(Error::InvalidArgument(format!(
            "the isosurface has {n} points, more than 32-bit indices can address"
        )));
    }
    let t: usize = global.iter().map(|g| g.num_triangles()).sum();
    mesh.points.reserve_exact(n);
    mesh.normals.reserve_exact(n);
    mesh.values.reserve_exact(n);
    mesh.triangles.reserve_exact(t);
    mesh.level.reserve_exact(t);
    for (g, &iso) in global.into_iter().zip(isovalues) {
        g.finish_into(iso, &mut mesh);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::regrid::ClusterParams;
    use crate::synthetic::{generate, test_set, SynthParams};

    /// Skipping work units by their macro-cell ranges changes no triangle: the same mesh, bit
    /// for bit, with it off, for cell faces, the smooth route and vertex data, several
    /// isovalues and level cuts, on the test hierarchies and on one with large blocks (where
    /// units lie inside blocks and are skipped).
    #[test]
    fn skipping_units_by_their_ranges_changes_no_triangle() {
        let mut hs = test_set().unwrap();
        hs.push(
            generate(&SynthParams {
                seed: 2,
                root_cells: [40, 36, 44],
                ratios: vec![[2; 3], [4; 3]],
                spheres: 2,
                cluster: ClusterParams {
                    efficiency: 0.6,
                    min_extent: 8,
                },
                band: 0.05,
            })
            .unwrap(),
        );
        let mut skipped = 0;
        let mut triangles = 0;
        for h in &hs {
            let kd = KdTree::build(h).unwrap();
            let (vmin, vmax) = h.field("cell").unwrap().range();
            let isos: Vec<f64> = [0.3, 0.55, 0.8]
                .iter()
                .map(|f| vmin + f * (vmax - vmin))
                .collect();
            for (field, mode) in [
                ("cell", IsoMode::Faces),
                ("cell", IsoMode::Smooth),
                ("vertex", IsoMode::Faces),
            ] {
                for max_level in [h.finest_level(), 1] {
                    for (reduce, isos) in [(true, &isos[..]), (false, &isos[1..2])] {
                        let req = IsoRequest {
                            field,
                            isovalues: isos,
                            mode,
                            max_level,
                            reduce,
                        };
                        let mut on = ContourCache::default();
                        let mut off = ContourCache {
                            skip_units: false,
                            ..Default::default()
                        };
                        let a = on.contour(&kd, &req, &mut |_| true).unwrap();
                        let b = off.contour(&kd, &req, &mut |_| true).unwrap();
                        assert!(a == b, "{field} {mode:?} level {max_level}: meshes differ");
                        skipped += on.ranges.values().map(|r| r.skipped_units).sum::<usize>();
                        assert!(off.ranges.values().all(|r| r.skipped_units == 0));
                        triangles += a.triangles.len();
                    }
                }
            }
        }
        println!("{skipped} units skipped, {triangles} triangles");
        assert!(skipped > 20, "{skipped} units skipped");
        assert!(triangles > 10_000, "{triangles} triangles");
    }
}
