//! The 2-D cells of an axis slice with their boundary vertices, and the two meshes on them.

use rayon::prelude::*;

use super::{CellFn, HeightMesh};
use crate::decompose::{FinestLattice, KdTree};
use crate::slice::cut::sample_near;
use crate::slice::{slice_of, PointFn};
use crate::weld::WeldMap;
use crate::Error;

/// A 2-D point in doubled finest-lattice units (so that cell centres are integral too).
type Key = [i64; 2];

/// One leaf cell crossed by the slice, as a rectangle `[lo, hi]` in finest-lattice units of the
/// in-plane axes `(p, q)`, chosen so that `(p, q, axis)` is right-handed.
struct Cell2 {
    level: usize,
    patch: usize,
    index: [i64; 3],
    lo: [i64; 2],
    hi: [i64; 2],
    /// Extent along the slice axis, finest-lattice units.
    depth: [i64; 2],
}

pub(super) struct SliceCells {
    axis: usize,
    p: usize,
    q: usize,
    lat: FinestLattice,
    cells: Vec<Cell2>,
    /// Per cell: every mesh vertex on its boundary, counter-clockwise from its lower corner:
    /// its corners plus the corners of neighbours lying inside its edges (5.4.2: "the
    /// triangle nodes from the adjacent cells that lie on the coarse cell faces").
    boundary: Vec<Vec<[i64; 2]>>,
    /// Per cell: whether it is a local patch's (crate::distribute). Remote cells are kept as
    /// neighbours (their corners and heights) but make no output.
    local: Vec<bool>,
}

impl SliceCells {
    /// Physical point of doubled key `k` at `height` along the axis. An even key `2i` gives
    /// exactly the lattice coordinate `origin + i·h` that the slice and point location use.
    fn point(&self, k: Key, height: f64) -> [f64; 3] {
        let mut x = [0.0; 3];
        x[self.p] = self.lat.origin[self.p] + (k[0] as f64 * 0.5) * self.lat.hf[self.p];
        x[self.q] = self.lat.origin[self.q] + (k[1] as f64 * 0.5) * self.lat.hf[self.q];
        x[self.axis] = height;
        x
    }
    /// The 3-D centre of cell `c`: strictly inside it, unlike its points on the slice, which
    /// may lie on the domain's upper faces.
    fn centre3(&self, c: usize) -> [f64; 3] {
        let cell = &self.cells[c];
        let a = self.axis;
        let mid = 0.5 * (self.lat.coord(a, cell.depth[0]) + self.lat.coord(a, cell.depth[1]));
        self.point(self.centre_key(c), mid)
    }
    fn centre_key(&self, c: usize) -> Key {
        let c = &self.cells[c];
        [c.lo[0] + c.hi[0], c.lo[1] + c.hi[1]]
    }
}

fn doubled(p: [i64; 2]) -> Key {
    [2 * p[0], 2 * p[1]]
}

/// The leaf cells of the axis slice, taken from [`slice_with`] so that the same half-open
/// face ownership decides which cells a slice exactly on a face crosses.
pub(super) fn slice_cells(
    kd: &KdTree,
    axis: usize,
    position: f64,
    max_level: usize,
) -> Result<SliceCells, Error> {
    let mut o = [0.0; 3];
    o[axis] = position;
    let mut n = [0.0; 3];
    n[axis] = 1.0;
    // Remote cells too: a local cell's boundary takes its neighbours' corners.
    let m = slice_of(kd, o, n, max_level, None, true)?;
    let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
    let cells: Vec<Cell2> = (0..m.num_polygons())
        .map(|i| {
            let level = m.cell_level[i] as usize;
            let s = kd.scale(level);
            let c = m.cell_index[i];
            Cell2 {
                level,
                patch: m.cell_patch[i],
                index: c,
                lo: [c[p] * s[p], c[q] * s[q]],
                hi: [(c[p] + 1) * s[p], (c[q] + 1) * s[q]],
                depth: [c[axis] * s[axis], (c[axis] + 1) * s[axis]],
            }
        })
        .collect();
    // Corners on every horizontal (q = const) and vertical (p = const) lattice line.
    let mut hl: WeldMap<i64, Vec<i64>> = WeldMap::default();
    let mut vl: WeldMap<i64, Vec<i64>> = WeldMap::default();
    for c in &cells {
        for y in [c.lo[1], c.hi[1]] {
            hl.entry(y).or_default().extend([c.lo[0], c.hi[0]]);
        }
        for x in [c.lo[0], c.hi[0]] {
            vl.entry(x).or_default().extend([c.lo[1], c.hi[1]]);
        }
    }
    for v in hl.values_mut().chain(vl.values_mut()) {
        v.sort_unstable();
        v.dedup();
    }
    let boundary = cells
        .par_iter()
        .map(|c| {
            let (lo, hi) = (c.lo, c.hi);
            let mut b = Vec::with_capacity(4);
            let bottom = line(&hl, lo[1]);
            let bottom = &bottom[bottom.partition_point(|&x| x < lo[0])..];
            b.extend(
                bottom
                    .iter()
                    .take_while(|&&x| x < hi[0])
                    .map(|&x| [x, lo[1]]),
            );
            let right = line(&vl, hi[0]);
            let right = &right[right.partition_point(|&y| y < lo[1])..];
            b.extend(
                right
                    .iter()
                    .take_while(|&&y| y < hi[1])
                    .map(|&y| [hi[0], y]),
            );
            let top = line(&hl, hi[1]);
            let top = &top[..top.partition_point(|&x| x <= hi[0])];
            b.extend(
                top.iter()
                    .rev()
                    .take_while(|&&x| x > lo[0])
                    .map(|&x| [x, hi[1]]),
            );
            let left = line(&vl, lo[0]);
            let left = &left[..left.partition_point(|&y| y <= hi[1])];
            b.extend(
                left.iter()
                    .rev()
                    .take_while(|&&y| y > lo[1])
                    .map(|&y| [lo[0], y]),
            );
            b
        })
        .collect();
    let h = kd.hierarchy();
    let local = cells.iter().map(|c| h.is_local(c.patch)).collect();
    Ok(SliceCells {
        axis,
        p,
        q,
        lat: FinestLattice::of(kd),
        cells,
        boundary,
        local,
    })
}

