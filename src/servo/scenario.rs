//! Scenario files (TOML): robot, plant, controller, supervisor (limits B, workspace, safe
//! state), obstacles, camera rig, vision, ball motion, fault schedule and duration, validated at
//! load with errors naming the field.
//!
//! The stages' own configuration types are reused: `[supervisor]` is parsed by
//! [`SupervisorConfig::from_toml_str`], `[camera_rig]` is a [`StereoRigSpec`]; the other tables
//! map one to one onto [`OscConfig`], [`RapierConfig`], [`SceneParams`] and [`Obstacle`]. See
//! `examples/scenarios/paper.toml` for a commented file.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Vector3};
use serde::Deserialize;
use thiserror::Error;

use super::human::{BallMotionSpec, HumanError};
use crate::Real;
use crate::limits::collision::Obstacle;
use crate::model::{LoadError, Model};
use crate::osc::{OscConfig, OscError};
use crate::plant::{PlantError, RapierConfig};
use crate::target::{AxisLimits, SupervisorConfig, TargetError};
use crate::vision::{Camera, StereoRig, StereoRigSpec, VisionError};
#[cfg(feature = "vision")]
use crate::vision::{SceneParams, TrackerConfig};

/// Number of joints of the closed loop (the KUKA LWR IV).
pub const DOF: usize = 7;

/// Setup-time errors of the closed loop: scenario files and building the stages.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ServoError {
    /// The scenario file could not be read.
    #[error("scenario {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML or a field has the wrong type (the message names it).
    #[error("scenario: {0}")]
    Toml(#[from] toml::de::Error),
    /// A field has an invalid value.
    #[error("scenario field {field} = {value}: {expected}")]
    Field {
        /// Dotted path of the field.
        field: String,
        /// The value found.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// The `[supervisor]` table.
    #[error(transparent)]
    Target(#[from] TargetError),
    /// The robot model (`robot.urdf`, `robot.tool_frame`).
    #[error("robot: {0}")]
    Model(#[from] LoadError),
    /// The `[controller]` table.
    #[error("controller: {0}")]
    Osc(#[from] OscError),
    /// The `[plant]` table or the initial state.
    #[error("plant: {0}")]
    Plant(#[from] PlantError),
    /// The `[camera_rig]` or `[vision]` tables.
    #[error("vision: {0}")]
    Vision(#[from] VisionError),
    /// The `[ball]` table.
    #[error("ball: {0}")]
    Ball(#[from] HumanError),
    /// The start pose (`supervisor.initial_state.position`) cannot be reached from `robot.q_seed`.
    #[error(
        "supervisor.initial_state.position: not reachable from robot.q_seed (residual {residual} m)"
    )]
    Unreachable {
        /// Remaining position error of the inverse kinematics [m].
        residual: Real,
    },
}

fn field_err(field: impl Into<String>, value: impl ToString, expected: &'static str) -> ServoError {
    ServoError::Field {
        field: field.into(),
        value: value.to_string(),
        expected,
    }
}

fn positive(field: &str, v: Real) -> Result<Real, ServoError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(field_err(field, v, "expected a finite value > 0"))
    }
}

fn non_negative(field: &str, v: Real) -> Result<Real, ServoError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(field_err(field, v, "expected a finite value >= 0"))
    }
}

fn finite3(field: &str, v: [Real; 3]) -> Result<Vector3<Real>, ServoError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::from(v))
    } else {
        Err(field_err(
            field,
            format!("{v:?}"),
            "expected three finite numbers",
        ))
    }
}

/// A fault of the schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultKind {
    /// An occluder (a hand) covers one camera: every frame of that camera sees the cover.
    CoverCamera(Camera),
    /// The vision stage delivers nothing (a stalled vision thread).
    Stall,
}

/// One entry of the fault schedule: `kind` is active for `start <= t < end` [s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultSpec {
    /// What happens.
    pub kind: FaultKind,
    /// Start time [s].
    pub start: Real,
    /// End time [s].
    pub end: Real,
}

impl FaultSpec {
    /// Whether the fault is active at `t` [s].
    pub fn active(&self, t: Real) -> bool {
        t >= self.start && t < self.end
    }
}

