//! Step 2's roots on the peak family: a bracketed Newton on closed-form slopes (≈ 4
//! evaluations per root) in place of bounded Brent (≈ 11), with Brent kept as the fallback.
//!
//! ## The slopes
//! With a cruise at `vc` and a prescribed duration `t`, the displacement of the peak family is
//! `f(vc) = D(vc) + vc·(t − T(vc))` (`D`, `T`: displacement and duration of the two halves).
//! Mirror a half to rise with sign `s`; its peak acceleration is `u ≥ 0` (the limit when it has
//! a plateau). Its duration has `dT_h/dvc = s/u`, and its displacement
//! `dD_h/dvc = s·vc/u + u/(2J)` ([`HalfSlope`](super::step1::HalfSlope)), so
//! `dD_h/dvc − vc·dT_h/dvc = u/(2J)` for either half, with or without plateau. Hence, inside a
//! smooth piece of `D`,
//!
//! `f'(vc) = (u1 + u2)/(2J) + (t − T(vc))`, `T'(vc) = s1/u1 + s2/u2`,
//!
//! both from one evaluation of the halves (`u = s·a_start + J·t_0` of each transition, its
//! first segment ending at the peak). `f` is continuous across breakpoints, so the Newton of
//! [`newton_root`] may cross them (the bracket stays valid).
//!
//! A consequence worth knowing: where the cruise time `t − T(vc)` is ≥ 0, `f' ≥ 0`, so `f` is
//! non-decreasing on every interval of feasible cruise velocities and has at most one root
//! there (strictly increasing unless both peaks and the cruise vanish).
//!
//! ## The fallback
//! [`newton_root`] keeps a sign bracket, takes the Newton step only inside it and when it
//! shrinks fast enough, and bisects otherwise, so it converges wherever Brent does; it stops at
//! `|g| ≤ tol` or at the resolution of the bracket. If it reaches its iteration cap without
//! either, bounded Brent finishes on what is left of the bracket (counted in
//! [`CalculationWork::step2_fallback`]; 0 times in the 198 002 calculations of the families'
//! CI cases, `examples/10_otg_tail.rs work`).
//!
//! ## What it saved (callgrind, `02_otg_timing 100`, same inputs for both generators)
//! Step 2's root finding went from 8.4 M instructions (Brent, 5070 roots, ≈ 1660 each) to
//! ≈ 6.2 M (≈ 3.3 evaluations per root); with the halves of the root reused for the profile,
//! `Otg::update` minus step 1 went from 36.6 M to 32.6 M (rsruckig's whole `update`: 78.7 M).
//! Still far from the 24 M goal: what remains outside step 1 is mostly evaluating halves
//! (the fast path's two bracket ends, the Newton, the own profiles' builds) and building and
//! checking profiles (`push_candidate`, `valid`).

use super::calculator::CalculationWork;
use super::roots::brent;
use super::step1::PositionProblem;
use super::transition::Transition;
use crate::Real;

/// The two halves of a peak-family profile (from the start to the peak velocity, and from the
/// target back to it), as [`PositionProblem::halves`] gives them.
pub(crate) type Halves = (Transition, Transition);

/// Iteration cap of [`newton_root`]: bisection alone reaches the resolution of `f64` on any
/// bracket in fewer steps.
const NEWTON_ITERATIONS: usize = 100;

/// Step 2's peak-family functions at a cruise velocity, with their slopes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CruisePoint {
    /// `D(vc) + vc·(t − T(vc)) − Δp` [unit].
    pub f: Real,
    /// `df/dvc` [s].
    pub df: Real,
    /// `T(vc) − t` [s] (≤ 0 where the cruise is feasible).
    pub h: Real,
    /// `dh/dvc` [s²/unit].
    pub dh: Real,
    /// The halves at `vc` (so that a root's profile is built without evaluating them again).
    pub halves: Halves,
}

