//! Operational-space QP controller (stage: otg → **osc** → plant).

mod config;
mod controller;
mod status;
mod workspace;

pub use config::{
    JointLimitConfig, OscConfig, OscError, PostureConfig, SolverConfig, TaskGains, TaskWeights,
};
pub use controller::{Osc, QpLayout, QpView, orientation_error};
pub use status::{FallbackReason, JointState, OscReport, OscStatus};
pub use workspace::Workspace;
