#![cfg(feature = "vision")]
//! Camera-to-base calibration from point pairs (Kabsch / SVD).
//!
//! 1. Seeded random suite (`OTG_SERVO_VISION_CALIBRATION_CASES`, default 300): a random rigid
//!    transform, 12–30 robot positions in a 0.6 m cube, vision points with σ = 2 mm noise per
//!    axis. Stated tolerance: rotation error < 0.8° and workspace mapping error < 5 mm (the
//!    first-order rotation error per axis is σ / (spread √N) ≤ 0.19° here, spread 0.17 m, so
//!    the angle's norm stays below ~2.5 × √3 × 0.19°), and the RMS residual consistent with
//!    the noise (within 0.6–1.3 × σ √3).
//! 2. Exact data: recovery to 1e-9.
//! 3. The paper's procedure end to end: the tracker, calibrated only camera-to-camera, measures
//!    the ball at 20 end-effector positions; the fit recovers `T_base_cam1` of the example rig.

mod vision_common;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use otg_servo::Real;
use otg_servo::vision::{
    CalibrationError, StereoFrame, StereoRig, StereoSource, Verdict, fit_rigid_transform,
};
use vision_common::{cases, uniform};

fn gaussian(u: &mut impl FnMut() -> Real) -> Real {
    (-2.0 * (1.0 - u()).ln()).sqrt() * (std::f64::consts::TAU * u()).cos()
}

fn random_transform(u: &mut impl FnMut() -> Real) -> Isometry3<Real> {
    let axis = Vector3::new(gaussian(u), gaussian(u), gaussian(u));
    let rotation =
        UnitQuaternion::from_scaled_axis(axis.normalize() * (std::f64::consts::PI * u()));
    let t = Vector3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 4.0;
    Isometry3::from_parts(Translation3::from(t), rotation)
}

#[test]
fn recovers_random_transforms_from_noisy_pairs_within_tolerance() {
    let n = cases("OTG_SERVO_VISION_CALIBRATION_CASES", 300);
    let mut u = uniform(0xCA1);
    let sigma = 0.002;
    let (mut worst_angle, mut worst_map): (Real, Real) = (0.0, 0.0);
    for case in 0..n {
        let truth = random_transform(&mut u);
        let count = 12 + (u() * 19.0) as usize;
        let robot: Vec<Point3<Real>> = (0..count)
            .map(|_| Point3::new(0.3 + 0.6 * u(), -0.3 + 0.6 * u(), 0.2 + 0.6 * u()))
            .collect();
        let vision: Vec<Point3<Real>> = robot
            .iter()
            .map(|r| {
                truth.inverse_transform_point(r)
                    + Vector3::new(gaussian(&mut u), gaussian(&mut u), gaussian(&mut u)) * sigma
            })
            .collect();
        let fit =
            fit_rigid_transform(&vision, &robot).unwrap_or_else(|e| panic!("case {case}: {e}"));
        let angle = fit
            .transform
            .rotation
            .angle_to(&truth.rotation)
            .to_degrees();
        let map = robot
            .iter()
            .map(|r| {
                let v = truth.inverse_transform_point(r);
                (fit.transform * v - r).norm()
            })
            .fold(0.0, Real::max);
        worst_angle = worst_angle.max(angle);
        worst_map = worst_map.max(map);
        assert!(angle < 0.8, "case {case}: rotation error {angle}°");
        assert!(map < 0.005, "case {case}: mapping error {map} m");
        let expected = sigma * 3.0_f64.sqrt();
        let ratio = fit.rms_residual / expected;
        assert!(
            (0.6..1.3).contains(&ratio),
            "case {case}: residual {} vs noise {expected}",
            fit.rms_residual
        );
        assert!(
            (fit.transform
                .rotation
                .to_rotation_matrix()
                .matrix()
                .determinant()
                - 1.0)
                .abs()
                < 1e-9
        );
    }
    println!(
        "{n} cases: worst rotation error {worst_angle:.3}°, worst mapping error {:.2} mm",
        worst_map * 1e3
    );
}

#[test]
fn exact_pairs_are_recovered_exactly_even_when_coplanar() {
    let mut u = uniform(7);
    for planar in [false, true] {
        let truth = random_transform(&mut u);
        let robot: Vec<Point3<Real>> = (0..8)
            .map(|_| Point3::new(u(), u(), if planar { 0.4 } else { u() }))
            .collect();
        let vision: Vec<Point3<Real>> = robot
            .iter()
            .map(|r| truth.inverse_transform_point(r))
            .collect();
        let fit = fit_rigid_transform(&vision, &robot).expect("fit");
        assert!(
            fit.rms_residual < 1e-9 && fit.max_residual < 1e-9,
            "{fit:?}"
        );
        assert!(fit.transform.rotation.angle_to(&truth.rotation) < 1e-9);
        assert!((fit.transform.translation.vector - truth.translation.vector).norm() < 1e-9);
    }
}

