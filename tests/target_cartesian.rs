//! The Cartesian OTG (`otg::cartesian`): exponential coordinates of the orientation, their
//! left Jacobian, and the conversion of the 6-DOF OTG output to `CartesianReference`.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use otg_servo::Real;
use otg_servo::otg::cartesian::{
    CartesianOtg, CartesianOtgConfig, left_jacobian, orientation_coordinates,
    orientation_from_coordinates,
};
use otg_servo::target::{Adaptation, AxisLimits, CartesianLimits, TargetCommand, Verdict};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn config() -> CartesianOtgConfig {
    CartesianOtgConfig {
        cycle_time: 0.001,
        position_limits: CartesianLimits {
            axes: [AxisLimits {
                max_velocity: 1.0,
                max_acceleration: 5.0,
                max_jerk: 50.0,
            }; 3],
        },
        orientation_limits: [AxisLimits {
            max_velocity: 2.0,
            max_acceleration: 10.0,
            max_jerk: 100.0,
        }; 3],
        // Tool pointing down: 180° about the base x axis.
        reference_orientation: UnitQuaternion::from_axis_angle(
            &Vector3::x_axis(),
            std::f64::consts::PI,
        ),
    }
}

#[test]
fn coordinates_round_trip() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let r = config().reference_orientation;
    for _ in 0..1000 {
        let theta = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0)) * 1.7;
        let q = orientation_from_coordinates(&theta, &r);
        let back = orientation_coordinates(&q, &r);
        assert!((back - theta).norm() < 1e-12, "{theta} -> {back}");
    }
}

/// ω = J_l(θ) θ̇ against a finite difference of R(t) = exp(θ(t)) R_ref.
#[test]
fn left_jacobian_gives_the_angular_velocity() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let r = config().reference_orientation;
    for _ in 0..200 {
        let th = Vector3::from_fn(|_, _| rng.random_range(-1.5..1.5));
        let dth = Vector3::from_fn(|_, _| rng.random_range(-2.0..2.0));
        let h = 1e-6;
        let q1 = orientation_from_coordinates(&(th - dth * h), &r);
        let q2 = orientation_from_coordinates(&(th + dth * h), &r);
        let omega_fd = (q2 * q1.inverse()).scaled_axis() / (2.0 * h);
        let omega = left_jacobian(&th) * dth;
        assert!(
            (omega - omega_fd).norm() < 1e-6 * (1.0 + omega.norm()),
            "{omega} vs {omega_fd}"
        );
    }
    // Near zero the series is used and agrees with the identity.
    assert!(
        (left_jacobian(&Vector3::new(1e-9, 0.0, 0.0)) - nalgebra::Matrix3::identity()).norm()
            < 1e-9
    );
}

fn command(t: Real, p: Vector3<Real>, q: Option<UnitQuaternion<Real>>) -> TargetCommand {
    TargetCommand {
        time: t,
        position: p,
        velocity: Vector3::zeros(),
        acceleration: Vector3::zeros(),
        orientation: q,
        verdict: Verdict::Tracking,
        adaptation: Adaptation::Unchanged,
    }
}

/// From rest to a target pose: eqn (4) per DOF every cycle, the reference is consistent with
/// finite differences of itself, and the pose is reached.
#[test]
fn reaches_a_target_pose_and_the_reference_is_consistent() {
    let cfg = config();
    let start = Isometry3::from_parts(
        Translation3::new(-0.45, 0.0, 0.53),
        cfg.reference_orientation,
    );
    let goal_q = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5) * cfg.reference_orientation;
    let goal_p = Vector3::new(-0.2, 0.3, 0.7);
    let mut otg = CartesianOtg::new(cfg, 0.0, &start);
    let mut prev = otg.reference();
    let mut prev2 = prev;
    for i in 0..3000 {
        let (r, _status) = otg.update(&command(i as Real * 0.001, goal_p, Some(goal_q)));
        // Angular velocity vs finite difference of the orientation (second order, centred).
        if i >= 2 {
            let dt = 0.001;
            let w_fd = (r.pose.rotation * prev2.pose.rotation.inverse()).scaled_axis() / (2.0 * dt);
            assert!(
                (w_fd - prev.angular_velocity).norm() < 2e-3,
                "cycle {i}: {w_fd} vs {}",
                prev.angular_velocity
            );
            let a_fd = (r.angular_velocity - prev2.angular_velocity) / (2.0 * dt);
            assert!(
                (a_fd - prev.angular_acceleration).norm() < 5e-2,
                "cycle {i}: {a_fd} vs {}",
                prev.angular_acceleration
            );
            let v_fd = (r.pose.translation.vector - prev2.pose.translation.vector) / (2.0 * dt);
            assert!((v_fd - prev.linear_velocity).norm() < 1e-4);
        }
        // Position-DOF limits.
        for k in 0..3 {
            assert!(r.linear_velocity[k].abs() <= 1.0 + 1e-9);
            assert!(r.linear_acceleration[k].abs() <= 5.0 + 1e-9);
            assert!(
                (r.linear_acceleration[k] - prev.linear_acceleration[k]).abs()
                    <= 50.0 * 0.001 + 1e-9
            );
        }
        prev2 = prev;
        prev = r;
    }
    let r = otg.reference();
    assert!((r.pose.translation.vector - goal_p).norm() < 1e-7);
    assert!(r.pose.rotation.angle_to(&goal_q) < 1e-7);
    assert!(r.linear_velocity.norm() < 1e-7 && r.angular_velocity.norm() < 1e-7);
    // An orientation-less command keeps the orientation target.
    let (r2, _) = otg.update(&command(3.0, goal_p, None));
    assert!(r2.pose.rotation.angle_to(&goal_q) < 1e-7);
    assert_eq!(otg.position_state().position, r2.pose.translation.vector);
}
