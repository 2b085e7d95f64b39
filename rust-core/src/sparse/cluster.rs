//! The AMR cover of the relevant cells (thesis 4.4.5): starting from the pyramid's root, each
//! subgrid tags its relevant cells and Berger–Rigoutsos clusters them into the next level's
//! subgrids, recursively down to the original resolution.
//!
//! Berger–Rigoutsos cuts a box only by planes through it (holes, inflections, bisection), so
//! the children of one subgrid are the leaves of a kd-tree over it; nested per parent, the
//! whole hierarchy is one adaptive kd-tree, and kd order is a visibility order without cycles
//! (4.4.3, 4.4.9).

use rayon::prelude::*;

use super::pyramid::{RangePyramid, Shape};
use super::relevance::Criterion;
use crate::model::IndexBox;
use crate::regrid::{berger_rigoutsos, ClusterParams, TagMask};
use crate::Error;

/// Per level, the subgrids (level-l cell boxes): level 0 the whole root grid, level l + 1 the
/// clusters of each level-l subgrid's relevant cells, refined. Stops early at a level without
/// relevant cells. `progress` gets the finished fraction and may abort.
pub(crate) fn cluster_levels(
    shape: &Shape,
    pyramid: &RangePyramid,
    criterion: &Criterion,
    params: &ClusterParams,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Vec<Vec<IndexBox>>, Error> {
    params.validate()?;
    let n = shape.num_levels();
    let mut levels = vec![vec![IndexBox::new([0; 3], shape.extents[0].map(|e| e - 1))]];
    for l in 0..n - 1 {
        if !progress(l as f64 / n as f64) {
            return Err(Error::Aborted);
        }
        let (ext, ranges) = (shape.extents[l], &pyramid.ranges[l]);
        let r = shape.ratios[l + 1];
        let children: Vec<Vec<IndexBox>> = levels[l]
            .par_iter()
            .map(|g| {
                let tags: Vec<bool> = g
                    .cells()
                    .map(|c| {
                        let [a, b] = ranges[((c[2] * ext[1] + c[1]) * ext[0] + c[0]) as usize];
                        criterion.relevant([a as f64, b as f64])
                    })
                    .collect();
                if !tags.iter().any(|t| *t) {
                    return Ok(Vec::new());
                }
                let boxes = berger_rigoutsos(&TagMask::new(*g, tags)?, params)?;
                Ok(boxes.into_iter().map(|b| b.refine(r)).collect())
            })
            .collect::<Result<_, Error>>()?;
        let next: Vec<IndexBox> = children.into_iter().flatten().collect();
        if next.is_empty() {
            break;
        }
        levels.push(next);
    }
    Ok(levels)
}
