//! Numerical integration of the emission–absorption model (eq. 3.7) along one ray segment:
//! fixed steps with opacity correction (5.5.2) or the error-controlled adaptive trapezoid /
//! Simpson scheme of 4.3, both composited front to back (eq. 3.12) into a [`RayState`].

use glam::DVec3;

use super::sample::{BlockCtx, Classifier, Probe};
use super::transfer::{Coef, StepTable};
use super::AdaptiveParams;

/// Accumulated intensity I (premultiplied colour) and transparency T of a ray, front to back:
/// I ← I + T·b_k, T ← T·T_k (the front-to-back form of eq. 3.12).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RayState {
    pub c: [f64; 3],
    pub t: f64,
    /// Round the accumulators to f32 after every step (f32 accumulation).
    pub f32: bool,
    /// Stop once 1 − T reaches this opacity (early ray termination, 3.4.3).
    pub stop_alpha: f64,
}

impl RayState {
    #[inline]
    pub fn composite(&mut self, b: [f64; 3], transparency: f64) {
        for (c, e) in self.c.iter_mut().zip(b) {
            *c += self.t * e;
        }
        self.t *= transparency;
        if self.f32 {
            self.c = self.c.map(|x| x as f32 as f64);
            self.t = self.t as f32 as f64;
        }
    }
    #[inline]
    pub fn done(&self) -> bool {
        1.0 - self.t >= self.stop_alpha
    }
}

/// What the integrators count.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Counts {
    pub evaluations: u64,
    pub intervals: u64,
}

/// Fixed stepping on [t0, t1] of the block `probe` views with nominal step `step` (Δ_l):
/// n = ⌈(t1−t0)/Δ_l⌉ steps, the first n − 1 of length Δ_l and the last of the rest
/// r ∈ (0, Δ_l], each sampled at its midpoint and treated as homogeneous. Full steps take
/// their opacity and colour from `table`, computed once per frame: by default the level's,
/// 1 − (1 − α_0)^{Δ_l/u} (eq. 5.2 with the table's unit distance u), and the last step gets
/// 1 − e^{−κr}, so a constant field gives e^{−κL} whatever the levels and step counts along
/// the ray. With `uncorrected` the caller passes the level-0 table and every step, the last
/// included, gets the opacity of a level-0 step, 1 − (1 − α_0)^{Δ_0/u}, whatever its length
/// (one colour map for all levels: the artefact 5.5.2 corrects).
///
/// Steps of exactly Δ_l, rather than n equal steps of (t1−t0)/n, are what lets the full
/// steps read tables instead of evaluating κ's logarithm and an exponential per sample; the
/// sample count is the same.
pub(crate) fn fixed(
    probe: &Probe,
    table: &StepTable,
    step: f64,
    (t0, t1): (f64, f64),
    uncorrected: bool,
    ray: &mut RayState,
    n_out: &mut Counts,
) {
    // ⌈q⌉ by truncation (q ≥ 0; `ceil` is a libm call without SSE4.1), at least one step.
    let q = (t1 - t0) / step;
    let n = q as u64;
    let n = (n + u64::from((n as f64) < q)).max(1);
    let full = n - 1;
    let mid = t0 + 0.5 * step;
    // A local copy keeps I and T in registers through the loop (the reference would be
    // stored and reloaded every step, lengthening the loop-carried T chain).
    let mut r = *ray;
    let mut k = 0;
    while k < full {
        let (e, tr) = probe.step(table, probe.at(mid + k as f64 * step));
        k += 1;
        r.composite(e, tr);
        if r.done() {
            break;
        }
    }
    if k == full && !r.done() {
        let a = t0 + full as f64 * step;
        let x = probe.at(0.5 * (a + t1));
        let (e, tr) = if uncorrected {
            probe.step(table, x)
        } else {
            probe.coef(x).homogeneous(t1 - a)
        };
        k += 1;
        r.composite(e, tr);
    }
    n_out.evaluations += k;
    n_out.intervals += k;
    *ray = r;
}

/// One interval of the adaptive scheme: its ends, its three samples (front end `l`, middle
/// `m`, back end `r`), the block it lies in, and the local error of its parent.
#[derive(Clone, Copy, Debug)]
struct Interval {
    sl: f64,
    sr: f64,
    fl: Coef,
    fm: Coef,
    fr: Coef,
    /// Index into [`AdaptiveRay::blocks`].
    blk: u32,
    /// Local error of P(I); `None` on the initial discretisation.
    parent: Option<f64>,
    /// Bisections from the initial interval.
    depth: u32,
    eloc: f64,
}

