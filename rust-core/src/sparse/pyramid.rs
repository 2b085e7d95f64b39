//! The pyramid of a uniform volume (thesis 4.4.5): its levels' shapes, subsampled by integer
//! factors per axis, and per coarse cell the `[min, max]` of the finest samples it covers
//! (4.4.6), so that a new transfer function costs a clustering, not a pass over the data.

use rayon::prelude::*;

use super::volume::UniformVolume;
use crate::Error;

/// Coarsest extent the automatic level count aims at: an axis is subsampled while it has more
/// cells than this, so the root grid is small enough to cluster at once and large enough
/// that a few coarse cells do not decide the whole shape.
const ROOT_EXTENT: i64 = 32;

/// Most levels, automatic or asked for: factor 2 over 15 levels already spans 2¹⁴ cells.
const MAX_LEVELS: usize = 16;

/// Levels of the hierarchy a volume is turned into, coarsest first.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Shape {
    /// Cells per axis of each level; the last is the volume's cells rounded up to whole
    /// coarsest cells (the padding repeats the volume's border).
    pub extents: Vec<[i64; 3]>,
    /// `ratios[l]` refines level l−1 into l (`[1, 1, 1]` for level 0).
    pub ratios: Vec<[i64; 3]>,
}

impl Shape {
    /// Subsamples `cells` by `factor` (≥ 1 per axis): `levels` levels if given, else until
    /// no axis has more than [`ROOT_EXTENT`] cells. With `per_axis`, an axis is subsampled
    /// only while it has more than one cell left (automatic: more than `ROOT_EXTENT`), so thin
    /// axes are not padded to the others' depth; without, every step subsamples every axis,
    /// so each level has one ratio (what vtkOverlappingAMR can store).
    pub fn new(
        cells: [i64; 3],
        factor: [i64; 3],
        levels: Option<usize>,
        per_axis: bool,
    ) -> Result<Shape, Error> {
        if factor.iter().any(|&f| f < 1) {
            return Err(Error::InvalidArgument(format!(
                "pyramid factor {factor:?} must be ≥ 1 on every axis"
            )));
        }
        if let Some(n) = levels {
            if !(1..=MAX_LEVELS).contains(&n) {
                return Err(Error::InvalidArgument(format!(
                    "pyramid levels {n} must lie in 1..={MAX_LEVELS}"
                )));
            }
        }
        let keep = |n: i64| match levels {
            Some(_) => n > 1,
            None => n > ROOT_EXTENT,
        };
        let mut cur = cells;
        let mut steps = Vec::new();
        while steps.len() + 1 < levels.unwrap_or(MAX_LEVELS) {
            let r = if per_axis {
                [0, 1, 2].map(|a| if keep(cur[a]) { factor[a] } else { 1 })
            } else if cur.iter().any(|&n| keep(n)) {
                factor
            } else {
                [1; 3]
            };
            if r == [1; 3] {
                break;
            }
            cur = [0, 1, 2].map(|a| (cur[a] + r[a] - 1) / r[a]);
            steps.push(r);
        }
        let mut extents = vec![cur];
        let mut ratios = vec![[1; 3]];
        for r in steps.into_iter().rev() {
            let e = extents[extents.len() - 1];
            extents.push([0, 1, 2].map(|a| e[a] * r[a]));
            ratios.push(r);
        }
        Ok(Shape { extents, ratios })
    }

    pub fn num_levels(&self) -> usize {
        self.extents.len()
    }

    /// Finest cells per level-`l` cell along each axis.
    pub fn scale(&self, l: usize) -> [i64; 3] {
        self.ratios[l + 1..]
            .iter()
            .fold([1; 3], |s, r| [0, 1, 2].map(|a| s[a] * r[a]))
    }
}

/// Per level below the finest, per cell (x fastest), the `[min, max]` of a map of the samples
/// its finest cells' interpolant reads, rounded outwards to f32 (half the memory of f64, and
/// a bound stays a bound).
pub(crate) struct RangePyramid {
    pub ranges: Vec<Vec<[f32; 2]>>,
}

