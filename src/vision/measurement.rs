use nalgebra::{UnitQuaternion, Vector3};

use crate::Real;

/// Figures of merit of one stereo measurement, for the supervisor's gates and for logs.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MeasurementQuality {
    /// Blob area in the left image [px²].
    pub area_left: Real,
    /// Blob area in the right image [px²].
    pub area_right: Real,
    /// Epipolar / reprojection error of the stereo match [px].
    pub reprojection_error: Real,
}

/// The hand-off from vision to the supervisor: one measurement of the target.
///
/// Plain data, `Copy`. `valid` is the validity flag ϑ of the paper (eqns (5)–(7)): a measurement
/// whose `valid` is false carries no usable position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetMeasurement {
    /// Capture time of the image pair, on the control clock [s].
    pub capture_time: Real,
    /// Target position, robot base frame [m].
    pub position: Vector3<Real>,
    /// Target velocity estimate, robot base frame [m/s].
    pub velocity: Vector3<Real>,
    /// Target orientation in the base frame, where the tracker estimates one.
    pub orientation: Option<UnitQuaternion<Real>>,
    /// Validity flag ϑ: true only when every gate of the tracker passed.
    pub valid: bool,
    /// Quality figures of the measurement.
    pub quality: MeasurementQuality,
}
