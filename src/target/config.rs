//! Supervisor configuration: the `[supervisor]` table of a scenario file (TOML), validated at
//! load with errors naming the field and the value.
//!
//! ```toml
//! [supervisor]
//! cycle_time = 0.001          # control cycle T [s]
//! watchdog_timeout = 0.05     # τ fires when no new measurement arrived for this long [s]
//! max_latency = 0.1           # a measurement older than this (capture → now) is stale [s]
//! max_target_speed = 3.0      # fastest plausible target [m/s] (outlier gate)
//! jump_tolerance = 0.03       # allowed position jump beyond max_target_speed·Δt [m]
//! recovery_samples = 5        # consecutive good measurements before tracking resumes
//! recovery_time = 0.08        # ... spanning at least this long [s]
//! margin = 0.0                # targets are projected this far inside the workspace [m]
//!
//! [supervisor.limits]         # Cartesian limits B of the position axes x, y, z
//! max_velocity = [1.0, 1.0, 1.0]          # [m/s]
//! max_acceleration = [5.0, 5.0, 5.0]      # [m/s²]
//! max_jerk = [50.0, 50.0, 50.0]           # [m/s³]
//!
//! [supervisor.workspace]      # kind = "box" (min, max) or "polytope" (points = [[x, y, z], ...])
//! kind = "box"
//! min = [-0.8, -0.6, 0.25]
//! max = [0.2, 0.6, 1.0]
//!
//! [supervisor.safe_state]     # policy = "safe_pose" | "stop" | "hold_last"
//! policy = "hold_last"
//! grace_period = 0.2          # hold the last valid target this long [s] ...
//! then = "safe_pose"          # ... then "safe_pose" or "stop"
//! position = [-0.449718, 0.0, 0.531362]   # safe position [m] (paper, Sec. V-B)
//!
//! [supervisor.initial_state]  # where the OTG starts [m], [m/s], [m/s²]
//! position = [-0.449718, 0.0, 0.531362]
//! ```

use nalgebra::Vector3;
use serde::Deserialize;
use thiserror::Error;

use super::adapt::{CartesianLimits, MotionState, is_viable};
use super::braking::AxisLimits;
use crate::Real;
use crate::limits::workspace::{Workspace, WorkspaceError};

/// Setup-time errors of the target supervisor.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TargetError {
    /// The file is not valid TOML or a field has the wrong type (the message names it).
    #[error("supervisor configuration: {0}")]
    Toml(#[from] toml::de::Error),
    /// A field has an invalid value.
    #[error("supervisor.{field} = {value}: {expected}")]
    Field {
        /// Dotted path of the field below `[supervisor]`.
        field: String,
        /// The value found, as written.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// The workspace could not be built.
    #[error("supervisor.workspace: {0}")]
    Workspace(#[source] WorkspaceError),
}

/// What to do when vision fails: the safe state `M_trgt*` of eqn (6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SafeStatePolicy {
    /// Move to a predefined safe position [m] and stop there.
    SafePose(Vector3<Real>),
    /// Stop where you are: brake as fast as the limits allow, at the brake end point.
    Stop,
    /// Hold the last valid target (at rest) for `grace_period` [s], then fall back.
    HoldLast {
        /// How long the last valid target is held [s].
        grace_period: Real,
        /// What follows the grace period.
        then: SafeFallback,
    },
}

/// The safe state after a [`SafeStatePolicy::HoldLast`] grace period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SafeFallback {
    /// Move to this safe position [m].
    SafePose(Vector3<Real>),
    /// Stop where you are.
    Stop,
}

/// The validated supervisor configuration (see the module docs for the file format).
#[derive(Clone, Debug)]
pub struct SupervisorConfig {
    /// Control cycle T [s].
    pub cycle_time: Real,
    /// Watchdog τ: no new measurement for longer than this → safe state [s].
    pub watchdog_timeout: Real,
    /// Largest accepted capture-to-now latency of a measurement [s].
    pub max_latency: Real,
    /// Fastest plausible target speed [m/s]; faster velocities or jumps are outliers.
    pub max_target_speed: Real,
    /// Allowed position jump beyond `max_target_speed · Δt` [m].
    pub jump_tolerance: Real,
    /// Consecutive good measurements needed to resume tracking.
    pub recovery_samples: u32,
    /// Least time the good measurements must span before tracking resumes [s].
    pub recovery_time: Real,
    /// Targets are projected this far inside the workspace [m].
    pub margin: Real,
    /// Capacity of the event ring buffer.
    pub event_capacity: usize,
    /// Cartesian limits B of the position axes.
    pub limits: CartesianLimits,
    /// The workspace of eqn (8).
    pub workspace: Workspace,
    /// The safe state `M_trgt*`.
    pub safe_state: SafeStatePolicy,
    /// The OTG's initial state.
    pub initial_state: MotionState,
}

