//! Numerical integration of the emission–absorption model (eq. 3.7) along one ray segment:
//! fixed steps with opacity correction (5.5.2) or the error-controlled adaptive trapezoid /
//! Simpson scheme of 4.3, both composited front to back (eq. 3.12) into a [`RayState`].

use glam::DVec3;

use super::exp::exp_neg;
use super::sample::{BlockCtx, Classifier, Probe};
use super::tables::StepTable;
use super::transfer::Coef;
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

    /// [`composite`](Self::composite) for a piece whose absorption would take the ray past
    /// the early-termination opacity: only the front part up to where T reaches
    /// 1 − stop_alpha is composited, assuming the piece homogeneous (exact for the cells of
    /// [`cells_exact`]): its emission up to transparency T' is b·(1 − T')/(1 − T) (eq. 3.9,
    /// 3.10). So the ray ends where its transparency crosses the threshold (3.4.3), not at
    /// the end of whatever interval crosses it: with intervals of several Δ_l (4.3) the
    /// latter would add up to the whole opacity of the last interval beyond the point a
    /// fine fixed step stops at.
    #[inline]
    pub fn composite_clipped(&mut self, b: [f64; 3], transparency: f64) {
        let after = self.t * transparency;
        if self.stop_alpha >= 1.0 || 1.0 - after < self.stop_alpha || transparency >= 1.0 {
            self.composite(b, transparency);
            return;
        }
        let target = self.stop_transparency().min(self.t);
        // The fraction of the piece's opacity 1 − T that lies in front of the stop.
        let f = (1.0 - target / self.t) / (1.0 - transparency);
        let f = if f.is_finite() {
            f.clamp(0.0, 1.0)
        } else {
            1.0
        };
        for (c, e) in self.c.iter_mut().zip(b) {
            *c += self.t * f * e;
        }
        self.t = target;
        if self.f32 {
            self.c = self.c.map(|x| x as f32 as f64);
        }
    }

    /// The largest transparency (representable in the accumulator's precision) at which
    /// [`done`](Self::done) holds, for stop_alpha < 1.
    fn stop_transparency(&self) -> f64 {
        let round = |t: f64| if self.f32 { t as f32 as f64 } else { t };
        let mut t = round(1.0 - self.stop_alpha);
        // Rounding may leave 1 − t a hair below stop_alpha: step down an ulp or two.
        for _ in 0..4 {
            if 1.0 - t >= self.stop_alpha || t <= 0.0 {
                break;
            }
            t = if self.f32 {
                f64::from(f32::from_bits((t as f32).to_bits() - 1))
            } else {
                f64::from_bits(t.to_bits() - 1)
            };
        }
        t.max(0.0)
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
    // Empty-space skipping: a segment no sample of which can be visible composites nothing.
    if probe.all_empty() {
        return;
    }
    let mid = t0 + 0.5 * step;
    // A local copy keeps I and T in registers through the loop (the reference would be
    // stored and reloaded every step, lengthening the loop-carried T chain).
    let mut r = *ray;
    let mut k = 0;
    let mut evaluated = 0;
    // Steps before this lie in the visible macro-cell tested last: no test of their own.
    let mut tested_to = f64::NEG_INFINITY;
    while k < full {
        let t = mid + k as f64 * step;
        if t >= tested_to {
            match probe.macro_run(t) {
                Some((true, te)) => {
                    // This step and the following ones before te lie in an empty
                    // macro-cell: they would composite b = 0, T = 1. Step positions stay
                    // t0 + (k + ½)·Δ_l.
                    k = next_step(k, (te - mid) / step, full);
                    continue;
                }
                Some((false, te)) => tested_to = te,
                None => tested_to = f64::INFINITY,
            }
        }
        let (e, tr) = probe.step(table, probe.at(t));
        k += 1;
        evaluated += 1;
        r.composite(e, tr);
        if r.done() {
            break;
        }
    }
    if k == full && !r.done() {
        let a = t0 + full as f64 * step;
        let tm = 0.5 * (a + t1);
        if probe.empty_until(tm).is_none() {
            let x = probe.at(tm);
            let (e, tr) = if uncorrected {
                probe.step(table, x)
            } else {
                probe.coef(x).homogeneous(t1 - a)
            };
            evaluated += 1;
            r.composite(e, tr);
        }
    }
    n_out.evaluations += evaluated;
    n_out.intervals += evaluated;
    *ray = r;
}

