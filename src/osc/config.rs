//! Controller configuration ([`OscConfig`]), its validation and the set-up error [`OscError`].

use thiserror::Error;

use super::workspace::Workspace;
use crate::limits::collision::CollisionConfig;
use crate::math::Real;

/// Gains of the Cartesian task acceleration
/// `ẍ* = ẍ_ref + K_d (ẋ_ref − ẋ) + K_p e` (scalar gains, the same on the three axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskGains {
    /// Position stiffness K_p [1/s²]. Default 400 (natural frequency 20 rad/s).
    pub position_stiffness: Real,
    /// Position damping K_d [1/s]. Default 40 (critical damping for 400).
    pub position_damping: Real,
    /// Orientation stiffness [1/s²]. Default 400.
    pub orientation_stiffness: Real,
    /// Orientation damping [1/s]. Default 40.
    pub orientation_damping: Real,
}

impl Default for TaskGains {
    fn default() -> Self {
        Self {
            position_stiffness: 400.0,
            position_damping: 40.0,
            orientation_stiffness: 400.0,
            orientation_damping: 40.0,
        }
    }
}

/// Weights of the QP cost terms (dimensionless relative weights; see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskWeights {
    /// Weight of the position task, per axis [1/(m/s²)²]. Default 1.
    pub position: Real,
    /// Weight of the orientation task, per axis [1/(rad/s²)²]. Default 1.
    pub orientation: Real,
    /// Weight of the joint posture task [1/(rad/s²)²]. Default 1e-4.
    pub posture: Real,
    /// Weight of the kinetic-energy regularization ½ w q̈ᵀ M q̈ [1/(kg·m²·rad²/s⁴)]. Default 1e-6.
    pub regularization: Real,
}

impl Default for TaskWeights {
    fn default() -> Self {
        Self {
            position: 1.0,
            orientation: 1.0,
            posture: 1e-4,
            regularization: 1e-6,
        }
    }
}

/// The joint posture task `q̈_post = K_p (q_post − q) − K_d q̇` (low weight, acts in the task's
/// null space).
#[derive(Clone, Debug, PartialEq)]
pub struct PostureConfig {
    /// Desired posture [rad], one per joint. Empty: all zeros.
    pub posture: Vec<Real>,
    /// Posture stiffness [1/s²]. Default 25.
    pub stiffness: Real,
    /// Posture damping [1/s]. Default 10.
    pub damping: Real,
}

impl Default for PostureConfig {
    fn default() -> Self {
        Self {
            posture: Vec::new(),
            stiffness: 25.0,
            damping: 10.0,
        }
    }
}

/// Joint position / velocity limits turned into q̈ bounds (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimitConfig {
    /// Margin kept inside the URDF position limits [rad]. Default 0.05.
    pub position_margin: Real,
    /// Deceleration assumed available for braking before a position limit [rad/s²], one per
    /// joint; empty: 5 rad/s² on every joint. Must not exceed what the torque limits allow.
    pub braking_acceleration: Vec<Real>,
    /// Joint acceleration box |q̈| ≤ this [rad/s²], one per joint; empty: 50 rad/s².
    pub max_acceleration: Vec<Real>,
    /// Horizon over which the velocity bound must be met [s]. Default 0.01.
    pub horizon: Real,
}

impl Default for JointLimitConfig {
    fn default() -> Self {
        Self {
            position_margin: 0.05,
            braking_acceleration: Vec::new(),
            max_acceleration: Vec::new(),
            horizon: 0.01,
        }
    }
}

/// How [`Osc::update`](super::Osc::update) solves its QP.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QpMethod {
    /// First the exact active-set step warm-started from the previous cycle's active rows
    /// (the equality-free optimum when none was active), accepted only with verified KKT
    /// conditions; clarabel when it misses. Default.
    #[default]
    ActiveSetThenClarabel,
    /// clarabel every cycle.
    Clarabel,
}

/// Settings handed to clarabel (the rest are clarabel's defaults, with presolve off so that the
/// in-place `update_*` calls are allowed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverConfig {
    /// Interior-point iteration limit. Default 30.
    pub max_iter: u32,
    /// Absolute and relative duality-gap tolerance and feasibility tolerance. Default 1e-7.
    pub tolerance: Real,
    /// Ruiz equilibration (computed once, on the problem at construction). Default off
    /// (measured faster, see the README).
    pub equilibrate: bool,
    /// clarabel's iterative refinement of each KKT solve. Default off: measured 0.6× the solve
    /// time at the same iteration count and accuracy (`examples/05_osc_formulations.rs`).
    pub iterative_refinement: bool,
    /// Which solver path to take. Default [`QpMethod::ActiveSetThenClarabel`].
    pub method: QpMethod,
    /// Working-set changes the active-set step may make before it gives up and clarabel is
    /// called. Default 16 (on random QPs 8 left 25 of 600 solvable QPs to clarabel, 16 left 5,
    /// 32 the same 5; one correction is a handful of n×n triangular solves).
    pub active_set_corrections: u32,
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            max_iter: 30,
            tolerance: 1e-7,
            equilibrate: false,
            iterative_refinement: false,
            method: QpMethod::ActiveSetThenClarabel,
            active_set_corrections: 16,
        }
    }
}

