use nalgebra::{Isometry3, Vector3};

use crate::Real;

/// The hand-off from the Cartesian OTG to the controller: the desired state of the tool frame,
/// all in the robot base frame.
///
/// Plain data, `Copy`, produced once per control cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartesianReference {
    /// Control-clock time of this reference [s].
    pub time: Real,
    /// Desired pose of the tool frame in the base frame [m, rotation].
    pub pose: Isometry3<Real>,
    /// Desired linear velocity of the tool-frame origin, base frame [m/s].
    pub linear_velocity: Vector3<Real>,
    /// Desired angular velocity of the tool frame, base frame [rad/s].
    pub angular_velocity: Vector3<Real>,
    /// Desired linear acceleration of the tool-frame origin, base frame [m/s²].
    pub linear_acceleration: Vector3<Real>,
    /// Desired angular acceleration of the tool frame, base frame [rad/s²].
    pub angular_acceleration: Vector3<Real>,
}

impl CartesianReference {
    /// A reference at rest at `pose`.
    pub fn at_rest(time: Real, pose: Isometry3<Real>) -> Self {
        Self {
            time,
            pose,
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            linear_acceleration: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }
}
