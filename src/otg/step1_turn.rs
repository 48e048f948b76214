//! Step 1's head / tail families: profiles whose acceleration turns without crossing zero
//! (a first jerk segment to a turning acceleration `a1`, a plateau there, then the
//! time-optimal transition to the target; the tail family is its time reverse).
//!
//! ## Exact root isolation
//! Mirrored so that the first segment rises (`x = s·a1`, see `Mirrored`), the displacement
//! `D(x)` of the head profile without plateau is smooth between changes of the inner
//! transition's shape, and on each shape it has a closed form:
//! - the transition *goes on* upward: the profile is that of a later `x`, `D` is constant:
//!   with the first segment the inner transition is the one rising transition from `(V0, A0)`
//!   to `(Vf, Af)`, so `D` and `T` are those of the whole problem's time-optimal transition
//!   (when it rises; the same on the plateau range), which is also the head profile at
//!   `a1 = a0` (no first segment);
//! - it *turns* to a peak `−u`, `u = √(x² + c)`: `D = P0(x) + P1(x)·u` with cubic `P0` and
//!   quadratic `P1`, so `D' = N0/u + N1`; the zeros of `D'` are roots of
//!   `N0² − N1²·u² = −c/(2J⁴)·q(x²)` with `q` quadratic (the factor `c` divides out);
//! - it turns to a *plateau* at the far limit: `D` is a quartic in `x` with
//!   `D' ∝ (M + x)·(2x² + M·x + 2J·V0 − A0²)`.
//!
//! The shape changes (the continue / turn switch, a quadratic in `x`; the plateau onset
//! `x² + c = M²`) and the stationary points on every shape (roots of quadratics) split the
//! range into pieces on which `D` is monotone: that is the proof that each piece holds at most
//! one root, and exactly one where `D − Δp` changes sign (checked by the dense-grid tests
//! `turn_points_split_the_turning_range_into_monotone_pieces` and
//! `every_checked_sign_change_of_the_turn_range_is_a_candidate`). The plateau time at the limit
//! is split the same way by `plateau_splits`. Consecutive pieces of one direction form one
//! run, as in the peak family of `step1.rs`; only run ends are evaluated, by the closed form
//! where its sign is clear of its rounding bound (the head profile otherwise), and each root
//! is found by a bracketed Newton on the closed-form slope (`monotone_root`). No grid, no
//! Brent.
//!
//! What the proof does not cover: the closed-form switch position is rounded, so the cell of
//! relative width `2e-9` around it (where `D` may jump) is searched as one piece; and where the
//! switch condition holds identically (`c = 0` with `x < Af`, the transition exactly at the
//! boundary between going on and turning) the shape is decided by rounding point by point.
//! A sign change across such a cell is searched (bisection down to the jump, about 25 head
//! profiles) unless the closed forms show that no point of the cell comes within twice the
//! tolerance of `Δp` (`Mirrored::cell_has_no_root`, `Mirrored::plateau_cell_has_no_root`):
//! then the search could only end on the jump, with a residual `turn_candidates` drops.
//!
//! ## How often each path runs
//! Counted by `closed_form_run_ends_mostly_need_no_head_profile` on 20 000 problems of each
//! kind (`random`: `PositionProblem::random`; `wide` and `near_degenerate`: drawn like those
//! families of `tests/otg_families.rs`): turning-range run ends by the closed form / by the
//! head profile 37 909 / 229 (random), 7 720 / 42 (wide), 212 / 0 (near-degenerate); before the
//! closed form of the shape that goes on, 37 % of them needed the head profile. Plateau-range
//! run ends have a closed form only where the transition goes on (728 of 18 017, random).
//! Roots passed to `check`: 9 553, of which 9 151 valid (random); 1 061 and 978 (wide); roots
//! dropped before `check` for a residual of at least twice the tolerance (jumps of `D`): 592
//! (random, 933 before the cell test), 78 (wide). `turns_add_nothing` skips both families in
//! 7 709 of 19 938 calls (random) and 9 590 of 12 889 (wide). Of the head / tail candidates
//! kept, 8 782 of 9 151 (random) and 939 of 978 (wide) have the duration of another family's
//! candidate (the same motion found twice); 343 and 35 are profiles of their own and shorter
//! than every other candidate, 26 and 4 of their own and longer.

use super::profile::integrate;
#[cfg(test)]
use super::roots::brent;
use super::roots::{Point, cubic_roots_in, monotone_root, quadratic_roots};
use super::step1::{Candidate, Family, PositionProblem, Step1, check};
use super::transition::{Transition, transition};
use crate::Real;

impl PositionProblem {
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
    #[cfg(test)]
    pub fn head_slope(&self, s: Real, a1: Real) -> Real {
        self.head_with_slope(s, a1).2
    }

    /// `(D, T, dD/da1)` of [`Self::head`] without plateau: one evaluation for both.
    #[cfg(test)]
    pub fn head_with_slope(&self, s: Real, a1: Real) -> (Real, Real, Real) {
        let jm = self.lim.j_max;
        let (d, t, tau, tr) = self.head(s, a1, 0.0);
        let (_, v1, _) = integrate(0.0, self.v0, self.a0, s * jm, tau);
        let (xv, xa) = transition_partials(&tr, v1, a1);
        (d, t, s * v1 / jm + xv * s * a1 / jm + xa)
    }
}

/// `(∂X/∂v, ∂X/∂a)` of a transition's displacement `X` with respect to its start state
/// `(v, a)` (see [`PositionProblem::head_slope`]).
#[cfg(test)]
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
pub(super) fn turns_add_nothing(pb: &PositionProblem, s: &Step1) -> bool {
    let skip = turns_add_nothing_inner(pb, s);
    #[cfg(test)]
    tests::count(|w| {
        w.skip_tests += 1;
        w.skipped += usize::from(skip);
    });
    skip
}

/// [`turns_add_nothing`] without its test counter.
#[inline]
fn turns_add_nothing_inner(pb: &PositionProblem, s: &Step1) -> bool {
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

/// The head family of sign `s` mirrored so that its first segment rises: start `(V0, A0)`
/// and target `(Vf, Af)` (each times `s`), the limit `L > 0` on the side of the first
/// segment and the far limit `M > 0`, jerk `J`, and `c = (Af² − A0²)/2 + J·(V0 − Vf)`. A
/// turning acceleration `a1` is `x = s·a1` here; `dD/da1 = dD_m/dx` (`D = s·D_m`).
#[derive(Clone, Copy, Debug)]
struct Mirrored {
    /// The sign `s`.
    s: Real,
    a0: Real,
    af: Real,
    v0: Real,
    vf: Real,
    jm: Real,
    big_l: Real,
    big_m: Real,
    c: Real,
}

/// The shape of the inner transition of a head profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Inner {
    /// It goes on in the direction of the first segment: the profile is that of a later
    /// turning acceleration (or plateau time), so `D` is constant.
    Continue,
    /// It turns back to a peak `−u` (mirrored) without plateau.
    Turn,
    /// It turns back to a plateau at the far limit `−M`.
    TurnPlateau,
}

impl Inner {
    /// The shape of the transition `tr` after a first segment of sign `s`.
    #[inline]
    fn of(tr: &Transition, s: Real) -> Self {
        if tr.j[0] * s > 0.0 {
            Self::Continue
        } else if tr.t[1] > 0.0 {
            Self::TurnPlateau
        } else {
            Self::Turn
        }
    }
}

impl Mirrored {
    #[inline]
    fn new(pb: &PositionProblem, s: Real) -> Self {
        let l = &pb.lim;
        let (big_l, big_m) = if s > 0.0 {
            (l.a_max, -l.a_min)
        } else {
            (-l.a_min, l.a_max)
        };
        let (a0, af, v0, vf, jm) = (s * pb.a0, s * pb.af, s * pb.v0, s * pb.vf, l.j_max);
        Self {
            s,
            a0,
            af,
            v0,
            vf,
            jm,
            big_l,
            big_m,
            c: 0.5 * (af * af - a0 * a0) + jm * (v0 - vf),
        }
    }

    /// The shape of the inner transition at turning acceleration `x` without plateau, by the
    /// case split of [`transition`]: it goes on when `Vf − v1` is at least the direct change
    /// `(x + Af)·|Af − x|/(2J)` (`v1 = V0 + (x² − A0²)/(2J)`), and else turns, with a plateau
    /// when its peak `u = √(x² + c)` exceeds `M`.
    #[inline]
    fn shape_at(&self, x: Real) -> Inner {
        let v1 = self.v0 + (x * x - self.a0 * self.a0) / (2.0 * self.jm);
        let direct = (x + self.af) * 0.5 * (self.af - x).abs() / self.jm;
        if self.vf - v1 >= direct {
            Inner::Continue
        } else if x * x + self.c > self.big_m * self.big_m {
            Inner::TurnPlateau
        } else {
            Inner::Turn
        }
    }

