//! Berger–Rigoutsos clustering of tagged cells into refinement boxes.
//!
//! Block-structured AMR refines a level by covering the cells flagged for
//! refinement ("tags") with a small set of disjoint, logically rectangular
//! boxes. Covering every tag with one box wastes work on untagged cells;
//! covering every tag with its own box drowns the hierarchy in bookkeeping.
//! Berger & Rigoutsos (1991), summarised in thesis section 2.2.3
//! (eq. 2.6–2.9), balance the two by recursive bisection steered by
//! *signatures* (eq. 2.8): per-axis histograms of the tags. Zeros in a
//! signature are gaps between clusters ("holes"), and sign changes of the
//! signature's discrete Laplacian (eq. 2.9) mark edges of clusters
//! ("inflections"); both are natural planes to cut along.
//!
//! The implementation works on an explicit stack of sub-boxes so deep
//! recursion cannot overflow the call stack, computes all three signatures of
//! a sub-box in a single pass over its cells, and sorts the result so the
//! output is identical on every run.

use std::cmp::Reverse;

use crate::model::IndexBox;
use crate::Error;

/// Refinement tags over a box of one level.
///
/// `tags` is stored x fastest, then y, then z, and has exactly
/// `domain.num_cells()` entries.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TagMask {
    pub domain: IndexBox,
    pub tags: Vec<bool>,
}

impl TagMask {
    /// Builds a mask, checking that `tags` has one entry per cell of a
    /// non-empty `domain`; a mismatch would make every later index wrong, so
    /// it is rejected up front.
    pub fn new(domain: IndexBox, tags: Vec<bool>) -> Result<Self, Error> {
        Self::new_checked(domain, tags).map_err(Error::InvalidArgument)
    }

    fn new_checked(domain: IndexBox, tags: Vec<bool>) -> Result<Self, String> {
        let expected = checked_num_cells(&domain)?;
        if tags.len() != expected {
            return Err(format!(
                "tag mask length mismatch: domain lo={:?} hi={:?} has {expected} cells \
                 (expected length {expected}), but {} tags were given",
                domain.lo,
                domain.hi,
                tags.len()
            ));
        }
        Ok(Self { domain, tags })
    }
}

/// Tuning knobs of the clustering (thesis section 2.2.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterParams {
    /// Minimum fraction tagged/total cells at which a box is accepted
    /// without further splitting. Must lie in (0, 1].
    pub efficiency: f64,
    /// No split may create a piece thinner than this along the split axis;
    /// it bounds the number (and the overhead) of tiny boxes. Must be ≥ 1.
    pub min_extent: i64,
}

impl Default for ClusterParams {
    fn default() -> Self {
        Self {
            efficiency: 0.85,
            min_extent: 8,
        }
    }
}

impl ClusterParams {
    /// Rejects parameters for which the algorithm is meaningless: an
    /// efficiency outside (0, 1] (NaN included) or a non-positive
    /// `min_extent`, which would permit empty pieces.
    pub fn validate(&self) -> Result<(), Error> {
        self.check().map_err(Error::InvalidArgument)
    }

    fn check(&self) -> Result<(), String> {
        if !(self.efficiency > 0.0 && self.efficiency <= 1.0) {
            return Err(format!(
                "cluster efficiency must be in (0, 1], got {}",
                self.efficiency
            ));
        }
        if self.min_extent < 1 {
            return Err(format!(
                "cluster min_extent must be >= 1, got {}",
                self.min_extent
            ));
        }
        Ok(())
    }
}

/// Whether `b` is large enough that at least one split respecting
/// `params.min_extent` exists, i.e. some axis has extent ≥ 2·min_extent.
///
/// A box that is below the efficiency threshold but can be split is always
/// split (hole, inflection or bisection), so every output box either meets
/// the threshold or fails this test.
pub(crate) fn can_split(b: &IndexBox, params: &ClusterParams) -> bool {
    let twice = params.min_extent.saturating_mul(2);
    !b.is_empty() && (0..3).any(|a| b.extent(a) >= twice)
}