/// The step to go on with after skipping step `k`: the first index ≥ `q` (the steps before
/// it lie before the empty stretch's end), at least k + 1, at most `full`.
#[inline]
fn next_step(k: u64, q: f64, full: u64) -> u64 {
    let j = if q >= full as f64 {
        full
    } else if q > 0.0 {
        // ⌈q⌉ by truncation, as above.
        let j = q as u64;
        j + u64::from((j as f64) < q)
    } else {
        0
    };
    j.max(k + 1).min(full)
}

/// Cell data in adaptive mode: nearest-neighbour sampling (5.5.1) makes the classified
/// integrand constant inside every cell, so the emission–absorption integral over a cell's
/// chord is the homogeneous formula b = (η/κ)(1 − e^{−κℓ}), T = e^{−κℓ} (eq. 3.9, 3.10)
/// exactly. Walking the chords of the segment cell by cell (one evaluation each) therefore
/// integrates the field as rendered without quadrature error, whatever c_tol asks.
///
/// Why not the trapezoid/Simpson bisection of 4.3 here: the scheme assumes a C0 integrand
/// (4.3: "applicable to integrands that are only C0-continuous"), and every cell face is a
/// jump. An interval containing a jump has |T(I) − S(I)| (eq. 4.5) proportional to the jump
/// times h, so bisection only halves it (γ = 1 in eq. 4.6, not the 3 of smooth data) and the
/// extrapolation e_extr = e_loc²/e_loc(P(I)) (eq. 4.7) keeps flagging it: the refinement
/// spends two evaluations per bisection down to the depth limit at every face and still
/// never integrates the jump exactly. An oblique ray crosses at most √3 cells per spacing h,
/// fewer than the 2 samples per h of the default fixed step Δ_0 = h/2.
pub(crate) fn cells_exact(
    probe: &Probe,
    (t0, t1): (f64, f64),
    ray: &mut RayState,
    n_out: &mut Counts,
) {
    let mut r = *ray;
    let mut k = 0;
    probe.cell_chords((t0, t1), |len, c| {
        k += 1;
        let (e, tr) = c.homogeneous(len);
        r.composite_clipped(e, tr);
        !r.done()
    });
    n_out.evaluations += k;
    n_out.intervals += k;
    *ray = r;
}

/// One interval of the adaptive scheme: its ends, its three samples (front end `l`, middle
/// `m`, back end `r`), the segment its front end lies in, the local error of its parent, and
/// what its rules give (computed once when the interval is made: later passes only reweight
/// them).
#[derive(Clone, Copy, Debug)]
struct Interval {
    sl: f64,
    sr: f64,
    fl: Coef,
    fm: Coef,
    fr: Coef,
    /// Index into [`AdaptiveRay::segs`] of the segment holding `sl`.
    seg: u32,
    /// Weighted local error of P(I); `None` on the initial discretisation.
    parent: Option<f64>,
    /// Bisections from the initial interval.
    depth: u32,
    /// Simpson emission (eq. 4.12) and opacity 1 − T_S, and the trapezoid ones (eq. 4.11).
    simp: [f64; 4],
    trap: [f64; 4],
    /// Simpson transparency e^{−h/6 (κ_l + 4κ_m + κ_r)}.
    t_simp: f64,
    /// Unweighted max over the channels of |T(I) − S(I)| (eq. 4.5).
    diff: f64,
    /// Transparency-weighted local error of the current pass (eq. 4.13).
    eloc: f64,
}

impl Interval {
    fn new(
        (sl, sr): (f64, f64),
        [fl, fm, fr]: [Coef; 3],
        seg: u32,
        parent: Option<f64>,
        depth: u32,
    ) -> Interval {
        let (trap, simp, t_simp) = rules(sr - sl, &fl, &fm, &fr);
        let diff = (0..4)
            .map(|ch| (trap[ch] - simp[ch]).abs())
            .fold(0.0, f64::max);
        Interval {
            sl,
            sr,
            fl,
            fm,
            fr,
            seg,
            parent,
            depth,
            simp,
            trap,
            t_simp,
            diff,
            eloc: 0.0,
        }
    }
}

