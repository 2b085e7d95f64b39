//! Geometry of the trilinear path's cells and surface pieces: point–triangle distance,
//! triangle area, the gradients a triangle's normal is taken from, normalisation.

use super::polyhedra::TV;
use glam::DVec3;

/// The squared distance from `p` to the triangle `t` (closest point by Voronoi regions,
/// Ericson, Real-Time Collision Detection 5.1.5).
pub(super) fn dist2_point_triangle(p: [f64; 3], t: [[f64; 3]; 3]) -> f64 {
    let p = DVec3::from(p);
    let [a, b, c] = t.map(DVec3::from);
    let d2 = |q: DVec3| p.distance_squared(q);
    let along = |o: DVec3, e: DVec3, s: f64| o + e * s;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2_) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2_ <= 0.0 {
        return d2(a);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return d2(b);
    }
    let vc = d1 * d4 - d3 * d2_;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return d2(along(a, ab, d1 / (d1 - d3)));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return d2(c);
    }
    let vb = d5 * d2_ - d1 * d6;
    if vb <= 0.0 && d2_ >= 0.0 && d6 <= 0.0 {
        return d2(along(a, ac, d2_ / (d2_ - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return d2(along(b, c - b, w));
    }
    let den = va + vb + vc;
    if den == 0.0 || !den.is_finite() {
        // A triangle without area (never passed in): the nearest vertex.
        return d2(a).min(d2(b)).min(d2(c));
    }
    let (v, w) = (vb / den, vc / den);
    d2(a + ab * v + ac * w)
}

/// Whether a triangle has an area (its edges are not parallel in floating point).
pub(super) fn has_area(p: [[f64; 3]; 3]) -> bool {
    let [a, b, c] = p.map(DVec3::from);
    (b - a).cross(c - a).length_squared() > 0.0
}

/// The gradient of the trilinear interpolant of cube `c` (corners as in
/// [`CUBE_FACES`](super::polyhedra::CUBE_FACES)) at
/// `x`. Negating the values negates it exactly.
pub(super) fn trilinear_gradient(c: &[TV; 8], x: [f64; 3]) -> [f64; 3] {
    let h = [0, 1, 2].map(|a| c[7].pos[a] - c[0].pos[a]);
    let u = [0, 1, 2].map(|a| ((x[a] - c[0].pos[a]) / h[a]).clamp(0.0, 1.0));
    let w = |k: usize, a: usize| if (k >> a) & 1 == 1 { u[a] } else { 1.0 - u[a] };
    [0, 1, 2].map(|a| {
        let mut d = 0.0;
        for (k, ck) in c.iter().enumerate() {
            let s = if (k >> a) & 1 == 1 { 1.0 } else { -1.0 };
            let mut p = s * ck.val;
            for b in 0..3 {
                if b != a {
                    p *= w(k, b);
                }
            }
            d += p;
        }
        d / h[a]
    })
}

/// The least-squares linear gradient of the values at the vertices `v` (the linear part of
/// the best affine fit): `M g = Σ (v − v̄)(x − x̄)` with `M = Σ (x − x̄)(x − x̄)ᵀ`. Negating
/// the values negates it exactly.
pub(super) fn fitted_gradient(v: &[TV]) -> [f64; 3] {
    let n = v.len() as f64;
    let xm = v
        .iter()
        .fold(DVec3::ZERO, |a, t| a + DVec3::from(t.pos) / n);
    let vm = v.iter().map(|t| t.val).sum::<f64>() / n;
    let mut m = [DVec3::ZERO; 3];
    let mut b = DVec3::ZERO;
    for t in v {
        let d = DVec3::from(t.pos) - xm;
        for r in 0..3 {
            b[r] += (t.val - vm) * d[r];
            for c in 0..3 {
                m[r][c] += d[r] * d[c];
            }
        }
    }
    let det = m[0].dot(m[1].cross(m[2]));
    if det == 0.0 {
        return [0.0; 3];
    }
    // Cramer's rule: column k of M replaced by b.
    [0, 1, 2].map(|k| {
        let mut x = m;
        for r in 0..3 {
            x[r][k] = b[r];
        }
        x[0].dot(x[1].cross(x[2])) / det
    })
}

/// `v` divided by its length (not multiplied by the reciprocal, as glam's normalisations
/// do), or zero where that is not finite and non-zero.
pub(super) fn unit(v: DVec3) -> DVec3 {
    let l = v.length();
    if l > 0.0 && l.is_finite() {
        v / l
    } else {
        DVec3::ZERO
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closest-point distance against a dense sampling of the triangle.
    #[test]
    fn point_triangle_distance() {
        let t = [[0.0, 0.0, 0.0], [2.0, 0.5, 0.0], [0.3, 1.7, 0.4]];
        let m = 200;
        for p in [
            [0.5, 0.5, 1.0],
            [-1.0, -1.0, 0.0],
            [3.0, 0.2, -0.5],
            [0.1, 3.0, 0.9],
            [1.5, 1.5, 0.2],
            [1.0, -0.7, 0.3],
            [-0.8, 0.9, -0.2],
        ] {
            let mut best = f64::INFINITY;
            for i in 0..=m {
                for j in 0..=m - i {
                    let (u, v) = (i as f64 / m as f64, j as f64 / m as f64);
                    let q = [0, 1, 2]
                        .map(|k| t[0][k] + u * (t[1][k] - t[0][k]) + v * (t[2][k] - t[0][k]));
                    best = best.min(DVec3::from(p).distance_squared(DVec3::from(q)));
                }
            }
            let d = dist2_point_triangle(p, t);
            assert!(
                d <= best + 1e-12 && best.sqrt() - d.sqrt() < 0.02,
                "{p:?}: {d} vs {best}"
            );
        }
    }
}