/// The sorted corner coordinates on lattice line `k` (empty if none).
fn line(m: &WeldMap<i64, Vec<i64>>, k: i64) -> &[i64] {
    m.get(&k).map(Vec::as_slice).unwrap_or(&[])
}

fn too_big() -> Error {
    Error::InvalidArgument("height field has more than 2³² points".into())
}

/// Triangles of one cell top over boundary point ids `ids` (counter-clockwise): two when the
/// boundary is just the corners (Fig. 5.9 (a)), else a fan around the centre id (Fig. 5.9 (b)).
fn top(
    ids: &[u32],
    centre: impl FnOnce() -> Result<u32, Error>,
    out: &mut Vec<[u32; 3]>,
) -> Result<(), Error> {
    if ids.len() == 4 {
        out.push([ids[0], ids[1], ids[2]]);
        out.push([ids[0], ids[2], ids[3]]);
    } else {
        let c = centre()?;
        for i in 0..ids.len() {
            out.push([c, ids[i], ids[(i + 1) % ids.len()]]);
        }
    }
    Ok(())
}

/// Vertex data: the C0 interpolant `f` lifted along the axis, points welded by lattice position.
pub(super) fn surface(
    sc: &SliceCells,
    position: f64,
    scale: f64,
    f: &PointFn,
) -> Result<HeightMesh, Error> {
    let mut weld: WeldMap<Key, u32> = WeldMap::default();
    let mut keys: Vec<Key> = Vec::new();
    let mut owner: Vec<usize> = Vec::new();
    let mut triangles = Vec::new();
    // The cell a point is nudged towards where the interpolant is undefined: the first one
    // around it, remote cells included, so that every process picks the serial one.
    let mut first: WeldMap<Key, usize> = WeldMap::default();
    if sc.local.iter().any(|l| !l) {
        for (ci, b) in sc.boundary.iter().enumerate() {
            for &p in b {
                first.entry(doubled(p)).or_insert(ci);
            }
            first.entry(sc.centre_key(ci)).or_insert(ci);
        }
    }
    let mut id = |k: Key, cell: usize| -> Result<u32, Error> {
        if let Some(&i) = weld.get(&k) {
            return Ok(i);
        }
        let i = u32::try_from(keys.len()).map_err(|_| too_big())?;
        weld.insert(k, i);
        keys.push(k);
        owner.push(first.get(&k).copied().unwrap_or(cell));
        Ok(i)
    };
    for (ci, b) in sc.boundary.iter().enumerate() {
        if !sc.local[ci] {
            continue;
        }
        let ids = b
            .iter()
            .map(|&p| id(doubled(p), ci))
            .collect::<Result<Vec<u32>, Error>>()?;
        let ck = sc.centre_key(ci);
        top(&ids, || id(ck, ci), &mut triangles)?;
    }
    // The expensive part, the interpolant, runs in parallel; each point on its own.
    let values: Vec<f64> = keys
        .par_iter()
        .zip(owner.par_iter())
        .map(|(&k, &ci)| sample_near(f, sc.point(k, position), sc.centre3(ci)))
        .collect();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(Error::InvalidField(format!(
            "height field: no finite value at slice point {:?}",
            sc.point(keys[i], position)
        )));
    }
    let points = keys
        .iter()
        .zip(&values)
        .map(|(&k, &v)| sc.point(k, position + scale * v))
        .collect();
    Ok(HeightMesh {
        points,
        triangles,
        values,
    })
}