/// Clusters the tags of `mask` into disjoint boxes (Berger & Rigoutsos 1991,
/// thesis section 2.2.3).
///
/// Each sub-box, starting with the whole domain, is processed as follows:
/// 1. compute the signatures (eq. 2.8) — tag counts per slice, per axis;
/// 2. prune it to the bounding box of its tags (exterior zero signature
///    entries); a box without tags is dropped;
/// 3. accept it if tagged/total ≥ `efficiency`;
/// 4. otherwise cut at an interior signature zero (hole) closest to the
///    centre, else at the strongest sign change of the signature Laplacian
///    (eq. 2.9), else bisect the longest axis — always only through planes
///    that leave both pieces at least `min_extent` thick; if none exists the
///    box is accepted as is.
///
/// The result covers every tagged cell exactly once, is deterministic, and is
/// sorted by (lo z, lo y, lo x).
pub fn berger_rigoutsos(mask: &TagMask, params: &ClusterParams) -> Result<Vec<IndexBox>, Error> {
    cluster_boxes(mask, params).map_err(Error::InvalidArgument)
}

fn cluster_boxes(mask: &TagMask, params: &ClusterParams) -> Result<Vec<IndexBox>, String> {
    params.check()?;
    // The fields are public, so re-check the invariant `TagMask::new` holds.
    let layout = Layout::new(mask)?;
    let min_extent = usize::try_from(params.min_extent).unwrap_or(usize::MAX);

    let mut out = Vec::new();
    let mut stack = vec![mask.domain];
    let mut sig: [Vec<u64>; 3] = Default::default();
    while let Some(b) = stack.pop() {
        let tagged = layout.signatures(&mask.tags, &b, &mut sig)?;
        if tagged == 0 {
            continue;
        }
        let Some((pruned, ranges)) = prune(&b, &sig) else {
            continue;
        };
        // Pruning only removes slices without tags, so the signatures of the
        // pruned box are sub-slices of the ones just computed.
        let views = [
            &sig[0][ranges[0].0..=ranges[0].1],
            &sig[1][ranges[1].0..=ranges[1].1],
            &sig[2][ranges[2].0..=ranges[2].1],
        ];
        let eff = tagged as f64 / pruned.num_cells() as f64;
        // Too small to split along any axis (step 6): accept as is.
        if eff >= params.efficiency || !can_split(&pruned, params) {
            out.push(pruned);
            continue;
        }
        match choose_split(views, min_extent) {
            Some(s) => {
                let (left, right) = split_box(&pruned, s.axis, s.k);
                stack.push(right);
                stack.push(left);
            }
            None => out.push(pruned),
        }
    }
    // Disjoint non-empty boxes have distinct lower corners, so this key is a
    // total order and the output does not depend on processing order.
    out.sort_unstable_by_key(|b| (b.lo[2], b.lo[1], b.lo[0]));
    Ok(out)
}

/// Number of cells of `b`, computed with overflow checks so that absurd
/// coordinates produce an error instead of a panic.
fn checked_num_cells(b: &IndexBox) -> Result<usize, String> {
    if b.is_empty() {
        return Err(format!(
            "tag mask domain is empty: lo={:?} hi={:?}",
            b.lo, b.hi
        ));
    }
    let too_large = || {
        format!(
            "tag mask domain lo={:?} hi={:?} has too many cells",
            b.lo, b.hi
        )
    };
    let mut n: usize = 1;
    for a in 0..3 {
        let e = b.hi[a]
            .checked_sub(b.lo[a])
            .and_then(|d| d.checked_add(1))
            .and_then(|e| usize::try_from(e).ok())
            .ok_or_else(too_large)?;
        n = n.checked_mul(e).ok_or_else(too_large)?;
    }
    Ok(n)
}

/// Memory layout of a validated mask: domain origin and x/y extents.
struct Layout {
    lo: [i64; 3],
    nx: usize,
    ny: usize,
}

impl Layout {
    fn new(mask: &TagMask) -> Result<Self, String> {
        let expected = checked_num_cells(&mask.domain)?;
        if mask.tags.len() != expected {
            return Err(format!(
                "tag mask length mismatch: expected {expected} tags for domain lo={:?} hi={:?}, \
                 got {}",
                mask.domain.lo,
                mask.domain.hi,
                mask.tags.len()
            ));
        }
        // Extents are non-negative and fit in usize: checked above.
        Ok(Self {
            lo: mask.domain.lo,
            nx: mask.domain.extent(0) as usize,
            ny: mask.domain.extent(1) as usize,
        })
    }