    /// `J²·N0` and `J²·N1` of the turning shape without plateau, where `D = P0 + P1·u` with
    /// polynomials `P0`, `P1` in `x` and `u = √(x² + c)`, so `dD/dx = N0/u + N1`:
    /// `N0 = x·(6x² − 3A0² + Af² + 6J·V0 − 2J·Vf)/(2J²)`, `N1 = (3x² − A0² + 2J·V0)/J²`.
    #[inline]
    fn turn_numerators(&self, x: Real) -> (Real, Real) {
        let (a0, af, jm) = (self.a0, self.af, self.jm);
        let n0 = 0.5
            * x
            * (6.0 * x * x - 3.0 * a0 * a0 + af * af + 6.0 * jm * self.v0 - 2.0 * jm * self.vf);
        let n1 = 3.0 * x * x - a0 * a0 + 2.0 * jm * self.v0;
        (n0, n1)
    }

    /// `dD/da1` at turning acceleration `x` (mirrored) without plateau, for the shape `shape`
    /// (infinite where the turning peak `u` vanishes).
    #[inline]
    fn turn_slope(&self, shape: Inner, x: Real) -> Real {
        let j2 = self.jm * self.jm;
        match shape {
            Inner::Continue => 0.0,
            Inner::Turn => {
                let u = (x * x + self.c).max(0.0).sqrt();
                let (n0, n1) = self.turn_numerators(x);
                (n0 / u + n1) / j2
            }
            Inner::TurnPlateau => {
                let (m, a0) = (self.big_m, self.a0);
                (m + x) * (2.0 * x * x + m * x + 2.0 * self.jm * self.v0 - a0 * a0) / (j2 * m)
            }
        }
    }

    /// The direction of `D − Δp` in `x` on the piece `(xa, xb)` between consecutive points of
    /// [`Self::turn_points`]: `±1` where the closed-form slope at its middle is clear of
    /// rounding, [`FLAT`] where the inner transition clearly goes on (`D` constant), `0` when
    /// unknown (a piece of relative width below `1e-8`, such as the cell around a switch,
    /// or a shape or slope within rounding of a change).
    #[inline]
    fn direction(&self, xa: Real, xb: Real) -> Real {
        let x = 0.5 * (xa + xb);
        if xb - xa <= 1e-8 * xa.abs().max(xb.abs()) + 1e-11 {
            return 0.0;
        }
        let jm = self.jm;
        let v1 = self.v0 + (x * x - self.a0 * self.a0) / (2.0 * jm);
        let direct = (x + self.af) * 0.5 * (self.af - x).abs() / jm;
        let margin = self.vf - v1 - direct;
        let scale = self.vf.abs() + v1.abs() + direct.abs();
        if margin.abs() <= 1e-9 * scale {
            return 0.0;
        }
        if margin > 0.0 {
            return FLAT;
        }
        let (m, a0) = (self.big_m, self.a0);
        let (sum, size) = if x * x + self.c > m * m {
            let q = 2.0 * x * x + m * x + 2.0 * jm * self.v0 - a0 * a0;
            (
                q,
                2.0 * x * x + (m * x).abs() + (2.0 * jm * self.v0 - a0 * a0).abs(),
            )
        } else {
            let u = (x * x + self.c).max(0.0).sqrt();
            let (n0, n1) = self.turn_numerators(x);
            (n0 / u + n1, (n0 / u).abs() + n1.abs())
        };
        if sum.abs() > 1e-9 * size {
            self.s * sign_of(sum)
        } else {
            0.0
        }
    }

    /// The direction of `D − Δp` in `tp` on the piece `(ta, tb)` between consecutive points
    /// of [`plateau_splits`] (the plateau at `L` ending at the mirrored velocity
    /// `v_tau + L·tp`), as [`Self::direction`] does for the turning range.
    #[inline]
    fn plateau_direction(&self, v_tau: Real, ta: Real, tb: Real) -> Real {
        if tb - ta <= 1e-8 * ta.abs().max(tb.abs()) + 1e-11 {
            return 0.0;
        }
        let (l, m, af, jm, vf) = (self.big_l, self.big_m, self.af, self.jm, self.vf);
        let v1 = v_tau + l * 0.5 * (ta + tb);
        let direct = (l + af) * 0.5 * (af - l).abs() / jm;
        let margin = vf - v1 - direct;
        if margin.abs() <= 1e-9 * (vf.abs() + v1.abs() + direct.abs()) {
            return 0.0;
        }
        if margin > 0.0 {
            return FLAT;
        }
        let u2 = 0.5 * (l * l + af * af) + jm * (v1 - vf);
        let (sum, size) = if u2 > m * m {
            let k = l * l + l * m;
            (2.0 * jm * v1 + k, (2.0 * jm * v1).abs() + k)
        } else {
            let u = u2.max(0.0).sqrt();
            let [k0, k1, k2, _] = plateau_slope_cubic(l, af, jm, vf);
            let lead = u * u * (u + k2);
            (lead + k1 * u + k0, lead + (k1 * u).abs() + k0.abs())
        };
        if sum.abs() > 1e-9 * size {
            self.s * sign_of(sum)
        } else {
            0.0
        }
    }

    /// `D` (mirrored) with a bound of its rounding where the inner transition clearly goes
    /// on (the caller has checked its switch margin), from `full`, the time-optimal
    /// transition `(v0, a0) → (vf, af)` of the whole problem; `None` when `full` turns the
    /// other way (then the shapes disagree within rounding).
    ///
    /// Going on, the inner transition rises from `x` to the peak `√((A0² + Af²)/2 + J·(Vf −
    /// V0))` (it does not depend on `x`; at least `max(x, Af)`), or to a plateau at `L`, and
    /// comes down to `Af`: with the first segment it is the one rising transition from `(V0,
    /// A0)` to `(Vf, Af)`, which is `full` (the rising and the falling shape reach the target
    /// together only on the switch). So `D` and `T` are `full`'s, for every `x` and every
    /// plateau time where the transition goes on. Every displacement term of either
    /// evaluation is at most `T·(|V0| + |Vf| + A·T)` (`A` the largest acceleration), which
    /// bounds the rounding.
    #[inline]
    fn goes_on(&self, full: &Transition) -> Option<(Real, Real)> {
        if full.j[0] * self.s <= 0.0 {
            return None;
        }
        let t = full.duration;
        let a = self
            .a0
            .abs()
            .max(self.af.abs())
            .max(self.big_l)
            .max(self.big_m);
        let size = t * (self.v0.abs() + self.vf.abs() + a * t);
        Some((self.s * full.displacement, 1e-12 * size))
    }

    /// `D` (mirrored) at turning acceleration `x` without plateau from its closed form, with
    /// a bound of its rounding: `None` within rounding of the continue / turn switch (then
    /// only [`PositionProblem::head`] tells). Where the inner transition goes on (the shape
    /// has the direction of `full`, the time-optimal transition of the whole problem, see
    /// [`Mirrored::goes_on`]), `D` is `full`'s displacement. Turning without plateau,
    /// `J²·D = J²·(P0 + P1·u)` with `3J²·P0 = A0³ − 3A0²·x − 3J·A0·V0 − Af³ + 3J·Af·Vf +
    /// 6J·V0·x + 3x³` and `2J²·P1 = 2x² − A0² − Af² + 2J·(V0 + Vf)`; with a plateau at `−M`,
    /// `J²·D = C0 + (2J·V0 − A0²)·x + (M² + 2J·V0 − A0²)/(2M)·x² + x³ + x⁴/(2M)` (`C0` below).
    /// Every term is a product of velocities `W` and accelerations `A` of the problem of the
    /// size of `W·A/J`, `A³/J²` or `W²/M` at most, which bounds the rounding.
    #[inline]
    fn turn_displacement(&self, x: Real, full: &Transition) -> Option<(Real, Real)> {
        let (a0, af, v0, vf, jm) = (self.a0, self.af, self.v0, self.vf, self.jm);
        let inv_j = 1.0 / jm;
        let v1 = v0 + (x * x - a0 * a0) * 0.5 * inv_j;
        let direct = (x + af) * 0.5 * (af - x).abs() * inv_j;
        let margin = vf - v1 - direct;
        let margin_scale = 1e-12 * (vf.abs() + v1.abs() + direct.abs());
        if margin > margin_scale {
            return self.goes_on(full);
        }
        if margin >= -margin_scale {
            return None;
        }
        Some(self.turning_formula(x))
    }

