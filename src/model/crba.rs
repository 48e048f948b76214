//! Composite rigid-body algorithm: the joint-space mass matrix M(q).

use nalgebra::DMatrix;

use super::data::Data;
use super::error::DynamicsError;
use super::joint_transform::{act_force, act_inertia, inertia_times_axis, project_force};
use super::kinematics::{check_q, update_placement};
use super::tree::Model;
use crate::math::Real;

/// Fills `data.m` (both triangles) from the joint transforms already in `data.li_mi`.
///
/// Featherstone's composite rigid-body algorithm in the body frames: leaves to root, the
/// composite inertia `Yc_i` (own frame, 10 numbers: mass, first moment, symmetric rotational
/// inertia) gives the column force `F = Yc_i S_i` (for a revolute joint about a coordinate axis
/// a column pick, no product); `F` is carried up the ancestors with one force transform per
/// step (`M[j][i] = S_jᵀ F`, a component pick), and `Yc_i` is added into its parent's frame. The
/// joint transforms' structure (a plane rotation) keeps every transform at 4-multiplication
/// rotations ([`super::joint_transform`]). Only the lower triangle is computed, then mirrored.
pub(crate) fn crba_from_placements(model: &Model, data: &mut Data) {
    let n = model.nv();
    if !model.is_chain() {
        // Bodies on different branches couple with a zero entry that no pass writes.
        data.m.fill(0.0);
    }
    for (y, b) in data.ycrb.iter_mut().zip(&model.bodies) {
        *y = b.inertia;
    }
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        let yi = data.ycrb[i];
        let mut f = inertia_times_axis(b, &yi);
        data.m[(i, i)] = project_force(b, &f) + model.armature[i];
        let (mut j, mut bj) = (i, b);
        while let Some(p) = bj.parent {
            f = act_force(bj, &data.li_mi[j], &f);
            j = p;
            bj = &model.bodies[j];
            let mji = project_force(bj, &f);
            data.m[(i, j)] = mji;
            data.m[(j, i)] = mji;
        }
        if let Some(p) = b.parent {
            let yp = act_inertia(b, &data.li_mi[i], &yi);
            data.ycrb[p] = data.ycrb[p].add(&yp);
        }
    }
}

/// Joint-space mass matrix M(q) (nv×nv, symmetric, both triangles filled, armature on the
/// diagonal) [kg·m², kg·m or kg], stored in [`Data::mass_matrix`]. Hot path: no allocation.
pub fn crba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
) -> Result<&'d DMatrix<Real>, DynamicsError> {
    check_q(model, data, q)?;
    for (i, &qi) in q.iter().enumerate() {
        update_placement(model, data, i, qi);
    }
    crba_from_placements(model, data);
    Ok(&data.m)
}
