//! Articulated-body algorithm: forward dynamics q̈ = M(q)⁻¹ (τ − h(q, q̇)) in O(n).

use nalgebra::DVector;

use super::data::Data;
use super::error::DynamicsError;
use super::joint_transform::{
    act_articulated, act_force, act_inv_motion, articulated_times_axis, joint_motion, project_force,
};
use super::kinematics::{check_len, check_q, update_joint_transform};
use super::spatial::{ArticulatedInertia, Motion};
use super::tree::Model;
use crate::math::Real;

/// Forward dynamics: joint accelerations q̈ [rad/s² or m/s²] for `q`, `v = q̇`, `tau` (length nv
/// each), gravity and armature included, stored in [`Data::ddq`].
///
/// Fails with [`DynamicsError::NotPositiveDefinite`] when an articulated pivot is ≤ 0 (a moving
/// body without mass or inertia about its joint and no armature). Hot path: no allocation.
/// Updates the joint transforms and body velocities, not the base placements of the bodies
/// (see [`forward_kinematics`](super::forward_kinematics)).
pub fn aba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    v: &[Real],
    tau: &[Real],
) -> Result<&'d DVector<Real>, DynamicsError> {
    let n = model.nv();
    check_q(model, data, q)?;
    check_len("v", v, n)?;
    check_len("tau", tau, n)?;
    // Pass 1: kinematics, bias terms.
    for i in 0..n {
        update_joint_transform(model, data, i, q[i]);
        let b = &model.bodies[i];
        let vj = joint_motion(b, v[i]);
        let vi = match b.parent {
            Some(p) => act_inv_motion(b, &data.li_mi[i], &data.v[p]).add(&vj),
            None => vj,
        };
        data.v[i] = vi;
        data.c[i] = vi.cross_motion(&vj);
        data.ia[i] = ArticulatedInertia::from_rigid(&b.inertia);
        data.pa[i] = vi.cross_force(&b.inertia.mul_motion(&vi));
    }
    // Pass 2: articulated inertias, leaves to root.
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        let u = articulated_times_axis(b, &data.ia[i]);
        let d = project_force(b, &u) + model.armature[i];
        if d.is_nan() || d <= 0.0 {
            return Err(DynamicsError::NotPositiveDefinite { joint: i });
        }
        let d_inv = 1.0 / d;
        let us = tau[i] - project_force(b, &data.pa[i]);
        data.u[i] = u;
        data.d_inv[i] = d_inv;
        data.u_scalar[i] = us;
        if let Some(p) = b.parent {
            let ia = data.ia[i].sub_rank_one(&u, d_inv);
            let mut pa = data.pa[i].add(&ia.mul_motion(&data.c[i]));
            let k = us * d_inv;
            pa.linear += u.linear * k;
            pa.angular += u.angular * k;
            let li = data.li_mi[i];
            let ia_p = act_articulated(b, &li, &ia);
            data.ia[p].add_assign(&ia_p);
            data.pa[p] = data.pa[p].add(&act_force(b, &li, &pa));
        }
    }
    // Pass 3: accelerations, root to leaves.
    let root_acc = Motion {
        linear: -model.gravity,
        angular: nalgebra::Vector3::zeros(),
    };
    for i in 0..n {
        let b = &model.bodies[i];
        let li = &data.li_mi[i];
        let ap = match b.parent {
            Some(p) => act_inv_motion(b, li, &data.a[p]),
            None => act_inv_motion(b, li, &root_acc),
        };
        let ai = ap.add(&data.c[i]);
        let u = &data.u[i];
        let qdd = (data.u_scalar[i] - (u.linear.dot(&ai.linear) + u.angular.dot(&ai.angular)))
            * data.d_inv[i];
        data.ddq[i] = qdd;
        data.a[i] = ai.add(&joint_motion(b, qdd));
    }
    Ok(&data.ddq)
}
