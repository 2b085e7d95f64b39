//! kd decomposition properties on generated unrestricted hierarchies (thesis 5.2).

use std::sync::Arc;

use samr::decompose::{classify_vertex, KdTree, NodeKind, VertexKind};
use samr::model::{Hierarchy, IndexBox};
use samr::synthetic::Rng;

fn hierarchies() -> Vec<Arc<Hierarchy>> {
    samr::synthetic::test_set().expect("generated hierarchies are valid")
}

/// Finest level ≤ max_level whose patches contain finest-lattice cell `c` (brute force).
fn brute_locate(
    h: &Hierarchy,
    kd: &KdTree,
    c: [i64; 3],
    max_level: usize,
) -> Option<(usize, usize)> {
    (0..=max_level.min(h.finest_level())).rev().find_map(|l| {
        let s = kd.scale(l);
        let cl = [0, 1, 2].map(|a| c[a].div_euclid(s[a]));
        h.level(l)
            .patches
            .iter()
            .find(|&&p| h.patch(p).cells.contains_cell(cl))
            .map(|&p| (l, p))
    })
}

#[test]
fn generated_hierarchies_are_unrestricted() {
    // Without level jumps > 1 the other tests would not exercise unrestricted hierarchies.
    let mut max_jump = 0;
    for h in hierarchies() {
        let kd = KdTree::build(&h).unwrap();
        for (_, kind, b) in kd.blocks(h.finest_level()) {
            if kind != NodeKind::Leaf {
                continue;
            }
            for v in IndexBox::new(b.cells.lo, b.cells.hi.map(|x| x + 1)).cells() {
                if let Some(c) = classify_vertex(&kd, b.level, v, h.finest_level()) {
                    max_jump = max_jump.max(c.finest_level - c.coarsest_level);
                }
            }
        }
    }
    assert!(
        max_jump >= 2,
        "largest level jump between neighbours only {max_jump}"
    );
}

#[test]
fn blocks_tile_each_level_exactly() {
    for h in hierarchies() {
        let kd = KdTree::build(&h).unwrap();
        let blocks = kd.blocks(h.finest_level());
        for l in 0..h.num_levels() {
            let lb: Vec<_> = blocks.iter().filter(|b| b.2.level == l).collect();
            let level_cells: u64 = h
                .level(l)
                .patches
                .iter()
                .map(|&p| h.patch(p).cells.num_cells())
                .sum();
            let block_cells: u64 = lb.iter().map(|b| b.2.cells.num_cells()).sum();
            assert_eq!(
                block_cells, level_cells,
                "level {l}: blocks do not cover the level"
            );
            for (i, a) in lb.iter().enumerate() {
                assert!(
                    h.patch(a.2.patch).cells.contains_box(&a.2.cells),
                    "block outside its patch"
                );
                for b in &lb[i + 1..] {
                    assert!(
                        a.2.cells.intersect(&b.2.cells).is_none(),
                        "level {l}: blocks overlap"
                    );
                }
            }
            // Refined blocks are exactly the covered cells, leaves exactly the uncovered ones.
            for b in &lb {
                let p = h.patch(b.2.patch);
                let mask = h.covered_mask(b.2.patch);
                let refined = b.1 == NodeKind::Refined;
                for c in b.2.cells.cells() {
                    assert_eq!(
                        mask[p.cells.linear_index(c)],
                        refined,
                        "level {l}: block {} mixes refined and unrefined cells",
                        b.2.cells
                    );
                }
            }
        }
        let leaves = blocks
            .iter()
            .filter(|b| b.1 == NodeKind::Leaf)
            .map(|b| b.2.cells.num_cells())
            .sum::<u64>();
        assert_eq!(leaves, h.leaf_cell_count());
    }
}

#[test]
fn point_location_equals_brute_force() {
    let mut rng = Rng::new(99);
    for h in hierarchies() {
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        for i in 0..20_000 {
            // Some points slightly outside the domain.
            let p = [0, 1, 2].map(|a| lo[a] - 0.02 + (hi[a] - lo[a] + 0.04) * rng.unit());
            let max_level = i % h.num_levels();
            let c = kd.finest_cell(p);
            let got = kd.locate(p, max_level).map(|b| (b.level, b.patch));
            assert_eq!(
                got,
                brute_locate(&h, &kd, c, max_level),
                "point {p:?} max level {max_level}"
            );
        }
    }
}