/// Trapezoid and Simpson estimates of an interval's emission b (eq. 4.11, 4.12, the
/// interval of length `h` oriented with s_l nearest to the viewpoint), and its Simpson
/// transparency e^{−h/6 (κ_l + 4κ_m + κ_r)} (the trapezoid one is e^{−h/4 (κ_l + 2κ_m + κ_r)}).
/// Channel 3 of the estimates is the opacity 1 − T, so the error control also sees errors
/// in the alpha of the image.
#[inline]
fn rules(h: f64, fl: &Coef, fm: &Coef, fr: &Coef) -> ([f64; 4], [f64; 4], f64) {
    let (kl, km, kr) = (fl.kappa, fm.kappa, fr.kappa);
    let att_m = exp_neg(h / 4.0 * (kl + km));
    let t_trap = exp_neg(h / 4.0 * (kl + 2.0 * km + kr));
    let t_simp = exp_neg(h / 6.0 * (kl + 4.0 * km + kr));
    let mut tr = [0.0; 4];
    let mut si = [0.0; 4];
    for ch in 0..3 {
        let (ql, qm, qr) = (fl.q[ch], fm.q[ch], fr.q[ch]);
        tr[ch] = h / 4.0 * (ql + 2.0 * qm * att_m + qr * t_trap);
        si[ch] = h / 6.0 * (ql + 4.0 * qm * att_m + qr * t_simp);
    }
    tr[3] = 1.0 - t_trap;
    si[3] = 1.0 - t_simp;
    (tr, si, t_simp)
}

/// A block segment of the ray: [t1 of the previous one, t1] inside the block `probe` views
/// (set up once per segment, 5.5.3), at search depth `depth`.
#[derive(Clone, Copy)]
struct Seg<'a> {
    t1: f64,
    depth: usize,
    probe: Probe<'a>,
}

/// The interval of the initial discretisation still open at the end of the last segment.
#[derive(Clone, Copy, Debug)]
struct Open {
    sl: f64,
    fl: Coef,
    /// Nominal length `initial_step`·Δ_l of the level it started in.
    len: f64,
    /// Δ_l of that level.
    step: f64,
    seg: u32,
}

/// The part of a ray inside one patch block: the block, the ray's origin and direction,
/// its parameter range [t0, t1] there, and the level's step Δ_l.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Segment {
    pub block: BlockCtx,
    pub ray: (DVec3, DVec3),
    pub t: (f64, f64),
    pub step: f64,
}

/// The adaptive scheme of 4.3.2 for one ray, reused from ray to ray (scratch only).
///
/// The integration domain Ω is the whole ray, as in 4.3.1, not each block segment: the
/// stopping criterion e_glob ≤ c_tol·|S(G)| (eq. 4.10) then bounds the error relative to the
/// pixel, whereas a per-segment criterion would demand relative accuracy c_tol even from
/// faint segments and multiply the work. Every sample is read from the block segment that
/// holds it, at that block's level (5.5.3), but an interval of the initial discretisation G
/// does not restart at every block face: the kd decomposition (5.2) cuts a level into many
/// blocks, and with at least one interval (3 samples) per block segment the short segments
/// alone would cost more than fixed stepping. An interval runs on into the next segment
/// where the integrand stays C0 there, i.e. the segments meet at the same search depth of
/// the canonical vertex values (5.3), and the next block is not finer (its own, shorter
/// intervals start at its face so that its detail is resolved from the start, as k·Δ_l of
/// 5.5.2 asks).
#[derive(Default)]
pub(crate) struct AdaptiveRay<'a> {
    segs: Vec<Seg<'a>>,
    cur: Vec<Interval>,
    next: Vec<Interval>,
    open: Option<Open>,
    /// Simpson transparency of the initial intervals so far (for early ray termination).
    t_est: f64,
    /// Initial intervals left out by empty-space skipping (they still count for the bound on
    /// the intervals the refinement may make, so that bound is what it was without).
    skipped: usize,
}

impl<'a> AdaptiveRay<'a> {
    pub fn clear(&mut self) {
        self.segs.clear();
        self.cur.clear();
        self.open = None;
        self.t_est = 1.0;
        self.skipped = 0;
    }

    /// Transparency of the intervals gathered so far: the walk stops once it is below the
    /// early-termination threshold (what lies behind would get weight < 1 − threshold).
    pub fn transparency(&self) -> f64 {
        self.t_est
    }

    /// The classified sample at ray parameter `t`, read from the first segment from index
    /// `from` on that reaches `t` (so an interval's back end on a block face is read from the
    /// block the interval lies in).
    fn sample(&self, from: u32, t: f64) -> Coef {
        let segs = &self.segs[(from as usize).min(self.segs.len())..];
        let s = segs
            .iter()
            .find(|s| s.t1 >= t)
            .or(segs.last())
            .or(self.segs.last());
        match s {
            Some(s) => s.probe.coef(s.probe.at(t)),
            None => Coef::default(),
        }
    }

    /// Closes the open interval at `sr` (its middle and back end are sampled).
    fn close(&mut self, sr: f64, n_out: &mut Counts) {
        let Some(op) = self.open.take() else {
            return;
        };
        if sr <= op.sl {
            return;
        }
        self.push_initial(&op, sr, n_out);
    }

