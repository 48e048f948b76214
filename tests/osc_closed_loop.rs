//! Closed loop against the exact plant (the model's own ABA, RK4 at 1 ms): tracking and limits.

mod osc_support;

use nalgebra::{Isometry3, Translation3, Vector3};
use osc_support::{DT, Q0, config, lwr, rms, run, tool_pose};
use otg_servo::osc::Osc;
use otg_servo::otg::CartesianReference;

#[test]
fn holding_the_start_pose_stays_put() {
    let model = lwr();
    let mut osc = Osc::new(&model, config()).unwrap();
    let pose = tool_pose(&model, &Q0);
    let r = run(&mut osc, &Q0, 500, |t| CartesianReference::at_rest(t, pose));
    assert_eq!(r.fallbacks, 0);
    let worst = r.position_errors.iter().cloned().fold(0.0, f64::max);
    assert!(worst < 1e-6, "worst error {worst} m");
}

/// A circle of radius 5 cm in the y-z plane at 0.5 Hz, entered smoothly: the phase is
/// φ(t) = ω (t − T_r sin(π t / T_r)/π)... — here a quintic ramp of the angular rate.
fn circle(center: Isometry3<f64>, t: f64) -> CartesianReference {
    let radius = 0.05;
    let omega = std::f64::consts::PI; // 0.5 Hz
    let ramp = 1.0; // [s] to reach full rate
    // Rate profile s(t) ∈ [0, 1] with s, ṡ, s̈ continuous: smoothstep of degree 5.
    let (s, s_dot, s_ddot) = if t >= ramp {
        (1.0, 0.0, 0.0)
    } else {
        let u = t / ramp;
        (
            u * u * u * (10.0 - 15.0 * u + 6.0 * u * u),
            30.0 * u * u * (1.0 - u) * (1.0 - u) / ramp,
            60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (ramp * ramp),
        )
    };
    // φ̇ = ω s(t); φ = ω ∫ s.
    let integral = if t >= ramp {
        // ∫₀^ramp s = ramp / 2.
        ramp / 2.0 + (t - ramp)
    } else {
        let u = t / ramp;
        ramp * (u.powi(4) * (2.5 - 3.0 * u + u * u))
    };
    let phi = omega * integral;
    let phi_dot = omega * s;
    let phi_ddot = omega * s_dot;
    let _ = s_ddot;
    let (sn, cs) = phi.sin_cos();
    // Offset so that the circle starts at the centre pose: p = c + r (0, sin φ, cos φ − 1).
    let p = center.translation.vector + radius * Vector3::new(0.0, sn, cs - 1.0);
    let v = radius * phi_dot * Vector3::new(0.0, cs, -sn);
    let a = radius
        * (phi_ddot * Vector3::new(0.0, cs, -sn) - phi_dot * phi_dot * Vector3::new(0.0, sn, cs));
    CartesianReference {
        time: t,
        pose: Isometry3::from_parts(Translation3::from(p), center.rotation),
        linear_velocity: v,
        angular_velocity: Vector3::zeros(),
        linear_acceleration: a,
        angular_acceleration: Vector3::zeros(),
    }
}

#[test]
fn a_smooth_circle_is_tracked_with_sub_millimetre_rms_error() {
    let model = lwr();
    let mut osc = Osc::new(&model, config()).unwrap();
    let centre = tool_pose(&model, &Q0);
    let r = run(&mut osc, &Q0, 3000, |t| circle(centre, t));
    assert_eq!(r.fallbacks, 0);
    let e = rms(&r.position_errors);
    let worst = r.position_errors.iter().cloned().fold(0.0, f64::max);
    println!(
        "circle: RMS {:.3e} m, max {:.3e} m, paths % (fast, active set, clarabel) {:.1?}",
        e,
        worst,
        r.path_shares()
    );
    assert!(e < 1e-3, "RMS error {e} m");
    assert!(r.max_torque_ratio <= 1.0 + 1e-9);
}

#[test]
fn a_step_is_tracked_without_torque_limit_violation() {
    let model = lwr();
    let mut osc = Osc::new(&model, config()).unwrap();
    let start = tool_pose(&model, &Q0);
    let mut goal = start;
    goal.translation.vector += Vector3::new(0.1, -0.05, 0.05);
    let r = run(&mut osc, &Q0, 2000, |t| {
        CartesianReference::at_rest(t, goal)
    });
    println!(
        "step: final error {:.3e} m, max torque ratio {:.3}, fallbacks {}, paths % (fast, active set, clarabel) {:.1?}",
        r.position_errors.last().unwrap(),
        r.max_torque_ratio,
        r.fallbacks,
        r.path_shares()
    );
    assert_eq!(r.fallbacks, 0);
    assert!(r.max_torque_ratio <= 1.0 + 1e-9);
    assert!(*r.position_errors.last().unwrap() < 1e-3);
    let _ = DT;
}
