//! Step 1's head / tail families: profiles whose acceleration turns without crossing zero
//! (a first jerk segment from `a0` towards zero that turns at `a1` before reaching it, then
//! the time-optimal transition to the target; the tail family is its time reverse).
//!
//! ## Which head profiles are new
//! Mirrored so that the first segment rises (`x = s·a1`, see `Mirrored`), a head profile is
//! the rise `A0 → x` (with a plateau at the limit `L` when `x = L`), then the time-optimal
//! transition from `(v1, x)` to `(Vf, Af)`. That transition either goes on upward (then the
//! whole profile is the whole problem's time-optimal transition, see `Mirrored::goes_on`) or
//! turns: in [`transition`]'s terms it comes down to a trough `−ap` with
//! `ap ≥ |max(−x, −Af)|` (the turn condition `Vf − v1 <` the direct change is `ap² ≥
//! max(−x, −Af)²`), so the trough is at most `0` and at most `min(x, Af)`. For `x > 0` (and
//! so on the plateau at `L > 0`) the trough is below zero whenever `Af > 0`, the only case
//! with such a range: the middle segment crosses zero at some velocity `vp`, the part before
//! it is the time-optimal transition `(v0, a0) → (vp, 0)` (jerk up, optional plateau at `L`,
//! jerk down: that shape is the one [`transition`] picks) and the part after it the
//! time-optimal transition `(vp, 0) → (vf, af)`. The profile is then the zero-cruise peak
//! profile of `vp`, whose root the peak family of `step1.rs` isolates itself. So the head
//! family of sign `s` adds something only for `x ≤ 0`, which needs `A0 = s·a0 < 0`: one
//! range `a1 ∈ [a0, 0]` of the sign `s = −sign(a0)`, without a plateau at the limit; the tail
//! family, by time reversal, one range of the sign `s = sign(af)`. Up to session 7 the range
//! went on to `L` with a plateau range there whenever `s·af > 0`; 96 % of the valid roots
//! found were these duplicates. Checked by `dropped_head_profiles_are_peak_profiles` (`D`
//! and `T` there against [`PositionProblem::eval`] at `vp`, the trough's sign) and
//! `roots_of_the_dropped_ranges_are_peak_candidates` (every sign change of a dense grid
//! there whose root passes `check` has a step-1 candidate of its duration).
//!
//! ## Exact root isolation
//! On `[A0, 0]` the displacement `D(x)` of the head profile is smooth between changes of the
//! inner transition's shape, and on each shape it has a closed form:
//! - the transition *goes on* upward: the profile is that of a later `x`, `D` is constant:
//!   with the first segment the inner transition is the one rising transition from `(V0, A0)`
//!   to `(Vf, Af)`, so `D` and `T` are those of the whole problem's time-optimal transition
//!   (when it rises), which is also the head profile at `a1 = a0` (no first segment);
//! - it *turns* to a trough `−u`, `u = √(x² + c)`: `D = P0(x) + P1(x)·u` with cubic `P0` and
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
//! `every_checked_sign_change_of_the_turn_range_is_a_candidate`). Consecutive pieces of one
//! direction form one run, as in the peak family of `step1.rs`; only run ends are evaluated,
//! by the closed form where its sign is clear of its rounding bound (the head profile
//! otherwise), and each root is found by a bracketed Newton on the closed-form slope
//! (`monotone_root`). No grid, no Brent.
//!
//! What the proof does not cover: the closed-form switch position is rounded, so the cell of
//! relative width `2e-9` around it (where `D` may jump) is searched as one piece; and where the
//! switch condition holds identically (`c = 0` with `x < Af`, the transition exactly at the
//! boundary between going on and turning) the shape is decided by rounding point by point.
//! A sign change across such a cell is searched (bisection down to the jump, about 25 head
//! profiles), and a root that misses `Δp` by twice the tolerance is dropped before `check`.
//! (Session 7's test for cells that provably hold no such root, `cell_has_no_root`, never
//! fired on the range `[A0, 0]`: its jump cells were those of the dropped ranges.)
//!
//! ## Only the optimum wanted
//! With [`PositionProblem::optimum_only`] a family is searched only when one of its profiles
//! could be shorter than the best candidate so far (`turn_families`). Every root of the head
//! family of sign `s` is the whole problem's transition (when `D` of that one is within twice
//! the tolerance of `Δp`: its duration is a lower bound of every candidate's, never skipped)
//! or a turning profile on `[A0, 0]`: there the mirrored acceleration is `≤ 0` up to the last
//! segment, which rises to `Af` and so crosses zero `Af/J` before the end when `Af > 0`. The
//! mirrored velocity falls from `V0` until then and rises to `Vf` after it: it stays `≤ V0`
//! before and `≤ Vf` after, so the mirrored displacement `s·Δp ± tol` is at most
//! `V0·T + (Vf − V0)·max(Af, 0)/J` and at most `T·max(V0, Vf)`; with `Af ≤ 0` the velocity is
//! monotone and also stays `≥ min(V0, Vf)` (`turn_bound`; the tail family in its own mirrored
//! terms). A family whose bound on `T` is at least the best duration (with a relative margin
//! of `1e-9`, far above the rounding of either duration; the tolerance counted twice), or
//! which cannot reach `Δp` at all, holds no candidate that could be the optimum, and the best
//! duration is the same without it (tested by `optimum_only_gives_the_same_best_duration`; up to
//! the rounding of the peak family's own optimum-only search, `step1::extreme_roots`). Nor
//! does a family whose turning profiles of a duration below the best all end beyond `Δp`
//! (`TurnEnvelope`: the same sign facts with the jerk and acceleration limits bound the
//! velocity from above and below over time, and those bounds integrate in closed form);
//! most families that reach the search hold no root at all.
//!
//! ## How often each path runs
//! Counted by `closed_form_run_ends_mostly_need_no_head_profile` on 20 000 problems of each
//! kind (`random`: `PositionProblem::random`; `wide` and `near_degenerate`: drawn like those
//! families of `tests/otg_families.rs`): ranges searched 24 458 (random), 4 862 (wide), 72
//! (near-degenerate); run ends by the closed form / by the head profile 7 991 / 228, 2 396 /
//! 42, 63 / 0; bracketed Newton runs 423, 45, 0; roots dropped before `check` for a residual
//! of at least twice the tolerance (jumps of `D`) 46, 6, 0; roots passed to `check` 377, 39,
//! 0, of which valid 369, 39, 0. None of the valid ones has the duration of another family's
//! candidate; 343 (random) and 35 (wide) are shorter than every other candidate. Session 7,
//! with the dropped ranges: 9 553 roots checked (random), 9 151 valid, 8 782 of them
//! duplicates; 10 145 Newton runs. `turns_add_nothing` skips both families in 7 709 of
//! 19 938 calls (random) and 9 590 of 12 889 (wide). With `optimum_only` the duration bound
//! skips 19 120 of 48 628 families (random), 4 797 of 9 773 (wide) and 99 of 120
//! (near-degenerate), and the velocity envelopes 19 889 (random) and 4 166 (wide) of the rest
//! (`optimum_only_gives_the_same_best_duration`, 40 000 problems each).

