//! A cheap proof that one DOF has no profile of a prescribed duration `T` (step 2 would fail):
//! the displacement `Δp` lies outside the range reachable in exactly `T` under the jerk limit
//! alone, which contains the range reachable under all the limits.
//!
//! ## Why the bounds are exact for the relaxation
//! Without velocity and acceleration limits, the trajectories from `(v0, a0)` that end in
//! `(vf, af)` after exactly `T` with `|j| ≤ J` form a convex set of jerk functions, and the end
//! position is linear in the jerk: the reachable displacements are an interval
//! `[P_min(T), P_max(T)]`. By Pontryagin's principle a maximizer of `p(T)` has the costate
//! `λ_a(t) = c2 − c1·t + t²/2`, a convex quadratic (no singular arc: that would need every
//! costate zero), so its jerk is `+J, −J, +J` with some segments possibly empty (the abnormal
//! case `λ_p = 0` gives `+J, −J` or `−J, +J`, also of this form); a minimizer is `−J, +J, −J`.
//! With the sign `s` of the pattern, the final acceleration fixes the middle segment
//! `t2 = (T − s·(af − a0)/J)/2` and the sum `t1 + t3 = T − t2`; the final velocity is then a
//! quadratic in `t1` with at most two roots, so `P_max` (`P_min`) is the largest (smallest) end
//! position among at most four closed-form profiles (no search).
//!
//! ## Tolerances
//! Step 2 accepts profiles that end within the final-state tolerances (position `p_tol`,
//! velocity and acceleration [`end_tolerances`]). The reachable set in `(v(T), p(T))` is
//! convex too, so `P_max(v)` is concave in the final velocity: its largest value over
//! `[vf − d, vf + d]` is at most `P_max(vf) + max |P_max(vf ± d) − P_max(vf)|`, which the proof
//! uses with `d` twice the velocity tolerance; the position margin is twice `p_tol` plus
//! `1e-9` of the problem's position scale (rounding, the acceleration tolerance). Where the
//! bound at any of the three velocities does not exist (the final velocity at the edge of
//! what `T` can reach) nothing is claimed, unless the final velocity is unreachable by more
//! than the margin.
//!
//! Cost: 6 quadratics (3 velocities × 2 patterns), each with 3 + 2 segment integrations. Used
//! before any step-2 search ([`infeasible`]): in a blocked interval whose limits are not
//! active (the common case of the tail), a failing step 2 costs this instead of every search.

use super::profile::integrate;
use super::roots::quadratic_roots;
use super::step1::{PositionProblem, end_tolerances};
use crate::Real;

/// The end `(p, v)` of the pattern `s·(J, −J, J)` with durations `t1`, `t2`, `S − t1`.
#[inline]
fn pattern_end(pb: &PositionProblem, sj: Real, t1: Real, t2: Real, sum: Real) -> (Real, Real) {
    let (p, v, a) = integrate(0.0, pb.v0, pb.a0, sj, t1);
    let (p, v, a) = integrate(p, v, a, -sj, t2);
    let (p, v, _) = integrate(p, v, a, sj, (sum - t1).max(0.0));
    (p, v)
}

/// The range of end velocities over `t1 ∈ [0, S]` of pattern `sj`, and the end positions of
/// the profiles ending at velocity `vt` (at most 2, `NAN` where none).
#[derive(Clone, Copy)]
struct Pattern {
    sj: Real,
    t2: Real,
    sum: Real,
    /// `v(t1) = c0 + c1·t1 + c2·t1²`.
    c: [Real; 3],
}