/// Trapezoid and Simpson estimates of the interval's emission b (eq. 4.11, 4.12, the
/// interval oriented with s_l nearest to the viewpoint), and its Simpson transparency
/// e^{−h/6 (κ_l + 4κ_m + κ_r)} (the trapezoid one is e^{−h/4 (κ_l + 2κ_m + κ_r)}).
/// Channel 3 of the estimates is the opacity 1 − T, so the error control also sees errors
/// in the alpha of the image.
#[inline]
fn rules(iv: &Interval) -> ([f64; 4], [f64; 4], f64) {
    let h = iv.sr - iv.sl;
    let (kl, km, kr) = (iv.fl.kappa, iv.fm.kappa, iv.fr.kappa);
    let att_m = (-h / 4.0 * (kl + km)).exp();
    let t_trap = (-h / 4.0 * (kl + 2.0 * km + kr)).exp();
    let t_simp = (-h / 6.0 * (kl + 4.0 * km + kr)).exp();
    let mut tr = [0.0; 4];
    let mut si = [0.0; 4];
    for ch in 0..3 {
        let (ql, qm, qr) = (iv.fl.q[ch], iv.fm.q[ch], iv.fr.q[ch]);
        tr[ch] = h / 4.0 * (ql + 2.0 * qm * att_m + qr * t_trap);
        si[ch] = h / 6.0 * (ql + 4.0 * qm * att_m + qr * t_simp);
    }
    tr[3] = 1.0 - t_trap;
    si[3] = 1.0 - t_simp;
    (tr, si, t_simp)
}

/// The adaptive scheme of 4.3.2 for one ray, reused from ray to ray (scratch only).
///
/// The integration domain Ω is the whole ray, as in 4.3.1, not each block segment: the
/// stopping criterion e_glob ≤ c_tol·|S(G)| (eq. 4.10) then bounds the error relative to the
/// pixel, whereas a per-segment criterion would demand relative accuracy c_tol even from
/// faint segments and multiply the work. The blocks still define the samples: every
/// interval lies in one block segment and samples that block at its level (5.5.3).
#[derive(Default)]
pub(crate) struct AdaptiveRay {
    blocks: Vec<BlockCtx>,
    cur: Vec<Interval>,
    next: Vec<Interval>,
    /// Simpson transparency of the initial intervals so far (for early ray termination).
    t_est: f64,
}

impl AdaptiveRay {
    pub fn clear(&mut self) {
        self.blocks.clear();
        self.cur.clear();
        self.t_est = 1.0;
    }

    /// Transparency of the intervals gathered so far: the walk stops once it is below the
    /// early-termination threshold (what lies behind would get weight < 1 − threshold).
    pub fn transparency(&self) -> f64 {
        self.t_est
    }

    /// Appends the initial discretisation of segment [t0, t1] of block `b`: intervals of
    /// length ≈ `initial_step`·Δ_l, 2 evaluations each plus the shared front end.
    #[allow(clippy::too_many_arguments)]
    pub fn push_segment(
        &mut self,
        cls: &Classifier,
        b: BlockCtx,
        (o, d): (DVec3, DVec3),
        (t0, t1): (f64, f64),
        step: f64,
        p: &AdaptiveParams,
        n_out: &mut Counts,
    ) {
        let blk = self.blocks.len() as u32;
        self.blocks.push(b);
        let probe = cls.probe(&b, o, d);
        let mut eval = |t: f64| {
            n_out.evaluations += 1;
            probe.coef(probe.at(t))
        };
        let n0 = ((t1 - t0) / (step * p.initial_step)).ceil().max(1.0) as usize;
        let h0 = (t1 - t0) / n0 as f64;
        let mut fl = eval(t0);
        for i in 0..n0 {
            let sl = t0 + i as f64 * h0;
            let sr = if i + 1 == n0 { t1 } else { sl + h0 };
            let fm = eval(0.5 * (sl + sr));
            let fr = eval(sr);
            let iv = Interval {
                sl,
                sr,
                fl,
                fm,
                fr,
                blk,
                parent: None,
                depth: 0,
                eloc: 0.0,
            };
            self.t_est *= rules(&iv).2;
            self.cur.push(iv);
            fl = fr;
        }
    }

