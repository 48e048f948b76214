#![cfg(feature = "vision")]
//! Accuracy against ground truth at 1–2 m and two noise levels, compared with the stereo
//! error formula dz ≈ z² / (f b) · dd.
//!
//! For each random visible position (depth drawn uniformly in [1, 2] m in front of the left
//! camera), the tracker (cold: full-image search) measures the ball; the pixel errors of the
//! two centroids against the projected ground truth give the disparity error dd, and the
//! depth error (left camera z) must follow −z²/(f b)·dd: the fitted slope is checked, and the
//! RMS depth error against the formula's RMS. Cases per noise level:
//! `OTG_SERVO_VISION_ACCURACY_CASES` (default 150).

mod vision_common;

use otg_servo::Real;
use otg_servo::vision::{StereoFrame, StereoSource, Verdict};
use vision_common::{cases, setup, uniform};

struct Stats {
    noise: Real,
    valid: usize,
    total: usize,
    rms_pixel: Real,
    rms_disparity: Real,
    rms_depth: Real,
    rms_depth_formula: Real,
    rms_lateral: Real,
    max_error: Real,
    slope: Real,
}

fn rms(v: &[Real]) -> Real {
    (v.iter().map(|x| x * x).sum::<Real>() / v.len().max(1) as Real).sqrt()
}

fn run(noise: Real, seed: u64, n: usize) -> Stats {
    let (mut rig, mut tracker) = setup(noise, seed);
    let f = rig.rig().left.intrinsics.fx;
    let b = rig.rig().baseline();
    let mut draw = uniform(seed ^ 0xACC);
    let mut frame = StereoFrame::default();
    let (mut pixel, mut disparity, mut depth, mut formula, mut lateral) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut max_error: Real = 0.0;
    let mut valid = 0;
    for _ in 0..n {
        let z = 1.0 + draw();
        let p = rig
            .random_visible_position(z, 2.0, &mut draw)
            .expect("visible position");
        rig.set_ball_position(p);
        tracker.reset();
        rig.grab(&mut frame).expect("render");
        let t = tracker.track(&frame).expect("well-formed frame");
        if t.verdict != Verdict::Valid {
            continue;
        }
        valid += 1;
        let truth = rig.ground_truth();
        let (Some(tl), Some(tr), Some(ml), Some(mr)) = (
            truth.pixel_left,
            truth.pixel_right,
            t.pixel_left,
            t.pixel_right,
        ) else {
            panic!("valid measurement without pixels");
        };
        let el = [ml[0] - tl[0], ml[1] - tl[1]];
        let er = [mr[0] - tr[0], mr[1] - tr[1]];
        pixel.extend([el[0], el[1], er[0], er[1]]);
        let dd = el[0] - er[0];
        disparity.push(dd);
        let e_cam = rig
            .rig()
            .left
            .to_camera(&nalgebra::Point3::from(t.measurement.position))
            - rig.rig().left.to_camera(&p);
        depth.push(e_cam.z);
        formula.push(-z * z / (f * b) * dd);
        lateral.push(e_cam.x.hypot(e_cam.y));
        max_error = max_error.max((t.measurement.position - p.coords).norm());
    }
    // Least-squares slope of the measured depth error against the formula's prediction.
    let slope = depth.iter().zip(&formula).map(|(a, b)| a * b).sum::<Real>()
        / formula.iter().map(|b| b * b).sum::<Real>().max(1e-30);
    Stats {
        noise,
        valid,
        total: n,
        rms_pixel: rms(&pixel),
        rms_disparity: rms(&disparity),
        rms_depth: rms(&depth),
        rms_depth_formula: rms(&formula),
        rms_lateral: rms(&lateral),
        max_error,
        slope,
    }
}

#[test]
fn accuracy_follows_the_stereo_error_formula_at_two_noise_levels() {
    let n = cases("OTG_SERVO_VISION_ACCURACY_CASES", 150);
    let all = [run(4.0, 21, n), run(12.0, 22, n)];
    println!(
        "| noise σ [grey] | valid | RMS centroid err [px] | RMS disparity err [px] | RMS depth err [mm] | formula z²/(fb)·dd RMS [mm] | slope | RMS lateral err [mm] | max 3-D err [mm] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for s in &all {
        println!(
            "| {} | {}/{} | {:.3} | {:.3} | {:.2} | {:.2} | {:.3} | {:.2} | {:.1} |",
            s.noise,
            s.valid,
            s.total,
            s.rms_pixel,
            s.rms_disparity,
            s.rms_depth * 1e3,
            s.rms_depth_formula * 1e3,
            s.slope,
            s.rms_lateral * 1e3,
            s.max_error * 1e3
        );
    }
    for s in &all {
        assert!(
            s.valid as Real >= 0.99 * s.total as Real,
            "noise {}: {} of {} valid",
            s.noise,
            s.valid,
            s.total
        );
        // Depth error is the disparity error propagated through z²/(f b) (first order; the
        // toe-in and the vertical pixel errors add a little).
        assert!(
            (0.8..=1.2).contains(&s.slope),
            "noise {}: slope {}",
            s.noise,
            s.slope
        );
        let ratio = s.rms_depth / s.rms_depth_formula;
        assert!(
            (0.8..=1.25).contains(&ratio),
            "noise {}: RMS depth {} vs formula {}",
            s.noise,
            s.rms_depth,
            s.rms_depth_formula
        );
        // Sub-pixel centroids: the whole point of rendering with 8 fractional bits.
        assert!(
            s.rms_pixel < 0.5,
            "noise {}: RMS centroid error {} px",
            s.noise,
            s.rms_pixel
        );
        // Lateral error is f/z times smaller than depth error's amplification: a few mm.
        assert!(
            s.rms_lateral < s.rms_depth,
            "noise {}: lateral {} ≥ depth {}",
            s.noise,
            s.rms_lateral,
            s.rms_depth
        );
    }
}

#[test]
fn opencv_triangulation_agrees_with_an_independent_dlt() {
    let (rig, mut tracker) = setup(4.0, 23);
    let cams = *rig.rig();
    let mut draw = uniform(0xD17);
    for case in 0..200 {
        let p = rig
            .random_visible_position(1.0 + draw(), 0.0, &mut draw)
            .expect("position");
        let (Some(l), Some(r)) = (cams.left.project_ideal(&p), cams.right.project_ideal(&p)) else {
            panic!("case {case}: not visible");
        };
        // Exact pixels: both recover the point; perturbed pixels: both give the same answer.
        let cv = tracker
            .triangulate([l, r])
            .expect("opencv")
            .expect("finite");
        assert!(
            (cv - p).norm() < 1e-9,
            "case {case}: OpenCV off by {}",
            (cv - p).norm()
        );
        let noisy = [
            [l[0] + draw() - 0.5, l[1] + draw() - 0.5],
            [r[0] + draw() - 0.5, r[1]],
        ];
        let cv = tracker.triangulate(noisy).expect("opencv").expect("finite");
        let dlt = cams.triangulate_dlt(noisy[0], noisy[1]).expect("dlt");
        assert!(
            (cv - dlt).norm() < 1e-6,
            "case {case}: OpenCV {cv:?} vs DLT {dlt:?}"
        );
    }
}
