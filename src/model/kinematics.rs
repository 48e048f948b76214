//! Forward kinematics: body placements, velocities and accelerations.

use super::data::Data;
use super::error::DynamicsError;
use super::joint_transform::joint_motion;
use super::joint_transform::{act_inv_motion, compose};
use super::sincos::sin_cos;
use super::spatial::{Transform, axis_angle};
use nalgebra::Matrix3;

use super::tree::{AxisShape, Body, JointKind, Model};
use crate::math::Real;

/// Checks that `x` has length `n`.
#[inline]
pub(crate) fn check_len(argument: &'static str, x: &[Real], n: usize) -> Result<(), DynamicsError> {
    if x.len() == n {
        Ok(())
    } else {
        Err(DynamicsError::DimensionMismatch {
            argument,
            expected: n,
            got: x.len(),
        })
    }
}

/// Checks that `data` was made for `model` and that `q` has length nv.
#[inline]
pub(crate) fn check_q(model: &Model, data: &Data, q: &[Real]) -> Result<(), DynamicsError> {
    if data.nv != model.nv() {
        return Err(DynamicsError::DimensionMismatch {
            argument: "data (nv)",
            expected: model.nv(),
            got: data.nv,
        });
    }
    check_len("q", q, model.nv())
}

/// Rotation of the joint by `q` about its axis, using the axis structure.
#[inline]
fn joint_rotation(b: &Body, q: Real) -> Matrix3<Real> {
    let plane = |positive: bool| {
        let (s, c) = sin_cos(q);
        (if positive { s } else { -s }, c)
    };
    match b.shape.axis {
        AxisShape::X(pos) => {
            let (s, c) = plane(pos);
            Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
        }
        AxisShape::Y(pos) => {
            let (s, c) = plane(pos);
            Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
        }
        AxisShape::Z(pos) => {
            let (s, c) = plane(pos);
            Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
        }
        AxisShape::General => axis_angle(&b.joint.axis, q),
    }
}

/// Parent body → body transform at joint position `q`.
#[inline]
pub(crate) fn joint_transform(b: &Body, q: Real) -> Transform {
    let p = &b.joint.placement;
    match b.joint.kind {
        JointKind::Revolute | JointKind::Continuous => {
            let r = joint_rotation(b, q);
            let rotation = if b.shape.unrotated { r } else { p.rotation * r };
            Transform::new(rotation, p.translation)
        }
        JointKind::Prismatic => {
            Transform::new(p.rotation, p.translation + p.rotation * (b.joint.axis * q))
        }
    }
}

/// Updates `li_mi` of body `i` from `q_i` only (not its base placement `o_mi`): enough for
/// the algorithms that work in the body frames only (ABA).
#[inline]
pub(crate) fn update_joint_transform(model: &Model, data: &mut Data, i: usize, qi: Real) {
    data.li_mi[i] = joint_transform(&model.bodies[i], qi);
}

/// Updates `li_mi` and `o_mi` of body `i` from `q_i` (parents first).
#[inline]
pub(crate) fn update_placement(model: &Model, data: &mut Data, i: usize, qi: Real) {
    let b = &model.bodies[i];
    let li = joint_transform(b, qi);
    data.o_mi[i] = match b.parent {
        Some(p) => compose(&data.o_mi[p], b, &li),
        None => li,
    };
    data.li_mi[i] = li;
}

/// Forward kinematics, positions only: body placements (base frame) for configuration `q`
/// (length nv) [rad or m].
///
/// Hot path: no allocation. Required before [`frame_placement`](super::frame_placement) and
/// [`frame_jacobian`](super::frame_jacobian).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[Real]) -> Result<(), DynamicsError> {
    check_q(model, data, q)?;
    for (i, &qi) in q.iter().enumerate() {
        update_placement(model, data, i, qi);
    }
    Ok(())
}

/// Forward kinematics with velocities: placements and the body spatial velocities (local frames)
/// for `q` and `v` (length nv each). Hot path: no allocation.
pub fn forward_kinematics_velocity(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    v: &[Real],
) -> Result<(), DynamicsError> {
    check_q(model, data, q)?;
    check_len("v", v, model.nv())?;
    for i in 0..model.nv() {
        update_placement(model, data, i, q[i]);
        let b = &model.bodies[i];
        let vj = joint_motion(b, v[i]);
        data.v[i] = match b.parent {
            Some(p) => act_inv_motion(b, &data.li_mi[i], &data.v[p]).add(&vj),
            None => vj,
        };
    }
    Ok(())
}

/// Forward kinematics with velocities and accelerations (gravity-free): placements, body
/// velocities and body spatial accelerations (local frames) for `q`, `v`, `a` (length nv each).
/// With `a = 0` the accelerations are the velocity-product drift used by J̇q̇
/// ([`frame_classical_acceleration`](super::frame_classical_acceleration)).
/// Hot path: no allocation.
pub fn forward_kinematics_acceleration(
    model: &Model,
    data: &mut Data,
    q: &[Real],
    v: &[Real],
    a: &[Real],
) -> Result<(), DynamicsError> {
    check_q(model, data, q)?;
    check_len("v", v, model.nv())?;
    check_len("a", a, model.nv())?;
    for i in 0..model.nv() {
        update_placement(model, data, i, q[i]);
        let b = &model.bodies[i];
        let vj = joint_motion(b, v[i]);
        let aj = joint_motion(b, a[i]);
        let (vi, ai) = match b.parent {
            Some(p) => {
                let li = &data.li_mi[i];
                (
                    act_inv_motion(b, li, &data.v[p]).add(&vj),
                    act_inv_motion(b, li, &data.a_kin[p]).add(&aj),
                )
            }
            None => (vj, aj),
        };
        data.v[i] = vi;
        data.a_kin[i] = ai.add(&vi.cross_motion(&vj));
    }
    Ok(())
}
