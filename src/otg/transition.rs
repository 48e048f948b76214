//! Time-optimal velocity transitions: from `(v0, a0)` to `(vt, at)` with the jerk at its limit,
//! an acceleration plateau at the limit if needed, and no position constraint.
//!
//! Pattern: jerk `+J` up to a peak acceleration `ap ≥ max(a0, at)` (plateau at `a_max` when the
//! peak would exceed it), then `-J` down to `at` (or the mirror image). These are the halves of
//! every position profile of step 1 (to and from the peak velocity) and the whole profile of
//! the velocity interface.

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

/// `x` if positive, else `+0`: one `maxsd`, where `f64::max` adds the NaN handling of IEEE
/// `maxNum` (four more instructions, three times per transition). The same value as
/// `x.max(0.0)` for every `x` including NaN (both give 0); only a `-0` becomes `+0`, a sign of
/// zero that no comparison, sum or product of the transition's durations can tell apart.
#[inline(always)]
fn non_negative(x: Real) -> Real {
    if x > 0.0 { x } else { 0.0 }
}

/// The direction case split of every time-optimal transition `(v0, a0) → (vt, at)`: up when
/// the velocity change `dv` exceeds the direct change `direct = (a0 + at)·|at − a0|/(2J)`.
/// At `dv = direct` the transition is one jerk segment from `a0` to `at`, which only the
/// direction of `a0 + at` (`sum`) writes with its peak at `a0` or `at`: the other one's peak
/// is `√sq` with `sq` at zero, so the rounding of `sq` becomes `√ε` in the durations, or, with
/// `a0`, `at` of one sign, it passes zero twice (a longer profile). Used by [`transition`],
/// the peak family's halves and the turn families' inner transition alike.
#[inline(always)]
pub(crate) fn goes_up(dv: Real, direct: Real, sum: Real) -> bool {
    (dv > direct) | ((dv == direct) & (sum >= 0.0))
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
    let inv_j = 1.0 / jm;
    let direct = (a0 + at) * 0.5 * (at - a0).abs() * inv_j;
    let up = goes_up(dv, direct, a0 + at);
    // The direction and the plateau are selected by value, not by branches: which case a
    // transition is in depends on the data (mispredicted about once in two calls), and every
    // case takes the same few operations.
    let (s, lim) = [(-1.0, -a_min), (1.0, a_max)][usize::from(up)];
    // Mirror to the up case.
    let (b0, bt, dvs) = (s * a0, s * at, s * dv);
    let lo = b0.max(bt);
    let sq = 0.5 * (b0 * b0 + bt * bt) + jm * dvs;
    let mut ap = if sq > 0.0 { sq.sqrt() } else { 0.0 };
    if ap < lo {
        ap = lo;
    }
    // With a plateau the peak is the limit and the plateau lasts `t1`; without, the peak is
    // `ap` and `t1 = 0`. `t0` and `t2` have one formula in the peak for both.
    let plateau = ap > lim;
    let peak = if plateau { lim } else { ap };
    let t0 = non_negative((peak - b0) * inv_j);
    let t2 = non_negative((peak - bt) * inv_j);
    let t1_plateau =
        non_negative((dvs - (2.0 * peak * peak - b0 * b0 - bt * bt) * (0.5 * inv_j)) / peak);
    let t1 = if plateau { t1_plateau } else { 0.0 };
    // Displacement in closed form: a segment of jerk `j` and duration `τ` from velocity `v`
    // to `v'` moves `τ·(v + v')/2 − j·τ³/12`; the velocities follow from the mean
    // accelerations of the segments (the same state as integrating them one by one).
    let ap_s = s * peak;
    let v1 = v0 + 0.5 * (a0 + ap_s) * t0;
    let v2 = v1 + ap_s * t1;
    let v3 = v2 + 0.5 * (ap_s + at) * t2;
    let cubes = (t2 * t2 * t2 - t0 * t0 * t0) * (s * jm / 12.0);
    let displacement = 0.5 * (t0 * (v0 + v1) + t1 * (v1 + v2) + t2 * (v2 + v3)) + cubes;
    Transition {
        j: [s * jm, 0.0, -s * jm],
        t: [t0, t1, t2],
        duration: t0 + t1 + t2,
        displacement,
    }
}

#[cfg(test)]
mod tests {
    use super::super::profile::integrate;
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
    fn closed_form_displacement_matches_integration() {
        // The closed-form displacement against integrating the three segments one by one,
        // on random transitions of every case (up / down, with and without plateau).
        let mut r = crate::math::SplitMix(3);
        let mut plateaus = 0;
        for _ in 0..20_000 {
            let a_max = r.range([0.05, 5.0]);
            let a_min = -r.range([0.05, 5.0]);
            let jm = r.range([0.1, 50.0]);
            let v0 = r.range([-3.0, 3.0]);
            let vt = r.range([-3.0, 3.0]);
            let a0 = r.range([a_min, a_max]);
            let at = r.range([a_min, a_max]);
            let tr = transition(v0, a0, vt, at, a_max, a_min, jm);
            let (mut p, mut v, mut a) = (0.0, v0, a0);
            for k in 0..3 {
                (p, v, a) = integrate(p, v, a, tr.j[k], tr.t[k]);
            }
            let scale = (v0.abs() + vt.abs() + a_max - a_min) * tr.duration + 1.0;
            assert!(
                (p - tr.displacement).abs() <= 1e-13 * scale,
                "{v0} {a0} {vt} {at} {a_max} {a_min} {jm}: {p} vs {}",
                tr.displacement
            );
            assert!(
                (v - vt).abs() <= 1e-11 * (1.0 + jm * tr.duration),
                "{v} {vt}"
            );
            assert!(
                (a - at).abs() <= 1e-11 * (1.0 + jm * tr.duration),
                "{a} {at}"
            );
            plateaus += usize::from(tr.t[1] > 0.0);
        }
        assert!(plateaus > 1000, "{plateaus}");
    }

