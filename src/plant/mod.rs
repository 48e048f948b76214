//! The plant: rapier-simulated robot, exact model plant, or a robot interface (stage: osc → **plant**).
//!
//! ```text
//!            ┌──────────────── one control period T (1 ms) ────────────────┐
//!  plant.measurement() ──► JointMeasurement { time, q, q̇, τ } ──► controller
//!  plant.command(&τ)   ◄── joint torques for the next period  ◄── controller
//!  plant.step()        ──► the plant advances by T (simulation) or waits for the next robot tick
//! ```
//!
//! # The cycle contract ([`Plant`])
//!
//! Every implementation, simulated or real, has the same three calls per control period:
//!
//! 1. [`Plant::measurement`] returns the joint state sampled at the start of the period: time on
//!    the control clock, positions q [rad], velocities q̇ [rad/s] and the torque applied during the
//!    previous period [N·m]. It is a small `Copy` value.
//! 2. [`Plant::command`] hands over the joint torques to hold during the coming period. Torques
//!    beyond a joint's effort limit are clamped (and reported); a non-finite command is refused and
//!    the plant keeps the last accepted torques (what a drive does on a lost packet).
//! 3. [`Plant::step`] advances the plant to the start of the next period. A simulation integrates
//!    its dynamics over `T`; a real robot interface blocks until the robot's next state packet.
//!
//! The statuses ([`CommandStatus`], [`StepStatus`]) are `Copy` enums the loop must handle; set-up
//! problems are [`PlantError`]s.
//!
//! ```
//! use nalgebra::SVector;
//! use otg_servo::model::{generalized_gravity, Data, Model};
//! use otg_servo::plant::{Plant, RapierConfig, RapierPlant, StepStatus};
//!
//! let model = Model::from_urdf(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/kuka_lwr4/kuka_lwr4.urdf"))?;
//! let mut data = Data::new(&model);
//! let q0 = SVector::<f64, 7>::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
//! let mut plant = RapierPlant::<7>::new(&model, RapierConfig::default(), &q0, &SVector::zeros())?;
//! for _ in 0..100 {
//!     let m = plant.measurement();                       // 1. read the joint state
//!     let g = generalized_gravity(&model, &mut data, m.q.as_slice())?;
//!     plant.command(&SVector::from_column_slice(g.as_slice())); // 2. torques (here: hold the pose)
//!     assert_eq!(plant.step(), StepStatus::Ok);         // 3. one period
//! }
//! let m = plant.measurement();
//! assert!((m.time - 0.1).abs() < 1e-12 && (m.q - q0).amax() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # A robot interface (e.g. KUKA FRI) implements the same trait
//!
//! The simulation is one implementation of [`Plant`]. A real 1 kHz interface such as the KUKA
//! Fast Research Interface of the LWR IV plugs in behind the same three calls, with the robot's
//! clock instead of an integrator:
//!
//! * `measurement()` returns the last state packet received from the robot controller (measured
//!   joint positions, velocities from the drive encoders or a filtered difference, measured or
//!   commanded torques, the packet's timestamp converted to the control clock). It never blocks.
//! * `command(&τ)` validates and clamps τ exactly as the simulation does, and writes it into the
//!   outgoing packet buffer (for FRI: joint-impedance mode with zero stiffness and damping, so that
//!   the commanded additional torque is the joint torque on top of the robot's own gravity
//!   compensation; the interface subtracts g(q) from the model's τ before sending).
//! * `step()` sends the packet and blocks on the socket until the next state packet arrives (the
//!   robot's clock paces the loop). It returns [`StepStatus::Overrun`] when the packet came late or
//!   a cycle was missed (FRI reports its communication quality), [`StepStatus::Fault`] when the
//!   robot left command mode; the servo loop then switches to its safe state.
//!
//! Across threads, the same contract is a pair of latest-value mailboxes: the interface's thread
//! publishes each state packet and takes the newest torque command, the control thread answers
//! each packet; `servo::realtime` runs the controller that way against a simulated robot thread
//! (a [`RapierPlant`] paced on the wall clock) and documents where a real interface replaces it.
//!
//! The hot calls of a hardware interface keep the same discipline as the controller: no
//! allocation, locking, logging or formatting; the network buffers are sized at connection time.
//! [`RapierPlant`] is a simulator and does not meet that discipline itself (rapier allocates in its
//! step); it is not part of the measured control budget.
//!
//! # Implementations here
//!
//! * [`RapierPlant`]: the robot as a `rapier3d-f64` multibody built from the same URDF model the
//!   controller uses, plus the scene (ball, obstacles, occluders). See its docs for the modelling
//!   choices (damping, substeps, joint stops).