impl Pattern {
    fn new(pb: &PositionProblem, s: Real, t: Real) -> Option<Self> {
        let jm = pb.lim.j_max;
        let t2 = 0.5 * (t - s * (pb.af - pb.a0) / jm);
        let sum = t - t2;
        if !(t2 >= 0.0 && sum >= 0.0) {
            return None;
        }
        let sj = s * jm;
        let h = 0.5 * sum;
        let q0 = pattern_end(pb, sj, 0.0, t2, sum).1;
        let q1 = pattern_end(pb, sj, h, t2, sum).1;
        let q2 = pattern_end(pb, sj, sum, t2, sum).1;
        let c = if h > 0.0 {
            let c2 = (q0 - 2.0 * q1 + q2) / (2.0 * h * h);
            [q0, (q1 - q0) / h - c2 * h, c2]
        } else {
            [q0, 0.0, 0.0]
        };
        Some(Self { sj, t2, sum, c })
    }

    /// Smallest and largest end velocity over `t1 ∈ [0, S]`.
    fn velocity_range(&self) -> (Real, Real) {
        let v = |x: Real| self.c[0] + x * (self.c[1] + x * self.c[2]);
        let (mut lo, mut hi) = (v(0.0).min(v(self.sum)), v(0.0).max(v(self.sum)));
        if self.c[2] != 0.0 {
            let x = -0.5 * self.c[1] / self.c[2];
            if x > 0.0 && x < self.sum {
                lo = lo.min(v(x));
                hi = hi.max(v(x));
            }
        }
        (lo, hi)
    }

    /// Extreme end positions (min, max) of the profiles ending at velocity `vt`.
    fn positions(&self, pb: &PositionProblem, vt: Real) -> Option<(Real, Real)> {
        let (r, n) = quadratic_roots(self.c[2], self.c[1], self.c[0] - vt);
        let eps = 1e-12 * self.sum;
        let mut out: Option<(Real, Real)> = None;
        for &x in &r[..n] {
            if x >= -eps && x <= self.sum + eps {
                let (p, _) = pattern_end(pb, self.sj, x.clamp(0.0, self.sum), self.t2, self.sum);
                out = Some(out.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))));
            }
        }
        out
    }
}