    /// `non_negative` against `f64::max`: the same transitions, bit for bit, on random
    /// problems of every case (clamped durations included), and the same value for NaN.
    #[test]
    fn non_negative_is_max_with_zero() {
        assert_eq!(
            non_negative(Real::NAN).to_bits(),
            Real::NAN.max(0.0).to_bits()
        );
        for x in [
            -1.0,
            -1e-300,
            0.0,
            1e-300,
            2.5,
            Real::INFINITY,
            Real::NEG_INFINITY,
        ] {
            assert_eq!(non_negative(x).to_bits(), x.max(0.0).to_bits(), "{x}");
        }
        let reference = |x: Real| x.max(0.0);
        let mut r = crate::math::SplitMix(17);
        let mut clamped = 0;
        for _ in 0..20_000 {
            let a_max = r.range([0.05, 5.0]);
            let a_min = -r.range([0.05, 5.0]);
            let jm = r.range([0.1, 50.0]);
            let v0 = r.range([-3.0, 3.0]);
            // Every third target equal to the start: zero and clamped durations.
            let vt = if r.uniform() < 0.3 {
                v0
            } else {
                r.range([-3.0, 3.0])
            };
            let a0 = r.range([a_min, a_max]);
            let at = if r.uniform() < 0.3 {
                a0
            } else {
                r.range([a_min, a_max])
            };
            let tr = transition(v0, a0, vt, at, a_max, a_min, jm);
            // The same arithmetic with `f64::max`.
            let inv_j = 1.0 / jm;
            let direct = (a0 + at) * 0.5 * (at - a0).abs() * inv_j;
            let up = goes_up(vt - v0, direct, a0 + at);
            let (s, lim) = if up { (1.0, a_max) } else { (-1.0, -a_min) };
            let (b0, bt, dvs) = (s * a0, s * at, s * (vt - v0));
            let sq = 0.5 * (b0 * b0 + bt * bt) + jm * dvs;
            let mut ap = if sq > 0.0 { sq.sqrt() } else { 0.0 };
            if ap < b0.max(bt) {
                ap = b0.max(bt);
            }
            let t = if ap > lim {
                [
                    reference((lim - b0) * inv_j),
                    reference((dvs - (2.0 * lim * lim - b0 * b0 - bt * bt) * (0.5 * inv_j)) / lim),
                    reference((lim - bt) * inv_j),
                ]
            } else {
                [
                    reference((ap - b0) * inv_j),
                    0.0,
                    reference((ap - bt) * inv_j),
                ]
            };
            for k in 0..3 {
                assert_eq!(
                    tr.t[k].to_bits(),
                    t[k].to_bits(),
                    "{v0} {a0} {vt} {at}: {k}"
                );
            }
            clamped += usize::from(tr.t.contains(&0.0));
        }
        assert!(clamped > 1000, "{clamped}");
    }

    #[test]
    fn the_tie_is_one_jerk_segment() {
        // At `vt − v0 = direct` the transition is the one jerk segment from `a0` to `at`
        // (duration `|at − a0|/J`); the tie's direction is that of `a0 + at` (the other one
        // passes zero twice when `a0`, `at` share a sign, or takes `√sq` of a rounding-level
        // `sq`). Equal states (every fourth draw) need nothing.
        let mut r = crate::math::SplitMix(17);
        let mut same_sign = 0;
        for _ in 0..20_000 {
            let a_max = r.range([0.05, 5.0]);
            let a_min = -r.range([0.05, 5.0]);
            let jm = r.range([0.1, 50.0]);
            let v0 = r.range([-3.0, 3.0]);
            let a0 = r.range([a_min, a_max]);
            let at = if r.uniform() < 0.25 {
                a0
            } else {
                r.range([a_min, a_max])
            };
            let direct = (a0 + at) * 0.5 * (at - a0).abs() * (1.0 / jm);
            let vt = v0 + direct;
            if vt - v0 != direct {
                continue;
            }
            same_sign += usize::from(a0 * at > 0.0);
            let tr = transition(v0, a0, vt, at, a_max, a_min, jm);
            let one = (at - a0).abs() / jm;
            assert!(
                (tr.duration - one).abs() <= 1e-12 * (1.0 + one),
                "{v0} {a0} {vt} {at} {jm}: {} instead of {one}",
                tr.duration
            );
        }
        assert!(same_sign > 5_000, "{same_sign}");
    }

    #[test]
    fn rest_to_rest_known_time() {
        // 0 → 1 with a = j = 1: plateau-free peak a = 1, t = 2 s.
        let tr = transition(0.0, 0.0, 1.0, 0.0, 1.0, -1.0, 1.0);
        assert!((tr.duration - 2.0).abs() < 1e-14);
        assert!((tr.displacement - 1.0).abs() < 1e-14);
    }
}
