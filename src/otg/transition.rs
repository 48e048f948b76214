//! Time-optimal velocity transitions: from `(v0, a0)` to `(vt, at)` with the jerk at its limit,
//! an acceleration plateau at the limit if needed, and no position constraint.
//!
//! Pattern: jerk `+J` up to a peak acceleration `ap ≥ max(a0, at)` (plateau at `a_max` when the
//! peak would exceed it), then `-J` down to `at` (or the mirror image). These are the halves of
//! every position profile of step 1 (to and from the peak velocity) and the whole profile of
//! the velocity interface.

use super::profile::integrate;
use crate::Real;

/// Up to three constant-jerk segments and their totals.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Transition {
    /// Jerks of the three segments [unit/s³].
    pub j: [Real; 3],
    /// Durations of the three segments [s] (some may be 0).
    pub t: [Real; 3],
    /// Total duration [s].
    pub duration: Real,
    /// Displacement from a start at velocity `v0` [unit].
    pub displacement: Real,
}

/// The time-optimal transition `(v0, a0) → (vt, at)` under `a_min < 0 < a_max`, jerk `jm`.
///
/// Requires `a_min ≤ a0, at ≤ a_max` (the brake guarantees it for `a0`).
#[inline]
pub(crate) fn transition(
    v0: Real,
    a0: Real,
    vt: Real,
    at: Real,
    a_max: Real,
    a_min: Real,
    jm: Real,
) -> Transition {
    let dv = vt - v0;
    let direct = (a0 + at) * 0.5 * (at - a0).abs() / jm;
    let up = dv >= direct;
    let (s, lim) = if up { (1.0, a_max) } else { (-1.0, -a_min) };
    // Mirror to the up case.
    let (b0, bt, dvs) = (s * a0, s * at, s * dv);
    let lo = b0.max(bt);
    let sq = 0.5 * (b0 * b0 + bt * bt) + jm * dvs;
    let mut ap = if sq > 0.0 { sq.sqrt() } else { 0.0 };
    if ap < lo {
        ap = lo;
    }
    let (t0, t1, t2);
    if ap > lim {
        t0 = ((lim - b0) / jm).max(0.0);
        t2 = ((lim - bt) / jm).max(0.0);
        t1 = ((dvs - (2.0 * lim * lim - b0 * b0 - bt * bt) / (2.0 * jm)) / lim).max(0.0);
    } else {
        t0 = ((ap - b0) / jm).max(0.0);
        t1 = 0.0;
        t2 = ((ap - bt) / jm).max(0.0);
    }
    let j = [s * jm, 0.0, -s * jm];
    let t = [t0, t1, t2];
    let (mut p, mut v, mut a) = (0.0, v0, a0);
    for k in 0..3 {
        (p, v, a) = integrate(p, v, a, j[k], t[k]);
    }
    let _ = (v, a);
    Transition {
        j,
        t,
        duration: t0 + t1 + t2,
        displacement: p,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn end(tr: &Transition, v0: Real, a0: Real) -> (Real, Real) {
        let (mut p, mut v, mut a) = (0.0, v0, a0);
        for k in 0..3 {
            (p, v, a) = integrate(p, v, a, tr.j[k], tr.t[k]);
        }
        assert!((p - tr.displacement).abs() < 1e-12);
        (v, a)
    }

    #[test]
    fn reaches_its_target() {
        let cases = [
            (0.0, 0.0, 1.0, 0.0),
            (0.0, 0.0, -3.0, 0.0),
            (0.5, 0.8, 0.2, -0.3),
            (-0.5, -0.9, 2.0, 0.5),
            (0.0, 0.5, 0.1, 0.0),
        ];
        for (v0, a0, vt, at) in cases {
            let tr = transition(v0, a0, vt, at, 1.0, -1.0, 2.0);
            let (v, a) = end(&tr, v0, a0);
            assert!(
                (v - vt).abs() < 1e-12 && (a - at).abs() < 1e-12,
                "{v0} {a0} {vt} {at}"
            );
        }
    }

    #[test]
    fn rest_to_rest_known_time() {
        // 0 → 1 with a = j = 1: plateau-free peak a = 1, t = 2 s.
        let tr = transition(0.0, 0.0, 1.0, 0.0, 1.0, -1.0, 1.0);
        assert!((tr.duration - 2.0).abs() < 1e-14);
        assert!((tr.displacement - 1.0).abs() < 1e-14);
    }
}