    /// Fills `sig[a][i]` with the number of tags in slice `i` of `b`
    /// perpendicular to axis `a` (signature, eq. 2.8) and returns the total
    /// tag count. One pass over the cells of `b`: each x-row updates the x
    /// signature cell by cell and the y/z signatures with its row sum.
    /// `b` must lie inside the domain.
    fn signatures(
        &self,
        tags: &[bool],
        b: &IndexBox,
        sig: &mut [Vec<u64>; 3],
    ) -> Result<u64, String> {
        for (a, s) in sig.iter_mut().enumerate() {
            s.clear();
            s.resize(b.extent(a) as usize, 0);
        }
        let [sx, sy, sz] = sig;
        let ox = (b.lo[0] - self.lo[0]) as usize;
        let nx = sx.len();
        let mut total = 0u64;
        for (sz_i, z) in sz.iter_mut().zip(b.lo[2]..=b.hi[2]) {
            let plane = (z - self.lo[2]) as usize * self.ny;
            let mut plane_count = 0u64;
            for (sy_i, y) in sy.iter_mut().zip(b.lo[1]..=b.hi[1]) {
                let start = (plane + (y - self.lo[1]) as usize) * self.nx + ox;
                let row = tags.get(start..start + nx).ok_or_else(|| {
                    format!(
                        "sub-box lo={:?} hi={:?} lies outside the tag mask",
                        b.lo, b.hi
                    )
                })?;
                let mut row_count = 0u64;
                for (s, &t) in sx.iter_mut().zip(row) {
                    let v = u64::from(t);
                    *s += v;
                    row_count += v;
                }
                *sy_i += row_count;
                plane_count += row_count;
            }
            *sz_i = plane_count;
            total += plane_count;
        }
        Ok(total)
    }
}

/// Shrinks `b` to the bounding box of its tags by dropping the leading and
/// trailing zero entries of each signature (step 2 of the algorithm in
/// section 2.2.3). Returns the pruned box and, per axis, the inclusive index
/// range of the kept signature entries; `None` if some signature is all zero.
fn prune(b: &IndexBox, sig: &[Vec<u64>; 3]) -> Option<(IndexBox, [(usize, usize); 3])> {
    let mut out = *b;
    let mut ranges = [(0, 0); 3];
    for a in 0..3 {
        let first = sig[a].iter().position(|&s| s != 0)?;
        let last = sig[a].iter().rposition(|&s| s != 0)?;
        out.lo[a] = b.lo[a] + first as i64;
        out.hi[a] = b.lo[a] + last as i64;
        ranges[a] = (first, last);
    }
    Some((out, ranges))
}

/// Which rule of section 2.2.3 produced a split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SplitKind {
    Hole,
    Inflection,
    Bisect,
}

/// A cut of a box along `axis` between slice `k - 1` and slice `k`
/// (0-based within the box): pieces have extents `k` and `n - k`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Split {
    axis: usize,
    k: usize,
    kind: SplitKind,
}

/// Admissible cut positions for a box side of `n` cells: both pieces must be
/// at least `m` thick, so `k ∈ [m, n − m]`.
fn admissible(n: usize, m: usize) -> Option<(usize, usize)> {
    if m >= 1 && n >= m.saturating_mul(2) {
        Some((m, n - m))
    } else {
        None
    }
}

/// Twice the distance of cut `k` from the centre of a side of `n` cells
/// (doubled to stay in integers).
fn centre_distance(n: usize, k: usize) -> usize {
    (2 * k).abs_diff(n)
}