#[test]
fn degenerate_input_is_an_error_naming_the_cause() {
    let p = |x: Real, y: Real, z: Real| Point3::new(x, y, z);
    assert_eq!(
        fit_rigid_transform(
            &[p(0., 0., 0.), p(1., 0., 0.)],
            &[p(0., 0., 0.), p(1., 0., 0.)]
        ),
        Err(CalibrationError::TooFewPoints { count: 2 })
    );
    assert!(matches!(
        fit_rigid_transform(&[p(0., 0., 0.); 3], &[p(0., 0., 0.); 4]),
        Err(CalibrationError::LengthMismatch {
            robot: 4,
            vision: 3
        })
    ));
    let line: Vec<_> = (0..5).map(|k| p(k as Real, 2.0 * k as Real, 0.0)).collect();
    let e = fit_rigid_transform(&line, &line).expect_err("collinear");
    assert!(matches!(e, CalibrationError::Singular { .. }), "{e}");
    assert!(e.to_string().contains("collinear"), "{e}");
    let mut bad = line.clone();
    bad[3].y = Real::NAN;
    bad[0].x = 9.0;
    assert_eq!(
        fit_rigid_transform(&bad, &line),
        Err(CalibrationError::NonFinite { index: 3 })
    );
}

#[test]
fn tracker_measurements_recover_the_camera_to_base_transform() {
    let (mut rig, _) = vision_common::setup(8.0, 31);
    let truth = rig.rig().left.base_from_camera;
    // The same rig calibrated only camera-to-camera: camera 1 is the "base".
    let mut relative: StereoRig = *rig.rig();
    relative.left.base_from_camera = Isometry3::identity();
    relative.right.base_from_camera = truth.inverse() * rig.rig().right.base_from_camera;
    let (_, tracker) = vision_common::setup(8.0, 31);
    let mut tracker =
        otg_servo::vision::BallTracker::new(relative, tracker_model(&mut rig), *tracker.config())
            .expect("tracker");
    let mut u = uniform(99);
    let mut frame = StereoFrame::default();
    let (mut vision, mut robot) = (Vec::new(), Vec::new());
    while robot.len() < 20 {
        let depth = 1.0 + u();
        let p = rig
            .random_visible_position(depth, 2.0, &mut u)
            .expect("position");
        rig.set_ball_position(p);
        tracker.reset();
        rig.grab(&mut frame).expect("render");
        let out = tracker.track(&frame).expect("frame");
        // A wider workspace: in the camera frame, z is the depth.
        if out.verdict == Verdict::Valid
            || matches!(
                out.verdict,
                Verdict::Rejected(otg_servo::vision::Rejection::OutsideWorkspace)
            )
        {
            vision.push(Point3::from(out.measurement.position));
            robot.push(p);
        }
    }
    let fit = fit_rigid_transform(&vision, &robot).expect("fit");
    let angle = fit
        .transform
        .rotation
        .angle_to(&truth.rotation)
        .to_degrees();
    let offset = (fit.transform.translation.vector - truth.translation.vector).norm();
    println!(
        "camera-to-base from 20 tracked positions: rotation error {angle:.3}°, translation error {:.1} mm, RMS residual {:.1} mm",
        offset * 1e3,
        fit.rms_residual * 1e3
    );
    assert!(angle < 1.0, "rotation error {angle}°");
    assert!(offset < 0.03, "translation error {offset} m");
    assert!(fit.rms_residual < 0.015, "residual {}", fit.rms_residual);
}

fn tracker_model(rig: &mut otg_servo::vision::SyntheticRig) -> otg_servo::vision::ColorModel {
    let mut frame = StereoFrame::default();
    let p = rig.ground_truth().position;
    rig.set_ball_position(p);
    rig.grab(&mut frame).expect("render");
    let mask = rig
        .ball_mask(otg_servo::vision::Camera::Left, &p)
        .expect("mask");
    otg_servo::vision::ColorModel::learn(
        &frame.left,
        &mask,
        otg_servo::vision::ColorModelParams::default(),
    )
    .expect("model")
}
