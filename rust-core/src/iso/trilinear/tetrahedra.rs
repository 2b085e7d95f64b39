//! Marching tetrahedra on the tetrahedra of a split cell (thesis 5.4.3.2, Fig. 5.14).

use super::Trilinear;
use crate::iso::mesh::{cross, dot, sub};
use crate::iso::polyhedra::{crossing, Tri, SP, TV};

impl Trilinear<'_> {
    /// Marching tetrahedra on one tetrahedron for every isovalue: `val ≥ iso` is inside.
    pub(super) fn tet(&self, t: [TV; 4], out: &mut Vec<Tri>) {
        if t.iter().any(|v| !v.val.is_finite()) {
            return;
        }
        let mut grad: Option<[f64; 3]> = None;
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
                let d02 = len2(sub(q[0].1, q[2].1));
                let d13 = len2(sub(q[1].1, q[3].1));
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
    fn oriented(
        &self,
        ii: usize,
        p: [SP; 3],
        g: [f64; 3],
        t: &[TV; 4],
        mask: u8,
        out: &mut Vec<Tri>,
    ) {
        let n = cross(sub(p[1].1, p[0].1), sub(p[2].1, p[0].1));
        let gl = len2(g).sqrt();
        let gu = if gl > 0.0 { g.map(|x| x / gl) } else { g };
        let towards_inside = (0..4).fold([0.0; 3], |acc, i| {
            let d = sub(t[i].pos, p[0].1);
            let s = if (mask >> i) & 1 == 1 { 1.0 } else { -1.0 };
            [0, 1, 2].map(|k| acc[k] + s * d[k])
        });
        let p = if dot(n, towards_inside) < 0.0 {
            [p[0], p[2], p[1]]
        } else {
            p
        };
        out.push(Tri { ii, p, g: gu });
    }
}

#[inline]
fn len2(a: [f64; 3]) -> f64 {
    dot(a, a)
}

/// Gradient of the linear interpolant on a tetrahedron (Cramer's rule). Negating the values
/// negates it exactly, which the sign-inversion invariance relies on.
fn gradient(t: &[TV; 4]) -> [f64; 3] {
    let e1 = sub(t[1].pos, t[0].pos);
    let e2 = sub(t[2].pos, t[0].pos);
    let e3 = sub(t[3].pos, t[0].pos);
    let d = [
        t[1].val - t[0].val,
        t[2].val - t[0].val,
        t[3].val - t[0].val,
    ];
    let (c23, c31, c12) = (cross(e2, e3), cross(e3, e1), cross(e1, e2));
    let det = dot(e1, c23);
    [0, 1, 2].map(|k| (d[0] * c23[k] + d[1] * c31[k] + d[2] * c12[k]) / det)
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
