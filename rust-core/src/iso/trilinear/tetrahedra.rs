//! Marching tetrahedra on the tetrahedra of a split cell (thesis 5.4.3.2, Fig. 5.14).

use super::Trilinear;
use crate::iso::polyhedra::{crossing, Tri, SP, TV};
use glam::DVec3;

impl Trilinear<'_> {
    /// Marching tetrahedra on one tetrahedron for every isovalue: `val ≥ iso` is inside.
    pub(super) fn tet(&self, t: [TV; 4], out: &mut Vec<Tri>) {
        if t.iter().any(|v| !v.val.is_finite()) {
            return;
        }
        let mut grad: Option<DVec3> = None;
        for (ii, &iso) in self.isos.iter().enumerate() {
            let mask = (0..4).fold(0u8, |m, i| m | (((t[i].val >= iso) as u8) << i));
            if mask == 0 || mask == 15 {
                continue;
            }
            let g = *grad.get_or_insert_with(|| gradient(&t));
            let ones = mask.count_ones();
            if ones == 1 || ones == 3 {
                // The lone vertex and the three edges from it.
                let lone_inside = ones == 1;
                let k = (0..4)
                    .find(|&i| ((mask >> i) & 1 == 1) == lone_inside)
                    .unwrap_or(0);
                let others: Vec<usize> = (0..4).filter(|&i| i != k).collect();
                let p = [0, 1, 2].map(|j| crossing(&t[k], &t[others[j]], iso));
                self.oriented(ii, p, g, &t, mask, out);
            } else {
                // Two inside (a, b), two outside (c, d): the quad ac, ad, bd, bc, split by
                // its shorter diagonal (a geometric choice, the same under sign inversion).
                let ins: Vec<usize> = (0..4).filter(|&i| (mask >> i) & 1 == 1).collect();
                let outs: Vec<usize> = (0..4).filter(|&i| (mask >> i) & 1 == 0).collect();
                let (a, b, c, d) = (ins[0], ins[1], outs[0], outs[1]);
                let q = [
                    crossing(&t[a], &t[c], iso),
                    crossing(&t[a], &t[d], iso),
                    crossing(&t[b], &t[d], iso),
                    crossing(&t[b], &t[c], iso),
                ];
                let d2 = |i: usize, j: usize| DVec3::from(q[i].1).distance_squared(q[j].1.into());
                let (d02, d13) = (d2(0, 2), d2(1, 3));
                let use02 = d02 < d13 || (d02 == d13 && q[0].0.min(q[2].0) < q[1].0.min(q[3].0));
                if use02 {
                    self.oriented(ii, [q[0], q[1], q[2]], g, &t, mask, out);
                    self.oriented(ii, [q[0], q[2], q[3]], g, &t, mask, out);
                } else {
                    self.oriented(ii, [q[1], q[2], q[3]], g, &t, mask, out);
                    self.oriented(ii, [q[1], q[3], q[0]], g, &t, mask, out);
                }
            }
        }
    }

    /// Pushes triangle `p` of tetrahedron `t` (inside vertices: the bits of `mask`) oriented
    /// towards the inside. Its points lie strictly inside edges between the two classes (the
    /// crossing parameters are clamped away from the ends), so its plane strictly separates
    /// the inside vertices from the outside ones, and `Σ ±(vertex − p₀)` (+ inside, − outside)
    /// lies on the inside of it: a test that holds for the clamped crossings too, and for
    /// triangles far smaller than the tetrahedron. (The tetrahedron's gradient `g`, which
    /// agrees with it for unclamped crossings, is kept for the point normals.)
    fn oriented(&self, ii: usize, p: [SP; 3], g: DVec3, t: &[TV; 4], mask: u8, out: &mut Vec<Tri>) {
        let [a, b, c] = p.map(|q| DVec3::from(q.1));
        let n = (b - a).cross(c - a);
        let gl = g.length();
        let gu = if gl > 0.0 { g / gl } else { g };
        let towards_inside = (0..4).fold(DVec3::ZERO, |acc, i| {
            let d = DVec3::from(t[i].pos) - a;
            let s = if (mask >> i) & 1 == 1 { 1.0 } else { -1.0 };
            acc + d * s
        });
        let p = if n.dot(towards_inside) < 0.0 {
            [p[0], p[2], p[1]]
        } else {
            p
        };
        out.push(Tri { ii, p, g: gu });
    }
}

/// Gradient of the linear interpolant on a tetrahedron (Cramer's rule). Negating the values
/// negates it exactly, which the sign-inversion invariance relies on.
fn gradient(t: &[TV; 4]) -> DVec3 {
    let [p0, p1, p2, p3] = t.map(|v| DVec3::from(v.pos));
    let (e1, e2, e3) = (p1 - p0, p2 - p0, p3 - p0);
    let d = [
        t[1].val - t[0].val,
        t[2].val - t[0].val,
        t[3].val - t[0].val,
    ];
    let (c23, c31, c12) = (e2.cross(e3), e3.cross(e1), e1.cross(e2));
    let det = e1.dot(c23);
    (c23 * d[0] + c31 * d[1] + c12 * d[2]) / det
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iso::lattice::Key;
    use crate::iso::polyhedra::T_MIN;

    fn tv(key: [i64; 3], val: f64) -> TV {
        TV {
            key,
            pos: key.map(|k| k as f64 * 0.5),
            val,
        }
    }

    #[test]
    fn crossings_and_gradients_are_symmetric() {
        let a = tv([0, 0, 0], 0.25);
        let b = tv([2, 0, 0], 1.5);
        let (k1, p1) = crossing(&a, &b, 1.0);
        let (k2, p2) = crossing(&b, &a, 1.0);
        assert_eq!((k1, p1), (k2, p2));
        let na = tv(a.key, -a.val);
        let nb = tv(b.key, -b.val);
        assert_eq!(crossing(&na, &nb, -1.0), (k1, p1));
        // Exactly on a sample: keyed by the edge, next to the sample, not on it.
        let (k, p) = crossing(&a, &b, 1.5);
        assert_eq!(k, Key { a: a.key, b: b.key });
        assert!(p[0] < b.pos[0] && p[0] > b.pos[0] - 2.0 * T_MIN * (b.pos[0] - a.pos[0]));
        assert_eq!(
            crossing(&a, &b, 0.25).1[0],
            a.pos[0] + T_MIN * (b.pos[0] - a.pos[0])
        );
        let t = [
            tv([0, 0, 0], 0.1),
            tv([2, 0, 0], 0.7),
            tv([0, 2, 0], -0.3),
            tv([0, 0, 2], 0.9),
        ];
        let g = gradient(&t);
        assert!((g[0] - 0.6).abs() < 1e-12 && (g[1] + 0.4).abs() < 1e-12);
        let n = t.map(|v| tv(v.key, -v.val));
        assert_eq!(gradient(&n), g.map(|x| -x));
    }
}
