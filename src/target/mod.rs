//! Target supervisor: validity, watchdog, safe state, workspace limits, eqn (9)
//! (stage: vision → **target** → otg).
//!
//! Once per 1 ms control cycle, [`Supervisor::update`] turns the newest vision measurement
//! ([`TargetMeasurement`](crate::vision::TargetMeasurement)) and the OTG's current state
//! ([`MotionState`]) into the OTG target `M_trgt = (P, V, 0)` and a [`Verdict`].
//!
//! ```
//! use nalgebra::Vector3;
//! use otg_servo::target::{FaultReason, MotionState, Supervisor, SupervisorConfig, Verdict};
//! use otg_servo::vision::{MeasurementQuality, TargetMeasurement};
//!
//! let config = SupervisorConfig::from_toml_str(include_str!("../../examples/supervisor.toml"))?;
//! let mut supervisor = Supervisor::new(config);
//! let state = MotionState::at_rest(Vector3::new(-0.45, 0.0, 0.53));
//! let ball = TargetMeasurement {
//!     capture_time: 0.0,
//!     position: Vector3::new(0.5, 0.0, 0.6), // outside the box (x <= 0.2)
//!     velocity: Vector3::new(1.0, 0.0, 0.0),
//!     orientation: None,
//!     valid: true,
//!     quality: MeasurementQuality::default(),
//! };
//! // No measurement yet: the safe state.
//! let cmd = supervisor.update(0.0, None, &state);
//! assert_eq!(cmd.verdict, Verdict::Safe(FaultReason::NoMeasurement));
//! // One good measurement is not enough to resume tracking (hysteresis) ...
//! let cmd = supervisor.update(0.001, Some(&ball), &state);
//! assert!(matches!(cmd.verdict, Verdict::Safe(_)));
//! // ... and the stream stopping trips the watchdog.
//! let cmd = supervisor.update(0.2, Some(&ball), &state);
//! assert_eq!(cmd.verdict, Verdict::Safe(FaultReason::Stale));
//! # Ok::<(), otg_servo::target::TargetError>(())
//! ```
//!
//! # Selection, eqns (5)–(7)
//!
//! The vision target `M_trgt◇ = (P◇, V◇, 0)` (eqn (5)) is used only while σ = 1 (eqn (6)).
//! Here σ is the conjunction of every gate below (the paper writes σ = τ ∨ ϑ with active-low
//! failure flags; we name the conditions instead):
//!
//! * **validity ϑ**: the measurement's `valid` flag is true;
//! * **finite**: capture time, position, velocity and orientation are not NaN / inf;
//! * **latency**: `now − capture_time <= max_latency` and not stamped in the future;
//! * **outliers**: `|V◇| <= max_target_speed` and the position is within
//!   `jump_tolerance + max_target_speed·Δt` of the last accepted measurement moved on by its
//!   velocity (`Δt` between capture times; a capture time going backwards is an outlier). The
//!   allowance grows with `Δt`, so a target that really moved is re-acquired;
//! * **watchdog τ**: a *new* measurement (new capture time) arrived within `watchdog_timeout`,
//!   measured on the control clock from the cycle in which the last one was seen — independent
//!   of the vision thread, which may hang.
//!
//! A failing measurement switches to the safe state `M_trgt*` at once; the next one is gated
//! again. The safe state ([`SafeStatePolicy`]) is a predefined safe position, *stop where you
//! are* (the end point of the fastest jerk-limited brake of the current state), or *hold the
//! last valid target* at rest for a grace period, then one of the other two. Tracking resumes
//! only after `recovery_samples` consecutive good measurements spanning at least
//! `recovery_time` (hysteresis: a flickering tracker cannot make the robot switch back and forth
//! at camera rate). While tracking, the target position is the measured one moved on by its
//! velocity to the current cycle (bounded by `max_latency`).
//!
//! Every switch of the verdict is recorded with its time and reason in a preallocated ring
//! buffer ([`EventLog`]), read outside the real-time path.
//!
//! # Workspace, eqn (8)
//!
//! The selected target position is projected into the workspace
//! ([`Workspace`](crate::limits::workspace::Workspace): an axis-aligned box or any convex
//! polytope, on parry shapes), optionally `margin` inside it; a projected tracking target is
//! reported as [`Verdict::Clamped`].
//!
//! # Velocity adaptation, eqn (9)
//!
//! Eqn (8) alone keeps only the end point inside. [`adapt_target`] adapts `V` (and keeps `A = 0`)
//! from the target position, the workspace, the current state and the limits B so that the
//! OTG's whole trajectory stays inside: see [`adapt`] for the braking-distance argument and
//! [`braking`] for the distances under jerk and acceleration limits.
//!
//! # Real-time discipline
//!
//! [`Supervisor::update`], [`adapt_target`] and the functions of [`braking`] do not allocate,
//! lock, log or format (`tests/target_alloc.rs` counts allocations).

pub mod adapt;
pub mod braking;
mod config;
mod events;
mod supervisor;

pub use adapt::{
    Adaptation, AdaptedTarget, CartesianLimits, MotionState, adapt_target, brake_end, is_viable,
};
pub use braking::AxisLimits;
pub use config::{SafeFallback, SafeStatePolicy, SupervisorConfig, TargetError};
pub use events::{Event, EventLog};
pub use supervisor::{FaultReason, Supervisor, TargetCommand, Verdict};