    /// Ends the open interval `op` at `sr` (two evaluations: middle and back end) and appends
    /// it to the initial discretisation; returns its back-end sample.
    fn push_initial(&mut self, op: &Open, sr: f64, n_out: &mut Counts) -> Coef {
        let fm = self.sample(op.seg, 0.5 * (op.sl + sr));
        let fr = self.sample(op.seg, sr);
        n_out.evaluations += 2;
        let iv = Interval::new((op.sl, sr), [op.fl, fm, fr], op.seg, None, 0);
        self.t_est *= iv.t_simp;
        self.cur.push(iv);
        fr
    }

    /// Appends segment [t0, t1] of block `b` (level step Δ_l = `step`) and the intervals of
    /// the initial discretisation G that end in it: length `initial_step`·Δ_l each, two
    /// evaluations (middle and back end; the front end is the previous interval's back end,
    /// shared where the integrand is continuous). Stops once the estimated transparency
    /// reaches `1 − stop_alpha`: nothing behind would be composited (early ray
    /// termination, 3.4.3).
    pub fn push_segment(
        &mut self,
        cls: &'a Classifier,
        segment: Segment,
        p: &AdaptiveParams,
        stop_alpha: f64,
        n_out: &mut Counts,
    ) {
        let Segment {
            block: b,
            ray: (o, d),
            t: (t0, t1),
            step,
        } = segment;
        if 1.0 - self.t_est >= stop_alpha {
            return;
        }
        let prev = self.segs.last().copied();
        let seg = self.segs.len() as u32;
        self.segs.push(Seg {
            t1,
            depth: b.depth,
            probe: cls.probe(&b, o, d),
        });
        // Continuous across the face: the segments meet (up to rounding) at the same search
        // depth, so the canonical vertex values make both blocks' interpolants agree there.
        let continuous = prev
            .is_some_and(|q| q.depth == b.depth && (q.t1 - t0).abs() <= 1e-12 * (1.0 + t0.abs()));
        let keep = continuous && self.open.is_some_and(|op| step >= op.step);
        let mut fl = None;
        if !keep {
            if let Some(q) = prev {
                self.close(q.t1, n_out);
                if continuous {
                    fl = self.cur.last().map(|iv| iv.fr);
                }
            }
            if 1.0 - self.t_est >= stop_alpha {
                return;
            }
            let fl = match fl {
                Some(f) => f,
                None => {
                    n_out.evaluations += 1;
                    self.sample(seg, t0)
                }
            };
            self.open = Some(Open {
                sl: t0,
                fl,
                len: step * p.initial_step,
                step,
                seg,
            });
        }
        // Full intervals that end inside this segment; the rest stays open.
        let cur = self.segs.len() as u32 - 1;
        // The end of the empty macro-cell the last skipped interval lay in.
        let mut empty_to = f64::NEG_INFINITY;
        while let Some(op) = self.open {
            let sr = op.sl + op.len;
            // A remainder below 1/1000 of an interval is not worth an interval of its own.
            if sr > t1 - 1e-3 * op.len {
                break;
            }
            // Empty-space skipping: an interval of this segment inside one empty macro-cell
            // has three transparent samples, and so has every bisection of it: its rules give
            // b = 0, T = 1 and a local error of 0, so it adds nothing to S(G) and is never
            // refined. It is left out; the grid goes on from its back end as before.
            if op.seg == cur {
                let probe = &self.segs[cur as usize].probe;
                if sr >= empty_to {
                    empty_to = probe.empty_until(op.sl).unwrap_or(f64::NEG_INFINITY);
                }
                if sr < empty_to {
                    self.skipped += 1;
                    // The back end's sample is transparent: η = 0, κ = 0 exactly.
                    self.open = Some(Open {
                        sl: sr,
                        fl: Coef::default(),
                        len: step * p.initial_step,
                        step,
                        seg: cur,
                    });
                    continue;
                }
            }
            let fr = self.push_initial(&op, sr, n_out);
            // Intervals that start here take this level's length.
            self.open = Some(Open {
                sl: sr,
                fl: fr,
                len: step * p.initial_step,
                step,
                seg: self.segs.len() as u32 - 1,
            });
            if 1.0 - self.t_est >= stop_alpha {
                self.open = None;
                return;
            }
        }
    }

