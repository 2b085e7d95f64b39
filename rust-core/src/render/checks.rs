//! Checks of what comes from outside: the parameters, and the level steps (5.5.2) with the
//! bound on the work of one ray.

use glam::DVec3;

use super::params::{Integration, RenderParams};
use crate::Error;

/// The step Δ_l of every level (5.5.2): `step` (default half the root spacing) on level 0,
/// scaled by the levels' spacings, so Δ_l = Δ_0 / r^l for ratio r. Fails where the steps
/// could make one ray take more than `MAX_STEPS_PER_RAY` samples (a step from input must not
/// make the work unbounded). The bound sums, over the levels up to `max_level`, the longest
/// chord through the bounding box of the level's patches over its step: a ray samples level
/// l only inside its patches. So a deep zoom-in hierarchy (cosmology runs refine 20–30 levels
/// around one halo) renders with the default step, which the domain's diagonal over the
/// finest step would refuse.
pub(crate) fn level_steps(
    h: &crate::model::Hierarchy,
    step: Option<f64>,
    max_level: usize,
) -> Result<Vec<f64>, Error> {
    let min_h = |l: usize| {
        h.level(l)
            .spacing
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    };
    let step0 = step.unwrap_or(0.5 * min_h(0));
    // Level 0 keeps `step0` itself (step0 · h/h may round an ulp away).
    let steps: Vec<f64> = (0..h.num_levels())
        .map(|l| {
            if l == 0 {
                step0
            } else {
                step0 * min_h(l) / min_h(0)
            }
        })
        .collect();
    let per_ray: f64 = (0..=max_level)
        .map(|l| {
            let patches = h.level(l).patches.iter().map(|&p| h.patch(p).cells);
            patches.reduce(|a, b| a.union_bounds(&b)).map_or(0.0, |bb| {
                let (lo, hi) = h.box_bounds(l, &bb);
                (DVec3::from(hi) - DVec3::from(lo)).length() / steps[l]
            })
        })
        .sum();
    if per_ray.is_nan() || per_ray > MAX_STEPS_PER_RAY {
        return Err(Error::InvalidArgument(format!(
            "sample distance {step0} gives up to {per_ray:.3e} steps per ray through levels \
             0..={max_level} (at most {MAX_STEPS_PER_RAY:e}): a larger sample distance or a \
             lower maximal level renders it"
        )));
    }
    Ok(steps)
}

/// Most steps one ray may take at the rendered finest level.
const MAX_STEPS_PER_RAY: f64 = 1e7;

/// Checks the parameters that come from outside; returns them unchanged.
pub(super) fn validate(p: &RenderParams) -> Result<RenderParams, Error> {
    let bad = |m: String| Err(Error::InvalidArgument(m));
    if let Some(s) = p.step {
        if !(s.is_finite() && s > 0.0) {
            return bad(format!("sample distance {s} must be finite and positive"));
        }
    }
    if !(p.lod_pixels.is_finite() && p.lod_pixels >= 0.0) {
        return bad(format!(
            "LOD pixel threshold {} must be finite and ≥ 0",
            p.lod_pixels
        ));
    }
    if !(p.early_termination > 0.0 && p.early_termination <= 1.0) {
        return bad(format!(
            "early ray termination opacity {} is not in (0, 1]",
            p.early_termination
        ));
    }
    if p.background.iter().any(|x| !(0.0..=1.0).contains(x)) {
        return bad(format!("background {:?} is not in [0, 1]", p.background));
    }
    if p.tile == 0 {
        return bad("tile size 0".into());
    }
    if let Integration::Adaptive(a) = p.integration {
        if !(a.c_tol.is_finite() && a.c_tol > 0.0) {
            return bad(format!("c_tol {} must be finite and positive", a.c_tol));
        }
        if !(a.initial_step.is_finite() && a.initial_step > 0.0 && a.initial_step <= 1e6) {
            return bad(format!(
                "adaptive initial step {} must be in (0, 1e6]",
                a.initial_step
            ));
        }
        if a.max_refinements > 30 {
            return bad(format!(
                "adaptive max_refinements {} exceeds 30",
                a.max_refinements
            ));
        }
        if !p.opacity_correction {
            return bad(
                "opacity_correction = false applies to fixed steps only; adaptive \
                 integration always integrates κ per unit length"
                    .into(),
            );
        }
    }
    Ok(*p)
}