use super::profile::integrate;
#[cfg(test)]
use super::roots::brent;
use super::roots::{Point, monotone_root, quadratic_roots};
use super::step1::{Candidate, Family, PositionProblem, Step1, check};
use super::transition::{Transition, goes_up, transition};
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
    dp.abs() - tol >= v0.abs().max(vf.abs()) * s.shortest() * (1.0 + 1e-9)
}

/// The sign `s` of the head family of `pb` (`−sign(a0)`: the first segment runs from `a0`
/// towards zero and turns at `a1 ∈ [a0, 0]`, see the module doc); `None` when `a0 = 0`.
#[inline]
fn turn_sign(pb: &PositionProblem) -> Option<Real> {
    if pb.a0 < 0.0 {
        Some(1.0)
    } else if pb.a0 > 0.0 {
        Some(-1.0)
    } else {
        None
    }
}

/// The head and tail families of `pb` into `s` (`add` is `Step1::add`), each searched only
/// where it can add a candidate: not at all when [`turns_add_nothing`] shows it, and with
/// [`PositionProblem::optimum_only`] not when its duration bound (module doc, "Only the
/// optimum wanted") is at least the best duration so far. Kept out of line, so that a
/// profile shows the families' whole cost in one function.
#[inline(never)]
pub(super) fn turn_families(pb: &PositionProblem, s: &mut Step1, add: fn(&mut Step1, Candidate)) {
    if turns_add_nothing(pb, s) {
        return;
    }
    let l = pb.lim;
    let full = (pb.a0 != 0.0 || pb.optimum_only)
        .then(|| transition(pb.v0, pb.a0, pb.vf, pb.af, l.a_max, l.a_min, l.j_max));
    // With only the optimum wanted: whether the family of sign `sg` cannot beat the best so
    // far (the whole problem's transition far from `Δp`, so that every root is a turning
    // profile, and its bound at least the best duration).
    let cannot_win = |s: &Step1, sg: Real, tail: bool| {
        if !pb.optimum_only {
            return false;
        }
        let far = full.filter(|f| (f.displacement - pb.dp).abs() >= 1.5 * pb.p_tol);
        let t_hi = s.shortest() * (1.0 + 1e-9);
        let skip = far.is_some() && turn_bound(pb, sg, tail) >= t_hi;
        // Else the velocity envelopes of its turning profiles (`Δp` beyond them).
        let missed = !skip && far.is_some_and(|f| turn_range_misses(pb, sg, tail, f, t_hi));
        #[cfg(test)]
        tests::count(|w| {
            w.bound_tests += 1;
            w.bound_skips += usize::from(skip);
            w.envelope_skips += usize::from(missed);
        });
        skip || missed
    };
    if let Some(sg) = turn_sign(pb)
        && !cannot_win(s, sg, false)
    {
        turn_candidates(pb, false, full.as_ref(), &mut |c| add(s, c));
    }
    let rev = pb.reversed();
    if let Some(sg) = turn_sign(&rev)
        && !cannot_win(s, sg, true)
    {
        turn_candidates(&rev, true, None, &mut |c| add(s, c));
    }
}

/// Whether no turning profile of the head family of sign `sg` of `pb` (with `tail`, of the
/// tail family: the head family of the reversed problem) that lasts at most `t_hi` ends within
/// twice the tolerance of `Δp`, shown by its [`TurnEnvelope`] (`full`: the whole problem's
/// time-optimal transition, whose duration bounds every profile's from below). Only the side
/// of `Δp` from `full`'s displacement is tested (`full` is the family's profile at `a1 = a0`
/// when it turns, and then `Δp` cannot lie beyond the family on the other side).
#[inline]
fn turn_range_misses(
    pb: &PositionProblem,
    sg: Real,
    tail: bool,
    full: Transition,
    t_hi: Real,
) -> bool {
    let env = TurnEnvelope::of(pb, sg, tail);
    let (d, tol) = (sg * pb.dp, 2.0 * pb.p_tol);
    if d > sg * full.displacement {
        d > env.upper(t_hi) + tol
    } else {
        d < env.lower(full.duration, t_hi) - tol
    }
}