    /// Closes the initial discretisation, refines it and composites S(G) into `ray`. Each
    /// iteration traverses the intervals front to back, weighting each local error
    /// |T(I) − S(I)| by the transparency accumulated in front of it (eq. 4.13), takes
    /// m_extr = max e_extr with the extrapolated error e_extr = e_loc²/e_loc(P(I)) (eq. 4.7,
    /// 4.8; e_loc/8 on the initial intervals, γ = 3 for the trapezoid rule), and stops when
    /// the global estimate |S(P(G)) − S(G)| (eq. 4.9; the first iteration compares with the
    /// trapezoid sum T(G)) is at most c_tol·|S(G)| (eq. 4.10). Otherwise it bisects every
    /// interval with e_loc ≥ m_extr, each at most `max_refinements` times; a bisection costs
    /// two evaluations (the midpoints of the halves). The passes and the interval count are
    /// bounded as well, so no input makes a ray's work or memory unbounded.
    pub fn finish(&mut self, p: &AdaptiveParams, ray: &mut RayState, n_out: &mut Counts) {
        if let Some(q) = self.segs.last().copied() {
            self.close(q.t1, n_out);
        }
        let mut prev: Option<[f64; 4]> = None;
        // Bounds on the work for integrands the estimate never accepts: every pass deepens
        // some interval by one level, so 2·max_refinements + 2 passes let all reach the
        // limit, and at most 64 times the initial intervals are kept.
        let budget = (self.cur.len() + self.skipped).saturating_mul(64);
        let max_passes = 2 * p.max_refinements as usize + 2;
        let mut passes = 0;
        loop {
            passes += 1;
            let mut w = ray.t;
            let (mut s_g, mut t_g) = ([0.0; 4], [0.0; 4]);
            let (mut m_extr, mut max_eloc): (f64, f64) = (0.0, 0.0);
            let mut end = self.cur.len();
            for (i, iv) in self.cur.iter_mut().enumerate() {
                for ch in 0..4 {
                    s_g[ch] += w * iv.simp[ch];
                    t_g[ch] += w * iv.trap[ch];
                }
                iv.eloc = w * iv.diff;
                max_eloc = max_eloc.max(iv.eloc);
                let extr = match iv.parent {
                    Some(pe) if pe > 0.0 => iv.eloc * iv.eloc / pe,
                    _ => iv.eloc / 8.0,
                };
                m_extr = m_extr.max(extr);
                w *= iv.t_simp;
                // The composite below stops here (early ray termination): what lies
                // behind is neither composited nor worth refining.
                if 1.0 - w >= ray.stop_alpha {
                    end = i + 1;
                    break;
                }
            }
            self.cur.truncate(end);
            let reference = prev.unwrap_or(t_g);
            let e_glob = (0..4)
                .map(|ch| (reference[ch] - s_g[ch]).abs())
                .fold(0.0, f64::max);
            let s_norm = s_g.iter().map(|x| x.abs()).fold(0.0, f64::max);
            if e_glob <= p.c_tol * s_norm || passes > max_passes || self.cur.len() >= budget {
                break;
            }
            prev = Some(s_g);
            // e_extr can exceed every e_loc where errors grow under bisection: the largest
            // error is always refined so that the iteration progresses.
            let threshold = m_extr.min(max_eloc);
            let mut next = std::mem::take(&mut self.next);
            next.clear();
            let mut refined = false;
            for iv in &self.cur {
                if iv.eloc >= threshold && iv.eloc > 0.0 && iv.depth < p.max_refinements {
                    refined = true;
                    let sm = 0.5 * (iv.sl + iv.sr);
                    let fa = self.sample(iv.seg, 0.5 * (iv.sl + sm));
                    let fb = self.sample(iv.seg, 0.5 * (sm + iv.sr));
                    n_out.evaluations += 2;
                    let (pe, dp) = (Some(iv.eloc), iv.depth + 1);
                    next.push(Interval::new(
                        (iv.sl, sm),
                        [iv.fl, fa, iv.fm],
                        iv.seg,
                        pe,
                        dp,
                    ));
                    // The right half starts at sm: in the first segment reaching it.
                    let rs = self.segs[iv.seg as usize..]
                        .iter()
                        .position(|s| s.t1 > sm)
                        .map_or(iv.seg, |k| iv.seg + k as u32);
                    next.push(Interval::new((sm, iv.sr), [iv.fm, fb, iv.fr], rs, pe, dp));
                } else {
                    next.push(*iv);
                }
            }
            std::mem::swap(&mut self.cur, &mut next);
            self.next = next;
            if !refined {
                break;
            }
        }
        for iv in &self.cur {
            n_out.intervals += 1;
            ray.composite_clipped([iv.simp[0], iv.simp[1], iv.simp[2]], iv.t_simp);
            if ray.done() {
                return;
            }
        }
    }
}
