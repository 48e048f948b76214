//! Step 2 (position interface): a profile of one DOF with a prescribed duration `T ≥ t_min`.
//!
//! Same family as step 1 with a cruise at any velocity `vc ∈ [v_min, v_max]`: the halves take
//! `T(vc)`, the cruise `T − T(vc) ≥ 0`, and the displacement
//! `f(vc) = D(vc) + vc (T − T(vc))` must equal `Δp`. The set where `T(vc) ≤ T` is seeded with
//! the step-1 candidates not longer than `T`; its boundaries (roots of `T(vc) − T`) and the
//! roots of `f − Δp` between sign changes on a small grid are found by bracketed Newton on
//! closed-form slopes (`step2_newton`; bounded Brent as its fallback).
//! Among the roots, the one nearest to the time-optimal peak velocity is taken.
//!
//! The synchronization loop asks step 2 only for durations outside the DOF's known blocked
//! gaps (`blocked.rs`: the closed-form bound of `step2_bound` once per gap, and a failure here
//! blocks the rest of its gap), because a failing step 2 is the slow path (grid, head / tail
//! with edge bisection, alternating). The searches keep their fixed grids and iteration caps.

use super::calculator::CalculationWork;
use super::profile::integrate;
use super::roots::brent;
use super::roots::golden_min;
use super::step1::{Candidate, Family, PositionProblem, Step1, check};
use super::step2_newton::{Halves, cruise_point, newton_root};
use crate::Real;

/// Share of the position tolerance within which [`step2_with`]'s root finders stop.
const F_TOL: Real = 1e-3;

/// Interior samples of every piece between breakpoints.
const PIECE_SAMPLES: [Real; 3] = [0.25, 0.5, 0.75];

/// Largest number of grid points.
const MAX_POINTS: usize = 8 + 7 * 3 + super::step1::MAX_CANDIDATES;

/// A profile of duration `t` (without brake) for one DOF, checked by [`check`]; `None` when
/// none was found.
#[cfg(test)]
pub(crate) fn step2(
    pb: &PositionProblem,
    s1: &Step1,
    t: Real,
    work: &mut CalculationWork,
) -> Option<Candidate> {
    step2_with(pb, s1, t, work, |c, _| check(pb, c))
}

