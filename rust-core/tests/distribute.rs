//! Hierarchies spread over processes (crate::distribute): for every split of the patches over
//! 2–4 processes (round robin as VTK's readers deal blocks, and contiguous runs), each process
//! copies in its halo and runs the algorithm on its part; the union of the parts must be the
//! serial output, triangle for triangle and bit for bit (contours of cell data by faces and
//! smooth, with and without the triangle reduction; of vertex data; slices; height fields;
//! cell → vertex resampling). The processes are simulated in one: the messages are the
//! vectors `outgoing` returns.

use std::sync::Arc;

use samr::decompose::KdTree;
use samr::distribute::{balanced, Distribution, HALO_WIDTH};
use samr::heightfield::height_field;
use samr::interp::cell_to_vertex;
use samr::iso::{contour_with_progress, IsoMode};
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox};
use samr::slice::slice;

/// The halo width the parts use: [`HALO_WIDTH`], or `SAMR_HALO` to see which widths the
/// tests tell apart (0 fails them).
fn halo_width() -> i64 {
    std::env::var("SAMR_HALO")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(HALO_WIDTH)
}

/// The builder of process `rank`: every level and patch, the samples of its own patches only.
fn part_builder(h: &Hierarchy, owner: &[u32], rank: u32) -> HierarchyBuilder {
    let mut b = HierarchyBuilder::new(h.origin());
    for lv in h.levels() {
        b.add_level(lv.spacing, lv.ratio);
    }
    for p in h.patches() {
        b.add_patch(p.level, p.cells).unwrap();
    }
    for f in h.fields() {
        let fid = b.add_field(&f.name, f.centering);
        for (id, p) in h.patches().iter().enumerate() {
            if owner[id] == rank {
                b.set_samples(fid, p.level, p.index_in_level, p.cells, f.data[id].clone())
                    .unwrap();
            }
        }
    }
    b
}

/// The parts of every process, after the exchange, and the samples moved: the samples of
/// patch `p` are on process `holder[p]`, its output is process `owner[p]`'s.
fn distribute(
    h: &Hierarchy,
    holder: &[u32],
    owner: &[u32],
    ranks: u32,
) -> (Vec<Arc<Hierarchy>>, u64) {
    let builders: Vec<HierarchyBuilder> = (0..ranks).map(|r| part_builder(h, holder, r)).collect();
    let mut plans: Vec<Distribution> = (0..ranks)
        .map(|r| {
            Distribution::new(
                builders[r as usize].structure().unwrap(),
                holder.to_vec(),
                owner.to_vec(),
                r,
                ranks,
                halo_width(),
            )
            .unwrap()
        })
        .collect();
    let mut moved = 0;
    for src in 0..ranks {
        for dst in 0..ranks {
            if src != dst {
                let m = plans[src as usize]
                    .outgoing(&builders[src as usize], dst)
                    .unwrap();
                moved += m.len() as u64;
                plans[dst as usize]
                    .incoming(&builders[dst as usize], src, &m)
                    .unwrap();
            }
        }
    }
    let parts = plans
        .into_iter()
        .zip(builders)
        .map(|(d, b)| d.finish(b).unwrap())
        .collect();
    (parts, moved)
}

type Tri = [[u64; 3]; 3];

/// Triangles by their corners' bits, each rotated to start at its smallest corner (the
/// orientation kept), sorted.
fn triangles(points: &[[f64; 3]], tris: &[[u32; 3]]) -> Vec<Tri> {
    let mut v: Vec<Tri> = tris
        .iter()
        .map(|t| {
            let mut q = t.map(|i| points[i as usize].map(f64::to_bits));
            let k = (0..3).min_by_key(|&k| q[k]).unwrap();
            q.rotate_left(k);
            q
        })
        .collect();
    v.sort_unstable();
    v
}

