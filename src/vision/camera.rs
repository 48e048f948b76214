//! Pinhole cameras with OpenCV's distortion model, posed in the robot base frame.
//!
//! Frames: a camera frame has x right, y down, z forward (OpenCV). `base_from_camera` is the
//! pose `T_base_cam` of the camera in the robot base frame, so a base point `p` is at
//! `T_base_cam⁻¹ p` in the camera frame. The projection matrix is `P = K [R | t]` with
//! `[R | t] = T_base_cam⁻¹` (base → camera), so triangulating with the two `P`s gives points
//! directly in the base frame.

use nalgebra::{
    Isometry3, Matrix3, Matrix3x4, Matrix4, Point3, Rotation3, Translation3, UnitQuaternion,
    Vector3,
};

use crate::Real;
use crate::vision::error::VisionError;

/// Pinhole intrinsics (no skew).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// focal length along x [px]
    pub fx: Real,
    /// focal length along y [px]
    pub fy: Real,
    /// principal point x [px]
    pub cx: Real,
    /// principal point y [px]
    pub cy: Real,
}

impl Intrinsics {
    /// The 3×3 matrix `K`.
    pub fn matrix(&self) -> Matrix3<Real> {
        Matrix3::new(self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0)
    }
}

/// One calibrated camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinholeCamera {
    /// Intrinsics `K` [px].
    pub intrinsics: Intrinsics,
    /// Distortion coefficients (k1, k2, p1, p2, k3), OpenCV order [-].
    pub distortion: [Real; 5],
    /// Pose of the camera in the robot base frame `T_base_cam` [m].
    pub base_from_camera: Isometry3<Real>,
    /// Image width [px].
    pub width: i32,
    /// Image height [px].
    pub height: i32,
}

impl PinholeCamera {
    /// A distortion-free camera at `position` [m, base frame] whose optical axis points at
    /// `target` [m, base frame], with image y pointing as close to `down` (a base-frame
    /// direction) as the axis allows.
    ///
    /// # Errors
    /// Invalid intrinsics or size, `target == position`, or `down` parallel to the axis.
    pub fn looking_at(
        intrinsics: Intrinsics,
        width: i32,
        height: i32,
        position: Point3<Real>,
        target: Point3<Real>,
        down: Vector3<Real>,
    ) -> Result<Self, VisionError> {
        let z = target - position;
        let z_norm = z.norm();
        if !(z_norm > 1e-9) {
            return Err(VisionError::InvalidParameter {
                field: "target",
                value: z_norm,
                reason: "the camera target must differ from its position",
            });
        }
        let z = z / z_norm;
        let y = down - z * down.dot(&z);
        let y_norm = y.norm();
        if !(y_norm > 1e-9) {
            return Err(VisionError::InvalidParameter {
                field: "down",
                value: y_norm,
                reason: "the down direction must not be parallel to the optical axis",
            });
        }
        let y = y / y_norm;
        let x = y.cross(&z);
        let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        let camera = Self {
            intrinsics,
            distortion: [0.0; 5],
            base_from_camera: Isometry3::from_parts(
                Translation3::from(position.coords),
                UnitQuaternion::from_rotation_matrix(&rot),
            ),
            width,
            height,
        };
        camera.validate()?;
        Ok(camera)
    }

