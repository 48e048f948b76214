//! Step 1 (position interface): the time-optimal profile of one DOF, and its blocked
//! duration intervals.
//!
//! Every profile is written as *half 1* (the time-optimal velocity transition from the start
//! state `(v0, a0)` to a peak velocity `vp` at zero acceleration), an optional cruise at `vp`,
//! and *half 2* (the time-optimal transition from `(vp, 0)` to the target `(vf, af)`, computed
//! backwards in time). The displacement `D(vp)` of the two halves is a continuous, piecewise
//! smooth function of `vp`; its breakpoints are where a half changes direction or starts an
//! acceleration plateau. Step 1 candidates are the roots of `D(vp) = Δp` on `[v_min, v_max]`
//! (found per smooth piece by bracketing on a small fixed grid and bounded Brent iterations)
//! and the cruises at `v_max` / `v_min` when `D` there falls short. The shortest candidate is
//! time-optimal; the others give the blocked intervals (durations for which no profile exists).

use super::input::Limits;
use super::profile::{Profile, integrate};
use super::roots::brent;
use super::transition::{Transition, transition};
use crate::Real;

/// Largest number of step-1 candidates kept.
pub(crate) const MAX_CANDIDATES: usize = 12;

/// Interior sample fractions of every smooth piece of `D(vp)`.
const PIECE_SAMPLES: [Real; 3] = [0.25, 0.5, 0.75];

/// The position problem of one DOF after the brake.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PositionProblem {
    pub v0: Real,
    pub a0: Real,
    pub vf: Real,
    pub af: Real,
    /// Displacement still to go after the brake [unit].
    pub dp: Real,
    pub lim: Limits,
    /// Final-position tolerance [unit]: 1e-8 plus 1e-12 of the position magnitudes.
    pub p_tol: Real,
}

/// Which family a candidate belongs to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum Family {
    /// Half 1 to a peak velocity `vp` (zero acceleration), cruise `tc`, half 2.
    #[default]
    Peak,
    /// A first jerk segment of sign `s` from `a0` to `a1 = vp`, a plateau `tc` at `a1` (only at
    /// the acceleration limit), then the time-optimal transition to `(vf, af)`.
    Head(i8),
    /// Near-degenerate inputs: `vp = 0` nothing, `1` the acceleration change alone, `2` the
    /// time-optimal velocity transition alone, each used only when it already ends within the
    /// final-state tolerances; then a zero-jerk hold `tc` (step 2).
    Snap,
    /// The time reverse of [`Family::Head`]: the time-optimal transition to `(v2, a2 = vp)`,
    /// a plateau `tc`, and a last jerk segment (sign `s` in reversed time) to `af`.
    Tail(i8),
    /// Step 2 only: four jerk segments of signs `s, −s, s, −s` without plateaus (the
    /// acceleration turns three times without resting), durations `vp`, `tc`, and the two
    /// others fixed by the duration and the final acceleration.
    Alternating(i8),
}

/// A profile of the families: parameter `vp` and plateau / cruise time `tc`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Candidate {
    /// The family.
    pub family: Family,
    /// Peak velocity [unit/s] ([`Family::Peak`]) or turning acceleration [unit/s²].
    pub vp: Real,
    /// Cruise time at `vp` or plateau time [s].
    pub tc: Real,
    /// Total duration (without brake) [s].
    pub duration: Real,
}

/// Up to 8 `(jerk, duration)` segments.
pub(crate) type Segments = ([(Real, Real); 8], usize);

impl PositionProblem {
    /// The two halves for peak velocity `vp`.
    #[inline]
    pub fn halves(&self, vp: Real) -> (Transition, Transition) {
        let l = &self.lim;
        let h1 = transition(self.v0, self.a0, vp, 0.0, l.a_max, l.a_min, l.j_max);
        let h2 = transition(self.vf, -self.af, vp, 0.0, -l.a_min, -l.a_max, l.j_max);
        (h1, h2)
    }

    /// `(D(vp), T(vp))`: displacement and duration of the two halves.
    #[inline]
    pub fn eval(&self, vp: Real) -> (Real, Real) {
        let (h1, h2) = self.halves(vp);
        (h1.displacement + h2.displacement, h1.duration + h2.duration)
    }