/// A profile of duration `t` (without brake) for one DOF that `accept` takes; `None` when none
/// was found. `accept` gets the candidate and, for a peak-family root, its halves as already
/// evaluated; it is the only validation of a profile found by a search: the calculator
/// builds the real profile (brake part first) there and keeps it if it ends at the target
/// within the limits, so that no profile is built twice; a rejected one lets the search go on.
pub(crate) fn step2_with(
    pb: &PositionProblem,
    s1: &Step1,
    t: Real,
    work: &mut CalculationWork,
    mut accept: impl FnMut(&Candidate, Option<&Halves>) -> bool,
) -> Option<Candidate> {
    work.step2 += 1;
    if let Some(c) = step1_answer(s1, t) {
        return accept(&c, None).then_some(c);
    }
    // Near-degenerate: the snapped profile, held until `t`, if still within the tolerances.
    let best_c = s1.candidates[s1.best];
    if best_c.family == Family::Snap {
        let c = Candidate {
            tc: (t - best_c.duration).max(0.0),
            duration: t,
            ..best_c
        };
        if accept(&c, None) {
            return Some(c);
        }
    }
    // The synchronization loop has already tried the closed-form bound ([`shown_infeasible`])
    // on this duration: what follows is the search.
    let dp = pb.dp;
    let f = |x: Real| {
        let (d, tt) = pb.eval(x);
        (d + x * (t - tt) - dp, tt - t)
    };
    // The roots of both by bracketed Newton on the closed-form slopes (`step2_newton`). A
    // point within `F_TOL · p_tol` of the target counts as a root of the displacement (no
    // refining of `vc` to the last ulp; the profile's end velocity and acceleration do not
    // depend on `vc`'s last digits); the boundary of the feasible set to the rounding of `T`.
    let ftol = F_TOL * pb.p_tol;
    let htol = 8.0 * Real::EPSILON * (1.0 + t);
    let gf = |x: Real| {
        let c = cruise_point(pb, t, x);
        (c.f, c.df, c.halves)
    };
    let gh = |x: Real| {
        let c = cruise_point(pb, t, x);
        (c.h, c.dh, ())
    };

    // Fast path: between the time-optimal peak velocity (where f has the sign of vp) and zero
    // (or the edge of the feasible set towards zero), where the cruise slows down.
    if best_c.family == Family::Peak && best_c.vp != 0.0 {
        let x1 = best_c.vp;
        // At the time-optimal peak velocity step 1's halves and cruise (`tc`, at a velocity
        // limit) reach Δp in `best_c.duration`, so f(x1) = x1·(t − duration) and
        // h(x1) = duration − tc − t up to step 1's root residual: no evaluation needed
        // (`fast_path_end_is_closed_form`). A residual could only flip the sign of an f(x1)
        // far below the root tolerance; the bracket then ends at such an x1, and whatever
        // point the Newton returns is checked by `accept` like every other.
        let f1 = x1 * (t - best_c.duration);
        let h1 = best_c.duration - best_c.tc - t;
        let (f0, h0) = f(0.0);
        let (x0, f0, ok) = if h0 <= 0.0 {
            (0.0, f0, true)
        } else if h1 <= 0.0 {
            let xb = newton_root(gh, 0.0, x1, h0, h1, htol, work).0;
            let (fb, hb) = f(xb);
            (xb, fb, hb <= 1e-12 * (1.0 + t))
        } else {
            (0.0, 0.0, false)
        };
        if ok && h1 <= 0.0 && f1 != 0.0 && f0 != 0.0 && (f1 < 0.0) != (f0 < 0.0) {
            let (x, at) = newton_root(gf, x0, x1, f0, f1, ftol, work);
            // The halves at the root, as the Newton evaluated them (the same numbers).
            let halves = at.unwrap_or_else(|| pb.halves(x));
            let tt = halves.0.duration + halves.1.duration;
            let tc = (t - tt).max(0.0);
            let c = Candidate {
                family: Family::Peak,
                vp: x,
                tc,
                duration: tt + tc,
            };
            if accept(&c, Some(&halves)) {
                return Some(c);
            }
        }
    }

    work.step2_grid += 1;
    let mut bps = [0.0; 8];
    let nb = pb.breakpoints(&mut bps);
    let mut xs = [0.0; MAX_POINTS];
    let mut n = 0;
    for k in 0..nb {
        xs[n] = bps[k];
        n += 1;
        if k + 1 < nb {
            let w = bps[k + 1] - bps[k];
            for fr in PIECE_SAMPLES {
                xs[n] = bps[k] + fr * w;
                n += 1;
            }
        }
    }
    for k in 0..s1.count {
        let c = s1.candidates[k];
        if c.family == Family::Peak && c.duration <= t {
            xs[n] = c.vp;
            n += 1;
        }
    }
    let xs = &mut xs[..n];
    // The breakpoints and their samples are in order already, only the step-1 candidates move.
    sort_almost_sorted(xs, |x| x);

    let target = if best_c.family == Family::Peak {
        best_c.vp
    } else {
        0.5 * (pb.v0 + pb.vf)
    };
    let mut best: Option<Candidate> = None;
    let consider = |best: &mut Option<Candidate>, x: Real| {
        let (_, tt) = pb.eval(x);
        let tc = (t - tt).max(0.0);
        let c = Candidate {
            family: Family::Peak,
            vp: x,
            tc,
            duration: tt + tc,
        };
        match best {
            Some(b) if (b.vp - target).abs() <= (x - target).abs() => {}
            _ => *best = Some(c),
        }
    };

    let (mut xa, (mut fa, mut ha)) = (xs[0], f(xs[0]));
    if ha <= 0.0 && fa == 0.0 {
        consider(&mut best, xa);
    }
    for i in 1..n {
        let xb = xs[i];
        if xb == xa {
            continue;
        }
        let (fb, hb) = f(xb);
        let va = ha <= 0.0;
        let vb = hb <= 0.0;
        if vb && fb == 0.0 {
            consider(&mut best, xb);
        }
        if va && vb {
            if (fa < 0.0) != (fb < 0.0) && fa != 0.0 && fb != 0.0 {
                let x = newton_root(gf, xa, xb, fa, fb, ftol, work).0;
                consider(&mut best, x);
            }
        } else if va != vb {
            // Boundary of the feasible set, where the cruise time is zero.
            let xbnd = newton_root(gh, xa, xb, ha, hb, htol, work).0;
            let (x_in, f_in) = if va { (xa, fa) } else { (xb, fb) };
            let (fbnd, hbnd) = f(xbnd);
            if hbnd <= 1e-12 * (1.0 + t) {
                if fbnd == 0.0 {
                    consider(&mut best, xbnd);
                } else if (f_in < 0.0) != (fbnd < 0.0) && f_in != 0.0 {
                    let (lo, hi, flo, fhi) = if x_in < xbnd {
                        (x_in, xbnd, f_in, fbnd)
                    } else {
                        (xbnd, x_in, fbnd, f_in)
                    };
                    let x = newton_root(gf, lo, hi, flo, fhi, ftol, work).0;
                    consider(&mut best, x);
                }
            }
        }
        xa = xb;
        fa = fb;
        ha = hb;
    }
    if let Some(c) = best
        && accept(&c, None)
    {
        return Some(c);
    }
    work.step2_turn += 1;
    if let Some(c) = turn_step2(pb, s1, t, &mut accept) {
        return Some(c);
    }
    work.step2_alternating += 1;
    alternating_step2(pb, t, &mut accept)
}

/// A step-1 candidate of exactly duration `t` (the time-optimal one, or the right end of a
/// blocked interval).
#[inline]
fn step1_answer(s1: &Step1, t: Real) -> Option<Candidate> {
    s1.candidates[..s1.count]
        .iter()
        .find(|c| (c.duration - t).abs() <= 1e-12 * (1.0 + t))
        .copied()
}

/// Uniform cells per smooth piece of `D(vp)` in [`missed_root`].
const DENSE_SAMPLES: usize = 32;
/// Extra samples of [`missed_root`] next to both ends of every piece (fractions of its width).
const EDGE_FRACTIONS: [Real; 4] = [1.0 / 4096.0, 1.0 / 1024.0, 1.0 / 256.0, 1.0 / 64.0];

