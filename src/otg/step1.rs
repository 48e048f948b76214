//! Step 1 (position interface): the time-optimal profile of one DOF, and its other time-extremal
//! profiles (the ends of its feasible duration ranges).
//!
//! Every profile is written as *half 1* (the time-optimal velocity transition from the start state
//! `(v0, a0)` to a peak velocity `vp` at zero acceleration), an optional cruise at `vp`, and *half
//! 2* (the time-optimal transition from `(vp, 0)` to the target `(vf, af)`, computed backwards in
//! time). The displacement `D(vp)` of the two halves is a continuous, piecewise smooth function of
//! `vp`; its breakpoints are where a half changes direction or starts an acceleration plateau. Step
//! 1 candidates are the roots of `D(vp) = Δp` on `[v_min, v_max]` and the cruises at `v_max` /
//! `v_min` when `D` there falls short. On every smooth piece the slope of `D` has the closed form
//! of [`HalfSlope`]. Where interval bounds of that slope over the piece show one sign, the piece is
//! monotone, and consecutive monotone pieces of one direction are merged (only the ends of the
//! merged run are evaluated); any other piece on which those bounds show that `D − Δp` keeps the
//! sign of its left end (mean value theorem), or on which the two halves' own extremes do
//! ([`PeakEval::piece_residual`], from the halves' slope numerators on the piece), holds no root
//! and is passed over; the rest are split into monotone sub-intervals at the zeros of the slope,
//! the roots of a polynomial of degree ≤ 3 (searched only where the two halves' slope numerators
//! have opposite signs, the only place a zero can be). Each monotone interval holds at most one
//! root, found by one bracketed Halley iteration on the closed-form slope and curvature
//! ([`PeakEval::root`]; no sampling, no local searches). `D`, `T` and the slope are evaluated by
//! [`PeakEval`] (the halves' constants computed once per call), not by [`transition`]. The head /
//! tail families are searched only where they can add a candidate (skipped in closed form
//! otherwise, see `turns_add_nothing`). The shortest candidate is time-optimal; the others are the
//! ends of the DOF's feasible duration ranges, from which `blocked.rs` decides the blocked
//! intervals gap by gap. A target at rest (`vf = af = 0`) has no blocked interval (any longer
//! duration: arrive, then wait), so there only the optimum is searched: the extreme root of
//! `D(vp) = Δp` on the side of the target from the quickest stop, the scan stopping at it
//! ([`rest_peak`]). With [`PositionProblem::optimum_only`] the shortest peak profile is the lowest
//! or the highest candidate, so only those two are searched ([`extreme_roots`]). The calculator
//! calls [`step1_into`], which writes the result into its per-DOF slot in place (no copy of the
//! candidate array on return).

use super::input::Limits;
use super::profile::{Profile, integrate};
#[cfg(test)]
use super::roots::brent;
use super::roots::{cubic_roots_in, quadratic_roots};
use super::step1_peak::PeakEval;
use super::step1_turn::turn_families;
use super::transition::{Transition, transition};
use crate::Real;

/// Largest number of step-1 candidates kept.
pub(crate) const MAX_CANDIDATES: usize = 12;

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
    /// Only the time-optimal profile can be used (the calculator's single enabled DOF without
    /// a minimum duration: no synchronization, no step 2): step 1 may then leave out every
    /// candidate it can show is not shorter than one it already has, and the ends of the
    /// feasible duration ranges (needed only for blocked intervals) are not wanted.
    pub optimum_only: bool,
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
            optimum_only: self.optimum_only,
            lim: Limits {
                a_max: -l.a_min,
                a_min: -l.a_max,
                ..*l
            },
        }
    }

    /// This problem mirrored in velocity (every state, the displacement and the limits
    /// negated): its peak profile at `-vp` is this one's at `vp` with every sign turned.
    pub fn negated(&self) -> Self {
        let l = &self.lim;
        Self {
            v0: -self.v0,
            a0: -self.a0,
            vf: -self.vf,
            af: -self.af,
            dp: -self.dp,
            p_tol: self.p_tol,
            optimum_only: self.optimum_only,
            lim: Limits {
                v_max: -l.v_min,
                v_min: -l.v_max,
                a_max: -l.a_min,
                a_min: -l.a_max,
                j_max: l.j_max,
            },
        }
    }

    /// Tests: a random problem with the start acceleration and target inside the limits.
    #[cfg(test)]
    pub fn random(r: &mut crate::math::SplitMix) -> Self {
        let lim = Limits {
            v_max: r.range([0.2, 3.0]),
            v_min: -r.range([0.2, 3.0]),
            a_max: r.range([0.05, 3.0]),
            a_min: -r.range([0.05, 3.0]),
            j_max: r.range([0.2, 30.0]),
        };
        let mut a = |lo: Real, hi: Real| lo + (hi - lo) * r.uniform();
        Self {
            v0: a(lim.v_min, lim.v_max),
            a0: a(0.9 * lim.a_min, 0.9 * lim.a_max),
            vf: a(lim.v_min, lim.v_max),
            af: a(0.9 * lim.a_min, 0.9 * lim.a_max),
            dp: a(-3.0, 3.0),
            lim,
            p_tol: 1e-8,
            optimum_only: false,
        }
    }
    /// Tests: a move of `dp` from rest to rest under `lim` (final tolerance 1e-8).
    #[cfg(test)]
    pub fn rest_to_rest(dp: Real, lim: Limits) -> Self {
        Self {
            v0: 0.0,
            a0: 0.0,
            vf: 0.0,
            af: 0.0,
            dp,
            lim,
            p_tol: 1e-8,
            optimum_only: false,
        }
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
    ///
    /// Each half has three breakpoints, already in ascending order: the start of its plateau
    /// downwards, its change of direction and the start of its plateau upwards (for half 1
    /// `v0 − (2·a_min² − a0²)/(2J) ≤ v0 + a0·|a0|/(2J) ≤ v0 + (2·a_max² − a0²)/(2J)`, since
    /// `a_min ≤ a0 ≤ a_max`; likewise for half 2). So the two triples are merged, not
    /// sorted by insertion, and the values outside `(v_min, v_max)` dropped, all without a
    /// data-dependent branch.
    pub fn breakpoints(&self, out: &mut [Real; 8]) -> usize {
        let l = &self.lim;
        let j2 = 2.0 * l.j_max;
        let (v0, a0, vf, af) = (self.v0, self.a0, self.vf, self.af);
        // The order holds in exact arithmetic; `sorted3` keeps it whatever the rounding (or an
        // acceleration a rounding outside its limits).
        let sorted = |lo: Real, mid: Real, hi: Real| {
            let [lo, mid, hi] = sorted3(lo, mid, hi);
            [lo, mid, hi, Real::INFINITY]
        };
        let first = sorted(
            v0 - (2.0 * l.a_min * l.a_min - a0 * a0) / j2,
            v0 + a0 * a0.abs() / j2,
            v0 + (2.0 * l.a_max * l.a_max - a0 * a0) / j2,
        );
        let second = sorted(
            vf - (2.0 * l.a_max * l.a_max - af * af) / j2,
            vf - af * af.abs() / j2,
            vf + (2.0 * l.a_min * l.a_min - af * af) / j2,
        );
        // Merge (each triple ends in +∞, so that an exhausted one is never taken), by the
        // select of `minsd` (no NaN here).
        let min = |x: Real, y: Real| if x < y { x } else { y };
        let mut merged = [0.0; 6];
        let (mut i, mut j) = (0, 0);
        for m in &mut merged {
            let (x, y) = (first[i & 3], second[j & 3]);
            let take_first = x <= y;
            *m = min(x, y);
            i += usize::from(take_first);
            j += usize::from(!take_first);
        }
        out[0] = l.v_min;
        let mut n = 1;
        for x in merged {
            out[n] = x;
            n += usize::from(x > l.v_min && x < l.v_max);
        }
        out[n] = l.v_max;
        n + 1
    }
}

/// `(x, y, z)` in ascending order by three compare-exchanges, written as the selects of the
/// `minsd` / `maxsd` instructions (no NaN here) so that they compile to those instead of
/// branches: for values that are ordered in exact arithmetic and may not be after rounding.
#[inline]
pub(crate) fn sorted3(x: Real, y: Real, z: Real) -> [Real; 3] {
    let order = |a: Real, b: Real| (if a < b { a } else { b }, if a > b { a } else { b });
    let (x, y) = order(x, y);
    let (y, z) = order(y, z);
    let (x, y) = order(x, y);
    [x, y, z]
}