/// A lower bound of the duration of every turning profile of the head family of sign `sg`
/// of `pb` (with `tail`, of the tail family: the head family of the reversed problem) that
/// ends within twice the tolerance of `Δp`; infinite when none can (module doc, "Only the
/// optimum wanted"). In the family's mirrored terms (start velocity `V0`, target `(Vf, Af)`)
/// the velocity stays `≤ V0` until the acceleration turns up through zero, `Af/J` before the
/// end (never, when `Af ≤ 0`), and `≤ Vf` after it, so `D ≤ V0·T + (Vf − V0)·max(Af, 0)/J`
/// and `D ≤ max(V0, Vf)·T`; with `Af ≤ 0` it also stays `≥ min(V0, Vf)`.
#[inline]
fn turn_bound(pb: &PositionProblem, sg: Real, tail: bool) -> Real {
    let tol = 2.0 * pb.p_tol;
    let (v0, vf, af) = if tail {
        (sg * pb.vf, sg * pb.v0, -sg * pb.a0)
    } else {
        (sg * pb.v0, sg * pb.vf, sg * pb.af)
    };
    let d = sg * pb.dp;
    if d > tol {
        // `V0·T ≥ r` and `max(V0, Vf)·T ≥ d − tol`.
        let r = d - tol - (vf - v0) * (af.max(0.0) / pb.lim.j_max);
        let hi = v0.max(vf);
        if (r > 0.0 && v0 <= 0.0) || hi <= 0.0 {
            return Real::INFINITY;
        }
        let by_start = if r > 0.0 { r / v0 } else { 0.0 };
        by_start.max((d - tol) / hi)
    } else if d < -tol && af <= 0.0 {
        let lo = v0.min(vf);
        if lo >= 0.0 {
            Real::INFINITY
        } else {
            (d + tol) / lo
        }
    } else {
        0.0
    }
}

/// The velocity envelopes of the turning profiles of one head family, in its mirrored terms
/// (start `(V0, A0 < 0)`, target `(Vf, Af)`, jerk `J`, far limit `M`): bounds of the
/// displacement of every turning profile of a duration in a given range.
///
/// The acceleration of a turning profile stays `≤ 0` until `ρ = max(Af, 0)/J` before the end
/// (module doc, "Only the optimum wanted"), where it is `Ae = min(Af, 0)` and the velocity is
/// `vz = Vf − max(Af, 0)²/(2J)` (the last segment rises at `J` through zero), and the last
/// `ρ` moves exactly `vz·ρ + J·ρ³/6`. Before that, on `[0, T − ρ]`, the velocity falls, and
/// the jerk and acceleration limits bound it:
/// - from above by `S(t)` (the acceleration is at most `min(A0 + J·t, 0)`: `V0 + A0·t +
///   J·t²/2` up to `τ0 = −A0/J`, then `Vc = V0 − A0²/(2J)`) and by `E(T − ρ − t)` (back from
///   `T − ρ` it is at least `max(Ae − J·r, −M)`: `E(r) = vz − Ae·r + J·r²/2` up to
///   `r = (M + Ae)/J`, then rising at `M`). The integral of the positive part of `min(S, E)`
///   does not fall as `T` grows (`E` rises with `r`) and is at most that of `S` up to any
///   split point and of `E` after it (split where `E` reaches `Vc`);
/// - from below by `max(Sl(t), vz)` (the acceleration is at least `max(A0 − J·t, −M)`:
///   `Sl(t) = V0 + A0·t − J·t²/2` until the limit, then falling at `M`; `vz` because the
///   velocity falls to it), whose integral (split exactly where `Sl` reaches `vz`) grows with
///   `T` at the rate `max(Sl, vz)` at `T − ρ`: it does not fall when `vz ≥ 0`, and is concave
///   otherwise (its least value on a range of durations is at an end).
///
/// `turn_envelopes_bound_the_displacement` checks both bounds on sampled turning profiles.
#[derive(Clone, Copy, Debug)]
struct TurnEnvelope {
    v0: Real,
    a0: Real,
    vf: Real,
    j: Real,
    m: Real,
    inv_j: Real,
    /// `ρ`, `Ae`, `vz` and the displacement of the last `ρ`.
    rho: Real,
    ae: Real,
    vz: Real,
    last: Real,
}

/// `∫₀ᵗ` of a velocity that starts at `v` with acceleration `a` and jerk `jk`.
#[inline]
fn cubic_integral(t: Real, v: Real, a: Real, jk: Real) -> Real {
    t * (v + t * (0.5 * a + jk * t * (1.0 / 6.0)))
}

impl TurnEnvelope {
    /// The head family of sign `sg` of `pb` (with `tail`, of the tail family: the head family
    /// of the reversed problem, mirrored here without building it).
    #[inline]
    fn of(pb: &PositionProblem, sg: Real, tail: bool) -> Self {
        let l = &pb.lim;
        // The far limit `M` of the family's mirrored terms: for the tail family that of the
        // reversed problem (limits `−a_min`, `−a_max`), as in [`Mirrored::new`].
        let (upper, lower) = if tail {
            (-l.a_min, -l.a_max)
        } else {
            (l.a_max, l.a_min)
        };
        let m = if sg > 0.0 { -lower } else { upper };
        let (v0, a0, vf, af) = if tail {
            (sg * pb.vf, -sg * pb.af, sg * pb.v0, -sg * pb.a0)
        } else {
            (sg * pb.v0, sg * pb.a0, sg * pb.vf, sg * pb.af)
        };
        Self::new(v0, a0, vf, af, l.j_max, m)
    }