fn polygons(m: &samr::slice::SliceMesh) -> Vec<Vec<[u64; 3]>> {
    let mut v: Vec<Vec<[u64; 3]>> = m
        .polygons()
        .map(|p| {
            let mut q: Vec<[u64; 3]> = p
                .iter()
                .map(|&i| m.points[i as usize].map(f64::to_bits))
                .collect();
            let k = (0..q.len()).min_by_key(|&k| q[k]).unwrap();
            q.rotate_left(k);
            q
        })
        .collect();
    v.sort_unstable();
    v
}

/// Vertex values of a resampled hierarchy by (level, vertex), over the local patches.
fn vertex_values(h: &Hierarchy, name: &str) -> Vec<((usize, [i64; 3]), u64)> {
    let f = h.field(name).unwrap();
    let mut v = Vec::new();
    for (id, p) in h.patches().iter().enumerate() {
        if h.is_local(id) {
            let vb = IndexBox::new(p.cells.lo, p.cells.hi.map(|x| x + 1));
            for (i, c) in vb.cells().enumerate() {
                v.push(((p.level, c), f.data[id].get(i).to_bits()));
            }
        }
    }
    v.sort_unstable();
    v.dedup();
    v
}

/// Everything each algorithm makes of `h`, as sorted, comparable lists; the isovalues come
/// from `ranges`, the serial fields' ranges (a part's zeros would move them).
fn outputs(h: &Arc<Hierarchy>, ranges: &[(f64, f64)]) -> Vec<(String, Vec<Vec<u64>>)> {
    let kd = KdTree::build(h).unwrap();
    let flat = |t: Vec<Tri>| {
        t.into_iter()
            .map(|t| t.concat().to_vec())
            .collect::<Vec<_>>()
    };
    let mut out = Vec::new();
    for (f, &(lo, hi)) in h.fields().iter().zip(ranges) {
        let iso = [lo + 0.4 * (hi - lo), lo + 0.7 * (hi - lo)];
        let modes: &[IsoMode] = match f.centering {
            Centering::Cell => &[IsoMode::Faces, IsoMode::Smooth],
            Centering::Vertex => &[IsoMode::Smooth],
        };
        for &mode in modes {
            for reduce in [false, true] {
                let m = contour_with_progress(&kd, &f.name, &iso, mode, 99, reduce, &mut |_| true)
                    .unwrap();
                out.push((
                    format!("contour {} {mode:?} reduce={reduce}", f.name),
                    flat(triangles(&m.points, &m.triangles)),
                ));
            }
        }
        let s = slice(&kd, Some(&f.name), [0.43, 0.52, 0.5], [1.0, 0.3, 0.2], 99).unwrap();
        out.push((
            format!("slice {}", f.name),
            polygons(&s).into_iter().map(|p| p.concat()).collect(),
        ));
        for axis in 0..3 {
            let m = height_field(&kd, &f.name, axis, 0.47, 0.2, 99).unwrap();
            out.push((
                format!("height {} axis {axis}", f.name),
                flat(triangles(&m.points, &m.triangles)),
            ));
        }
        if f.centering == Centering::Cell {
            let r = cell_to_vertex(&kd, &f.name).unwrap();
            let v = vertex_values(&r, &f.name);
            out.push((
                format!("cell_to_vertex {}", f.name),
                v.into_iter()
                    .map(|((l, c), b)| vec![l as u64, c[0] as u64, c[1] as u64, c[2] as u64, b])
                    .collect(),
            ));
        }
    }
    out
}