#[derive(Deserialize)]
struct RawScenario {
    supervisor: RawSupervisor,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSupervisor {
    #[serde(default = "default_cycle")]
    cycle_time: Real,
    watchdog_timeout: Real,
    max_latency: Option<Real>,
    max_target_speed: Real,
    jump_tolerance: Real,
    #[serde(default = "default_recovery_samples")]
    recovery_samples: u32,
    #[serde(default)]
    recovery_time: Real,
    #[serde(default)]
    margin: Real,
    #[serde(default = "default_capacity")]
    event_capacity: usize,
    limits: RawLimits,
    workspace: RawWorkspace,
    safe_state: RawSafeState,
    initial_state: RawInitial,
}

fn default_cycle() -> Real {
    0.001
}
fn default_recovery_samples() -> u32 {
    3
}
fn default_capacity() -> usize {
    1024
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLimits {
    max_velocity: [Real; 3],
    max_acceleration: [Real; 3],
    max_jerk: [Real; 3],
}

#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum RawWorkspace {
    Box { min: [Real; 3], max: [Real; 3] },
    Polytope { points: Vec<[Real; 3]> },
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum RawFallback {
    SafePose,
    Stop,
}

#[derive(Deserialize)]
#[serde(tag = "policy", rename_all = "snake_case", deny_unknown_fields)]
enum RawSafeState {
    SafePose {
        position: [Real; 3],
    },
    Stop,
    HoldLast {
        grace_period: Real,
        then: RawFallback,
        position: Option<[Real; 3]>,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    position: [Real; 3],
    velocity: Option<[Real; 3]>,
    acceleration: Option<[Real; 3]>,
}

fn field_err(
    field: impl Into<String>,
    value: impl ToString,
    expected: &'static str,
) -> TargetError {
    TargetError::Field {
        field: field.into(),
        value: value.to_string(),
        expected,
    }
}

fn positive(field: &str, v: Real) -> Result<Real, TargetError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(field_err(field, v, "expected a finite value > 0"))
    }
}

fn non_negative(field: &str, v: Real) -> Result<Real, TargetError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(field_err(field, v, "expected a finite value >= 0"))
    }
}

fn finite3(field: &str, v: [Real; 3]) -> Result<Vector3<Real>, TargetError> {
    for (k, c) in v.iter().enumerate() {
        if !c.is_finite() {
            return Err(field_err(
                format!("{field}[{k}]"),
                c,
                "expected a finite value",
            ));
        }
    }
    Ok(Vector3::from(v))
}

fn inside(
    field: &str,
    p: Vector3<Real>,
    workspace: &Workspace,
) -> Result<Vector3<Real>, TargetError> {
    if workspace.contains(&p, 1e-12) {
        Ok(p)
    } else {
        Err(field_err(
            field,
            format!("[{}, {}, {}]", p.x, p.y, p.z),
            "expected a position inside the workspace",
        ))
    }
}

impl SupervisorConfig {
    /// Parses and validates the `[supervisor]` table of a scenario file (other tables are
    /// ignored).
    ///
    /// # Errors
    /// [`TargetError`] naming the field and the value.
    pub fn from_toml_str(text: &str) -> Result<Self, TargetError> {
        let raw: RawScenario = toml::from_str(text)?;
        Self::from_raw(raw.supervisor)
    }

