//! Factorization of the mass matrix M = L Lᵀ, solves with M and M⁻¹, in place (no allocation).

use nalgebra::DMatrix;

use super::crba::crba;
use super::data::Data;
use super::error::DynamicsError;
use super::kinematics::check_len;
use super::tree::Model;
use crate::math::Real;

/// Cholesky-factorizes the mass matrix currently in [`Data::mass_matrix`] (from [`crba`] or
/// [`compute_all_terms`](super::compute_all_terms)) into [`Data::mass_matrix_cholesky`]
/// (lower triangle; the strict upper triangle is zero). Hot path: no allocation.
pub fn mass_matrix_factorize(model: &Model, data: &mut Data) -> Result<(), DynamicsError> {
    let n = model.nv();
    if data.nv != n {
        return Err(DynamicsError::DimensionMismatch {
            argument: "data (nv)",
            expected: n,
            got: data.nv,
        });
    }
    data.chol_valid = false;
    data.chol.fill(0.0);
    for j in 0..n {
        let mut d = data.m[(j, j)];
        for k in 0..j {
            d -= data.chol[(j, k)] * data.chol[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return Err(DynamicsError::NotPositiveDefinite { joint: j });
        }
        let ljj = d.sqrt();
        data.chol[(j, j)] = ljj;
        for i in (j + 1)..n {
            let mut s = data.m[(i, j)];
            for k in 0..j {
                s -= data.chol[(i, k)] * data.chol[(j, k)];
            }
            data.chol[(i, j)] = s / ljj;
        }
    }
    data.chol_valid = true;
    Ok(())
}

/// Solves M x = b in place (`x` holds b on entry, length nv) with the factor from
/// [`mass_matrix_factorize`]. Hot path: no allocation.
pub fn mass_matrix_solve(model: &Model, data: &Data, x: &mut [Real]) -> Result<(), DynamicsError> {
    let n = model.nv();
    check_len("x", x, n)?;
    if data.nv != n {
        return Err(DynamicsError::DimensionMismatch {
            argument: "data (nv)",
            expected: n,
            got: data.nv,
        });
    }
    if !data.chol_valid {
        return Err(DynamicsError::NotPositiveDefinite { joint: 0 });
    }
    let l = &data.chol;
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[(i, k)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in (i + 1)..n {
            s -= l[(k, i)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    Ok(())
}

/// M(q)⁻¹ (nv×nv, symmetric): CRBA, factorization, then the inverse column by column, stored
/// in [`Data::mass_matrix_inv`]. Hot path: no allocation.
pub fn mass_matrix_inverse<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
) -> Result<&'d DMatrix<Real>, DynamicsError> {
    crba(model, data, q)?;
    mass_matrix_factorize(model, data)?;
    let n = model.nv();
    let mut minv = std::mem::replace(&mut data.minv, DMatrix::zeros(0, 0));
    minv.fill(0.0);
    let mut result = Ok(());
    for j in 0..n {
        minv[(j, j)] = 1.0;
        let col = &mut minv.as_mut_slice()[j * n..(j + 1) * n];
        if let Err(e) = mass_matrix_solve(model, data, col) {
            result = Err(e);
            break;
        }
    }
    data.minv = minv;
    result.map(|()| &data.minv)
}