fn check(h: &Arc<Hierarchy>, holder: &[u32], owner: &[u32], ranks: u32, what: &str) {
    let ranges: Vec<(f64, f64)> = h.fields().iter().map(|f| f.range()).collect();
    let serial = outputs(h, &ranges);
    let (parts, moved) = distribute(h, holder, owner, ranks);
    let mut union: Vec<Vec<Vec<u64>>> = vec![Vec::new(); serial.len()];
    for p in &parts {
        assert!(p.is_distributed() || ranks == 1);
        for (i, (_, o)) in outputs(p, &ranges).into_iter().enumerate() {
            union[i].extend(o);
        }
    }
    for ((name, s), mut u) in serial.iter().zip(union) {
        u.sort_unstable();
        if name.starts_with("cell_to_vertex") {
            u.dedup(); // a vertex on the faces between two processes' patches
        }
        assert!(
            !s.is_empty() || name.starts_with("height"),
            "{what}: {name} is empty"
        );
        assert_eq!(
            s.len(),
            u.len(),
            "{what}, {ranks} processes: {name}: serial {} elements, union {}",
            s.len(),
            u.len()
        );
        assert!(
            *s == u,
            "{what}, {ranks} processes: {name} differs from the serial output"
        );
    }
    let total: u64 = h
        .fields()
        .iter()
        .map(|f| f.data.iter().map(|s| s.len() as u64).sum::<u64>())
        .sum();
    println!("{what}, {ranks} processes: {moved} samples moved of {total}");
}

#[test]
fn union_of_the_parts_is_the_serial_output() {
    for (k, h) in samr::synthetic::test_set().unwrap().into_iter().enumerate() {
        let n = h.num_patches() as u32;
        // Round robin as VTK's readers deal the blocks, contiguous runs, and the balanced
        // owners taking the patches from round-robin holders.
        let rr = |ranks: u32| (0..n).map(|p| p % ranks).collect::<Vec<u32>>();
        let runs: Vec<u32> = (0..n).map(|p| p * 3 / n).collect();
        check(&h, &rr(2), &rr(2), 2, &format!("set {k} round robin"));
        check(&h, &runs, &runs, 3, &format!("set {k} runs"));
        check(
            &h,
            &rr(4),
            &balanced(&h, 4),
            4,
            &format!("set {k} balanced"),
        );
    }
}

#[test]
fn a_process_without_patches_and_a_single_process() {
    let h = &samr::synthetic::test_set().unwrap()[1];
    let n = h.num_patches() as u32;
    // Process 2 of 3 holds and owns nothing: its part is empty, the others' union is whole.
    let owner: Vec<u32> = (0..n).map(|p| p % 2).collect();
    check(h, &owner, &owner, 3, "no patches on process 2");
    let one = vec![0; n as usize];
    check(h, &one, &one, 1, "one process");
}

#[test]
fn balanced_owners_share_the_cells_and_move_what_the_surface_needs() {
    // Grids cut at 16 cells per axis, as AMR codes cut theirs: with balanced owners the cells
    // moved are a fraction of the data that halves when the linear size doubles (they grow
    // with the surface between the processes); round robin moves nearly all of it.
    for ranks in [2u32, 4] {
        let mut fraction = Vec::new();
        for size in [2i64, 4] {
            let mut p = samr::synthetic::test_params(7, vec![[2; 3], [2; 3]]);
            p.root_cells = [24 * size, 20 * size, 16 * size];
            let h = chop(&samr::synthetic::generate(&p).unwrap(), 16);
            let total: u64 = h.patches().iter().map(|p| p.cells.num_cells()).sum();
            let owner = balanced(&h, ranks);
            let mut cells = vec![0u64; ranks as usize];
            for (id, p) in h.patches().iter().enumerate() {
                cells[owner[id] as usize] += p.cells.num_cells();
            }
            let hi = *cells.iter().max().unwrap();
            assert!(hi as f64 <= 1.3 * total as f64 / ranks as f64, "{cells:?}");
            let s = part_builder(&h, &owner, 0).structure().unwrap();
            let moved = |o: &[u32]| -> u64 {
                (0..ranks)
                    .map(|r| {
                        Distribution::new(s.clone(), o.to_vec(), o.to_vec(), r, ranks, HALO_WIDTH)
                            .unwrap()
                            .counts()
                            .cells_received
                    })
                    .sum()
            };
            let rr: Vec<u32> = (0..h.num_patches() as u32).map(|p| p % ranks).collect();
            let (b, r) = (moved(&owner), moved(&rr));
            println!("{ranks} processes, {total} cells: balanced moves {b}, round robin {r}");
            assert!(b < r / 2, "balanced {b}, round robin {r}");
            fraction.push(b as f64 / total as f64);
        }
        assert!(
            fraction[1] < 0.6 * fraction[0],
            "{ranks} processes: {fraction:?}"
        );
    }
}

