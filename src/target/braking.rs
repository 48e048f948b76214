//! Braking distances under jerk and acceleration limits (one axis), the building block of
//! eqn (9).
//!
//! A *brake* takes one axis from `(v, a)` to rest `(0, 0)` with `|j| <= j_max` and
//! `|a| <= a_max`, with the least excursion: jerk towards full deceleration, hold `a_max` if it is
//! reached, then jerk back so that the acceleration reaches zero exactly when the velocity does.
//! For `v > 0` after bringing `a` to zero (`v + a|a|/(2 j) > 0`), the peak deceleration `a_p`
//! solves `v + (a² − 2 a_p²)/(2 j) = 0`, i.e. `a_p = sqrt(v j + a²/2)`; when `a_p > a_max` the
//! profile holds `−a_max` for `(v + (a² − 2 a_max²)/(2 j)) / a_max`. The velocity keeps its sign
//! until the end, so the end point is the extreme point of the brake.
//!
//! From `a = 0` the brake distance has a closed form and an inverse:
//! `d(v) = v·sqrt(v/j)` for `v <= a²_max/j`, else `d(v) = v/2·(a_max/j + v/a_max)`
//! (the deceleration is symmetric in time, so the mean speed is `v/2`). By time reversal,
//! `d(v)` is also the least distance in which an axis at rest reaches `v` with zero
//! acceleration: the *run-up* of a target that must be passed at speed `v`.
//!
//! All functions are pure, `f64` only, and do not allocate (hot-path safe).

use crate::Real;

/// Per-axis kinematic limits of one axis (a slice of the OTG limits B).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisLimits {
    /// Maximum velocity [m/s] (or [rad/s]), > 0.
    pub max_velocity: Real,
    /// Maximum acceleration [m/s²], > 0.
    pub max_acceleration: Real,
    /// Maximum jerk [m/s³], > 0.
    pub max_jerk: Real,
}

/// Position, velocity and acceleration after `t` seconds of constant jerk `j`.
#[inline]
fn integrate(t: Real, p: Real, v: Real, a: Real, j: Real) -> (Real, Real, Real) {
    (
        p + t * (v + t * (a / 2.0 + t * j / 6.0)),
        v + t * (a + t * j / 2.0),
        a + t * j,
    )
}

/// Distance travelled by the least-excursion brake from velocity `v >= 0` at zero
/// acceleration [m]. Closed form `d(v)` of the module docs.
#[inline]
pub fn brake_distance(v: Real, lim: &AxisLimits) -> Real {
    let v = v.max(0.0);
    let (a, j) = (lim.max_acceleration, lim.max_jerk);
    if v * j <= a * a {
        v * (v / j).sqrt()
    } else {
        0.5 * v * (a / j + v / a)
    }
}

/// The largest speed `v >= 0` (at zero acceleration) whose brake distance is at most `d` [m/s]
/// — the inverse of [`brake_distance`]; zero for `d <= 0`. Not capped by `max_velocity`.
#[inline]
pub fn max_speed_within(d: Real, lim: &AxisLimits) -> Real {
    if d.is_nan() || d <= 0.0 {
        return 0.0;
    }
    let (a, j) = (lim.max_acceleration, lim.max_jerk);
    let d_knee = a * a * a / (j * j);
    if d <= d_knee {
        (d * d * j).cbrt()
    } else {
        let h = a * a / (2.0 * j);
        -h + (h * h + 2.0 * a * d).sqrt()
    }
}

/// The constant-jerk phases `(duration, jerk)` of the least-excursion brake from `(v, a)`.
fn brake_phases(v: Real, a: Real, lim: &AxisLimits) -> [(Real, Real); 3] {
    let amax = lim.max_acceleration;
    let j = lim.max_jerk;
    let a = a.clamp(-amax, amax);
    // Velocity once the acceleration is brought to zero as fast as possible.
    let v_az = v + a * a.abs() / (2.0 * j);
    if v_az == 0.0 {
        // Only the acceleration needs removing: one jerk phase ends at rest.
        return [(a.abs() / j, -a.signum() * j), (0.0, 0.0), (0.0, 0.0)];
    }
    // Mirror so that the axis is moving forward.
    let s = v_az.signum();
    let (v, a) = (s * v, s * a);
    let ap_sq = v * j + a * a / 2.0;
    let (ap, hold) = if ap_sq <= amax * amax {
        (ap_sq.max(0.0).sqrt(), 0.0)
    } else {
        (amax, (v + (a * a - 2.0 * amax * amax) / (2.0 * j)) / amax)
    };
    [
        (((a + ap) / j).max(0.0), -s * j),
        (hold.max(0.0), 0.0),
        ((ap / j).max(0.0), s * j),
    ]
}

/// Displacement of the least-excursion brake from `(v, a)` to rest [m] (signed: positive when
/// the axis ends up ahead of where it started). `a` is clamped to `±max_acceleration`.
pub fn brake_displacement(v: Real, a: Real, lim: &AxisLimits) -> Real {
    let a = a.clamp(-lim.max_acceleration, lim.max_acceleration);
    let (mut p, mut v, mut a) = (0.0, v, a);
    for (t, j) in brake_phases(v, a, lim) {
        (p, v, a) = integrate(t, p, v, a, j);
    }
    p
}