/// The vision side of a simulated scenario.
#[derive(Clone, Debug)]
pub struct VisionSpec {
    /// The calibrated stereo pair (`[camera_rig]`).
    pub rig: StereoRig,
    /// Synthetic scene: ball radius and colour, noise, frame rate, latency, seed.
    #[cfg(feature = "vision")]
    pub scene: SceneParams,
    /// Tracker parameters (defaults, with the ball radius of the scene).
    #[cfg(feature = "vision")]
    pub tracker: TrackerConfig,
    /// Simulated tracker run time [s].
    pub processing_latency: Real,
    /// What can hide the ball from a camera (`vision.occlusion`).
    pub occlusion: OcclusionModel,
}

/// What can hide the ball from a camera in a simulated scenario (`[vision] occlusion`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OcclusionModel {
    /// `"occluders"` (default): only the hands of the fault schedule's `cover_camera` faults,
    /// tested on the ray from the camera centre to the ball centre (a hit covers the camera).
    #[default]
    Occluders,
    /// `"scene"`: also the robot's links and the obstacles, tested on rays to the ball centre
    /// and to 8 points of its silhouette; the hidden share is rendered as a partial occlusion
    /// (`vision::Fault::PartialOcclusion`) from the side the hidden rays lie on. With the
    /// flange as the tracked point (the shipped scenarios) the wrist hides most of the ball
    /// whenever tracking is good, so this needs a tool frame ahead of the flange.
    Scene,
}

/// The tool orientation of a scenario (`[orientation]`): limits B of the orientation DOFs of the
/// Cartesian OTG and the two orientation targets.
///
/// Orientations are given as rotation vectors θ [rad] in the base frame *relative to the start
/// orientation* `R_0` of the tool (the one the inverse kinematics reaches from `robot.q_seed`):
/// `R = exp([θ]×) · R_0`. These are exactly the exponential coordinates of the Cartesian OTG
/// (`otg::cartesian`, reference orientation `R_0`), so the limits apply per component of θ̇, θ̈,
/// θ⃛. Keep `|θ|` well below π.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientationSpec {
    /// Limits B of θ per component [rad/s, rad/s², rad/s³]. Default 1, 5, 50 on every axis.
    pub limits: [AxisLimits; 3],
    /// Orientation target while tracking the ball [rad]. Default zero: the start orientation.
    pub tracking: Vector3<Real>,
    /// Orientation of the safe state (while the supervisor holds or is safe) [rad]. Default:
    /// the tracking orientation.
    pub safe: Vector3<Real>,
}

impl Default for OrientationSpec {
    fn default() -> Self {
        let axis = AxisLimits {
            max_velocity: 1.0,
            max_acceleration: 5.0,
            max_jerk: 50.0,
        };
        Self {
            limits: [axis; 3],
            tracking: Vector3::zeros(),
            safe: Vector3::zeros(),
        }
    }
}