/// The shortest zero-cruise profile of the peak family longer than `after`, searched on a grid
/// 8× denser than step 1's, refined geometrically towards every breakpoint (plus a bounded
/// golden section at every local minimum of `|D − Δp|` between samples of one sign). The
/// calculator's safety net, called only when step 2 found no profile of the synchronized
/// duration `after` where one is known to exist (`blocked.rs`): step 1 may then have missed a
/// pair of roots (a narrow bump of `D(vp) − Δp`), and the upper root found here ends the
/// blocked interval between them (earlier sessions' step 1 needed it; unreached on the test
/// families since the gaps are exact, README). Bounded: at most
/// `7 · (DENSE_SAMPLES + 8)` evaluations plus the fixed iterations of the golden sections and
/// Brent (paper scenario, `t = 6.132 s`: a bump of height 2e-4 m between roots 0.0037 and
/// 0.032 m/s; `t = 18.128 s`: a dip between −0.0072 and 0.0014 m/s next to the kink at
/// −0.0081; high-limits case 19352: between −140 and 1310).
pub(crate) fn missed_root(pb: &PositionProblem, after: Real) -> Option<Candidate> {
    let g = |x: Real| pb.eval(x).0 - pb.dp;
    let mut bps = [0.0; 8];
    let nb = pb.breakpoints(&mut bps);
    let mut best: Option<Candidate> = None;
    let mut consider = |x: Real| {
        let (_, tt) = pb.eval(x);
        if tt.is_nan()
            || tt <= after + 1e-12 * (1.0 + after)
            || best.is_some_and(|b| b.duration <= tt)
        {
            return;
        }
        let c = Candidate {
            family: Family::Peak,
            vp: x,
            tc: 0.0,
            duration: tt,
        };
        if check(pb, &c) {
            best = Some(c);
        }
    };
    let (mut xa, mut ga) = (bps[0], g(bps[0]));
    let mut prev: Option<(Real, Real)> = None;
    if ga == 0.0 {
        consider(xa);
    }
    for k in 0..nb.saturating_sub(1) {
        let (lo, hi) = (bps[k], bps[k + 1]);
        let n_edge = EDGE_FRACTIONS.len();
        for i in 0..DENSE_SAMPLES + 2 * n_edge {
            // Geometric towards both breakpoints (dips next to a kink of D), uniform between.
            let fr = if i < n_edge {
                EDGE_FRACTIONS[i]
            } else if i < n_edge + DENSE_SAMPLES - 1 {
                ((i - n_edge + 1) as Real) / (DENSE_SAMPLES as Real)
            } else if i < DENSE_SAMPLES + 2 * n_edge - 1 {
                1.0 - EDGE_FRACTIONS[DENSE_SAMPLES + 2 * n_edge - 2 - i]
            } else {
                1.0
            };
            let xb = if fr == 1.0 { hi } else { lo + (hi - lo) * fr };
            let gb = g(xb);
            if gb == 0.0 {
                consider(xb);
            } else if ga != 0.0 && (ga < 0.0) != (gb < 0.0) {
                consider(brent(g, xa, xb, ga, gb));
            } else if let Some((xp, gp)) = prev
                && ga != 0.0
                && (gp > 0.0) == (ga > 0.0)
                && (gb > 0.0) == (ga > 0.0)
                && ga.abs() < gp.abs()
                && ga.abs() <= gb.abs()
            {
                // A local minimum of |g| at `xa`: g may cross zero twice around it.
                let sg = ga.signum();
                let (xm, gm) = golden_min(|x| sg * g(x), xp, xb);
                if gm < 0.0 {
                    let gm = sg * gm;
                    consider(brent(g, xp, xm, gp, gm));
                    consider(brent(g, xm, xb, gm, gb));
                }
            }
            prev = Some((xa, ga));
            xa = xb;
            ga = gb;
        }
    }
    best
}

/// Grid points of the first segment's duration in [`alternating_step2`].
const ALTERNATING_SAMPLES: usize = 16;

/// Step 2 in [`Family::Alternating`]: for every first-segment duration `t1` the velocity is
/// quadratic in the second one `t2` (solved in closed form, both roots), and `t1` is solved
/// from the displacement by bounded Brent between sign changes on a fixed grid.
fn alternating_step2(
    pb: &PositionProblem,
    t: Real,
    accept: &mut impl FnMut(&Candidate, Option<&Halves>) -> bool,
) -> Option<Candidate> {
    for s in [1i8, -1] {
        let jm = Real::from(s) * pb.lim.j_max;
        let (s1, s2) = pb.alternating_sums(jm, t);
        if !(s1 > 0.0 && s2 > 0.0) {
            continue;
        }
        // Root `branch` (0: smaller, 1: larger) of the velocity equation in t2 ∈ [0, s2].
        let t2_of = |t1: Real, branch: usize| -> Option<Real> {
            let h = 0.5 * s2;
            let q = |x: Real| pb.alternating_end(jm, t1, x, s1, s2).1 - pb.vf;
            let (q0, q1, q2) = (q(0.0), q(h), q(s2));
            let c2 = (q0 - 2.0 * q1 + q2) / (2.0 * h * h);
            let c1 = (q1 - q0) / h - c2 * h;
            let c0 = q0;
            let mut r = [Real::NAN; 2];
            if c2.abs() <= 1e-14 * (c1.abs() + c0.abs() / s2) / s2 {
                if c1 != 0.0 {
                    r[0] = -c0 / c1;
                    r[1] = r[0];
                }
            } else {
                let disc = c1 * c1 - 4.0 * c2 * c0;
                if disc < 0.0 {
                    return None;
                }
                let sq = disc.sqrt();
                let qq = -0.5 * (c1 + c1.signum() * sq);
                let (x1, x2) = if qq != 0.0 {
                    (qq / c2, c0 / qq)
                } else {
                    (0.0, 0.0)
                };
                r = [x1.min(x2), x1.max(x2)];
            }
            let x = r[branch];
            let eps = 1e-12 * s2;
            (x >= -eps && x <= s2 + eps).then(|| x.clamp(0.0, s2))
        };
        for branch in 0..2 {
            let g = |t1: Real| {
                t2_of(t1, branch).map(|t2| pb.alternating_end(jm, t1, t2, s1, s2).0 - pb.dp)
            };
            let mut prev: Option<(Real, Real)> = None;
            for k in 0..=ALTERNATING_SAMPLES {
                let xb = s1 * (k as Real) / (ALTERNATING_SAMPLES as Real);
                let Some(gb) = g(xb) else {
                    prev = None;
                    continue;
                };
                let mut found = None;
                if gb == 0.0 {
                    found = Some(xb);
                } else if let Some((xa, ga)) = prev
                    && ga != 0.0
                    && (ga < 0.0) != (gb < 0.0)
                {
                    found = Some(brent(|x| g(x).unwrap_or(Real::NAN), xa, xb, ga, gb));
                }
                prev = Some((xb, gb));
                if let Some(t1) = found
                    && let Some(t2) = t2_of(t1, branch)
                {
                    let c = Candidate {
                        family: Family::Alternating(s),
                        vp: t1,
                        tc: t2,
                        duration: t,
                    };
                    if accept(&c, None) {
                        return Some(c);
                    }
                }
            }
        }
    }
    None
}

