//! The stereo calibration file: OpenCV FileStorage (YAML or XML) with `image_width`,
//! `image_height`, `K1`, `D1`, `K2`, `D2` (3×3 intrinsics, distortion rows) and
//! `T_base_cam1`, `T_base_cam2` (4×4 poses of the cameras in the robot base frame; camera
//! axes x right, y down, z forward).

use std::path::Path;

use nalgebra::{Isometry3, Matrix3};
use opencv::prelude::*;

use crate::Real;
use crate::vision::camera::{Intrinsics, PinholeCamera, StereoRig};
use crate::vision::error::VisionError;
use crate::vision::storage;

fn intrinsics(
    k: &Matrix3<Real>,
    path: &Path,
    field: &'static str,
) -> Result<Intrinsics, VisionError> {
    let skew_or_row = k[(0, 1)].abs()
        + k[(1, 0)].abs()
        + k[(2, 0)].abs()
        + k[(2, 1)].abs()
        + (k[(2, 2)] - 1.0).abs();
    if skew_or_row > 1e-9 {
        return Err(VisionError::BadField {
            path: path.to_path_buf(),
            field,
            expected: "[fx 0 cx; 0 fy cy; 0 0 1]",
            got: format!("{k}"),
        });
    }
    Ok(Intrinsics {
        fx: k[(0, 0)],
        fy: k[(1, 1)],
        cx: k[(0, 2)],
        cy: k[(1, 2)],
    })
}

impl StereoRig {
    /// Loads a rig from an OpenCV FileStorage file (see the module docs for the fields).
    ///
    /// # Errors
    /// Missing file, missing or malformed field, a singular `K` (zero focal length), a
    /// non-rigid pose, coincident cameras.
    pub fn load_opencv(path: impl AsRef<Path>) -> Result<Self, VisionError> {
        let path = path.as_ref();
        let fs = storage::open_read(path, "an OpenCV FileStorage stereo calibration")?;
        let width = storage::int(&fs, path, "image_width")?;
        let height = storage::int(&fs, path, "image_height")?;
        let camera = |k: &'static str,
                      d: &'static str,
                      t: &'static str|
         -> Result<PinholeCamera, VisionError> {
            let cam = PinholeCamera {
                intrinsics: intrinsics(&storage::matrix3(&fs, path, k)?, path, k)?,
                distortion: storage::distortion(&fs, path, d)?,
                base_from_camera: storage::pose(&fs, path, t)?,
                width,
                height,
            };
            cam.validate()?;
            Ok(cam)
        };
        let rig = Self {
            left: camera("K1", "D1", "T_base_cam1")?,
            right: camera("K2", "D2", "T_base_cam2")?,
        };
        rig.validate()?;
        Ok(rig)
    }

    /// Writes the rig in the format [`Self::load_opencv`] reads.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn save_opencv(&self, path: impl AsRef<Path>) -> Result<(), VisionError> {
        let mut fs = storage::open_write(path.as_ref())?;
        fs.write_i32("image_width", self.left.width)?;
        fs.write_i32("image_height", self.left.height)?;
        for (cam, k, d, t) in [
            (&self.left, "K1", "D1", "T_base_cam1"),
            (&self.right, "K2", "D2", "T_base_cam2"),
        ] {
            let km = cam.intrinsics.matrix();
            storage::write_matrix(&mut fs, k, 3, 3, km.transpose().as_slice())?;
            storage::write_matrix(&mut fs, d, 1, 5, &cam.distortion)?;
            let h = pose_matrix(&cam.base_from_camera);
            storage::write_matrix(&mut fs, t, 4, 4, h.transpose().as_slice())?;
        }
        fs.release()?;
        Ok(())
    }
}

fn pose_matrix(p: &Isometry3<Real>) -> nalgebra::Matrix4<Real> {
    p.to_homogeneous()
}