    /// The head family of the mirrored start `(v0, a0 < 0)`, target `(vf, af)`, jerk `j` and
    /// far limit `m`.
    #[inline]
    fn new(v0: Real, a0: Real, vf: Real, af: Real, j: Real, m: Real) -> Self {
        let inv_j = 1.0 / j;
        let rise = af.max(0.0);
        let rho = rise * inv_j;
        let vz = vf - 0.5 * rise * rho;
        Self {
            v0,
            a0,
            vf,
            j,
            m,
            inv_j,
            rho,
            ae: af.min(0.0),
            vz,
            last: rho * (vz + j * rho * rho * (1.0 / 6.0)),
        }
    }

    /// A bound of the rounding of either bound at duration `t`: every term is at most
    /// `T·(|V0| + |Vf| + (|A0| + M)·T)`.
    #[inline]
    fn margin(&self, t: Real) -> Real {
        1e-12 * t * (self.v0.abs() + self.vf.abs() + (self.a0.abs() + self.m) * t)
    }

    /// A lower bound of the displacement of every turning profile of a duration in
    /// `[t_lo, t_hi]` (`t_lo`: the whole problem's time-optimal transition, a lower bound of
    /// every profile's; `−∞` where not shown).
    fn lower(&self, t_lo: Real, t_hi: Real) -> Real {
        let (v0, a0, j, m, vz) = (self.v0, self.a0, self.j, self.m, self.vz);
        // `Sl` is quadratic up to `tm`, where the acceleration reaches `−M`, then linear.
        let tm = (m + a0).max(0.0) * self.inv_j;
        let sl_tm = v0 + tm * (a0 - 0.5 * j * tm);
        let cross = if sl_tm <= vz {
            (a0 + (a0 * a0 + 2.0 * j * (v0 - vz)).max(0.0).sqrt()) * self.inv_j
        } else {
            tm + (sl_tm - vz) / m
        };
        let at = |t: Real| {
            let len = (t - self.rho).max(0.0);
            let tc = cross.clamp(0.0, len);
            let head = if tc <= tm {
                cubic_integral(tc, v0, a0, -j)
            } else {
                cubic_integral(tm, v0, a0, -j) + (tc - tm) * (sl_tm - 0.5 * m * (tc - tm))
            };
            head + vz * (len - tc) + self.last - self.margin(t)
        };
        // Every turning profile lasts at least its last segment.
        let t_lo = t_lo.max(self.rho);
        if vz >= 0.0 {
            at(t_lo)
        } else if t_hi.is_finite() {
            at(t_lo).min(at(t_hi.max(t_lo)))
        } else {
            Real::NEG_INFINITY
        }
    }

