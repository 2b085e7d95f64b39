//! Plane ∩ cell polygons of one kd block, with the points shared between the block's cells.

use crate::decompose::{Block, FinestLattice, KdTree};
use crate::weld::WeldMap;
use crate::Error;
use glam::DVec3;

/// A value function on physical points (`None` where it is undefined, e.g. outside the domain).
pub type PointFn<'a> = dyn Fn([f64; 3]) -> Option<f64> + Sync + 'a;

/// A validated plane with unit normal `n` through `p0`, and an in-plane basis `(u, v)` with
/// `u × v = n` (so increasing angle in `(u, v)` is counter-clockwise seen from `+n`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plane {
    pub n: DVec3,
    pub p0: DVec3,
    pub u: DVec3,
    pub v: DVec3,
}

impl Plane {
    pub fn new(origin: [f64; 3], normal: [f64; 3]) -> Result<Plane, Error> {
        if origin.iter().chain(normal.iter()).any(|x| !x.is_finite()) {
            return Err(Error::InvalidArgument(format!(
                "slice plane: origin {origin:?} and normal {normal:?} must be finite"
            )));
        }
        // Divide by the largest component first so that the squared norm cannot overflow.
        let m = normal.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if m == 0.0 {
            return Err(Error::InvalidArgument(
                "slice plane: the normal is the zero vector".into(),
            ));
        }
        let s = DVec3::from(normal) / m;
        let len = s.length();
        // An axis normal stays exactly e_a, so its plane contains lattice faces exactly.
        let n = s / len;
        // u ⟂ n from the axis least aligned with n; v = n × u completes (u, v, n).
        let k = (0..3)
            .min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
            .unwrap_or(0);
        let mut e = DVec3::ZERO;
        e[k] = 1.0;
        let u0 = n.cross(e);
        let u = u0 / u0.length();
        let v = n.cross(u);
        Ok(Plane {
            n,
            p0: origin.into(),
            u,
            v,
        })
    }

    /// In-plane coordinates of `p`.
    #[inline]
    pub fn uv(&self, p: [f64; 3]) -> [f64; 2] {
        let d = DVec3::from(p) - self.p0;
        [d.dot(self.u), d.dot(self.v)]
    }
}

/// Signed-distance terms `n_a · (x_a − p0_a)` of one axis. The distance of a vertex is always
/// summed as `(w0 + w1) + w2`, so a vertex shared by several cells (of any level) gets the same
/// bits and the same side of the plane in all of them: no cracks, no double cover.
#[inline]
fn term(pl: &Plane, lat: &FinestLattice, a: usize, i: i64) -> f64 {
    pl.n[a] * (lat.coord(a, i) - pl.p0[a])
}

/// Whether the plane meets the closed box of finest-lattice vertices `lo..=hi`.
pub(crate) fn plane_meets_box(pl: &Plane, lat: &FinestLattice, lo: [i64; 3], hi: [i64; 3]) -> bool {
    let (mut mn, mut mx) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in 0..8 {
        let i = [0, 1, 2].map(|a| if (c >> a) & 1 == 0 { lo[a] } else { hi[a] });
        let d = (term(pl, lat, 0, i[0]) + term(pl, lat, 1, i[1])) + term(pl, lat, 2, i[2]);
        mn = mn.min(d);
        mx = mx.max(d);
    }
    mn <= 0.0 && mx >= 0.0
}

/// The polygons of one block: local point ids, one entry per kept cell.
#[derive(Default)]
pub(crate) struct Part {
    pub points: Vec<[f64; 3]>,
    pub values: Vec<f64>,
    pub sizes: Vec<u8>,
    pub conn: Vec<u32>,
    /// Level-`block.level` index of each polygon's cell.
    pub cells: Vec<[i64; 3]>,
}

/// Candidate polygon points: at most 8 corners on the plane plus 12 edge crossings (a true
/// plane gives ≤ 6, but rounded distances need not be exactly affine).
struct Poly {
    pts: [([f64; 3], u64); 20],
    len: usize,
}

impl Poly {
    fn push(&mut self, p: [f64; 3], key: u64) {
        if self.len < self.pts.len() {
            self.pts[self.len] = (p, key);
            self.len += 1;
        }
    }
}