    /// The time reverse of this problem (same displacement and durations).
    pub fn reversed(&self) -> Self {
        let l = &self.lim;
        Self {
            v0: self.vf,
            a0: -self.af,
            vf: self.v0,
            af: -self.a0,
            dp: self.dp,
            p_tol: self.p_tol,
            lim: Limits {
                a_max: -l.a_min,
                a_min: -l.a_max,
                ..*l
            },
        }
    }

    /// Head family: `(D, T, transition)` for sign `s`, turning acceleration `a1`, plateau `tp`.
    #[inline]
    pub fn head(&self, s: Real, a1: Real, tp: Real) -> (Real, Real, Real, Transition) {
        let l = &self.lim;
        let tau = (s * (a1 - self.a0) / l.j_max).max(0.0);
        let (p1, v1, _) = integrate(0.0, self.v0, self.a0, s * l.j_max, tau);
        let (p1, v1, _) = integrate(p1, v1, a1, 0.0, tp);
        let tr = transition(v1, a1, self.vf, self.af, l.a_max, l.a_min, l.j_max);
        (p1 + tr.displacement, tau + tp + tr.duration, tau, tr)
    }

    /// [`Family::Alternating`] with jerk `jm` (signed) and duration `t`: the sums
    /// `t1 + t3` and `t2 + t4` fixed by the duration and the acceleration change.
    #[inline]
    pub fn alternating_sums(&self, jm: Real, t: Real) -> (Real, Real) {
        let a = (self.af - self.a0) / jm;
        (0.5 * (t + a), 0.5 * (t - a))
    }

    /// [`Family::Alternating`]: the end `(p, v)` for durations `t1`, `t2` (sums `s1`, `s2`).
    #[inline]
    pub fn alternating_end(
        &self,
        jm: Real,
        t1: Real,
        t2: Real,
        s1: Real,
        s2: Real,
    ) -> (Real, Real) {
        let (p, v, a) = integrate(0.0, self.v0, self.a0, jm, t1);
        let (p, v, a) = integrate(p, v, a, -jm, t2);
        let (p, v, a) = integrate(p, v, a, jm, (s1 - t1).max(0.0));
        let (p, v, _) = integrate(p, v, a, -jm, (s2 - t2).max(0.0));
        (p, v)
    }

    /// The segments of a candidate, in time order.
    pub fn segments(&self, c: &Candidate) -> Segments {
        let mut out = ([(0.0, 0.0); 8], 0);
        let mut push = |j: Real, t: Real| {
            if t > 0.0 {
                out.0[out.1] = (j, t);
                out.1 += 1;
            }
        };
        match c.family {
            Family::Snap => {
                let l = &self.lim;
                if c.vp == 1.0 {
                    let j = if self.af >= self.a0 {
                        l.j_max
                    } else {
                        -l.j_max
                    };
                    push(j, (self.af - self.a0).abs() / l.j_max);
                } else if c.vp == 2.0 {
                    let tr = transition(
                        self.v0, self.a0, self.vf, self.af, l.a_max, l.a_min, l.j_max,
                    );
                    for k in 0..3 {
                        push(tr.j[k], tr.t[k]);
                    }
                }
                push(0.0, c.tc);
            }
            Family::Peak => {
                let (h1, h2) = self.halves(c.vp);
                for k in 0..3 {
                    push(h1.j[k], h1.t[k]);
                }
                push(0.0, c.tc);
                for k in (0..3).rev() {
                    push(h2.j[k], h2.t[k]);
                }
            }
            Family::Head(s) => {
                let s = Real::from(s);
                let (_, _, tau, tr) = self.head(s, c.vp, c.tc);
                push(s * self.lim.j_max, tau);
                push(0.0, c.tc);
                for k in 0..3 {
                    push(tr.j[k], tr.t[k]);
                }
            }
            Family::Alternating(s) => {
                let jm = Real::from(s) * self.lim.j_max;
                let (t1, t2) = (c.vp, c.tc);
                let (s1, s2) = self.alternating_sums(jm, c.duration);
                push(jm, t1);
                push(-jm, t2);
                push(jm, s1 - t1);
                push(-jm, s2 - t2);
            }
            Family::Tail(s) => {
                let r = self.reversed();
                let s = Real::from(s);
                let (_, _, tau, tr) = r.head(s, c.vp, c.tc);
                for k in (0..3).rev() {
                    push(tr.j[k], tr.t[k]);
                }
                push(0.0, c.tc);
                push(s * self.lim.j_max, tau);
            }
        }
        out
    }