    /// Refines the gathered intervals and composites S(G) into `ray`. Each iteration
    /// traverses the intervals front to back, weighting each local error |T(I) − S(I)| by
    /// the transparency accumulated in front of it (eq. 4.13), takes m_extr = max e_extr with
    /// the extrapolated error e_extr = e_loc²/e_loc(P(I)) (eq. 4.7, 4.8; e_loc/8 on the
    /// initial intervals, γ = 3 for the trapezoid rule), and stops when the global estimate
    /// |S(P(G)) − S(G)| (eq. 4.9; the first iteration compares with the trapezoid sum T(G))
    /// is at most c_tol·|S(G)| (eq. 4.10). Otherwise it bisects every interval with
    /// e_loc ≥ m_extr, each at most `max_refinements` times; a bisection costs two
    /// evaluations (the midpoints of the halves). The passes and the interval count are
    /// bounded as well, so no input makes a ray's work or memory unbounded.
    pub fn finish(
        &mut self,
        cls: &Classifier,
        (o, d): (DVec3, DVec3),
        p: &AdaptiveParams,
        ray: &mut RayState,
        n_out: &mut Counts,
    ) {
        let mut prev: Option<[f64; 4]> = None;
        // Bounds on the work for integrands the estimate never accepts (jumps): every pass
        // deepens some interval by one level, so 2·max_refinements + 2 passes let all reach
        // the limit, and at most 64 times the initial intervals are kept.
        let budget = self.cur.len().saturating_mul(64);
        let max_passes = 2 * p.max_refinements as usize + 2;
        let mut passes = 0;
        loop {
            passes += 1;
            let mut w = ray.t;
            let (mut s_g, mut t_g) = ([0.0; 4], [0.0; 4]);
            let (mut m_extr, mut max_eloc): (f64, f64) = (0.0, 0.0);
            for iv in self.cur.iter_mut() {
                let (tr, si, t_simp) = rules(iv);
                let mut e: f64 = 0.0;
                for ch in 0..4 {
                    e = e.max((tr[ch] - si[ch]).abs());
                    s_g[ch] += w * si[ch];
                    t_g[ch] += w * tr[ch];
                }
                iv.eloc = w * e;
                max_eloc = max_eloc.max(iv.eloc);
                let extr = match iv.parent {
                    Some(pe) if pe > 0.0 => iv.eloc * iv.eloc / pe,
                    _ => iv.eloc / 8.0,
                };
                m_extr = m_extr.max(extr);
                w *= t_simp;
            }
            let reference = prev.unwrap_or(t_g);
            let e_glob = (0..4)
                .map(|ch| (reference[ch] - s_g[ch]).abs())
                .fold(0.0, f64::max);
            let s_norm = s_g.iter().map(|x| x.abs()).fold(0.0, f64::max);
            if e_glob <= p.c_tol * s_norm || passes > max_passes || self.cur.len() >= budget {
                break;
            }
            prev = Some(s_g);
            // e_extr can exceed every e_loc where errors grow under bisection (a jump of cell
            // data): the largest error is always refined so that the iteration progresses.
            let threshold = m_extr.min(max_eloc);
            self.next.clear();
            let mut refined = false;
            for iv in &self.cur {
                if iv.eloc >= threshold && iv.eloc > 0.0 && iv.depth < p.max_refinements {
                    refined = true;
                    let probe = cls.probe(&self.blocks[iv.blk as usize], o, d);
                    let sm = 0.5 * (iv.sl + iv.sr);
                    let fa = probe.coef(probe.at(0.5 * (iv.sl + sm)));
                    let fb = probe.coef(probe.at(0.5 * (sm + iv.sr)));
                    n_out.evaluations += 2;
                    let child = |sl, sr, fl, fm, fr| Interval {
                        sl,
                        sr,
                        fl,
                        fm,
                        fr,
                        blk: iv.blk,
                        parent: Some(iv.eloc),
                        depth: iv.depth + 1,
                        eloc: 0.0,
                    };
                    self.next.push(child(iv.sl, sm, iv.fl, fa, iv.fm));
                    self.next.push(child(sm, iv.sr, iv.fm, fb, iv.fr));
                } else {
                    self.next.push(*iv);
                }
            }
            if !refined {
                break;
            }
            std::mem::swap(&mut self.cur, &mut self.next);
        }
        for iv in &self.cur {
            let (_, si, t_simp) = rules(iv);
            n_out.intervals += 1;
            ray.composite([si[0], si[1], si[2]], t_simp);
            if ray.done() {
                return;
            }
        }
    }
}