/// `f`, `h` and their slopes at cruise velocity `x` for duration `t` (module doc). The values
/// are those of `PositionProblem::eval` (same arithmetic); the slopes are one-sided at a
/// breakpoint and infinite where a peak acceleration vanishes. Always inlined: a call
/// returns the 160-byte struct through memory (≈ 50 instructions of copies per evaluation),
/// and inlined, the Newton on `f` drops the slope of `h` it does not use.
#[inline(always)]
pub(crate) fn cruise_point(pb: &PositionProblem, t: Real, x: Real) -> CruisePoint {
    let (h1, h2) = pb.halves(x);
    let jm = pb.lim.j_max;
    let (s1, s2) = (h1.j[0].signum(), h2.j[0].signum());
    let u1 = s1 * pb.a0 + jm * h1.t[0];
    let u2 = -s2 * pb.af + jm * h2.t[0];
    let d = h1.displacement + h2.displacement;
    let tt = h1.duration + h2.duration;
    CruisePoint {
        f: d + x * (t - tt) - pb.dp,
        df: (u1 + u2) / (2.0 * jm) + (t - tt),
        h: tt - t,
        dh: s1 / u1 + s2 / u2,
        halves: (h1, h2),
    }
}

/// A root of `g` (value, slope and a payload of the evaluation) between `a` and `b` (either
/// order), where `ga = g(a)` and `gb = g(b)` have opposite signs (or one is zero): bracketed
/// Newton from the secant point, bisection when the step leaves the bracket, does not halve
/// the previous step, or falls below the resolution. Returns the first point with
/// `|g| ≤ tol`, else the point of smallest `|g|` once the bracket reaches the resolution of
/// `f64`, with the payload of its evaluation (`None` if that was not the last one); after
/// [`NEWTON_ITERATIONS`] evaluations without either, bounded Brent on the remaining bracket
/// (counted in `work.step2_fallback`).
pub(crate) fn newton_root<P: Copy>(
    mut g: impl FnMut(Real) -> (Real, Real, P),
    a: Real,
    b: Real,
    ga: Real,
    gb: Real,
    tol: Real,
    work: &mut CalculationWork,
) -> (Real, Option<P>) {
    if ga == 0.0 {
        return (a, None);
    }
    if gb == 0.0 {
        return (b, None);
    }
    // The bracket in increasing order (callers pass it either way, as to Brent).
    let (mut a, mut b, ga, gb) = if a <= b {
        (a, b, ga, gb)
    } else {
        (b, a, gb, ga)
    };
    let rising = ga < 0.0;
    let (mut fa, mut fb) = (ga, gb);
    let mut x = a - ga * (b - a) / (gb - ga);
    if !(x > a && x < b) {
        x = 0.5 * (a + b);
    }
    let mut step_before = b - a;
    for _ in 0..NEWTON_ITERATIONS {
        let (v, slope, payload) = g(x);
        if v.abs() <= tol {
            return (x, Some(payload));
        }
        if (v < 0.0) == rising {
            (a, fa) = (x, v);
        } else {
            (b, fb) = (x, v);
        }
        if b - a <= 2.0 * Real::EPSILON * a.abs().max(b.abs()) {
            let end = if fa.abs() <= fb.abs() { a } else { b };
            return (end, (end == x).then_some(payload));
        }
        let newton = x - v / slope;
        let step = newton - x;
        let next = if newton > a
            && newton < b
            && 2.0 * step.abs() <= step_before.abs()
            && step.abs() > 2.0 * Real::EPSILON * x.abs()
        {
            newton
        } else {
            0.5 * (a + b)
        };
        step_before = next - x;
        x = next;
    }
    work.step2_fallback += 1;
    (brent(|x| g(x).0, a, b, fa, fb), None)
}

#[cfg(test)]
mod tests {
    use super::super::step1::step1;
    use super::*;
    use crate::math::SplitMix;

    /// The closed-form slopes are the derivatives of the values (central differences away
    /// from the breakpoints).
    #[test]
    fn slopes_are_the_derivatives() {
        let mut r = SplitMix(41);
        let mut checked = 0;
        for _ in 0..2000 {
            let pb = PositionProblem::random(&mut r);
            let mut bps = [0.0; 8];
            let nb = pb.breakpoints(&mut bps);
            let t = 10.0 * r.uniform();
            for k in 0..nb - 1 {
                let (lo, hi) = (bps[k], bps[k + 1]);
                let w = hi - lo;
                if w < 1e-3 {
                    continue;
                }
                let x = lo + (0.2 + 0.6 * r.uniform()) * w;
                let e = 1e-6 * w;
                let (p, m, c) = (
                    cruise_point(&pb, t, x + e),
                    cruise_point(&pb, t, x - e),
                    cruise_point(&pb, t, x),
                );
                let df = (p.f - m.f) / (2.0 * e);
                let dh = (p.h - m.h) / (2.0 * e);
                assert!(
                    (df - c.df).abs() <= 1e-5 * (1.0 + c.df.abs()),
                    "{pb:?} t {t} x {x}: {df} vs {}",
                    c.df
                );
                assert!(
                    (dh - c.dh).abs() <= 1e-5 * (1.0 + c.dh.abs()),
                    "{pb:?} t {t} x {x}: {dh} vs {}",
                    c.dh
                );
                checked += 1;
            }
        }
        assert!(checked > 5000, "{checked}");
    }

