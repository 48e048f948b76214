//! Properties of the braking distances (target::braking), against an independent oracle: the
//! time-optimal stop of the `rsruckig` velocity interface (target velocity and acceleration
//! zero) sweeps the same position range as our least-excursion brake.
//! Cases: `OTG_SERVO_TARGET_BRAKING_CASES` (default 256).

use otg_servo::target::AxisLimits;
use otg_servo::target::braking::{
    brake_displacement, brake_distance, brake_range, max_speed_within,
};
use proptest::prelude::*;
use rsruckig::prelude::*;

fn cases() -> u32 {
    std::env::var("OTG_SERVO_TARGET_BRAKING_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256)
}

fn limits() -> impl Strategy<Value = AxisLimits> {
    (0.1f64..3.0, 0.5f64..20.0, 5.0f64..500.0).prop_map(|(v, a, j)| AxisLimits {
        max_velocity: v,
        max_acceleration: a,
        max_jerk: j,
    })
}

/// Range swept by rsruckig's time-optimal stop from `(v, a)`, relative to the start.
fn oracle_range(v: f64, a: f64, lim: &AxisLimits) -> Option<(f64, f64)> {
    let mut otg = Ruckig::<1, ThrowErrorHandler>::new(None, 0.001);
    let mut input = InputParameter::<1>::new(None);
    let mut output = OutputParameter::<1>::new(None);
    input.control_interface = ControlInterface::Velocity;
    input.current_velocity[0] = v;
    input.current_acceleration[0] = a;
    input.max_velocity[0] = 100.0;
    input.max_acceleration[0] = lim.max_acceleration;
    input.max_jerk[0] = lim.max_jerk;
    otg.update(&input, &mut output).ok()?;
    let ext = output.trajectory.get_position_extrema();
    Some((ext[0].min, ext[0].max))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn distance_is_monotone_and_inverted(lim in limits(), v in 0.0f64..5.0, dv in 1e-6f64..1.0) {
        let d = brake_distance(v, &lim);
        prop_assert!(d >= 0.0);
        prop_assert!(brake_distance(v + dv, &lim) > d);
        let back = max_speed_within(d, &lim);
        prop_assert!((back - v).abs() <= 1e-9 * (1.0 + v), "v {} back {}", v, back);
    }

    #[test]
    fn range_contains_start_and_end(lim in limits(), v in -3.0f64..3.0, s in -1.0f64..1.0) {
        let a = s * lim.max_acceleration;
        let (lo, hi) = brake_range(v, a, &lim);
        let end = brake_displacement(v, a, &lim);
        prop_assert!(lo <= 0.0 && hi >= 0.0);
        prop_assert!(lo <= end + 1e-15 && end <= hi + 1e-15);
    }

    #[test]
    fn range_matches_the_time_optimal_stop(lim in limits(), v in -3.0f64..3.0, s in -1.0f64..1.0) {
        let a = s * lim.max_acceleration;
        let (lo, hi) = brake_range(v, a, &lim);
        let oracle = oracle_range(v, a, &lim);
        prop_assert!(oracle.is_some(), "oracle failed for v {} a {}", v, a);
        let (olo, ohi) = oracle.unwrap_or_default();
        let tol = 1e-9 * (1.0 + hi.abs() + lo.abs());
        prop_assert!((lo - olo).abs() <= tol && (hi - ohi).abs() <= tol,
            "v {} a {}: ours [{}, {}], oracle [{}, {}]", v, a, lo, hi, olo, ohi);
    }
}