/// `touching` returns exactly the cut tree's leaf blocks whose closed boxes meet a query box
/// (brute force over `blocks`), each once.
#[test]
fn touching_blocks_equal_brute_force() {
    let mut rng = Rng::new(7);
    for h in hierarchies() {
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        let s = kd.scale(0);
        let extent = [0, 1, 2].map(|a| {
            let hf = h.level(h.finest_level()).spacing[a];
            ((hi[a] - lo[a]) / hf).round() as i64
        });
        for i in 0..300 {
            let max_level = i % h.num_levels();
            let leaves: Vec<(u32, [i64; 3], [i64; 3])> = kd
                .blocks(max_level)
                .into_iter()
                .filter(|(_, k, b)| *k == NodeKind::Leaf || b.level >= max_level)
                .map(|(id, _, b)| {
                    let sc = kd.scale(b.level);
                    (
                        id,
                        [0, 1, 2].map(|a| b.cells.lo[a] * sc[a]),
                        [0, 1, 2].map(|a| (b.cells.hi[a] + 1) * sc[a]),
                    )
                })
                .collect();
            let q0 = [0, 1, 2].map(|a| (rng.unit() * (extent[a] + 2) as f64) as i64 - 1);
            let q1 = [0, 1, 2].map(|a| q0[a] + (rng.unit() * 2.0 * s[a] as f64) as i64);
            let mut got = Vec::new();
            kd.touching(q0, q1, max_level, &mut |id, _| got.push(id));
            got.sort_unstable();
            let mut want: Vec<u32> = leaves
                .iter()
                .filter(|(_, l, u)| (0..3).all(|a| l[a] <= q1[a] && q0[a] <= u[a]))
                .map(|x| x.0)
                .collect();
            want.sort_unstable();
            assert_eq!(got, want, "box {q0:?}..{q1:?} depth {max_level}");
        }
    }
}

#[test]
fn visibility_order_never_puts_an_occluder_later() {
    let mut rng = Rng::new(5);
    for h in hierarchies().into_iter().take(3) {
        let kd = KdTree::build(&h).unwrap();
        let (lo, hi) = h.domain_bounds();
        for _ in 0..6 {
            let eye = [0, 1, 2].map(|a| lo[a] - 1.0 + (hi[a] - lo[a] + 2.0) * rng.unit());
            let order = kd.visibility_order(eye, h.finest_level(), false);
            let rank = |l: usize, p: usize, b: &IndexBox| {
                order
                    .iter()
                    .position(|o| o.level == l && o.patch == p && o.cells == *b)
            };
            // March rays from the eye: the blocks met along a ray must appear in increasing rank.
            for _ in 0..300 {
                let target = [0, 1, 2].map(|a| lo[a] + (hi[a] - lo[a]) * rng.unit());
                let mut last = None::<usize>;
                for k in 0..2000 {
                    let t = k as f64 / 2000.0 * 3.0;
                    let p = [0, 1, 2].map(|a| eye[a] + (target[a] - eye[a]) * t);
                    let Some(b) = kd.locate(p, h.finest_level()) else {
                        continue;
                    };
                    let r =
                        rank(b.level, b.patch, &b.cells).expect("located block is in the order");
                    if let Some(prev) = last {
                        assert!(
                            r >= prev,
                            "block met later along a ray comes earlier in the order"
                        );
                    }
                    last = Some(r);
                }
            }
            let back = kd.visibility_order(eye, h.finest_level(), true);
            assert_eq!(back.iter().rev().copied().collect::<Vec<_>>(), order);
        }
    }
}

#[test]
fn vertex_classes_match_brute_force() {
    for h in hierarchies().into_iter().take(3) {
        let kd = KdTree::build(&h).unwrap();
        let f = h.finest_level();
        let (mut dangling, mut boundary) = (0, 0);
        for (_, kind, b) in kd.blocks(f) {
            if kind != NodeKind::Leaf {
                continue;
            }
            let s = kd.scale(b.level);
            for v in IndexBox::new(b.cells.lo, b.cells.hi.map(|x| x + 1)).cells() {
                let got = classify_vertex(&kd, b.level, v, f).unwrap();
                let vf = [0, 1, 2].map(|a| v[a] * s[a]);
                let mut levels = Vec::new();
                let mut dang = false;
                for o in 0..8 {
                    let c = [0, 1, 2].map(|a| vf[a] - 1 + ((o >> a) & 1) as i64);
                    if let Some((l, _)) = brute_locate(&h, &kd, c, f) {
                        levels.push(l);
                        let sl = kd.scale(l);
                        dang |= (0..3).any(|a| vf[a] % sl[a] != 0);
                    }
                }
                let expect = if dang {
                    VertexKind::Dangling
                } else if levels.iter().all(|&l| l == b.level) {
                    VertexKind::Interior
                } else {
                    VertexKind::LevelBoundary
                };
                assert_eq!(got.kind, expect, "vertex {v:?} on level {}", b.level);
                assert_eq!(got.on_domain_boundary, levels.len() < 8);
                dangling += (expect == VertexKind::Dangling) as usize;
                boundary += (expect == VertexKind::LevelBoundary) as usize;
            }
        }
        assert!(dangling > 0 && boundary > 0);
    }
}