    /// Checks the parameters: positive finite focal lengths, finite principal point and
    /// distortion, positive image size.
    ///
    /// # Errors
    /// [`VisionError::InvalidParameter`] naming the first bad field (a zero focal length makes
    /// `K` singular).
    pub fn validate(&self) -> Result<(), VisionError> {
        let k = &self.intrinsics;
        for (field, value) in [("fx", k.fx), ("fy", k.fy)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(VisionError::InvalidParameter {
                    field,
                    value,
                    reason: "focal length must be positive and finite (K singular otherwise)",
                });
            }
        }
        for (field, value) in [("cx", k.cx), ("cy", k.cy)] {
            if !value.is_finite() {
                return Err(VisionError::InvalidParameter {
                    field,
                    value,
                    reason: "principal point must be finite",
                });
            }
        }
        if let Some(&value) = self.distortion.iter().find(|d| !d.is_finite()) {
            return Err(VisionError::InvalidParameter {
                field: "distortion",
                value,
                reason: "distortion coefficients must be finite",
            });
        }
        for (field, value) in [("image_width", self.width), ("image_height", self.height)] {
            if value <= 0 {
                return Err(VisionError::InvalidParameter {
                    field,
                    value: Real::from(value),
                    reason: "image size must be positive",
                });
            }
        }
        let t = self.base_from_camera.translation.vector;
        if let Some(&value) = t.iter().find(|c| !c.is_finite()) {
            return Err(VisionError::InvalidParameter {
                field: "camera position",
                value,
                reason: "camera pose must be finite",
            });
        }
        Ok(())
    }

    /// The base point `p` [m] in this camera's frame [m].
    pub fn to_camera(&self, p: &Point3<Real>) -> Point3<Real> {
        self.base_from_camera.inverse_transform_point(p)
    }

    /// Ideal (undistorted) pixel of the base point `p`, or `None` behind the camera.
    pub fn project_ideal(&self, p: &Point3<Real>) -> Option<[Real; 2]> {
        let c = self.to_camera(p);
        if !(c.z > 1e-9) {
            return None;
        }
        let k = &self.intrinsics;
        Some([k.fx * c.x / c.z + k.cx, k.fy * c.y / c.z + k.cy])
    }

    /// Pixel of the base point `p` with lens distortion, or `None` behind the camera.
    pub fn project(&self, p: &Point3<Real>) -> Option<[Real; 2]> {
        let c = self.to_camera(p);
        if !(c.z > 1e-9) {
            return None;
        }
        let (x, y) = self.distort_normalized(c.x / c.z, c.y / c.z);
        let k = &self.intrinsics;
        Some([k.fx * x + k.cx, k.fy * y + k.cy])
    }

    fn distort_normalized(&self, x: Real, y: Real) -> (Real, Real) {
        let [k1, k2, p1, p2, k3] = self.distortion;
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        (
            x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
        )
    }

    /// The ideal pixel of a measured (distorted) pixel, by fixed-point iteration as OpenCV's
    /// `undistortPoints` does (exact when there is no distortion). Does not allocate.
    pub fn undistort_pixel(&self, pixel: [Real; 2]) -> [Real; 2] {
        if self.distortion.iter().all(|&d| d == 0.0) {
            return pixel;
        }
        let k = &self.intrinsics;
        let xd = (pixel[0] - k.cx) / k.fx;
        let yd = (pixel[1] - k.cy) / k.fy;
        let (mut x, mut y) = (xd, yd);
        for _ in 0..20 {
            let (dx, dy) = self.distort_normalized(x, y);
            x += xd - dx;
            y += yd - dy;
        }
        [k.fx * x + k.cx, k.fy * y + k.cy]
    }

    /// The projection matrix `P = K [R | t]` (base → ideal pixel).
    pub fn projection_matrix(&self) -> Matrix3x4<Real> {
        let camera_from_base = self.base_from_camera.inverse().to_homogeneous();
        self.intrinsics.matrix() * camera_from_base.fixed_view::<3, 4>(0, 0)
    }

    /// Apparent radius [px] of a sphere of `radius` [m] centred at `p` [m, base frame]: the
    /// image of its silhouette cone near the optical axis, `f · R / √(d² − R²)` with `d` the
    /// distance. `None` if the camera is inside the sphere or it is behind the camera.
    pub fn apparent_radius(&self, p: &Point3<Real>, radius: Real) -> Option<Real> {
        let c = self.to_camera(p);
        let d2 = c.coords.norm_squared();
        if c.z <= radius || d2 <= radius * radius {
            return None;
        }
        let f = 0.5 * (self.intrinsics.fx + self.intrinsics.fy);
        Some(f * radius / (d2 - radius * radius).sqrt())
    }

    /// Whether `pixel` lies inside the image with `margin` [px] to spare.
    pub fn contains(&self, pixel: [Real; 2], margin: Real) -> bool {
        pixel[0] >= margin
            && pixel[1] >= margin
            && pixel[0] <= Real::from(self.width) - 1.0 - margin
            && pixel[1] <= Real::from(self.height) - 1.0 - margin
    }
}

