//! Shared set-up of the vision test suites: the example rig, a colour model learned from a
//! noisy sample frame, seeded uniform draws, case counts from the environment.
#![allow(dead_code)]

use nalgebra::Point3;
use otg_servo::Real;
use otg_servo::vision::{
    BallTracker, Camera, ColorModel, ColorModelParams, SceneParams, StereoFrame, StereoRig,
    StereoSource, SyntheticRig, TrackerConfig,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Case count from `var`, else `default`.
pub fn cases(var: &str, default: usize) -> usize {
    std::env::var(var)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A seeded source of uniform numbers in [0, 1).
pub fn uniform(seed: u64) -> impl FnMut() -> Real {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    move || rng.random::<Real>()
}

/// The synthetic rig with `noise` grey levels, and a tracker whose colour model was learned
/// from one noisy frame of that rig (ball 1.5 m in front of the left camera).
pub fn setup(noise: Real, seed: u64) -> (SyntheticRig, BallTracker) {
    let params = SceneParams {
        noise_std: noise,
        seed,
        ..SceneParams::default()
    };
    let mut rig = SyntheticRig::new(StereoRig::example(), params).expect("rig");
    let sample = rig.ground_truth().position;
    let mut frame = StereoFrame::default();
    rig.grab(&mut frame).expect("sample frame");
    let mask = rig.ball_mask(Camera::Left, &sample).expect("mask");
    let model = ColorModel::learn(&frame.left, &mask, ColorModelParams::default()).expect("model");
    let tracker = BallTracker::new(*rig.rig(), model, TrackerConfig::default()).expect("tracker");
    (rig, tracker)
}

/// Depth of `p` in front of the left camera [m].
pub fn depth(rig: &SyntheticRig, p: &Point3<Real>) -> Real {
    rig.rig().left.to_camera(p).z
}
