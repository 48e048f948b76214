//! # otg-servo
//!
//! Visual servo control of robot arms through an on-line trajectory generator (OTG), after
//! Kröger & Padial, *Simple and Robust Visual Servo Control of Robot Arms Using an On-Line
//! Trajectory Generator* (ICRA 2012), and beyond it.
//!
//! ```text
//! stereo cameras (60 Hz) → vision (ball tracker) → target (supervisor: validity ϑ, watchdog τ,
//!   safe state, workspace, eqn (9)) → otg (1 kHz, jerk-limited) → CartesianReference
//!   → osc (task-space QP over model dynamics, torque / joint / collision limits)
//!   → plant (rapier-simulated KUKA LWR IV, or a robot interface) → joint state ↺
//! ```
//!
//! One module per stage of the data flow; a stage never imports a stage downstream of it.
//! Support modules ([`model`], [`limits`], [`math`], [`error`]) are used by stages, never the
//! other way round.
//!
//! ## The cycle contract
//!
//! Every hot method (called once per 1 ms control cycle) is documented as such: it does not
//! allocate, lock, log or format. Buffers are sized at construction. Setup-time problems are
//! `Result`s with one error enum per module; cycle-time outcomes are small `Copy` status enums
//! that the loop must handle.
//!
//! ## Features
//!
//! | feature  | default | what it adds                                                   |
//! |----------|---------|----------------------------------------------------------------|
//! | `vision` | yes     | OpenCV ball tracker and synthetic stereo rig (needs OpenCV)    |
//! | `camera` | no      | real cameras over OpenCV `videoio`                             |

// Units are written in brackets in field docs (`[m/s]`), which rustdoc would read as links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod error;
pub mod limits;
pub mod math;
pub mod model;
pub mod osc;
pub mod otg;
pub mod plant;
pub mod servo;
pub mod target;
pub mod vision;

pub use error::Error;
pub use math::Real;