    /// The sorted breakpoints of `D` inside `(v_min, v_max)`, with both ends; returns the count.
    pub fn breakpoints(&self, out: &mut [Real; 8]) -> usize {
        let l = &self.lim;
        let j2 = 2.0 * l.j_max;
        let (v0, a0, vf, af) = (self.v0, self.a0, self.vf, self.af);
        let inner = [
            v0 + a0 * a0.abs() / j2,
            v0 + (2.0 * l.a_max * l.a_max - a0 * a0) / j2,
            v0 - (2.0 * l.a_min * l.a_min - a0 * a0) / j2,
            vf - af * af.abs() / j2,
            vf + (2.0 * l.a_min * l.a_min - af * af) / j2,
            vf - (2.0 * l.a_max * l.a_max - af * af) / j2,
        ];
        out[0] = l.v_min;
        let mut n = 1;
        for x in inner {
            if x > l.v_min && x < l.v_max {
                out[n] = x;
                n += 1;
            }
        }
        out[n] = l.v_max;
        n += 1;
        // Insertion sort (n ≤ 8).
        for i in 1..n {
            let mut k = i;
            while k > 0 && out[k - 1] > out[k] {
                out.swap(k - 1, k);
                k -= 1;
            }
        }
        n
    }
}

/// The result of step 1 for one DOF.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Step1 {
    pub candidates: [Candidate; MAX_CANDIDATES],
    pub count: usize,
    /// Index of the time-optimal candidate.
    pub best: usize,
    /// Blocked open intervals `(lo, hi)` of the duration (without brake) [s].
    pub blocked: [(Real, Real); 2],
    pub blocked_count: usize,
}

impl Step1 {
    /// Time-optimal duration (without brake) [s].
    pub fn t_min(&self) -> Real {
        self.candidates[self.best].duration
    }

    fn add(&mut self, c: Candidate) {
        if !(c.duration.is_finite() && c.duration >= 0.0 && c.tc >= 0.0) {
            return;
        }
        for k in 0..self.count {
            let o = &self.candidates[k];
            let scale = 1.0 + o.vp.abs();
            if (o.vp - c.vp).abs() <= 1e-12 * scale && (o.tc - c.tc).abs() <= 1e-12 * (1.0 + o.tc) {
                return;
            }
        }
        if self.count < MAX_CANDIDATES {
            self.candidates[self.count] = c;
            self.count += 1;
        }
    }
}

