//! Step 1 (position interface): the time-optimal profile of one DOF, and its other
//! time-extremal profiles (the ends of its feasible duration ranges).
//!
//! Every profile is written as *half 1* (the time-optimal velocity transition from the start
//! state `(v0, a0)` to a peak velocity `vp` at zero acceleration), an optional cruise at `vp`,
//! and *half 2* (the time-optimal transition from `(vp, 0)` to the target `(vf, af)`, computed
//! backwards in time). The displacement `D(vp)` of the two halves is a continuous, piecewise
//! smooth function of `vp`; its breakpoints are where a half changes direction or starts an
//! acceleration plateau. Step 1 candidates are the roots of `D(vp) = Δp` on `[v_min, v_max]`
//! and the cruises at `v_max` / `v_min` when `D` there falls short. On every smooth piece the
//! slope of `D` has the closed form of [`HalfSlope`]. Where interval bounds of that slope over
//! the piece show one sign, the piece is monotone, and consecutive monotone pieces of one
//! direction are merged (only the ends of the merged run are evaluated); any other piece on
//! which those bounds show that `D − Δp` keeps the sign of its left end (mean value theorem)
//! holds no root and is passed over; the rest are split into monotone sub-intervals at the
//! zeros of the slope, the roots of a polynomial of degree ≤ 3 (searched only where the two
//! halves' slope numerators have opposite signs, the only place a zero can be). Each
//! monotone interval holds at most one root, found by one bracketed Newton on the
//! closed-form slope ([`PeakEval::root`]; no sampling, no local searches). `D`, `T` and the
//! slope are evaluated by [`PeakEval`] (the halves' constants computed once per call), not
//! by [`transition`]. The head / tail families are searched only where they
//! can add a candidate (skipped in closed form otherwise, see `turns_add_nothing`). The
//! shortest candidate is time-optimal; the others are the ends of the DOF's feasible duration
//! ranges, from which `blocked.rs` decides the blocked intervals gap by gap.

