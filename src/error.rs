//! The crate error: one variant per module's setup-time error enum, each keeping its source.

use thiserror::Error;

/// Any setup-time error of the crate (loading, configuration, validation).
///
/// Cycle-time outcomes are not errors: they are the `Copy` status enums of each stage.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// An I/O error outside any module's own error type.
    #[error("i/o error: {0}")]
    Io(#[from] std::io::Error),
    /// The robot model could not be loaded (URDF problem, unknown joint or frame).
    #[error("robot model: {0}")]
    Model(#[from] crate::model::LoadError),
    /// Target supervisor configuration.
    #[error(transparent)]
    Target(#[from] crate::target::TargetError),
    /// A vision-stage error (calibration files, colour models, images).
    #[error("vision: {0}")]
    Vision(#[from] crate::vision::VisionError),
    /// The plant could not be built (model unsupported, bad configuration or initial state).
    #[error("plant: {0}")]
    Plant(#[from] crate::plant::PlantError),
    /// The controller configuration is invalid (the message names the field).
    #[error("controller: {0}")]
    Osc(#[from] crate::osc::OscError),
    /// The closed loop: scenario file or building the stages.
    #[error("servo: {0}")]
    Servo(#[from] crate::servo::ServoError),
}
