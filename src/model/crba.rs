//! Composite rigid-body algorithm: the joint-space mass matrix M(q).

use nalgebra::DMatrix;

use super::data::Data;
use super::error::DynamicsError;
use super::joint_transform::{act_inertia, inertia_times_axis, joint_axis_world, project_force};
use super::kinematics::{check_q, update_placement};
use super::spatial::Inertia;
use super::tree::Model;
use crate::math::Real;

/// Fills `data.m` (both triangles) from the joint transforms `data.li_mi` and the base
/// placements `data.o_mi` already computed.
///
/// Composite rigid-body algorithm, mixed frames: leaves to root, the composite inertia `Yc_i`
/// is kept in body `i`'s own frame and carried to the parent's frame with the structured joint
/// transform ([`super::joint_transform`]: a plane rotation for a revolute joint about a
/// coordinate axis); the column force `F_i = Yc_i S_i` (a column pick for such a joint) is
/// expressed once in the base frame, and each entry `M[j][i] = S_jᵀ F_i` for an ancestor `j` is
/// one 6-dot with the joint axis `S_j` in the base frame (Pinocchio's world-frame CRBA makes the
/// same dot, but turns every body inertia into the base frame). Each pair `M[i][j] = M[j][i]` is
/// computed once. For a serial chain the composite inertia is one running value.
pub(crate) fn crba_from_placements(model: &Model, data: &mut Data) {
    let n = model.nv();
    let bodies = &model.bodies;
    let chain = model.is_chain();
    if !chain {
        // Bodies on different branches couple with a zero entry that no pass writes.
        data.m.fill(0.0);
        for (y, b) in data.ycrb.iter_mut().zip(bodies) {
            *y = b.inertia;
        }
    }
    for (i, b) in bodies.iter().enumerate() {
        data.s_world[i] = joint_axis_world(b, &data.o_mi[i]);
    }
    let mut yc = Inertia::zero();
    for i in (0..n).rev() {
        let b = &bodies[i];
        let yi = if chain {
            yc = yc.add(&b.inertia);
            yc
        } else {
            data.ycrb[i]
        };
        let f_local = inertia_times_axis(b, &yi);
        data.m[(i, i)] = project_force(b, &f_local) + model.armature[i];
        let f = data.o_mi[i].act_force(&f_local);
        let mut j = i;
        while let Some(p) = bodies[j].parent {
            j = p;
            let mji = data.s_world[j].dot(&f);
            data.m[(i, j)] = mji;
            data.m[(j, i)] = mji;
        }
        if let Some(p) = b.parent {
            let yp = act_inertia(b, &data.li_mi[i], &yi);
            if chain {
                yc = yp;
            } else {
                data.ycrb[p] = data.ycrb[p].add(&yp);
            }
        }
    }
}

/// Joint-space mass matrix M(q) (nv×nv, symmetric, both triangles filled, armature on the
/// diagonal) [kg·m², kg·m or kg], stored in [`Data::mass_matrix`]. Hot path: no allocation.
/// Also leaves the body placements (as [`forward_kinematics`](super::forward_kinematics)).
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
