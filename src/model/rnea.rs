//! Recursive Newton–Euler: inverse dynamics τ = M(q) q̈ + h(q, q̇), nonlinear effects and gravity.

use nalgebra::DVector;

use super::data::Data;
use super::error::DynamicsError;
use super::joint_transform::{act_force, act_inv_motion, joint_motion, project_force};
use super::kinematics::{check_len, check_q, update_placement};
use super::spatial::{Force, Motion};
use super::tree::Model;
use crate::math::Real;

/// The RNEA passes with an optional acceleration (None = zero), writing τ into `data.tau`.
/// The base acceleration is `−gravity`, so gravity is included.
fn rnea_impl(model: &Model, data: &mut Data, q: &[Real], v: &[Real], a: Option<&[Real]>) {
    let root_acc = Motion {
        linear: -model.gravity,
        angular: nalgebra::Vector3::zeros(),
    };
    for i in 0..model.nv() {
        update_placement(model, data, i, q[i]);
        let b = &model.bodies[i];
        let li = data.li_mi[i];
        let (vp, ap) = match b.parent {
            Some(p) => (
                act_inv_motion(b, &li, &data.v[p]),
                act_inv_motion(b, &li, &data.a[p]),
            ),
            None => (Motion::zero(), act_inv_motion(b, &li, &root_acc)),
        };
        let vj = joint_motion(b, v[i]);
        let vi = vp.add(&vj);
        data.a[i] = ap.add(&vi.cross_motion(&vj));
        if let Some(a) = a {
            data.a[i] = data.a[i].add(&joint_motion(b, a[i]));
        }
        data.v[i] = vi;
        let y = &b.inertia;
        data.f[i] = y
            .mul_motion(&data.a[i])
            .add(&vi.cross_force(&y.mul_motion(&vi)));
    }
    for i in (0..model.nv()).rev() {
        let b = &model.bodies[i];
        let fi = data.f[i];
        data.tau[i] = project_force(b, &fi) + a.map_or(0.0, |a| model.armature[i] * a[i]);
        if let Some(p) = b.parent {
            data.f[p] = data.f[p].add(&act_force(b, &data.li_mi[i], &fi));
        }
    }
}

/// Inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (+ armature·q̈) for `q`, `v = q̇`, `a = q̈`
/// (length nv each) [N·m or N]. Also leaves placements and body velocities in `data`.
/// Hot path: no allocation.
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    v: &[Real],
    a: &[Real],
) -> Result<&'d DVector<Real>, DynamicsError> {
    check_q(model, data, q)?;
    check_len("v", v, model.nv())?;
    check_len("a", a, model.nv())?;
    rnea_impl(model, data, q, v, Some(a));
    Ok(&data.tau)
}

/// Nonlinear effects h(q, q̇) = C(q, q̇) q̇ + g(q) = rnea(q, q̇, 0) [N·m or N], stored in
/// [`Data::nle`]. Hot path: no allocation.
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    v: &[Real],
) -> Result<&'d DVector<Real>, DynamicsError> {
    check_q(model, data, q)?;
    check_len("v", v, model.nv())?;
    rnea_impl(model, data, q, v, None);
    data.nle.copy_from(&data.tau);
    Ok(&data.nle)
}

/// Generalized gravity g(q) = rnea(q, 0, 0) [N·m or N], stored in [`Data::gravity_torque`].
/// Hot path: no allocation.
pub fn generalized_gravity<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
) -> Result<&'d DVector<Real>, DynamicsError> {
    check_q(model, data, q)?;
    // At rest every body only feels the uniform field: a_i = (−R_iᵀ g, 0) in its own frame, so
    // f_i = (m a, h × a) needs no propagation of accelerations.
    let neg_g = -model.gravity;
    for (i, &qi) in q.iter().enumerate() {
        update_placement(model, data, i, qi);
        let ag = data.o_mi[i].rotation.tr_mul(&neg_g);
        let y = &model.bodies[i].inertia;
        data.f_g[i] = Force {
            linear: ag * y.mass,
            angular: y.h.cross(&ag),
        };
    }
    for i in (0..model.nv()).rev() {
        let b = &model.bodies[i];
        let fi = data.f_g[i];
        data.g[i] = project_force(b, &fi);
        if let Some(p) = b.parent {
            data.f_g[p] = data.f_g[p].add(&act_force(b, &data.li_mi[i], &fi));
        }
    }
    Ok(&data.g)
}
