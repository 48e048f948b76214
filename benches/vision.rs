//! Per-frame tracking cost at 640×480: one image, a stereo pair from a cold start (whole-image
//! search) and a stereo pair while tracking (search window), on pre-rendered frames of the
//! synthetic rig (noise σ = 4 and 12). Side by side in the same run: OpenCV
//! `triangulatePoints` against the nalgebra DLT that cross-checks it, and the rig's rendering
//! cost. Goal: a stereo pair ≤ 3 ms.
//!
//! Run: `cargo bench --bench vision`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Point3;
use otg_servo::vision::{
    BallTracker, Camera, ColorModel, ColorModelParams, SceneParams, StereoFrame, StereoRig,
    StereoSource, SyntheticRig, TrackerConfig,
};

fn setup(noise: f64) -> (SyntheticRig, BallTracker, Vec<StereoFrame>) {
    let params = SceneParams {
        noise_std: noise,
        seed: 3,
        ..SceneParams::default()
    };
    let mut rig = SyntheticRig::new(StereoRig::example(), params).expect("rig");
    let mut frame = StereoFrame::default();
    let sample = rig.ground_truth().position;
    rig.grab(&mut frame).expect("render");
    let mask = rig.ball_mask(Camera::Left, &sample).expect("mask");
    let model = ColorModel::learn(&frame.left, &mask, ColorModelParams::default()).expect("model");
    let tracker = BallTracker::new(*rig.rig(), model, TrackerConfig::default()).expect("tracker");
    // Eight pre-drawn frames at 1.0–1.9 m, ball near the image centre.
    let frames = (0..8)
        .map(|k| {
            let depth = 1.0 + 0.125 * k as f64;
            let p = rig.rig().left.base_from_camera * Point3::new(0.05, -0.03, depth);
            rig.set_ball_position(p);
            let mut f = StereoFrame::default();
            rig.grab(&mut f).expect("render");
            f
        })
        .collect();
    (rig, tracker, frames)
}

fn bench(c: &mut Criterion) {
    for noise in [4.0, 12.0] {
        let (mut rig, mut tracker, mut frames) = setup(noise);
        let mut g = c.benchmark_group(format!("vision 640x480 noise {noise}"));
        let mut k = 0;
        g.bench_function("one image, whole-image segmentation", |b| {
            b.iter(|| {
                k = (k + 1) % frames.len();
                black_box(
                    tracker
                        .segment(Camera::Left, &frames[k].left)
                        .expect("segment"),
                )
            })
        });
        g.bench_function("stereo pair, cold (whole-image search)", |b| {
            b.iter(|| {
                k = (k + 1) % frames.len();
                tracker.reset();
                black_box(tracker.track(&frames[k]).expect("track"))
            })
        });
        // Tracking: the same ball frame after frame with the capture time advancing at 60 Hz,
        // so every pair after the first is searched in the window around the last fix.
        let mut t = 0.0;
        tracker.reset();
        g.bench_function("stereo pair, tracking (search window)", |b| {
            b.iter(|| {
                t += 1.0 / 60.0;
                let f = &mut frames[3];
                f.capture_time = t;
                f.arrival_time = t;
                black_box(tracker.track(f).expect("track"))
            })
        });
        let cams = *tracker.rig();
        let pl = tracker
            .segment(Camera::Left, &frames[3].left)
            .expect("left")
            .centroid;
        let pr = tracker
            .segment(Camera::Right, &frames[3].right)
            .expect("right")
            .centroid;
        let ideal = [pl, pr];
        g.bench_function("triangulation, OpenCV triangulatePoints (per point)", |b| {
            b.iter(|| black_box(tracker.triangulate(black_box(ideal)).expect("triangulate")))
        });
        g.bench_function("triangulation, nalgebra DLT (peer, per point)", |b| {
            b.iter(|| black_box(cams.triangulate_dlt(black_box(pl), black_box(pr))))
        });
        let mut frame = StereoFrame::default();
        g.bench_function("synthetic rig, render a stereo pair", |b| {
            b.iter(|| {
                rig.grab(&mut frame).expect("render");
                black_box(&frame);
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