/// `h` with every patch cut into boxes of at most `max` cells per axis, as AMR codes cut
/// their grids (AMReX's max_grid_size).
fn chop(h: &Hierarchy, max: i64) -> Arc<Hierarchy> {
    let mut b = HierarchyBuilder::new(h.origin());
    for lv in h.levels() {
        b.add_level(lv.spacing, lv.ratio);
    }
    let fids: Vec<usize> = h
        .fields()
        .iter()
        .map(|f| b.add_field(&f.name, f.centering))
        .collect();
    for (id, p) in h.patches().iter().enumerate() {
        let c = p.cells;
        let n = [0, 1, 2].map(|a| (c.extent(a) + max - 1) / max);
        for t in IndexBox::new([0; 3], n.map(|v| v - 1)).cells() {
            let lo = [0, 1, 2].map(|a| c.lo[a] + t[a] * max);
            let hi = [0, 1, 2].map(|a| (lo[a] + max - 1).min(c.hi[a]));
            let piece = IndexBox::new(lo, hi);
            let i = b.add_patch(p.level, piece).unwrap();
            for (f, &fid) in h.fields().iter().zip(&fids) {
                let grow = |x: &IndexBox| match f.centering {
                    Centering::Cell => *x,
                    Centering::Vertex => IndexBox::new(x.lo, x.hi.map(|v| v + 1)),
                };
                let (from, keep) = (grow(&c), grow(&piece));
                let v = keep
                    .cells()
                    .map(|q| f.data[id].get(from.linear_index(q)))
                    .collect();
                b.set_samples(fid, p.level, i, piece, samr::model::Samples::from_f64(v))
                    .unwrap();
            }
        }
    }
    b.build().unwrap()
}

#[test]
fn bad_plans_are_errors() {
    let h = &samr::synthetic::test_set().unwrap()[0];
    let n = h.num_patches();
    let s = part_builder(h, &vec![0; n], 0).structure().unwrap();
    let zero = vec![0u32; n];
    assert!(Distribution::new(s.clone(), vec![0; n - 1], zero.clone(), 0, 2, 2).is_err());
    assert!(Distribution::new(s.clone(), zero.clone(), vec![2; n], 0, 2, 2).is_err());
    assert!(Distribution::new(s.clone(), zero.clone(), zero.clone(), 2, 2, 2).is_err());
    assert!(Distribution::new(s.clone(), zero.clone(), zero.clone(), 0, 2, -1).is_err());
    let owner: Vec<u32> = (0..n as u32).map(|p| p % 2).collect();
    let mut d = Distribution::new(s, owner.clone(), owner.clone(), 1, 2, 2).unwrap();
    let b = part_builder(h, &owner, 1);
    let e = d.incoming(&b, 0, &[1.0, 2.0]).unwrap_err();
    assert!(e.to_string().contains("expected"), "{e}");
    // A holder without the samples it is to send.
    let empty = HierarchyBuilder::new(h.origin());
    let mut b0 = part_builder(h, &owner, 0);
    let _ = &mut b0;
    let d0 = Distribution::new(
        part_builder(h, &owner, 0).structure().unwrap(),
        owner.clone(),
        owner,
        0,
        2,
        2,
    )
    .unwrap();
    let mut nofields = part_builder(h, &vec![1; n], 0);
    let _ = (&empty, &mut nofields);
    assert!(d0.outgoing(&part_builder(h, &vec![1; n], 0), 1).is_err());
}
