//! The finest-lattice machinery both isosurface paths share: leaf blocks, cached point
//! location, the lattice vertices on a face's edges, the leaf faces tiling a face, and the one
//! triangulation of a face that every cell touching it uses.
//!
//! Everything is integer: vertices are finest-lattice vertex indices (vertex index of level l
//! × [`KdTree::scale`]), so "the same point" is an exact comparison, and the surface can be
//! welded without tolerances.

use std::hash::{Hash, Hasher};

use rayon::prelude::*;

use crate::decompose::{Block, KdTree, NodeKind};

/// The leaf cells of the tree cut at `max_level` as blocks — the leaves, plus the refined
/// blocks of level `max_level` where the cut makes them leaves (5.2's maximal search depth) —
/// with the value range of the samples each uses.
pub(super) struct Leaves {
    pub blocks: Vec<Block>,
    pub own: Vec<(f64, f64)>,
    /// Per kd node id, the index of its block in `blocks` (`u32::MAX` for other nodes).
    index: Vec<u32>,
}

impl Leaves {
    pub fn new(
        kd: &KdTree,
        max_level: usize,
        range: &(dyn Fn(&Block) -> (f64, f64) + Sync),
    ) -> Self {
        let mut index = vec![u32::MAX; kd.nodes().len()];
        let blocks: Vec<Block> = kd
            .blocks(max_level)
            .into_iter()
            .filter(|(_, kind, b)| *kind == NodeKind::Leaf || b.level >= max_level)
            .enumerate()
            .map(|(i, (id, _, b))| {
                index[id as usize] = i as u32;
                b
            })
            .collect();
        let own = blocks.par_iter().map(range).collect();
        Leaves { blocks, own, index }
    }
}

/// A surface point's identity: the doubled finest-lattice positions of the two ends of the
/// lattice edge it lies on (`a ≤ b`), or twice the same position for a point that lies on a
/// lattice point itself. Doubling makes cell and face centres integral too.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct Key {
    pub a: [i64; 3],
    pub b: [i64; 3],
}

impl Hash for Key {
    #[inline]
    fn hash<H: Hasher>(&self, state: &mut H) {
        // One word per end, its coordinates folded in at 21-bit offsets (the derived impl
        // would feed the hasher byte by byte, and a word per coordinate costs six rounds):
        // distinct keys may share the words, which equality then tells apart.
        let fold = |p: &[i64; 3]| (p[0] as u64) ^ ((p[1] as u64) << 21) ^ ((p[2] as u64) << 42);
        state.write_u64(fold(&self.a));
        state.write_u64(fold(&self.b));
    }
}

impl Key {
    pub fn point(k: [i64; 3]) -> Key {
        Key { a: k, b: k }
    }
}

/// Point location with a block cache (the queries of one cell's faces and edges fall into a
/// few neighbouring blocks).
pub(super) use crate::decompose::Locator as Loc;

/// The finest-lattice vertices strictly inside the lattice edge from vertex `start` along
/// axis `e` over `len` finest units, in increasing order, appended to `out`: the corners of
/// every leaf cell whose closure meets the edge's line there. Cells meet a line in
/// segments, and the (up to) four cells around the line over `[t, t+1)` are the ones the
/// next corner can come from, so one step per corner suffices. The set restricted to a
/// sub-segment is the sub-segment's own set, which is why two faces sharing a piece of an
/// edge see the same vertices on it (no T-vertices).
pub(super) fn edge_interior(
    loc: &mut Loc,
    e: usize,
    start: [i64; 3],
    len: i64,
    out: &mut Vec<i64>,
) {
    let (u, v) = ((e + 1) % 3, (e + 2) % 3);
    let end = start[e] + len;
    let mut t = start[e];
    loop {
        let mut next = end;
        for q in 0..4 {
            let mut c = start;
            c[e] = t;
            c[u] -= 1 - (q & 1) as i64;
            c[v] -= 1 - ((q >> 1) & 1) as i64;
            if let Some(b) = loc.locate(c) {
                let s = loc.kd().scale(b.level)[e];
                next = next.min((t.div_euclid(s) + 1) * s);
            }
        }
        if next >= end {
            return;
        }
        out.push(next);
        t = next;
    }
}

/// An axis-aligned face rectangle in finest-lattice vertex units: normal axis `a`, plane
/// coordinate `w`, and `[lo, hi]` on the in-plane axes `u = (a+1) % 3`, `v = (a+2) % 3`, so
/// that `(u, v, a)` is right-handed and the loop `c00 → c10 → c11 → c01` runs
/// counter-clockwise seen from `+a`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Rect {
    pub a: usize,
    pub w: i64,
    pub lo: [i64; 2],
    pub hi: [i64; 2],
}