/// The range `(min, max)` of displacements over the whole least-excursion brake from `(v, a)`
/// [m]; it contains 0 (the start). The end point is not always an extreme: when the
/// acceleration already points against the velocity (`v > 0 > v + a|a|/(2 j)`), the axis
/// still moves on until its velocity crosses zero, then comes back.
pub fn brake_range(v: Real, a: Real, lim: &AxisLimits) -> (Real, Real) {
    let a = a.clamp(-lim.max_acceleration, lim.max_acceleration);
    let (mut p, mut v, mut a) = (0.0, v, a);
    let (mut lo, mut hi) = (0.0 as Real, 0.0 as Real);
    for (t, j) in brake_phases(v, a, lim) {
        if t <= 0.0 {
            continue;
        }
        // Roots of v + a τ + j τ²/2 = 0 inside (0, t): velocity sign changes.
        let mut roots = [Real::NAN; 2];
        if j != 0.0 {
            let disc = a * a - 2.0 * j * v;
            if disc >= 0.0 {
                let sq = disc.sqrt();
                roots = [(-a - sq) / j, (-a + sq) / j];
            }
        } else if a != 0.0 {
            roots[0] = -v / a;
        }
        for tau in roots {
            if tau > 0.0 && tau < t {
                let q = integrate(tau, p, v, a, j).0;
                lo = lo.min(q);
                hi = hi.max(q);
            }
        }
        (p, v, a) = integrate(t, p, v, a, j);
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIM: AxisLimits = AxisLimits {
        max_velocity: 1.0,
        max_acceleration: 2.0,
        max_jerk: 10.0,
    };

    /// Brake simulated with a tiny step and bang-bang jerk: an independent reference.
    fn simulated_brake(v: Real, a: Real, lim: &AxisLimits) -> Real {
        let dt = 1e-6;
        let (mut p, mut v, mut a) = (0.0, v, a);
        for _ in 0..50_000_000 {
            let v_az = v + a * a.abs() / (2.0 * lim.max_jerk);
            if v.abs() < 1e-9 && a.abs() < lim.max_jerk * dt {
                break;
            }
            let j = if v_az > 0.0 {
                -lim.max_jerk
            } else {
                lim.max_jerk
            };
            let a_next = (a + j * dt).clamp(-lim.max_acceleration, lim.max_acceleration);
            let jj = (a_next - a) / dt;
            let (p2, v2, a2) = integrate(dt, p, v, a, jj);
            (p, v, a) = (p2, v2, a2);
        }
        p
    }

    #[test]
    fn closed_form_matches_the_general_brake_at_zero_acceleration() {
        for &v in &[0.0, 0.01, 0.2, 0.4, 0.41, 0.9, 3.0] {
            let d = brake_distance(v, &LIM);
            let g = brake_displacement(v, 0.0, &LIM);
            assert!((d - g).abs() < 1e-12, "v {v}: {d} vs {g}");
            assert!((brake_displacement(-v, 0.0, &LIM) + d).abs() < 1e-12);
        }
    }

    #[test]
    fn inverse_is_an_inverse() {
        for &v in &[1e-6, 0.05, 0.4, 0.41, 2.0, 30.0] {
            let d = brake_distance(v, &LIM);
            let back = max_speed_within(d, &LIM);
            assert!(
                (back - v).abs() < 1e-9 * (1.0 + v),
                "v {v} d {d} back {back}"
            );
        }
        assert_eq!(max_speed_within(0.0, &LIM), 0.0);
        assert_eq!(max_speed_within(-1.0, &LIM), 0.0);
        assert_eq!(max_speed_within(Real::NAN, &LIM), 0.0);
    }

    #[test]
    fn range_covers_the_forward_creep_before_reversal() {
        // Moving forward but already decelerating hard: creeps on, then ends behind.
        let (v, a) = (0.1, -2.0);
        let end = brake_displacement(v, a, &LIM);
        let (lo, hi) = brake_range(v, a, &LIM);
        assert!(end < 0.0, "{end}");
        assert!(hi > 0.0 && (lo - end).abs() < 1e-15, "{lo} {hi}");
        // Forward creep: v + a t + j t²/2 = 0 in phase 1 (jerk -j... here +j after mirroring).
        let dt = 1e-6;
        let (mut p, mut vv, mut aa, mut best) = (0.0, v, a, 0.0 as Real);
        for (t, j) in brake_phases(v, a, &LIM) {
            let n = (t / dt).ceil() as usize;
            for _ in 0..n {
                (p, vv, aa) = integrate(t / n as Real, p, vv, aa, j);
                best = best.max(p);
            }
        }
        assert!((best - hi).abs() < 1e-9, "{best} vs {hi}");
        assert_eq!(
            brake_range(0.5, 0.0, &LIM),
            (0.0, brake_distance(0.5, &LIM))
        );
    }

    #[test]
    fn general_brake_matches_a_fine_simulation() {
        for &(v, a) in &[
            (0.5, 0.0),
            (0.5, 1.5),
            (0.5, -1.5),
            (0.05, -1.9),
            (-0.3, 1.0),
            (0.0, 1.0),
            (1.0, 2.0),
        ] {
            let exact = brake_displacement(v, a, &LIM);
            let sim = simulated_brake(v, a, &LIM);
            assert!((exact - sim).abs() < 1e-5, "({v}, {a}): {exact} vs {sim}");
        }
    }
}
