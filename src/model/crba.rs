//! Composite rigid-body algorithm: the joint-space mass matrix M(q).

use nalgebra::DMatrix;

use super::data::Data;
use super::error::DynamicsError;
use super::kinematics::{check_q, joint_motion, update_placement};
use super::tree::Model;
use crate::math::Real;

/// Fills `data.m` (both triangles) from the placements already in `data.o_mi`.
///
/// World-frame variant of the composite rigid-body algorithm: the composite inertias are summed
/// in the base frame (no transform on the way up), and `M[j][i] = S_jᵀ (Y_i^c S_i)` is one 6-dot
/// per ancestor pair, with the joint motion subspaces `S_j` expressed in the base frame.
pub(crate) fn crba_from_placements(model: &Model, data: &mut Data) {
    let n = model.nv();
    data.m.fill(0.0);
    for i in 0..n {
        let b = &model.bodies[i];
        let o = &data.o_mi[i];
        data.ycrb[i] = o.act_inertia(&b.inertia);
        data.s_world[i] = o.act_motion(&joint_motion(b, 1.0));
    }
    for i in (0..n).rev() {
        let f = data.ycrb[i].mul_motion(&data.s_world[i]);
        data.m[(i, i)] = data.s_world[i].dot(&f) + model.armature[i];
        let mut j = i;
        while let Some(p) = model.bodies[j].parent {
            j = p;
            let mji = data.s_world[j].dot(&f);
            data.m[(j, i)] = mji;
            data.m[(i, j)] = mji;
        }
        if let Some(p) = model.bodies[i].parent {
            let yi = data.ycrb[i];
            data.ycrb[p] = data.ycrb[p].add(&yi);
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
