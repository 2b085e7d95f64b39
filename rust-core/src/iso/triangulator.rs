//! The minimum-weight triangulation of a surface loop, shared by the marching polyhedra
//! (a cell's isoline loops) and the triangle reductions (a piece's boundary).

use super::polyhedra::SP;
use glam::DVec3;

/// The minimum-weight triangulation of a closed polygon of surface points (dynamic
/// programming over its chords, O(n³), for the small loops of one cell), restricted to
/// allowed chords and triangles and made independent of where and in which direction the
/// loop is listed: it runs on the loop rotated to its lowest key and walked towards the lower
/// of that vertex's neighbours, so a loop and its reverse (the surface under sign inversion)
/// get the same triangles. Weight: the squared chord lengths, then the order of the search.
#[derive(Default)]
pub(super) struct Triangulator {
    cost: Vec<f64>,
    split: Vec<usize>,
    /// The canonical walk and the reconstruction stack (reused: it runs once per loop).
    walk: Vec<usize>,
    stack: Vec<(usize, usize)>,
    pub out: Vec<[usize; 3]>,
}

impl Triangulator {
    /// Triangles (indices into `pts`, in its orientation) into `out`; `false` (and `out`
    /// empty) if the restrictions leave none. `chord_ok(i, j)` and `tri_ok(t)` see indices
    /// into `pts`; `tri_ok` gets the triangle in `pts`' orientation.
    pub fn run(
        &mut self,
        pts: &[SP],
        chord_ok: &impl Fn(usize, usize) -> bool,
        tri_ok: &impl Fn([usize; 3]) -> bool,
        out: &mut Vec<[usize; 3]>,
    ) -> bool {
        out.clear();
        let n = pts.len();
        if n < 3 {
            return false;
        }
        let m = (0..n).min_by_key(|&i| pts[i].0).unwrap_or(0);
        let forward = pts[(m + 1) % n].0 < pts[(m + n - 1) % n].0;
        // s[k]: index into pts of the k-th vertex of the canonical walk.
        let mut s = std::mem::take(&mut self.walk);
        s.clear();
        s.extend((0..n).map(|k| {
            if forward {
                (m + k) % n
            } else {
                (m + n - k) % n
            }
        }));
        let ok = self.run_walk(pts, &s, forward, chord_ok, tri_ok, out);
        self.walk = s;
        ok
    }

    /// [`Triangulator::run`] on the canonical walk `s` (`forward`: in `pts`' direction).
    fn run_walk(
        &mut self,
        pts: &[SP],
        s: &[usize],
        forward: bool,
        chord_ok: &impl Fn(usize, usize) -> bool,
        tri_ok: &impl Fn([usize; 3]) -> bool,
        out: &mut Vec<[usize; 3]>,
    ) -> bool {
        let n = s.len();
        let orient = |t: [usize; 3]| {
            let t = t.map(|k| s[k]);
            if forward {
                t
            } else {
                [t[0], t[2], t[1]]
            }
        };
        if n == 3 {
            let t = orient([0, 1, 2]);
            if tri_ok(t) {
                out.push(t);
                return true;
            }
            return false;
        }
        let d2 = |i: usize, j: usize| DVec3::from(pts[s[i]].1).distance_squared(pts[s[j]].1.into());
        let ok_chord =
            |i: usize, j: usize| j == i + 1 || (i == 0 && j == n - 1) || chord_ok(s[i], s[j]);
        self.cost.clear();
        self.cost.resize(n * n, f64::INFINITY);
        self.split.clear();
        self.split.resize(n * n, usize::MAX);
        for i in 0..n - 1 {
            self.cost[i * n + i + 1] = 0.0;
        }
        for len in 2..n {
            for i in 0..n - len {
                let j = i + len;
                if !ok_chord(i, j) {
                    continue;
                }
                let w = if len == n - 1 { 0.0 } else { d2(i, j) };
                let mut best = f64::INFINITY;
                let mut arg = usize::MAX;
                for k in i + 1..j {
                    let c = self.cost[i * n + k] + self.cost[k * n + j];
                    if c >= best || !tri_ok(orient([i, k, j])) {
                        continue;
                    }
                    best = c;
                    arg = k;
                }
                if arg != usize::MAX {
                    self.cost[i * n + j] = best + w;
                    self.split[i * n + j] = arg;
                }
            }
        }
        if self.split[n - 1] == usize::MAX {
            return false;
        }
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        stack.push((0, n - 1));
        while let Some((i, j)) = stack.pop() {
            if j <= i + 1 {
                continue;
            }
            let k = self.split[i * n + j];
            out.push(orient([i, k, j]));
            stack.push((k, j));
            stack.push((i, k));
        }
        self.stack = stack;
        true
    }
}