/// The tree of the cell → vertex resampling (same levels and patches) shares the nodes of
/// the input's tree and answers point location the same; another layout is an error.
#[test]
fn trees_of_one_layout_share_their_nodes() {
    let set = hierarchies();
    for (i, h) in set.iter().enumerate() {
        let kd = KdTree::build(h).unwrap();
        assert!(!kd.is_shared());
        let rh = samr::interp::cell_to_vertex(&kd, "cell").unwrap();
        let rkd = kd.shared_with(&rh).unwrap();
        assert!(kd.is_shared() && rkd.is_shared());
        assert_eq!(rkd.nodes(), KdTree::build(&rh).unwrap().nodes(), "h{i}");
        assert!(Arc::ptr_eq(rkd.hierarchy(), &rh));
        let other = &set[(i + 1) % set.len()];
        assert!(kd.shared_with(other).is_err(), "h{i}: another layout");
    }
}

/// Exact block cover, checked in time linear in the cells: per level, every cell of every
/// patch lies in exactly one block of that patch; refined blocks are exactly the covered
/// cells and leaves the others; and `locate_cell` on one finest cell per leaf block finds it.
fn assert_exact_cover(h: &Hierarchy, kd: &KdTree) {
    let blocks = kd.blocks(h.finest_level());
    let mut count: Vec<Vec<u8>> = h
        .patches()
        .iter()
        .map(|p| vec![0; p.cells.num_cells() as usize])
        .collect();
    let masks: Vec<Vec<bool>> = (0..h.num_patches()).map(|p| h.covered_mask(p)).collect();
    for (_, kind, b) in &blocks {
        let p = h.patch(b.patch);
        assert_eq!(p.level, b.level, "block {} on the wrong level", b.cells);
        assert!(p.cells.contains_box(&b.cells), "block outside its patch");
        for c in b.cells.cells() {
            let i = p.cells.linear_index(c);
            count[b.patch][i] += 1;
            assert_eq!(
                masks[b.patch][i],
                *kind == NodeKind::Refined,
                "level {}: block {} mixes refined and unrefined cells",
                b.level,
                b.cells
            );
        }
        if *kind == NodeKind::Leaf {
            let s = kd.scale(b.level);
            let c = [0, 1, 2].map(|a| b.cells.hi[a] * s[a] + s[a] - 1);
            assert_eq!(kd.locate_cell(c, h.finest_level()), Some(*b));
        }
    }
    for (p, cs) in count.iter().enumerate() {
        assert!(
            cs.iter().all(|&n| n == 1),
            "patch {p}: a cell in {} blocks",
            cs.iter().find(|&&n| n != 1).unwrap_or(&0)
        );
    }
    let leaves: u64 = blocks
        .iter()
        .filter(|b| b.1 == NodeKind::Leaf)
        .map(|b| b.2.cells.num_cells())
        .sum();
    assert_eq!(leaves, h.leaf_cell_count());
}

/// The shape of issue 19's cost probe: 10⁵ level-1 patches of 2³ cells, one per cell of a
/// single 50×50×40 level-0 patch. Near-linear model and kd builds take about a second in a
/// release build (the former candidate scan took about a minute); no time is asserted.
#[test]
fn hundred_thousand_patches_are_covered_exactly() {
    let h = samr::synthetic::patch_per_cell_builder([50, 50, 40])
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(h.num_patches(), 100_001);
    assert_eq!(h.nesting().children(0).len(), 100_000);
    let kd = KdTree::build(&h).unwrap();
    assert_exact_cover(&h, &kd);
    let leaves = kd
        .blocks(1)
        .iter()
        .filter(|b| b.1 == NodeKind::Leaf)
        .count();
    assert_eq!(leaves, 100_000, "one leaf block per fine patch");
    // Every finest cell lies in the fine patch over its coarse cell (patch ids follow the
    // coarse cells, x fastest, after the level-0 patch).
    let mut rng = Rng::new(19);
    for _ in 0..2000 {
        let c = [100, 100, 80].map(|n| rng.below(n) as i64);
        let b = kd.locate_cell(c, 1).unwrap();
        let k = (c[0] / 2 + 50 * (c[1] / 2 + 50 * (c[2] / 2))) as usize;
        assert_eq!((b.level, b.patch), (1, 1 + k));
    }
}

/// A 30-level deep zoom (yt's DeeplyNestedZoom kind): one 16³ patch per level over the
/// central half of the one below; finest-lattice coordinates reach 2²⁹·16.
#[test]
fn thirty_level_zoom_is_covered_exactly() {
    let h = samr::synthetic::deep_zoom_builder(30, 16)
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(h.num_levels(), 30);
    let kd = KdTree::build(&h).unwrap();
    assert_exact_cover(&h, &kd);
    // The domain's centre lies in the finest patch, a corner cell in the root.
    let mid = kd.scale(0).map(|s| s * 8);
    assert_eq!(kd.locate_cell(mid, 29).map(|b| b.level), Some(29));
    assert_eq!(kd.locate_cell([0; 3], 29).map(|b| b.level), Some(0));
    for m in [0, 7, 15, 29] {
        assert_eq!(kd.locate_cell(mid, m).map(|b| b.level), Some(m));
    }
}