    /// The closed form of `D` (mirrored) of the turning shapes at `x` (see
    /// [`Self::turn_displacement`], which checks that the inner transition turns), with its
    /// rounding bound: with a plateau at `−M` where `x² + c > M²`, without one otherwise.
    #[inline]
    fn turning_formula(&self, x: Real) -> (Real, Real) {
        let (a0, af, v0, vf, jm, m) = (self.a0, self.af, self.v0, self.vf, self.jm, self.big_m);
        let inv_j = 1.0 / jm;
        let a = a0.abs().max(af.abs()).max(x.abs()).max(m);
        let w = v0.abs().max(vf.abs()).max(a * a * inv_j);
        let size = w * a * inv_j + a * a * a * inv_j * inv_j;
        let u2 = x * x + self.c;
        let inv_j2 = inv_j * inv_j;
        if u2 > m * m {
            let (a02, af2) = (a0 * a0, af * af);
            let c0 = (3.0 * a02 * a02 + 8.0 * a02 * a0 * m
                - 12.0 * a02 * jm * v0
                - 6.0 * a02 * m * m
                - 24.0 * a0 * jm * m * v0
                - 3.0 * af2 * af2
                - 8.0 * af2 * af * m
                + 12.0 * af2 * jm * vf
                - 6.0 * af2 * m * m
                + 24.0 * af * jm * m * vf
                + 12.0 * jm * jm * (v0 * v0 - vf * vf)
                + 12.0 * jm * m * m * (v0 + vf))
                / (24.0 * m);
            let w0 = 2.0 * jm * v0 - a02;
            let poly = c0 + x * (w0 + x * ((m * m + w0) / (2.0 * m) + x * (1.0 + x / (2.0 * m))));
            (poly * inv_j2, 1e-12 * (size + w * w / m))
        } else {
            let u = u2.max(0.0).sqrt();
            let p0 = (a0 * a0 * a0 - 3.0 * a0 * a0 * x - 3.0 * jm * a0 * v0 - af * af * af
                + 3.0 * jm * af * vf
                + 6.0 * jm * v0 * x
                + 3.0 * x * x * x)
                * (inv_j2 / 3.0);
            let p1 = (2.0 * x * x - a0 * a0 - af * af + 2.0 * jm * (v0 + vf)) * (0.5 * inv_j2);
            (p0 + p1 * u, 1e-12 * size)
        }
    }

    /// Whether `g = D − Δp` (original coordinates, `dp` = Δp) provably has no point within
    /// the residual bound `far` (twice the position tolerance) on `[xa, xb]`, a piece of unknown
    /// direction such as the cell around the continue / turn switch: then a bracketed search
    /// there could only end on a jump of `D` with a residual of at least `far`, which
    /// `turn_candidates` drops, and it is skipped.
    ///
    /// Shown when every point of the piece either goes on (`D` is `full`'s, see
    /// [`Self::goes_on`]) or turns without plateau, and both values stay at least `far` plus
    /// their rounding from `Δp`: `full`'s (it turns the way of `s`), and the turning closed
    /// form `P0 + P1·u` on the whole piece: `u² = x² + c > 0` and `x² + c ≤ M²` at both ends
    /// (the piece does not contain `x = 0`, so `x²` is monotone on it), no root of the
    /// squared stationary-point equation of [`Self::turn_points`] in it (so the closed form
    /// is monotone there), and its values at both ends on the same side of `Δp`.
    fn cell_has_no_root(&self, xa: Real, xb: Real, full: &Transition, dp: Real, far: Real) -> bool {
        let Some((d_on, err_on)) = self.goes_on(full) else {
            return false;
        };
        if (self.s * d_on - dp).abs() < far + err_on || (xa <= 0.0 && xb >= 0.0) {
            return false;
        }
        let m = self.big_m;
        let (ua, ub) = (xa * xa + self.c, xb * xb + self.c);
        if ua.min(ub) <= 0.0 || ua.max(ub) > m * m {
            return false;
        }
        let (ys, ny) = self.turn_stationary_squares();
        let (sq_lo, sq_hi) = ((xa * xa).min(xb * xb), (xa * xa).max(xb * xb));
        // Far wider than the rounding of the roots (`√ε` relative near a double root).
        let near = 1e-6 * sq_hi + Real::MIN_POSITIVE;
        if ys[..ny]
            .iter()
            .any(|&y| y >= sq_lo - near && y <= sq_hi + near)
        {
            return false;
        }
        let (da, ea) = self.turning_formula(xa);
        let (db, eb) = self.turning_formula(xb);
        let (ga, gb) = (self.s * da - dp, self.s * db - dp);
        ga.abs() >= far + ea && gb.abs() >= far + eb && (ga < 0.0) == (gb < 0.0)
    }

    /// `D` (mirrored) with a bound of its rounding at the plateau time where the plateau at
    /// `L` ends at the mirrored velocity `v1`, where the inner transition clearly goes on
    /// (it extends the plateau; see [`Self::goes_on`]); `None` elsewhere.
    #[inline]
    fn plateau_goes_on(&self, v1: Real, full: &Transition) -> Option<(Real, Real)> {
        let (l, af) = (self.big_l, self.af);
        let direct = (l + af) * 0.5 * (af - l).abs() / self.jm;
        let margin = self.vf - v1 - direct;
        if margin > 1e-12 * (self.vf.abs() + v1.abs() + direct.abs()) {
            self.goes_on(full)
        } else {
            None
        }
    }

    /// `D` (mirrored) at plateau time `tp` of the turning shape without plateau at `−M`, with
    /// a bound of its rounding, whatever shape the transition takes there (the formula
    /// continued): the plateau at `L` starts at `(p_tau, v_tau)` (mirrored) and ends at `v1 =
    /// v_tau + L·tp`; the transition turns down to `−u`, `u² = (L² + Af²)/2 + J·(v1 − Vf)`, in
    /// `t0 = (L + u)/J` and comes up to `Af` in `t2 = (u + Af)/J`; a segment of jerk `j` and
    /// duration `τ` from velocity `v` to `v'` moves `τ·(v + v')/2 − j·τ³/12`.
    #[inline]
    fn plateau_turn_formula(&self, (p_tau, v_tau): (Real, Real), tp: Real) -> (Real, Real) {
        let (l, af, jm, vf) = (self.big_l, self.af, self.jm, self.vf);
        let v1 = v_tau + l * tp;
        let p1 = p_tau + tp * (v_tau + 0.5 * l * tp);
        let u = (0.5 * (l * l + af * af) + jm * (v1 - vf)).max(0.0).sqrt();
        let (t0, t2) = ((l + u) / jm, (u + af) / jm);
        let vm = v1 + l * t0 - 0.5 * jm * t0 * t0;
        let x = 0.5 * (t0 * (v1 + vm) + t2 * (vm + vf)) + jm * (t0 * t0 * t0 - t2 * t2 * t2) / 12.0;
        let a = l.max(self.big_m).max(af.abs()).max(self.a0.abs());
        let t = tp + t0 + t2.abs();
        let size = t * (v_tau.abs() + v1.abs() + vm.abs() + vf.abs() + a * t) + p_tau.abs();
        (p1 + x, 1e-11 * size)
    }

    /// [`Self::cell_has_no_root`] for a piece `[ta, tb]` of the plateau range (the plateau at
    /// `L` from `(p_tau, v_tau)`, mirrored): every point of it goes on (`D` is `full`'s) or
    /// turns without plateau (`D` from [`Self::plateau_turn_formula`]), and both stay at least
    /// `far` plus their rounding from `Δp`: `0 < u² ≤ M²` at both ends (`u²` rises with `tp`),
    /// no root of the slope's cubic in `u` (see [`plateau_splits`]) between them, and the
    /// formula's values at both ends on the same side of `Δp`.
    fn plateau_cell_has_no_root(
        &self,
        start: (Real, Real),
        (ta, tb): (Real, Real),
        full: &Transition,
        dp: Real,
        far: Real,
    ) -> bool {
        let Some((d_on, err_on)) = self.goes_on(full) else {
            return false;
        };
        if (self.s * d_on - dp).abs() < far + err_on {
            return false;
        }
        let (l, af, jm, vf, m) = (self.big_l, self.af, self.jm, self.vf, self.big_m);
        let u2 = |tp: Real| 0.5 * (l * l + af * af) + jm * (start.1 + l * tp - vf);
        let (ua, ub) = (u2(ta), u2(tb));
        if ua <= 0.0 || ub > m * m || ua > ub {
            return false;
        }
        let mut r = [0.0; 3];
        if cubic_roots_in(
            &plateau_slope_cubic(l, af, jm, vf),
            ua.sqrt() * (1.0 - 1e-6),
            ub.sqrt() * (1.0 + 1e-6),
            &mut r,
        ) > 0
        {
            return false;
        }
        let (da, ea) = self.plateau_turn_formula(start, ta);
        let (db, eb) = self.plateau_turn_formula(start, tb);
        let (ga, gb) = (self.s * da - dp, self.s * db - dp);
        ga.abs() >= far + ea && gb.abs() >= far + eb && (ga < 0.0) == (gb < 0.0)
    }

