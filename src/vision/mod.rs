//! Stereo ball tracking (stage: cameras → **vision** → target).
//!
//! The paper's image processing (Sec. V): a coloured ball seen by a fixed stereo pair at
//! ~60 Hz, segmented by hue-histogram backprojection, eroded, its centre the mass centre of
//! the remaining pixels, triangulated into the robot base frame, its velocity a low-pass
//! filtered difference, and every measurement flagged valid or not (ϑ).
//!
//! | file | what it solves | needs OpenCV |
//! |---|---|---|
//! | [`measurement`](TargetMeasurement) | the hand-off type to the supervisor | no |
//! | `camera` | pinhole + distortion cameras posed in the base frame, `P = K [R\|t]` | no |
//! | `calibration` | camera-to-base transform from point pairs (SVD), with residual | no |
//! | `velocity` | low-pass filtered difference or constant-velocity Kalman filter, noise figures | no |
//! | `handoff` | non-blocking hand-off to the 1 kHz loop; deterministic delay line | no |
//! | `rig_file` | the stereo calibration file (OpenCV FileStorage YAML/XML) | yes |
//! | `model` | the hue-histogram colour model (learn, save, load) | yes |
//! | `source` | [`StereoSource`] and timestamped [`StereoFrame`]s | yes |
//! | `rig` | [`SyntheticRig`]: rendered images, seeded noise, faults, ground truth | yes |
//! | `tracker` | [`BallTracker`]: segmentation, triangulation, gates, velocity | yes |
//! | `thread` | [`spawn_tracker`]: the vision thread | yes |
//! | `simulated` | [`SimulatedVision`]: rig + tracker + delay line in simulated time | yes |
//! | `camera_source` | real cameras over `videoio` | feature `camera` |
//!
//! [`TargetMeasurement`] and the OpenCV-free parts are always compiled (the supervisor needs
//! them without OpenCV); the rest is behind the `vision` feature.

// Gates are written `!(x <= limit)` on purpose: a NaN figure must fail every gate.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod calibration;
mod camera;
mod error;
mod handoff;
mod measurement;
mod velocity;

#[cfg(feature = "camera")]
mod camera_source;
#[cfg(feature = "vision")]
mod model;
#[cfg(feature = "vision")]
mod rig;
#[cfg(feature = "vision")]
mod rig_file;
#[cfg(feature = "vision")]
mod simulated;
#[cfg(feature = "vision")]
mod source;
#[cfg(feature = "vision")]
mod storage;
#[cfg(feature = "vision")]
mod thread;
#[cfg(feature = "vision")]
mod tracker;

pub use calibration::{RigidFit, fit_rigid_transform};
pub use camera::{Intrinsics, PinholeCamera, StereoRig, StereoRigSpec};
pub use error::{CalibrationError, Camera, VisionError};
pub use handoff::{DelayLine, DelayLineFull, MailboxReader, MailboxWriter, mailbox};
pub use measurement::{MeasurementQuality, TargetMeasurement};
pub use velocity::{KalmanVelocity, LowPassVelocity, VelocityEstimator};

#[cfg(feature = "camera")]
pub use camera_source::VideoCaptureSource;
#[cfg(feature = "vision")]
pub use model::{ColorModel, ColorModelParams, MIN_MODEL_PIXELS};
#[cfg(feature = "vision")]
pub use rig::{Cameras, Fault, FaultKind, GroundTruth, SceneParams, SyntheticRig};
#[cfg(feature = "vision")]
pub use simulated::SimulatedVision;
#[cfg(feature = "vision")]
pub use source::{Grab, StereoFrame, StereoSource};
#[cfg(feature = "vision")]
pub use thread::spawn_tracker;
#[cfg(feature = "vision")]
pub use tracker::{BallTracker, Blob, Rejection, Tracked, TrackerConfig, Verdict};