/// Picks the split plane of a pruned box from its signatures, or `None` if
/// no plane keeps both pieces at least `m` thick.
///
/// Preference follows Berger & Rigoutsos (section 2.2.3): a hole (zero
/// signature entry) separates clusters without cutting through tags, so it
/// wins; among holes the cut closest to the centre keeps the pieces balanced.
/// Without holes, the strongest sign change of the Laplacian (eq. 2.9) marks
/// the sharpest edge of a cluster. Failing both, bisecting the longest axis
/// still makes progress towards efficient boxes. Ties are broken by centre
/// distance, then lower axis, then lower cut, so the choice is deterministic.
fn choose_split(sigs: [&[u64]; 3], m: usize) -> Option<Split> {
    // Holes: a cut face adjacent to a zero slice. The box is pruned, so the
    // first and last entries are non-zero and every zero is interior.
    let mut best_hole: Option<(usize, usize, usize)> = None;
    for (axis, s) in sigs.iter().enumerate() {
        let Some((k0, k1)) = admissible(s.len(), m) else {
            continue;
        };
        for k in k0..=k1 {
            if s[k - 1] == 0 || s[k] == 0 {
                let key = (centre_distance(s.len(), k), axis, k);
                if best_hole.is_none_or(|b| key < b) {
                    best_hole = Some(key);
                }
            }
        }
    }
    if let Some((_, axis, k)) = best_hole {
        return Some(Split {
            axis,
            k,
            kind: SplitKind::Hole,
        });
    }

    // Inflections: Δ(i) = S(i+1) − 2S(i) + S(i−1) (eq. 2.9) for interior i.
    // A sign change between Δ(k−1) and Δ(k) puts the cut between slices
    // k−1 and k; its strength is |Δ(k) − Δ(k−1)|.
    let mut best_infl: Option<(Reverse<u128>, usize, usize, usize)> = None;
    let mut lap: Vec<i128> = Vec::new();
    for (axis, s) in sigs.iter().enumerate() {
        let n = s.len();
        let Some((k0, k1)) = admissible(n, m) else {
            continue;
        };
        if n < 4 {
            continue;
        }
        lap.clear();
        // lap[j] = Δ(j + 1), j = 0..n-3.
        lap.extend(
            s.windows(3)
                .map(|w| i128::from(w[2]) - 2 * i128::from(w[1]) + i128::from(w[0])),
        );
        for k in k0.max(2)..=k1.min(n - 2) {
            let d0 = lap[k - 2];
            let d1 = lap[k - 1];
            if (d0 < 0 && d1 > 0) || (d0 > 0 && d1 < 0) {
                let key = (
                    Reverse((d1 - d0).unsigned_abs()),
                    centre_distance(n, k),
                    axis,
                    k,
                );
                if best_infl.is_none_or(|b| key < b) {
                    best_infl = Some(key);
                }
            }
        }
    }
    if let Some((_, _, axis, k)) = best_infl {
        return Some(Split {
            axis,
            k,
            kind: SplitKind::Inflection,
        });
    }

    // Bisection of the longest axis (lowest axis on ties).
    let mut axis = 0;
    for a in 1..3 {
        if sigs[a].len() > sigs[axis].len() {
            axis = a;
        }
    }
    let n = sigs[axis].len();
    admissible(n, m).map(|_| Split {
        axis,
        k: n / 2,
        kind: SplitKind::Bisect,
    })
}