    /// `dD_m/dtp` on the plateau at `L` for the shape `shape`, where the plateau ends at the
    /// (mirrored) velocity `v1`: turning without plateau (peak `u`,
    /// `u² = (L² + Af²)/2 + J·(v1 − Vf)`), `J·u·dD/dtp = u³ + 3L/2·u² + (J·Vf + L²/2 −
    /// Af²/2)·u + L·(J·Vf − Af²/2)`; with a plateau at `−M`, `(L + M)·(2J·v1 + L² + L·M)/(2J·M)`.
    #[inline]
    fn plateau_slope(&self, shape: Inner, v1: Real) -> Real {
        let (l, m, af, jm, vf) = (self.big_l, self.big_m, self.af, self.jm, self.vf);
        match shape {
            Inner::Continue => 0.0,
            Inner::Turn => {
                let u = (0.5 * (l * l + af * af) + jm * (v1 - vf)).max(0.0).sqrt();
                let [k0, k1, k2, _] = plateau_slope_cubic(l, af, jm, vf);
                (u * (u * (u + k2) + k1) + k0) / (jm * u)
            }
            Inner::TurnPlateau => (l + m) * (2.0 * jm * v1 + l * l + l * m) / (2.0 * jm * m),
        }
    }

    /// The roots `y = x²` of the squared stationary-point equation of the turn without plateau
    /// (`q(y) = 6y² + (14J·V0 + 2J·Vf − 7A0² − Af²)·y + 2·(A0² − 2J·V0)²`, see
    /// [`Self::turn_points`]), with their count.
    #[inline]
    fn turn_stationary_squares(&self) -> ([Real; 2], usize) {
        let (a0, af, v0, vf, jm) = (self.a0, self.af, self.v0, self.vf, self.jm);
        let w = a0 * a0 - 2.0 * jm * v0;
        quadratic_roots(
            6.0,
            14.0 * jm * v0 + 2.0 * jm * vf - 7.0 * a0 * a0 - af * af,
            2.0 * w * w,
        )
    }