/// The smallest plateau time `tp ∈ [0, top]` for which the head profile of `q` (sign `s`,
/// turning acceleration `a1`) lasts `t`, in closed form, with that profile's displacement;
/// `None` if no root verifies.
///
/// With the plateau, the transition starts at `v1 + a1·tp`, so its `sq = (b0² + bt²)/2 + J·Δv`
/// (see [`transition`](super::transition::transition)) is linear in `tp`, `sq = sq0 + m·tp`.
/// Per direction `s2` of the transition its duration is `|b0 − bt|/J` (no peak),
/// `(2·√sq − b0 − bt)/J` (peak below the limit) or `(2·lim − b0 − bt)/J + (sq − lim²)/(J·lim)`
/// (plateau at the limit), so `tau + tp + duration = t` is linear in `tp`, or quadratic after
/// squaring `2·√sq = J·(t − tau − tp) + b0 + bt`. The roots in `[0, top]` are verified on
/// the real profile (one transition each) in ascending order, up to the first that verifies:
/// at most 8 evaluations instead of a Brent of up to 100 (the same result as verifying all of
/// them and taking the smallest, `plateau_time_takes_the_smallest_verified_root`).
fn plateau_time(
    q: &PositionProblem,
    s: Real,
    a1: Real,
    t: Real,
    top: Real,
) -> Option<(Real, Real)> {
    let (mut roots, mut n) = plateau_roots(q, s, a1, t, top);
    let tol = plateau_tolerance(t);
    // The smallest remaining root first (a selection: the first usually verifies).
    while n > 0 {
        let mut k = 0;
        for i in 1..n {
            if roots[i] < roots[k] {
                k = i;
            }
        }
        let tp = roots[k];
        let (d, duration, _, _) = q.head(s, a1, tp);
        if (duration - t).abs() <= tol {
            return Some((tp, d));
        }
        n -= 1;
        roots[k] = roots[n];
    }
    None
}

/// `xs` in ascending order of `key` (by `total_cmp`), by insertion: cheap for the almost
/// sorted grids of step 2 (a library sort cost about 3 000 instructions per failing step 2).
fn sort_almost_sorted(xs: &mut [Real], key: impl Fn(Real) -> Real) {
    for i in 1..xs.len() {
        let mut k = i;
        while k > 0 && key(xs[k - 1]).total_cmp(&key(xs[k])) == core::cmp::Ordering::Greater {
            xs.swap(k - 1, k);
            k -= 1;
        }
    }
}

/// The duration tolerance of the profiles [`turn_step2`] keeps.
#[inline]
fn plateau_tolerance(t: Real) -> Real {
    1e-10 * t.max(1.0)
}

/// The closed-form candidates of [`plateau_time`] in `[0, top]`, unverified and unordered.
fn plateau_roots(q: &PositionProblem, s: Real, a1: Real, t: Real, top: Real) -> ([Real; 8], usize) {
    let l = &q.lim;
    let jm = l.j_max;
    let tau = (s * (a1 - q.a0) / jm).max(0.0);
    let (_, v1, _) = integrate(0.0, q.v0, q.a0, s * jm, tau);
    let dv0 = q.vf - v1;
    let rest = t - tau;
    let mut roots = [0.0; 8];
    let mut n = 0;
    let mut consider = |tp: Real| {
        if tp >= 0.0 && tp <= top {
            roots[n] = tp;
            n += 1;
        }
    };
    for s2 in [1.0, -1.0] {
        let lim = if s2 > 0.0 { l.a_max } else { -l.a_min };
        let (b0, bt) = (s2 * a1, s2 * q.af);
        let sq0 = 0.5 * (b0 * b0 + bt * bt) + jm * s2 * dv0;
        let m = -jm * s2 * a1;
        // No peak: the duration does not depend on tp.
        consider(rest - (b0 - bt).abs() / jm);
        // Plateau at the limit: linear.
        let k = 1.0 + m / (jm * lim);
        if k != 0.0 {
            consider((rest - (2.0 * lim - b0 - bt) / jm - (sq0 - lim * lim) / (jm * lim)) / k);
        }
        // Peak below the limit: J² tp² − (2·R0·J + 4m) tp + R0² − 4·sq0 = 0.
        let r0 = jm * rest + b0 + bt;
        let (qa, qb, qc) = (jm * jm, -(2.0 * r0 * jm + 4.0 * m), r0 * r0 - 4.0 * sq0);
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let w = -0.5 * (qb + qb.signum() * disc.sqrt());
            if w != 0.0 {
                consider(w / qa);
                consider(qc / w);
            }
        }
    }
    (roots, n)
}

