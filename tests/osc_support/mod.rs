//! Helpers shared by the `osc_*` integration tests: the LWR, a controller, closed-loop runs.
#![allow(dead_code)]

use nalgebra::DVector;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use otg_servo::limits::collision::Obstacle;
use otg_servo::model::{Data, Model, forward_kinematics, frame_placement};
use otg_servo::osc::{JointState, Osc, OscConfig, OscStatus, QpPath, Workspace};
use otg_servo::otg::CartesianReference;
use otg_servo::plant::ExactPlant;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The project's KUKA LWR IV URDF.
pub const LWR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/kuka_lwr4/kuka_lwr4.urdf"
);
/// Controlled frame.
pub const TOOL: &str = "lwr_flange";
/// A comfortable, non-singular start configuration [rad].
pub const Q0: [f64; 7] = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0];
/// Control period [s].
pub const DT: f64 = 0.001;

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

pub fn lwr() -> Model {
    Model::from_urdf(LWR).unwrap()
}

/// Default configuration with the posture at `Q0`.
pub fn config() -> OscConfig {
    let mut c = OscConfig::new(TOOL);
    c.posture.posture = Q0.to_vec();
    // The wrist: link 5's end sphere and the flange disc touch by construction.
    c.collision.excluded_link_pairs = vec![("lwr_link_5".into(), "lwr_link_7".into())];
    c
}

/// Tool pose at `q`.
pub fn tool_pose(model: &Model, q: &[f64]) -> Isometry3<f64> {
    let mut d = Data::new(model);
    forward_kinematics(model, &mut d, q).unwrap();
    let x = frame_placement(model, &d, model.frame_id(TOOL).unwrap());
    Isometry3::from_parts(
        Translation3::from(x.translation),
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
            x.rotation,
        )),
    )
}

/// Tool position at `q`.
pub fn tool_position(model: &Model, q: &[f64]) -> Vector3<f64> {
    tool_pose(model, q).translation.vector
}

/// One closed-loop run record.
#[derive(Debug, Default)]
pub struct Run {
    /// Tool position error per cycle [m].
    pub position_errors: Vec<f64>,
    /// Largest |τ_i| / τ_max_i over the run.
    pub max_torque_ratio: f64,
    /// Cycles with a fallback status.
    pub fallbacks: usize,
    /// Joint states after every step.
    pub states: Vec<JointState>,
    /// Tool positions after every step [m].
    pub positions: Vec<Vector3<f64>>,
    /// Cycles per QP path: equality-free fast path, active-set step, clarabel.
    pub paths: [usize; 3],
}

impl Run {
    /// The path split as percentages of the cycles (fast, active set, clarabel).
    pub fn path_shares(&self) -> [f64; 3] {
        let n = self.position_errors.len().max(1) as f64;
        self.paths.map(|k| 100.0 * k as f64 / n)
    }
}

/// Runs `cycles` cycles of `osc` on an exact plant started at rest at `q0`, with the reference
/// `reference(t)`.
pub fn run(
    osc: &mut Osc,
    q0: &[f64],
    cycles: usize,
    mut reference: impl FnMut(f64) -> CartesianReference,
) -> Run {
    let model = osc.model().clone();
    let mut plant = ExactPlant::new(&model, q0, &vec![0.0; q0.len()]).unwrap();
    let mut tau = vec![0.0; model.nv()];
    let mut out = Run::default();
    let limits = osc.torque_limits().to_vec();
    for k in 0..cycles {
        let t = k as f64 * DT;
        let r = reference(t);
        let status = osc.update(&r, plant.state(), &mut tau);
        if !matches!(status, OscStatus::Solved | OscStatus::AlmostSolved) {
            out.fallbacks += 1;
        }
        match osc.report().path {
            QpPath::Unconstrained => out.paths[0] += 1,
            QpPath::ActiveSet => out.paths[1] += 1,
            QpPath::Clarabel => out.paths[2] += 1,
            QpPath::NotSolved => {}
        }
        for (t, l) in tau.iter().zip(&limits) {
            out.max_torque_ratio = out.max_torque_ratio.max(t.abs() / l);
        }
        let p = tool_position(&model, plant.state().q.as_slice());
        out.position_errors
            .push((p - r.pose.translation.vector).norm());
        plant.step(&tau, DT).unwrap();
        out.states.push(plant.state().clone());
        out.positions
            .push(tool_position(&model, plant.state().q.as_slice()));
    }
    out
}

/// RMS of a slice.
pub fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|e| e * e).sum::<f64>() / x.len() as f64).sqrt()
}

/// q well inside the limits, moderate v.
pub fn random_state(model: &Model, r: &mut ChaCha8Rng, speed: f64) -> JointState {
    let limits = model.joint_limits();
    let q: Vec<f64> = limits
        .iter()
        .zip(Q0)
        .map(|(l, q0)| (q0 + r.random_range(-0.8..0.8)).clamp(0.7 * l.lower, 0.7 * l.upper))
        .collect();
    let v: Vec<f64> = (0..q.len())
        .map(|_| r.random_range(-speed..speed))
        .collect();
    JointState {
        q: DVector::from_vec(q),
        v: DVector::from_vec(v),
    }
}

/// A reference near the current tool pose.
pub fn random_reference(
    model: &Model,
    s: &JointState,
    r: &mut ChaCha8Rng,
    scale: f64,
) -> CartesianReference {
    let mut pose = tool_pose(model, s.q.as_slice());
    let mut v3 = |a: f64| {
        Vector3::new(
            r.random_range(-a..a),
            r.random_range(-a..a),
            r.random_range(-a..a),
        )
    };
    pose.translation.vector += v3(0.03 * scale);
    pose.rotation = UnitQuaternion::from_scaled_axis(v3(0.1 * scale)) * pose.rotation;
    CartesianReference {
        time: 0.0,
        pose,
        linear_velocity: v3(0.1 * scale),
        angular_velocity: v3(0.2 * scale),
        linear_acceleration: v3(0.5 * scale),
        angular_acceleration: v3(1.0 * scale),
    }
}

/// The default configuration plus a workspace box 5 cm beyond the tool in +x and a ball
/// obstacle 15 cm away in +y.
pub fn constrained_config(model: &Model) -> OscConfig {
    let c = tool_pose(model, &Q0).translation.vector;
    let mut cfg = config();
    cfg.workspace = Some(Workspace::cuboid(
        c - Vector3::new(0.4, 0.4, 0.4),
        c + Vector3::new(0.05, 0.4, 0.4),
    ));
    cfg.collision.obstacles = vec![Obstacle::ball(
        "ball",
        c + Vector3::new(0.0, 0.15, 0.0),
        0.05,
    )];
    cfg
}