/// A validated scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Name (for reports).
    pub name: String,
    /// Simulated duration [s].
    pub duration: Real,
    /// The robot model, loaded from `robot.urdf` (with `robot.armature`).
    pub model: Model,
    /// The URDF path as resolved.
    pub urdf: PathBuf,
    /// Seed of the inverse kinematics to the start position [rad].
    pub q_seed: [Real; DOF],
    /// Plant parameters.
    pub plant: RapierConfig<DOF>,
    /// Controller configuration (obstacles included; posture empty = the start configuration).
    pub osc: OscConfig,
    /// Supervisor configuration (limits B, workspace, safe state, start position).
    pub supervisor: SupervisorConfig,
    /// Tool orientation: limits B of the orientation DOFs, tracking and safe orientations.
    pub orientation: OrientationSpec,
    /// Static obstacles shared by the plant and the controller.
    pub obstacles: Vec<Obstacle>,
    /// Cameras and tracker.
    pub vision: VisionSpec,
    /// The scripted "human" moving the ball.
    pub ball: BallMotionSpec,
    /// Fault schedule.
    pub faults: Vec<FaultSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    scenario: RawHead,
    robot: RawRobot,
    #[serde(default)]
    plant: RawPlant,
    #[serde(default)]
    controller: RawController,
    // Parsed by the target stage itself from the whole text.
    #[allow(dead_code)]
    supervisor: toml::Value,
    #[serde(default)]
    orientation: RawOrientation,
    #[serde(default)]
    obstacles: Vec<RawObstacle>,
    camera_rig: Option<StereoRigSpec>,
    #[serde(default)]
    vision: RawVision,
    ball: BallMotionSpec,
    #[serde(default)]
    faults: Vec<RawFault>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHead {
    name: String,
    duration: Real,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    urdf: PathBuf,
    tool_frame: String,
    q_seed: [Real; DOF],
    #[serde(default)]
    armature: Vec<Real>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlant {
    #[serde(default = "default_substeps")]
    substeps: usize,
    #[serde(default)]
    damping: [Real; DOF],
}

impl Default for RawPlant {
    fn default() -> Self {
        Self {
            substeps: default_substeps(),
            damping: [0.0; DOF],
        }
    }
}

fn default_substeps() -> usize {
    4
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawController {
    position_stiffness: Option<Real>,
    position_damping: Option<Real>,
    orientation_stiffness: Option<Real>,
    orientation_damping: Option<Real>,
    posture: Option<Vec<Real>>,
    posture_weight: Option<Real>,
    torque_limits: Option<Vec<Real>>,
    #[serde(default)]
    excluded_link_pairs: Vec<(String, String)>,
    safety_distance: Option<Real>,
    influence_distance: Option<Real>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawOrientation {
    max_velocity: Option<[Real; 3]>,
    max_acceleration: Option<[Real; 3]>,
    max_jerk: Option<[Real; 3]>,
    tracking: Option<[Real; 3]>,
    safe: Option<[Real; 3]>,
}

impl RawOrientation {
    fn validate(&self) -> Result<OrientationSpec, ServoError> {
        let mut spec = OrientationSpec::default();
        let lim = |name: &str, v: Option<[Real; 3]>, k: usize, default: Real| match v {
            Some(v) => positive(&format!("orientation.{name}[{k}]"), v[k]),
            None => Ok(default),
        };
        for k in 0..3 {
            let d = spec.limits[k];
            spec.limits[k] = AxisLimits {
                max_velocity: lim("max_velocity", self.max_velocity, k, d.max_velocity)?,
                max_acceleration: lim(
                    "max_acceleration",
                    self.max_acceleration,
                    k,
                    d.max_acceleration,
                )?,
                max_jerk: lim("max_jerk", self.max_jerk, k, d.max_jerk)?,
            };
        }
        let angle = |name: &str, v: [Real; 3]| -> Result<Vector3<Real>, ServoError> {
            let field = format!("orientation.{name}");
            let t = finite3(&field, v)?;
            if t.norm() < 0.9 * std::f64::consts::PI {
                Ok(t)
            } else {
                Err(field_err(
                    field,
                    format!("{v:?}"),
                    "expected a rotation vector shorter than 0.9 π rad",
                ))
            }
        };
        if let Some(v) = self.tracking {
            spec.tracking = angle("tracking", v)?;
        }
        spec.safe = match self.safe {
            Some(v) => angle("safe", v)?,
            None => spec.tracking,
        };
        Ok(spec)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
enum RawObstacle {
    Box {
        name: String,
        center: [Real; 3],
        size: [Real; 3],
    },
    Sphere {
        name: String,
        center: [Real; 3],
        radius: Real,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVision {
    #[serde(default = "default_noise")]
    noise_std: Real,
    #[serde(default = "default_frame_rate")]
    frame_rate: Real,
    #[serde(default = "default_latency")]
    latency: Real,
    #[serde(default = "default_processing")]
    processing_latency: Real,
    #[serde(default = "default_ball_radius")]
    ball_radius: Real,
    #[serde(default = "default_seed")]
    seed: u64,
    #[serde(default)]
    occlusion: OcclusionModel,
}

impl Default for RawVision {
    fn default() -> Self {
        Self {
            noise_std: default_noise(),
            frame_rate: default_frame_rate(),
            latency: default_latency(),
            processing_latency: default_processing(),
            ball_radius: default_ball_radius(),
            seed: default_seed(),
            occlusion: OcclusionModel::default(),
        }
    }
}

fn default_noise() -> Real {
    4.0
}
fn default_frame_rate() -> Real {
    60.0
}
fn default_latency() -> Real {
    0.008
}
fn default_processing() -> Real {
    0.005
}
fn default_ball_radius() -> Real {
    0.03
}
fn default_seed() -> u64 {
    1
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFault {
    kind: String,
    #[serde(default)]
    camera: Option<String>,
    start: Real,
    end: Real,
}

impl Scenario {
    /// Joint torque limits used for reports [N·m]: the controller's own limits where the scenario
    /// sets them, else the URDF's effort limits.
    pub fn torque_limits(&self) -> Vec<Real> {
        if self.osc.torque_limits.is_empty() {
            self.model.joint_limits().iter().map(|l| l.effort).collect()
        } else {
            self.osc.torque_limits.clone()
        }
    }

    /// Reads and validates a scenario file; relative paths inside it (`robot.urdf`) are
    /// relative to the file's directory.
    ///
    /// # Errors
    /// [`ServoError`] naming the file or the field.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ServoError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ServoError::Io {
            path: path.to_owned(),
            source,
        })?;
        let dir = path.parent().unwrap_or_else(|| Path::new("."));
        Self::from_toml_str(&text, dir)
    }

    /// Parses and validates a scenario; relative paths are taken relative to `dir`.
    ///
    /// # Errors
    /// [`ServoError`] naming the field.
    pub fn from_toml_str(text: &str, dir: &Path) -> Result<Self, ServoError> {
        let raw: Raw = toml::from_str(text)?;
        let supervisor = SupervisorConfig::from_toml_str(text)?;
        let duration = positive("scenario.duration", raw.scenario.duration)?;
        let urdf = if raw.robot.urdf.is_absolute() {
            raw.robot.urdf.clone()
        } else {
            dir.join(&raw.robot.urdf)
        };
        let mut model = Model::from_urdf(&urdf)?;
        if model.nv() != DOF {
            return Err(field_err(
                "robot.urdf",
                urdf.display(),
                "expected a robot with 7 joints",
            ));
        }
        if !raw.robot.armature.is_empty() {
            model.set_armature(&raw.robot.armature)?;
        }
        model.frame_id(&raw.robot.tool_frame)?;
        for (j, q) in raw.robot.q_seed.iter().enumerate() {
            if !q.is_finite() {
                return Err(field_err(
                    format!("robot.q_seed[{j}]"),
                    q,
                    "expected a finite angle",
                ));
            }
        }
        if raw.plant.substeps == 0 {
            return Err(field_err("plant.substeps", 0, "expected at least 1"));
        }
        for (j, d) in raw.plant.damping.iter().enumerate() {
            non_negative(&format!("plant.damping[{j}]"), *d)?;
        }
        let plant = RapierConfig {
            period: supervisor.cycle_time,
            substeps: raw.plant.substeps,
            damping: raw.plant.damping,
            ..RapierConfig::default()
        };
        let mut obstacles = Vec::with_capacity(raw.obstacles.len());
        for (i, o) in raw.obstacles.iter().enumerate() {
            let f = |name: &str| format!("obstacles[{i}].{name}");
            obstacles.push(match o {
                RawObstacle::Box { name, center, size } => {
                    let c = finite3(&f("center"), *center)?;
                    for (k, s) in size.iter().enumerate() {
                        positive(&format!("obstacles[{i}].size[{k}]"), *s)?;
                    }
                    Obstacle::cuboid(
                        name,
                        Isometry3::translation(c.x, c.y, c.z),
                        Vector3::from(*size),
                    )
                }
                RawObstacle::Sphere {
                    name,
                    center,
                    radius,
                } => Obstacle::ball(
                    name,
                    finite3(&f("center"), *center)?,
                    positive(&f("radius"), *radius)?,
                ),
            });
        }
        let c = &raw.controller;
        let mut osc = OscConfig::new(&raw.robot.tool_frame);
        osc.period = supervisor.cycle_time;
        if let Some(v) = c.position_stiffness {
            osc.gains.position_stiffness = v;
        }
        if let Some(v) = c.position_damping {
            osc.gains.position_damping = v;
        }
        if let Some(v) = c.orientation_stiffness {
            osc.gains.orientation_stiffness = v;
        }
        if let Some(v) = c.orientation_damping {
            osc.gains.orientation_damping = v;
        }
        if let Some(v) = &c.posture {
            osc.posture.posture = v.clone();
        }
        if let Some(v) = c.posture_weight {
            osc.weights.posture = v;
        }
        if let Some(v) = &c.torque_limits {
            osc.torque_limits = v.clone();
        }
        osc.collision.excluded_link_pairs = c.excluded_link_pairs.clone();
        if let Some(v) = c.safety_distance {
            osc.collision.safety_distance = v;
        }
        if let Some(v) = c.influence_distance {
            osc.collision.influence_distance = v;
        }
        osc.collision.obstacles = obstacles.clone();
        // Validate the controller configuration against the model now (errors name the field).
        crate::osc::Osc::new(&model, osc.clone())?;

        let rig = match &raw.camera_rig {
            Some(spec) => StereoRig::try_from(spec)?,
            None => StereoRig::example(),
        };
        let v = &raw.vision;
        let processing_latency = non_negative("vision.processing_latency", v.processing_latency)?;
        positive("vision.frame_rate", v.frame_rate)?;
        non_negative("vision.latency", v.latency)?;
        non_negative("vision.noise_std", v.noise_std)?;
        positive("vision.ball_radius", v.ball_radius)?;
        #[cfg(not(feature = "vision"))]
        let _ = v.seed;
        let vision = VisionSpec {
            rig,
            #[cfg(feature = "vision")]
            scene: SceneParams {
                ball_radius: v.ball_radius,
                noise_std: v.noise_std,
                frame_rate: v.frame_rate,
                latency: v.latency,
                seed: v.seed,
                ..SceneParams::default()
            },
            #[cfg(feature = "vision")]
            tracker: TrackerConfig {
                ball_radius: v.ball_radius,
                ..TrackerConfig::default()
            },
            processing_latency,
            occlusion: v.occlusion,
        };
        let orientation = raw.orientation.validate()?;
        let ball = raw.ball.validate()?;
        let mut faults = Vec::with_capacity(raw.faults.len());
        for (i, f) in raw.faults.iter().enumerate() {
            let start = non_negative(&format!("faults[{i}].start"), f.start)?;
            let end = positive(&format!("faults[{i}].end"), f.end)?;
            if end <= start {
                return Err(field_err(
                    format!("faults[{i}].end"),
                    end,
                    "expected end > start",
                ));
            }
            let kind = match (f.kind.as_str(), f.camera.as_deref()) {
                ("cover_camera", Some("left")) => FaultKind::CoverCamera(Camera::Left),
                ("cover_camera", Some("right")) => FaultKind::CoverCamera(Camera::Right),
                ("cover_camera", other) => {
                    return Err(field_err(
                        format!("faults[{i}].camera"),
                        format!("{other:?}"),
                        "expected \"left\" or \"right\"",
                    ));
                }
                ("stall", _) => FaultKind::Stall,
                (other, _) => {
                    return Err(field_err(
                        format!("faults[{i}].kind"),
                        other,
                        "expected \"cover_camera\" or \"stall\"",
                    ));
                }
            };
            faults.push(FaultSpec { kind, start, end });
        }
        Ok(Self {
            name: raw.scenario.name,
            duration,
            model,
            urdf,
            q_seed: raw.robot.q_seed,
            plant,
            osc,
            supervisor,
            orientation,
            obstacles,
            vision,
            ball,
            faults,
        })
    }

    /// Number of control cycles of the run.
    pub fn cycles(&self) -> usize {
        (self.duration / self.supervisor.cycle_time).round() as usize
    }
}
