//! Cell-centred → vertex-centred resampling (thesis 5.3.0.2, Fig. 5.5, eq. 5.1), so that
//! cell data can be interpolated C0-trilinearly instead of only nearest-neighbour.
//!
//! The dual grid of the cell centres breaks up at level boundaries, and stitching cells
//! (Weber et al.) need restricted hierarchies, so the thesis moves the data to the vertices:
//!
//! * A non-dangling vertex X gets the mean of the 8 cell samples at X + (±h/2)³ (eq. 5.1),
//!   h being the spacing of the finest level among the leaf cells around X. A stencil point
//!   that lies in a coarser leaf cell has no sample of its own; it is "obtained by trilinear
//!   interpolation on the highest resolved refinement level that contains the point". This is
//!   done literally (more precisely than taking the nearest coarse cell): trilinear
//!   interpolation on that level's dual grid, i.e. between its 8 cell centres around the
//!   point, shifted by one cell on an axis (linear extrapolation) where the natural 8 are not
//!   all on that level, and falling back to ever coarser levels (and finally to the nearest
//!   sample) where no shift fits. So linear functions are reproduced exactly at every vertex
//!   off the root boundary, also at level jumps ≥ 2.
//! * On the root boundary the stencil points outside the domain are skipped and the mean of
//!   the inside ones is taken: a first-order (constant) extrapolation, bounded by the data,
//!   for "boundary values on the root level Λ0 are generated via extrapolation".
//! * Dangling vertices get the dependent value (5.3.0.1): the trilinear — on the face
//!   bilinear — interpolant of the coarsest leaf cell around them, from the resampled values
//!   of its corners, which makes the result C0 even for plain per-patch trilinear
//!   interpolation.
//!
//! Which leaf cells count: a vertex of level l that is a corner of a leaf cell of level ≤ l
//! is classified among all leaf cells (maximal search depth = finest level), so that every
//! patch holding it stores the one value the finest-level interpolant uses. A vertex all of
//! whose surrounding cells are covered by finer levels has no leaf cell on its level; it is
//! computed "on its own level", with maximal search depth l, which is the value a coarser
//! approximation (5.2) at depth l reads.

use std::cell::RefCell;
use std::sync::Arc;

use rayon::prelude::*;

use super::canonical::{canonical, dependent_or_leaf, octant_cell, vertex_box, Around};
use crate::decompose::{Block, KdTree, Locator};
use crate::model::{Centering, Field, Hierarchy, HierarchyBuilder, IndexBox, SampleBuf, Samples};
use crate::Error;

/// Resamples cell field `field` of `kd`'s hierarchy to the vertices: a new hierarchy with the
/// same levels and patches and one f64 vertex field of the same name, complete on every patch
/// (vertices of covered cells included). Fails if there is no such field or it is not
/// cell-centred. Parallel over patches and z-planes; every vertex value is a function of the
/// vertex alone (caches only save work), so the result does not depend on the number of
/// threads.
pub fn cell_to_vertex(kd: &KdTree, field: &str) -> Result<Arc<Hierarchy>, Error> {
    let h = kd.hierarchy();
    let f = h.field(field)?;
    if f.centering != Centering::Cell {
        return Err(Error::InvalidArgument(format!(
            "field '{field}' is vertex-centred; cell_to_vertex resamples cell-centred data"
        )));
    }
    // Remote patches outside this process' halo (crate::distribute) have no values to
    // compute: no output of this process reads them. They get one shared buffer of zeros.
    let mut values: Vec<Vec<f64>> = h
        .patches()
        .iter()
        .enumerate()
        .map(|(pid, p)| match h.has_samples(pid) {
            true => vec![0.0; p.cells.num_vertices() as usize],
            false => Vec::new(),
        })
        .collect();
    let mut out: Vec<Option<&mut [f64]>> = values
        .iter_mut()
        .enumerate()
        .map(|(pid, v)| h.has_samples(pid).then_some(&mut v[..]))
        .collect();
    cell_to_vertex_into(kd, field, &mut out)?;
    drop(out);
    let zeros = h.shared_zeros();

    let mut b = HierarchyBuilder::new(h.origin());
    let mut index_in_level = vec![0usize; h.num_patches()];
    for (l, lv) in h.levels().iter().enumerate() {
        b.add_level(lv.spacing, lv.ratio);
        for &pid in &lv.patches {
            index_in_level[pid] = b.add_patch(l, h.patch(pid).cells)?;
        }
    }
    b.remote_as(h);
    let fid = b.add_field(&f.name, Centering::Vertex);
    b.mark_canonical(fid);
    for (pid, v) in values.into_iter().enumerate() {
        let p = h.patch(pid);
        let v = match h.has_samples(pid) {
            true => Samples::from_f64(v),
            false => {
                let n = p.cells.num_vertices() as usize;
                Samples::F64(SampleBuf::shared(zeros.clone(), n))
            }
        };
        b.set_samples(fid, p.level, index_in_level[pid], p.cells, v)?;
    }
    b.build()
}

