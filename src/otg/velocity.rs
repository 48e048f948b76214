//! The velocity interface: reach a target velocity and acceleration (no position target).
//!
//! Step 1 is the time-optimal [`transition`]. Step 2, for a prescribed duration `T`, keeps the
//! three-segment pattern `s·J, 0, −s·J` with a plateau at a free acceleration `ap`: with
//! `t0 = s(ap − a0)/J`, `t2 = s(ap − af)/J`, `t1 = T − t0 − t2 ≥ 0`, the velocity change is a
//! quadratic in `ap`: `ap² − ap (s J T + a0 + af) + (a0² + af²)/2 + s J Δv = 0`. When the
//! plateau lies between `a0` and `af`, both jerks have the same sign and `ap` is linear in `Δv`.

use super::input::Limits;
use super::transition::{Transition, transition};
use crate::Real;

/// Time-optimal velocity-interface profile.
pub(crate) fn velocity_step1(v0: Real, a0: Real, vf: Real, af: Real, l: &Limits) -> Transition {
    transition(v0, a0, vf, af, l.a_max, l.a_min, l.j_max)
}

/// Durations at which the velocity-interface patterns start to be feasible (the feasible
/// durations are a union of intervals starting there; infinite where a pattern never is):
/// the time-optimal profile forced to either jerk direction, and the two ends of the
/// monotone pattern.
pub(crate) fn velocity_candidates(v0: Real, a0: Real, vf: Real, af: Real, l: &Limits) -> [Real; 4] {
    let jm = l.j_max;
    let dv = vf - v0;
    let mut out = [Real::INFINITY; 4];
    for (k, s) in [1.0, -1.0].into_iter().enumerate() {
        let (b0, bf, w) = (s * a0, s * af, s * dv);
        let lim = if s > 0.0 { l.a_max } else { -l.a_min };
        let sq = 0.5 * (b0 * b0 + bf * bf) + jm * w;
        if sq < 0.0 {
            continue;
        }
        let bp = sq.sqrt();
        if bp < b0.max(bf) {
            continue;
        }
        out[k] = if bp <= lim {
            (2.0 * bp - b0 - bf) / jm
        } else {
            let t1 = (w - (2.0 * lim * lim - b0 * b0 - bf * bf) / (2.0 * jm)) / lim;
            (2.0 * lim - b0 - bf) / jm + t1.max(0.0)
        };
    }
    let s = if af >= a0 { 1.0 } else { -1.0 };
    let base = (af - a0).abs() / jm;
    let rest = dv - s * (af * af - a0 * a0) / (2.0 * jm);
    for (k, ap) in [a0, af].into_iter().enumerate() {
        if ap != 0.0 {
            let t1 = rest / ap;
            if t1 >= 0.0 {
                out[2 + k] = base + t1;
            }
        }
    }
    out
}

/// Velocity-interface profile of duration `t`; `None` if the pattern has no solution.
pub(crate) fn velocity_step2(
    v0: Real,
    a0: Real,
    vf: Real,
    af: Real,
    l: &Limits,
    t: Real,
) -> Option<Transition> {
    let jm = l.j_max;
    let dv = vf - v0;
    let tol = 1e-12 * (1.0 + t);
    for s in [1.0, -1.0] {
        // Mirror to s = +1: b = s a, w = s Δv; plateau b_p ≥ max(b0, bf), ≤ limit.
        let (b0, bf, w) = (s * a0, s * af, s * dv);
        let lim = if s > 0.0 { l.a_max } else { -l.a_min };
        let bsum = jm * t + b0 + bf;
        let c = 0.5 * (b0 * b0 + bf * bf) + jm * w;
        let mut disc = bsum * bsum - 4.0 * c;
        if disc < 0.0 {
            // At the left end of the feasible durations the root is double: keep rounding-level
            // negative discriminants.
            if disc > -1e-12 * (bsum * bsum + 4.0 * c.abs()) {
                disc = 0.0;
            } else {
                continue;
            }
        }
        let sq = disc.sqrt();
        for bp in [0.5 * (bsum - sq), 0.5 * (bsum + sq)] {
            let t0 = (bp - b0) / jm;
            let t2 = (bp - bf) / jm;
            let t1 = t - t0 - t2;
            if t0 < -tol || t2 < -tol || t1 < -tol || bp > lim * (1.0 + 1e-12) {
                continue;
            }
            let (t0, t2) = (t0.max(0.0), t2.max(0.0));
            return Some(Transition {
                j: [s * jm, 0.0, -s * jm],
                t: [t0, (t - t0 - t2).max(0.0), t2],
                duration: t,
                displacement: 0.0,
            });
        }
    }
    // Monotone pattern: jerk s, plateau at ap between a0 and af, jerk s (t1 = T − |af − a0|/J).
    let s = if af >= a0 { 1.0 } else { -1.0 };
    let t1 = t - (af - a0).abs() / jm;
    if t1 > 0.0 {
        let ap = (dv - (af * af - a0 * a0) / (2.0 * jm) * s) / t1;
        let (lo, hi) = if a0 <= af { (a0, af) } else { (af, a0) };
        if ap >= lo - 1e-12 * (1.0 + lo.abs()) && ap <= hi + 1e-12 * (1.0 + hi.abs()) {
            let ap = ap.clamp(lo, hi);
            return Some(Transition {
                j: [s * jm, 0.0, s * jm],
                t: [(ap - a0).abs() / jm, t1, (af - ap).abs() / jm],
                duration: t,
                displacement: 0.0,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::super::profile::integrate;
    use super::*;

    #[test]
    fn stretched_velocity_change() {
        let l = Limits {
            v_max: 1.0,
            v_min: -1.0,
            a_max: 1.0,
            a_min: -1.0,
            j_max: 1.0,
        };
        let t1 = velocity_step1(0.0, 0.0, 0.5, 0.0, &l);
        for t in [t1.duration, t1.duration + 0.1, 5.0, 50.0] {
            let tr = velocity_step2(0.0, 0.0, 0.5, 0.0, &l, t).unwrap();
            let (mut p, mut v, mut a) = (0.0, 0.0, 0.0);
            for k in 0..3 {
                (p, v, a) = integrate(p, v, a, tr.j[k], tr.t[k]);
            }
            let _ = p;
            assert!((v - 0.5).abs() < 1e-12 && a.abs() < 1e-12, "{t}: {v} {a}");
            assert!((tr.t.iter().sum::<Real>() - t).abs() < 1e-12);
        }
    }
}
