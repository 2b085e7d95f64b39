//! Physical positions on the finest lattice, the one placement every consumer uses.

use super::KdTree;

/// Physical positions of finest-lattice vertices: `origin + i · h_finest` for vertex index
/// `i`, and `origin + k · (h_finest / 2)` for doubled indices `k` (vertices at even `k`, cell
/// and face centres at odd). Every level's vertices are placed through the finest lattice
/// (index `i · scale_l`), so one physical vertex has one floating-point position whichever
/// level's cell asks: slices and isosurfaces are watertight across level boundaries, welded
/// points bit-identical, and both consistent with [`KdTree::locate`], which uses the same
/// lattice.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FinestLattice {
    pub origin: [f64; 3],
    /// The finest level's spacing.
    pub hf: [f64; 3],
    /// Half of it, the step of doubled indices.
    pub half_h: [f64; 3],
}

impl FinestLattice {
    pub fn of(kd: &KdTree) -> FinestLattice {
        let h = kd.hierarchy();
        let hf = h.level(h.finest_level()).spacing;
        FinestLattice {
            origin: h.origin(),
            hf,
            half_h: hf.map(|x| 0.5 * x),
        }
    }

    /// Coordinate on axis `a` of the vertex with finest index `i`.
    #[inline]
    pub fn coord(&self, a: usize, i: i64) -> f64 {
        self.origin[a] + i as f64 * self.hf[a]
    }

    /// Position of the doubled finest-lattice index `k`.
    #[inline]
    pub fn at_doubled(&self, k: [i64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.origin[a] + k[a] as f64 * self.half_h[a])
    }
}
