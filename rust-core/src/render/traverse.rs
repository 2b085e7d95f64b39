//! Hierarchy traversal for raycasting (thesis 5.5.3, 5.5.4): the view-dependent cut of the kd
//! tree (adaptive block selection) and the front-to-back walk of one ray through the blocks.

use glam::DVec3;

use super::camera::Frame;
use crate::decompose::{Block, KdNode, KdTree};

/// Per kd node: whether a refined node is descended (its finer cells are rendered) or
/// rendered with its own level's cells. One decision per node and frame, never per ray,
/// so all rays see the same cut and there are no per-pixel level seams.
pub(crate) struct Cut {
    pub(crate) descend: Vec<bool>,
    /// Refined blocks rendered at their own level because of `lod_pixels` (not `max_level`).
    pub lod_blocks: u64,
}

/// Adaptive block selection (5.5.4): descend a refined block only if its level is below
/// `max_level` and its subgrid cells still project to at least `lod_pixels` pixels. The
/// projected size is that of a ball of the subgrid cell's diagonal centred at the block's
/// corner closest to the eye — the nearest cells project largest, so no visible cell of the
/// block is coarser on screen than the threshold allows. `lod_pixels = 0` always descends.
pub(crate) fn lod_cut(kd: &KdTree, frame: &Frame, max_level: usize, lod_pixels: f64) -> Cut {
    let h = kd.hierarchy();
    let descend: Vec<bool> = kd
        .nodes()
        .iter()
        .map(|n| match n {
            KdNode::Refined { block, .. } => {
                if block.level >= max_level {
                    return false;
                }
                if lod_pixels <= 0.0 {
                    return true;
                }
                let (lo, hi) = h.box_bounds(block.level, &block.cells);
                let (lo, hi) = (DVec3::from(lo), DVec3::from(hi));
                let corner = DVec3::select((frame.eye - lo).cmplt((hi - lo) * 0.5), lo, hi);
                let diag = DVec3::from(h.level(block.level + 1).spacing).length();
                diag * frame.pixels_per_unit(corner) >= lod_pixels
            }
            _ => false,
        })
        .collect();
    // Count the blocks the pixel test stops at among those the traversal reaches.
    let mut lod_blocks = 0;
    let mut stack: Vec<u32> = kd.root().into_iter().collect();
    while let Some(id) = stack.pop() {
        match kd.nodes()[id as usize] {
            KdNode::Leaf(_) => {}
            KdNode::Refined { block, child } => {
                if descend[id as usize] {
                    stack.push(child);
                } else if block.level < max_level {
                    lod_blocks += 1;
                }
            }
            KdNode::Split { lower, upper, .. } => stack.extend(lower.into_iter().chain(upper)),
        }
    }
    Cut {
        descend,
        lod_blocks,
    }
}

