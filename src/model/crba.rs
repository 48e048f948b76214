//! Composite rigid-body algorithm: the joint-space mass matrix M(q).

use nalgebra::DMatrix;

use super::data::Data;
use super::error::DynamicsError;
use super::kinematics::{check_q, joint_motion, project_force, update_placement};
use super::tree::Model;
use crate::math::Real;

/// Fills `data.m` (both triangles) from the placements already in `data.li_mi`.
pub(crate) fn crba_from_placements(model: &Model, data: &mut Data) {
    let n = model.nv();
    data.m.fill(0.0);
    for i in 0..n {
        data.ycrb[i] = model.bodies[i].inertia;
    }
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        let mut f = data.ycrb[i].mul_motion(&joint_motion(b, 1.0));
        data.m[(i, i)] = project_force(b, &f) + model.armature[i];
        let mut j = i;
        while let Some(p) = model.bodies[j].parent {
            f = data.li_mi[j].act_force(&f);
            j = p;
            let mji = project_force(&model.bodies[j], &f);
            data.m[(j, i)] = mji;
            data.m[(i, j)] = mji;
        }
        if let Some(p) = b.parent {
            let y = data.li_mi[i].act_inertia(&data.ycrb[i]);
            data.ycrb[p] = data.ycrb[p].add(&y);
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