mod error;
mod rapier;
mod scene;

pub use error::PlantError;
pub use rapier::{JointStops, RapierConfig, RapierPlant};
pub use scene::{BallContact, OccluderId, Sight};

use nalgebra::SVector;

use crate::math::Real;

/// One sample of the robot's joint state, at the start of a control period.
///
/// Plain data, `Copy`, read once per cycle ([`Plant::measurement`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointMeasurement<const N: usize> {
    /// Control-clock time of the sample [s].
    pub time: Real,
    /// Joint positions [rad] (coordinate order of the model).
    pub q: SVector<Real, N>,
    /// Joint velocities [rad/s].
    pub v: SVector<Real, N>,
    /// Joint torques applied during the period that ended at `time` [N·m] (after clamping).
    pub tau: SVector<Real, N>,
}

/// Outcome of [`Plant::command`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CommandStatus {
    /// Every torque was within its limit and is applied as given.
    Applied,
    /// Some torques exceeded their effort limit and were clamped to it; bit `j` of `joints` is set
    /// for each clamped joint `j` < 32.
    Saturated {
        /// Bit mask of the clamped joints.
        joints: u32,
    },
    /// The command was refused (the first offending joint is given) because a torque was not
    /// finite; the plant keeps the last accepted torques.
    NonFinite {
        /// Index of the first non-finite torque.
        joint: usize,
    },
}

/// Outcome of [`Plant::step`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepStatus {
    /// The plant advanced by one period.
    Ok,
    /// The plant advanced, but late: the step took longer than the period (real-time interfaces;
    /// a simulation never reports it).
    Overrun,
    /// The plant's state is no longer usable (a simulation produced a non-finite state, or a
    /// robot left command mode). The state is frozen at the last good sample.
    Fault,
}

/// The cycle contract of a simulated or real robot: read the joint state, command torques, step one
/// control period. See the [module docs](self) for the contract and for how a real 1 kHz interface
/// implements it.
pub trait Plant<const N: usize> {
    /// The control period T [s].
    fn period(&self) -> Real;

    /// The joint state at the start of the current period. Hot path.
    fn measurement(&self) -> JointMeasurement<N>;

    /// Sets the joint torques [N·m] held during the coming period (clamped to the effort limits;
    /// refused if not finite). Hot path.
    fn command(&mut self, tau: &SVector<Real, N>) -> CommandStatus;

    /// Advances to the start of the next period. Hot path for hardware interfaces.
    fn step(&mut self) -> StepStatus;
}

/// Clamps `tau` into `±limit` in place and reports what was done (shared by every plant).
pub(crate) fn clamp_command<const N: usize>(
    tau: &SVector<Real, N>,
    limit: &SVector<Real, N>,
    out: &mut SVector<Real, N>,
) -> CommandStatus {
    if let Some(joint) = tau.iter().position(|t| !t.is_finite()) {
        return CommandStatus::NonFinite { joint };
    }
    let mut mask = 0u32;
    for j in 0..N {
        let l = limit[j];
        let t = tau[j];
        let bit = 1u32.checked_shl(j as u32).unwrap_or(0);
        out[j] = if t > l {
            mask |= bit;
            l
        } else if t < -l {
            mask |= bit;
            -l
        } else {
            t
        };
    }
    if mask == 0 {
        CommandStatus::Applied
    } else {
        CommandStatus::Saturated { joints: mask }
    }
}

mod exact;

pub use exact::ExactPlant;
