//! Small helpers over OpenCV `FileStorage` (YAML/XML) for the rig and colour-model files.

use std::path::Path;

use nalgebra::{DMatrix, Isometry3, Matrix3, Matrix4};
use opencv::core::{self, FileNode, FileStorage, Mat};
use opencv::prelude::*;

use crate::Real;
use crate::vision::error::VisionError;

/// Opens `path` for reading, distinguishing a missing file from an unreadable one.
pub(crate) fn open_read(path: &Path, format: &'static str) -> Result<FileStorage, VisionError> {
    if !path.is_file() {
        return Err(VisionError::MissingFile {
            path: path.to_path_buf(),
        });
    }
    let unreadable = || VisionError::UnreadableFile {
        path: path.to_path_buf(),
        format,
    };
    // OpenCV raises (rather than returns false) on a malformed file.
    let fs = FileStorage::new(path, core::FileStorage_READ, "").map_err(|_| unreadable())?;
    if !fs.is_opened().map_err(|_| unreadable())? {
        return Err(unreadable());
    }
    Ok(fs)
}

/// Opens `path` for writing (format from the extension: `.yml`/`.yaml`/`.xml`).
pub(crate) fn open_write(path: &Path) -> Result<FileStorage, VisionError> {
    let fs = FileStorage::new(path, core::FileStorage_WRITE, "")?;
    if !fs.is_opened()? {
        return Err(VisionError::UnreadableFile {
            path: path.to_path_buf(),
            format: "a writable OpenCV FileStorage file",
        });
    }
    Ok(fs)
}

/// The node `field`, or [`VisionError::MissingField`].
pub(crate) fn node(
    fs: &FileStorage,
    path: &Path,
    field: &'static str,
) -> Result<FileNode, VisionError> {
    let n = fs.get(field)?;
    if n.empty()? || n.is_none()? {
        return Err(VisionError::MissingField {
            path: path.to_path_buf(),
            field,
        });
    }
    Ok(n)
}

/// A scalar number field.
pub(crate) fn real(
    fs: &FileStorage,
    path: &Path,
    field: &'static str,
) -> Result<Real, VisionError> {
    let n = node(fs, path, field)?;
    if !(n.is_int()? || n.is_real()?) {
        return Err(VisionError::BadField {
            path: path.to_path_buf(),
            field,
            expected: "a number",
            got: format!("node type {}", n.typ()?),
        });
    }
    Ok(n.real()?)
}

/// An integer field.
pub(crate) fn int(fs: &FileStorage, path: &Path, field: &'static str) -> Result<i32, VisionError> {
    let n = node(fs, path, field)?;
    if !n.is_int()? {
        return Err(VisionError::BadField {
            path: path.to_path_buf(),
            field,
            expected: "an integer",
            got: format!("node type {}", n.typ()?),
        });
    }
    Ok(n.to_i32()?)
}

/// A matrix field (`!!opencv-matrix`), as f64 values, row-major.
pub(crate) fn matrix(
    fs: &FileStorage,
    path: &Path,
    field: &'static str,
) -> Result<DMatrix<Real>, VisionError> {
    let n = node(fs, path, field)?;
    let bad = |got: String| VisionError::BadField {
        path: path.to_path_buf(),
        field,
        expected: "an OpenCV matrix (!!opencv-matrix)",
        got,
    };
    let m = n.mat().map_err(|e| bad(e.message))?;
    if m.empty() || m.channels() != 1 {
        return Err(bad(format!(
            "{} channel(s), {} element(s)",
            m.channels(),
            m.total()
        )));
    }
    let mut m64 = Mat::default();
    m.convert_to(&mut m64, core::CV_64F, 1.0, 0.0)?;
    let (rows, cols) = (m64.rows(), m64.cols());
    let mut out = DMatrix::zeros(rows as usize, cols as usize);
    for r in 0..rows {
        for c in 0..cols {
            out[(r as usize, c as usize)] = *m64.at_2d::<f64>(r, c)?;
        }
    }
    if let Some(&v) = out.iter().find(|v| !v.is_finite()) {
        return Err(bad(format!("a non-finite element {v}")));
    }
    Ok(out)
}

/// A 3×3 matrix field.
pub(crate) fn matrix3(
    fs: &FileStorage,
    path: &Path,
    field: &'static str,
) -> Result<Matrix3<Real>, VisionError> {
    let m = matrix(fs, path, field)?;
    if m.shape() != (3, 3) {
        return Err(VisionError::BadField {
            path: path.to_path_buf(),
            field,
            expected: "a 3×3 matrix",
            got: format!("{}×{}", m.nrows(), m.ncols()),
        });
    }
    Ok(Matrix3::from_fn(|r, c| m[(r, c)]))
}

/// A distortion row (4, 5, 8, 12 or 14 coefficients; only the first five are used and any
/// further non-zero coefficient is rejected).
pub(crate) fn distortion(
    fs: &FileStorage,
    path: &Path,
    field: &'static str,
) -> Result<[Real; 5], VisionError> {
    let m = matrix(fs, path, field)?;
    let v: Vec<Real> = m.iter().copied().collect();
    let bad = |got: String| VisionError::BadField {
        path: path.to_path_buf(),
        field,
        expected: "a row of 4 or 5 distortion coefficients (k1 k2 p1 p2 [k3]); rational and thin-prism terms must be 0",
        got,
    };
    if m.nrows() != 1 && m.ncols() != 1 {
        return Err(bad(format!("{}×{}", m.nrows(), m.ncols())));
    }
    if v.len() < 4 {
        return Err(bad(format!("{} coefficient(s)", v.len())));
    }
    if v.iter().skip(5).any(|&c| c != 0.0) {
        return Err(bad(format!(
            "{} coefficients with non-zero terms beyond k3",
            v.len()
        )));
    }
    let mut d = [0.0; 5];
    for (dst, src) in d.iter_mut().zip(&v) {
        *dst = *src;
    }
    Ok(d)
}

/// A 4×4 rigid pose field; the rotation block must be orthonormal with det +1 (within 1e-6).
pub(crate) fn pose(
    fs: &FileStorage,
    path: &Path,
    field: &'static str,
) -> Result<Isometry3<Real>, VisionError> {
    let m = matrix(fs, path, field)?;
    let bad = |got: String| VisionError::BadField {
        path: path.to_path_buf(),
        field,
        expected: "a 4×4 rigid transform [R t; 0 0 0 1] with R orthonormal, det R = +1",
        got,
    };
    if m.shape() != (4, 4) {
        return Err(bad(format!("{}×{}", m.nrows(), m.ncols())));
    }
    let h = Matrix4::from_fn(|r, c| m[(r, c)]);
    crate::vision::camera::rigid_from_homogeneous(&h).map_err(bad)
}

/// Writes a matrix field from row-major f64 values.
pub(crate) fn write_matrix(
    fs: &mut FileStorage,
    field: &str,
    rows: i32,
    cols: i32,
    values: &[Real],
) -> Result<(), VisionError> {
    let mut m = Mat::new_rows_cols_with_default(rows, cols, core::CV_64F, core::Scalar::all(0.0))?;
    for r in 0..rows {
        for c in 0..cols {
            *m.at_2d_mut::<f64>(r, c)? = values[(r * cols + c) as usize];
        }
    }
    fs.write_mat(field, &m)?;
    Ok(())
}