/// Slices the cells of `block`. Only the columns along the normal's dominant axis are walked,
/// and in each only the cells whose distance range can contain 0, so the work is proportional
/// to the block's cross-section plus the cells cut, not to its volume.
pub(crate) fn slice_block(
    kd: &KdTree,
    pl: &Plane,
    lat: &FinestLattice,
    block: &Block,
    max_level: usize,
    values: Option<&PointFn>,
) -> Part {
    let s = kd.scale(block.level);
    let (lo, hi) = (block.cells.lo, block.cells.hi);
    let nc = [0, 1, 2].map(|a| (hi[a] - lo[a] + 1) as usize);
    // Per-axis vertex coordinates and distance terms, vertex index 0..=nc[a].
    let xs: [Vec<f64>; 3] = [0, 1, 2].map(|a| {
        (0..=nc[a] as i64)
            .map(|i| lat.coord(a, (lo[a] + i) * s[a]))
            .collect()
    });
    let ws: [Vec<f64>; 3] = [0, 1, 2].map(|a| {
        (0..=nc[a] as i64)
            .map(|i| term(pl, lat, a, (lo[a] + i) * s[a]))
            .collect()
    });
    let m = (0..3)
        .max_by(|&a, &b| pl.n[a].abs().total_cmp(&pl.n[b].abs()).then(b.cmp(&a)))
        .unwrap_or(2);
    let (p, q) = match m {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    // Along the dominant axis the terms are monotone; flip them to non-decreasing.
    let flip = pl.n[m] < 0.0;
    let wm: Vec<f64> = ws[m].iter().map(|&w| if flip { -w } else { w }).collect();
    let nv = [0, 1, 2].map(|a| nc[a] as u64 + 1);
    let h_phys = [0, 1, 2].map(|a| (xs[a][1] - xs[a][0]).abs());
    let face_scale = h_phys[0] * h_phys[1] + h_phys[1] * h_phys[2] + h_phys[0] * h_phys[2];
    let cut = BlockCut {
        kd,
        pl,
        xs: &xs,
        s,
        nv,
        max_level,
        face_scale,
    };

    let mut part = Part::default();
    let mut weld: WeldMap<u64, u32> = WeldMap::default();
    for ip in 0..nc[p] {
        for iq in 0..nc[q] {
            let (a0, a1) = (ws[p][ip], ws[p][ip + 1]);
            let (b0, b1) = (ws[q][iq], ws[q][iq + 1]);
            let smin = a0.min(a1) + b0.min(b1);
            let smax = a0.max(a1) + b0.max(b1);
            // d = s_pq + w_m ∈ [smin + wm_k, smax + wm_{k+1}] must contain 0.
            let (lo_t, hi_t) = if flip { (smin, smax) } else { (-smax, -smin) };
            let first = wm[1..].partition_point(|&w| w < lo_t);
            let end = wm[..nc[m]].partition_point(|&w| w <= hi_t);
            // One cell of slack either way absorbs the rounding of the regrouped sums.
            let (k0, k1) = (first.saturating_sub(1), (end + 1).min(nc[m]));
            for k in k0..k1 {
                let mut c = [0usize; 3];
                c[p] = ip;
                c[q] = iq;
                c[m] = k;
                let mut d = [0.0; 8];
                for (corner, dc) in d.iter_mut().enumerate() {
                    let v = [0, 1, 2].map(|a| c[a] + ((corner >> a) & 1));
                    *dc = (ws[0][v[0]] + ws[1][v[1]]) + ws[2][v[2]];
                }
                let cell = [0, 1, 2].map(|a| lo[a] + c[a] as i64);
                let Some(poly) = cell_polygon(&cut, &d, c, cell) else {
                    continue;
                };
                let centre = [0, 1, 2].map(|a| 0.5 * (xs[a][c[a]] + xs[a][c[a] + 1]));
                for &(pt, key) in &poly.pts[..poly.len] {
                    let id = *weld.entry(key).or_insert_with(|| {
                        part.points.push(pt);
                        if let Some(f) = values {
                            part.values.push(sample_near(f, pt, centre));
                        }
                        (part.points.len() - 1) as u32
                    });
                    part.conn.push(id);
                }
                part.sizes.push(poly.len as u8);
                part.cells.push(cell);
            }
        }
    }
    part
}

/// What the cells of one block being sliced share: the plane, the block's per-axis vertex
/// coordinates `xs` (vertex index 0..=cells), its level's scale `s` onto the finest lattice,
/// its vertex counts per axis `nv`, the kd cut's `max_level`, and the size of its cells'
/// faces against which slivers are measured.
struct BlockCut<'a> {
    kd: &'a KdTree,
    pl: &'a Plane,
    xs: &'a [Vec<f64>; 3],
    s: [i64; 3],
    nv: [u64; 3],
    max_level: usize,
    face_scale: f64,
}

impl BlockCut<'_> {
    /// The block-local id of the vertex with index `c` in the block's vertex arrays.
    #[inline]
    fn vertex_id(&self, c: [usize; 3]) -> u64 {
        let nv = self.nv;
        c[0] as u64 + nv[0] * (c[1] as u64 + nv[1] * c[2] as u64)
    }
}

/// `f(p)`, or where `f` is undefined at `p` (a point on the domain's upper faces, which the
/// half-open point location of 5.2 assigns to no cell), `f` a hair inside the owning cell,
/// which a C0 interpolant makes the same value up to ~1e-9 of a cell. NaN if still undefined.
pub(crate) fn sample_near(f: &PointFn, p: [f64; 3], inside: [f64; 3]) -> f64 {
    if let Some(v) = f(p) {
        return v;
    }
    let q = [0, 1, 2].map(|a| p[a] + (inside[a] - p[a]) * 1e-9);
    f(q).unwrap_or(f64::NAN)
}