/// Cuts `b` along `axis` between its local slices `k − 1` and `k`.
fn split_box(b: &IndexBox, axis: usize, k: usize) -> (IndexBox, IndexBox) {
    let cut = b.lo[axis] + k as i64;
    let mut left = *b;
    let mut right = *b;
    left.hi[axis] = cut - 1;
    right.lo[axis] = cut;
    (left, right)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tiny deterministic xorshift64 generator (no external crates).
    struct XorShift(u64);

    impl XorShift {
        fn new(seed: u64) -> Self {
            Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
        }
        fn next(&mut self) -> u64 {
            let mut x = self.0;
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            self.0 = x;
            x
        }
        /// Uniform in [lo, hi].
        fn range(&mut self, lo: i64, hi: i64) -> i64 {
            lo + (self.next() % (hi - lo + 1) as u64) as i64
        }
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn mask_from_fn(domain: IndexBox, mut f: impl FnMut([i64; 3]) -> bool) -> TagMask {
        let mut tags = Vec::with_capacity(domain.num_cells() as usize);
        for z in domain.lo[2]..=domain.hi[2] {
            for y in domain.lo[1]..=domain.hi[1] {
                for x in domain.lo[0]..=domain.hi[0] {
                    tags.push(f([x, y, z]));
                }
            }
        }
        TagMask::new(domain, tags).expect("valid mask")
    }

    fn index(domain: &IndexBox, c: [i64; 3]) -> usize {
        let nx = domain.extent(0);
        let ny = domain.extent(1);
        ((c[2] - domain.lo[2]) * ny * nx + (c[1] - domain.lo[1]) * nx + (c[0] - domain.lo[0]))
            as usize
    }

    fn cells(b: &IndexBox) -> impl Iterator<Item = [i64; 3]> + '_ {
        (b.lo[2]..=b.hi[2]).flat_map(move |z| {
            (b.lo[1]..=b.hi[1]).flat_map(move |y| (b.lo[0]..=b.hi[0]).map(move |x| [x, y, z]))
        })
    }

    fn count_tags(mask: &TagMask, b: &IndexBox) -> u64 {
        cells(b)
            .filter(|&c| mask.tags[index(&mask.domain, c)])
            .count() as u64
    }

    fn random_domain(rng: &mut XorShift, max_extent: i64) -> IndexBox {
        let lo = [0; 3].map(|_| rng.range(-60, 60));
        let mut hi = lo;
        for a in 0..3 {
            hi[a] = lo[a] + rng.range(1, max_extent) - 1;
        }
        IndexBox::new(lo, hi)
    }

    /// Random tag pattern: noise, spheres, cuboid blobs, or a mixture.
    fn random_mask(rng: &mut XorShift, domain: IndexBox) -> TagMask {
        let kind = rng.range(0, 4);
        let density = rng.unit() * 0.6;
        let n = rng.range(1, 5) as usize;
        let rand_in = |rng: &mut XorShift| [0, 1, 2].map(|a| rng.range(domain.lo[a], domain.hi[a]));
        let spheres: Vec<([i64; 3], i64)> = (0..n)
            .map(|_| {
                (
                    rand_in(rng),
                    rng.range(0, 1 + domain.extent(0).max(domain.extent(1)) / 3),
                )
            })
            .collect();
        let blobs: Vec<IndexBox> = (0..n)
            .map(|_| {
                let a = rand_in(rng);
                let b = rand_in(rng);
                IndexBox::new(
                    [0, 1, 2].map(|i| a[i].min(b[i])),
                    [0, 1, 2].map(|i| a[i].max(b[i])),
                )
            })
            .collect();
        let noise: Vec<bool> = (0..domain.num_cells())
            .map(|_| rng.unit() < density)
            .collect();
        let in_sphere = |c: [i64; 3]| {
            spheres
                .iter()
                .any(|(p, r)| (0..3).map(|a| (c[a] - p[a]).pow(2)).sum::<i64>() <= r * r)
        };
        let in_blob = |c: [i64; 3]| blobs.iter().any(|b| b.contains_cell(c));
        mask_from_fn(domain, |c| {
            let noisy = noise[index(&domain, c)];
            match kind {
                0 => noisy,
                1 => in_sphere(c),
                2 => in_blob(c),
                3 => in_sphere(c) || (noisy && density < 0.05),
                _ => in_blob(c) ^ (noisy && density < 0.1),
            }
        })
    }

    /// Checks every output property the algorithm promises.
    fn check_invariants(mask: &TagMask, params: &ClusterParams, boxes: &[IndexBox]) {
        let dom = mask.domain;
        for w in boxes.windows(2) {
            let ka = (w[0].lo[2], w[0].lo[1], w[0].lo[0]);
            let kb = (w[1].lo[2], w[1].lo[1], w[1].lo[0]);
            assert!(ka < kb, "boxes not sorted: {:?} then {:?}", w[0], w[1]);
        }
        for (i, b) in boxes.iter().enumerate() {
            assert!(!b.is_empty(), "empty box {b:?}");
            assert_eq!(
                dom.intersect(b),
                Some(*b),
                "box {b:?} outside domain {dom:?}"
            );
            for o in &boxes[i + 1..] {
                assert_eq!(b.intersect(o), None, "boxes {b:?} and {o:?} overlap");
            }
            let tagged = count_tags(mask, b);
            assert!(tagged > 0, "box {b:?} holds no tag");
            // Pruned: every face slice holds a tag (tight bounding box).
            for a in 0..3 {
                for face in [b.lo[a], b.hi[a]] {
                    let mut slab = *b;
                    slab.lo[a] = face;
                    slab.hi[a] = face;
                    assert!(
                        count_tags(mask, &slab) > 0,
                        "box {b:?} not pruned on axis {a}"
                    );
                }
            }
            let eff = tagged as f64 / b.num_cells() as f64;
            assert!(
                eff >= params.efficiency || !can_split(b, params),
                "box {b:?} has efficiency {eff} < {} but could be split",
                params.efficiency
            );
        }
        let mut cover = vec![0u32; mask.tags.len()];
        for b in boxes {
            for c in cells(b) {
                cover[index(&dom, c)] += 1;
            }
        }
        for (i, (&t, &n)) in mask.tags.iter().zip(&cover).enumerate() {
            assert!(n <= 1, "cell {i} covered {n} times");
            if t {
                assert_eq!(n, 1, "tagged cell {i} covered {n} times");
            }
        }
    }

    #[test]
    fn property_random_masks() {
        let mut rng = XorShift::new(0x5eed);
        let effs = [0.3, 0.5, 0.7, 0.85, 0.95, 1.0];
        for case in 0..400 {
            let max_extent = if case % 10 == 0 { 48 } else { 24 };
            let domain = random_domain(&mut rng, max_extent);
            let mask = random_mask(&mut rng, domain);
            let params = ClusterParams {
                efficiency: effs[rng.range(0, effs.len() as i64 - 1) as usize],
                min_extent: rng.range(1, 8),
            };
            let boxes = berger_rigoutsos(&mask, &params).expect("clustering succeeds");
            check_invariants(&mask, &params, &boxes);
            let again = berger_rigoutsos(&mask, &params).expect("clustering succeeds");
            assert_eq!(boxes, again, "non-deterministic output in case {case}");
        }
    }

    #[test]
    fn property_choose_split_respects_min_extent_and_priority() {
        let mut rng = XorShift::new(42);
        for _ in 0..3000 {
            let m = rng.range(1, 10) as usize;
            let sigs: [Vec<u64>; 3] = [0; 3].map(|_| {
                let n = rng.range(1, 40) as usize;
                let zero_p = rng.unit() * 0.5;
                let mut s: Vec<u64> = (0..n)
                    .map(|_| {
                        if rng.unit() < zero_p {
                            0
                        } else {
                            rng.range(1, 50) as u64
                        }
                    })
                    .collect();
                // Pruned signatures have non-zero ends.
                s[0] = s[0].max(1);
                s[n - 1] = s[n - 1].max(1);
                s
            });
            let views = [&sigs[0][..], &sigs[1][..], &sigs[2][..]];
            let any_hole = views.iter().any(|s| {
                admissible(s.len(), m)
                    .is_some_and(|(a, b)| (a..=b).any(|k| s[k - 1] == 0 || s[k] == 0))
            });
            let any_room = views.iter().any(|s| s.len() >= 2 * m);
            match choose_split(views, m) {
                Some(sp) => {
                    let n = views[sp.axis].len();
                    assert!(
                        sp.k >= m && n - sp.k >= m,
                        "inadmissible {sp:?} n={n} m={m}"
                    );
                    assert_eq!(sp.kind == SplitKind::Hole, any_hole, "{sp:?} {sigs:?}");
                    let s = views[sp.axis];
                    match sp.kind {
                        SplitKind::Hole => assert!(s[sp.k - 1] == 0 || s[sp.k] == 0),
                        SplitKind::Inflection => {
                            let lap =
                                |i: usize| s[i + 1] as i64 - 2 * s[i] as i64 + s[i - 1] as i64;
                            let (d0, d1) = (lap(sp.k - 1), lap(sp.k));
                            assert!(d0 * d1 < 0, "no sign change at {sp:?}: {s:?}");
                        }
                        SplitKind::Bisect => {
                            assert!(views.iter().all(|v| v.len() <= n));
                            assert_eq!(sp.k, n / 2);
                        }
                    }
                }
                None => assert!(!any_room, "no split chosen but room exists: {sigs:?} m={m}"),
            }
        }
    }

    #[test]
    fn hole_closest_to_centre() {
        let s = [1, 0, 0, 0, 0, 0, 1, 1, 1, 1];
        let one = [1u64];
        let sp = choose_split([&s, &one, &one], 4).expect("split");
        assert_eq!(
            sp,
            Split {
                axis: 0,
                k: 5,
                kind: SplitKind::Hole
            }
        );
        // With min_extent 6 no piece may be thinner than 6 of 10 cells.
        assert_eq!(choose_split([&s, &one, &one], 6), None);
    }

    #[test]
    fn inflection_at_step_edge() {
        let x = [4, 4, 4, 4, 1, 1, 1, 1];
        let y = [3u64; 8];
        let sp = choose_split([&x, &y, &y], 2).expect("split");
        assert_eq!(
            sp,
            Split {
                axis: 0,
                k: 4,
                kind: SplitKind::Inflection
            }
        );
        // The strongest edge wins even off-centre and on a higher axis.
        let z = [9, 9, 1, 1, 1, 1, 1, 1];
        let sp = choose_split([&x, &y, &z], 2).expect("split");
        assert_eq!((sp.axis, sp.k, sp.kind), (2, 2, SplitKind::Inflection));
    }

    #[test]
    fn convex_ramp_has_no_inflection() {
        // Δ > 0 everywhere (no sign change), so the box is bisected.
        let ramp = [1, 2, 4, 8, 16, 32, 64, 128];
        let y = [1u64; 4];
        let sp = choose_split([&ramp, &y, &y], 2).expect("split");
        assert_eq!((sp.axis, sp.k, sp.kind), (0, 4, SplitKind::Bisect));
    }

    #[test]
    fn bisect_longest_axis_when_flat() {
        let x = [2u64; 6];
        let y = [2u64; 10];
        let sp = choose_split([&x, &y, &x], 3).expect("split");
        assert_eq!((sp.axis, sp.k, sp.kind), (1, 5, SplitKind::Bisect));
        assert_eq!(choose_split([&x, &y, &x], 6), None);
    }

    #[test]
    fn single_tagged_cell() {
        let domain = IndexBox::new([-5, 3, 10], [4, 12, 19]);
        let mask = mask_from_fn(domain, |c| c == [1, 7, 11]);
        let boxes = berger_rigoutsos(&mask, &ClusterParams::default()).unwrap();
        assert_eq!(boxes, vec![IndexBox::new([1, 7, 11], [1, 7, 11])]);
    }

    #[test]
    fn two_blobs_separated_by_hole() {
        let domain = IndexBox::new([0, 0, 0], [39, 19, 19]);
        let a = IndexBox::new([2, 3, 4], [9, 12, 15]);
        let b = IndexBox::new([25, 5, 2], [34, 16, 13]);
        let mask = mask_from_fn(domain, |c| a.contains_cell(c) || b.contains_cell(c));
        let params = ClusterParams::default();
        // The whole pruned box is inefficient, so a split is required...
        let whole = IndexBox::new([2, 3, 2], [34, 16, 15]);
        assert!(count_tags(&mask, &whole) as f64 / (whole.num_cells() as f64) < 0.85);
        let boxes = berger_rigoutsos(&mask, &params).unwrap();
        // ...and the hole yields exactly the two tight bounding boxes.
        assert_eq!(boxes, vec![b, a]);
        check_invariants(&mask, &params, &boxes);
    }

    #[test]
    fn l_shape_meets_efficiency() {
        let domain = IndexBox::new([0, 0, 0], [31, 31, 0]);
        let mask = mask_from_fn(domain, |c| c[1] < 8 || c[0] < 8);
        let params = ClusterParams {
            efficiency: 0.85,
            min_extent: 4,
        };
        let boxes = berger_rigoutsos(&mask, &params).unwrap();
        assert_eq!(boxes.len(), 2, "{boxes:?}");
        for b in &boxes {
            let eff = count_tags(&mask, b) as f64 / b.num_cells() as f64;
            assert!(eff >= 0.85, "box {b:?} efficiency {eff}");
        }
        check_invariants(&mask, &params, &boxes);
    }

    #[test]
    fn all_tags_give_domain() {
        let domain = IndexBox::new([-3, -2, 7], [12, 5, 9]);
        let mask = mask_from_fn(domain, |_| true);
        let boxes = berger_rigoutsos(&mask, &ClusterParams::default()).unwrap();
        assert_eq!(boxes, vec![domain]);
    }

    #[test]
    fn no_tags_give_nothing() {
        let domain = IndexBox::new([0, 0, 0], [15, 15, 15]);
        let mask = mask_from_fn(domain, |_| false);
        assert!(berger_rigoutsos(&mask, &ClusterParams::default())
            .unwrap()
            .is_empty());
    }

    #[test]
    fn invalid_inputs_are_errors() {
        let domain = IndexBox::new([0, 0, 0], [3, 3, 3]);
        let err = TagMask::new(domain, vec![true; 63])
            .unwrap_err()
            .to_string();
        assert!(err.contains("64") && err.contains("63"), "{err}");
        assert!(TagMask::new(IndexBox::new([0, 0, 0], [-1, 3, 3]), vec![]).is_err());
        let huge = IndexBox::new([i64::MIN, 0, 0], [i64::MAX, 0, 0]);
        assert!(TagMask::new(huge, vec![]).is_err());
        // Public fields may be tampered with after construction.
        let mut mask = TagMask::new(domain, vec![true; 64]).unwrap();
        mask.tags.pop();
        assert!(berger_rigoutsos(&mask, &ClusterParams::default()).is_err());
        mask.domain = huge;
        assert!(berger_rigoutsos(&mask, &ClusterParams::default()).is_err());
        let ok = TagMask::new(domain, vec![true; 64]).unwrap();
        for (efficiency, min_extent) in [(0.0, 8), (1.5, 8), (f64::NAN, 8), (0.5, 0), (0.5, -3)] {
            let p = ClusterParams {
                efficiency,
                min_extent,
            };
            assert!(p.validate().is_err());
            assert!(berger_rigoutsos(&ok, &p).is_err());
        }
        assert!(ClusterParams::default().validate().is_ok());
        let p = ClusterParams {
            efficiency: 1.0,
            min_extent: i64::MAX,
        };
        assert_eq!(berger_rigoutsos(&ok, &p).unwrap(), vec![domain]);
    }

    #[test]
    fn extreme_coordinates_do_not_panic() {
        let domain = IndexBox::new([i64::MAX - 3, i64::MIN, 0], [i64::MAX, i64::MIN + 3, 3]);
        let mask = mask_from_fn(domain, |c| c[2] != 1);
        let p = ClusterParams {
            efficiency: 1.0,
            min_extent: 1,
        };
        let boxes = berger_rigoutsos(&mask, &p).unwrap();
        check_invariants(&mask, &p, &boxes);
        assert_eq!(boxes.len(), 2);
    }

    /// Run with `cargo test --release -- --ignored`: 256³ masks must cluster
    /// well under a second.
    #[test]
    #[ignore]
    fn perf_256_cubed() {
        let domain = IndexBox::new([0, 0, 0], [255, 255, 255]);
        let mut rng = XorShift::new(7);
        let noise = mask_from_fn(domain, |_| rng.unit() < 0.3);
        let shell = mask_from_fn(domain, |c| {
            let r2: i64 = c.iter().map(|&v| (v - 128).pow(2)).sum();
            (90 * 90..=100 * 100).contains(&r2)
        });
        for (name, mask) in [("noise", noise), ("shell", shell)] {
            let t = std::time::Instant::now();
            let boxes = berger_rigoutsos(&mask, &ClusterParams::default()).unwrap();
            let dt = t.elapsed();
            eprintln!("{name}: {} boxes in {dt:?}", boxes.len());
            if !cfg!(debug_assertions) {
                assert!(dt.as_secs_f64() < 1.0, "{name} took {dt:?}");
            }
        }
    }
}
