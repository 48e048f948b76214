//! The whole per-cycle model update of a task-space controller in one pass.

use super::crba::crba_from_placements;
use super::data::Data;
use super::error::DynamicsError;
use super::joint_transform::{act_force, act_inv_motion, joint_motion, project_force};
use super::kinematics::{check_len, check_q, update_placement};
use super::spatial::Motion;
use super::tree::Model;
use crate::math::Real;

/// Everything a task-space controller needs each cycle, from one kinematic pass:
/// placements, body velocities, gravity-free drift accelerations (for J̇q̇ with q̈ = 0), the
/// mass matrix M(q) ([`Data::mass_matrix`]), the nonlinear effects h(q, q̇) ([`Data::nle`])
/// and the generalized gravity g(q) ([`Data::gravity_torque`]).
///
/// Afterwards, [`frame_placement`](super::frame_placement), [`frame_jacobian`](super::frame_jacobian),
/// [`frame_velocity`](super::frame_velocity) and
/// [`frame_classical_acceleration`](super::frame_classical_acceleration) (= J̇q̇) read the data
/// without recomputing kinematics. Hot path: no allocation.
pub fn compute_all_terms(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    v: &[Real],
) -> Result<(), DynamicsError> {
    let n = model.nv();
    check_q(model, data, q)?;
    check_len("v", v, n)?;
    let neg_g = -model.gravity;
    for i in 0..n {
        update_placement(model, data, i, q[i]);
        let b = &model.bodies[i];
        let vj = joint_motion(b, v[i]);
        let (vi, ai) = match b.parent {
            Some(p) => {
                let li = &data.li_mi[i];
                let vi = act_inv_motion(b, li, &data.v[p]).add(&vj);
                (
                    vi,
                    act_inv_motion(b, li, &data.a_kin[p]).add(&vi.cross_motion(&vj)),
                )
            }
            None => (vj, Motion::zero()),
        };
        data.v[i] = vi;
        data.a_kin[i] = ai;
        // Uniform gravity field seen from body i: (−Rᵀ g, 0).
        let ag = Motion {
            linear: data.o_mi[i].rotation.tr_mul(&neg_g),
            angular: nalgebra::Vector3::zeros(),
        };
        let y = &b.inertia;
        let fg = y.mul_motion(&ag);
        data.f_g[i] = fg;
        data.f[i] = y
            .mul_motion(&ai)
            .add(&fg)
            .add(&vi.cross_force(&y.mul_motion(&vi)));
    }
    for i in (0..n).rev() {
        let b = &model.bodies[i];
        let (f, fg) = (data.f[i], data.f_g[i]);
        data.nle[i] = project_force(b, &f);
        data.g[i] = project_force(b, &fg);
        if let Some(p) = b.parent {
            let li = &data.li_mi[i];
            data.f[p] = data.f[p].add(&act_force(b, li, &f));
            data.f_g[p] = data.f_g[p].add(&act_force(b, li, &fg));
        }
    }
    crba_from_placements(model, data);
    Ok(())
}