/// [`cell_to_vertex`]'s values written into `out[p]` (patch p's vertices, x fastest), so that
/// a caller with its own arrays (the VTK filter's output) holds no second copy (issue 18).
/// `out` has one entry per patch; a patch with samples but no buffer (another process'
/// patch in this one's halo) is computed into scratch, as its values feed its finer
/// neighbours'; a buffer of a patch without samples is left as it is, and such a patch reads
/// as zeros. Fails as [`cell_to_vertex`] does, or if `out` or a buffer has the wrong length.
pub fn cell_to_vertex_into(
    kd: &KdTree,
    field: &str,
    out: &mut [Option<&mut [f64]>],
) -> Result<(), Error> {
    let h = kd.hierarchy();
    let f = h.field(field)?;
    if f.centering != Centering::Cell {
        return Err(Error::InvalidArgument(format!(
            "field '{field}' is vertex-centred; cell_to_vertex resamples cell-centred data"
        )));
    }
    if out.len() != h.num_patches() {
        return Err(Error::InvalidArgument(format!(
            "{} output buffers for {} patches",
            out.len(),
            h.num_patches()
        )));
    }
    for (pid, buf) in out.iter().enumerate() {
        let n = h.patch(pid).cells.num_vertices() as usize;
        if let Some(b) = buf.as_deref().filter(|b| b.len() != n) {
            return Err(Error::InvalidArgument(format!(
                "patch {pid}: an output buffer of {} values for {n} vertices",
                b.len()
            )));
        }
    }
    let rs = Resampler {
        kd,
        field: f,
        finest: h.finest_level(),
    };
    let mut scratch: Vec<Vec<f64>> = vec![Vec::new(); h.num_patches()];
    // What the patches without samples read as (a remote patch outside the halo): zeros, as
    // its samples are; only vertices that no output of this process uses read them.
    let zeros = h.shared_zeros();
    // Level by level, coarse first: the dependent value of a dangling vertex (5.3.0.1) is
    // interpolated from the corners of a strictly coarser leaf cell, whose resampled values are
    // then complete and are read instead of being classified again for every vertex on that
    // cell's faces and edges. Patch ids run in level order, so the coarser levels' values are
    // the buffers before the level's first patch.
    for lv in h.levels() {
        let first = lv.patches.first().copied().unwrap_or(0);
        let end = first + lv.patches.len();
        let (coarser, rest) = out.split_at_mut(first);
        let (coarser_scratch, rest_scratch) = scratch.split_at_mut(first);
        let done: Vec<&[f64]> = coarser
            .iter()
            .zip(coarser_scratch.iter())
            .enumerate()
            .map(|(pid, (o, s))| match (o.as_deref(), h.has_samples(pid)) {
                (Some(b), _) => b,
                (None, true) => s,
                (None, false) => &zeros[..h.patch(pid).cells.num_vertices() as usize],
            })
            .collect();
        rest[..end - first]
            .par_iter_mut()
            .zip(rest_scratch[..end - first].par_iter_mut())
            .enumerate()
            .for_each(|(k, (o, s))| {
                let pid = first + k;
                if !h.has_samples(pid) {
                    return;
                }
                let target: &mut [f64] = match o {
                    Some(b) => b,
                    None => {
                        *s = vec![0.0; h.patch(pid).cells.num_vertices() as usize];
                        s
                    }
                };
                rs.patch_values(pid, &done, target);
            });
    }
    Ok(())
}

