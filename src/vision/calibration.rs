//! Camera-to-base calibration: the rigid transform that maps points measured by the vision
//! system (camera or stereo frame) onto the same points measured by the robot (base frame).
//!
//! The paper estimates the camera-to-base rotation by linear least squares from end-effector
//! positions seen by both the robot encoders and the cameras. This module solves the same
//! overdetermined problem in its exact orthogonal form (Kabsch / Umeyama without scale):
//!
//! ```text
//! min_{R ∈ SO(3), t}  Σ_i | R v_i + t − r_i |²
//! ```
//!
//! with `v_i` the vision points and `r_i` the robot points: centre both sets, take the SVD
//! `H = U Σ Vᵀ` of the cross-covariance `H = Σ (v_i − v̄)(r_i − r̄)ᵀ`, then
//! `R = V diag(1, 1, det(V Uᵀ)) Uᵀ` and `t = r̄ − R v̄`. The residual is reported.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::Real;
use crate::vision::error::CalibrationError;

/// Relative size of the second singular value below which the points count as collinear.
const COLLINEAR_RATIO: Real = 1e-9;

/// A fitted rigid transform with its residuals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidFit {
    /// The transform base ← vision: `r ≈ transform * v`.
    pub transform: Isometry3<Real>,
    /// Root-mean-square residual `|R v_i + t − r_i|` [m].
    pub rms_residual: Real,
    /// Largest residual [m].
    pub max_residual: Real,
    /// Number of point pairs used.
    pub count: usize,
}

/// Fits `robot_i ≈ T · vision_i` for a rigid `T` by SVD (Kabsch), with the residual.
///
/// `vision` are the points measured by the vision system in its own frame, `robot` the same
/// points measured by the robot in the base frame (e.g. from forward kinematics).
///
/// # Errors
/// Fewer than 3 pairs, lists of different length, a non-finite coordinate, or points that are
/// collinear or coincident ([`CalibrationError::Singular`]).
pub fn fit_rigid_transform(
    vision: &[Point3<Real>],
    robot: &[Point3<Real>],
) -> Result<RigidFit, CalibrationError> {
    if vision.len() != robot.len() {
        return Err(CalibrationError::LengthMismatch {
            robot: robot.len(),
            vision: vision.len(),
        });
    }
    let n = vision.len();
    if n < 3 {
        return Err(CalibrationError::TooFewPoints { count: n });
    }
    for (index, (v, r)) in vision.iter().zip(robot).enumerate() {
        if !(v.coords.iter().all(|c| c.is_finite()) && r.coords.iter().all(|c| c.is_finite())) {
            return Err(CalibrationError::NonFinite { index });
        }
    }
    let inv_n = 1.0 / n as Real;
    let v_mean: Vector3<Real> = vision.iter().map(|p| p.coords).sum::<Vector3<Real>>() * inv_n;
    let r_mean: Vector3<Real> = robot.iter().map(|p| p.coords).sum::<Vector3<Real>>() * inv_n;
    let mut h = Matrix3::<Real>::zeros();
    for (v, r) in vision.iter().zip(robot) {
        h += (v.coords - v_mean) * (r.coords - r_mean).transpose();
    }
    let svd = h.svd(true, true);
    let mut sv = [
        svd.singular_values[0],
        svd.singular_values[1],
        svd.singular_values[2],
    ];
    sv.sort_by(|a, b| b.total_cmp(a));
    if !(sv[0] > 0.0) || sv[1] <= COLLINEAR_RATIO * sv[0] {
        return Err(CalibrationError::Singular {
            singular_values: sv,
        });
    }
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(CalibrationError::Singular {
            singular_values: sv,
        });
    };
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let rot = v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rot));
    let translation = r_mean - rotation * v_mean;
    let transform = Isometry3::from_parts(Translation3::from(translation), rotation);
    let mut sum_sq = 0.0;
    let mut max_residual: Real = 0.0;
    for (v, r) in vision.iter().zip(robot) {
        let e = (transform * v - r).norm();
        sum_sq += e * e;
        max_residual = max_residual.max(e);
    }
    Ok(RigidFit {
        transform,
        rms_residual: (sum_sq * inv_n).sqrt(),
        max_residual,
        count: n,
    })
}