impl Rect {
    #[inline]
    pub fn uv(&self) -> (usize, usize) {
        ((self.a + 1) % 3, (self.a + 2) % 3)
    }
    #[inline]
    pub fn vertex(&self, pu: i64, pv: i64) -> [i64; 3] {
        let (u, v) = self.uv();
        let mut x = [0; 3];
        x[self.a] = self.w;
        x[u] = pu;
        x[v] = pv;
        x
    }
}

/// A face's boundary: every lattice vertex on its edges, counter-clockwise seen from `+a`,
/// starting at the low corner; `corners[k]` is the position of corner k (c00, c10, c11, c01).
#[derive(Default)]
pub(super) struct FaceLoop {
    pub pts: Vec<[i64; 3]>,
    pub corners: [usize; 4],
}

impl FaceLoop {
    /// Collects the boundary of `r` (4 edge walks).
    pub fn build(&mut self, loc: &mut Loc, r: &Rect, buf: &mut Vec<i64>) {
        let (u, v) = r.uv();
        let (du, dv) = (r.hi[0] - r.lo[0], r.hi[1] - r.lo[1]);
        self.pts.clear();
        // Edge 0: v = lo, u increasing.
        self.corners[0] = 0;
        self.pts.push(r.vertex(r.lo[0], r.lo[1]));
        buf.clear();
        edge_interior(loc, u, r.vertex(r.lo[0], r.lo[1]), du, buf);
        self.pts.extend(buf.iter().map(|&t| r.vertex(t, r.lo[1])));
        // Edge 1: u = hi, v increasing.
        self.corners[1] = self.pts.len();
        self.pts.push(r.vertex(r.hi[0], r.lo[1]));
        buf.clear();
        edge_interior(loc, v, r.vertex(r.hi[0], r.lo[1]), dv, buf);
        self.pts.extend(buf.iter().map(|&t| r.vertex(r.hi[0], t)));
        // Edge 2: v = hi, u decreasing.
        self.corners[2] = self.pts.len();
        self.pts.push(r.vertex(r.hi[0], r.hi[1]));
        buf.clear();
        edge_interior(loc, u, r.vertex(r.lo[0], r.hi[1]), du, buf);
        self.pts
            .extend(buf.iter().rev().map(|&t| r.vertex(t, r.hi[1])));
        // Edge 3: u = lo, v decreasing.
        self.corners[3] = self.pts.len();
        self.pts.push(r.vertex(r.lo[0], r.hi[1]));
        buf.clear();
        edge_interior(loc, v, r.vertex(r.lo[0], r.lo[1]), dv, buf);
        self.pts
            .extend(buf.iter().rev().map(|&t| r.vertex(r.lo[0], t)));
    }
}

/// A vertex of a face triangle: a lattice vertex (finest units) or the face's centre.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum FacePt {
    Lattice([i64; 3]),
    Centre,
}

/// The one triangulation of a face (counter-clockwise seen from `+a`), a function of the face
/// and its boundary vertices only, so that the cells on both sides of it (and, for the vertex
/// path, the tetrahedra built on it) agree triangle by triangle.
///
/// * A plain quad is split by the diagonal from its low corner `c00` to its high corner `c11`
///   (the cell-face path; the trilinear path contours plain quads as quads).
/// * A face with vertices inside its edges (the dangling nodes of finer neighbours, 5.4.3.3)
///   becomes a fan from the first corner whose two edges hold none — no new point, and no
///   degenerate triangle because every fan triangle spans two points of an edge not
///   through the apex corner. A quad is the special case of the fan from `c00`.
/// * If every corner has a subdivided edge, a fan from the face centre (`FacePt::Centre`).
pub(super) fn triangulate(lp: &FaceLoop, out: &mut Vec<[FacePt; 3]>) {
    let n = lp.pts.len();
    let c = lp.corners;
    // Edge k runs from corner k to corner k+1; it is plain if they are adjacent in the loop.
    let plain = |k: usize| {
        let end = if k == 3 { n } else { c[k + 1] };
        end - c[k] == 1
    };
    let p = |i: usize| FacePt::Lattice(lp.pts[i % n]);
    if let Some(k) = (0..4).find(|&k| plain(k) && plain((k + 3) % 4)) {
        let i = c[k];
        for j in 1..n - 1 {
            out.push([p(i), p(i + j), p(i + j + 1)]);
        }
    } else {
        for i in 0..n {
            out.push([FacePt::Centre, p(i), p(i + 1)]);
        }
    }
}