/// A cell of a patch or of the ring around it, as the vertices of the patch see it.
#[derive(Clone, Copy)]
enum RingCell {
    /// A leaf cell of the patch's level, with its sample.
    Leaf(f64),
    /// Outside the domain.
    Outside,
    /// Covered by a finer level, or in a leaf of another level.
    Other,
}

struct Resampler<'a> {
    kd: &'a KdTree,
    field: &'a Field,
    finest: usize,
}

/// Point location state of one worker (speed only: the answers are those of
/// [`KdTree::locate_cell`]).
struct Scratch<'a> {
    /// Search depth `finest`: classification among all leaf cells.
    all: Locator<'a>,
    /// Search depth = the patch's level: vertices without a leaf cell on their level.
    own: Locator<'a>,
    /// One locator per level m, telling whether a level-m cell exists and in which patch
    /// (dual-grid interpolation). In a cell so that the `Fn` leaf rule of
    /// [`canonical`] can use it; it is never borrowed twice.
    levels: RefCell<Vec<Locator<'a>>>,
}

impl Resampler<'_> {
    #[inline]
    fn cell_sample(&self, patch: usize, c: [i64; 3]) -> f64 {
        let cells = self.kd.hierarchy().patch(patch).cells;
        self.field.data[patch].get(cells.linear_index(c))
    }

    /// All vertex values of patch `pid`, x fastest. A vertex whose 8 cells all lie in the
    /// patch and are all leaves or all covered has them on the patch's level (not dangling,
    /// and the finest leaf level around it is the patch's, or it is only read at the patch's
    /// own depth), so eq. 5.1 applies with the patch's own cells and no classification is
    /// needed: the average in octant order, the same sum the general path forms. Vertices
    /// between two kd blocks of the patch (a split inside it) qualify too. So does a vertex on
    /// the patch boundary whose 8 cells are all leaf cells of the patch's level, its own or a
    /// sibling's (not dangling either, and that level is the finest around): the cells around
    /// the patch are located once per patch, not once per vertex and octant. `done` holds the
    /// values of all patches of coarser levels.
    fn patch_values(&self, pid: usize, done: &[&[f64]], out: &mut [f64]) {
        let h = self.kd.hierarchy();
        let p = h.patch(pid);
        let (l, cells) = (p.level, p.cells);
        let vb = vertex_box(&cells);
        let covered = h.covered_mask(pid);
        // Offsets of the 8 cells around a vertex from the lowest one, in octant order, in the
        // patch's cell array (x fastest) and in the ring array `leaves` below.
        let octant_offsets = |b: &IndexBox| {
            let s = b.shape();
            let (nx, nxy) = (s[0] as usize, (s[0] * s[1]) as usize);
            std::array::from_fn::<usize, 8, _>(|oct| {
                (oct & 1) + ((oct >> 1) & 1) * nx + ((oct >> 2) & 1) * nxy
            })
        };
        let in_patch = octant_offsets(&cells);
        let data = &self.field.data[pid];
        // The mean of eq. 5.1 over the patch's own 8 cells around vertex v, if v is inside the
        // patch and those cells are all leaves or all covered (the same sum, in octant order,
        // as the general path forms).
        let uniform = |v: [i64; 3]| {
            if (0..3).any(|a| v[a] <= cells.lo[a] || v[a] > cells.hi[a]) {
                return None;
            }
            let base = cells.linear_index(octant_cell(v, 0));
            let first = covered[base];
            if in_patch[1..].iter().any(|&o| covered[base + o] != first) {
                return None;
            }
            let mut sum = 0.0;
            for &o in &in_patch {
                sum += data.get(base + o);
            }
            Some(sum / 8.0)
        };
        // The patch's cells and the ring of cells around it: the sample of each that is a
        // leaf cell of level l, or that it lies outside the domain, or in neither case that it
        // is covered or in a leaf of another level. A located level-l leaf block holds whole
        // level-l cells, so the cell is a leaf for every vertex it touches.
        let grown = IndexBox::new(cells.lo.map(|x| x - 1), cells.hi.map(|x| x + 1));
        let s = self.kd.scale(l);
        let mut loc = Locator::new(self.kd, self.finest);
        let leaves: Vec<RingCell> = grown
            .cells()
            .map(|c| {
                if cells.contains_cell(c) {
                    let i = cells.linear_index(c);
                    if covered[i] {
                        RingCell::Other
                    } else {
                        RingCell::Leaf(self.field.data[pid].get(i))
                    }
                } else {
                    match loc.locate([0, 1, 2].map(|a| c[a] * s[a])) {
                        None => RingCell::Outside,
                        Some(b) if b.level == l && b.cells.contains_cell(c) => {
                            RingCell::Leaf(self.cell_sample(b.patch, c))
                        }
                        Some(_) => RingCell::Other,
                    }
                }
            })
            .collect();
        let in_ring = octant_offsets(&grown);
        // Eq. 5.1 where every cell around v inside the domain is a level-l leaf: their mean,
        // in octant order (on the root boundary the ones outside are skipped, as the general
        // path does).
        let same_level = |v: [i64; 3]| {
            let base = grown.linear_index(octant_cell(v, 0));
            let (mut sum, mut n) = (0.0, 0u32);
            for &o in &in_ring {
                match leaves[base + o] {
                    RingCell::Leaf(x) => {
                        sum += x;
                        n += 1;
                    }
                    RingCell::Outside => {}
                    RingCell::Other => return None,
                }
            }
            (n > 0).then(|| sum / f64::from(n))
        };
        let shape = vb.shape();
        let plane = (shape[0] * shape[1]) as usize;
        out.par_chunks_mut(plane.max(1)).enumerate().for_each_init(
            || Scratch {
                all: Locator::new(self.kd, self.finest),
                own: Locator::new(self.kd, l),
                levels: RefCell::new(
                    (0..=self.finest)
                        .map(|m| Locator::new(self.kd, m))
                        .collect(),
                ),
            },
            |sc, (k, plane)| {
                let rows = plane.chunks_mut(shape[0].max(1) as usize);
                for (j, row) in rows.enumerate() {
                    for (i, slot) in row.iter_mut().enumerate() {
                        let v = [
                            vb.lo[0] + i as i64,
                            vb.lo[1] + j as i64,
                            vb.lo[2] + k as i64,
                        ];
                        *slot = match uniform(v).or_else(|| same_level(v)) {
                            Some(value) => value,
                            None => self.vertex_value(sc, done, l, v),
                        };
                    }
                }
            },
        );
    }

    /// The resampled value at vertex `v` of level `l` (see the module doc for the depth used).
    fn vertex_value(&self, sc: &mut Scratch, done: &[&[f64]], l: usize, v: [i64; 3]) -> f64 {
        let s = self.kd.scale(l);
        let vf = [0, 1, 2].map(|a| v[a] * s[a]);
        let levels = &sc.levels;
        let leaf = |vf: [i64; 3], around: &Around| self.stencil(levels, vf, around);
        let around = Around::gather(&mut sc.all, vf);
        let value = if around.coarsest().is_some_and(|c| c <= l) {
            dependent_or_leaf(self.kd, vf, &around, &leaf, |b, cv| {
                self.resampled(done, b, cv)
            })
        } else {
            canonical(&mut sc.own, vf, &leaf)
        };
        value.unwrap_or(f64::NAN)
    }

    /// The finished value at finest-lattice vertex `cv`, a corner of a leaf cell of block `b`
    /// of a coarser level: the value of `b`'s patch there. That patch computed it with the
    /// maximal search depth, as the cell is a leaf of its level around `cv`, which is the
    /// canonical value the dependent-node rule needs. NaN only if the cell were not coarser.
    fn resampled(&self, done: &[&[f64]], b: &Block, cv: [i64; 3]) -> f64 {
        let s = self.kd.scale(b.level);
        let vb = vertex_box(&self.kd.hierarchy().patch(b.patch).cells);
        // A corner of a level-b.level cell lies on that level's lattice: the division is exact.
        let v = [0, 1, 2].map(|a| cv[a] / s[a]);
        if !vb.contains_cell(v) {
            return f64::NAN;
        }
        done.get(b.patch)
            .and_then(|vals| vals.get(vb.linear_index(v)))
            .copied()
            .unwrap_or(f64::NAN)
    }

    /// Eq. 5.1 at non-dangling finest-lattice vertex `vf` with the spacing of the finest leaf
    /// level L around it. The stencil point of octant o lies in the same level-L cell as the
    /// octant's finest cell, hence in the already located block of that octant.
    fn stencil(&self, levels: &RefCell<Vec<Locator>>, vf: [i64; 3], around: &Around) -> f64 {
        let Some(fl) = around.finest() else {
            return f64::NAN;
        };
        let s = self.kd.scale(fl);
        let (mut sum, mut n) = (0.0, 0u32);
        for (oct, b) in around.blocks.iter().enumerate() {
            let Some(b) = b else { continue }; // outside: first-order extrapolation
            let up = |a: usize| (oct >> a) & 1 == 1;
            let value = if b.level == fl {
                // The level-L cell whose centre is the stencil point (vf is on L's lattice).
                let c = [0, 1, 2].map(|a| vf[a] / s[a] - 1 + up(a) as i64);
                self.cell_sample(b.patch, c)
            } else {
                // Doubled finest-lattice coordinates keep the half-spacing offset integral.
                let q2 = [0, 1, 2].map(|a| 2 * vf[a] + if up(a) { s[a] } else { -s[a] });
                self.dual_trilinear(&mut levels.borrow_mut(), q2, b.level)
                    .unwrap_or_else(|| {
                        let sb = self.kd.scale(b.level);
                        let oc = octant_cell(vf, oct);
                        self.cell_sample(b.patch, [0, 1, 2].map(|a| oc[a].div_euclid(sb[a])))
                    })
            };
            sum += value;
            n += 1;
        }
        if n == 0 {
            f64::NAN
        } else {
            sum / n as f64
        }
    }

    /// Trilinear interpolation of the cell samples of level `m` (or the first coarser level
    /// where it works) at the point with doubled finest-lattice coordinates `q2`, on the dual
    /// grid of that level's cell centres. Per axis the natural pair of centres around the
    /// point is tried first, then the pair shifted by one towards the cell holding the point
    /// (weights outside [0, 1]: linear extrapolation); a pair cell with zero weight need not
    /// exist. `None` if no level has all needed cells. `levels[m]` locates with depth m.
    fn dual_trilinear(&self, levels: &mut [Locator], q2: [i64; 3], m: usize) -> Option<f64> {
        for m in (0..=m).rev() {
            let s = self.kd.scale(m);
            let loc = levels.get_mut(m)?;
            // Level-m cell-centre coordinates x = (q2 − s) / 2s: centre of cell i at x = i.
            let mut base = [0i64; 3];
            let mut t = [0.0f64; 3];
            let mut shift = [0i64; 3];
            for a in 0..3 {
                let (num, den) = (q2[a] - s[a], 2 * s[a]);
                base[a] = num.div_euclid(den);
                let r = num.rem_euclid(den);
                t[a] = r as f64 / den as f64;
                // r = 0: the point is on a centre plane; the other pair is the same stencil.
                shift[a] = if r == 0 {
                    0
                } else if 2 * r < den {
                    -1
                } else {
                    1
                };
            }
            // A level-m cell exists iff locating it with depth m ends on level m.
            let mut on_level = |c: [i64; 3]| {
                loc.locate([0, 1, 2].map(|a| c[a] * s[a]))
                    .filter(|b| b.level == m)
            };
            'combo: for combo in 0..8usize {
                if (0..3).any(|a| (combo >> a) & 1 == 1 && shift[a] == 0) {
                    continue;
                }
                let d = [0, 1, 2].map(|a| if (combo >> a) & 1 == 1 { shift[a] } else { 0 });
                // Mostly the 2×2×2 cells lie in one level-m block; then its one location
                // answers for all of them (blocks are boxes, so both extreme cells suffice).
                let lo = [0, 1, 2].map(|a| base[a] + d[a]);
                let whole = on_level(lo).filter(|b| b.cells.contains_cell(lo.map(|x| x + 1)));
                let mut acc = 0.0;
                for corner in 0..8usize {
                    let mut w = 1.0;
                    let mut c = [0i64; 3];
                    for a in 0..3 {
                        let ta = t[a] - d[a] as f64;
                        let hi = (corner >> a) & 1 == 1;
                        w *= if hi { ta } else { 1.0 - ta };
                        c[a] = lo[a] + hi as i64;
                    }
                    if w == 0.0 {
                        continue;
                    }
                    let patch = match whole.or_else(|| on_level(c)) {
                        Some(b) => b.patch,
                        None => continue 'combo,
                    };
                    acc += w * self.cell_sample(patch, c);
                }
                return Some(acc);
            }
        }
        None
    }
}