/// The rigid transform of a homogeneous 4×4 matrix `[R t; 0 0 0 1]`, or a description of
/// why it is not one (`R` must be orthonormal with det +1 within 1e-6).
pub(crate) fn rigid_from_homogeneous(h: &Matrix4<Real>) -> Result<Isometry3<Real>, String> {
    let r: Matrix3<Real> = h.fixed_view::<3, 3>(0, 0).into_owned();
    let ortho = (r.transpose() * r - Matrix3::identity()).abs().max();
    let det = r.determinant();
    let bottom = h[(3, 0)].abs() + h[(3, 1)].abs() + h[(3, 2)].abs() + (h[(3, 3)] - 1.0).abs();
    if !(ortho <= 1e-6 && (det - 1.0).abs() <= 1e-6 && bottom <= 1e-9) {
        return Err(format!(
            "|RᵀR − I| = {ortho:.2e}, det R = {det:.6}, bottom row ({}, {}, {}, {})",
            h[(3, 0)],
            h[(3, 1)],
            h[(3, 2)],
            h[(3, 3)]
        ));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(
        Translation3::new(h[(0, 3)], h[(1, 3)], h[(2, 3)]),
        rotation,
    ))
}

/// The stereo calibration as plain data with the calibration file's field names, for a
/// scenario file (TOML / JSON via serde). Matrices are row-major; distortion rows hold 4 or 5
/// coefficients (k1 k2 p1 p2 [k3]). Convert with `StereoRig::try_from`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[allow(non_snake_case)]
pub struct StereoRigSpec {
    /// image width [px]
    pub image_width: i32,
    /// image height [px]
    pub image_height: i32,
    /// camera 1 intrinsics `[fx 0 cx; 0 fy cy; 0 0 1]` [px]
    pub K1: [[Real; 3]; 3],
    /// camera 1 distortion
    pub D1: Vec<Real>,
    /// camera 2 intrinsics [px]
    pub K2: [[Real; 3]; 3],
    /// camera 2 distortion
    pub D2: Vec<Real>,
    /// pose of camera 1 in the base frame, homogeneous 4×4 [m]
    pub T_base_cam1: [[Real; 4]; 4],
    /// pose of camera 2 in the base frame, homogeneous 4×4 [m]
    pub T_base_cam2: [[Real; 4]; 4],
}

impl TryFrom<&StereoRigSpec> for StereoRig {
    type Error = VisionError;

    /// Validates and converts (same rules as the calibration file).
    fn try_from(spec: &StereoRigSpec) -> Result<Self, VisionError> {
        let camera =
            |k: &[[Real; 3]; 3], d: &[Real], t: &[[Real; 4]; 4], names: [&'static str; 3]| {
                let skew = k[0][1].abs()
                    + k[1][0].abs()
                    + k[2][0].abs()
                    + k[2][1].abs()
                    + (k[2][2] - 1.0).abs();
                if !(skew <= 1e-9) {
                    return Err(VisionError::InvalidParameter {
                        field: names[0],
                        value: skew,
                        reason: "intrinsics must be [fx 0 cx; 0 fy cy; 0 0 1]",
                    });
                }
                if !(d.len() == 4 || d.len() == 5) {
                    return Err(VisionError::InvalidParameter {
                        field: names[1],
                        value: d.len() as Real,
                        reason: "distortion needs 4 or 5 coefficients (k1 k2 p1 p2 [k3])",
                    });
                }
                let mut distortion = [0.0; 5];
                distortion[..d.len()].copy_from_slice(d);
                let h = Matrix4::from_fn(|r, c| t[r][c]);
                let base_from_camera =
                    rigid_from_homogeneous(&h).map_err(|_| VisionError::InvalidParameter {
                        field: names[2],
                        value: h.fixed_view::<3, 3>(0, 0).determinant(),
                        reason: "must be a rigid transform [R t; 0 0 0 1] (value: det R)",
                    })?;
                let cam = PinholeCamera {
                    intrinsics: Intrinsics {
                        fx: k[0][0],
                        fy: k[1][1],
                        cx: k[0][2],
                        cy: k[1][2],
                    },
                    distortion,
                    base_from_camera,
                    width: spec.image_width,
                    height: spec.image_height,
                };
                cam.validate()?;
                Ok(cam)
            };
        let rig = Self {
            left: camera(
                &spec.K1,
                &spec.D1,
                &spec.T_base_cam1,
                ["K1", "D1", "T_base_cam1"],
            )?,
            right: camera(
                &spec.K2,
                &spec.D2,
                &spec.T_base_cam2,
                ["K2", "D2", "T_base_cam2"],
            )?,
        };
        rig.validate()?;
        Ok(rig)
    }
}