/// [`plateau_time`]'s plateau time as it was up to session 11, for its test: every candidate
/// verified, the smallest that verifies kept.
#[cfg(test)]
fn plateau_time_all(q: &PositionProblem, s: Real, a1: Real, t: Real, top: Real) -> Option<Real> {
    let (roots, n) = plateau_roots(q, s, a1, t, top);
    let tol = plateau_tolerance(t);
    let mut best: Option<Real> = None;
    for &tp in &roots[..n] {
        if best.is_some_and(|b| b <= tp) {
            continue;
        }
        if (q.head(s, a1, tp).1 - t).abs() <= tol {
            best = Some(tp);
        }
    }
    best
}

/// Grid points of the turning acceleration in [`turn_step2`].
const TURN_SAMPLES: usize = 8;

/// Largest grid of [`turn_step2`]: the uniform points, the time-optimal profile's segment-end
/// accelerations and two points per step-1 candidate of the family.
const GRID: usize = TURN_SAMPLES + 1 + 8 + 2 * super::step1::MAX_CANDIDATES;

/// Step 2 in the head / tail families (for DOFs whose profiles turn their acceleration
/// without passing through zero): for every turning acceleration `a1` the plateau time at
/// `a1` is solved from the duration, and `a1` from the displacement (nested bounded Brent).
fn turn_step2(
    pb: &PositionProblem,
    s1: &Step1,
    t: Real,
    accept: &mut impl FnMut(&Candidate, Option<&Halves>) -> bool,
) -> Option<Candidate> {
    // The accelerations at the segment ends of the time-optimal profile: for a duration just
    // above the minimal one only turning accelerations near those are feasible, a narrow
    // range the uniform grid can miss (tracking_paper episode 393, cycle 670).
    let best = &s1.candidates[s1.best];
    let mut seeds = [Real::NAN; 8];
    {
        let (seg, n) = pb.segments(best);
        let mut a = pb.a0;
        for k in 0..n {
            a += seg[k].0 * seg[k].1;
            seeds[k] = a;
        }
    }
    // Pass 1: sign changes of the position error between grid points where the duration can
    // be met. Pass 2 (only when pass 1 found nothing): the edges of that feasible set between
    // a feasible and an infeasible grid point, located by bisection, where a root next to the
    // edge has no bracket on the grid (the long-run failures high 305972, 402366 and
    // brake 263722: rsruckig's tail profile turned at 5514 in a feasible range of width 1500
    // out of 15 000).
    // Pass 1's grid points and `g` there, per family and sign, for pass 2 (the same points).
    let mut grids = [([0.0; GRID], 0); 4];
    let mut grid_values = [[None; GRID]; 4];
    for edges in [false, true] {
        for tail in [false, true] {
            let q = if tail { pb.reversed() } else { *pb };
            let l = q.lim;
            for s in [1i8, -1] {
                let f = 2 * usize::from(tail) + usize::from(s < 0);
                let values = &mut grid_values[f];
                let sf = Real::from(s);
                let lim_a = if s > 0 { l.a_max } else { l.a_min };
                let (lo, hi) = (q.a0, lim_a);
                if (hi - lo) * sf <= 0.0 {
                    continue;
                }
                // Duration minus t of the head profile turning at a1 with plateau time tp.
                let h = |a1: Real, tp: Real| q.head(sf, a1, tp).1 - t;
                // Plateau time giving duration t at turning acceleration a1, with the profile's
                // displacement (None if infeasible).
                let plateau = |a1: Real| -> Option<(Real, Real)> {
                    if h(a1, 0.0) > 0.0 {
                        return None;
                    }
                    let tau = (sf * (a1 - q.a0) / l.j_max).max(0.0);
                    let top = (t - tau).max(0.0);
                    if h(a1, top) < 0.0 {
                        return None;
                    }
                    // No bracketing Brent here: where h changes sign without a root, it jumps (the
                    // transition turns direction) and Brent would take its 100 iterations to find
                    // the jump (measured: 70 % of the calls of a slow 7-DOF input).
                    plateau_time(&q, sf, a1, t, top)
                };
                let g = |a1: Real| plateau(a1).map(|(tp, d)| (d - q.dp, tp));
                if !edges {
                    let (xs, nx) = &mut grids[f];
                    *nx = turn_grid(xs, s1, &seeds, (tail, s), (lo, hi), |a| h(a, 0.0));
                }
                let (xs, nx) = &grids[f];
                let xs = &xs[..*nx];
                let mut prev: Option<(Real, Real)> = None;
                let mut last: Option<(Real, bool)> = None;
                for (k, &xb) in xs.iter().enumerate() {
                    let gb = if edges { values[k] } else { g(xb) };
                    values[k] = gb;
                    let mut found = None;
                    if edges {
                        if let Some((xa, valid_a)) = last
                            && valid_a != gb.is_some()
                        {
                            found = edge_root(&g, xa, xb, valid_a, 0.5 * q.p_tol);
                        }
                        last = Some((xb, gb.is_some()));
                    } else if let Some((gv, tp)) = gb {
                        if gv == 0.0 {
                            found = Some((xb, tp));
                        } else if let Some((xa, ga)) = prev
                            && ga != 0.0
                            && (ga < 0.0) != (gv < 0.0)
                        {
                            let x = brent(|x| g(x).map_or(Real::NAN, |r| r.0), xa, xb, ga, gv);
                            found = match g(x) {
                                Some((gx, tp)) if gx.abs() <= q.p_tol => Some((x, tp)),
                                // Brent ended on an infeasible point or on a jump of `g`: the
                                // cell holds an infeasible stretch (the duration cannot be met
                                // there) or a change of the plateau root, and the sign change
                                // may be a root next to it (the audit's step-2 holes).
                                _ => split_root(&g, (xa, ga), xb, q.p_tol),
                            };
                        }
                        prev = Some((xb, gv));
                    } else {
                        prev = None;
                    }
                    // Every root comes from `g`, whose plateau time `plateau_time` has verified on
                    // the real profile: it lasts `t` even where the plateau root sits on a jump of
                    // the duration (the transition turning direction).
                    if let Some((a1, tp)) = found {
                        debug_assert!(
                            (q.head(sf, a1, tp).1 - t).abs() <= plateau_tolerance(t),
                            "{q:?} {a1} {tp} {t}"
                        );
                        let c = Candidate {
                            family: if tail {
                                Family::Tail(s)
                            } else {
                                Family::Head(s)
                            },
                            vp: a1,
                            tc: tp,
                            duration: t,
                        };
                        if accept(&c, None) {
                            return Some(c);
                        }
                    }
                }
            }
        }
    }
    None
}

