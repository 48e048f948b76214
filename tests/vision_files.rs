#![cfg(feature = "vision")]
//! Calibration and model files, the CLI tools, and bad input: errors that name the cause,
//! never a valid flag on garbage.

mod vision_common;

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::{Isometry3, Point3, Vector3};
use opencv::core::{self, Mat, Scalar};
use opencv::imgcodecs;
use opencv::prelude::*;
use otg_servo::vision::{
    BallTracker, Camera, ColorModel, ColorModelParams, StereoFrame, StereoRig, StereoSource,
    TrackerConfig, VisionError,
};
use vision_common::setup;

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("otg-servo-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn assert_close(a: &StereoRig, b: &StereoRig) {
    for (x, y) in [(a.left, b.left), (a.right, b.right)] {
        assert_eq!((x.width, x.height), (y.width, y.height));
        assert!((x.intrinsics.matrix() - y.intrinsics.matrix()).abs().max() < 1e-9);
        assert!(
            (x.base_from_camera.to_homogeneous() - y.base_from_camera.to_homogeneous())
                .abs()
                .max()
                < 1e-9
        );
        assert_eq!(x.distortion, y.distortion);
    }
}

#[test]
fn example_rig_file_is_the_example_rig_and_round_trips() {
    let shipped =
        StereoRig::load_opencv(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rig.yml"))
            .expect("examples/rig.yml loads");
    assert_close(&shipped, &StereoRig::example());
    let dir = scratch_dir("rig");
    for ext in ["yml", "xml"] {
        let path = dir.join(format!("rig.{ext}"));
        let mut rig = StereoRig::example();
        rig.right.distortion = [-0.1, 0.02, 0.001, -0.002, 0.003];
        rig.save_opencv(&path).expect("save");
        assert_close(&StereoRig::load_opencv(&path).expect("load"), &rig);
    }
}

fn write_rig_with(dir: &Path, name: &str, replace: (&str, &str)) -> PathBuf {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rig.yml"))
            .expect("read rig.yml");
    assert!(text.contains(replace.0), "rig.yml has no `{}`", replace.0);
    let path = dir.join(name);
    std::fs::write(&path, text.replacen(replace.0, replace.1, 1)).expect("write");
    path
}

#[test]
fn bad_calibration_files_give_errors_naming_the_cause() {
    let dir = scratch_dir("badrig");
    let missing = dir.join("nope.yml");
    let e = StereoRig::load_opencv(&missing).expect_err("missing file");
    assert!(matches!(e, VisionError::MissingFile { .. }), "{e}");
    assert!(e.to_string().contains("nope.yml"), "{e}");

    let garbage = dir.join("garbage.yml");
    std::fs::write(&garbage, "this is: [not, a calibration").expect("write");
    let e = StereoRig::load_opencv(&garbage).expect_err("garbage");
    assert!(
        matches!(
            e,
            VisionError::UnreadableFile { .. } | VisionError::MissingField { .. }
        ),
        "{e}"
    );

    let no_k2 = write_rig_with(&dir, "no_k2.yml", ("K2:", "K2_renamed:"));
    let e = StereoRig::load_opencv(&no_k2).expect_err("missing K2");
    assert!(
        matches!(e, VisionError::MissingField { field: "K2", .. }),
        "{e}"
    );

    // fx = 0: K singular.
    let singular = write_rig_with(&dir, "singular.yml", ("data: [ 600.,", "data: [ 0.,"));
    let e = StereoRig::load_opencv(&singular).expect_err("singular K");
    assert!(
        matches!(e, VisionError::InvalidParameter { field: "fx", .. }),
        "{e}"
    );
    assert!(e.to_string().contains("singular"), "{e}");
}

#[test]
fn a_non_rigid_pose_is_rejected() {
    let dir = scratch_dir("pose");
    let path = dir.join("rig.yml");
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rig.yml"))
            .expect("read rig.yml");
    // Replace T_base_cam1 by a scaling: not a rigid transform.
    let start = text.find("T_base_cam1").expect("T_base_cam1");
    let end = start + text[start..].find("K2:").expect("K2");
    let scaled = "T_base_cam1: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [ 2., 0., 0., 2., 0., 2., 0., 0., 0., 0., 2., 0., 0., 0., 0., 1. ]\n";
    std::fs::write(
        &path,
        format!("{}{}{}", &text[..start], scaled, &text[end..]),
    )
    .expect("write");
    let e = StereoRig::load_opencv(&path).expect_err("non-rigid");
    assert!(
        matches!(
            e,
            VisionError::BadField {
                field: "T_base_cam1",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("det R = 8"), "{e}");
}

#[test]
fn bad_images_are_errors_and_garbage_is_never_valid() {
    let (mut rig, mut tracker) = setup(4.0, 5);
    let mut frame = StereoFrame::default();
    rig.grab(&mut frame).expect("render");
    assert!(tracker.track(&frame).expect("clean").measurement.valid);

    let good = frame.left.try_clone().expect("clone");
    let at = |left: Mat, right: Mat| StereoFrame::from_images(9, 1.0, left, right);
    let e = tracker
        .track(&at(Mat::default(), good.try_clone().expect("clone")))
        .expect_err("empty");
    assert!(
        matches!(
            e,
            VisionError::EmptyImage {
                camera: Camera::Left
            }
        ),
        "{e}"
    );
    assert_eq!(e.to_string(), "left image is empty");
    let small =
        Mat::new_rows_cols_with_default(240, 320, core::CV_8UC3, Scalar::all(0.0)).expect("mat");
    let e = tracker
        .track(&at(good.try_clone().expect("clone"), small))
        .expect_err("size");
    assert!(e.to_string().contains("320×240"), "{e}");
    let grey =
        Mat::new_rows_cols_with_default(480, 640, core::CV_8UC1, Scalar::all(0.0)).expect("mat");
    let e = tracker
        .track(&at(grey, good.try_clone().expect("clone")))
        .expect_err("type");
    assert!(matches!(e, VisionError::WrongImageType { .. }), "{e}");
    let invalid = tracker.track_or_invalid(&at(Mat::default(), Mat::default()));
    assert!(!invalid.measurement.valid);

    // Garbage: black, saturated ball colour everywhere, uniform noise.
    let black =
        Mat::new_rows_cols_with_default(480, 640, core::CV_8UC3, Scalar::all(0.0)).expect("mat");
    let orange = Mat::new_rows_cols_with_default(
        480,
        640,
        core::CV_8UC3,
        Scalar::new(40.0, 80.0, 200.0, 0.0),
    )
    .expect("mat");
    let mut noise =
        Mat::new_rows_cols_with_default(480, 640, core::CV_8UC3, Scalar::all(0.0)).expect("mat");
    let mut rng = core::RNG::new(77).expect("rng");
    rng.fill(
        &mut noise,
        core::RNG_UNIFORM,
        &Scalar::all(0.0),
        &Scalar::all(256.0),
        false,
    )
    .expect("fill");
    for (k, image) in [black, orange, noise].iter().enumerate() {
        tracker.reset();
        let f = at(
            image.try_clone().expect("clone"),
            image.try_clone().expect("clone"),
        );
        let out = tracker.track(&f).expect("well formed");
        assert!(
            !out.measurement.valid,
            "garbage image {k} gave a valid measurement: {:?}",
            out.verdict
        );
    }
}

#[test]
fn colour_model_errors_and_round_trip() {
    let (mut rig, _) = setup(4.0, 6);
    let mut frame = StereoFrame::default();
    rig.grab(&mut frame).expect("render");
    let empty =
        Mat::new_rows_cols_with_default(480, 640, core::CV_8UC1, Scalar::all(0.0)).expect("mat");
    let e = ColorModel::learn(&frame.left, &empty, ColorModelParams::default())
        .expect_err("empty mask");
    assert!(matches!(e, VisionError::EmptyMask { pixels: 0, .. }), "{e}");
    let small =
        Mat::new_rows_cols_with_default(10, 10, core::CV_8UC1, Scalar::all(255.0)).expect("mat");
    let e = ColorModel::learn(&frame.left, &small, ColorModelParams::default()).expect_err("size");
    assert!(matches!(e, VisionError::MaskSizeMismatch { .. }), "{e}");
    let e = ColorModel::load("/nonexistent/model.yml").expect_err("missing");
    assert!(e.to_string().contains("/nonexistent/model.yml"), "{e}");

    let mask = rig
        .ball_mask(Camera::Left, &rig.ground_truth().position)
        .expect("mask");
    let model = ColorModel::learn(&frame.left, &mask, ColorModelParams::default()).expect("learn");
    let path = scratch_dir("model").join("model.yml");
    model.save(&path).expect("save");
    let back = ColorModel::load(&path).expect("load");
    assert_eq!(back.params(), model.params());
    assert!((back.value_mean() - model.value_mean()).abs() < 1e-9);
    let diff = core::norm2_def(back.histogram(), model.histogram()).expect("norm");
    assert!(diff < 1e-3, "histograms differ by {diff}");
}

#[test]
fn cli_learns_a_model_and_tracks_recorded_pairs() {
    let dir = scratch_dir("cli");
    let (mut rig, _) = setup(6.0, 8);
    let rig_path = dir.join("rig.yml");
    rig.rig().save_opencv(&rig_path).expect("rig file");
    let mut frame = StereoFrame::default();
    let sample = rig.ground_truth().position;
    rig.grab(&mut frame).expect("render");
    imgcodecs::imwrite_def(dir.join("sample.png"), &frame.left).expect("png");
    let mask = rig.ball_mask(Camera::Left, &sample).expect("mask");
    imgcodecs::imwrite_def(dir.join("mask.png"), &mask).expect("png");
    let exe = env!("CARGO_BIN_EXE_otg-servo");
    let status = Command::new(exe)
        .args(["learn-model", "--image"])
        .arg(dir.join("sample.png"))
        .arg("--mask")
        .arg(dir.join("mask.png"))
        .arg("--out")
        .arg(dir.join("model.yml"))
        .status()
        .expect("run learn-model");
    assert!(status.success());

    let mut args: Vec<PathBuf> = Vec::new();
    let mut truth = Vec::new();
    for k in 0..4 {
        let p = sample + Vector3::new(-0.01 * k as f64, 0.01 * k as f64, 0.005 * k as f64);
        rig.set_ball_position(p);
        rig.grab(&mut frame).expect("render");
        let (l, r) = (dir.join(format!("l{k}.png")), dir.join(format!("r{k}.png")));
        imgcodecs::imwrite_def(&l, &frame.left).expect("png");
        imgcodecs::imwrite_def(&r, &frame.right).expect("png");
        args.extend([l, r]);
        truth.push(p);
    }
    args.extend([dir.join("missing_left.png"), dir.join("r0.png")]);
    let out = Command::new(exe)
        .args(["track", "--rig"])
        .arg(&rig_path)
        .arg("--model")
        .arg(dir.join("model.yml"))
        .args(&args)
        .output()
        .expect("run track");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON line"))
        .collect();
    assert_eq!(lines.len(), 5, "{text}");
    for (line, p) in lines.iter().zip(&truth) {
        assert_eq!(line["valid"], true, "{line}");
        let pos: Vec<f64> = line["position"]
            .as_array()
            .expect("position")
            .iter()
            .filter_map(|v| v.as_f64())
            .collect();
        let err = (Point3::new(pos[0], pos[1], pos[2]) - p).norm();
        assert!(err < 0.03, "CLI position off by {err} m: {line}");
        assert_eq!(line["pixel_left"].as_array().map(|a| a.len()), Some(2));
    }
    assert_eq!(lines[4]["valid"], false);
    assert!(
        lines[4]["reason"]
            .as_str()
            .unwrap_or("")
            .contains("missing_left.png"),
        "{}",
        lines[4]
    );
    let _ = Isometry3::<f64>::identity();
}

#[test]
fn tracker_rejects_a_bad_configuration() {
    let (rig, _) = setup(4.0, 9);
    let mut frame = StereoFrame::default();
    let mut r2 = rig;
    r2.grab(&mut frame).expect("render");
    let mask = r2
        .ball_mask(Camera::Left, &r2.ground_truth().position)
        .expect("mask");
    let model = ColorModel::learn(&frame.left, &mask, ColorModelParams::default()).expect("model");
    let config = TrackerConfig {
        erosion_size: 4,
        ..TrackerConfig::default()
    };
    let e = BallTracker::new(*r2.rig(), model, config).expect_err("even kernel");
    assert!(e.to_string().contains("erosion_size"), "{e}");
}

#[test]
fn a_bad_sample_image_is_named_as_such() {
    let mask =
        Mat::new_rows_cols_with_default(480, 640, core::CV_8UC1, Scalar::all(255.0)).expect("mat");
    let e =
        ColorModel::learn(&Mat::default(), &mask, ColorModelParams::default()).expect_err("empty");
    assert!(e.to_string().contains("sample image is empty"), "{e}");
    let e = ColorModel::learn(&mask, &mask, ColorModelParams::default()).expect_err("grey");
    assert!(e.to_string().contains("not 8-bit BGR"), "{e}");
}