impl From<&StereoRig> for StereoRigSpec {
    fn from(rig: &StereoRig) -> Self {
        let k = |c: &PinholeCamera| {
            let m = c.intrinsics.matrix();
            [0, 1, 2].map(|r| [0, 1, 2].map(|col| m[(r, col)]))
        };
        let t = |c: &PinholeCamera| {
            let m = c.base_from_camera.to_homogeneous();
            [0, 1, 2, 3].map(|r| [0, 1, 2, 3].map(|col| m[(r, col)]))
        };
        Self {
            image_width: rig.left.width,
            image_height: rig.left.height,
            K1: k(&rig.left),
            D1: rig.left.distortion.to_vec(),
            K2: k(&rig.right),
            D2: rig.right.distortion.to_vec(),
            T_base_cam1: t(&rig.left),
            T_base_cam2: t(&rig.right),
        }
    }
}

/// A calibrated stereo pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoRig {
    /// Camera 1 (`K1`, `D1`, `T_base_cam1`).
    pub left: PinholeCamera,
    /// Camera 2 (`K2`, `D2`, `T_base_cam2`).
    pub right: PinholeCamera,
}

impl StereoRig {
    /// The example rig of the synthetic experiments (also `examples/rig.yml`): two 640×480
    /// cameras with f = 600 px, 0.2 m apart at (2.0, ∓0.1, 0.6) m in the base frame, looking
    /// along −x and toed in by 2.5° each (axes crossing 2.29 m ahead), so that the ball at
    /// 1–2 m depth (x ∈ [0, 1] m) is in both views.
    pub fn example() -> Self {
        let k = Intrinsics {
            fx: 600.0,
            fy: 600.0,
            cx: 319.5,
            cy: 239.5,
        };
        let toe = 2.5_f64.to_radians();
        let make = |y: Real| {
            let position = Point3::new(2.0, y, 0.6);
            let target = position + Vector3::new(-toe.cos(), -y.signum() * toe.sin(), 0.0);
            PinholeCamera::looking_at(k, 640, 480, position, target, -Vector3::z())
        };
        // The fixed geometry above is valid by construction; fall back to the raw pose only to
        // avoid a panic path.
        let fallback = PinholeCamera {
            intrinsics: k,
            distortion: [0.0; 5],
            base_from_camera: Isometry3::identity(),
            width: 640,
            height: 480,
        };
        Self {
            left: make(-0.1).unwrap_or(fallback),
            right: make(0.1).unwrap_or(fallback),
        }
    }

    /// Distance between the two optical centres [m].
    pub fn baseline(&self) -> Real {
        (self.left.base_from_camera.translation.vector
            - self.right.base_from_camera.translation.vector)
            .norm()
    }

    /// Checks both cameras and that they share a resolution.
    ///
    /// # Errors
    /// [`VisionError::InvalidParameter`] naming the bad field.
    pub fn validate(&self) -> Result<(), VisionError> {
        self.left.validate()?;
        self.right.validate()?;
        if self.left.width != self.right.width || self.left.height != self.right.height {
            return Err(VisionError::InvalidParameter {
                field: "image size",
                value: Real::from(self.right.width),
                reason: "both cameras must have the same resolution",
            });
        }
        if !(self.baseline() > 1e-6) {
            return Err(VisionError::InvalidParameter {
                field: "baseline",
                value: self.baseline(),
                reason: "the cameras must not coincide (triangulation is singular)",
            });
        }
        Ok(())
    }

