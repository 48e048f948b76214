//! Helpers shared by the `model_*` integration tests: robot paths, seeded random states.
#![allow(dead_code)]

use otg_servo::model::Model;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The project's KUKA LWR IV URDF.
pub const LWR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/kuka_lwr4/kuka_lwr4.urdf"
);
/// The branched two-arm test robot.
pub const TWO_ARM: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/test/two_arm_torso.urdf"
);

/// Case count from `OTG_SERVO_<SUITE>_CASES`, else `default`.
pub fn cases(suite: &str, default: usize) -> usize {
    std::env::var(format!("OTG_SERVO_{suite}_CASES"))
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A random state: q inside the joint limits (±π for unbounded joints), v in ±2, a in ±5.
pub fn random_state(model: &Model, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = model
        .joint_limits()
        .iter()
        .map(|l| {
            let (lo, hi) = (
                l.lower.max(-std::f64::consts::PI),
                l.upper.min(std::f64::consts::PI),
            );
            rng.random_range(lo..=hi)
        })
        .collect();
    let v = (0..model.nv())
        .map(|_| rng.random_range(-2.0..2.0))
        .collect();
    let a = (0..model.nv())
        .map(|_| rng.random_range(-5.0..5.0))
        .collect();
    (q, v, a)
}

/// max |x − y| / (1 + max |y|).
pub fn rel_err(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len());
    let scale = 1.0 + y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    x.iter()
        .zip(y)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

/// The models the suites run on: the LWR, the LWR with armature, the branched robot.
pub fn models() -> Vec<(&'static str, Model)> {
    let lwr = Model::from_urdf(LWR).expect("LWR URDF loads");
    let mut lwr_arm = lwr.clone();
    lwr_arm
        .set_armature(&[0.3, 0.3, 0.2, 0.2, 0.1, 0.05, 0.05])
        .expect("valid armature");
    let two = Model::from_urdf(TWO_ARM).expect("branched URDF loads");
    vec![
        ("lwr", lwr),
        ("lwr+armature", lwr_arm),
        ("two_arm_torso", two),
    ]
}
