//! The closed loop wiring all stages (stage: the loop itself).
//!
//! ```text
//!  human (scripted ball) ─► plant scene ─► vision (SimulatedVision, 60 Hz, capture + latency)
//!        ─► ServoController::cycle: Supervisor ─► CartesianOtg (Otg<6>) ─► CartesianReference ─► Osc (QP)
//!        ─► plant (RapierPlant: command τ, step 1 ms) ─► joint state ↺
//! ```
//!
//! * [`Scenario`]: the TOML scenario file, validated at load ([`ServoError`] names the field).
//! * [`ServoController`]: the control part of one cycle (supervisor + OTG + model update + QP),
//!   what the cycle budget measures. Tool position and orientation through one 6-DOF Cartesian
//!   OTG (`otg::cartesian`, time-synchronised as in the paper); the orientation target is the
//!   scenario's tracking or safe orientation ([`OrientationSpec`]) depending on the verdict.
//! * [`Simulation`]: simulated-time mode, as fast as possible and deterministic (two runs give
//!   bit-identical [`CycleReport`]s once the wall-clock durations are removed,
//!   [`CycleReport::without_times`]).
//! * [`realtime`]: real-time mode — the controller, the (simulated) robot and the vision each
//!   in a thread of their own, joined by wait-free mailboxes the way a controller is joined to
//!   a 1 kHz robot interface: the robot thread paces everything on the wall clock, the control
//!   thread answers each state packet with torques; overruns, missed commands and per-cycle
//!   lateness are reported, and the control thread's cycle does not allocate.
//! * [`Summary`]: the figures of a run (`summary.json`).
//!
//! # One cycle (simulated time, period T)
//! 1. read the plant's joint state at `t = k·T`;
//! 2. the scripted human moves the ball; occluders cover cameras per the fault schedule;
//! 3. vision: a frame is rendered and tracked at each capture time (60 Hz); its measurement
//!    becomes available at capture + transport latency + processing latency;
//! 4. control part: supervisor (validity, watchdog, workspace, eqn (9)) → OTG one cycle →
//!    reference → QP controller → τ;
//! 5. the plant applies τ for one period.
//!
//! The control part does not allocate, lock, log or format (`tests/servo_alloc.rs`); the
//! simulation around it (rendering, rapier) does and is not part of the budget.

mod controller;
mod human;
pub mod realtime;
mod report;
mod scenario;
mod sim;

pub use controller::{ControlOutput, ControlTimes, ServoController, inverse_kinematics, tool_pose};
pub use human::{BallMotion, BallMotionSpec, HumanError, Segment, SegmentKind};
pub use report::{CycleReport, CycleStats, SafetyEvent, Summary, VisionEvent};
pub use scenario::{
    DOF, FaultKind, FaultSpec, OcclusionModel, OrientationSpec, Scenario, ServoError, VisionSpec,
};
pub use sim::{PendingCycle, ReplayCycle, Simulation};