    /// The points strictly inside `(x_lo, x_hi)` (mirrored turning accelerations) that split
    /// `D` into monotone pieces, ascending; returns the count (≤ 10). `D` is smooth between
    /// changes of the inner shape, and its stationary points on each shape are roots of
    /// polynomials:
    /// - *continue / turn switch* (where `D` may jump: one point `1e-9` relative on each
    ///   side): on the branch `x < Af` the switch condition does not depend on `x`; on
    ///   `x ≥ Af` it reads `2x² = 2J·(Vf − V0) + A0² + Af²`;
    /// - *plateau onset* of the turn: `x² + c = M²`;
    /// - *turn without plateau*: `dD/dx = 0` means `N0 = −N1·u`; squared, `N0² − N1²·(x² +
    ///   c) = −c/(2J⁴)·(6y² + (14J·V0 + 2J·Vf − 7A0² − Af²)·y + 2·(A0² − 2J·V0)²)` with
    ///   `y = x²` (the factor `c` divided out, so that `c → 0` keeps its roots); the roots of
    ///   the difference `N0 = N1·u` are dropped;
    /// - *turn with plateau*: `dD/dx ∝ (M + x)·(2x² + M·x + 2J·V0 − A0²)`.
    ///
    /// Each stationary point is kept where its shape holds (`shape_at`); extra points cost one
    /// evaluation, a missing one could hide two roots.
    fn turn_points(&self, x_lo: Real, x_hi: Real, out: &mut [Real; 10]) -> usize {
        let (a0, af, v0, vf, jm, m) = (self.a0, self.af, self.v0, self.vf, self.jm, self.big_m);
        let mut n = 0;
        let mut push = |out: &mut [Real; 10], x: Real| {
            if x > x_lo && x < x_hi && n < out.len() {
                out[n] = x;
                n += 1;
            }
        };
        let sw = jm * (vf - v0) + 0.5 * (a0 * a0 + af * af);
        if sw >= 0.0 {
            let r = sw.sqrt();
            for x in [r, -r] {
                if x >= af {
                    let gap = 1e-9 * x.abs() + 1e-12;
                    push(out, x - gap);
                    push(out, x + gap);
                }
            }
        }
        // Which turning shapes the range can hold at all: `shape_at` tells them apart by
        // `x² + c` against `M²`, and `x²` over the range lies between these two (rounding
        // keeps the order), so a skipped quadratic has no root of its shape here.
        let (sq_lo, sq_hi) = (x_lo * x_lo, x_hi * x_hi);
        let min_sq = if x_lo < 0.0 && x_hi > 0.0 {
            0.0
        } else {
            sq_lo.min(sq_hi)
        };
        let (turn_possible, plateau_possible) =
            (min_sq + self.c <= m * m, sq_lo.max(sq_hi) + self.c > m * m);
        // The plateau onset changes the shape only where both turning shapes occur.
        let onset = m * m - self.c;
        if onset >= 0.0 && turn_possible && plateau_possible {
            let r = onset.sqrt();
            for x in [r, -r] {
                if self.shape_at(x) != Inner::Continue {
                    push(out, x);
                }
            }
        }
        let (ys, ny) = if turn_possible {
            self.turn_stationary_squares()
        } else {
            ([0.0; 2], 0)
        };
        for &y in &ys[..ny] {
            if y < 0.0 {
                continue;
            }
            let r = y.sqrt();
            for x in [r, -r] {
                if x <= x_lo || x >= x_hi || self.shape_at(x) != Inner::Turn {
                    continue;
                }
                let u = (x * x + self.c).max(0.0).sqrt();
                let (n0, n1) = self.turn_numerators(x);
                if (n0 + n1 * u).abs() <= (n0 - n1 * u).abs() {
                    push(out, x);
                }
            }
        }
        let (xs, nx) = if plateau_possible {
            quadratic_roots(2.0, m, 2.0 * jm * v0 - a0 * a0)
        } else {
            ([0.0; 2], 0)
        };
        for &x in &xs[..nx] {
            if x > x_lo && x < x_hi && self.shape_at(x) == Inner::TurnPlateau {
                push(out, x);
            }
        }
        // Insertion sort (n ≤ 10).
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

/// The direction of a piece on which `D` is constant (it joins a run of either direction).
const FLAT: Real = 2.0;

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

/// The roots of `g = D − Δp` on `[x_lo, x_hi]`, split at the ascending points `pts` into
/// monotone pieces, each passed to `add` as `(x, T, g)`; returns `g(x_hi)` (NaN when it was
/// not evaluated: only when `need_hi` is false).
///
/// As in step 1's peak family: consecutive pieces of one direction (`direction(xa, xb)`:
/// `±1`, [`FLAT`] joins either, `0` unknown) form one run with at most one root, and only the
/// ends of the runs are evaluated (`value`: `(g, T)`). A run on which `g` moves away from zero
/// (or stays) holds no root and keeps the sign, so its right end is evaluated only when a
/// later run needs it for a bracket. Each run with a sign change holds exactly one root, found
/// by [`monotone_root`] (`point`: `g` with its slope), unless the piece is of unknown
/// direction and `no_root(xa, xb)` shows that it holds no root (a jump of `D`). The left end's
/// root (`g_lo = 0`) is the caller's.
#[allow(clippy::too_many_arguments)]
fn monotone_runs(
    (x_lo, x_hi): (Real, Real),
    pts: &[Real],
    g_lo: Real,
    need_hi: bool,
    direction: impl Fn(Real, Real) -> Real,
    value: impl Fn(Real) -> (Real, Real),
    point: impl Fn(Real) -> Point,
    no_root: impl Fn(Real, Real) -> bool,
    mut add: impl FnMut(Real, Real, Real),
) -> Real {
    // The left end of the next run: `(x, g or NaN when not evaluated, sign of g)`.
    let mut at = (x_lo, g_lo, sign_of(g_lo));
    let mut step = |at: &mut (Real, Real, Real), xb: Real, dir: Real| {
        let (xa, ga, sa) = *at;
        if (xb != x_hi || !need_hi) && (dir == FLAT || sa * dir > 0.0) {
            *at = (xb, Real::NAN, sa);
            return;
        }
        let (gb, tb) = value(xb);
        if gb == 0.0 {
            add(xb, tb, gb);
        } else if sa * gb < 0.0 {
            let ga = if ga.is_nan() { value(xa).0 } else { ga };
            if ga != 0.0 && (ga < 0.0) != (gb < 0.0) && !(dir == 0.0 && no_root(xa, xb)) {
                #[cfg(test)]
                tests::count(|w| w.newton += 1);
                let (x, t, g) = monotone_root(&point, xa, xb, ga, gb);
                add(x, t, g);
            }
        }
        *at = (xb, gb, sign_of(gb));
    };
    // The pending run `(direction, right end)`.
    let mut run: Option<(Real, Real)> = None;
    let n = pts.len();
    for k in 0..=n {
        let xa = if k == 0 { x_lo } else { pts[k - 1] };
        let xb = if k == n { x_hi } else { pts[k] };
        let dir = direction(xa, xb);
        if let Some((rd, _)) = run
            && dir != 0.0
            && (dir == rd || dir == FLAT || rd == FLAT)
        {
            run = Some((if dir == FLAT { rd } else { dir }, xb));
            continue;
        }
        if let Some((rd, re)) = run {
            step(&mut at, re, rd);
        }
        if dir != 0.0 {
            run = Some((dir, xb));
        } else {
            run = None;
            step(&mut at, xb, 0.0);
        }
    }
    if let Some((rd, re)) = run {
        step(&mut at, re, rd);
    }
    at.1
}

/// Head-family candidates of `pb` (or, with `tail`, of the reversed problem, stored as tail
/// candidates of the original), each root isolated exactly.
///
/// The turning acceleration `a1` (no plateau) is split into monotone pieces of `D` in closed
/// form ([`Mirrored::turn_points`]: the changes of the inner transition's shape and the
/// stationary points of `D` on each shape, roots of quadratics); the plateau time at the
/// limit likewise ([`plateau_splits`]). `D` is evaluated at the ends of the pieces only, and
/// every piece with a sign change of `D − Δp` holds exactly one root, found by one bracketed
/// Newton on the closed-form slope ([`monotone_root`]). The one gap in the proof is the
/// continue / turn switch, whose closed-form position is rounded: the cell of relative width
/// `2e-9` around it holds the jump of `D` and is searched as one piece. Each root is tested
/// against its closed-form residual before `check`.
/// The cubic in the inner peak `u` whose sign is that of `D`'s slope on the plateau range
/// where the inner transition turns without plateau (`J·u·dD/dtp`, see
/// [`Mirrored::plateau_slope`]), as coefficients `[k0, k1, k2, 1]` of `k0 + k1·u + k2·u² + u³`,
/// for the mirrored plateau limit `L` and target `(Vf, Af)`.
#[inline]
fn plateau_slope_cubic(l: Real, af: Real, jm: Real, vf: Real) -> [Real; 4] {
    [
        l * (jm * vf - 0.5 * af * af),
        jm * vf + 0.5 * (l * l - af * af),
        1.5 * l,
        1.0,
    ]
}

/// `D − Δp` from a closed form `(s·D, its rounding bound)` of the mirrored problem (`s = sf`),
/// when its sign is clear of that bound; `None` sends the caller to the head profile.
fn clear_of_rounding(closed: Option<(Real, Real)>, sf: Real, dp: Real) -> Option<Real> {
    let (d, err) = closed?;
    let g = sf * d - dp;
    (g.abs() > err + 4.0 * Real::EPSILON * dp.abs()).then_some(g)
}

#[inline(never)]
pub(super) fn turn_candidates<F: FnMut(Candidate)>(pb: &PositionProblem, tail: bool, out: &mut F) {
    let l = pb.lim;
    let orig = if tail { pb.reversed() } else { *pb };
    // The time-optimal transition of the whole problem: the head profile at `a1 = a0`, and
    // wherever the inner transition goes on (see [`Mirrored::goes_on`]).
    let mut full_cell: Option<Transition> = None;
    #[cfg(test)]
    tests::count(|w| w.calls += 1);
    for s in [1i8, -1] {
        let sf = Real::from(s);
        let Some(((lo, hi), tp_end)) = turn_ranges(pb, sf) else {
            continue;
        };
        let lim_a = if s > 0 { l.a_max } else { l.a_min };
        let fam = if tail {
            Family::Tail(s)
        } else {
            Family::Head(s)
        };
        let mirrored = Mirrored::new(pb, sf);
        let full = *full_cell.get_or_insert_with(|| {
            transition(pb.v0, pb.a0, pb.vf, pb.af, l.a_max, l.a_min, l.j_max)
        });
        // A root `(a1, tp)` with its duration and residual.
        let mut add = |a1: Real, tp: Real, t: Real, g: Real| {
            // Closed-form end test first: `D` is the profile's end position up to rounding
            // far below the tolerance, so a root that misses `Δp` by twice the tolerance (a
            // sign change across a jump of `D`) fails `check` anyway; skip the Profile.
            if g.is_nan() || g.abs() >= 2.0 * pb.p_tol {
                #[cfg(test)]
                tests::count(|w| {
                    w.far_roots += 1;
                    w.far_plateau += usize::from(tp != 0.0);
                });
                return;
            }
            let c = Candidate {
                family: fam,
                vp: a1,
                tc: tp,
                duration: t,
            };
            let valid = check(&orig, &c);
            #[cfg(test)]
            tests::count(|w| {
                w.checked += 1;
                w.valid += usize::from(valid);
            });
            if valid {
                out(c);
            }
        };
        // `(g, T, dg/dx, rounding)` at the mirrored turning acceleration `x`, no plateau.
        let at_turn = |x: Real| -> Point {
            let (d, t, _, tr) = pb.head(sf, sf * x, 0.0);
            let slope = sf * mirrored.turn_slope(Inner::of(&tr, sf), x);
            let noise =
                Real::EPSILON * ((d - tr.displacement).abs() + tr.displacement.abs() + pb.dp.abs());
            (d - pb.dp, t, slope, noise)
        };
        // D − Δp at `a1 = hi` without plateau, the start of the plateau range below.
        let mut at_hi: Option<Real> = None;
        if (hi - lo) * sf > 0.0 {
            let (x_lo, x_hi) = (sf * lo, sf * hi);
            let mut pts = [0.0; 10];
            let n = mirrored.turn_points(x_lo, x_hi, &mut pts);
            #[cfg(test)]
            tests::count(|w| w.ranges += 1);
            // `(D − Δp, T)` at a run end: the closed form where its sign is clear of its
            // rounding (then `T` is not needed: NaN), else the head profile.
            let value = |x: Real| {
                if let Some(g) = clear_of_rounding(mirrored.turn_displacement(x, &full), sf, pb.dp)
                {
                    #[cfg(test)]
                    tests::count(|w| w.turn_closed += 1);
                    return (g, Real::NAN);
                }
                #[cfg(test)]
                tests::count(|w| w.turn_head += 1);
                let (d, t, _, _) = pb.head(sf, sf * x, 0.0);
                (d - pb.dp, t)
            };
            // At `a1 = a0` the head profile is `full` (no first segment): the same numbers.
            let (g_lo, t_lo) = (full.displacement - pb.dp, full.duration);
            if g_lo == 0.0 {
                add(sf * x_lo, 0.0, t_lo, g_lo);
            }
            at_hi = Some(monotone_runs(
                (x_lo, x_hi),
                &pts[..n],
                g_lo,
                tp_end > 0.0,
                |xa, xb| mirrored.direction(xa, xb),
                value,
                at_turn,
                |xa, xb| {
                    let skip = mirrored.cell_has_no_root(xa, xb, &full, pb.dp, 2.0 * pb.p_tol);
                    #[cfg(test)]
                    tests::count(|w| w.cells_skipped += usize::from(skip));
                    skip
                },
                |x, t, g| add(sf * x, 0.0, t, g),
            ));
        }
        // Plateau at the limit, up to where the velocity would leave its limit.
        if tp_end > 0.0 {
            let (p_tau, v_tau, _) = integrate(
                0.0,
                pb.v0,
                pb.a0,
                sf * l.j_max,
                (sf * (lim_a - pb.a0) / l.j_max).max(0.0),
            );
            let at_plateau = |tp: Real| -> Point {
                let (d, t, _, tr) = pb.head(sf, lim_a, tp);
                let v1 = sf * (v_tau + lim_a * tp);
                let slope = sf * mirrored.plateau_slope(Inner::of(&tr, sf), v1);
                let noise = Real::EPSILON
                    * ((d - tr.displacement).abs() + tr.displacement.abs() + pb.dp.abs());
                (d - pb.dp, t, slope, noise)
            };
            let value = |tp: Real| {
                let closed = mirrored.plateau_goes_on(sf * (v_tau + lim_a * tp), &full);
                if let Some(g) = clear_of_rounding(closed, sf, pb.dp) {
                    #[cfg(test)]
                    tests::count(|w| w.plateau_closed += 1);
                    return (g, Real::NAN);
                }
                #[cfg(test)]
                tests::count(|w| w.plateau_head += 1);
                let (d, t, _, _) = pb.head(sf, lim_a, tp);
                (d - pb.dp, t)
            };
            // With `afs > 0` the range above ended at `hi = lim_a`.
            let g_lo = at_hi.unwrap_or_else(|| value(0.0).0);
            // Monotone pieces of D(tp), see [`plateau_splits`].
            let mut sp = [0.0; 7];
            let ns = plateau_splits(pb, sf, tp_end, &mut sp);
            #[cfg(test)]
            tests::count(|w| w.ranges += 1);
            monotone_runs(
                (0.0, tp_end),
                &sp[..ns],
                g_lo,
                false,
                |ta, tb| mirrored.plateau_direction(sf * v_tau, ta, tb),
                value,
                at_plateau,
                |ta, tb| {
                    let start = (sf * p_tau, sf * v_tau);
                    let far = 2.0 * pb.p_tol;
                    let skip =
                        mirrored.plateau_cell_has_no_root(start, (ta, tb), &full, pb.dp, far);
                    #[cfg(test)]
                    tests::count(|w| w.cells_skipped += usize::from(skip));
                    skip
                },
                |tp, t, g| add(lim_a, tp, t, g),
            );
        }
    }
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
    let mut r = [0.0; 3];
    let nr = cubic_roots_in(&plateau_slope_cubic(big_l, af, jm, vf), 0.0, big_m, &mut r);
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
    use super::super::step1::step1;
    use super::*;

    /// What `turn_candidates` did (this thread), for the tests that count it.
    #[derive(Clone, Copy, Debug, Default)]
    pub(super) struct TurnWork {
        /// Run ends of the turning range evaluated by the closed form.
        pub turn_closed: usize,
        /// Run ends of the turning range evaluated by the head profile (fallback).
        pub turn_head: usize,
        /// Run ends of the plateau range evaluated by the closed form (the transition goes on).
        pub plateau_closed: usize,
        /// Run ends of the plateau range evaluated by the head profile.
        pub plateau_head: usize,
        /// Roots dropped before `check`: residual at least twice the tolerance (a jump of `D`).
        pub far_roots: usize,
        /// Roots passed to `check`.
        pub checked: usize,
        /// Roots `check` accepted.
        pub valid: usize,
        /// Calls of `turns_add_nothing`.
        pub skip_tests: usize,
        /// Calls of `turns_add_nothing` that skipped the families.
        pub skipped: usize,
        /// Calls of `turn_candidates`.
        pub calls: usize,
        /// Parameter ranges searched (turning and plateau ranges).
        pub ranges: usize,
        /// Bracketed Newton runs (sign changes).
        pub newton: usize,
        /// Sign changes without a root (`Mirrored::cell_has_no_root`): no Newton run.
        pub cells_skipped: usize,
        /// Of `far_roots`, those of the plateau range.
        pub far_plateau: usize,
    }

    thread_local! {
        static WORK: core::cell::Cell<TurnWork> = core::cell::Cell::new(TurnWork::default());
    }

    /// Updates this thread's counts.
    pub(super) fn count(f: impl FnOnce(&mut TurnWork)) {
        WORK.with(|c| {
            let mut w = c.get();
            f(&mut w);
            c.set(w);
        });
    }

    /// The turning range `(lo, hi)` of the head family of sign `sg`, if it is not empty.
    fn turning_range(pb: &PositionProblem, sg: Real) -> Option<(Real, Real)> {
        let ((lo, hi), _) = turn_ranges(pb, sg)?;
        ((hi - lo) * sg > 0.0).then_some((lo, hi))
    }
    /// A problem drawn like the `wide` family of `tests/otg_families.rs` (state and target
    /// velocity / acceleration each present with its probability there, a valid target) or,
    /// with `near_degenerate`, like that family (everything but the limits at most `1e-6`,
    /// exactly zero often; `af = 0`).
    fn family_like(r: &mut crate::math::SplitMix, near_degenerate: bool) -> PositionProblem {
        let mut pb = PositionProblem::random(r);
        let l = pb.lim;
        let tiny = |r: &mut crate::math::SplitMix, p0: Real| {
            if r.uniform() < p0 {
                return 0.0;
            }
            let m = (10.0 as Real).powf(r.range([-17.0, -6.0]));
            if r.uniform() < 0.5 { m } else { -m }
        };
        if near_degenerate {
            pb.dp = if r.uniform() < 0.1 { 0.0 } else { tiny(r, 0.0) };
            pb.v0 = tiny(r, 0.4);
            pb.a0 = tiny(r, 0.4);
            pb.vf = if r.uniform() < 0.2 { tiny(r, 0.5) } else { 0.0 };
            pb.af = 0.0;
            return pb;
        }
        let pick = |r: &mut crate::math::SplitMix, p: Real, lo: Real, hi: Real, k: Real| {
            if r.uniform() < p {
                k * r.range([lo, hi])
            } else {
                0.0
            }
        };
        pb.v0 = pick(r, 0.6, l.v_min, l.v_max, 0.95);
        pb.a0 = pick(r, 0.5, l.a_min, l.a_max, 0.95);
        pb.dp = r.range([-4.0 * l.v_max, 4.0 * l.v_max]);
        pb.vf = pick(r, 0.4, l.v_min, l.v_max, 0.9);
        pb.af = pick(r, 0.3, l.a_min, l.a_max, 0.9);
        // rsruckig's validity rule: the velocity stays inside once `af` is brought to zero.
        let v_end = pb.vf + pb.af * pb.af.abs() / (2.0 * l.j_max);
        if v_end > l.v_max || v_end < l.v_min {
            pb.af = 0.0;
        }
        pb
    }

    #[test]
    fn closed_form_run_ends_mostly_need_no_head_profile() {
        // How often a run end needs the head profile because the closed form is not trusted
        // (within rounding of the continue / turn switch, or D − Δp within the closed form's
        // rounding bound; on the plateau range only the shape that goes on has a closed form
        // here), and what happens to the roots: random problems (a third of them near rest
        // at the target: v, a, Δp scaled by 1e-6) and problems drawn like the `wide` and
        // `near_degenerate` families. `OTG_SERVO_TURN_CASES` problems of each kind.
        let cases: usize = std::env::var("OTG_SERVO_TURN_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(20_000);
        let mut r = crate::math::SplitMix(59);
        for kind in ["random", "wide", "near_degenerate"] {
            WORK.with(|c| c.set(TurnWork::default()));
            let mut kept = [0usize; 3];
            for i in 0..cases {
                let pb = match kind {
                    "random" => {
                        let mut pb = PositionProblem::random(&mut r);
                        pb.dp *= 0.3;
                        if i % 3 == 0 {
                            for x in [&mut pb.v0, &mut pb.a0, &mut pb.vf, &mut pb.af, &mut pb.dp] {
                                *x *= 1e-6;
                            }
                        }
                        pb
                    }
                    "wide" => family_like(&mut r, false),
                    _ => family_like(&mut r, true),
                };
                let Some(s) = step1(&pb) else { continue };
                // What the valid head / tail roots are: the same profile as another family's
                // candidate (same duration), or a profile of their own, shorter than every
                // other family's candidate or not.
                let others = &s.candidates[..s.count];
                let is_turn = |c: &Candidate| matches!(c.family, Family::Head(_) | Family::Tail(_));
                let best_other = others
                    .iter()
                    .filter(|c| !is_turn(c))
                    .fold(Real::INFINITY, |b, c| b.min(c.duration));
                for c in others.iter().filter(|c| is_turn(c)) {
                    let dup = others.iter().any(|o| {
                        !is_turn(o) && (o.duration - c.duration).abs() <= 1e-9 * (1.0 + c.duration)
                    });
                    kept[usize::from(!dup) + usize::from(!dup && c.duration < best_other)] += 1;
                }
            }
            let w = WORK.with(|c| c.get());
            eprintln!(
                "{kind}: {w:?}; head / tail candidates kept: {} the duration of another \
                 family's, {} of their own (longer), {} of their own and shortest",
                kept[0], kept[1], kept[2]
            );
            // Measured (20 000 each): see the module doc, "How often each path runs" (random:
            // 37 909 turning-range run ends by the closed form, 229 by the head profile; before
            // the closed form of the shape that goes on, 45 032 and 26 226, 37 %).
            let ends = w.turn_closed + w.turn_head;
            assert!(w.turn_head * 20 <= ends, "{kind}: {w:?}");
            if kind != "near_degenerate" {
                assert!(ends > cases / 4 && w.valid > 0, "{kind}: {w:?}");
            }
        }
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

    /// `dD/dtp` on the plateau range from the transition's partials (the numerical path of
    /// [`PositionProblem::head_slope`]): `v1 + a_lim·∂X/∂v`.
    fn plateau_slope_by_partials(pb: &PositionProblem, s: Real, tp: Real) -> Real {
        let l = &pb.lim;
        let lim_a = if s > 0.0 { l.a_max } else { l.a_min };
        let (_, _, tau, tr) = pb.head(s, lim_a, tp);
        let (_, v, _) = integrate(0.0, pb.v0, pb.a0, s * l.j_max, tau);
        let v1 = v + lim_a * tp;
        v1 + lim_a * transition_partials(&tr, v1, lim_a).0
    }

    #[test]
    fn closed_form_turn_slopes_match_the_partials() {
        // The closed-form slopes of `Mirrored` (by the shape of the evaluated transition)
        // against the transition's partials, on both ranges of random problems.
        let mut r = crate::math::SplitMix(41);
        let (mut turn, mut plateau) = (0, 0);
        for _ in 0..3000 {
            let pb = PositionProblem::random(&mut r);
            for sg in [1.0, -1.0] {
                let Some(((lo, hi), tp_end)) = turn_ranges(&pb, sg) else {
                    continue;
                };
                let m = Mirrored::new(&pb, sg);
                let lim_a = if sg > 0.0 { pb.lim.a_max } else { pb.lim.a_min };
                for f in [0.07, 0.29, 0.53, 0.71, 0.97] {
                    if (hi - lo) * sg > 0.0 {
                        let a1 = lo + f * (hi - lo);
                        let tr = pb.head(sg, a1, 0.0).3;
                        let shape = Inner::of(&tr, sg);
                        let closed = m.turn_slope(shape, sg * a1);
                        let reference = pb.head_slope(sg, a1);
                        let tol = 1e-9 * (1.0 + reference.abs());
                        assert!(
                            (closed - reference).abs() <= tol || shape == Inner::Continue,
                            "{pb:?} s {sg} a1 {a1} {shape:?}: {closed} vs {reference}"
                        );
                        turn += usize::from(shape != Inner::Continue);
                    }
                    if tp_end > 0.0 {
                        let tp = f * tp_end;
                        let (_, _, tau, tr) = pb.head(sg, lim_a, tp);
                        let shape = Inner::of(&tr, sg);
                        let (_, v, _) = integrate(0.0, pb.v0, pb.a0, sg * pb.lim.j_max, tau);
                        let closed = sg * m.plateau_slope(shape, sg * (v + lim_a * tp));
                        let reference = plateau_slope_by_partials(&pb, sg, tp);
                        let tol = 1e-9 * (1.0 + reference.abs() + (v + lim_a * tp).abs());
                        assert!(
                            (closed - reference).abs() <= tol || shape == Inner::Continue,
                            "{pb:?} s {sg} tp {tp} {shape:?}: {closed} vs {reference}"
                        );
                        plateau += usize::from(shape != Inner::Continue);
                    }
                }
            }
        }
        assert!(turn > 2000 && plateau > 1000, "{turn} {plateau}");
    }

    #[test]
    fn turn_points_split_the_turning_range_into_monotone_pieces() {
        // Between consecutive points of `turn_points`, the slope from the transition's
        // partials keeps one sign on a dense grid (slopes within rounding of zero skipped).
        let mut r = crate::math::SplitMix(43);
        let mut pieces = 0;
        for _ in 0..2000 {
            let pb = PositionProblem::random(&mut r);
            for sg in [1.0, -1.0] {
                let Some((lo, hi)) = turning_range(&pb, sg) else {
                    continue;
                };
                let m = Mirrored::new(&pb, sg);
                let (x_lo, x_hi) = (sg * lo, sg * hi);
                let mut pts = [0.0; 10];
                let n = m.turn_points(x_lo, x_hi, &mut pts);
                let mut edges = [0.0; 12];
                edges[0] = x_lo;
                edges[1..=n].copy_from_slice(&pts[..n]);
                edges[n + 1] = x_hi;
                for k in 0..=n {
                    let (a, b) = (edges[k], edges[k + 1]);
                    assert!(a <= b, "{pb:?}: points not ascending {:?}", &edges[..n + 2]);
                    pieces += 1;
                    let mut sign = 0.0;
                    for i in 1..300 {
                        let x = a + (b - a) * (i as Real) / 300.0;
                        let d = pb.head_slope(sg, sg * x);
                        if d.abs() < 1e-9 * (1.0 + pb.head(sg, sg * x, 0.0).0.abs()) {
                            continue;
                        }
                        if sign == 0.0 {
                            sign = d.signum();
                        } else if sign != d.signum() {
                            panic!("{pb:?} s {sg}: slope changes sign at a1 = {}", sg * x);
                        }
                    }
                }
            }
        }
        assert!(pieces > 3000, "{pieces}");
    }

    #[test]
    fn monotone_root_gives_the_roots_of_brent() {
        // On every monotone piece of both ranges with a sign change, the bracketed Newton
        // root equals Brent's to a few ulp of the bracket, or lies within the rounding of
        // D − Δp; its duration and residual are those of the head profile there.
        let mut r = crate::math::SplitMix(47);
        let mut roots = 0;
        for _ in 0..3000 {
            let mut pb = PositionProblem::random(&mut r);
            pb.dp *= 0.3;
            for sg in [1.0, -1.0] {
                let Some((lo, hi)) = turning_range(&pb, sg) else {
                    continue;
                };
                let m = Mirrored::new(&pb, sg);
                let (x_lo, x_hi) = (sg * lo, sg * hi);
                let mut pts = [0.0; 10];
                let n = m.turn_points(x_lo, x_hi, &mut pts);
                let at = |x: Real| -> Point {
                    let (d, t, _, tr) = pb.head(sg, sg * x, 0.0);
                    let noise = Real::EPSILON
                        * ((d - tr.displacement).abs() + tr.displacement.abs() + pb.dp.abs());
                    (
                        d - pb.dp,
                        t,
                        sg * m.turn_slope(Inner::of(&tr, sg), x),
                        noise,
                    )
                };
                let g = |x: Real| at(x).0;
                let mut xa = x_lo;
                for k in 0..=n {
                    let xb = if k == n { x_hi } else { pts[k] };
                    let (ga, gb) = (g(xa), g(xb));
                    if ga != 0.0 && gb != 0.0 && (ga < 0.0) != (gb < 0.0) {
                        let (xn, tn, gn) = monotone_root(at, xa, xb, ga, gb);
                        let xr = brent(g, xa, xb, ga, gb);
                        assert_eq!((tn, gn), (at(xn).1, at(xn).0));
                        let (d, _, _, tr) = pb.head(sg, sg * xn, 0.0);
                        let noise = 4.0
                            * Real::EPSILON
                            * ((d - tr.displacement).abs() + tr.displacement.abs() + pb.dp.abs());
                        let jump = xb - xa <= 1e-8 * (1.0 + xa.abs());
                        assert!(
                            (xn - xr).abs() <= 1e-13 * (1.0 + xa.abs().max(xb.abs()))
                                || gn.abs() <= noise
                                || jump,
                            "{pb:?} s {sg} on [{xa}, {xb}]: Newton {xn}, Brent {xr}"
                        );
                        roots += usize::from(!jump);
                    }
                    xa = xb;
                }
            }
        }
        assert!(roots > 200, "{roots}");
    }

    #[test]
    fn closed_form_turn_displacement_matches_the_head_profile() {
        // The closed-form D of `Mirrored::turn_displacement` (and, on the plateau range, of
        // `Mirrored::plateau_goes_on`) against `PositionProblem::head` (integrated segments),
        // within its stated rounding bound, on random turning ranges: every shape of the
        // inner transition (going on: `D` is that of the whole problem's transition).
        let mut r = crate::math::SplitMix(53);
        let (mut turn, mut plateau, mut goes_on, mut plateau_goes_on) = (0, 0, 0, 0);
        for _ in 0..4000 {
            let pb = PositionProblem::random(&mut r);
            let l = pb.lim;
            let full = transition(pb.v0, pb.a0, pb.vf, pb.af, l.a_max, l.a_min, l.j_max);
            for sg in [1.0, -1.0] {
                let Some(((lo, hi), tp_end)) = turn_ranges(&pb, sg) else {
                    continue;
                };
                let m = Mirrored::new(&pb, sg);
                for f in [0.0, 0.11, 0.37, 0.5, 0.83, 1.0] {
                    let a1 = lo + f * (hi - lo);
                    if (hi - lo) * sg <= 0.0 {
                        break;
                    }
                    let Some((d, err)) = m.turn_displacement(sg * a1, &full) else {
                        continue;
                    };
                    let (dh, t, _, tr) = pb.head(sg, a1, 0.0);
                    assert!(
                        (sg * d - dh).abs() <= err,
                        "{pb:?} s {sg} a1 {a1}: closed form {} vs {dh} (bound {err})",
                        sg * d
                    );
                    if Inner::of(&tr, sg) == Inner::Continue {
                        assert!(err <= 1e-12 * t * (6.0 + 6.0 * t), "{err} {t}");
                        goes_on += 1;
                    } else {
                        assert!(err <= 1e-9 * (1.0 + dh.abs()) + 1e-9, "{err} {dh}");
                        if tr.t[1] > 0.0 {
                            plateau += 1;
                        } else {
                            turn += 1;
                        }
                    }
                }
                if tp_end <= 0.0 {
                    continue;
                }
                let lim_a = if sg > 0.0 { l.a_max } else { l.a_min };
                let tau = (sg * (lim_a - pb.a0) / l.j_max).max(0.0);
                let (_, v_tau, _) = integrate(0.0, pb.v0, pb.a0, sg * l.j_max, tau);
                for f in [0.0, 0.23, 0.5, 0.77, 1.0] {
                    let tp = f * tp_end;
                    let (dh, _, _, tr) = pb.head(sg, lim_a, tp);
                    let closed = m.plateau_goes_on(sg * (v_tau + lim_a * tp), &full);
                    let on = Inner::of(&tr, sg) == Inner::Continue;
                    if let Some((d, err)) = closed {
                        assert!(on, "{pb:?} s {sg} tp {tp}: goes on, but {tr:?}");
                        assert!(
                            (sg * d - dh).abs() <= err,
                            "{pb:?} s {sg} tp {tp}: closed form {} vs {dh} (bound {err})",
                            sg * d
                        );
                        plateau_goes_on += 1;
                    }
                }
            }
        }
        assert!(
            turn > 2000 && plateau > 200 && goes_on > 1000 && plateau_goes_on > 200,
            "{turn} {plateau} {goes_on} {plateau_goes_on}"
        );
    }

    /// A skipped cell `[a, b]` (the head profile's `g = D − Δp` changes sign across it): `g`
    /// stays at least `far` from zero on a 401-point grid, and the bracketed search that ran
    /// there before ends on a residual at least `far` (one `turn_candidates` drops).
    fn assert_cell_far(
        g: &dyn Fn(Real) -> Real,
        at: impl Fn(Real) -> Point,
        (a, b): (Real, Real),
        (ga, gb): (Real, Real),
        far: Real,
        label: &dyn Fn() -> String,
    ) {
        for i in 0..=400 {
            let x = a + (b - a) * (i as Real) / 400.0;
            assert!(
                g(x).abs() >= far,
                "{} on [{a}, {b}]: g({x}) = {}",
                label(),
                g(x)
            );
        }
        let (x, _, gx) = monotone_root(at, a, b, ga, gb);
        assert!(gx.abs() >= far, "{}: root {x} with residual {gx}", label());
    }

    #[test]
    fn cells_without_a_root_hold_no_candidate() {
        // Wherever `Mirrored::cell_has_no_root` skips a sign change on a piece of unknown
        // direction (the cell around the continue / turn switch), the head profile on a dense
        // grid of the piece stays at least twice the tolerance from Δp, and the bracketed
        // search that ran there before ends on a residual `turn_candidates` drops.
        let mut r = crate::math::SplitMix(61);
        let (mut signs, mut skipped) = (0, 0);
        let (mut plateau_signs, mut plateau_skipped) = (0, 0);
        for i in 0..20_000 {
            let mut pb = PositionProblem::random(&mut r);
            pb.dp *= 0.3;
            if i % 2 == 0 {
                pb.af = pb.af.abs().copysign(pb.a0);
            }
            let l = pb.lim;
            let full = transition(pb.v0, pb.a0, pb.vf, pb.af, l.a_max, l.a_min, l.j_max);
            let far = 2.0 * pb.p_tol;
            for sg in [1.0, -1.0] {
                let Some(((lo, hi), _)) = turn_ranges(&pb, sg) else {
                    continue;
                };
                let m = Mirrored::new(&pb, sg);
                let (x_lo, x_hi) = (sg * lo, sg * hi);
                let mut pts = [0.0; 10];
                let n = if x_hi > x_lo {
                    m.turn_points(x_lo, x_hi, &mut pts)
                } else {
                    0
                };
                let g = |x: Real| pb.head(sg, sg * x, 0.0).0 - pb.dp;
                let mut xa = x_lo;
                for k in 0..=n {
                    if x_hi <= x_lo {
                        break;
                    }
                    let xb = if k == n { x_hi } else { pts[k] };
                    let (a, b) = (xa, xb);
                    xa = xb;
                    let (ga, gb) = (g(a), g(b));
                    if m.direction(a, b) != 0.0 || ga == 0.0 || (ga < 0.0) == (gb < 0.0) {
                        continue;
                    }
                    signs += 1;
                    if !m.cell_has_no_root(a, b, &full, pb.dp, far) {
                        continue;
                    }
                    skipped += 1;
                    let at = |x: Real| -> Point {
                        let (d, t, _, tr) = pb.head(sg, sg * x, 0.0);
                        let noise = Real::EPSILON
                            * ((d - tr.displacement).abs() + tr.displacement.abs() + pb.dp.abs());
                        (
                            d - pb.dp,
                            t,
                            sg * m.turn_slope(Inner::of(&tr, sg), x),
                            noise,
                        )
                    };
                    assert_cell_far(&g, at, (a, b), (ga, gb), far, &|| format!("{pb:?} s {sg}"));
                }
                // The plateau range, split by `plateau_splits`.
                let ((_, _), tp_end) = turn_ranges(&pb, sg).expect("turning range");
                if tp_end <= 0.0 {
                    continue;
                }
                let lim_a = if sg > 0.0 { l.a_max } else { l.a_min };
                let tau = (sg * (lim_a - pb.a0) / l.j_max).max(0.0);
                let (p_tau, v_tau, _) = integrate(0.0, pb.v0, pb.a0, sg * l.j_max, tau);
                let start = (sg * p_tau, sg * v_tau);
                let mut sp = [0.0; 7];
                let ns = plateau_splits(&pb, sg, tp_end, &mut sp);
                let g = |tp: Real| pb.head(sg, lim_a, tp).0 - pb.dp;
                let mut ta = 0.0;
                for k in 0..=ns {
                    let tb = if k == ns { tp_end } else { sp[k] };
                    let (a, b) = (ta, tb);
                    ta = tb;
                    let (ga, gb) = (g(a), g(b));
                    if m.plateau_direction(start.1, a, b) != 0.0
                        || ga == 0.0
                        || (ga < 0.0) == (gb < 0.0)
                    {
                        continue;
                    }
                    plateau_signs += 1;
                    if !m.plateau_cell_has_no_root(start, (a, b), &full, pb.dp, far) {
                        continue;
                    }
                    plateau_skipped += 1;
                    let at = |tp: Real| -> Point {
                        let (d, t, _, tr) = pb.head(sg, lim_a, tp);
                        let v1 = sg * (v_tau + lim_a * tp);
                        let noise = Real::EPSILON
                            * ((d - tr.displacement).abs() + tr.displacement.abs() + pb.dp.abs());
                        (
                            d - pb.dp,
                            t,
                            sg * m.plateau_slope(Inner::of(&tr, sg), v1),
                            noise,
                        )
                    };
                    let label = || format!("{pb:?} s {sg}, plateau time");
                    assert_cell_far(&g, at, (a, b), (ga, gb), far, &label);
                }
            }
        }
        eprintln!("plateau range: {plateau_signs} such sign changes, {plateau_skipped} skipped");
        assert!(plateau_skipped > 50, "{plateau_signs} {plateau_skipped}");
        eprintln!("{signs} sign changes on pieces of unknown direction, {skipped} skipped");
        // Measured: 280 sign changes, 124 skipped (the rest: within the bounds, or a
        // stationary point or the plateau onset near the cell).
        assert!(skipped > 50, "{signs} {skipped}");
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
                let Some((lo, hi)) = turning_range(&pb, sg) else {
                    continue;
                };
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
            let mut all = Vec::new();
            turn_candidates(&pb, false, &mut |c| all.push(c));
            turn_candidates(&pb.reversed(), true, &mut |c| all.push(c));
            for c in &all {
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
}