/// The grid of turning accelerations of [`turn_step2`] for one family (`tail`) and sign `s`
/// (on the problem reversed for the tail family), written to `xs` ordered from `lo` to `hi`
/// (returns its length): the uniform points, the time-optimal profile's segment-end accelerations `seeds` (of `pb`) inside, and
/// the turning accelerations of the family's own step-1 candidates, each with the point one
/// doubled Newton step on the zero-plateau duration `h0` (minus `t`) away where the
/// candidate's own one is too long: for a duration just below a candidate's, the turning
/// accelerations where it can be met are a narrow range next to the candidate's, between two
/// uniform points (the audit's step-2 holes t = 0.33915, 0.54793 and 0.13470).
fn turn_grid(
    xs: &mut [Real; GRID],
    s1: &Step1,
    seeds: &[Real; 8],
    (tail, s): (bool, i8),
    (lo, hi): (Real, Real),
    h0: impl Fn(Real) -> Real,
) -> usize {
    let sf = Real::from(s);
    let inside = |a: Real| (a - lo) * sf > 0.0 && (hi - a) * sf > 0.0;
    let mut nx = 0;
    let mut push = |x: Real| {
        xs[nx] = x;
        nx += 1;
    };
    for k in 0..=TURN_SAMPLES {
        push(lo + (hi - lo) * (k as Real) / (TURN_SAMPLES as Real));
    }
    for &a in seeds {
        let a = if tail { -a } else { a };
        if a.is_finite() && inside(a) {
            push(a);
        }
    }
    let own = if tail {
        Family::Tail(s)
    } else {
        Family::Head(s)
    };
    for c in &s1.candidates[..s1.count] {
        let a = c.vp;
        if c.family != own || !inside(a) {
            continue;
        }
        push(a);
        let h = h0(a);
        if h > 0.0 {
            // Central difference over 1e-7 of the range.
            let d = 1e-7 * (hi - lo).abs();
            let slope = (h0(a + d) - h0(a - d)) / (2.0 * d);
            let x = a - 2.0 * h / slope;
            if x.is_finite() && inside(x) {
                push(x);
            }
        }
    }
    // The uniform grid is in order already, only the seeds move.
    sort_almost_sorted(&mut xs[..nx], |x| (x - lo) * sf);
    nx
}

/// Bisection steps of [`edge_root`] (the edge to 2⁻²⁴ of a grid cell).
const EDGE_STEPS: usize = 24;

/// Further bisection steps of [`edge_root`] towards an edge where `g` has come within
/// [`EDGE_NEAR`] of its value inside without changing sign (to the resolution of `x`).
const EDGE_FINE_STEPS: usize = 40;

/// Share of `|g|` inside that `|g|` at the edge must be below for [`edge_root`] to go on
/// towards the edge.
const EDGE_NEAR: Real = 1e-2;

/// Bisection steps of [`split_root`].
const SPLIT_STEPS: usize = 60;

/// A root of `g` in a grid cell `[xa, xb]` where `g` changes sign between its ends but Brent
/// found none (the cell holds an infeasible stretch or a jump of `g`, where the plateau
/// root changes): bisection on the sign of `g` (bounded: [`SPLIT_STEPS`] evaluations), and at
/// the first infeasible point the edge search ([`edge_root`]) on both sides of it; `None` when
/// the sign change is a jump.
fn split_root(
    g: &impl Fn(Real) -> Option<(Real, Real)>,
    (mut xa, ga): (Real, Real),
    mut xb: Real,
    p_tol: Real,
) -> Option<(Real, Real)> {
    let rising = ga < 0.0;
    for _ in 0..SPLIT_STEPS {
        let m = 0.5 * (xa + xb);
        if m == xa || m == xb {
            break;
        }
        match g(m) {
            None => {
                return edge_root(g, xa, m, true, 0.5 * p_tol)
                    .or_else(|| edge_root(g, m, xb, false, 0.5 * p_tol));
            }
            Some((gm, tp)) if gm.abs() <= F_TOL * p_tol => return Some((m, tp)),
            Some((gm, _)) if (gm < 0.0) == rising => xa = m,
            Some(_) => xb = m,
        }
    }
    None
}

/// `steps` bisection steps of [`edge_root`] between the defined point `inside` and the
/// undefined `outside` (to the resolution of `x`), `edge` the last defined point `(x, g,
/// plateau time)`.
#[inline(always)]
fn towards_edge(
    g: &impl Fn(Real) -> Option<(Real, Real)>,
    (inside, outside): (&mut Real, &mut Real),
    edge: &mut (Real, Real, Real),
    steps: usize,
) {
    for _ in 0..steps {
        let m = 0.5 * (*inside + *outside);
        if m == *inside || m == *outside {
            break;
        }
        match g(m) {
            Some((gm, tp)) => {
                *edge = (m, gm, tp);
                *inside = m;
            }
            None => *outside = m,
        }
    }
}