/// The polygon plane ∩ cell, ordered counter-clockwise seen from `+n`, or `None` when it is
/// degenerate (the plane only touches an edge or corner) or when the plane contains a face
/// that the cell on the other side owns.
///
/// Face ownership makes the cells half-open `[lo, hi)` on every axis: a plane on a face keeps
/// the polygon of the cell above it only, so the slice has no gap and no double cover. At the
/// domain's upper boundary there is no cell above, and the cell below keeps the face.
///
/// `d` holds the signed distances of the cell's corners, `c` its index in the block's vertex
/// arrays, `cell` its level index.
fn cell_polygon(cut: &BlockCut, d: &[f64; 8], c: [usize; 3], cell: [i64; 3]) -> Option<Poly> {
    let &BlockCut {
        kd,
        pl,
        xs,
        s,
        max_level,
        face_scale,
        ..
    } = cut;
    let vid = |c: [usize; 3]| cut.vertex_id(c);
    let (mut neg, mut pos, mut zero) = (0u8, 0u8, 0u8);
    for (i, &x) in d.iter().enumerate() {
        if x < 0.0 {
            neg |= 1 << i;
        } else if x > 0.0 {
            pos |= 1 << i;
        } else {
            zero |= 1 << i;
        }
    }
    if zero == 0 && (neg == 0 || pos == 0) {
        return None;
    }
    if zero.count_ones() == 4 && (neg == 0 || pos == 0) {
        // The plane contains a face of the cell: find which.
        for a in 0..3 {
            let lo_face: u8 = (0..8u8).filter(|i| (i >> a) & 1 == 0).map(|i| 1 << i).sum();
            if zero == lo_face {
                break; // lower face: this cell owns it
            }
            if zero == !lo_face {
                let mut across = [0, 1, 2].map(|b| cell[b] * s[b]);
                across[a] = (cell[a] + 1) * s[a];
                if kd.locate_cell(across, max_level).is_some() {
                    return None;
                }
                break;
            }
        }
    }
    let corner_pos = |i: usize| [0, 1, 2].map(|a| xs[a][c[a] + ((i >> a) & 1)]);
    let corner_idx = |i: usize| [0, 1, 2].map(|a| c[a] + ((i >> a) & 1));
    let mut poly = Poly {
        pts: [([0.0; 3], 0); 20],
        len: 0,
    };
    for i in 0..8 {
        if (zero >> i) & 1 == 1 {
            poly.push(corner_pos(i), vid(corner_idx(i)) * 4 + 3);
        }
    }
    for i in 0..8usize {
        for a in 0..3 {
            if (i >> a) & 1 == 1 {
                continue;
            }
            let j = i | (1 << a);
            if (neg >> i) & 1 == 1 && (pos >> j) & 1 == 1
                || (pos >> i) & 1 == 1 && (neg >> j) & 1 == 1
            {
                // Interpolate along the edge from its lower end, so both cells sharing the
                // edge in this block compute the same point.
                let t = d[i] / (d[i] - d[j]);
                let mut pt = corner_pos(i);
                let (x0, x1) = (xs[a][c[a]], xs[a][c[a] + 1]);
                pt[a] = x0 + t * (x1 - x0);
                poly.push(pt, vid(corner_idx(i)) * 4 + a as u64);
            }
        }
    }
    if poly.len < 3 {
        return None;
    }
    let area = order_ccw(pl, &mut poly);
    if poly.len < 3 {
        return None;
    }
    // Zero area (touching an edge or corner) or a rounding sliver far below any real cut.
    if area.is_nan() || area <= 1e-14 * face_scale {
        return None;
    }
    Some(poly)
}

/// Sorts the points by angle around their centroid in the plane basis, drops exact duplicates
/// (an edge crossing that rounds onto a corner), and returns the polygon's area.
fn order_ccw(pl: &Plane, poly: &mut Poly) -> f64 {
    let n = poly.len;
    let mut uv = [[0.0f64; 2]; 20];
    for (x, p) in uv.iter_mut().zip(&poly.pts[..n]) {
        *x = pl.uv(p.0);
    }
    let cu = uv[..n].iter().map(|x| x[0]).sum::<f64>() / n as f64;
    let cv = uv[..n].iter().map(|x| x[1]).sum::<f64>() / n as f64;
    let mut order = [(0.0f64, 0usize); 20];
    for i in 0..n {
        order[i] = ((uv[i][1] - cv).atan2(uv[i][0] - cu), i);
    }
    order[..n].sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let old = poly.pts;
    let mut kept = [[0.0f64; 2]; 20];
    poly.len = 0;
    for &(_, i) in &order[..n] {
        let p = old[i];
        if poly.pts[..poly.len].iter().any(|x| x.0 == p.0) {
            continue;
        }
        kept[poly.len] = [uv[i][0] - cu, uv[i][1] - cv];
        poly.pts[poly.len] = p;
        poly.len += 1;
    }
    // Shoelace about the centroid (small coordinates, little cancellation).
    let mut a = 0.0;
    for i in 0..poly.len {
        let (p, q) = (kept[i], kept[(i + 1) % poly.len]);
        a += p[0] * q[1] - q[0] * p[1];
    }
    0.5 * a.abs()
}