/// The slope of one half's displacement on a smooth piece of `D(vp)`.
///
/// With the half mirrored to rise (sign `s`), its peak acceleration is `u = √(w0 + w1·vp)`
/// without a plateau (`w1 = s·J`, `w0 = a0²/2 − s·J·v0`) or the limit `u = √w0` with one
/// (`w1 = 0`), and `dD_half/dvp = s·vp/u + u/(2J) = (n0 + n1·vp) / (J·u)`: without plateau
/// `n1 = 3/2·s·J`, `n0 = w0/2`; with plateau `n1 = s·J`, `n0 = w0/2`. (Differentiate the
/// displacement of the two jerk segments, or of the plateau, with respect to `u`.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct HalfSlope {
    pub n0: Real,
    pub n1: Real,
    pub w0: Real,
    pub w1: Real,
}

impl HalfSlope {
    /// The half from `(v0, a0)` to `(vp, 0)` under `a_min < 0 < a_max`, jerk `jm` (the same
    /// case split as [`transition`]).
    #[inline]
    pub fn new(v0: Real, a0: Real, vp: Real, a_max: Real, a_min: Real, jm: Real) -> Self {
        let dv = vp - v0;
        let up = dv >= a0 * 0.5 * a0.abs() / jm;
        let (s, lim) = if up { (1.0, a_max) } else { (-1.0, -a_min) };
        let h = 0.5 * a0 * a0;
        if h + jm * s * dv > lim * lim {
            let w0 = lim * lim;
            Self {
                n0: 0.5 * w0,
                n1: s * jm,
                w0,
                w1: 0.0,
            }
        } else {
            let w0 = h - jm * s * v0;
            Self {
                n0: 0.5 * w0,
                n1: 1.5 * s * jm,
                w0,
                w1: s * jm,
            }
        }
    }

    /// `n0 + n1·x` (the slope times `J·u`).
    #[inline]
    fn numerator(&self, x: Real) -> Real {
        self.n0 + self.n1 * x
    }
}

impl PositionProblem {
    /// The slopes of the two halves' displacements at peak velocity `vp`.
    #[inline]
    pub fn half_slopes(&self, vp: Real) -> (HalfSlope, HalfSlope) {
        let l = &self.lim;
        (
            HalfSlope::new(self.v0, self.a0, vp, l.a_max, l.a_min, l.j_max),
            HalfSlope::new(self.vf, -self.af, vp, -l.a_min, -l.a_max, l.j_max),
        )
    }

    /// `dD/dvp` at `vp` from the closed-form half slopes (inside a smooth piece; one-sided
    /// at a breakpoint; infinite or NaN where a peak acceleration vanishes).
    #[cfg(test)]
    pub fn slope(&self, vp: Real) -> Real {
        let (h1, h2) = self.half_slopes(vp);
        let u1 = (h1.w0 + h1.w1 * vp).max(0.0).sqrt();
        let u2 = (h2.w0 + h2.w1 * vp).max(0.0).sqrt();
        (h1.numerator(vp) / u1 + h2.numerator(vp) / u2) / self.lim.j_max
    }

    /// The root `(vp, T(vp))` of `D(vp) = Δp` in the monotone interval `[a, b]` with
    /// `ga = D(a) − Δp`, `gb = D(b) − Δp` of opposite signs ([`PeakEval::root`]).
    #[cfg(test)]
    pub fn peak_root(&self, a: Real, b: Real, ga: Real, gb: Real) -> (Real, Real) {
        PeakEval::new(self).root(a, b, ga, gb)
    }

    /// The stationary points of `D` inside the smooth piece `(lo, hi)` (no breakpoint inside),
    /// ascending; returns the count (≤ 3).
    #[cfg(test)]
    pub fn stationary_points(&self, lo: Real, hi: Real, out: &mut [Real; 3]) -> usize {
        stationary_points(self.half_slopes(0.5 * (lo + hi)), lo, hi, out)
    }
}

/// The stationary points of `D` inside a smooth piece `(lo, hi)` whose halves have the slopes
/// `(h1, h2)`, ascending; returns the count (≤ 3).
///
/// `D' = 0` reads `N1·u2 + N2·u1 = 0` with `N = n0 + n1·x`, `u² = w0 + w1·x`; squaring
/// gives `N1²·u2² − N2²·u1² = 0`, quadratic or cubic in `x` (linear `D'` with two
/// plateaus); its roots that come from `N1·u2 = N2·u1` instead are dropped.
fn stationary_points(
    halves: (HalfSlope, HalfSlope),
    lo: Real,
    hi: Real,
    out: &mut [Real; 3],
) -> usize {
    stationary_points_in(halves, lo, hi, true, out)
}

/// The window of `(lo, hi)` that can hold a stationary point: `S = N1·u2 + N2·u1 = 0` with
/// `u1, u2 > 0` inside a piece needs `N1·N2 ≤ 0`. With `N = n1·(x − z)`, `z = −n0/n1`, and
/// slopes `n1` of one sign that is `[min z, max z]` (widened by 1e-9 of the piece for the
/// rounding of `z`); otherwise (two rays) the whole piece.
#[inline]
fn stationary_window(h1: &HalfSlope, h2: &HalfSlope, lo: Real, hi: Real) -> (Real, Real) {
    if h1.n1 * h2.n1 <= 0.0 {
        return (lo, hi);
    }
    let (z1, z2) = (-h1.n0 / h1.n1, -h2.n0 / h2.n1);
    let margin = 1e-9 * (hi - lo);
    (lo.max(z1.min(z2) - margin), hi.min(z1.max(z2) + margin))
}

/// [`stationary_points`], the cubic's roots searched only inside [`stationary_window`] when
/// `window` (the tests compare both).
fn stationary_points_in(
    (h1, h2): (HalfSlope, HalfSlope),
    lo: Real,
    hi: Real,
    window: bool,
    out: &mut [Real; 3],
) -> usize {
    if h1.w1 == 0.0 && h2.w1 == 0.0 {
        // Two plateaus: D' is linear.
        let (u1, u2) = (h1.w0.sqrt(), h2.w0.sqrt());
        let b = h1.n1 * u2 + h2.n1 * u1;
        if b != 0.0 {
            out[0] = -(h1.n0 * u2 + h2.n0 * u1) / b;
            return usize::from(out[0] > lo && out[0] < hi);
        }
        return 0;
    }
    let mut raw = [0.0; 3];
    let nr = if h1.w1 == h2.w1 {
        // Same direction, no plateau: N2 = N1 + dc/2, u2² = u1² + dc, so the squared
        // equation is dc·(N1² − N1·u1² − dc/4·u1²) (free of cancellation as dc → 0).
        let dc = h2.w0 - h1.w0;
        let (n0, n1, w0, w1) = (h1.n0, h1.n1, h1.w0, h1.w1);
        let (r, nq) = quadratic_roots(
            n1 * (n1 - w1),
            n1 * (n0 - w0) + n0 * (n1 - w1) - 0.25 * dc * w1,
            n0 * (n0 - w0) - 0.25 * dc * w0,
        );
        let mut m = 0;
        for &x in &r[..nq] {
            if x > lo && x < hi {
                raw[m] = x;
                m += 1;
            }
        }
        m
    } else {
        let sq = |h: &HalfSlope| [h.n0 * h.n0, 2.0 * h.n0 * h.n1, h.n1 * h.n1];
        let (q1, q2) = (sq(&h1), sq(&h2));
        let mut c = [0.0; 4];
        for k in 0..3 {
            c[k] += q1[k] * h2.w0 - q2[k] * h1.w0;
            c[k + 1] += q1[k] * h2.w1 - q2[k] * h1.w1;
        }
        let (wlo, whi) = if window {
            stationary_window(&h1, &h2, lo, hi)
        } else {
            (lo, hi)
        };
        if wlo < whi {
            cubic_roots_in(&c, wlo, whi, &mut raw)
        } else {
            0
        }
    };
    // Keep the roots of the sum S = N1·u2 + N2·u1, drop those of the difference.
    let mut m = 0;
    for &x in &raw[..nr] {
        let u1 = (h1.w0 + h1.w1 * x).max(0.0).sqrt();
        let u2 = (h2.w0 + h2.w1 * x).max(0.0).sqrt();
        let (a, b) = (h1.numerator(x) * u2, h2.numerator(x) * u1);
        if (a + b).abs() <= (a - b).abs() {
            out[m] = x;
            m += 1;
        }
    }
    m
}