/// Step 1 for one DOF; `None` when no candidate was found (numerical failure).
pub(crate) fn step1(pb: &PositionProblem) -> Option<Step1> {
    let mut s = Step1::default();
    let l = pb.lim;
    let dp = pb.dp;

    // Near-degenerate: nothing, the acceleration change alone or the velocity transition alone
    // (each a lower bound of the next) already ends within the final-state tolerances.
    for level in 0..3 {
        let c = Candidate {
            family: Family::Snap,
            vp: level as Real,
            tc: 0.0,
            duration: 0.0,
        };
        // Cheap closed-form rejection before building the profile.
        let (dp_end, dv_end) = match level {
            0 => (0.0, pb.v0),
            1 => {
                let j = if pb.af >= pb.a0 { l.j_max } else { -l.j_max };
                let (p1, v1, _) = integrate(0.0, pb.v0, pb.a0, j, (pb.af - pb.a0).abs() / l.j_max);
                (p1, v1)
            }
            _ => {
                let tr = transition(pb.v0, pb.a0, pb.vf, pb.af, l.a_max, l.a_min, l.j_max);
                (tr.displacement, pb.vf)
            }
        };
        if (dp_end - dp).abs() >= SNAP_POSITION || (dv_end - pb.vf).abs() >= SNAP_VELOCITY {
            continue;
        }
        let (seg, n) = pb.segments(&c);
        let duration = seg[..n].iter().map(|x| x.1).sum();
        let c = Candidate { duration, ..c };
        if check(pb, &c) {
            s.add(c);
            return Some(s);
        }
    }

    let mut pts = [0.0; 8];
    let n = pb.breakpoints(&mut pts);
    let g = |x: Real| pb.eval(x).0 - dp;

    // Cruise candidates at the velocity limits.
    let (d_hi, t_hi) = pb.eval(l.v_max);
    if d_hi < dp {
        let tc = (dp - d_hi) / l.v_max;
        s.add(Candidate {
            family: Family::Peak,
            vp: l.v_max,
            tc,
            duration: t_hi + tc,
        });
    }
    let (d_lo, t_lo) = pb.eval(l.v_min);
    if d_lo > dp {
        let tc = (dp - d_lo) / l.v_min;
        s.add(Candidate {
            family: Family::Peak,
            vp: l.v_min,
            tc,
            duration: t_lo + tc,
        });
    }

    // Roots of D(vp) = Δp, piece by piece.
    let mut xa = pts[0];
    let mut ga = d_lo - dp;
    let root = |s: &mut Step1, x: Real| {
        let (_, t) = pb.eval(x);
        s.add(Candidate {
            family: Family::Peak,
            vp: x,
            tc: 0.0,
            duration: t,
        });
    };
    if ga == 0.0 {
        root(&mut s, xa);
    }
    // The sample before `xa` (for two roots close together between three samples of the same
    // sign: a local minimum of |g| at the middle one is refined by a bounded golden section).
    let mut prev: Option<(Real, Real)> = None;
    for k in 0..n - 1 {
        let (lo, hi) = (pts[k], pts[k + 1]);
        let w = hi - lo;
        for i in 0..=PIECE_SAMPLES.len() {
            let xb = if i < PIECE_SAMPLES.len() {
                lo + PIECE_SAMPLES[i] * w
            } else {
                hi
            };
            let gb = if xb == l.v_max { d_hi - dp } else { g(xb) };
            if gb == 0.0 {
                root(&mut s, xb);
            } else if (ga < 0.0 && gb > 0.0) || (ga > 0.0 && gb < 0.0) {
                let x = brent(g, xa, xb, ga, gb);
                root(&mut s, x);
                // Approaching this sign change, g may have crossed zero and come back between
                // the two previous samples (a narrow dip at a breakpoint).
                if let Some((xp, gp)) = prev
                    && gp != 0.0
                    && (gp > 0.0) == (ga > 0.0)
                    && ga.abs() < gp.abs()
                {
                    let sg = ga.signum();
                    let (xm, gm) = golden_min(|x| sg * g(x), xp, xa);
                    if gm < 0.0 {
                        let gm = sg * gm;
                        root(&mut s, brent(g, xp, xm, gp, gm));
                        root(&mut s, brent(g, xm, xa, gm, ga));
                    }
                }
            } else if let Some((_, gp)) = prev
                && ga != 0.0
                && gp != 0.0
                && (gp > 0.0) != (ga > 0.0)
                && (gb > 0.0) == (ga > 0.0)
                && ga.abs() < gb.abs()
            {
                // Just after a sign change, g may come back across zero and leave again
                // between the next two samples (a narrow dip after a breakpoint).
                let sg = ga.signum();
                let (xm, gm) = golden_min(|x| sg * g(x), xa, xb);
                if gm < 0.0 {
                    let gm = sg * gm;
                    root(&mut s, brent(g, xa, xm, ga, gm));
                    root(&mut s, brent(g, xm, xb, gm, gb));
                }
            } else if let Some((xp, gp)) = prev
                && ga != 0.0
                && (gp > 0.0) == (ga > 0.0)
                && (gb > 0.0) == (ga > 0.0)
                && ga.abs() < gp.abs()
                && ga.abs() <= gb.abs()
            {
                let sg = ga.signum();
                let (xm, gm) = golden_min(|x| sg * g(x), xp, xb);
                if gm < 0.0 {
                    let gm = sg * gm;
                    root(&mut s, brent(g, xp, xm, gp, gm));
                    root(&mut s, brent(g, xm, xb, gm, gb));
                }
            }
            prev = Some((xa, ga));
            xa = xb;
            ga = gb;
        }
    }

    // Profiles whose acceleration turns without passing through zero.
    if pb.a0 != 0.0 || pb.af != 0.0 {
        turn_candidates(pb, false, &mut s);
        turn_candidates(&pb.reversed(), true, &mut s);
    }

    if s.count == 0 {
        return None;
    }
    let mut best = 0;
    for k in 1..s.count {
        if s.candidates[k].duration < s.candidates[best].duration {
            best = k;
        }
    }
    s.best = best;

    // Blocked intervals: only with a moving or accelerating target.
    if pb.vf != 0.0 || pb.af != 0.0 {
        let mut d = [0.0; MAX_CANDIDATES];
        let mut m = 0;
        for k in 0..s.count {
            d[m] = s.candidates[k].duration;
            m += 1;
        }
        let d = &mut d[..m];
        d.sort_unstable_by(|x, y| x.total_cmp(y));
        let mut u = [0.0; MAX_CANDIDATES];
        let mut nu = 0;
        for &x in d.iter() {
            if nu == 0 || x - u[nu - 1] > 1e-12 * (1.0 + x) {
                u[nu] = x;
                nu += 1;
            }
        }
        if nu >= 3 {
            s.blocked[0] = (u[1], u[2]);
            s.blocked_count = 1;
        }
        if nu >= 5 {
            s.blocked[1] = (u[3], u[4]);
            s.blocked_count = 2;
        }
    }
    Some(s)
}