    /// An upper bound of the displacement of every turning profile of a duration at most
    /// `t_hi` (`+∞` where not shown).
    fn upper(&self, t_hi: Real) -> Real {
        if !t_hi.is_finite() {
            return Real::INFINITY;
        }
        let (v0, a0, j, m, vz, ae) = (self.v0, self.a0, self.j, self.m, self.vz, self.ae);
        let inv_j = self.inv_j;
        let tau0 = -a0 * inv_j;
        let vc = v0 + 0.5 * a0 * tau0;
        let rm = (m + ae).max(0.0) * inv_j;
        let e_rm = vz + rm * (0.5 * j * rm - ae);
        let len = (t_hi - self.rho).max(0.0);
        // Where `S` falls below zero (only before `τ0`) and, back from `T − ρ`, `E` rises
        // above it: the positive part lies between.
        let s_zero = if vc >= 0.0 {
            len
        } else if v0 <= 0.0 {
            0.0
        } else {
            (-a0 - (a0 * a0 - 2.0 * j * v0).max(0.0).sqrt()) * inv_j
        };
        let e_zero = if vz >= 0.0 {
            0.0
        } else if e_rm >= 0.0 {
            (ae + (ae * ae - 2.0 * j * vz).max(0.0).sqrt()) * inv_j
        } else {
            rm - e_rm / m
        };
        let positive = s_zero.min(len - e_zero).max(0.0);
        // The split: where `E` reaches `Vc` (nowhere above `vz`: all `S`).
        let r_split = if vc <= vz {
            0.0
        } else if e_rm >= vc {
            (ae + (ae * ae + 2.0 * j * (vc - vz)).max(0.0).sqrt()) * inv_j
        } else {
            rm + (vc - e_rm) / m
        };
        let ts = (len - r_split).clamp(0.0, positive);
        let start = if ts <= tau0 {
            cubic_integral(ts, v0, a0, j)
        } else {
            cubic_integral(tau0, v0, a0, j) + vc * (ts - tau0)
        };
        let int_e = |r: Real| {
            if r <= rm {
                cubic_integral(r, vz, -ae, j)
            } else {
                cubic_integral(rm, vz, -ae, j) + (r - rm) * (e_rm + 0.5 * m * (r - rm))
            }
        };
        start + int_e(len - ts) - int_e(len - positive) + self.last + self.margin(t_hi)
    }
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
    /// case split of [`transition`] ([`goes_up`]): it goes on when `Vf − v1` exceeds the
    /// direct change `(x + Af)·|Af − x|/(2J)` (`v1 = V0 + (x² − A0²)/(2J)`; at equality when
    /// `x + Af ≥ 0`), and else turns, with a plateau when its peak `u = √(x² + c)` exceeds `M`.
    #[inline]
    fn shape_at(&self, x: Real) -> Inner {
        let v1 = self.v0 + (x * x - self.a0 * self.a0) / (2.0 * self.jm);
        let direct = (x + self.af) * 0.5 * (self.af - x).abs() / self.jm;
        if goes_up(self.vf - v1, direct, x + self.af) {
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
/// monotone pieces, each passed to `add` as `(x, T, g)`.
///
/// As in step 1's peak family: consecutive pieces of one direction (`direction(xa, xb)`:
/// `±1`, [`FLAT`] joins either, `0` unknown) form one run with at most one root, and only the
/// ends of the runs are evaluated (`value`: `(g, T)`). A run on which `g` moves away from zero
/// (or stays) holds no root and keeps the sign, so its right end is evaluated only when a
/// later run needs it for a bracket. Each run with a sign change holds exactly one root, found
/// by [`monotone_root`] (`point`: `g` with its slope). The left end's root (`g_lo = 0`) is the caller's.
#[allow(clippy::too_many_arguments)]
fn monotone_runs(
    (x_lo, x_hi): (Real, Real),
    pts: &[Real],
    g_lo: Real,
    direction: impl Fn(Real, Real) -> Real,
    value: impl Fn(Real) -> (Real, Real),
    point: impl Fn(Real) -> Point,
    mut add: impl FnMut(Real, Real, Real),
) {
    // The left end of the next run: `(x, g or NaN when not evaluated, sign of g)`.
    let mut at = (x_lo, g_lo, sign_of(g_lo));
    let mut step = |at: &mut (Real, Real, Real), xb: Real, dir: Real| {
        let (xa, ga, sa) = *at;
        if dir == FLAT || sa * dir > 0.0 {
            *at = (xb, Real::NAN, sa);
            return;
        }
        let (gb, tb) = value(xb);
        if gb == 0.0 {
            add(xb, tb, gb);
        } else if sa * gb < 0.0 {
            let ga = if ga.is_nan() { value(xa).0 } else { ga };
            if ga != 0.0 && (ga < 0.0) != (gb < 0.0) {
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
}

/// `D − Δp` from a closed form `(s·D, its rounding bound)` of the mirrored problem (`s = sf`),
/// when its sign is clear of that bound; `None` sends the caller to the head profile.
fn clear_of_rounding(closed: Option<(Real, Real)>, sf: Real, dp: Real) -> Option<Real> {
    let (d, err) = closed?;
    let g = sf * d - dp;
    (g.abs() > err + 4.0 * Real::EPSILON * dp.abs()).then_some(g)
}

/// Head-family candidates of `pb` (or, with `tail`, of the reversed problem, stored as tail
/// candidates of the original), each root isolated exactly; `full` is the time-optimal
/// transition `(v0, a0) → (vf, af)` of `pb` when the caller has it.
///
/// The turning acceleration `a1 ∈ [a0, 0]` (the one range of the family, see the module doc)
/// is split into monotone pieces of `D` in closed form ([`Mirrored::turn_points`]: the
/// changes of the inner transition's shape and the stationary points of `D` on each shape,
/// roots of quadratics). `D` is evaluated at the ends of the runs of pieces only, and every
/// run with a sign change of `D − Δp` holds exactly one root, found by one bracketed Newton
/// on the closed-form slope ([`monotone_root`]). The one gap in the proof is the continue /
/// turn switch, whose closed-form position is rounded: the cell of relative width `2e-9`
/// around it holds the jump of `D` and is searched as one piece. Each root is tested against
/// its closed-form residual before `check`.
#[inline(never)]
pub(super) fn turn_candidates<F: FnMut(Candidate)>(
    pb: &PositionProblem,
    tail: bool,
    full: Option<&Transition>,
    out: &mut F,
) {
    let Some(sf) = turn_sign(pb) else {
        return;
    };
    let l = pb.lim;
    let s: i8 = if sf > 0.0 { 1 } else { -1 };
    let orig = if tail { pb.reversed() } else { *pb };
    let fam = if tail {
        Family::Tail(s)
    } else {
        Family::Head(s)
    };
    // The time-optimal transition of the whole problem: the head profile at `a1 = a0`, and
    // wherever the inner transition goes on (see [`Mirrored::goes_on`]).
    let full = match full {
        Some(f) => *f,
        None => transition(pb.v0, pb.a0, pb.vf, pb.af, l.a_max, l.a_min, l.j_max),
    };
    #[cfg(test)]
    tests::count(|w| {
        w.calls += 1;
        w.ranges += 1;
    });
    let mirrored = Mirrored::new(pb, sf);
    // A root `a1` with its duration and residual.
    let mut add = |a1: Real, t: Real, g: Real| {
        // Closed-form end test first: `D` is the profile's end position up to rounding far
        // below the tolerance, so a root that misses `Δp` by twice the tolerance (a sign
        // change across a jump of `D`) fails `check` anyway; skip the Profile.
        if g.is_nan() || g.abs() >= 2.0 * pb.p_tol {
            #[cfg(test)]
            tests::count(|w| w.far_roots += 1);
            return;
        }
        let c = Candidate {
            family: fam,
            vp: a1,
            tc: 0.0,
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
    // `(g, T, dg/dx, rounding)` at the mirrored turning acceleration `x`.
    let at_turn = |x: Real| -> Point {
        let (d, t, _, tr) = pb.head(sf, sf * x, 0.0);
        let slope = sf * mirrored.turn_slope(Inner::of(&tr, sf), x);
        let noise =
            Real::EPSILON * ((d - tr.displacement).abs() + tr.displacement.abs() + pb.dp.abs());
        (d - pb.dp, t, slope, noise)
    };
    let (x_lo, x_hi) = (sf * pb.a0, 0.0);
    let mut pts = [0.0; 10];
    let n = mirrored.turn_points(x_lo, x_hi, &mut pts);
    // `(D − Δp, T)` at a run end: the closed form where its sign is clear of its rounding
    // (then `T` is not needed: NaN), else the head profile.
    let value = |x: Real| {
        if let Some(g) = clear_of_rounding(mirrored.turn_displacement(x, &full), sf, pb.dp) {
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
        add(pb.a0, t_lo, g_lo);
    }
    monotone_runs(
        (x_lo, x_hi),
        &pts[..n],
        g_lo,
        |xa, xb| mirrored.direction(xa, xb),
        value,
        at_turn,
        |x, t, g| add(sf * x, t, g),
    );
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
        /// Ranges searched (one per call).
        pub ranges: usize,
        /// Bracketed Newton runs (sign changes).
        pub newton: usize,
        /// Families tested against the duration bound (`optimum_only`).
        pub bound_tests: usize,
        /// Families the duration bound skipped.
        pub bound_skips: usize,
        /// Families the velocity envelopes skipped (`turn_range_misses`).
        pub envelope_skips: usize,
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

    /// The turning range `(lo, hi) = (a0, 0)` of the head family of sign `sg`, if it has one.
    fn turning_range(pb: &PositionProblem, sg: Real) -> Option<(Real, Real)> {
        (turn_sign(pb) == Some(sg)).then_some((pb.a0, 0.0))
    }

    /// The ranges of the head family of sign `sg` (needs `sg·af > 0`) dropped as zero-cruise
    /// peak profiles (module doc): the turning acceleration from `max(sg·a0, 0)` (mirrored)
    /// to the limit, and the plateau time at the limit up to where the velocity would leave
    /// its limit (`tp_end`, not positive: none), as searched up to session 7.
    fn dropped_ranges(pb: &PositionProblem, sg: Real) -> Option<((Real, Real), Real)> {
        if sg * pb.af <= 0.0 {
            return None;
        }
        let l = &pb.lim;
        let lim_a = if sg > 0.0 { l.a_max } else { l.a_min };
        let tau = (sg * (lim_a - pb.a0) / l.j_max).max(0.0);
        let (_, v1, _) = integrate(0.0, pb.v0, pb.a0, sg * l.j_max, tau);
        let v_lim = if sg > 0.0 { l.v_max } else { l.v_min };
        let tp_end = (v_lim - lim_a * lim_a.abs() / (2.0 * l.j_max) - v1) / lim_a;
        Some(((sg * (sg * pb.a0).max(0.0), lim_a), tp_end))
    }

    /// Problem `i` of one of the path-count kinds: `random` (`PositionProblem::random` with a
    /// third of them scaled to near rest), `wide` or `near_degenerate` ([`family_like`]).
    fn problem_of_kind(kind: &str, i: usize, r: &mut crate::math::SplitMix) -> PositionProblem {
        match kind {
            "random" => {
                let mut pb = PositionProblem::random(r);
                pb.dp *= 0.3;
                if i.is_multiple_of(3) {
                    for x in [&mut pb.v0, &mut pb.a0, &mut pb.vf, &mut pb.af, &mut pb.dp] {
                        *x *= 1e-6;
                    }
                }
                pb
            }
            "wide" => family_like(r, false),
            _ => family_like(r, true),
        }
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
        // rounding bound), and what happens to the roots: random problems (a third of them near rest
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
                let pb = problem_of_kind(kind, i, &mut r);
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
                assert!(ends > cases / 10 && w.valid > 0, "{kind}: {w:?}");
            }
        }
    }

    /// For the head family of the problem and of its reverse (the tail family): the sign
    /// changes of D − Δp on a dense grid of parameter range `range` (0: the turning range
    /// searched, `a1 ∈ [a0, 0]`; 1 and 2: the turning acceleration and the plateau time of
    /// [`dropped_ranges`]), those whose root passes `check`, and those of the latter without
    /// a candidate (range 0: of that family in their grid cell; 1 and 2: of any family with
    /// its duration, to 1e-9) (the first few printed).
    fn dense_turn_misses(range: usize) -> (usize, usize, usize) {
        let mut r = crate::math::SplitMix(17);
        let (mut changes, mut kept, mut missed) = (0, 0, 0);
        for _ in 0..5000 {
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
                    // The grid's parameter `x` on `[a, b]`: the turning acceleration, or the
                    // plateau time at the limit `plateau_at`.
                    let (a, b, plateau_at) = match range {
                        0 => {
                            let Some((lo, hi)) = turning_range(&q, sf) else {
                                continue;
                            };
                            (lo, hi, None)
                        }
                        1 => {
                            let Some(((lo, hi), _)) = dropped_ranges(&q, sf) else {
                                continue;
                            };
                            if (hi - lo) * sf <= 0.0 {
                                continue;
                            }
                            (lo, hi, None)
                        }
                        _ => {
                            let Some(((_, hi), tp_end)) = dropped_ranges(&q, sf) else {
                                continue;
                            };
                            if tp_end <= 0.0 {
                                continue;
                            }
                            (0.0, tp_end, Some(hi))
                        }
                    };
                    let at = |x: Real| plateau_at.map_or((x, 0.0), |lim_a| (lim_a, x));
                    let m = 1000;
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
                                let same_duration = |o: &Candidate| {
                                    (o.duration - c.duration).abs() <= 1e-9 * (1.0 + c.duration)
                                };
                                let hit = s.candidates[..s.count].iter().any(|o| {
                                    if range != 0 {
                                        return same_duration(o);
                                    }
                                    o.family == fam
                                        && o.tc == 0.0
                                        && o.vp >= ca - 1e-12 * (1.0 + ca.abs())
                                        && o.vp <= cb + 1e-12 * (1.0 + cb.abs())
                                });
                                // Skipped families: a duplicate of a candidate's profile
                                // (see `turns_add_nothing`) or, at rest, no shorter than
                                // the best.
                                let skipped_dup = turns_add_nothing(&pb, &s)
                                    && s.candidates[..s.count].iter().any(|o| {
                                        same_duration(o)
                                            || (pb.vf == 0.0
                                                && pb.af == 0.0
                                                && c.duration >= s.t_min())
                                    });
                                if !hit && !skipped_dup {
                                    missed += 1;
                                    if missed < 4 {
                                        eprintln!("{pb:?} {fam:?} range {range}: root {x} missed");
                                    }
                                }
                            }
                        }
                        prev = gi;
                    }
                }
            }
        }
        (changes, kept, missed)
    }

    #[test]
    fn closed_form_turn_slopes_match_the_partials() {
        // The closed-form slopes of `Mirrored` (by the shape of the evaluated transition)
        // against the transition's partials, on the turning ranges of random problems.
        let mut r = crate::math::SplitMix(41);
        let mut turn = 0;
        for _ in 0..3000 {
            let pb = PositionProblem::random(&mut r);
            for sg in [1.0, -1.0] {
                let Some((lo, hi)) = turning_range(&pb, sg) else {
                    continue;
                };
                let m = Mirrored::new(&pb, sg);
                for f in [0.07, 0.29, 0.53, 0.71, 0.97] {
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
            }
        }
        assert!(turn > 2000, "{turn}");
    }

    #[test]
    fn turn_points_split_the_turning_range_into_monotone_pieces() {
        // Between consecutive points of `turn_points`, the slope from the transition's
        // partials keeps one sign on a dense grid (slopes within rounding of zero skipped).
        let mut r = crate::math::SplitMix(43);
        let mut pieces = 0;
        for _ in 0..3000 {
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
        for _ in 0..16000 {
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
        // The closed-form D of `Mirrored::turn_displacement` against `PositionProblem::head` (integrated segments),
        // within its stated rounding bound, on random turning ranges: every shape of the
        // inner transition (going on: `D` is that of the whole problem's transition).
        let mut r = crate::math::SplitMix(53);
        let (mut turn, mut plateau, mut goes_on) = (0, 0, 0);
        for _ in 0..4000 {
            let pb = PositionProblem::random(&mut r);
            let l = pb.lim;
            let full = transition(pb.v0, pb.a0, pb.vf, pb.af, l.a_max, l.a_min, l.j_max);
            for sg in [1.0, -1.0] {
                let Some((lo, hi)) = turning_range(&pb, sg) else {
                    continue;
                };
                let m = Mirrored::new(&pb, sg);
                for f in [0.0, 0.11, 0.37, 0.5, 0.83, 1.0] {
                    let a1 = lo + f * (hi - lo);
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
            }
        }
        eprintln!("turn {turn}, plateau {plateau}, goes on {goes_on}");
        assert!(
            turn > 2000 && plateau > 200 && goes_on > 1000,
            "{turn} {plateau} {goes_on}"
        );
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
    fn roots_of_the_dropped_ranges_are_peak_candidates() {
        // The ranges searched up to session 7 and dropped (module doc): every sign change of
        // D − Δp on a dense grid whose root passes `check` has a step-1 candidate of its
        // duration (the peak family's root of the same profile).
        for range in [1, 2] {
            let (changes, kept, missed) = dense_turn_misses(range);
            eprintln!("dropped range {range}: {changes} sign changes, {kept} valid roots");
            assert!(changes > 100 && kept > 50, "{changes} {kept}");
            assert_eq!(missed, 0, "{missed} of {kept} checked roots missed");
        }
    }

    #[test]
    fn dropped_head_profiles_are_peak_profiles() {
        // On the dropped ranges (module doc) every head profile whose inner transition turns
        // has its trough below zero, and its `D` and `T` are those of the peak family at the
        // velocity `vp` where the middle segment crosses zero ([`PositionProblem::eval`]).
        // Points within 1e-3 of `a1 = 0` are left out: there the peak family's half 1 has a
        // vanishing peak acceleration, whose square root amplifies its rounding to 1e-9.
        let mut r = crate::math::SplitMix(71);
        let (mut turn, mut worst) = (0, 0.0 as Real);
        for _ in 0..20_000 {
            let pb = PositionProblem::random(&mut r);
            let l = pb.lim;
            for sg in [1.0, -1.0] {
                let Some(((lo, hi), tp_end)) = dropped_ranges(&pb, sg) else {
                    continue;
                };
                let mut params = [(0.0, 0.0); 14];
                for (k, f) in [1e-3, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0].into_iter().enumerate() {
                    params[2 * k] = (lo + f * (hi - lo), 0.0);
                    params[2 * k + 1] = (hi, f * tp_end.max(0.0));
                }
                for (a1, tp) in params {
                    if (a1 - lo) * sg < 0.0 {
                        continue;
                    }
                    let (d, t, tau, tr) = pb.head(sg, a1, tp);
                    if Inner::of(&tr, sg) == Inner::Continue {
                        continue;
                    }
                    turn += 1;
                    let trough = a1 + tr.j[0] * tr.t[0];
                    let (_, v1, _) = integrate(0.0, pb.v0, pb.a0, sg * l.j_max, tau);
                    let vp = v1 + a1 * tp + a1 * a1.abs() / (2.0 * l.j_max);
                    let (d_peak, t_peak) = pb.eval(vp);
                    let err = (d_peak - d).abs().max((t_peak - t).abs()) / (1.0 + d.abs() + t);
                    worst = worst.max(err);
                    assert!(
                        sg * trough < 0.0 && err <= 1e-10,
                        "{pb:?} s {sg} a1 {a1} tp {tp}: trough {trough}, D {d} / {d_peak}, \
                         T {t} / {t_peak}"
                    );
                }
            }
        }
        eprintln!("{turn} turning profiles, worst relative mismatch {worst:e}");
        assert!(turn > 50_000, "{turn}");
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
            turn_candidates(&pb, false, None, &mut |c| all.push(c));
            turn_candidates(&pb.reversed(), true, None, &mut |c| all.push(c));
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

    #[test]
    fn optimum_only_gives_the_same_best_duration() {
        // With `optimum_only` the duration bound may skip a family (`turn_families`): the
        // best duration is that without it, over random problems (a third near rest at the
        // target) and problems drawn like the `wide` and `near_degenerate` families;
        // `OTG_SERVO_TURN_CASES` of each kind (default 40 000). Equal to the rounding only
        // (1e-12 relative each, 1e-14 in at least 99.9 %): the flag also has the peak family
        // search its extreme roots from other brackets (`step1::extreme_roots`: the monotone
        // ranges beyond the turning velocities, the negated problem), whose Newton reaches them
        // from elsewhere (bit for bit on 38 438, 39 714 and 39 981 of the 40 000 of each kind,
        // all within 4.4e-15). A skipped family that held the optimum would differ by far more.
        let cases: usize = std::env::var("OTG_SERVO_TURN_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(40_000);
        let mut r = crate::math::SplitMix(79);
        for kind in ["random", "wide", "near_degenerate"] {
            let (mut solved, mut tests, mut skips, mut identical) = (0, 0, 0, 0);
            let mut close = 0;
            let mut envelope_skips = 0;
            for i in 0..cases {
                let mut pb = problem_of_kind(kind, i, &mut r);
                let all = step1(&pb);
                pb.optimum_only = true;
                WORK.with(|c| c.set(TurnWork::default()));
                let only = step1(&pb);
                let w = WORK.with(|c| c.get());
                (tests, skips) = (tests + w.bound_tests, skips + w.bound_skips);
                envelope_skips += w.envelope_skips;
                match (all, only) {
                    (Some(a), Some(b)) => {
                        solved += 1;
                        identical += usize::from(a.t_min() == b.t_min());
                        close += usize::from((a.t_min() - b.t_min()).abs() <= 1e-14 * a.t_min());
                        assert!(
                            (a.t_min() - b.t_min()).abs() <= 1e-12 * a.t_min(),
                            "{pb:?}: {} without the flag, {} with it",
                            a.t_min(),
                            b.t_min()
                        );
                    }
                    (a, b) => assert!(a.is_none() && b.is_none(), "{pb:?}"),
                }
            }
            eprintln!(
                "{kind}: {solved} solved; the bound skipped {skips} of {tests} families, the \
                 envelopes {envelope_skips}; {identical} bit for bit, {close} within 1e-14"
            );
            assert!(solved * 10 >= cases * 9, "{kind}: {solved}");
            assert!(close * 1000 >= solved * 999, "{kind}: {close} of {solved}");
            if kind != "near_degenerate" {
                assert!(
                    skips * 4 >= tests && tests > cases / 10,
                    "{kind}: {skips} {tests}"
                );
                // The envelopes skip a good share of what the duration bound leaves.
                assert!(
                    envelope_skips * 5 >= tests - skips,
                    "{kind}: {envelope_skips} of {}",
                    tests - skips
                );
            }
        }
    }

    #[test]
    fn turn_envelopes_bound_the_displacement() {
        // Every turning profile of either family (sampled on its range `[A0, 0]`, mirrored)
        // lasts at least the whole problem's time-optimal transition, and its displacement
        // lies within the envelopes for every duration range that holds its own: `lower` from
        // `t_full` to any longer end, `upper` at any longer end (which tests the growth and
        // concavity arguments, not only the pointwise bounds). A profile counts as turning
        // when its inner transition first lowers the (mirrored) acceleration.
        let mut r = crate::math::SplitMix(83);
        let (mut checked, mut near) = (0usize, 0usize);
        for i in 0..12_000 {
            let kind = if i % 2 == 0 { "random" } else { "wide" };
            let pb = problem_of_kind(kind, i, &mut r);
            let l = pb.lim;
            let full = transition(pb.v0, pb.a0, pb.vf, pb.af, l.a_max, l.a_min, l.j_max);
            for tail in [false, true] {
                // Sampled on the (reversed) problem itself, bounded by the envelope that
                // `turn_range_misses` builds from `pb`.
                let q = if tail { pb.reversed() } else { pb };
                let Some(sg) = turn_sign(&q) else { continue };
                let env = TurnEnvelope::of(&pb, sg, tail);
                for k in 0..=40 {
                    let x = sg * q.a0 * (1.0 - k as Real / 40.0);
                    let (d, t, _, tr) = q.head(sg, sg * x, 0.0);
                    let first = (0..3).find(|&i| tr.t[i] > 0.0);
                    if !first.is_some_and(|i| sg * tr.j[i] < 0.0) {
                        continue;
                    }
                    let (dm, scale) = (sg * d, 1e-9 * (1.0 + d.abs() + t));
                    assert!(
                        t >= full.duration - scale,
                        "{q:?} at {x}: {t} < {}",
                        full.duration
                    );
                    for stretch in [1.0, 1.0 + 1e-3, 1.3, 3.0] {
                        let t_hi = t * stretch;
                        let (lo, hi) = (env.lower(full.duration, t_hi), env.upper(t_hi));
                        assert!(
                            lo <= dm + scale && dm <= hi + scale,
                            "{q:?} at {x} (T = {t}, up to {t_hi}): {lo} <= {dm} <= {hi}"
                        );
                        near += usize::from(
                            stretch == 1.0 && (hi - dm).min(dm - lo) < 1e-3 * (1.0 + dm.abs()),
                        );
                    }
                    checked += 1;
                }
            }
        }
        eprintln!("turn envelopes: {checked} turning profiles, {near} within 0.1 % of a bound");
        assert!(checked > 50_000 && near > 100, "{checked} {near}");
    }
}