impl RangePyramid {
    /// The pyramid of `map(sample)` over `shape`'s levels: the level just below the finest
    /// from the samples, every coarser one as the union of its children (eq. 4.15 for ranges).
    pub fn new(vol: &UniformVolume, shape: &Shape, map: &(impl Fn(f64) -> f64 + Sync)) -> Self {
        let n = shape.num_levels();
        let mut ranges: Vec<Vec<[f32; 2]>> = Vec::with_capacity(n.saturating_sub(1));
        if n >= 2 {
            let (e, s) = (shape.extents[n - 2], shape.scale(n - 2));
            // One coarse row (Y, Z) at a time: the ranges of its finest cell rows, folded into
            // the coarse cells by runs of s_x.
            let level: Vec<[f32; 2]> = (0..e[2] * e[1])
                .into_par_iter()
                .flat_map_iter(|yz| {
                    let (cy, cz) = (yz % e[1], yz / e[1]);
                    let mut acc = vec![[f64::INFINITY, f64::NEG_INFINITY]; e[0] as usize];
                    let mut fine = Vec::new();
                    for z in cz * s[2]..(cz + 1) * s[2] {
                        for y in cy * s[1]..(cy + 1) * s[1] {
                            vol.row_ranges([0, e[0] * s[0] - 1], y, z, map, &mut fine);
                            for (a, run) in acc.iter_mut().zip(fine.chunks(s[0] as usize)) {
                                for r in run {
                                    *a = [a[0].min(r[0]), a[1].max(r[1])];
                                }
                            }
                        }
                    }
                    acc.into_iter().map(|[a, b]| [round_down(a), round_up(b)])
                })
                .collect();
            ranges.push(level);
            for l in (0..n - 2).rev() {
                let fine = &ranges[ranges.len() - 1];
                let (e, ef, r) = (shape.extents[l], shape.extents[l + 1], shape.ratios[l + 1]);
                let coarse = per_cell(e, |c| {
                    let mut u = [f32::INFINITY, f32::NEG_INFINITY];
                    for z in c[2] * r[2]..(c[2] + 1) * r[2] {
                        for y in c[1] * r[1]..(c[1] + 1) * r[1] {
                            let row = ((z * ef[1] + y) * ef[0]) as usize;
                            for x in c[0] * r[0]..(c[0] + 1) * r[0] {
                                let [a, b] = fine[row + x as usize];
                                u = [u[0].min(a), u[1].max(b)];
                            }
                        }
                    }
                    u
                });
                ranges.push(coarse);
            }
            ranges.reverse();
        }
        RangePyramid { ranges }
    }

    pub fn bytes(&self) -> usize {
        self.ranges
            .iter()
            .map(|r| std::mem::size_of_val(r.as_slice()))
            .sum()
    }
}

/// `f` of every cell of an `e`-cell grid, x fastest, z slabs in parallel (the order, and so
/// the result, is independent of the number of threads).
fn per_cell<T: Send>(e: [i64; 3], f: impl Fn([i64; 3]) -> T + Sync) -> Vec<T> {
    (0..e[2])
        .into_par_iter()
        .flat_map_iter(|z| {
            let f = &f;
            (0..e[1]).flat_map(move |y| (0..e[0]).map(move |x| f([x, y, z])))
        })
        .collect()
}

/// The largest f32 ≤ `x`.
fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x {
        f.next_down()
    } else {
        f
    }
}

/// The smallest f32 ≥ `x`.
fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        f.next_up()
    } else {
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_levels_stop_at_the_root_extent_and_spare_thin_axes() {
        let s = Shape::new([511, 384, 20], [2; 3], None, true).unwrap();
        assert_eq!(s.extents[0], [32, 24, 20]);
        assert_eq!(s.extents.last(), Some(&[512, 384, 20]));
        assert_eq!(s.ratios[1], [2, 2, 1]);
        assert_eq!(s.scale(0), [16, 16, 1]);
        // One ratio per level: the thin axis is subsampled (and padded) too.
        let s = Shape::new([511, 384, 20], [2; 3], None, false).unwrap();
        assert_eq!(s.extents[0], [32, 24, 2]);
        assert_eq!(s.extents.last(), Some(&[512, 384, 32]));
        assert!(s.ratios[1..].iter().all(|r| *r == [2; 3]));
        let one = Shape::new([8, 8, 8], [2; 3], None, false).unwrap();
        assert_eq!(one.num_levels(), 1);
        assert_eq!(one.extents, vec![[8, 8, 8]]);
    }

    #[test]
    fn explicit_levels_and_factors() {
        let s = Shape::new([100, 90, 81], [2, 3, 3], Some(3), false).unwrap();
        assert_eq!(s.extents, vec![[25, 10, 9], [50, 30, 27], [100, 90, 81]]);
        assert!(Shape::new([8; 3], [0, 2, 2], None, false).is_err());
        assert!(Shape::new([8; 3], [2; 3], Some(0), false).is_err());
    }

    #[test]
    fn outward_rounding_bounds_the_value() {
        for x in [0.1f64, -0.1, 1.0 / 3.0, 1e30, -7.0] {
            assert!(round_down(x) as f64 <= x && round_up(x) as f64 >= x);
        }
    }
}