/// The leaf faces tiling face `f` of a cell of level `level` as seen from the other side,
/// whose cells have coordinate `side` on the face's normal axis: the faces of the leaf cells
/// there when they are finer ("the smaller face segment of the higher resolved cell", 5.4.3.1),
/// else `f` itself (also on the domain boundary). A level-k region whose low corner lies in a
/// finer leaf is refined entirely (cells are refined completely or not at all), so the search
/// descends one level at a time into its `r_u × r_v` sub-faces; the order is fixed.
pub(super) fn segments(loc: &mut Loc, f: &Rect, side: i64, level: usize, out: &mut Vec<Rect>) {
    out.clear();
    let mut stack = vec![(*f, level)];
    let (u, v) = f.uv();
    while let Some((r, k)) = stack.pop() {
        let mut c = r.vertex(r.lo[0], r.lo[1]);
        c[f.a] = side;
        let finer = loc.locate(c).is_some_and(|b| b.level > k);
        let h = loc.kd().hierarchy();
        match h.levels().get(k + 1) {
            Some(next) if finer => {
                let s = loc.kd().scale(k + 1);
                let (ru, rv) = (next.ratio[u], next.ratio[v]);
                // Pushed in reverse so that sub-faces come out in (v, u) raster order.
                for j in (0..rv).rev() {
                    for i in (0..ru).rev() {
                        let lo = [r.lo[0] + i * s[u], r.lo[1] + j * s[v]];
                        stack.push((
                            Rect {
                                a: f.a,
                                w: f.w,
                                lo,
                                hi: [lo[0] + s[u], lo[1] + s[v]],
                            },
                            k + 1,
                        ));
                    }
                }
            }
            _ => out.push(r),
        }
    }
}

/// Per block, the smallest interval holding the value ranges of every block whose closure
/// touches its closure (itself included). Every value a cell of the block can use — its own
/// samples, its neighbours' across faces, the lattice vertices on its faces and edges (each
/// the sample of a leaf touching the vertex), and means of those — lies in it, so a block
/// whose interval holds no isovalue is skipped without changing the output. The touching
/// blocks come from a kd query per block (in parallel; the tree cut at `max_level`, as for
/// [`Leaves`]), which costs the blocks around it rather than a sweep over all blocks.
pub(super) fn neighbourhood_ranges(
    kd: &KdTree,
    max_level: usize,
    leaves: &Leaves,
) -> Vec<(f64, f64)> {
    leaves
        .blocks
        .par_iter()
        .map(|b| {
            let s = kd.scale(b.level);
            let lo = [0, 1, 2].map(|a| b.cells.lo[a] * s[a]);
            let hi = [0, 1, 2].map(|a| (b.cells.hi[a] + 1) * s[a]);
            let mut r = (f64::INFINITY, f64::NEG_INFINITY);
            kd.touching(lo, hi, max_level, &mut |id, _| {
                if let Some(&(a, b)) = leaves
                    .index
                    .get(id as usize)
                    .and_then(|&i| leaves.own.get(i as usize))
                {
                    r = (r.0.min(a), r.1.max(b));
                }
            });
            r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn face(pts: Vec<[i64; 3]>, corners: [usize; 4]) -> FaceLoop {
        FaceLoop { pts, corners }
    }

    #[test]
    fn plain_quad_takes_the_low_high_diagonal() {
        let r = Rect {
            a: 2,
            w: 0,
            lo: [0, 0],
            hi: [2, 2],
        };
        let lp = face(
            vec![
                r.vertex(r.lo[0], r.lo[1]),
                r.vertex(r.hi[0], r.lo[1]),
                r.vertex(r.hi[0], r.hi[1]),
                r.vertex(r.lo[0], r.hi[1]),
            ],
            [0, 1, 2, 3],
        );
        let mut t = Vec::new();
        triangulate(&lp, &mut t);
        let c00 = FacePt::Lattice([0, 0, 0]);
        let c11 = FacePt::Lattice([2, 2, 0]);
        assert_eq!(t.len(), 2);
        assert!(t.iter().all(|tri| tri.contains(&c00) && tri.contains(&c11)));
    }

    #[test]
    fn split_edges_give_a_corner_fan_or_a_centre_fan() {
        // Axis 2: u = x, v = y. Two points inside edge 1 (x = 4): fan from c00 or c01.
        let p = |x: i64, y: i64| [x, y, 0];
        let lp = face(
            vec![p(0, 0), p(4, 0), p(4, 1), p(4, 2), p(4, 4), p(0, 4)],
            [0, 1, 4, 5],
        );
        let mut t = Vec::new();
        triangulate(&lp, &mut t);
        assert_eq!(t.len(), 4); // n − 2, no new point
        assert!(t.iter().all(|tri| tri[0] == FacePt::Lattice(p(0, 0))));
        // Points inside all four edges: a centre fan, one triangle per boundary segment.
        let lp = face(
            vec![
                p(0, 0),
                p(2, 0),
                p(4, 0),
                p(4, 2),
                p(4, 4),
                p(2, 4),
                p(0, 4),
                p(0, 2),
            ],
            [0, 2, 4, 6],
        );
        t.clear();
        triangulate(&lp, &mut t);
        assert_eq!(t.len(), 8);
        assert!(t.iter().all(|tri| tri[0] == FacePt::Centre));
    }
}