/// Cell data: bars (Fig. 5.6 (a)). A flat top per cell at `position + scale · value`, and a
/// vertical wall over every boundary segment shared by two cells of different heights.
///
/// Each wall's vertical sides are split at every top height met at that 2-D point (the cells
/// around it), so walls meeting at a corner share their vertical edges exactly, and tops are
/// fans whenever a neighbour's vertex lies on their edge: no T-vertices anywhere. Walls are
/// triangulated as a zipper between their two vertical sides, so every triangle has points on
/// both sides and none is degenerate.
pub(super) fn bars(
    sc: &SliceCells,
    position: f64,
    scale: f64,
    f: &CellFn,
) -> Result<HeightMesh, Error> {
    let vals: Vec<f64> = sc
        .cells
        .par_iter()
        .map(|c| f(c.level, c.patch, c.index))
        .collect();
    let zs: Vec<f64> = vals
        .iter()
        .map(|&v| {
            let z = position + scale * v;
            if z == 0.0 {
                0.0 // one key for ±0
            } else {
                z
            }
        })
        .collect();
    if let Some(i) = zs.iter().position(|z| !z.is_finite()) {
        let c = &sc.cells[i];
        return Err(Error::InvalidField(format!(
            "height field: level {} cell {:?} has value {} (height not finite)",
            c.level, c.index, vals[i]
        )));
    }
    let mut m = HeightMesh::default();
    let mut weld: WeldMap<(Key, u64), u32> = WeldMap::default();
    let mut id = |m: &mut HeightMesh, k: Key, z: f64, v: f64| -> Result<u32, Error> {
        if let Some(&i) = weld.get(&(k, z.to_bits())) {
            return Ok(i);
        }
        let i = u32::try_from(m.points.len()).map_err(|_| too_big())?;
        weld.insert((k, z.to_bits()), i);
        m.points.push(sc.point(k, z));
        m.values.push(v);
        Ok(i)
    };
    // Heights (and values) of the tops around each boundary point.
    let mut around: WeldMap<Key, Vec<(f64, f64)>> = WeldMap::default();
    let mut tris = Vec::new();
    for (ci, b) in sc.boundary.iter().enumerate() {
        let (z, v) = (zs[ci], vals[ci]);
        for &p in b {
            around.entry(doubled(p)).or_default().push((z, v));
        }
        if !sc.local[ci] {
            continue;
        }
        let mut ids = Vec::with_capacity(b.len());
        for &p in b {
            ids.push(id(&mut m, doubled(p), z, v)?);
        }
        let ck = sc.centre_key(ci);
        top(&ids, || id(&mut m, ck, z, v), &mut tris)?;
    }
    for hs in around.values_mut() {
        hs.sort_by(|a, b| a.0.total_cmp(&b.0));
        hs.dedup_by(|a, b| a.0 == b.0);
    }
    // Pair the two cells of every boundary segment; the first seen waits in the map.
    let mut open: WeldMap<(Key, Key), usize> = WeldMap::default();
    let none: Vec<(f64, f64)> = Vec::new();
    for (cb, b) in sc.boundary.iter().enumerate() {
        for i in 0..b.len() {
            let (p, q) = (doubled(b[i]), doubled(b[(i + 1) % b.len()]));
            let key = if p < q { (p, q) } else { (q, p) };
            let Some(ca) = open.remove(&key) else {
                open.insert(key, cb);
                continue;
            };
            let (za, zb) = (zs[ca], zs[cb]);
            // The wall faces the lower cell and is its process' output.
            if za == zb || !sc.local[if za < zb { ca } else { cb }] {
                continue;
            }
            // `cb` runs p → q counter-clockwise, so `ca` lies to the right. Orient the wall
            // to face the lower cell: lower on the right of p0 → p1.
            let (p0, p1) = if zb > za { (p, q) } else { (q, p) };
            let (lo, hi) = (za.min(zb), za.max(zb));
            let chain = |k: Key| -> Vec<(f64, f64)> {
                around
                    .get(&k)
                    .unwrap_or(&none)
                    .iter()
                    .copied()
                    .filter(|h| h.0 >= lo && h.0 <= hi)
                    .collect()
            };
            let (l, r) = (chain(p0), chain(p1));
            let lid = l
                .iter()
                .map(|&(z, v)| id(&mut m, p0, z, v))
                .collect::<Result<Vec<u32>, Error>>()?;
            let rid = r
                .iter()
                .map(|&(z, v)| id(&mut m, p1, z, v))
                .collect::<Result<Vec<u32>, Error>>()?;
            if lid.is_empty() || rid.is_empty() {
                continue;
            }
            // Zipper: each triangle advances one side by one height.
            let (mut i, mut j) = (0, 0);
            while i + 1 < l.len() || j + 1 < r.len() {
                if i + 1 < l.len() && (j + 1 >= r.len() || l[i + 1].0 <= r[j + 1].0) {
                    tris.push([lid[i], rid[j], lid[i + 1]]);
                    i += 1;
                } else {
                    tris.push([lid[i], rid[j], rid[j + 1]]);
                    j += 1;
                }
            }
        }
    }
    m.triangles = tris;
    Ok(m)
}