/// A root of `g` (position error and plateau time, `None` where the duration cannot be met)
/// between the grid point of `[xa, xb]` where it is defined (`xa` if `valid_a`) and the edge
/// of its domain inside the cell, found by bisection on the domain (bounded: `EDGE_STEPS`
/// evaluations of `g`) and then by Brent if `g` changes sign on that side. Without a sign
/// change, the edge itself when `g` there is within `tol` after [`EDGE_FINE_STEPS`] more
/// bisection steps (only where `g` has fallen below [`EDGE_NEAR`] of its value inside).
fn edge_root(
    g: &impl Fn(Real) -> Option<(Real, Real)>,
    xa: Real,
    xb: Real,
    valid_a: bool,
    tol: Real,
) -> Option<(Real, Real)> {
    let (mut inside, mut outside) = if valid_a { (xa, xb) } else { (xb, xa) };
    let (g_in, tp_in) = g(inside)?;
    // The last defined point on the way to the edge: `(x, g, plateau time)`.
    let mut edge = (inside, g_in, tp_in);
    towards_edge(g, (&mut inside, &mut outside), &mut edge, EDGE_STEPS);
    let (x_edge, g_edge, tp_edge) = edge;
    if g_edge == 0.0 {
        return Some((x_edge, tp_edge));
    }
    let x_in = if valid_a { xa } else { xb };
    if g_in == 0.0 || (g_in < 0.0) == (g_edge < 0.0) {
        // No sign change on the way to the edge, but `g` may end at the edge itself (it
        // vanishes there like a square root: the profile of the edge is the root; audit
        // hole t = 0.6033): closer to the edge, up to the resolution of `x`.
        if g_edge.abs() > EDGE_NEAR * g_in.abs() {
            return None;
        }
        towards_edge(g, (&mut inside, &mut outside), &mut edge, EDGE_FINE_STEPS);
        let (x_edge, g_edge, tp_edge) = edge;
        return (g_edge.abs() <= tol).then_some((x_edge, tp_edge));
    }
    let x = brent(
        |x| g(x).map_or(Real::NAN, |r| r.0),
        x_in,
        x_edge,
        g_in,
        g_edge,
    );
    g(x).map(|(_, tp)| (x, tp))
}

#[cfg(test)]
mod tests {
    use super::super::input::Limits;
    use super::super::step1::step1;
    use super::*;

    #[test]
    fn plateau_time_takes_the_smallest_verified_root() {
        // Verifying the closed-form roots in ascending order up to the first that holds gives
        // bit for bit the plateau time of verifying every root and keeping the smallest (the
        // code up to session 11), and the displacement of that profile; on random problems,
        // turning accelerations and durations around the head profile's own.
        let mut r = crate::math::SplitMix(97);
        let (mut found, mut calls) = (0, 0);
        for _ in 0..20_000 {
            let pb = PositionProblem::random(&mut r);
            for q in [pb, pb.reversed()] {
                for s in [1.0, -1.0] {
                    let lim = if s > 0.0 { q.lim.a_max } else { q.lim.a_min };
                    let a1 = q.a0 + (lim - q.a0) * r.uniform();
                    let tp = if r.uniform() < 0.5 { 0.0 } else { r.uniform() };
                    let t = q.head(s, a1, tp).1
                        * (if r.uniform() < 0.5 {
                            1.0
                        } else {
                            r.range([0.8, 1.5])
                        });
                    let tau = (s * (a1 - q.a0) / q.lim.j_max).max(0.0);
                    let top = (t - tau).max(0.0);
                    let new = plateau_time(&q, s, a1, t, top);
                    let old = plateau_time_all(&q, s, a1, t, top);
                    assert_eq!(
                        new.map(|x| x.0.to_bits()),
                        old.map(Real::to_bits),
                        "{q:?} {s} {a1} {t}"
                    );
                    if let Some((tp, d)) = new {
                        assert_eq!(d.to_bits(), q.head(s, a1, tp).0.to_bits());
                        found += 1;
                    }
                    calls += 1;
                }
            }
        }
        eprintln!("plateau_time: {found} of {calls} with a root");
        assert!(found * 4 > calls, "{found} of {calls}");
    }

    /// The fast path's closed-form end: at the time-optimal peak velocity, `f` and `h` of
    /// the evaluated halves equal `x1·(t − duration)` and `duration − tc − t` to the rounding
    /// of the durations and displacements, on random problems and durations (both with a
    /// cruise at a velocity limit and without).
    #[test]
    fn fast_path_end_is_closed_form() {
        let mut r = crate::math::SplitMix(53);
        let (mut cruise, mut peak) = (0, 0);
        for _ in 0..20_000 {
            let pb = PositionProblem::random(&mut r);
            let Some(s1) = step1(&pb) else { continue };
            let b = s1.candidates[s1.best];
            if b.family != Family::Peak || b.vp == 0.0 {
                continue;
            }
            let t = b.duration * (1.0 + 3.0 * r.uniform());
            let (d, tt) = pb.eval(b.vp);
            let (f1, h1) = (d + b.vp * (t - tt) - pb.dp, tt - t);
            let scale = (pb.v0.abs() + pb.vf.abs() + 2.0 * b.vp.abs()) * t + pb.dp.abs() + 1.0;
            assert!(
                (f1 - b.vp * (t - b.duration)).abs() <= 1e-12 * scale,
                "{pb:?} t {t}: {f1} vs {}",
                b.vp * (t - b.duration)
            );
            assert!(
                (h1 - (b.duration - b.tc - t)).abs() <= 1e-12 * (1.0 + t),
                "{pb:?} t {t}: {h1} vs {}",
                b.duration - b.tc - t
            );
            if b.tc > 0.0 {
                cruise += 1;
            } else {
                peak += 1;
            }
        }
        assert!(cruise > 500 && peak > 2000, "{cruise} {peak}");
    }