    /// Triangulates by linear least squares (DLT) from two ideal pixels, without OpenCV.
    /// Used as an independent reference for the tracker's `triangulatePoints` and in tests.
    pub fn triangulate_dlt(&self, left: [Real; 2], right: [Real; 2]) -> Option<Point3<Real>> {
        let pl = self.left.projection_matrix();
        let pr = self.right.projection_matrix();
        let mut a = nalgebra::Matrix4::<Real>::zeros();
        for (row, (p, uv)) in [(pl, left), (pr, right)].into_iter().enumerate() {
            a.set_row(2 * row, &(p.row(2) * uv[0] - p.row(0)));
            a.set_row(2 * row + 1, &(p.row(2) * uv[1] - p.row(1)));
        }
        let svd = a.svd(false, true);
        let v_t = svd.v_t?;
        let (i, _) = svd.singular_values.argmin();
        let h = v_t.row(i);
        if h[3].abs() < 1e-12 {
            return None;
        }
        Some(Point3::new(h[0] / h[3], h[1] / h[3], h[2] / h[3]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_matrix_agrees_with_project_ideal() {
        let rig = StereoRig::example();
        let p = Point3::new(0.7, 0.05, 0.45);
        for cam in [rig.left, rig.right] {
            let h = cam.projection_matrix() * p.to_homogeneous();
            let via_p = [h[0] / h[2], h[1] / h[2]];
            let direct = cam.project_ideal(&p).unwrap_or([Real::NAN; 2]);
            assert!((via_p[0] - direct[0]).abs() < 1e-9 && (via_p[1] - direct[1]).abs() < 1e-9);
        }
        let back = rig
            .triangulate_dlt(
                rig.left.project_ideal(&p).unwrap_or([0.0; 2]),
                rig.right.project_ideal(&p).unwrap_or([0.0; 2]),
            )
            .unwrap_or(Point3::origin());
        assert!((back - p).norm() < 1e-9, "{back:?}");
    }

    #[test]
    fn camera_axes_follow_opencv_convention() {
        let rig = StereoRig::example();
        // A point above the optical axis (base +z) appears in the upper half (small v).
        let above = Point3::new(0.5, -0.1, 0.9);
        let px = rig.left.project_ideal(&above).unwrap_or([0.0; 2]);
        assert!(px[1] < 239.5, "{px:?}");
        assert!((rig.baseline() - 0.2).abs() < 1e-12);
    }

    #[test]
    fn scenario_spec_round_trips_through_toml() {
        let rig = StereoRig::example();
        let text = toml::to_string(&StereoRigSpec::from(&rig)).unwrap_or_default();
        let spec: StereoRigSpec = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let back = StereoRig::try_from(&spec).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            (back.right.base_from_camera.to_homogeneous()
                - rig.right.base_from_camera.to_homogeneous())
            .abs()
            .max()
                < 1e-12
        );
        let mut bad = spec.clone();
        bad.T_base_cam2[0][0] = 3.0;
        let e = StereoRig::try_from(&bad)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("T_base_cam2"), "{e}");
        let mut bad = spec;
        bad.K1[0][0] = 0.0;
        let e = StereoRig::try_from(&bad)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("fx"), "{e}");
    }

    #[test]
    fn undistort_inverts_distort() {
        let mut cam = StereoRig::example().left;
        cam.distortion = [-0.12, 0.05, 0.001, -0.0008, 0.0];
        let p = Point3::new(0.9, 0.3, 0.35);
        let distorted = cam.project(&p).unwrap_or([0.0; 2]);
        let ideal = cam.project_ideal(&p).unwrap_or([0.0; 2]);
        let back = cam.undistort_pixel(distorted);
        assert!((back[0] - ideal[0]).abs() < 1e-6 && (back[1] - ideal[1]).abs() < 1e-6);
    }
}