use super::input::Limits;
use super::profile::{Profile, integrate};
use super::roots::{brent, cubic_roots_in, quadratic_roots};
use super::step1_peak::PeakEval;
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

    /// `dD/da1` of [`Self::head`] without plateau (`tp = 0`), inside a smooth piece.
    ///
    /// `D = p1(a1) + X(v1(a1), a1)` with `X` the inner transition's displacement, so
    /// `dD/da1 = s·v1/J + X_v·s·a1/J + X_a`. The partials of `X` follow from the sensitivities
    /// of its end state: lengthening segment `k` (end state `(v_k, a_k)`, remaining time
    /// `R_k`) by `δ` moves the end by `δ·(v_k + a_k·R_k + j_k·R_k²/2, a_k + j_k·R_k, j_k)`, a
    /// start change `(δv, δa)` by `(T·δv + T²/2·δa, δv + T·δa, δa)`; the durations re-time so
    /// that the end velocity and acceleration stay (and, with a plateau, so that the first
    /// segment still ends at the limit).
    pub fn head_slope(&self, s: Real, a1: Real) -> Real {
        self.head_with_slope(s, a1).2
    }

    /// `(D, T, dD/da1)` of [`Self::head`] without plateau: one evaluation for both.
    #[inline]
    pub fn head_with_slope(&self, s: Real, a1: Real) -> (Real, Real, Real) {
        let jm = self.lim.j_max;
        let (d, t, tau, tr) = self.head(s, a1, 0.0);
        let (_, v1, _) = integrate(0.0, self.v0, self.a0, s * jm, tau);
        let (xv, xa) = transition_partials(&tr, v1, a1);
        (d, t, s * v1 / jm + xv * s * a1 / jm + xa)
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

/// `(∂X/∂v, ∂X/∂a)` of a transition's displacement `X` with respect to its start state
/// `(v, a)` (see [`PositionProblem::head_slope`]).
fn transition_partials(tr: &Transition, v: Real, a: Real) -> (Real, Real) {
    let t = tr.t;
    let j = tr.j;
    let total = t[0] + t[1] + t[2];
    // End state and remaining time after each segment.
    let (mut vk, mut ak) = (v, a);
    let mut sens = [(0.0, 0.0, 0.0); 3];
    let mut rem = total;
    for k in 0..3 {
        vk += ak * t[k] + 0.5 * j[k] * t[k] * t[k];
        ak += j[k] * t[k];
        rem -= t[k];
        let r = rem.max(0.0);
        sens[k] = (vk + ak * r + 0.5 * j[k] * r * r, ak + j[k] * r, j[k]);
    }
    let start = [(total, 1.0, 0.0), (0.5 * total * total, total, 1.0)];
    let mut out = [0.0; 2];
    for (i, &(ps, vs, as_)) in start.iter().enumerate() {
        let (d0, d1, d2);
        if t[1] > 0.0 {
            // The first segment ends at the limit: `a + j0·t0` fixed.
            d0 = -as_ / j[0];
            d2 = -(as_ + j[0] * d0) / j[2];
            d1 = -(vs + sens[0].1 * d0 + sens[2].1 * d2) / sens[1].1;
        } else {
            // No plateau: `t0`, `t2` re-time to keep the end velocity and acceleration.
            let det = sens[0].1 * j[2] - sens[2].1 * j[0];
            d0 = (-vs * j[2] + sens[2].1 * as_) / det;
            d2 = (-sens[0].1 * as_ + j[0] * vs) / det;
            d1 = 0.0;
        }
        out[i] = ps + sens[0].0 * d0 + sens[1].0 * d1 + sens[2].0 * d2;
    }
    (out[0], out[1])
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
#[inline(never)]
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
    let ev = PeakEval::new(pb);
    // The last evaluation `(vp, T)`: a root is its last evaluated point, whose duration is
    // then reused.
    let last = core::cell::Cell::new((Real::NAN, Real::NAN));
    let g = |x: Real| {
        let (r, t) = ev.eval(x);
        last.set((x, t));
        r
    };

    // Cruise candidates at the velocity limits.
    let (g_hi, t_hi) = ev.eval(l.v_max);
    if g_hi < 0.0 {
        let tc = -g_hi / l.v_max;
        s.add(Candidate {
            family: Family::Peak,
            vp: l.v_max,
            tc,
            duration: t_hi + tc,
        });
    }
    let (g_lo, t_lo) = ev.eval(l.v_min);
    if g_lo > 0.0 {
        let tc = -g_lo / l.v_min;
        s.add(Candidate {
            family: Family::Peak,
            vp: l.v_min,
            tc,
            duration: t_lo + tc,
        });
    }

    // Roots of D(vp) = Δp, piece by piece. A piece on which interval bounds of the closed-form
    // slope show one sign (see [`monotone_sign`]) is monotone; consecutive monotone pieces of
    // one direction are merged into one run with at most one root. Any other piece is split at
    // the stationary points of D (closed form, see [`PositionProblem::stationary_points`])
    // into monotone sub-intervals, whose direction is the sign of the closed-form slope at
    // their middle ([`slope_sign`]). Each monotone interval with a sign change holds exactly
    // one root, found by one bracketed Newton (D is continuous across breakpoints). Two roots
    // close together (a narrow dip) lie on both sides of the stationary point between them.
    // An interval on which D moves away from Δp holds no root and keeps the sign of D − Δp,
    // so its right end is not evaluated (only when a later interval needs it for a bracket).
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
    // The left end of the next interval: `(x, D − Δp or NaN when not evaluated, its sign)`.
    let mut at = (pts[0], g_lo, sign_of(g_lo));
    // One monotone interval [at.0, xb] of direction `dir` (0: unknown): adds its root and moves
    // on.
    let step = |s: &mut Step1, at: &mut (Real, Real, Real), xb: Real, dir: Real| {
        let (xa, ga, sa) = *at;
        if xb != l.v_max && sa * dir > 0.0 {
            *at = (xb, Real::NAN, sa);
            return;
        }
        let gb = if xb == l.v_max { g_hi } else { g(xb) };
        if gb == 0.0 {
            root(s, xb);
        } else if sa * gb < 0.0 {
            let ga = if ga.is_nan() { g(xa) } else { ga };
            if ga == 0.0 {
                root(s, xa);
            } else if (ga < 0.0) != (gb < 0.0) {
                let (x, t) = ev.root(xa, xb, ga, gb);
                last.set((x, t));
                root(s, x);
            }
        }
        *at = (xb, gb, sign_of(gb));
    };
    if at.1 == 0.0 {
        root(&mut s, at.0);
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
            step(&mut s, &mut at, run_end, run_sign);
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
        if piece_keeps_sign(ga, lower, upper, (hi - lo) / l.j_max) {
            at = (hi, Real::NAN, sign_of(ga));
            run_end = hi;
            continue;
        }
        let mut sp = [0.0; 3];
        let ns = stationary_points((h1, h2), lo, hi, &mut sp);
        for i in 0..=ns {
            let xb = if i < ns { sp[i] } else { hi };
            let dir = slope_sign(&h1, &h2, 0.5 * (at.0 + xb));
            step(&mut s, &mut at, xb, dir);
        }
        run_end = hi;
    }
    if run_sign != 0.0 {
        step(&mut s, &mut at, run_end, run_sign);
    }

    // Profiles whose acceleration turns without passing through zero.
    if (pb.a0 != 0.0 || pb.af != 0.0) && !turns_add_nothing(pb, &s) {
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
    Some(s)
}

/// Whether the head / tail families can add nothing to the candidates of `s`, shown in
/// closed form when `a0` and `af` do not have opposite signs.
///
/// Take `af = 0` first. The head family then needs `s·a0 < 0` and its first segment stops
/// short of zero; its transition either turns away from zero (and comes back without crossing
/// it) or goes on through zero, and then the whole profile is a zero-cruise peak profile (half
/// 1 up to where the acceleration crosses zero, half 2 the rest). The tail family is the time
/// reverse, and a target acceleration of the sign of `a0` adds only turns on the same side.
/// So every head / tail profile that is not already a peak candidate keeps the acceleration at
/// one sign `σ` (that of `a0`, or of `af` when `a0 = 0`): the velocity runs monotonically from
/// `v0` to `vf` (so `σ·(vf − v0) > 0`) and the displacement lies between `min(v0, vf)·T` and
/// `max(v0, vf)·T`. None exists when these fail; with a target at rest (no blocked intervals
/// needed) none is shorter than the best candidate either when
/// `(|Δp| − p_tol) / max(|v0|, |vf|)` is at least the best duration.
fn turns_add_nothing(pb: &PositionProblem, s: &Step1) -> bool {
    if pb.a0 * pb.af < 0.0 {
        return false;
    }
    let sigma = if pb.a0 != 0.0 {
        pb.a0.signum()
    } else {
        pb.af.signum()
    };
    let (v0, vf, dp, tol) = (pb.v0, pb.vf, pb.dp, pb.p_tol);
    if sigma * (vf - v0) <= 0.0 {
        return true;
    }
    if (v0.min(vf) >= 0.0 && dp < -tol) || (v0.max(vf) <= 0.0 && dp > tol) {
        return true;
    }
    if vf != 0.0 || pb.af != 0.0 || s.count == 0 {
        return false;
    }
    let mut best = Real::INFINITY;
    for c in &s.candidates[..s.count] {
        best = best.min(c.duration);
    }
    dp.abs() - tol >= v0.abs().max(vf.abs()) * best * (1.0 + 1e-9)
}

/// Final-state tolerances of a candidate (those of the peer): position [unit], velocity
/// [unit/s], acceleration [unit/s²].
const SNAP_POSITION: Real = 1e-8;
const SNAP_VELOCITY: Real = 1e-8;
const SNAP_ACCELERATION: Real = 1e-10;

/// Grid cells of the turning-acceleration range of the head / tail families (further split
/// by [`turn_splits`] and at turning points; the plateau range is split exactly, see
/// [`plateau_splits`]).
const TURN_SAMPLES: usize = 4;

/// Slopes `|dD/da1|` at or below this [s²] count as zero when looking for turning points.
const SLOPE_FLOOR: Real = 1e-12;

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

/// The parameter ranges of the head family of sign `s` (±1): `a1` from `a0` to the returned
/// `hi` without plateau, then (only when `hi` is the acceleration limit) the plateau time at
/// the limit in `[0, tp_end]` (`tp_end ≤ 0`: no plateau range). `None`: no such profile.
///
/// The shape `s, −s, s` with turning accelerations `a1`, `a2` is already in the peak family
/// when the middle segment crosses zero; otherwise `a1` lies on the far side of zero from the
/// limit (needs `s·a0 < 0`) or `a2` on the near side (needs `s·af > 0`).
fn turn_ranges(pb: &PositionProblem, s: Real) -> Option<((Real, Real), Real)> {
    let l = &pb.lim;
    let lim_a = if s > 0.0 { l.a_max } else { l.a_min };
    let (a0s, afs) = (s * pb.a0, s * pb.af);
    if !(a0s < 0.0 || afs > 0.0) {
        return None;
    }
    let hi = if afs > 0.0 { lim_a } else { 0.0 };
    if afs <= 0.0 {
        return Some(((pb.a0, hi), 0.0));
    }
    // The plateau ends where the velocity would leave its limit.
    let (_, v1, _) = integrate(
        0.0,
        pb.v0,
        pb.a0,
        s * l.j_max,
        (s * (lim_a - pb.a0) / l.j_max).max(0.0),
    );
    let v_lim = if s > 0.0 { l.v_max } else { l.v_min };
    let tp_end = (v_lim - lim_a * lim_a.abs() / (2.0 * l.j_max) - v1) / lim_a;
    Some(((pb.a0, hi), tp_end))
}

/// Head-family candidates of `pb` (or, with `tail`, of the reversed problem, stored as tail
/// candidates of the original).
///
/// The turning acceleration `a1` (no plateau) is cut into cells by [`turn_splits`] (a grid of
/// [`TURN_SAMPLES`] cells plus both sides of the continue/turn switch, where `D` jumps); a
/// cell whose end slopes ([`PositionProblem::head_slope`]) differ in sign is split again at
/// the turning point of `D` (Brent on the slope). This is not a proof of monotony: a cell
/// with two turning points and the same end slopes can still hide two roots (none seen on
/// the dense test `every_checked_sign_change_of_the_turn_range_is_a_candidate`). The
/// plateau time at the limit is split into monotone pieces in closed form
/// ([`plateau_splits`]), so no root there is lost. Each root is tested against its
/// closed-form residual before `check`.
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
        // The last evaluation `((a1, tp), T, D − Δp)`: a root found by Brent is its last
        // evaluated point, whose duration and residual are then reused.
        let last = core::cell::Cell::new(((Real::NAN, Real::NAN), Real::NAN, Real::NAN));
        let eval = |a1: Real, tp: Real| {
            let (d, t, _, _) = pb.head(sf, a1, tp);
            last.set(((a1, tp), t, d - pb.dp));
            d - pb.dp
        };
        let add = |out: &mut Step1, a1: Real, tp: Real, orig: &PositionProblem| {
            let (key, t, g) = last.get();
            let (t, g) = if key == (a1, tp) {
                (t, g)
            } else {
                let (d, t, _, _) = pb.head(sf, a1, tp);
                (t, d - pb.dp)
            };
            // Closed-form end test first: `D` is the profile's end position up to rounding
            // far below the tolerance, so a root that misses `Δp` by twice the tolerance (a
            // sign change across a jump of `D`) fails `check` anyway; skip the Profile.
            if g.is_nan() || g.abs() >= 2.0 * pb.p_tol {
                return;
            }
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
        let Some(((lo, hi), tp_end)) = turn_ranges(pb, sf) else {
            continue;
        };
        // D − Δp at `a1 = hi` without plateau, the start of the plateau range below.
        let mut at_hi: Option<Real> = None;
        if (hi - lo) * sf > 0.0 {
            let g = |a1: Real| eval(a1, 0.0);
            let slope = |a1: Real| pb.head_slope(sf, a1);
            // One sub-interval `(xa, xb]`: a root where the sign changes.
            let piece = |out: &mut Step1, xa: Real, ga: Real, xb: Real, gb: Real| {
                if gb == 0.0 {
                    add(out, xb, 0.0, &orig);
                } else if ga != 0.0 && (ga < 0.0) != (gb < 0.0) {
                    let x = brent(g, xa, xb, ga, gb);
                    add(out, x, 0.0, &orig);
                }
            };
            // D − Δp and the slope at one point, from one evaluation of the head profile.
            let g_and_slope = |a1: Real| {
                let (d, t, sl) = pb.head_with_slope(sf, a1);
                last.set(((a1, 0.0), t, d - pb.dp));
                (d - pb.dp, sl)
            };
            let mut sp = [0.0; TURN_SAMPLES + 7];
            let ns = turn_splits(pb, sf, lo, hi, &mut sp);
            let mut xa = lo;
            let (mut ga, mut da) = g_and_slope(xa);
            for k in 0..=ns {
                let xb = if k == ns { hi } else { sp[k] };
                let (gb, db) = g_and_slope(xb);
                // Slopes within rounding of zero (D constant while the inner transition
                // continues) are no turning point.
                if da.abs() > SLOPE_FLOOR && db.abs() > SLOPE_FLOOR && (da < 0.0) != (db < 0.0) {
                    // A turning point of D inside the cell: split there, so that two
                    // roots on either side of it are both seen.
                    let xm = brent(slope, xa, xb, da, db);
                    let gm = g(xm);
                    piece(out, xa, ga, xm, gm);
                    piece(out, xm, gm, xb, gb);
                } else {
                    piece(out, xa, ga, xb, gb);
                }
                xa = xb;
                ga = gb;
                da = db;
            }
            at_hi = Some(ga);
        }
        // Plateau at the limit, up to where the velocity would leave its limit.
        if tp_end > 0.0 {
            let g = |tp: Real| eval(lim_a, tp);
            let mut xa = 0.0;
            // With `afs > 0` the range above ended at `hi = lim_a`.
            let mut ga = at_hi.unwrap_or_else(|| g(xa));
            // Monotone sub-intervals of D(tp), see [`plateau_splits`]: only their ends are
            // evaluated, and each with a sign change holds one root.
            let mut sp = [0.0; 7];
            let ns = plateau_splits(pb, sf, tp_end, &mut sp);
            for i in 0..=ns {
                let xb = if i < ns { sp[i] } else { tp_end };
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

/// The points strictly between `lo` and `hi` (ordered from `lo`) that split the turning range
/// of the head family of sign `s` into cells: the grid of [`TURN_SAMPLES`] cells, and a point
/// on each side of every switch of the inner transition between continuing and turning
/// (where `D` jumps). Returns the count (≤ `TURN_SAMPLES + 3`).
///
/// With `v1 = v0 + s·(a1² − a0²)/(2J)` the switch is where `vf − v1` equals the direct change
/// `(a1 + af)·|af − a1|/(2J)`; on the branch `σ = sign(af − a1)` that reads
/// `(s − σ)·a1² = 2J·(vf − v0) + s·a0² − σ·af²` (no switch when `σ = s`).
fn turn_splits(pb: &PositionProblem, s: Real, lo: Real, hi: Real, out: &mut [Real]) -> usize {
    let jm = pb.lim.j_max;
    let (a_lo, a_hi) = (lo.min(hi), lo.max(hi));
    let mut n = 0;
    let mut push = |out: &mut [Real], x: Real| {
        if x > a_lo && x < a_hi && n < out.len() {
            out[n] = x;
            n += 1;
        }
    };
    for k in 1..TURN_SAMPLES {
        push(out, lo + (hi - lo) * (k as Real) / (TURN_SAMPLES as Real));
    }
    let sigma = -s;
    let rhs =
        (2.0 * jm * (pb.vf - pb.v0) + s * pb.a0 * pb.a0 - sigma * pb.af * pb.af) / (s - sigma);
    if rhs >= 0.0 {
        let r = rhs.sqrt();
        for x in [r, -r] {
            // The branch holds: `sign(af − x) = σ`.
            if (pb.af - x) * sigma >= 0.0 {
                let gap = 1e-9 * x.abs() + 1e-12;
                push(out, x - gap);
                push(out, x + gap);
            }
        }
    }
    // Insertion sort, in the direction from `lo` to `hi`.
    let dir = if hi >= lo { 1.0 } else { -1.0 };
    for i in 1..n {
        let mut k = i;
        while k > 0 && (out[k - 1] - out[k]) * dir > 0.0 {
            out.swap(k - 1, k);
            k -= 1;
        }
    }
    n
}

/// The points inside `(0, tp_end)` that split `D(tp) = head(s, lim_a, tp).0` into monotone
/// pieces, ascending; returns the count (≤ 7).
///
/// Mirrored by `s` (so that the plateau is at `L = s·lim_a > 0`, the other limit `M > 0`,
/// the target `(Vf, Af)`), the velocity at the plateau's end is `v1 = Vτ + L·tp` and D is the
/// head's displacement plus that of the transition from `(v1, L)` to `(Vf, Af)`; with
/// `X(v)` that transition's displacement, `dD/dtp = v1 + L·X'(v1)`. A start velocity change
/// shifts the segments before the last one and re-times the last one (anchored at the end),
/// so `X' = (T − t_last) − v_last/a_peak` (`v_last` the velocity where the last segment
/// starts, `a_peak` the signed peak acceleration). Three smooth pieces:
/// - the transition continues upward (`Vf − v1 ≥` the direct change): it extends the
///   plateau, and D is constant;
/// - it turns down without plateau, peak `−u`, `u² = (L² + Af²)/2 + J·(v1 − Vf)`: then
///   `J·u·dD/dtp = u³ + 3L/2·u² + (J·Vf + L²/2 − Af²/2)·u + L·(J·Vf − Af²/2)`, a cubic in `u`
///   (monotone in `tp`), split at its roots;
/// - it turns down with a plateau at `−M`: `dD/dtp` is linear in `v1`, zero at
///   `v1 = −L·(L + M)/(2J)`.
///
/// Extra points only cost an evaluation, so every candidate point is kept (the piece
/// boundaries and all the roots, whichever piece they fall in).
fn plateau_splits(pb: &PositionProblem, s: Real, tp_end: Real, out: &mut [Real; 7]) -> usize {
    let l = &pb.lim;
    let jm = l.j_max;
    let (lim_a, other) = if s > 0.0 {
        (l.a_max, l.a_min)
    } else {
        (l.a_min, l.a_max)
    };
    let (big_l, big_m) = (s * lim_a, -s * other);
    let (vf, af) = (s * pb.vf, s * pb.af);
    let (_, v_tau, _) = integrate(
        0.0,
        pb.v0,
        pb.a0,
        s * jm,
        (s * (lim_a - pb.a0) / jm).max(0.0),
    );
    let v_tau = s * v_tau;
    let tp_of = |v1: Real| (v1 - v_tau) / big_l;
    let mut n = 0;
    let mut push = |out: &mut [Real; 7], tp: Real| {
        if tp > 0.0 && tp < tp_end && n < 7 {
            out[n] = tp;
            n += 1;
        }
    };
    // Switch between continuing and turning, where D may jump (the transition does when the
    // turn passes the target acceleration): one point on each side, so that a sign change
    // across the jump is seen (and rejected by its residual) apart from any root beyond it.
    let direct = (big_l + af) * 0.5 * (af - big_l).abs() / jm;
    let t_sw = tp_of(vf - direct);
    let gap = 1e-9 * t_sw.abs() + 1e-12;
    push(out, t_sw - gap);
    push(out, t_sw + gap);
    // Onset of the plateau at −M when turning.
    let h = 0.5 * (big_l * big_l + af * af);
    let v_of_u = |u: Real| vf + (u * u - h) / jm;
    push(out, tp_of(v_of_u(big_m)));
    // Turning with a plateau: the zero of the linear slope.
    push(out, tp_of(-big_l * (big_l + big_m) / (2.0 * jm)));
    // Turning without plateau: the roots of the cubic in u on (0, M).
    let c = [
        big_l * (jm * vf - 0.5 * af * af),
        jm * vf + 0.5 * (big_l * big_l - af * af),
        1.5 * big_l,
        1.0,
    ];
    let mut r = [0.0; 3];
    let nr = cubic_roots_in(&c, 0.0, big_m, &mut r);
    for &u in &r[..nr] {
        push(out, tp_of(v_of_u(u)));
    }
    // Insertion sort (n ≤ 7).
    for i in 1..n {
        let mut k = i;
        while k > 0 && out[k - 1] > out[k] {
            out.swap(k - 1, k);
            k -= 1;
        }
    }
    n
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

    #[test]
    fn peak_root_gives_the_roots_of_brent() {
        // On every monotone run with a sign change (pieces whose slope bounds show one sign),
        // the Newton root with the closed-form slope equals Brent's root to a few ulp of the
        // bracket, or within the rounding of D − Δp; its duration is T at that point.
        let mut r = crate::math::SplitMix(31);
        let mut roots = 0;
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
                let g = |x: Real| pb.eval(x).0 - pb.dp;
                let (ga, gb) = (g(lo), g(hi));
                if ga == 0.0 || gb == 0.0 || (ga < 0.0) == (gb < 0.0) {
                    continue;
                }
                roots += 1;
                let xb = brent(g, lo, hi, ga, gb);
                let (xn, tn) = pb.peak_root(lo, hi, ga, gb);
                let t = pb.eval(xn).1;
                assert!((tn - t).abs() <= 8.0 * Real::EPSILON * t, "{tn} vs {t}");
                let (d, _) = pb.eval(xn);
                let (h1, h2) = pb.halves(xn);
                let noise = 4.0
                    * Real::EPSILON
                    * (h1.displacement.abs() + h2.displacement.abs() + pb.dp.abs());
                assert!(
                    (xn - xb).abs() <= 1e-13 * (1.0 + lo.abs().max(hi.abs()))
                        || (d - pb.dp).abs() <= noise,
                    "{pb:?} on [{lo}, {hi}]: Newton {xn}, Brent {xb}"
                );
            }
        }
        assert!(roots > 1000, "{roots}");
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

    /// For the head family of the problem and of its reverse (the tail family): the sign
    /// changes of D − Δp on a dense grid of parameter range `range` (0: turning acceleration
    /// without plateau, 1: plateau time at the limit), those whose root passes `check`, and
    /// those of the latter without a candidate of that family in their grid cell (the first
    /// few printed).
    fn dense_turn_misses(range: usize) -> (usize, usize, usize) {
        let mut r = crate::math::SplitMix(17);
        let (mut changes, mut kept, mut missed) = (0, 0, 0);
        for _ in 0..1500 {
            let mut pb = PositionProblem::random(&mut r);
            pb.dp *= 0.3;
            let s = step1(&pb).expect("step 1");
            for (tail, q) in [(false, pb), (true, pb.reversed())] {
                for sg in [1i8, -1] {
                    let sf = Real::from(sg);
                    let fam = if tail {
                        Family::Tail(sg)
                    } else {
                        Family::Head(sg)
                    };
                    let Some(((lo, hi), tp_end)) = turn_ranges(&q, sf) else {
                        continue;
                    };
                    let m = 1000;
                    {
                        let (a, b) = if range == 0 { (lo, hi) } else { (0.0, tp_end) };
                        if (range == 0 && (b - a) * sf <= 0.0) || (range == 1 && b <= 0.0) {
                            continue;
                        }
                        let at = |x: Real| {
                            if range == 0 { (x, 0.0) } else { (hi, x) }
                        };
                        let g = |x: Real| {
                            let (a1, tp) = at(x);
                            q.head(sf, a1, tp).0 - q.dp
                        };
                        let x_of = |i: usize| a + (b - a) * (i as Real) / (m as Real);
                        let mut prev = g(a);
                        for i in 1..=m {
                            let gi = g(x_of(i));
                            if gi != 0.0 && prev != 0.0 && (gi < 0.0) != (prev < 0.0) {
                                changes += 1;
                                let (xa, xb) = (x_of(i - 1), x_of(i));
                                let x = brent(g, xa, xb, prev, gi);
                                let (a1, tp) = at(x);
                                let c = Candidate {
                                    family: fam,
                                    vp: a1,
                                    tc: tp,
                                    duration: q.head(sf, a1, tp).1,
                                };
                                if check(&pb, &c) {
                                    kept += 1;
                                    let (ca, cb) = (xa.min(xb), xa.max(xb));
                                    let hit = s.candidates[..s.count].iter().any(|c| {
                                        let (cx, cy) = if range == 0 {
                                            (c.vp, c.tc)
                                        } else {
                                            (c.tc, c.vp - hi)
                                        };
                                        c.family == fam
                                            && cy.abs() <= 1e-12
                                            && cx >= ca - 1e-12 * (1.0 + ca.abs())
                                            && cx <= cb + 1e-12 * (1.0 + cb.abs())
                                    });
                                    // Skipped families: a duplicate of a candidate's
                                    // profile (see `turns_add_nothing`) or, at rest, no
                                    // shorter than the best.
                                    let skipped_dup = turns_add_nothing(&pb, &s)
                                        && s.candidates[..s.count].iter().any(|o| {
                                            (o.duration - c.duration).abs()
                                                <= 1e-9 * (1.0 + c.duration)
                                                || (pb.vf == 0.0
                                                    && pb.af == 0.0
                                                    && c.duration >= s.t_min())
                                        });
                                    if !hit && !skipped_dup {
                                        missed += 1;
                                        if missed < 4 {
                                            eprintln!(
                                                "{pb:?} {fam:?} range {range}: root {x} missed"
                                            );
                                        }
                                    }
                                }
                            }
                            prev = gi;
                        }
                    }
                }
            }
        }
        (changes, kept, missed)
    }

    #[test]
    fn head_slope_is_the_derivative_of_the_displacement() {
        // Against central differences inside the turning range; points within `h` of a
        // kink of the inner transition (its case switches) may disagree, a few at most.
        let mut r = crate::math::SplitMix(23);
        let (mut checked, mut bad) = (0, 0);
        for _ in 0..3000 {
            let pb = PositionProblem::random(&mut r);
            for sg in [1.0, -1.0] {
                let Some(((lo, hi), _)) = turn_ranges(&pb, sg) else {
                    continue;
                };
                if (hi - lo) * sg <= 0.0 {
                    continue;
                }
                let h = 1e-6 * (hi - lo).abs();
                for f in [0.13, 0.37, 0.61, 0.89] {
                    let x = lo + f * (hi - lo);
                    let d_of = |a1: Real| pb.head(sg, a1, 0.0).0;
                    let fd = (d_of(x + h) - d_of(x - h)) / (2.0 * h);
                    let d = pb.head_slope(sg, x);
                    let tol = 1e-5 * (1.0 + d.abs()) + 1e-13 * (1.0 + d_of(x).abs()) / h;
                    checked += 1;
                    if (fd - d).abs() > tol {
                        bad += 1;
                        if bad < 4 {
                            eprintln!("{pb:?} s {sg} at {x}: finite difference {fd}, slope {d}");
                        }
                    }
                }
            }
        }
        assert!(checked > 4000, "{checked}");
        assert!(bad * 1000 <= checked, "{bad} of {checked} disagree");
    }

    #[test]
    fn every_checked_sign_change_of_the_plateau_range_is_a_candidate() {
        // Exact isolation (monotone pieces from `plateau_splits`); on these problems the
        // 4-point grids of both ranges missed 5 roots before.
        let (changes, kept, missed) = dense_turn_misses(1);
        assert!(changes > 100 && kept > 50, "{changes} {kept}");
        assert_eq!(missed, 0, "{missed} of {kept} checked roots missed");
    }

    #[test]
    fn every_checked_sign_change_of_the_turn_range_is_a_candidate() {
        let (changes, kept, missed) = dense_turn_misses(0);
        assert!(changes > 100 && kept > 50, "{changes} {kept}");
        assert_eq!(missed, 0, "{missed} of {kept} checked roots missed");
    }

    #[test]
    fn skipped_turn_families_add_nothing() {
        // Wherever `turns_add_nothing` skips the head / tail families, running them anyway
        // adds no candidate whose duration is not already a candidate's (a duplicate of a
        // peak profile), and at rest none shorter than the best. Random problems with the
        // target acceleration zero or of the sign of a0, half of them at rest.
        let mut r = crate::math::SplitMix(31);
        let (mut skipped, mut found) = (0, 0);
        for i in 0..6000 {
            let mut pb = PositionProblem::random(&mut r);
            pb.dp *= 0.3;
            match i % 3 {
                0 => pb.af = 0.0,
                1 => pb.af = pb.af.abs().copysign(pb.a0),
                _ => {
                    pb.af = 0.0;
                    pb.vf = 0.0;
                }
            }
            let Some(s) = step1(&pb) else { continue };
            if !turns_add_nothing(&pb, &s) || s.count == 0 {
                continue;
            }
            skipped += 1;
            let mut all = s;
            turn_candidates(&pb, false, &mut all);
            turn_candidates(&pb.reversed(), true, &mut all);
            for c in &all.candidates[s.count..all.count] {
                found += 1;
                let dup = s.candidates[..s.count]
                    .iter()
                    .any(|o| (o.duration - c.duration).abs() <= 1e-9 * (1.0 + c.duration));
                let at_rest = pb.vf == 0.0 && pb.af == 0.0;
                assert!(
                    dup || (at_rest && c.duration >= s.t_min()),
                    "{pb:?}: skipped {c:?} (candidates {:?})",
                    &s.candidates[..s.count]
                );
            }
        }
        eprintln!("{skipped} skipped, {found} head / tail candidates in them");
        assert!(skipped > 1000, "{skipped}");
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
