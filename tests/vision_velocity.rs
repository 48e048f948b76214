#![cfg(feature = "vision")]
//! Velocity of a ball in uniform motion, against the documented noise figure of the low-pass
//! filtered difference σ_v = (σ_p / T)(1 − α) √(2 / (1 + α)).
//!
//! The ball crosses the field of view at constant velocity for 1.5 s (90 frames at 60 Hz);
//! the tracker runs warm (search window, jump gate). After the start-up transient (20
//! frames, three time constants T / (1 − α)), the velocity error per base axis must have a
//! mean within 0.5 σ_v + 5 mm/s and an RMS within 1.5 σ_v, where σ_p is the position error's
//! standard deviation per axis measured in the same run.

mod vision_common;

use nalgebra::{Point3, Vector3};
use otg_servo::Real;
use otg_servo::vision::{
    BallTracker, KalmanVelocity, LowPassVelocity, StereoFrame, StereoSource, TrackerConfig,
    VelocityEstimator, Verdict,
};
use vision_common::setup;

#[test]
fn uniform_motion_velocity_is_within_the_noise_figure() {
    for (noise, v) in [
        (4.0, Vector3::new(-0.3, 0.25, 0.15)),
        (12.0, Vector3::new(0.2, -0.3, -0.1)),
    ] {
        let (mut rig, mut tracker) = setup(noise, 41);
        let VelocityEstimator::LowPass { alpha } = tracker.config().velocity else {
            panic!("the default estimator is the low-pass difference");
        };
        let period = 1.0 / rig.params().frame_rate;
        let start = rig.rig().left.base_from_camera * Point3::new(0.0, 0.0, 1.5) - v * 0.75;
        let mut frame = StereoFrame::default();
        let (mut pos_err, mut vel_err) = (Vec::new(), Vec::new());
        for k in 0..90 {
            let t = rig.next_capture_time();
            let p = start + v * t;
            rig.set_ball_position(p);
            rig.grab(&mut frame).expect("render");
            let out = tracker.track(&frame).expect("frame");
            assert_eq!(out.verdict, Verdict::Valid, "noise {noise}, frame {k}");
            pos_err.push(out.measurement.position - p.coords);
            if k >= 20 {
                vel_err.push(out.measurement.velocity - v);
            }
        }
        for axis in 0..3 {
            let pe: Vec<Real> = pos_err.iter().map(|e| e[axis]).collect();
            let mean_p = pe.iter().sum::<Real>() / pe.len() as Real;
            let sigma_p = (pe.iter().map(|e| (e - mean_p).powi(2)).sum::<Real>()
                / (pe.len() - 1) as Real)
                .sqrt();
            let sigma_v = LowPassVelocity::noise_std(alpha, sigma_p, period);
            let ve: Vec<Real> = vel_err.iter().map(|e| e[axis]).collect();
            let mean_v = ve.iter().sum::<Real>() / ve.len() as Real;
            let rms_v = (ve.iter().map(|e| e * e).sum::<Real>() / ve.len() as Real).sqrt();
            println!(
                "noise {noise} axis {axis}: σ_p {:.2} mm → σ_v figure {:.1} mm/s; measured mean {:+.1} mm/s, RMS {:.1} mm/s",
                sigma_p * 1e3,
                sigma_v * 1e3,
                mean_v * 1e3,
                rms_v * 1e3
            );
            assert!(
                mean_v.abs() <= 0.5 * sigma_v + 0.005,
                "noise {noise} axis {axis}: bias {mean_v}"
            );
            assert!(
                rms_v <= 1.5 * sigma_v,
                "noise {noise} axis {axis}: RMS {rms_v} > 1.5 × {sigma_v}"
            );
        }
    }
}

/// The Kalman alternative on the same motion: designed for σ_p = 2.5 mm (the depth noise
/// here; the lateral axes are quieter) and q = 0.05 m²/s³, its error must stay within
/// 1.5 × its steady-state figure √P_vv on every axis, with a mean within 0.5 figure + 5 mm/s.
#[test]
fn kalman_velocity_of_uniform_motion_is_within_its_noise_figure() {
    let (q, sigma) = (0.05, 0.0025);
    let (mut rig, tracker) = setup(8.0, 43);
    let config = TrackerConfig {
        velocity: VelocityEstimator::Kalman {
            acceleration_noise: q,
            position_noise: sigma,
        },
        ..*tracker.config()
    };
    let mut frame = StereoFrame::default();
    let sample = rig.ground_truth().position;
    rig.set_ball_position(sample);
    rig.grab(&mut frame).expect("render");
    let mask = rig
        .ball_mask(otg_servo::vision::Camera::Left, &sample)
        .expect("mask");
    let model = otg_servo::vision::ColorModel::learn(&frame.left, &mask, Default::default())
        .expect("model");
    let mut tracker = BallTracker::new(*rig.rig(), model, config).expect("tracker");
    let v = Vector3::new(-0.25, 0.2, 0.1);
    let start = rig.rig().left.base_from_camera * Point3::new(0.0, 0.0, 1.5) - v * 0.75;
    let figure = KalmanVelocity::noise_std(q, sigma, 1.0 / rig.params().frame_rate);
    let mut errors = Vec::new();
    for k in 0..90 {
        let t = rig.next_capture_time();
        rig.set_ball_position(start + v * t);
        rig.grab(&mut frame).expect("render");
        let out = tracker.track(&frame).expect("frame");
        assert_eq!(out.verdict, Verdict::Valid, "frame {k}");
        if k >= 30 {
            errors.push(out.measurement.velocity - v);
        }
    }
    for axis in 0..3 {
        let e: Vec<Real> = errors.iter().map(|e| e[axis]).collect();
        let mean = e.iter().sum::<Real>() / e.len() as Real;
        let rms = (e.iter().map(|x| x * x).sum::<Real>() / e.len() as Real).sqrt();
        println!(
            "Kalman axis {axis}: figure {:.1} mm/s; mean {:+.1} mm/s, RMS {:.1} mm/s",
            figure * 1e3,
            mean * 1e3,
            rms * 1e3
        );
        assert!(
            mean.abs() <= 0.5 * figure + 0.005,
            "axis {axis}: bias {mean}"
        );
        assert!(
            rms <= 1.5 * figure,
            "axis {axis}: RMS {rms} > 1.5 × {figure}"
        );
    }
}