/// The (patch, search depth) pairs the cut renders: leaf blocks at the frame's depth
/// `max_level`, refined blocks the cut stops at with their own level.
pub(crate) fn rendered_patches(kd: &KdTree, cut: &Cut, max_level: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut stack: Vec<u32> = kd.root().into_iter().collect();
    while let Some(id) = stack.pop() {
        match kd.nodes()[id as usize] {
            KdNode::Leaf(b) => out.push((b.patch, max_level)),
            KdNode::Refined { block, child } => {
                if cut.descend[id as usize] {
                    stack.push(child);
                } else {
                    out.push((block.patch, block.level));
                }
            }
            KdNode::Split { lower, upper, .. } => stack.extend(lower.into_iter().chain(upper)),
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// A ray o + t·d with its reciprocal direction, computed once per ray for the slab tests of
/// all its blocks and kd planes (a division costs several multiplications).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ray {
    pub o: DVec3,
    pub d: DVec3,
    inv: DVec3,
}

impl Ray {
    #[inline]
    pub fn new(o: DVec3, d: DVec3) -> Ray {
        Ray {
            o,
            d,
            inv: d.recip(),
        }
    }

    /// The ray parameters [t0, t1] inside the box [lo, hi] (slab intersection); empty when
    /// t0 ≥ t1. Axes the ray runs parallel to only test the origin.
    #[inline]
    pub fn slab(&self, lo: DVec3, hi: DVec3) -> (f64, f64) {
        let (o, d) = (self.o, self.d);
        let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
        for a in 0..3 {
            if d[a] == 0.0 {
                if o[a] < lo[a] || o[a] > hi[a] {
                    return (1.0, 0.0);
                }
                continue;
            }
            let inv = self.inv[a];
            let (ta, tb) = ((lo[a] - o[a]) * inv, (hi[a] - o[a]) * inv);
            let (ta, tb) = if ta <= tb { (ta, tb) } else { (tb, ta) };
            t0 = t0.max(ta);
            t1 = t1.min(tb);
        }
        (t0, t1)
    }
}

/// What a ray visits: a block, the part [t0, t1] of the ray inside it, and whether the
/// block is a refined block rendered with its own (coarser) cells.
pub(crate) struct Segment {
    pub block: Block,
    pub t0: f64,
    pub t1: f64,
    pub coarse: bool,
}

/// "No node" in [`WalkTree`].
const NONE: u32 = u32::MAX;

/// The kd tree as one frame's rays walk it: the cut applied (a descended refined node is its
/// child, the others are blocks), split planes as world coordinates and block boxes as
/// world bounds, computed once per frame instead of at every visit of every ray. Compact
/// (24-byte nodes, no enum of whole blocks), so a walk touches few cache lines.
pub(crate) struct WalkTree {
    nodes: Vec<WalkNode>,
    blocks: Vec<WalkBlock>,
    root: u32,
}

#[derive(Clone, Copy)]
struct WalkNode {
    /// Split: the axis (0–2); a block: 3.
    axis: u8,
    /// Split: the plane's world coordinate.
    x: f64,
    /// Split: the lower and upper children (or [`NONE`]); a block: its index, unused.
    a: u32,
    b: u32,
}

struct WalkBlock {
    lo: DVec3,
    hi: DVec3,
    block: Block,
    coarse: bool,
}

impl WalkTree {
    pub fn new(kd: &KdTree, cut: &Cut) -> WalkTree {
        let h = kd.hierarchy();
        let origin = DVec3::from(h.origin());
        let hf = DVec3::from(h.level(h.finest_level()).spacing);
        let kn = kd.nodes();
        // A descended refined node walks on as its child.
        let resolve = |mut id: u32| loop {
            match kn[id as usize] {
                KdNode::Refined { child, .. } if cut.descend[id as usize] => id = child,
                _ => return id,
            }
        };
        let mut blocks = Vec::new();
        let nodes = kn
            .iter()
            .enumerate()
            .map(|(id, n)| {
                let (block, coarse) = match *n {
                    KdNode::Split {
                        axis,
                        plane,
                        lower,
                        upper,
                    } => {
                        let a = axis as usize;
                        return WalkNode {
                            axis,
                            x: origin[a] + plane as f64 * hf[a],
                            a: lower.map_or(NONE, resolve),
                            b: upper.map_or(NONE, resolve),
                        };
                    }
                    KdNode::Leaf(b) => (b, false),
                    KdNode::Refined { block, .. } => (block, !cut.descend[id]),
                };
                let (lo, hi) = h.box_bounds(block.level, &block.cells);
                blocks.push(WalkBlock {
                    lo: DVec3::from(lo),
                    hi: DVec3::from(hi),
                    block,
                    coarse,
                });
                WalkNode {
                    axis: 3,
                    x: 0.0,
                    a: blocks.len() as u32 - 1,
                    b: NONE,
                }
            })
            .collect();
        WalkTree {
            nodes,
            blocks,
            root: kd.root().map_or(NONE, resolve),
        }
    }
}

/// One node of a [`WalkTree`], for readers other than [`walk_ray`] (the GPU upload).
#[cfg(feature = "gpu")]
pub(crate) enum WalkItem<'a> {
    Split {
        axis: usize,
        /// The plane's world coordinate.
        x: f64,
        lower: Option<u32>,
        upper: Option<u32>,
    },
    Block {
        block: &'a Block,
        /// A refined block the cut renders with its own cells.
        coarse: bool,
    },
}

#[cfg(feature = "gpu")]
impl WalkTree {
    pub fn root(&self) -> Option<u32> {
        (self.root != NONE).then_some(self.root)
    }

    /// Node ids run over 0..len() (the kd tree's ids; descended refined nodes are never
    /// reached from the root).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn item(&self, id: u32) -> WalkItem<'_> {
        let n = &self.nodes[id as usize];
        let opt = |c: u32| (c != NONE).then_some(c);
        if n.axis < 3 {
            WalkItem::Split {
                axis: n.axis as usize,
                x: n.x,
                lower: opt(n.a),
                upper: opt(n.b),
            }
        } else {
            let wb = &self.blocks[n.a as usize];
            WalkItem::Block {
                block: &wb.block,
                coarse: wb.coarse,
            }
        }
    }
}