/// Golden-section iterations of [`golden_min`] (the bracket shrinks to 0.618^60 ≈ 3e-13).
const GOLDEN_ITERATIONS: usize = 60;

/// A minimum `(x, f(x))` of `f` on `[a, b]` by a bounded golden section (exact for unimodal
/// `f`; otherwise some local minimum).
pub(crate) fn golden_min(f: impl Fn(Real) -> Real, mut a: Real, mut b: Real) -> (Real, Real) {
    const R: Real = 0.618_033_988_749_894_8;
    let mut c = b - R * (b - a);
    let mut d = a + R * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..GOLDEN_ITERATIONS {
        if fc < 0.0 || fd < 0.0 {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - R * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + R * (b - a);
            fd = f(d);
        }
    }
    if fc < fd { (c, fc) } else { (d, fd) }
}

/// Final-state tolerances of a candidate (those of the peer): position [unit], velocity
/// [unit/s], acceleration [unit/s²].
const SNAP_POSITION: Real = 1e-8;
const SNAP_VELOCITY: Real = 1e-8;
const SNAP_ACCELERATION: Real = 1e-10;

/// Grid points per parameter range of the head / tail families.
const TURN_SAMPLES: usize = 4;

/// Whether the candidate, built from rest at 0, ends at the target within the limits.
pub(crate) fn check(pb: &PositionProblem, c: &Candidate) -> bool {
    let (seg, n) = pb.segments(c);
    let mut p = Profile::start(0.0, pb.v0, pb.a0);
    for &(j, t) in &seg[..n] {
        p.push(j, t);
    }
    let (pe, ve, ae) = p.end();
    let l = &pb.lim;
    let (tv, ta) = end_tolerances(l, p.duration());
    (pe - pb.dp).abs() < pb.p_tol
        && (ve - pb.vf).abs() < tv
        && (ae - pb.af).abs() < ta
        && p.within_limits(l.v_min, l.v_max, l.a_min, l.a_max)
}

/// Final velocity and acceleration tolerances of a profile of duration `t`: those of the peer
/// (1e-8, 1e-10) plus the rounding that integrating the jerk over `t` accumulates.
pub(crate) fn end_tolerances(l: &Limits, t: Real) -> (Real, Real) {
    let a_scale = l.a_max.max(-l.a_min);
    (
        SNAP_VELOCITY + 4.0 * Real::EPSILON * a_scale * t,
        SNAP_ACCELERATION + 4.0 * Real::EPSILON * l.j_max * t,
    )
}

