//! Stereo ball tracking (stage: cameras → **vision** → target).
//!
//! [`TargetMeasurement`] is always compiled (the supervisor needs it without OpenCV); the
//! tracker and the synthetic rig are behind the `vision` feature.

mod measurement;

pub use measurement::{MeasurementQuality, TargetMeasurement};