    /// On every sign change of `f` (between feasible grid points) and of `h` of random
    /// problems, the Newton root and Brent's root agree (both within the tolerance for `f`;
    /// for `h` to 1e-9 of the velocity scale), and the fallback never runs.
    #[test]
    fn newton_gives_the_roots_of_brent() {
        let mut r = SplitMix(43);
        let mut work = CalculationWork::default();
        let (mut roots, mut edges) = (0, 0);
        for _ in 0..3000 {
            let pb = PositionProblem::random(&mut r);
            let Some(s1) = step1(&pb) else { continue };
            let t = s1.t_min() * (1.0 + 2.0 * r.uniform());
            let ftol = 1e-3 * pb.p_tol;
            let vs = pb.lim.v_max - pb.lim.v_min;
            let n = 40;
            let xs: [Real; 41] =
                core::array::from_fn(|i| pb.lim.v_min + vs * (i as Real) / (n as Real));
            for i in 0..n {
                let (xa, xb) = (xs[i], xs[i + 1]);
                let (ca, cb) = (cruise_point(&pb, t, xa), cruise_point(&pb, t, xb));
                if ca.h <= 0.0 && cb.h <= 0.0 && (ca.f < 0.0) != (cb.f < 0.0) {
                    let fr = |x: Real| {
                        let v = cruise_point(&pb, t, x).f;
                        if v.abs() <= ftol { 0.0 } else { v }
                    };
                    let xr = brent(fr, xa, xb, ca.f, cb.f);
                    let g = |x: Real| {
                        let c = cruise_point(&pb, t, x);
                        (c.f, c.df, c)
                    };
                    let (xn, at) = newton_root(g, xa, xb, ca.f, cb.f, ftol, &mut work);
                    // The payload is the evaluation at the root.
                    assert!(at.is_none_or(|c| c == cruise_point(&pb, t, xn)));
                    // The bracket given either way round.
                    assert_eq!(xn, newton_root(g, xb, xa, cb.f, ca.f, ftol, &mut work).0);
                    let (fr_, fn_) = (cruise_point(&pb, t, xr).f, cruise_point(&pb, t, xn).f);
                    assert!(fn_.abs() <= ftol.max(fr_.abs()), "{pb:?} t {t}: {xn} {fn_}");
                    assert!(
                        (xn - xr).abs() <= 1e-6 * vs,
                        "{pb:?} t {t}: newton {xn} brent {xr}"
                    );
                    roots += 1;
                }
                if (ca.h <= 0.0) != (cb.h <= 0.0) {
                    let xr = brent(|x| cruise_point(&pb, t, x).h, xa, xb, ca.h, cb.h);
                    let g = |x: Real| {
                        let c = cruise_point(&pb, t, x);
                        (c.h, c.dh, ())
                    };
                    let htol = 8.0 * Real::EPSILON * (1.0 + t);
                    let xn = newton_root(g, xa, xb, ca.h, cb.h, htol, &mut work).0;
                    assert_eq!(xn, newton_root(g, xb, xa, cb.h, ca.h, htol, &mut work).0);
                    assert!(cruise_point(&pb, t, xn).h.abs() <= 1e-12 * (1.0 + t));
                    assert!(
                        (xn - xr).abs() <= 1e-9 * vs,
                        "{pb:?} t {t}: newton {xn} brent {xr}"
                    );
                    edges += 1;
                }
            }
        }
        assert!(roots > 1000 && edges > 500, "{roots} {edges}");
        assert_eq!(work.step2_fallback, 0);
    }
}