/// Head-family candidates of `pb` (or, with `tail`, of the reversed problem, stored as tail
/// candidates of the original).
fn turn_candidates(pb: &PositionProblem, tail: bool, out: &mut Step1) {
    let l = pb.lim;
    for s in [1i8, -1] {
        let sf = Real::from(s);
        let lim_a = if s > 0 { l.a_max } else { l.a_min };
        let fam = if tail {
            Family::Tail(s)
        } else {
            Family::Head(s)
        };
        let add = |out: &mut Step1, a1: Real, tp: Real, orig: &PositionProblem| {
            let (_, t, _, _) = pb.head(sf, a1, tp);
            let c = Candidate {
                family: fam,
                vp: a1,
                tc: tp,
                duration: t,
            };
            if check(orig, &c) {
                out.add(c);
            }
        };
        let orig = if tail { pb.reversed() } else { *pb };
        // The shape s, −s, s with turning accelerations a1, a2 is already in the peak family
        // when the middle segment crosses zero; otherwise a1 lies on the far side of zero from
        // the limit (needs s·a0 < 0) or a2 on the near side (needs s·af > 0).
        let (a0s, afs) = (sf * pb.a0, sf * pb.af);
        if !(a0s < 0.0 || afs > 0.0) {
            continue;
        }
        let (lo, hi) = (pb.a0, if afs > 0.0 { lim_a } else { 0.0 });
        if (hi - lo) * sf > 0.0 {
            let g = |a1: Real| pb.head(sf, a1, 0.0).0 - pb.dp;
            let mut xa = lo;
            let mut ga = g(xa);
            for k in 1..=TURN_SAMPLES {
                let xb = lo + (hi - lo) * (k as Real) / (TURN_SAMPLES as Real);
                let gb = g(xb);
                if gb == 0.0 {
                    add(out, xb, 0.0, &orig);
                } else if ga != 0.0 && (ga < 0.0) != (gb < 0.0) {
                    let x = brent(g, xa, xb, ga, gb);
                    add(out, x, 0.0, &orig);
                }
                xa = xb;
                ga = gb;
            }
        }
        // Plateau at the limit, up to where the velocity would leave its limit.
        let (_, v1, _) = integrate(
            0.0,
            pb.v0,
            pb.a0,
            sf * l.j_max,
            (sf * (lim_a - pb.a0) / l.j_max).max(0.0),
        );
        let v_lim = if s > 0 { l.v_max } else { l.v_min };
        let tp_end = (v_lim - lim_a * lim_a.abs() / (2.0 * l.j_max) - v1) / lim_a;
        if afs > 0.0 && tp_end > 0.0 {
            let g = |tp: Real| pb.head(sf, lim_a, tp).0 - pb.dp;
            let mut xa = 0.0;
            let mut ga = g(xa);
            for k in 1..=TURN_SAMPLES {
                let xb = tp_end * (k as Real) / (TURN_SAMPLES as Real);
                let gb = g(xb);
                if gb == 0.0 {
                    add(out, lim_a, xb, &orig);
                } else if ga != 0.0 && (ga < 0.0) != (gb < 0.0) {
                    let x = brent(g, xa, xb, ga, gb);
                    add(out, lim_a, x, &orig);
                }
                xa = xb;
                ga = gb;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Limits {
        Limits {
            v_max: 1.0,
            v_min: -1.0,
            a_max: 1.0,
            a_min: -1.0,
            j_max: 1.0,
        }
    }

    #[test]
    fn rest_to_rest_unit_limits() {
        let pb = PositionProblem {
            v0: 0.0,
            a0: 0.0,
            vf: 0.0,
            af: 0.0,
            dp: 1.0,
            lim: unit(),
            p_tol: 1e-8,
        };
        let s = step1(&pb).unwrap();
        assert!((s.t_min() - 3.174_802_103_9).abs() < 1e-9, "{}", s.t_min());
    }

    #[test]
    fn long_move_cruises() {
        // 0 → 10 with v = a = j = 1: 2 s up, 2 s down (2 units), cruise 8 s.
        let pb = PositionProblem {
            v0: 0.0,
            a0: 0.0,
            vf: 0.0,
            af: 0.0,
            dp: 10.0,
            lim: unit(),
            p_tol: 1e-8,
        };
        let s = step1(&pb).unwrap();
        assert!((s.t_min() - 12.0).abs() < 1e-12, "{}", s.t_min());
    }
}