/// `+1` (`-1`) when `D` rises (falls) strictly inside the smooth piece `(lo, hi)` with half
/// slopes `(h1, h2)`, `0` when that is not shown. `J·D' = N1/u1 + N2/u2` with numerators `N`
/// linear in `vp` and peak accelerations `u > 0` monotone inside the piece, so the end values
/// bound every factor: interval bounds of both quotients decide the sign when they can.
#[inline]
fn monotone_sign(h1: &HalfSlope, h2: &HalfSlope, lo: Real, hi: Real) -> Real {
    let (lower, upper) = scaled_slope_bounds(h1, h2, lo, hi);
    if lower > 0.0 {
        1.0
    } else if upper < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Lower and upper bounds of `J·D'` on the smooth piece `(lo, hi)` with half slopes
/// `(h1, h2)` (possibly infinite or NaN: then they prove nothing).
#[inline]
fn scaled_slope_bounds(h1: &HalfSlope, h2: &HalfSlope, lo: Real, hi: Real) -> (Real, Real) {
    let (l1, u1) = h1.quotient_bounds(lo, hi);
    let (l2, u2) = h2.quotient_bounds(lo, hi);
    (l1 + l2, u1 + u2)
}

/// Whether `g = D − Δp`, `ga` at `lo`, cannot reach zero on the smooth piece `(lo, hi)` whose
/// scaled slope `J·D'` lies in `[lower, upper]`: `g(x) ≥ ga + lower·(x − lo)/J` and
/// `g(x) ≤ ga + upper·(x − lo)/J` (mean value theorem), so a positive `ga` stays positive up
/// to `hi` when the first bound at `hi` is, a negative one when the second is (with a margin
/// of 1e-9 of `|ga|` for the rounding of both).
#[inline]
fn piece_keeps_sign(ga: Real, lower: Real, upper: Real, width_over_j: Real) -> bool {
    let margin = 1e-9 * ga.abs();
    (ga > 0.0 && ga + lower * width_over_j > margin)
        || (ga < 0.0 && ga + upper * width_over_j < -margin)
}

/// `+1` / `-1` for `x` positive / negative, `0` for zero (NaN: `0`).
#[inline]
fn sign_of(x: Real) -> Real {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The sign of `D'` at `x` inside a smooth piece with half slopes `(h1, h2)`, `0` where it is
/// not clear of the rounding of its two terms (or a peak acceleration vanishes).
#[inline]
fn slope_sign(h1: &HalfSlope, h2: &HalfSlope, x: Real) -> Real {
    let u1 = (h1.w0 + h1.w1 * x).max(0.0).sqrt();
    let u2 = (h2.w0 + h2.w1 * x).max(0.0).sqrt();
    let (t1, t2) = (h1.numerator(x) / u1, h2.numerator(x) / u2);
    let sum = t1 + t2;
    if sum.abs() > 1e-9 * (t1.abs() + t2.abs()) {
        sign_of(sum)
    } else {
        0.0
    }
}

impl HalfSlope {
    /// Lower and upper bounds of `N/u` on `(lo, hi)` (possibly infinite, or NaN when `0/0`;
    /// NaN fails every comparison, so it proves nothing).
    #[inline]
    fn quotient_bounds(&self, lo: Real, hi: Real) -> (Real, Real) {
        let (na, nb) = (self.numerator(lo), self.numerator(hi));
        let (n_min, n_max) = if na < nb { (na, nb) } else { (nb, na) };
        let (ua, ub) = (
            (self.w0 + self.w1 * lo).max(0.0).sqrt(),
            (self.w0 + self.w1 * hi).max(0.0).sqrt(),
        );
        let (u_min, u_max) = if ua < ub { (ua, ub) } else { (ub, ua) };
        let lower = if n_min >= 0.0 {
            n_min / u_max
        } else {
            n_min / u_min
        };
        let upper = if n_max <= 0.0 {
            n_max / u_max
        } else {
            n_max / u_min
        };
        (lower, upper)
    }
}

/// The result of step 1 for one DOF.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Step1 {
    pub candidates: [Candidate; MAX_CANDIDATES],
    pub count: usize,
    /// Index of the time-optimal candidate.
    pub best: usize,
}

impl Step1 {
    /// Time-optimal duration (without brake) [s].
    pub fn t_min(&self) -> Real {
        self.candidates[self.best].duration
    }

    /// The shortest candidate duration so far (infinite when there is none).
    #[inline]
    pub fn shortest(&self) -> Real {
        let mut best = Real::INFINITY;
        for c in &self.candidates[..self.count] {
            best = best.min(c.duration);
        }
        best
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

/// Step 1 for one DOF; `None` when no candidate was found (numerical failure). The
/// calculator calls [`step1_into`]; this form serves the tests of every stage.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn step1(pb: &PositionProblem) -> Option<Step1> {
    let mut out = None;
    step1_into(pb, &mut out);
    out
}

/// [`step1`] written in place into `out` (the calculator's per-DOF slot: no copy of the
/// candidate array on return); `None` when no candidate was found.
#[inline(never)]
pub(crate) fn step1_into(pb: &PositionProblem, out: &mut Option<Step1>) {
    // The slot's candidates beyond `count` are never read: emptied, not rewritten.
    let s = out.get_or_insert_with(Step1::default);
    s.count = 0;
    s.best = 0;
    let l = pb.lim;
    let dp = pb.dp;

    // A target at rest has no blocked interval (any longer duration: arrive, then wait), so
    // only the time-optimal candidate is wanted ([`rest_peak`]); its quickest stop `D(0)` is
    // also the velocity transition alone of the near-degenerate test below.
    let rest = (pb.vf == 0.0 && pb.af == 0.0).then(|| {
        let ev = PeakEval::new(pb);
        (ev, ev.eval(0.0).0)
    });

    // Near-degenerate: nothing, the acceleration change alone or the velocity transition alone
    // (each a lower bound of the next) already ends within the final-state tolerances.
    for level in 0..3 {
        let c = Candidate {
            family: Family::Snap,
            vp: level as Real,
            tc: 0.0,
            duration: 0.0,
        };
        // Cheap closed-form rejection before building the profile: the misses in position
        // and velocity.
        let (miss_p, miss_v) = match level {
            0 => (-dp, pb.v0 - pb.vf),
            1 => {
                let j = if pb.af >= pb.a0 { l.j_max } else { -l.j_max };
                let (p1, v1, _) = integrate(0.0, pb.v0, pb.a0, j, (pb.af - pb.a0).abs() / l.j_max);
                (p1 - dp, v1 - pb.vf)
            }
            _ => match &rest {
                Some((_, g0)) => (*g0, 0.0),
                None => {
                    let tr = transition(pb.v0, pb.a0, pb.vf, pb.af, l.a_max, l.a_min, l.j_max);
                    (tr.displacement - dp, 0.0)
                }
            },
        };
        if miss_p.abs() >= SNAP_POSITION || miss_v.abs() >= SNAP_VELOCITY {
            continue;
        }
        let (seg, n) = pb.segments(&c);
        let duration = seg[..n].iter().map(|x| x.1).sum();
        let c = Candidate { duration, ..c };
        if check(pb, &c) {
            s.add(c);
            return;
        }
    }

    search(pb, s, rest);

    if s.count == 0 {
        *out = None;
        return;
    }
    let mut best = 0;
    for k in 1..s.count {
        if s.candidates[k].duration < s.candidates[best].duration {
            best = k;
        }
    }
    s.best = best;
}

/// The candidates of the peak and turn families into `s`. With `rest` (a target at rest, which
/// has no blocked interval: its peak evaluator and `D(0) − Δp`) only the time-optimal one is
/// wanted: the peak family gives only its extreme root ([`rest_peak`]) and the turn families
/// are searched as with [`PositionProblem::optimum_only`].
fn search(pb: &PositionProblem, s: &mut Step1, rest: Option<(PeakEval, Real)>) {
    let l = pb.lim;
    if let Some((ev, g0)) = rest {
        rest_peak(pb, &ev, g0, s);
    } else {
        let ev = PeakEval::new(pb);
        let (g_lo, t_lo) = ev.eval(l.v_min);
        let (g_hi, t_hi) = ev.eval(l.v_max);
        // Cruise candidates at the velocity limits.
        if g_hi < 0.0 {
            s.add(cruise(l.v_max, g_hi, t_hi));
        }
        if g_lo > 0.0 {
            s.add(cruise(l.v_min, g_lo, t_lo));
        }
        if pb.optimum_only {
            extreme_roots(pb, &ev, s, g_lo, g_hi);
        } else {
            peak_roots(
                pb,
                &ev,
                s,
                (l.v_min, g_lo),
                (l.v_max, g_hi),
                false,
                Real::INFINITY,
            );
        }
    }

    // Profiles whose acceleration turns without passing through zero.
    if pb.a0 != 0.0 || pb.af != 0.0 {
        let pb = PositionProblem {
            optimum_only: pb.optimum_only || rest.is_some(),
            ..*pb
        };
        turn_families(&pb, s, Step1::add);
    }
}

/// The roots of `D(vp) = Δp` on `[x_start, x_end]` (`v_min ≤ x_start < x_end ≤ v_max`) into
/// `s` (`g_start`, `g_end`: `D − Δp` at the ends), in ascending order. With `first_only` it
/// stops after the first one added and returns the right end of the monotone interval that
/// held it, with `D − Δp` there (no other root lies between the two). With `first_only` and a
/// finite `t_cap` it also stops, adding nothing, at the first monotone interval with a sign
/// change where `T` is at least `t_cap` ([`PeakEval::min_duration`], then
/// [`PeakEval::least_duration`]): its root cannot be shorter than that.
fn peak_roots(
    pb: &PositionProblem,
    ev: &PeakEval,
    s: &mut Step1,
    (x_start, g_lo): (Real, Real),
    (x_end, g_hi): (Real, Real),
    first_only: bool,
    t_cap: Real,
) -> Option<(Real, Real)> {
    let l = pb.lim;
    let mut pts = [0.0; 8];
    let mut n = pb.breakpoints(&mut pts);
    if x_start > l.v_min {
        // The breakpoints above `x_start`, after it.
        let k = pts[..n].iter().take_while(|&&x| x <= x_start).count();
        pts.copy_within(k..n, 1);
        pts[0] = x_start;
        n = n - k + 1;
    }
    if x_end < l.v_max {
        n = pts[..n].iter().take_while(|&&x| x < x_end).count();
        pts[n] = x_end;
        n += 1;
    }
    // The last evaluation `(vp, T)`: a root is its last evaluated point, whose duration is
    // then reused.
    let last = core::cell::Cell::new((Real::NAN, Real::NAN));
    // The one before it (a bracket's two ends are often the last two evaluations).
    let prev = core::cell::Cell::new((Real::NAN, Real::NAN));
    let g = |x: Real| {
        let (r, t) = ev.eval(x);
        prev.set(last.get());
        last.set((x, t));
        r
    };
    // `T(x)` where one of the last two evaluations was at `x`, else NaN.
    let known_t = |x: Real| {
        let ((lx, lt), (px, pt)) = (last.get(), prev.get());
        if lx == x {
            lt
        } else if px == x {
            pt
        } else {
            Real::NAN
        }
    };

    // Roots of D(vp) = Δp, piece by piece. A piece on which interval bounds of the closed-form
    // slope show one sign (see [`monotone_sign`]) is monotone; consecutive monotone pieces of
    // one direction are merged into one run with at most one root. Any other piece is split at
    // the stationary points of D (closed form, see [`PositionProblem::stationary_points`])
    // into monotone sub-intervals, whose direction is the sign of the closed-form slope at
    // their middle ([`slope_sign`]). Each monotone interval with a sign change holds exactly
    // one root, found by one bracketed Halley iteration (D is continuous across breakpoints).
    // Two roots close together (a narrow dip) lie on both sides of the stationary point
    // between them. An interval on which D moves away from Δp holds no root and keeps the
    // sign of D − Δp, so its right end is not evaluated (only when a later interval needs it
    // for a bracket).
    let root = |s: &mut Step1, x: Real| {
        let (lx, lt) = last.get();
        let t = if lx == x { lt } else { ev.eval(x).1 };
        s.add(Candidate {
            family: Family::Peak,
            vp: x,
            tc: 0.0,
            duration: t,
        });
    };
    let capped = core::cell::Cell::new(false);
    // The left end of the next interval: `(x, D − Δp or NaN when not evaluated, its sign)`.
    let mut at = (pts[0], g_lo, sign_of(g_lo));
    // One monotone interval [at.0, xb] of direction `dir` (0: unknown): adds its root and moves
    // on.
    let step = |s: &mut Step1, at: &mut (Real, Real, Real), xb: Real, dir: Real| {
        let (xa, ga, sa) = *at;
        if xb != x_end && sa * dir > 0.0 {
            *at = (xb, Real::NAN, sa);
            return;
        }
        let gb = if xb == x_end { g_hi } else { g(xb) };
        if gb == 0.0 {
            root(s, xb);
        } else if sa * gb < 0.0 {
            let ga = if ga.is_nan() { g(xa) } else { ga };
            if ga == 0.0 {
                root(s, xa);
            } else if (ga < 0.0) != (gb < 0.0) {
                // Its root would last at least `t_cap`: not searched (`first_only` stops). The
                // halves' own least durations first, then the least `T` itself.
                if t_cap < Real::INFINITY
                    && (ev.min_duration(xa, xb) >= t_cap
                        || ev.least_duration((xa, known_t(xa)), (xb, known_t(xb))) >= t_cap)
                {
                    capped.set(true);
                    *at = (xb, gb, sign_of(gb));
                    return;
                }
                let (x, t) = ev.root(xa, xb, ga, gb);
                last.set((x, t));
                root(s, x);
            }
        }
        *at = (xb, gb, sign_of(gb));
    };
    let base = s.count;
    let done = |s: &Step1| first_only && (s.count > base || capped.get());
    if at.1 == 0.0 {
        root(s, at.0);
        if done(s) {
            return Some((at.0, at.1));
        }
    }
    // The pending monotone run ends at run_end with direction run_sign (0: none pending).
    let mut run_sign = 0.0;
    let mut run_end = at.0;
    for k in 0..n - 1 {
        let (lo, hi) = (pts[k], pts[k + 1]);
        if hi <= lo {
            continue;
        }
        let (h1, h2) = pb.half_slopes(0.5 * (lo + hi));
        let sign = monotone_sign(&h1, &h2, lo, hi);
        if sign != 0.0 && (run_sign == 0.0 || run_sign == sign) {
            run_sign = sign;
            run_end = hi;
            continue;
        }
        if run_sign != 0.0 {
            step(s, &mut at, run_end, run_sign);
            if done(s) {
                return Some((at.0, at.1));
            }
        }
        if sign != 0.0 {
            run_sign = sign;
            run_end = hi;
            continue;
        }
        run_sign = 0.0;
        // A piece on which D − Δp keeps the sign of its left end holds no root: no stationary
        // points needed (`at.0 == lo` here: every step ends where the next piece starts).
        let (lower, upper) = scaled_slope_bounds(&h1, &h2, lo, hi);
        let ga = if at.1.is_nan() { g(lo) } else { at.1 };
        at.1 = ga;
        // Nor one on which the halves' own extremes keep `D` on the side of `ga` (the lower
        // bound above zero for a positive `ga`, the upper one below it for a negative).
        let side = sign_of(ga);
        if piece_keeps_sign(ga, lower, upper, (hi - lo) / l.j_max)
            || (side != 0.0 && side * ev.piece_residual(lo, hi, (&h1, &h2), side) > 0.0)
        {
            at = (hi, Real::NAN, sign_of(ga));
            run_end = hi;
            continue;
        }
        let mut sp = [0.0; 3];
        let ns = stationary_points((h1, h2), lo, hi, &mut sp);
        for i in 0..=ns {
            let xb = if i < ns { sp[i] } else { hi };
            let dir = slope_sign(&h1, &h2, 0.5 * (at.0 + xb));
            step(s, &mut at, xb, dir);
            if done(s) {
                return Some((at.0, at.1));
            }
        }
        run_end = hi;
    }
    if run_sign != 0.0 {
        step(s, &mut at, run_end, run_sign);
        if done(s) {
            return Some((at.0, at.1));
        }
    }
    None
}

/// With only the optimum wanted, the peak family's lowest and highest candidates alone: the
/// shortest peak profile is one of them (`optimum_only_takes_an_extreme_root`). Below the
/// lower of the halves' turning velocities and zero both halves go down and `D` rises, above
/// the higher one and zero both go up and `D` and `T` rise
/// (`displacement_rises_beyond_the_turning_velocities`), so each extreme root is first looked
/// for on its side's monotone range, by one evaluation at its end:
/// - the lowest: the cruise at `v_min` (`g_lo > 0`), else the root below that end, else the
///   first root of the upward scan from there;
/// - the highest: the cruise at `v_max` (`g_hi < 0`), else the root above that end (searched
///   only where `T` there is below the best), else the first root of the negated problem's
///   upward scan down to where the lowest root's monotone interval ended (no root between).
///
/// The roots in between (dips of `D` near breakpoints, as in tracking states) are not
/// searched, nor the highest where a lower bound of `T` above that interval is not below the
/// best candidate ([`PeakEval::min_duration`]) or `D` is shown to stay above `Δp` there
/// ([`PeakEval::min_residual`]); the negated scan stops at the highest root's monotone interval
/// when `T` there is not below the best (its `t_cap`: in the unsynchronized 6-DOF tracking
/// family the highest root is found in three of four searches, and is the shorter in one of
/// four of those). On the wide 1-DOF inputs near our p99 (session 14), the highest root lay
/// above its range's end in 126 of 486 searches, every time shorter than the lowest; below it
/// the negated scan found none in 246 and roots no shorter in 114.
fn extreme_roots(pb: &PositionProblem, ev: &PeakEval, s: &mut Step1, g_lo: Real, g_hi: Real) {
    let l = pb.lim;
    let (turn_low, turn_high) = ev.turning_velocities();
    // Below both halves' turning velocities and zero both halves go down and `D` rises (each
    // half's slope `−vp/u + u/(2J)` is positive there): one evaluation at the upper end of
    // that range tells whether the lowest root lies in it (then found there by one root
    // search, that range its monotone interval) or above (the scan then starts there).
    let low = turn_low.min(0.0);
    let (mut start, mut below) = ((l.v_min, g_lo), false);
    if g_lo < 0.0 && low > l.v_min && low < l.v_max {
        let (gl, tl) = ev.eval(low);
        start = (low, gl);
        below = gl >= 0.0;
        if below {
            s.add(rising_root(ev, (l.v_min, g_lo, Real::NAN), (low, gl, tl)));
        }
    }
    let floor = if g_lo > 0.0 {
        (l.v_min, g_lo)
    } else if below {
        start
    } else {
        match peak_roots(pb, ev, s, start, (l.v_max, g_hi), true, Real::INFINITY) {
            Some(end) => end,
            // No root at all: nothing above either.
            None => return,
        }
    };
    // The highest root lies above the lowest one's monotone interval; none there can be
    // shorter than the best candidate so far when the duration bound there says so.
    if g_hi < 0.0 || ev.min_duration(floor.0, l.v_max) >= s.shortest() {
        return;
    }
    // Nor where `D` stays above `Δp` there: the sum of the halves' own minima does (90 % of
    // the searches that remain on the wide 1-DOF family, which find a root in 4 %).
    if ev.min_residual(floor.0, l.v_max) > 0.0 {
        return;
    }
    let best = s.shortest();
    // Above both halves' turning velocities `v0 + a0·|a0|/(2J)` (and zero) both halves go up:
    // each half's slope `vp/u + u/(2J)` is positive there, so `D` rises and holds at most one
    // root, and so does `T` ([`PeakEval::min_duration`]). One evaluation at the lower end `c`
    // of that range decides it: below `Δp` there, the highest root lies above `c` and lasts at
    // least `T(c)`; above, none lies above `c`.
    let c = turn_high.max(0.0).max(floor.0);
    let mut top = (l.v_max, g_hi);
    if c < l.v_max {
        let (gc, tc) = ev.eval(c);
        if gc <= 0.0 {
            if tc < best {
                s.add(rising_root(ev, (c, gc, tc), (l.v_max, g_hi, Real::NAN)));
            }
            return;
        }
        top = (c, gc);
    }
    // Else the highest root lies in `[floor, top]`: the negated problem's scan upwards from
    // `−top`. The candidates in the negated problem's terms while it adds, so that the
    // duplicate test of `Step1::add` compares values of one problem (its root at `−x` is this
    // one's `x`). The scan stops without a root where the duration bound of the highest root's
    // monotone interval is not below the best so far.
    negate_vp(s);
    peak_roots(
        &pb.negated(),
        &ev.negated(),
        s,
        (-top.0, -top.1),
        (-floor.0, -floor.1),
        true,
        best,
    );
    negate_vp(s);
}

/// The peak profile of the root of `D(vp) = Δp` on `[a, b]` where `D` rises, from
/// `(vp, D − Δp, T)` at the ends (`ga ≤ 0 ≤ gb`; `T` NaN where not evaluated).
fn rising_root(
    ev: &PeakEval,
    (a, ga, ta): (Real, Real, Real),
    (b, gb, tb): (Real, Real, Real),
) -> Candidate {
    let known = |x: Real, t: Real| if t.is_nan() { ev.eval(x).1 } else { t };
    let (vp, duration) = if ga == 0.0 {
        (a, known(a, ta))
    } else if gb == 0.0 {
        (b, known(b, tb))
    } else {
        ev.root(a, b, ga, gb)
    };
    Candidate {
        family: Family::Peak,
        vp,
        tc: 0.0,
        duration,
    }
}

/// The cruise at the velocity limit `vp` where `D(vp) − Δp = g` is short of the target
/// (`T(vp) = t`).
#[inline]
fn cruise(vp: Real, g: Real, t: Real) -> Candidate {
    let tc = -g / vp;
    Candidate {
        family: Family::Peak,
        vp,
        tc,
        duration: t + tc,
    }
}

/// Every candidate's `vp` between this problem's terms and the negated problem's (the peak
/// family's candidates only, before the turn families add theirs).
#[inline]
fn negate_vp(s: &mut Step1) {
    for c in &mut s.candidates[..s.count] {
        c.vp = -c.vp;
    }
}

/// The peak candidate of a target at rest (`vf = af = 0`), which has no blocked interval:
/// with `g(0) = D(0) − Δp` (the quickest stop, `vp = 0`, short of the target when negative)
/// the time-optimal peak profile is the largest root of `D(vp) = Δp` (the cruise at `v_max`
/// when `D(v_max) < Δp`) when `g(0) < 0`, else the smallest (the cruise at `v_min` when
/// `D(v_min) > Δp`). The largest is searched as the smallest of the negated problem, whose
/// scan stops at its first root. (Tested against the whole search,
/// `rest_target_takes_the_extreme_root`.)
fn rest_peak(pb: &PositionProblem, ev: &PeakEval, g0: Real, s: &mut Step1) {
    let mirrored = g0 < 0.0;
    let (q, ev) = if mirrored {
        (pb.negated(), ev.negated())
    } else {
        (*pb, *ev)
    };
    let l = q.lim;
    let (g_lo, t_lo) = ev.eval(l.v_min);
    if g_lo > 0.0 {
        s.add(cruise(l.v_min, g_lo, t_lo));
    } else {
        let g_hi = ev.eval(l.v_max).0;
        peak_roots(
            &q,
            &ev,
            s,
            (l.v_min, g_lo),
            (l.v_max, g_hi),
            true,
            Real::INFINITY,
        );
    }
    // `s` held nothing before (the near-degenerate candidate returns first).
    if mirrored {
        negate_vp(s);
    }
}

/// Final-state tolerances of a candidate (those of the peer): position [unit], velocity
/// [unit/s], acceleration [unit/s²].
const SNAP_POSITION: Real = 1e-8;
const SNAP_VELOCITY: Real = 1e-8;
const SNAP_ACCELERATION: Real = 1e-10;

/// Whether the candidate, built from rest at 0, ends at the target within the limits. As in
/// the calculator's validation, leading segments that start with the velocity still outside
/// its limits (a brake that could not bring it back inside) count as part of the brake (wide
/// case 542029 of the 10 M run: every head / tail profile of such a DOF was rejected).
pub(crate) fn check(pb: &PositionProblem, c: &Candidate) -> bool {
    let (seg, n) = pb.segments(c);
    let mut p = Profile::start(0.0, pb.v0, pb.a0);
    for &(j, t) in &seg[..n] {
        p.push(j, t);
    }
    let l = &pb.lim;
    p.absorb_outside_start(l.v_min, l.v_max);
    let (pe, ve, ae) = p.end();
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

    /// The shortest candidate duration of `s` (infinite when it has none).
    fn shortest(s: &Step1) -> Real {
        s.candidates[..s.count]
            .iter()
            .map(|c| c.duration)
            .fold(Real::INFINITY, Real::min)
    }

    /// The number of peak-family candidates of `s`.
    fn peak_count(s: &Step1) -> usize {
        s.candidates[..s.count]
            .iter()
            .filter(|c| c.family == Family::Peak)
            .count()
    }

    /// Asserts that a search for the optimum alone (`fast`) found candidates exactly when the
    /// whole search (`full`) did, with the same shortest duration to 1e-9 relative; both
    /// shortest durations (none when there are no candidates).
    fn same_optimum(pb: &PositionProblem, full: &Step1, fast: &Step1) -> Option<(Real, Real)> {
        assert_eq!(full.count == 0, fast.count == 0, "{pb:?}");
        if full.count == 0 {
            return None;
        }
        let (tf, tq) = (shortest(full), shortest(fast));
        assert!(
            (tf - tq).abs() <= 1e-9 * tf,
            "{pb:?}: {tq} instead of {tf}\nfull {:?}\nfast {:?}",
            &full.candidates[..full.count],
            &fast.candidates[..fast.count]
        );
        Some((tf, tq))
    }

    #[test]
    fn rest_target_takes_the_extreme_root() {
        // A target at rest: the search for the optimum alone (`rest_peak`: the extreme root on
        // the side of the target from the quickest stop, the scan stopping at it; the turn
        // families under the optimum-only bound) gives the shortest duration of the whole
        // search, on random starts (a0 = 0 in half of them; some start velocities forced
        // past a limit by the start acceleration) over random asymmetric limits.
        let mut r = crate::math::SplitMix(53);
        let (mut n, mut identical, mut multi, mut cruise, mut turn) = (0, 0, 0, 0, 0);
        let mut worst: Real = 0.0;
        for _ in 0..300_000 {
            let mut pb = PositionProblem::random(&mut r);
            pb.vf = 0.0;
            pb.af = 0.0;
            let u = r.uniform();
            if u < 0.5 {
                pb.a0 = 0.0;
            } else if u < 0.6 {
                // What a brake hands over: the velocity still past a limit, the acceleration
                // at the limit that brings it back.
                let l = pb.lim;
                if r.uniform() < 0.5 {
                    (pb.v0, pb.a0) = (l.v_max * (1.0 + 0.5 * r.uniform()), l.a_min);
                } else {
                    (pb.v0, pb.a0) = (l.v_min * (1.0 + 0.5 * r.uniform()), l.a_max);
                }
            }
            let (mut full, mut fast) = (Step1::default(), Step1::default());
            search(&pb, &mut full, None);
            let ev = PeakEval::new(&pb);
            search(&pb, &mut fast, Some((ev, ev.eval(0.0).0)));
            let Some((tf, tq)) = same_optimum(&pb, &full, &fast) else {
                continue;
            };
            n += 1;
            identical += usize::from(tf == tq);
            worst = worst.max((tf - tq).abs() / tf);
            multi += usize::from(peak_count(&full) > 1);
            assert!(peak_count(&fast) <= 1, "{pb:?}");
            let best = full.candidates[..full.count]
                .iter()
                .find(|c| c.duration == tf)
                .unwrap();
            cruise += usize::from(best.family == Family::Peak && best.tc > 0.0);
            turn += usize::from(best.family != Family::Peak);
        }
        // The draw covers every case: several peak roots, cruise and turning optima.
        assert!(n > 290_000, "{n}");
        assert!(
            multi > 2_000 && cruise > 100_000 && turn > 500,
            "{multi} {cruise} {turn}"
        );
        // Bit-identical but for the roots the negated problem's Newton reaches from the other
        // side (within the rounding: 99.03 % identical, worst 1.2e-14 relative at seed 53).
        assert!(identical * 100 > 95 * n, "{identical} of {n}");
        assert!(worst < 1e-11, "{worst}");
    }

    #[test]
    fn residual_bounds_hold() {
        // On random intervals (a quarter of the problems tracking-like: `D − Δp` touching zero
        // at a kink) the lower bound never exceeds `D − Δp` sampled on 401 points nor the upper
        // bound falls below it, and where every sample has one sign the bound shows it in most
        // cases (7 091 of 7 912 positive, 6 915 of 7 721 negative).
        let mut r = crate::math::SplitMix(61);
        let (mut positive, mut shown_above, mut negative, mut shown_below) = (0, 0, 0, 0);
        for _ in 0..20_000 {
            let mut pb = PositionProblem::random(&mut r);
            if r.uniform() < 0.25 {
                pb.dp = pb.eval(pb.vf).0 + 1e-3 * pb.vf;
            }
            let ev = PeakEval::new(&pb);
            let l = pb.lim;
            let (x, y) = (r.range([l.v_min, l.v_max]), r.range([l.v_min, l.v_max]));
            let (lo, hi) = (x.min(y), x.max(y));
            let (below, above) = (ev.min_residual(lo, hi), ev.max_residual(lo, hi));
            let (mut least, mut most) = (Real::INFINITY, Real::NEG_INFINITY);
            for i in 0..=400 {
                let g = ev.eval(lo + (hi - lo) * (i as Real) / 400.0).0;
                least = least.min(g);
                most = most.max(g);
            }
            assert!(below <= least, "{pb:?} on [{lo}, {hi}]: {below} > {least}");
            assert!(above >= most, "{pb:?} on [{lo}, {hi}]: {above} < {most}");
            positive += usize::from(least > 0.0);
            shown_above += usize::from(below > 0.0);
            negative += usize::from(most < 0.0);
            shown_below += usize::from(above < 0.0);
        }
        eprintln!(
            "residual bounds: shown positive on {shown_above} of {positive}, negative on \
             {shown_below} of {negative} intervals"
        );
        assert!(shown_above * 2 > positive, "{shown_above} of {positive}");
        assert!(shown_below * 2 > negative, "{shown_below} of {negative}");
    }

    #[test]
    fn optimum_only_takes_an_extreme_root() {
        // With only the optimum wanted the peak family gives its lowest and highest candidates
        // alone (`extreme_roots`); the shortest duration is that of the whole search, on random
        // problems (a quarter of them with the start at the natural velocity's breakpoint of a
        // tracking state: a root at a kink of `D`) and brake hand-over states.
        let mut r = crate::math::SplitMix(59);
        let (mut n, mut close, mut dropped) = (0, 0, 0);
        let mut worst: Real = 0.0;
        for _ in 0..300_000 {
            let mut pb = PositionProblem::random(&mut r);
            let u = r.uniform();
            if u < 0.25 {
                // The previous cycle's profile ends in a cruise at `vf`: `D − Δp` touches zero.
                pb.dp = pb.eval(pb.vf).0 + 1e-3 * pb.vf;
            } else if u < 0.35 {
                let l = pb.lim;
                (pb.v0, pb.a0) = (l.v_max * (1.0 + 0.5 * r.uniform()), l.a_min);
            }
            let (mut full, mut fast) = (Step1::default(), Step1::default());
            search(&pb, &mut full, None);
            pb.optimum_only = true;
            search(&pb, &mut fast, None);
            let Some((tf, tq)) = same_optimum(&pb, &full, &fast) else {
                continue;
            };
            n += 1;
            close += usize::from((tf - tq).abs() <= 1e-14 * tf);
            worst = worst.max((tf - tq).abs() / tf);
            assert!(peak_count(&fast) <= 2, "{pb:?}");
            dropped += usize::from(peak_count(&full) > peak_count(&fast));
        }
        assert!(n > 290_000, "{n}");
        // Roots in between are left out often enough for the test to mean something.
        assert!(dropped > 10_000, "{dropped}");
        // The same optimum up to rounding: the fast path's roots come from other brackets (the
        // monotone range below the turning velocities, the one above them), so they differ from
        // the whole search's in the last bits (bit for bit equal on 293 073 of 300 000, within
        // 1e-14 relative on all but 5, at most 8.4e-14).
        assert!(close * 1000 > 999 * n, "{close} of {n}");
        assert!(worst < 1e-12, "{worst}");
    }

    /// The breakpoints filtered and sorted one by one (the path before the merge).
    fn breakpoints_by_sorting(pb: &PositionProblem, out: &mut [Real; 8]) -> usize {
        let l = &pb.lim;
        let j2 = 2.0 * l.j_max;
        let (v0, a0, vf, af) = (pb.v0, pb.a0, pb.vf, pb.af);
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
        out[..n].sort_by(Real::total_cmp);
        n
    }

    #[test]
    fn piece_residual_bounds_hold() {
        // Inside one smooth piece of both halves (between consecutive breakpoints, the ends
        // often a half's direction change, where `D` can have a cusp; or a random part of such
        // a piece) the bounds from the pieces' slope numerators, and those of the general piece
        // search (`extreme_on`), never pass `D − Δp` at 201 points (ends included), and the two
        // agree (the same halves' extremes) within 1e-6 of the magnitudes.
        let mut r = crate::math::SplitMix(67);
        let mut pieces = 0;
        for _ in 0..5000 {
            let mut pb = PositionProblem::random(&mut r);
            if r.uniform() < 0.25 {
                pb.dp = pb.eval(pb.vf).0 + 1e-3 * pb.vf;
            }
            if r.uniform() < 0.25 {
                pb.a0 = 0.0;
            }
            for pb in [pb, pb.negated()] {
                let ev = PeakEval::new(&pb);
                let mut pts = [0.0; 8];
                let n = pb.breakpoints(&mut pts);
                for k in 0..n - 1 {
                    let (mut lo, mut hi) = (pts[k], pts[k + 1]);
                    if hi <= lo {
                        continue;
                    }
                    if r.uniform() < 0.5 {
                        let (x, y) = (r.range([lo, hi]), r.range([lo, hi]));
                        (lo, hi) = (x.min(y), x.max(y));
                    }
                    let (h1, h2) = pb.half_slopes(0.5 * (lo + hi));
                    let below = ev.piece_residual(lo, hi, (&h1, &h2), 1.0);
                    let above = ev.piece_residual(lo, hi, (&h1, &h2), -1.0);
                    let (general_below, general_above) =
                        (ev.min_residual(lo, hi), ev.max_residual(lo, hi));
                    let (mut least, mut most) = (Real::INFINITY, Real::NEG_INFINITY);
                    for i in 0..=200 {
                        let g = ev.eval(lo + (hi - lo) * (i as Real) / 200.0).0;
                        least = least.min(g);
                        most = most.max(g);
                    }
                    let ctx = || format!("{pb:?} [{lo}, {hi}]");
                    assert!(
                        below <= least && above >= most,
                        "{}: {below} {least} {most} {above}",
                        ctx()
                    );
                    assert!(general_below <= least && general_above >= most, "{}", ctx());
                    let scale = 1e-6 * (1.0 + pb.dp.abs() + least.abs() + most.abs());
                    assert!(
                        (below - general_below).abs() <= scale
                            && (above - general_above).abs() <= scale,
                        "{}: {below} {general_below} {above} {general_above}",
                        ctx()
                    );
                    pieces += 1;
                }
            }
        }
        assert!(pieces > 20_000, "{pieces}");
    }

    #[test]
    fn merged_breakpoints_equal_the_sorted_ones() {
        // Random problems, some with the accelerations at their limits (or outside them by a
        // rounding), equal breakpoints of both halves or breakpoints at the velocity limits:
        // the same values, bit for bit.
        let mut r = crate::math::SplitMix(3);
        let mut inner = 0;
        for i in 0..100_000 {
            let mut pb = PositionProblem::random(&mut r);
            match i % 6 {
                0 => pb.a0 = pb.lim.a_max,
                1 => pb.af = pb.lim.a_min,
                2 => (pb.vf, pb.af) = (pb.v0, (-pb.a0).clamp(pb.lim.a_min, pb.lim.a_max)),
                3 => {
                    let direct = pb.v0 + pb.a0 * pb.a0.abs() / (2.0 * pb.lim.j_max);
                    pb.lim.v_max = direct.max(0.01);
                }
                4 => (pb.a0, pb.af) = (pb.lim.a_min, pb.lim.a_max),
                _ => pb.a0 = pb.lim.a_max * (1.0 + 4.0 * Real::EPSILON),
            }
            let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
            let (na, nb) = (pb.breakpoints(&mut a), breakpoints_by_sorting(&pb, &mut b));
            assert_eq!(na, nb, "{pb:?}: {a:?} vs {b:?}");
            for (x, y) in a[..na].iter().zip(&b[..nb]) {
                assert_eq!(x.to_bits(), y.to_bits(), "{pb:?}: {a:?} vs {b:?}");
            }
            inner += na - 2;
        }
        assert!(inner > 200_000, "{inner}");
    }

    #[test]
    fn slope_is_the_derivative_of_the_displacement() {
        let mut r = crate::math::SplitMix(7);
        let mut checked = 0;
        for _ in 0..2000 {
            let pb = PositionProblem::random(&mut r);
            let mut pts = [0.0; 8];
            let n = pb.breakpoints(&mut pts);
            for k in 0..n - 1 {
                let (lo, hi) = (pts[k], pts[k + 1]);
                let h = 1e-6 * (hi - lo);
                for f in [0.1, 0.5, 0.9] {
                    let x = lo + f * (hi - lo);
                    let fd = (pb.eval(x + h).0 - pb.eval(x - h).0) / (2.0 * h);
                    let d = pb.slope(x);
                    // Truncation plus the rounding of D amplified by 1/h.
                    let tol = 1e-5 * (1.0 + d.abs()) + 1e-13 * (1.0 + pb.eval(x).0.abs()) / h;
                    assert!(
                        (fd - d).abs() <= tol,
                        "{pb:?} at {x}: finite difference {fd}, slope {d}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 6000);
    }

    /// High case 36601 of the 1 M run (session 5, DOF 0): two roots of `D` next to
    /// `vp = v0`, where half 1's peak acceleration vanishes and `D` grows like a square root;
    /// Newton's steps there fell below the resolution of `vp` while `D − Δp` was still 1e-8,
    /// and both candidates (the time-optimal one among them) failed `check`.
    #[test]
    fn peak_root_near_a_vanishing_peak_acceleration() {
        let lim = Limits {
            v_max: 24863.56294809988,
            v_min: -24863.56294809988,
            a_max: 24863.56294809988,
            a_min: -24863.56294809988,
            j_max: 12431.78147404994,
        };
        let pb = PositionProblem {
            v0: -21099.117581132574,
            a0: 0.0,
            vf: 4118.140395560058,
            af: 0.0,
            dp: -24197.329745046067,
            lim,
            p_tol: 1e-8 + 1e-12 * 20295.816704965084,
            optimum_only: false,
        };
        let s = step1(&pb).expect("step 1");
        let peaks = s.candidates[..s.count]
            .iter()
            .filter(|c| c.family == Family::Peak && c.tc == 0.0)
            .count();
        assert_eq!(peaks, 3, "{:?}", &s.candidates[..s.count]);
        for c in &s.candidates[..s.count] {
            assert!(check(&pb, c), "{c:?}");
        }
        assert!((s.t_min() - 2.84906).abs() < 1e-5, "{}", s.t_min());
    }

    /// Every monotone run with a sign change of `D − Δp` (a piece whose slope bounds show one
    /// sign) of 3 000 random problems (`Δp` scaled by 0.3): `f(pb, lo, hi, g(lo), g(hi))`.
    fn monotone_brackets(mut f: impl FnMut(&PositionProblem, Real, Real, Real, Real)) {
        let mut r = crate::math::SplitMix(31);
        for _ in 0..3000 {
            let mut pb = PositionProblem::random(&mut r);
            pb.dp *= 0.3;
            let mut pts = [0.0; 8];
            let n = pb.breakpoints(&mut pts);
            for k in 0..n - 1 {
                let (lo, hi) = (pts[k], pts[k + 1]);
                let (h1, h2) = pb.half_slopes(0.5 * (lo + hi));
                if monotone_sign(&h1, &h2, lo, hi) == 0.0 {
                    continue;
                }
                let (ga, gb) = (pb.eval(lo).0 - pb.dp, pb.eval(hi).0 - pb.dp);
                if ga == 0.0 || gb == 0.0 || (ga < 0.0) == (gb < 0.0) {
                    continue;
                }
                f(&pb, lo, hi, ga, gb);
            }
        }
    }

    #[test]
    fn peak_root_gives_the_roots_of_brent() {
        // On every monotone run with a sign change, the root with the closed-form slope and
        // curvature equals Brent's root to a few ulp of the bracket, or within the rounding of
        // D − Δp; its duration is T at that point.
        let mut roots = 0;
        monotone_brackets(|pb, lo, hi, ga, gb| {
            roots += 1;
            let g = |x: Real| pb.eval(x).0 - pb.dp;
            let xb = brent(g, lo, hi, ga, gb);
            let (xn, tn) = pb.peak_root(lo, hi, ga, gb);
            let t = pb.eval(xn).1;
            assert!((tn - t).abs() <= 8.0 * Real::EPSILON * t, "{tn} vs {t}");
            let (d, _) = pb.eval(xn);
            let (h1, h2) = pb.halves(xn);
            let noise =
                4.0 * Real::EPSILON * (h1.displacement.abs() + h2.displacement.abs() + pb.dp.abs());
            assert!(
                (xn - xb).abs() <= 1e-13 * (1.0 + lo.abs().max(hi.abs()))
                    || (d - pb.dp).abs() <= noise,
                "{pb:?} on [{lo}, {hi}]: Halley {xn}, Brent {xb}"
            );
        });
        assert!(roots > 1000, "{roots}");
    }

    #[test]
    fn halley_steps_save_evaluations() {
        // On the monotone runs of `peak_root_gives_the_roots_of_brent`, the root with the
        // closed-form curvature (Halley steps) against the same search without it (Newton
        // steps): the same root up to the rounding, in at most 80 % of the evaluations (5 031
        // against 6 714 on 1 356 roots).
        use super::super::roots::curved_root;
        let (mut roots, mut halley, mut newton) = (0, 0, 0);
        monotone_brackets(|pb, lo, hi, ga, gb| {
            roots += 1;
            let ev = PeakEval::new(pb);
            let count = |curved: bool, evals: &mut usize| {
                let calls = core::cell::Cell::new(0);
                let f = |x: Real| {
                    calls.set(calls.get() + 1);
                    let p = ev.at(x);
                    let c = if curved { p.curvature } else { 0.0 };
                    (p.residual, p.duration, p.slope, c, p.noise)
                };
                let (x, _, g) = curved_root(f, lo, hi, ga, gb);
                *evals += calls.get();
                (x, g)
            };
            let (xh, gh) = count(true, &mut halley);
            let (xn, gn) = count(false, &mut newton);
            let noise = 4.0 * ev.at(xh).noise;
            assert!(
                (xh - xn).abs() <= 1e-13 * (1.0 + lo.abs().max(hi.abs()))
                    || (gh.abs() <= noise && gn.abs() <= noise),
                "{pb:?} on [{lo}, {hi}]: Halley {xh} ({gh}), Newton {xn} ({gn})"
            );
        });
        eprintln!("halley: {halley} evaluations against Newton's {newton} on {roots} roots");
        assert!(roots > 1000, "{roots}");
        assert!(
            halley * 100 <= 80 * newton,
            "{halley} vs {newton} evaluations"
        );
    }

    #[test]
    fn stationary_points_split_pieces_into_monotone_parts() {
        // On every sub-interval between breakpoints and stationary points, the slope keeps
        // one sign on a dense grid; every interior stationary point has a vanishing slope.
        let mut r = crate::math::SplitMix(11);
        let mut found = 0;
        for _ in 0..2000 {
            let pb = PositionProblem::random(&mut r);
            let mut pts = [0.0; 8];
            let n = pb.breakpoints(&mut pts);
            for k in 0..n - 1 {
                let (lo, hi) = (pts[k], pts[k + 1]);
                let mut sp = [0.0; 3];
                let ns = pb.stationary_points(lo, hi, &mut sp);
                found += ns;
                let mut edges = [lo, 0.0, 0.0, 0.0, hi];
                edges[1..=ns].copy_from_slice(&sp[..ns]);
                edges[ns + 1] = hi;
                for &x in &sp[..ns] {
                    let scale = pb.slope(x - 1e-3 * (hi - lo)).abs() + 1e-9;
                    assert!(pb.slope(x).abs() <= 1e-6 * scale.max(1.0), "{pb:?} at {x}");
                }
                for e in 0..=ns {
                    let (a, b) = (edges[e], edges[e + 1]);
                    let mut sign = 0.0;
                    for i in 1..200 {
                        let x = a + (b - a) * (i as Real) / 200.0;
                        let d = pb.slope(x);
                        if d.abs() < 1e-9 {
                            continue;
                        }
                        if sign == 0.0 {
                            sign = d.signum();
                        }
                        assert_eq!(sign, d.signum(), "{pb:?}: slope changes sign at {x}");
                    }
                }
            }
        }
        assert!(found > 100, "{found}");
    }

    #[test]
    fn the_stationary_window_keeps_every_stationary_point() {
        // The cubic's roots searched only where N1·N2 ≤ 0 give the same stationary points as
        // the search over the whole piece, on every piece of random problems.
        let mut r = crate::math::SplitMix(13);
        let (mut found, mut narrowed) = (0, 0);
        for _ in 0..4000 {
            let pb = PositionProblem::random(&mut r);
            let mut pts = [0.0; 8];
            let n = pb.breakpoints(&mut pts);
            for k in 0..n - 1 {
                let (lo, hi) = (pts[k], pts[k + 1]);
                let halves = pb.half_slopes(0.5 * (lo + hi));
                let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
                let na = stationary_points_in(halves, lo, hi, true, &mut a);
                let nb = stationary_points_in(halves, lo, hi, false, &mut b);
                assert_eq!(na, nb, "{pb:?} on [{lo}, {hi}]: {a:?} vs {b:?}");
                for (x, y) in a[..na].iter().zip(&b[..nb]) {
                    assert!(
                        (x - y).abs() <= 1e-12 * (1.0 + x.abs()),
                        "{pb:?}: {x} vs {y}"
                    );
                }
                found += na;
                let (wlo, whi) = stationary_window(&halves.0, &halves.1, lo, hi);
                narrowed += usize::from(wlo > lo || whi < hi);
            }
        }
        assert!(found > 100 && narrowed > 1000, "{found} {narrowed}");
    }

    #[test]
    fn every_sign_change_on_a_dense_grid_is_a_candidate() {
        // Every sign change of D(vp) − Δp on a dense grid has a peak candidate in its grid
        // cell (the case that once missed two roots on a piece with two plateaus).
        let mut r = crate::math::SplitMix(5);
        let mut changes = 0;
        for _ in 0..400 {
            let mut pb = PositionProblem::random(&mut r);
            // Targets that move make several roots (blocked intervals) common.
            pb.dp *= 0.3;
            let s = step1(&pb).expect("step 1");
            let l = pb.lim;
            let m = 4000;
            let x_of = |i: usize| l.v_min + (l.v_max - l.v_min) * (i as Real) / (m as Real);
            let mut prev = pb.eval(l.v_min).0 - pb.dp;
            for i in 1..=m {
                let g = pb.eval(x_of(i)).0 - pb.dp;
                if (g < 0.0) != (prev < 0.0) {
                    changes += 1;
                    let (a, b) = (x_of(i - 1), x_of(i));
                    let hit = s.candidates[..s.count]
                        .iter()
                        .any(|c| c.family == Family::Peak && c.tc == 0.0 && c.vp >= a && c.vp <= b);
                    assert!(hit, "{pb:?}: root in [{a}, {b}] missed");
                }
                prev = g;
            }
        }
        assert!(changes > 200, "{changes}");
    }

    #[test]
    fn rest_to_rest_unit_limits() {
        let pb = PositionProblem::rest_to_rest(1.0, unit());
        let s = step1(&pb).unwrap();
        assert!((s.t_min() - 3.174_802_103_9).abs() < 1e-9, "{}", s.t_min());
    }

    #[test]
    fn long_move_cruises() {
        // 0 → 10 with v = a = j = 1: 2 s up, 2 s down (2 units), cruise 8 s.
        let pb = PositionProblem::rest_to_rest(10.0, unit());
        let s = step1(&pb).unwrap();
        assert!((s.t_min() - 12.0).abs() < 1e-12, "{}", s.t_min());
    }
}