    #[allow(clippy::needless_range_loop)] // three axes, indexed in several arrays
    fn from_raw(r: RawSupervisor) -> Result<Self, TargetError> {
        let cycle_time = positive("cycle_time", r.cycle_time)?;
        let watchdog_timeout = positive("watchdog_timeout", r.watchdog_timeout)?;
        if watchdog_timeout < cycle_time {
            return Err(field_err(
                "watchdog_timeout",
                watchdog_timeout,
                "expected at least one cycle_time",
            ));
        }
        let max_latency = positive(
            "max_latency",
            r.max_latency.unwrap_or(2.0 * watchdog_timeout),
        )?;
        let max_target_speed = positive("max_target_speed", r.max_target_speed)?;
        let jump_tolerance = non_negative("jump_tolerance", r.jump_tolerance)?;
        if r.recovery_samples == 0 {
            return Err(field_err("recovery_samples", 0, "expected at least 1"));
        }
        let recovery_time = non_negative("recovery_time", r.recovery_time)?;
        let margin = non_negative("margin", r.margin)?;
        if r.event_capacity == 0 {
            return Err(field_err("event_capacity", 0, "expected at least 1"));
        }
        let mut axes = [AxisLimits {
            max_velocity: 1.0,
            max_acceleration: 1.0,
            max_jerk: 1.0,
        }; 3];
        for k in 0..3 {
            axes[k].max_velocity = positive(
                &format!("limits.max_velocity[{k}]"),
                r.limits.max_velocity[k],
            )?;
            axes[k].max_acceleration = positive(
                &format!("limits.max_acceleration[{k}]"),
                r.limits.max_acceleration[k],
            )?;
            axes[k].max_jerk = positive(&format!("limits.max_jerk[{k}]"), r.limits.max_jerk[k])?;
        }
        let limits = CartesianLimits { axes };
        let workspace = match r.workspace {
            RawWorkspace::Box { min, max } => Workspace::new_box(min, max),
            RawWorkspace::Polytope { points } => Workspace::new_polytope(&points),
        }
        .map_err(TargetError::Workspace)?;
        let pose = |field: &str, p: [Real; 3]| -> Result<Vector3<Real>, TargetError> {
            inside(field, finite3(field, p)?, &workspace)
        };
        let safe_state = match r.safe_state {
            RawSafeState::SafePose { position } => {
                SafeStatePolicy::SafePose(pose("safe_state.position", position)?)
            }
            RawSafeState::Stop => SafeStatePolicy::Stop,
            RawSafeState::HoldLast {
                grace_period,
                then,
                position,
            } => {
                let grace_period = non_negative("safe_state.grace_period", grace_period)?;
                let then = match (then, position) {
                    (RawFallback::Stop, _) => SafeFallback::Stop,
                    (RawFallback::SafePose, Some(p)) => {
                        SafeFallback::SafePose(pose("safe_state.position", p)?)
                    }
                    (RawFallback::SafePose, None) => {
                        return Err(field_err(
                            "safe_state.position",
                            "(missing)",
                            "expected a position when then = \"safe_pose\"",
                        ));
                    }
                };
                SafeStatePolicy::HoldLast { grace_period, then }
            }
        };
        let initial_state = MotionState {
            position: pose("initial_state.position", r.initial_state.position)?,
            velocity: finite3(
                "initial_state.velocity",
                r.initial_state.velocity.unwrap_or([0.0; 3]),
            )?,
            acceleration: finite3(
                "initial_state.acceleration",
                r.initial_state.acceleration.unwrap_or([0.0; 3]),
            )?,
        };
        for k in 0..3 {
            if initial_state.velocity[k].abs() > axes[k].max_velocity {
                return Err(field_err(
                    format!("initial_state.velocity[{k}]"),
                    initial_state.velocity[k],
                    "expected |v| <= limits.max_velocity",
                ));
            }
            if initial_state.acceleration[k].abs() > axes[k].max_acceleration {
                return Err(field_err(
                    format!("initial_state.acceleration[{k}]"),
                    initial_state.acceleration[k],
                    "expected |a| <= limits.max_acceleration",
                ));
            }
        }
        if !is_viable(&initial_state, &workspace, &limits, 1e-12) {
            return Err(field_err(
                "initial_state",
                "(velocity / acceleration)",
                "expected a state that can brake inside the workspace",
            ));
        }
        Ok(Self {
            cycle_time,
            watchdog_timeout,
            max_latency,
            max_target_speed,
            jump_tolerance,
            recovery_samples: r.recovery_samples,
            recovery_time,
            margin,
            event_capacity: r.event_capacity,
            limits,
            workspace,
            safe_state,
            initial_state,
        })
    }
}