    #[test]
    fn stretches_rest_to_rest() {
        let pb = PositionProblem::rest_to_rest(
            1.0,
            Limits {
                v_max: 1.0,
                v_min: -1.0,
                a_max: 1.0,
                a_min: -1.0,
                j_max: 1.0,
            },
        );
        let s1 = step1(&pb).unwrap();
        for t in [3.2, 4.0, 10.0, 100.0] {
            let c = step2(&pb, &s1, t, &mut CalculationWork::default()).unwrap();
            assert!((c.duration - t).abs() < 1e-12);
            let (d, tt) = pb.eval(c.vp);
            // Within the root tolerance of step 2 (`F_TOL` of the position tolerance 1e-8).
            assert!((d + c.vp * (t - tt) - 1.0).abs() <= F_TOL * 1e-8);
        }
    }

    /// The step-2 holes of the blocked-interval audit before session 13 (12 probes in its
    /// 300 000 problems, `blocked.rs`): durations inside a gap between step-1 candidates where
    /// rsruckig has a profile and step 2 found none. In each a head / tail profile exists next
    /// to an infeasible stretch of turning accelerations: a sign change across it (Brent ends
    /// on the stretch or on a jump), a root at its very edge, or a narrow feasible range next
    /// to a step-1 candidate between two grid points. Each now gets a checked profile of the
    /// duration.
    #[test]
    fn step2_finds_the_audit_holes() {
        // `[v0, a0, vf, af, Δp]`, `[v_max, v_min, a_max, a_min, j_max]`, the durations.
        #[rustfmt::skip]
        let holes: [([Real; 5], [Real; 5], &[Real]); 10] = [
            ([1.3014051108192792, -0.7259455679722113, 1.0686313152460325, -0.9368480880376227, 0.40482220515029627], [2.6746486332799173, -1.4836139792081917, 1.7383042613738406, -2.7021207320848633, 1.9137929337263497], &[3.39149823414448e-1]),
            ([1.7724915256773786, -0.1681003165271786, -1.6788133488078785, -0.015825012570406027, 0.06845906902376779], [2.8132451392032713, -2.0768946846887717, 1.924325773946948, -2.033114045569309, 9.599379771695535], &[2.0193313255148873e0]),
            ([1.5559062264353951, -0.07625395681398517, -1.6308387934966484, -0.42082632989929325, -0.0883988112588752], [2.694474214258119, -1.7562648976441873, 0.40695617471803663, -1.1772138284488047, 10.642034515284632], &[2.869793985786082e0]),
            ([-0.11417977776497779, 0.29947386060813685, 0.6273956829002691, 0.008456009685937738, 0.31002826266160405], [1.9754876432077786, -2.7520129181322517, 0.6431456987712423, -0.6710248499121615, 21.616915132295635], &[1.197355998746236e0]),
            ([-0.22557720894635436, -1.8258323634433162, -0.6837598812170396, -0.9220604877268201, -0.2809829466525916], [0.36677709436516076, -2.7092300353023657, 0.6413145204849818, -2.4696373590225136, 4.581384435057477], &[5.479312837880029e-1]),
            ([-1.356024610104682, 0.482953920677873, 0.728860593977406, 0.08675057947537468, -0.4545991614697115], [1.1975876027215355, -1.8395451140533954, 1.5070451815240242, -0.6340600773268992, 20.473816245956353], &[1.483656983601047e0, 1.4951876332899738e0]),
            ([1.5981953045747652, -0.1797415621812577, -1.2732239694406675, -0.9155061391760574, 0.2759953210323666], [2.7674193950730825, -1.8433351168589767, 0.7805112536036102, -1.905785707851672, 27.581045756907805], &[1.586449160323292e0]),
            ([0.7198757748188003, -0.11389524183864186, -0.09543873152874566, -0.03103042275636181, 0.18678281535604757], [1.5016569178406687, -0.42160993318976225, 1.2376479901749704, -1.8519036603381316, 20.46672753199645], &[6.032573931173834e-1]),
            ([0.6878592689929832, -0.02540942723448686, -0.6632589350417353, -0.26665636928877356, 0.051399348106468776], [2.308556491877167, -1.669925157272328, 0.1828486429577083, -0.5311362464582499, 4.713087969399739], &[2.6382286513900453e0, 2.6799023749517223e0]),
            ([-0.4121775116005477, -2.1586719516788957, -0.6874873261529626, -1.4020848621553688, -0.07470266005157182], [1.2416668429756212, -1.5024869817822966, 1.558235970021251, -2.482845432175105, 18.649564846558356], &[1.3470453616466296e-1]),
        ];
        let mut w = CalculationWork::default();
        for ([v0, a0, vf, af, dp], [v_max, v_min, a_max, a_min, j_max], ts) in holes {
            let lim = Limits {
                v_max,
                v_min,
                a_max,
                a_min,
                j_max,
            };
            let pb = PositionProblem {
                v0,
                a0,
                vf,
                af,
                dp,
                lim,
                p_tol: 1e-8,
                optimum_only: false,
            };
            let s1 = step1(&pb).expect("step 1");
            for &t in ts {
                let c = step2(&pb, &s1, t, &mut w).unwrap_or_else(|| panic!("{pb:?} at {t}"));
                assert!(check(&pb, &c), "{pb:?} at {t}: {c:?}");
                assert!(
                    (c.duration - t).abs() <= 1e-10 * t.max(1.0),
                    "{pb:?} at {t}: {c:?}"
                );
            }
        }
    }
}