/// `[P_min, P_max]` at end velocity `vt` over both patterns (`None`: no profile ends there).
fn reach(pats: &[Option<Pattern>; 2], pb: &PositionProblem, vt: Real) -> Option<(Real, Real)> {
    let mut out: Option<(Real, Real)> = None;
    for p in pats.iter().flatten() {
        if let Some((lo, hi)) = p.positions(pb, vt) {
            out = Some(out.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
        }
    }
    out
}

/// Whether DOF `pb` surely has no profile of duration `t` (without brake) within the
/// final-state tolerances: `false` means "not shown", never "feasible".
pub(crate) fn infeasible(pb: &PositionProblem, t: Real) -> bool {
    if t.is_nan() || t <= 0.0 {
        return false;
    }
    let l = &pb.lim;
    let (tv, ta) = end_tolerances(l, t);
    // The final acceleration cannot be reached in time.
    if (pb.af - pb.a0).abs() > l.j_max * t * (1.0 + 1e-12) + 4.0 * ta {
        return true;
    }
    let pats = [Pattern::new(pb, 1.0, t), Pattern::new(pb, -1.0, t)];
    if pats.iter().all(Option::is_none) {
        // Only within the acceleration tolerance of the shortest time to `af`: nothing shown.
        return false;
    }
    let scale = pb.dp.abs()
        + (pb.v0.abs() + pb.vf.abs()) * t
        + (pb.a0.abs() + pb.af.abs()) * t * t
        + l.j_max * t * t * t;
    // The band of final velocities: twice the tolerance, plus what the acceleration tolerance
    // can add over `t`.
    let d = 2.0 * tv + 2.0 * ta * t;
    // The final velocity cannot be reached in time (by more than the band).
    let mut v_lo = Real::INFINITY;
    let mut v_hi = Real::NEG_INFINITY;
    for p in pats.iter().flatten() {
        let (lo, hi) = p.velocity_range();
        v_lo = v_lo.min(lo);
        v_hi = v_hi.max(hi);
    }
    let v_margin = d + 1e-12 * (pb.v0.abs() + pb.vf.abs() + (pb.a0.abs() + l.j_max * t) * t);
    if pb.vf < v_lo - v_margin || pb.vf > v_hi + v_margin {
        return true;
    }
    let (Some(mid), Some(below), Some(above)) = (
        reach(&pats, pb, pb.vf),
        reach(&pats, pb, pb.vf - d),
        reach(&pats, pb, pb.vf + d),
    ) else {
        return false;
    };
    let p_margin = 2.0 * pb.p_tol + 2.0 * ta * t * t + 1e-9 * scale;
    let hi = mid.1 + (above.1 - mid.1).abs().max((below.1 - mid.1).abs());
    let lo = mid.0 - (above.0 - mid.0).abs().max((below.0 - mid.0).abs());
    pb.dp > hi + p_margin || pb.dp < lo - p_margin
}

#[cfg(test)]
mod tests {
    use super::super::calculator::CalculationWork;
    use super::super::input::Limits;
    use super::super::step1::step1;
    use super::super::step2::step2;
    use super::*;
    use crate::math::SplitMix;

    fn problem(r: &mut SplitMix) -> PositionProblem {
        let v_max = r.range([0.2, 3.0]);
        let a_max = r.range([0.2, 5.0]);
        let lim = Limits {
            v_max,
            v_min: -v_max,
            a_max,
            a_min: -a_max,
            j_max: r.range([0.5, 50.0]),
        };
        PositionProblem {
            v0: r.range([-v_max, v_max]),
            a0: r.range([-a_max, a_max]),
            vf: r.range([-v_max, v_max]),
            af: r.range([-a_max, a_max]) * f64::from(u8::from(r.range([0.0, 1.0]) < 0.5)),
            dp: r.range([-2.0, 2.0]),
            p_tol: 1e-8,
            lim,
            optimum_only: false,
        }
    }

    /// Soundness: a duration shown infeasible never has a profile step 2 finds, and the
    /// proof is not vacuous (it fires on a good share of the durations step 2 rejects).
    #[test]
    fn never_rejects_a_duration_step2_solves() {
        let mut r = SplitMix(11);
        let (mut proven, mut failed, mut solved) = (0, 0, 0);
        for _ in 0..4000 {
            let pb = problem(&mut r);
            let Some(s1) = step1(&pb) else { continue };
            let t_min = s1.t_min();
            for k in 0..8 {
                let t = t_min * (1.0 + 0.02 * (k as Real) + 0.3 * r.range([0.0, 1.0]) * k as Real);
                let found = step2(&pb, &s1, t, &mut CalculationWork::default()).is_some();
                let shown = infeasible(&pb, t);
                assert!(!(found && shown), "{pb:?} t = {t}");
                solved += usize::from(found);
                failed += usize::from(!found);
                proven += usize::from(shown);
            }
        }
        assert!(solved > 10_000, "{solved}");
        // Step 2 checks every profile it returns (the grid's pick was unchecked before
        // session 5, so a share of the failures counted as solved); the bound, which ignores
        // the velocity and acceleration limits, shows about one failure in eight.
        assert!(proven * 10 > failed, "{proven} of {failed}");
    }

    /// The bounds of the relaxation are attained: a rest-to-rest move of 1 with J = 1 in the
    /// minimal time 4·(1/2)^(1/3) (limits not active) is exactly at `P_max`.
    #[test]
    fn rest_to_rest_minimal_time_is_on_the_bound() {
        let lim = Limits {
            v_max: 10.0,
            v_min: -10.0,
            a_max: 10.0,
            a_min: -10.0,
            j_max: 1.0,
        };
        let mut pb = PositionProblem::rest_to_rest(1.0, lim);
        let t = 4.0 * 0.5_f64.powf(1.0 / 3.0);
        assert!(!infeasible(&pb, t));
        assert!(infeasible(&pb, t * (1.0 - 1e-4)));
        pb.dp = -1.0;
        assert!(!infeasible(&pb, t));
        assert!(infeasible(&pb, t * (1.0 - 1e-4)));
    }
}