/// Walks the blocks hit by `ray` o + t·d, t ∈ [t0, t1], front to back (5.5.3: the tree "is
/// traversed in a front-to-back order, to allow for early-ray-termination"), calling
/// `visit` per block until it returns false. At a split the half holding the ray's start
/// comes first; halves the ray does not reach in [t0, t1] are skipped, so a ray costs the
/// blocks it hits, not the blocks of the frame. The segment of a block is the slab
/// intersection with its box, clipped to the interval of its kd region, so consecutive
/// segments neither overlap nor leave gaps beyond rounding.
pub(crate) fn walk_ray<F>(
    tree: &WalkTree,
    ray: &Ray,
    (t0, t1): (f64, f64),
    stack: &mut Vec<(u32, f64, f64)>,
    mut visit: F,
) where
    F: FnMut(Segment) -> bool,
{
    let (o, d, inv) = (ray.o, ray.d, ray.inv);
    stack.clear();
    if tree.root != NONE {
        stack.push((tree.root, t0, t1));
    }
    let push = |stack: &mut Vec<(u32, f64, f64)>, n: u32, a: f64, b: f64| {
        if n != NONE {
            stack.push((n, a, b));
        }
    };
    while let Some((id, tmin, tmax)) = stack.pop() {
        let n = tree.nodes[id as usize];
        if n.axis < 3 {
            let a = n.axis as usize;
            let x = n.x;
            let below_first = o[a] < x || (o[a] == x && d[a] <= 0.0);
            let (near, far) = if below_first { (n.a, n.b) } else { (n.b, n.a) };
            if d[a] == 0.0 {
                push(stack, near, tmin, tmax);
                continue;
            }
            let ts = (x - o[a]) * inv[a];
            if ts > tmax || ts <= 0.0 {
                push(stack, near, tmin, tmax);
            } else if ts < tmin {
                push(stack, far, tmin, tmax);
            } else {
                push(stack, far, ts, tmax);
                push(stack, near, tmin, ts);
            }
            continue;
        }
        let wb = &tree.blocks[n.a as usize];
        let (s0, s1) = ray.slab(wb.lo, wb.hi);
        let (a, b) = (s0.max(tmin), s1.min(tmax));
        if a < b
            && !visit(Segment {
                block: wb.block,
                t0: a,
                t1: b,
                coarse: wb.coarse,
            })
        {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Camera;
    use crate::synthetic::{generate, Rng, SynthParams};

    #[test]
    fn rays_visit_every_block_once_front_to_back() {
        let h = generate(&SynthParams {
            seed: 9,
            root_cells: [12, 10, 8],
            ratios: vec![[2; 3], [4; 3]],
            spheres: 3,
            band: 0.1,
            ..Default::default()
        })
        .unwrap();
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let (lo, hi) = (DVec3::from(lo), DVec3::from(hi));
        let mut rng = Rng::new(3);
        let mut stack = Vec::new();
        let mut segments = 0;
        for max_level in [h.finest_level(), 1, 0] {
            let cam = Camera::perspective([2.0, 1.5, 1.2], [0.5; 3], [0.0, 0.0, 1.0], 40.0, 8, 8);
            let frame = cam.frame().unwrap();
            let cut = lod_cut(&kd, &frame, max_level, 0.0);
            let tree = WalkTree::new(&kd, &cut);
            for _ in 0..300 {
                // Rays from outside and from inside the domain towards a point inside.
                let o = DVec3::new(rng.unit(), rng.unit(), rng.unit()) * 3.0 - DVec3::splat(1.0);
                let q = DVec3::new(rng.unit(), rng.unit(), rng.unit());
                let d = (q - o).normalize();
                let ray = Ray::new(o, d);
                let (a, b) = ray.slab(lo, hi);
                let a = a.max(0.0);
                if a >= b {
                    continue;
                }
                let mut t = a;
                walk_ray(&tree, &ray, (a, b), &mut stack, |s| {
                    assert!(
                        (s.t0 - t).abs() < 1e-9,
                        "gap or overlap at t = {t}: {}",
                        s.t0
                    );
                    assert!(s.t1 > s.t0);
                    let m = o + d * (0.5 * (s.t0 + s.t1));
                    let want = kd.locate(m.to_array(), max_level).unwrap();
                    assert_eq!(want, s.block, "segment midpoint lies in another block");
                    // Coarse: a refined block, i.e. not what the full depth finds there.
                    let full = kd.locate(m.to_array(), h.finest_level());
                    assert_eq!(s.coarse, full != Some(s.block));
                    t = s.t1;
                    segments += 1;
                    true
                });
                assert!((t - b).abs() < 1e-9, "ray ends at {t}, domain exit {b}");
            }
        }
        assert!(segments > 1000, "{segments} segments");
    }

    #[test]
    fn slab_handles_parallel_axes() {
        let (lo, hi) = (DVec3::ZERO, DVec3::ONE);
        let (a, b) = Ray::new(DVec3::new(0.5, 0.5, -1.0), DVec3::Z).slab(lo, hi);
        assert_eq!((a, b), (1.0, 2.0));
        let (a, b) = Ray::new(DVec3::new(1.5, 0.5, -1.0), DVec3::Z).slab(lo, hi);
        assert!(a >= b);
    }
}
