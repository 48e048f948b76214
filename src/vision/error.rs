//! Setup-time and per-frame input errors of the vision stage.

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

use crate::Real;

/// Which camera of the stereo pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Camera {
    /// The left camera (camera 1 of the calibration file).
    Left,
    /// The right camera (camera 2 of the calibration file).
    Right,
}

impl fmt::Display for Camera {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Camera::Left => f.write_str("left"),
            Camera::Right => f.write_str("right"),
        }
    }
}

/// Why a camera-to-base calibration could not be computed.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum CalibrationError {
    /// Fewer than three correspondences.
    #[error("need at least 3 point pairs, got {count}")]
    TooFewPoints {
        /// number of pairs given
        count: usize,
    },
    /// The two point lists differ in length.
    #[error("point lists differ in length: {robot} robot points, {vision} vision points")]
    LengthMismatch {
        /// number of robot (base frame) points
        robot: usize,
        /// number of vision (camera frame) points
        vision: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point pair {index} has a non-finite coordinate")]
    NonFinite {
        /// index of the offending pair
        index: usize,
    },
    /// The points are (nearly) collinear or coincident: the rotation is not determined.
    #[error(
        "singular calibration: the points are collinear or coincident \
         (singular values of the cross-covariance {singular_values:?})"
    )]
    Singular {
        /// singular values of the centred cross-covariance, descending [m²]
        singular_values: [Real; 3],
    },
}

/// Setup-time errors of the vision stage, and the per-frame input errors of
/// [`BallTracker::track`](crate::vision::BallTracker) (empty or wrong-size images).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum VisionError {
    /// A file that should exist does not.
    #[error("file not found: {}", path.display())]
    MissingFile {
        /// the path that was tried
        path: PathBuf,
    },
    /// A file exists but could not be read as the expected format.
    #[error("{}: cannot read as {format}", path.display())]
    UnreadableFile {
        /// the file
        path: PathBuf,
        /// what it should have been
        format: &'static str,
    },
    /// A required field is absent from a calibration or model file.
    #[error("{}: missing field `{field}`", path.display())]
    MissingField {
        /// the file
        path: PathBuf,
        /// the field name
        field: &'static str,
    },
    /// A field has the wrong shape or type.
    #[error("{}: field `{field}` must be {expected}, got {got}", path.display())]
    BadField {
        /// the file
        path: PathBuf,
        /// the field name
        field: &'static str,
        /// what the field must be
        expected: &'static str,
        /// what it is
        got: String,
    },
    /// A parameter is out of its valid range.
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// the parameter
        field: &'static str,
        /// its value
        value: Real,
        /// the rule it breaks
        reason: &'static str,
    },
    /// A camera-to-base calibration failed.
    #[error("calibration: {0}")]
    Calibration(#[from] CalibrationError),
    /// An image is empty (a dropped frame, an unreadable file).
    #[error("{camera} image is empty")]
    EmptyImage {
        /// which camera
        camera: Camera,
    },
    /// An image does not have the calibrated resolution.
    #[error(
        "{camera} image is {width}×{height} px, the rig is calibrated for {expected_width}×{expected_height} px"
    )]
    WrongImageSize {
        /// which camera
        camera: Camera,
        /// image width [px]
        width: i32,
        /// image height [px]
        height: i32,
        /// calibrated width [px]
        expected_width: i32,
        /// calibrated height [px]
        expected_height: i32,
    },
    /// An image is not 8-bit, 3-channel BGR.
    #[error("{camera} image has OpenCV type {cv_type}, expected 8-bit BGR (CV_8UC3 = 16)")]
    WrongImageType {
        /// which camera
        camera: Camera,
        /// the OpenCV type code found
        cv_type: i32,
    },
    /// The colour model's sample image is unusable.
    #[error("colour model: the sample image {reason} (OpenCV type {cv_type}; need CV_8UC3 = 16)")]
    BadSample {
        /// what is wrong
        reason: &'static str,
        /// the OpenCV type code found
        cv_type: i32,
    },
    /// A colour-model mask selects too few usable ball pixels.
    #[error(
        "colour model: the mask selects {pixels} usable pixels (saturation/value gates applied), need at least {needed}"
    )]
    EmptyMask {
        /// usable pixels found
        pixels: i32,
        /// minimum required
        needed: i32,
    },
    /// The mask and the sample image differ in size.
    #[error("colour model: mask is {mask_width}×{mask_height} px, image is {width}×{height} px")]
    MaskSizeMismatch {
        /// mask width [px]
        mask_width: i32,
        /// mask height [px]
        mask_height: i32,
        /// image width [px]
        width: i32,
        /// image height [px]
        height: i32,
    },
    /// An OpenCV call failed.
    #[cfg(feature = "vision")]
    #[error("OpenCV: {0}")]
    OpenCv(#[from] opencv::Error),
}
