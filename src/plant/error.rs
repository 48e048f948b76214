//! Set-up errors of the plant stage.

use thiserror::Error;

use crate::math::Real;

/// Why a plant could not be built or configured (set-up time; cycle-time outcomes are the
/// [`CommandStatus`](super::CommandStatus) and [`StepStatus`](super::StepStatus) enums).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PlantError {
    /// The plant is compiled for `expected` joints but the model has `found`.
    #[error("the plant has {expected} joints but the model `{robot}` has {found}")]
    DofMismatch {
        /// Robot name from the URDF.
        robot: String,
        /// The plant's compile-time joint count `N`.
        expected: usize,
        /// The model's joint count.
        found: usize,
    },
    /// The model has a joint the plant cannot simulate.
    #[error("joint `{joint}`: {reason}")]
    UnsupportedJoint {
        /// URDF joint name.
        joint: String,
        /// What is unsupported.
        reason: &'static str,
    },
    /// A configuration field has an invalid value.
    #[error("plant configuration `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Name of the field (with the joint index for per-joint values, e.g. `damping[3]`).
        field: String,
        /// The rejected value.
        value: Real,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// An initial joint state is unusable.
    #[error("initial state of joint `{joint}`: {field} = {value}: {reason}")]
    InvalidInitialState {
        /// URDF joint name.
        joint: String,
        /// `q` or `v`.
        field: &'static str,
        /// The rejected value.
        value: Real,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A scene object (ball, obstacle, occluder) has an invalid pose or size.
    #[error("scene object `{object}`: {reason}")]
    InvalidScene {
        /// Which object.
        object: &'static str,
        /// Why it is rejected.
        reason: String,
    },
}
