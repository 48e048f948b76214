//! Frame quantities: placement, velocity, acceleration, classical acceleration (J̇q̇) and the
//! frame Jacobian, in the [`ReferenceFrame`] of choice.

use nalgebra::{Matrix6xX, Vector3};

use super::data::Data;
use super::error::DynamicsError;
use super::kinematics::forward_kinematics;
use super::spatial::{Motion, Transform};
use super::tree::{FrameId, JointKind, Model};
use crate::math::Real;

/// In which frame a twist, an acceleration or a Jacobian is expressed (Pinocchio's convention).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// Spatial quantity in the base frame: the linear part is the velocity of the (virtual)
    /// point of the body at the base origin.
    World,
    /// In the frame itself: origin at the frame, axes of the frame.
    Local,
    /// Origin at the frame, axes of the base frame (the linear part is the velocity of the
    /// frame origin in base coordinates). What a task-space controller uses.
    LocalWorldAligned,
}

/// Placement of frame `frame` in the base frame (after any forward-kinematics pass).
/// Hot path: no allocation.
#[inline]
pub fn frame_placement(model: &Model, data: &Data, frame: FrameId) -> Transform {
    let f = model.frame(frame);
    match f.body {
        Some(b) => data.o_mi[b].compose(&f.placement),
        None => f.placement,
    }
}

/// Expresses a motion of frame `frame` given in its LOCAL frame in `rf`.
#[inline]
fn express(local: &Motion, o_mf: &Transform, rf: ReferenceFrame) -> Motion {
    match rf {
        ReferenceFrame::Local => *local,
        ReferenceFrame::LocalWorldAligned => Motion {
            linear: o_mf.rotation * local.linear,
            angular: o_mf.rotation * local.angular,
        },
        ReferenceFrame::World => o_mf.act_motion(local),
    }
}

/// Spatial velocity of frame `frame` in `rf` (after
/// [`forward_kinematics_velocity`](super::forward_kinematics_velocity) or later passes).
/// Linear part [m/s] first, angular [rad/s]. Hot path: no allocation.
pub fn frame_velocity(model: &Model, data: &Data, frame: FrameId, rf: ReferenceFrame) -> Motion {
    let f = model.frame(frame);
    let Some(b) = f.body else {
        return Motion::zero();
    };
    let local = f.placement.act_inv_motion(&data.v[b]);
    express(&local, &frame_placement(model, data, frame), rf)
}

/// Spatial (not classical) acceleration of frame `frame` in `rf`, gravity-free (after
/// [`forward_kinematics_acceleration`](super::forward_kinematics_acceleration) or
/// [`compute_all_terms`](super::compute_all_terms)). Hot path: no allocation.
pub fn frame_acceleration(
    model: &Model,
    data: &Data,
    frame: FrameId,
    rf: ReferenceFrame,
) -> Motion {
    let f = model.frame(frame);
    let Some(b) = f.body else {
        return Motion::zero();
    };
    let local = f.placement.act_inv_motion(&data.a_kin[b]);
    express(&local, &frame_placement(model, data, frame), rf)
}

/// Classical acceleration of the origin of frame `frame`, LOCAL_WORLD_ALIGNED: linear part
/// `d²p/dt²` [m/s²] of the frame origin in base axes, angular part the angular acceleration
/// [rad/s²] in base axes. After a pass with `a = 0`
/// ([`forward_kinematics_acceleration`](super::forward_kinematics_acceleration) or
/// [`compute_all_terms`](super::compute_all_terms)) this is the drift **J̇q̇** of the
/// LOCAL_WORLD_ALIGNED Jacobian (Pinocchio's `getFrameClassicalAcceleration`, linear part).
/// Hot path: no allocation.
pub fn frame_classical_acceleration(model: &Model, data: &Data, frame: FrameId) -> Motion {
    let f = model.frame(frame);
    let Some(b) = f.body else {
        return Motion::zero();
    };
    let v = f.placement.act_inv_motion(&data.v[b]);
    let a = f.placement.act_inv_motion(&data.a_kin[b]);
    let local = Motion {
        linear: a.linear + v.angular.cross(&v.linear),
        angular: a.angular,
    };
    express(
        &local,
        &frame_placement(model, data, frame),
        ReferenceFrame::LocalWorldAligned,
    )
}

/// Frame Jacobian J (6×nv, rows linear x y z then angular x y z) of frame `frame` in `rf`, from
/// the placements of the last forward-kinematics pass, written into `j` (which must have nv
/// columns). `J·q̇` is the [`frame_velocity`] in `rf`. Hot path: no allocation.
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: FrameId,
    rf: ReferenceFrame,
    j: &mut Matrix6xX<Real>,
) -> Result<(), DynamicsError> {
    if j.ncols() != model.nv() {
        return Err(DynamicsError::DimensionMismatch {
            argument: "j (columns)",
            expected: model.nv(),
            got: j.ncols(),
        });
    }
    j.fill(0.0);
    let f = model.frame(frame);
    let o_mf = frame_placement(model, data, frame);
    let p_f = o_mf.translation;
    let mut cursor = f.body;
    while let Some(i) = cursor {
        let body = &model.bodies[i];
        let o = &data.o_mi[i];
        let w = o.rotation * body.joint.axis;
        // Column in LOCAL_WORLD_ALIGNED.
        let (lin, ang) = match body.joint.kind {
            JointKind::Revolute | JointKind::Continuous => (w.cross(&(p_f - o.translation)), w),
            JointKind::Prismatic => (w, Vector3::zeros()),
        };
        let (lin, ang) = match rf {
            ReferenceFrame::LocalWorldAligned => (lin, ang),
            ReferenceFrame::World => (lin + p_f.cross(&ang), ang),
            ReferenceFrame::Local => (o_mf.rotation.tr_mul(&lin), o_mf.rotation.tr_mul(&ang)),
        };
        let mut col = j.column_mut(i);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
        cursor = body.parent;
    }
    Ok(())
}

/// Forward kinematics for `q`, then the Jacobian of `frame` in `rf`, stored in the data
/// ([`Data::jacobian`]) and returned. Hot path: no allocation.
pub fn compute_frame_jacobian<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[Real],
    frame: FrameId,
    rf: ReferenceFrame,
) -> Result<&'d Matrix6xX<Real>, DynamicsError> {
    forward_kinematics(model, data, q)?;
    let mut j = std::mem::replace(&mut data.jacobian, Matrix6xX::zeros(0));
    let r = frame_jacobian(model, data, frame, rf, &mut j);
    data.jacobian = j;
    r.map(|()| &data.jacobian)
}