/// Everything [`Osc::new`](super::Osc::new) needs besides the model. Plain data with
/// documented defaults ([`OscConfig::new`]).
#[derive(Clone, Debug)]
pub struct OscConfig {
    /// Name of the controlled frame (link or joint frame of the URDF).
    pub tool_frame: String,
    /// Control period [s]. Default 0.001.
    pub period: Real,
    /// Cartesian task gains.
    pub gains: TaskGains,
    /// Cost weights.
    pub weights: TaskWeights,
    /// Posture task.
    pub posture: PostureConfig,
    /// Joint limits handling.
    pub joint_limits: JointLimitConfig,
    /// Torque limits [N·m], one per joint; empty: the URDF effort limits.
    pub torque_limits: Vec<Real>,
    /// Joint damping of the fallback torque τ = g(q) − D q̇ [N·m·s/rad], one per joint; empty:
    /// 5 N·m·s/rad on every joint.
    pub fallback_damping: Vec<Real>,
    /// End-effector workspace (tool-frame origin), `None`: unconstrained.
    pub workspace: Option<Workspace>,
    /// Collision avoidance (obstacles, self-collision, dampers).
    pub collision: CollisionConfig,
    /// clarabel settings.
    pub solver: SolverConfig,
}

impl OscConfig {
    /// Defaults for the tool frame `tool_frame`.
    pub fn new(tool_frame: &str) -> Self {
        Self {
            tool_frame: tool_frame.to_owned(),
            period: 0.001,
            gains: TaskGains::default(),
            weights: TaskWeights::default(),
            posture: PostureConfig::default(),
            joint_limits: JointLimitConfig::default(),
            torque_limits: Vec::new(),
            fallback_damping: Vec::new(),
            workspace: None,
            collision: CollisionConfig::default(),
            solver: SolverConfig::default(),
        }
    }
}

/// Why a controller could not be built: every variant names the configuration field.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OscError {
    /// The tool frame is not in the model.
    #[error("tool_frame: {0}")]
    ToolFrame(#[source] crate::model::LoadError),
    /// A scalar parameter is out of its range.
    #[error("{field} = {value}: {reason}")]
    InvalidParameter {
        /// The configuration field (dotted path).
        field: &'static str,
        /// The value given.
        value: Real,
        /// The range it must be in.
        reason: &'static str,
    },
    /// A per-joint vector has the wrong length.
    #[error("{field}: {got} values given, the model has {expected} joints")]
    WrongLength {
        /// The configuration field.
        field: &'static str,
        /// Number of joints.
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// A per-joint value is out of its range.
    #[error("{field}[{joint}] = {value}: {reason}")]
    InvalidJointValue {
        /// The configuration field.
        field: &'static str,
        /// Joint index.
        joint: usize,
        /// The value given.
        value: Real,
        /// The range it must be in.
        reason: &'static str,
    },
    /// The workspace is empty or not finite.
    #[error("workspace: {reason}")]
    InvalidWorkspace {
        /// Why.
        reason: &'static str,
    },
    /// The collision configuration is invalid.
    #[error("collision: {0}")]
    Collision(#[from] crate::limits::collision::CollisionError),
    /// clarabel rejected the problem at set-up.
    #[error("solver set-up failed: {0}")]
    Solver(#[source] clarabel::solver::SolverError),
}

/// `value` must be finite and > 0.
pub(crate) fn positive(field: &'static str, value: Real) -> Result<Real, OscError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(OscError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// `value` must be finite and ≥ 0.
pub(crate) fn non_negative(field: &'static str, value: Real) -> Result<Real, OscError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(OscError::InvalidParameter {
            field,
            value,
            reason: "must be finite and ≥ 0",
        })
    }
}

/// A per-joint vector: `given` (checked, length n, each value by `check`) or `default` on
/// every joint when `given` is empty.
pub(crate) fn per_joint(
    field: &'static str,
    given: &[Real],
    n: usize,
    default: impl Fn(usize) -> Real,
    strictly_positive: bool,
) -> Result<Vec<Real>, OscError> {
    if given.is_empty() {
        return Ok((0..n).map(default).collect());
    }
    if given.len() != n {
        return Err(OscError::WrongLength {
            field,
            expected: n,
            got: given.len(),
        });
    }
    for (joint, &value) in given.iter().enumerate() {
        let ok = value.is_finite()
            && if strictly_positive {
                value > 0.0
            } else {
                value >= 0.0
            };
        if !ok {
            return Err(OscError::InvalidJointValue {
                field,
                joint,
                value,
                reason: if strictly_positive {
                    "must be finite and > 0"
                } else {
                    "must be finite and ≥ 0"
                },
            });
        }
    }
    Ok(given.to_vec())
}
