//! Spatial operations through one joint's parent → body transform `λXi = (R(q), p)`, using the
//! structure of `R` ([`RotationShape`]): for a revolute joint about a coordinate axis with an
//! unrotated placement (every joint of the LWR), `R` turns one coordinate plane only, so `R·v`
//! costs 4 multiplications instead of 9, and turning a symmetric 3×3 inertia costs 14 instead of
//! 54. Any other joint takes the general 3×3 path; both give the same numbers up to rounding.
//!
//! With `(U, W)` the turned plane (x–y about z, y–z about x, z–x about y), `c = R[U][U]` and
//! `s = R[W][U]`: `R e_U = c e_U + s e_W`, `R e_W = −s e_U + c e_W`, the third axis is fixed.
//! Everything here is `#[inline]` and allocation-free (hot path).

use nalgebra::{Matrix3, Vector3};

use super::spatial::{ArticulatedInertia, Force, Inertia, Motion, Transform};
use super::tree::{AxisShape, Body, JointKind, RotationShape};
use crate::math::Real;

/// `(c, s)` of a plane rotation in the `(U, W)` plane.
#[inline(always)]
fn cs<const U: usize, const W: usize>(r: &Matrix3<Real>) -> (Real, Real) {
    (r[(U, U)], r[(W, U)])
}

/// `v` turned by `(c, s)` in the `(U, W)` plane.
#[inline(always)]
fn turn<const U: usize, const W: usize>(c: Real, s: Real, v: &Vector3<Real>) -> Vector3<Real> {
    let mut o = *v;
    o[U] = c * v[U] - s * v[W];
    o[W] = s * v[U] + c * v[W];
    o
}

/// `R S Rᵀ` for a symmetric `S` (only the 6 distinct entries computed, then mirrored).
#[inline(always)]
fn turn_sym<const U: usize, const W: usize, const K: usize>(
    c: Real,
    s: Real,
    m: &Matrix3<Real>,
) -> Matrix3<Real> {
    let (uu, ww, uw, uk, wk) = (m[(U, U)], m[(W, W)], m[(U, W)], m[(U, K)], m[(W, K)]);
    let (cc, ss, cs2) = (c * c, s * s, 2.0 * c * s);
    let mut o = *m;
    o[(U, U)] = cc * uu - cs2 * uw + ss * ww;
    o[(W, W)] = ss * uu + cs2 * uw + cc * ww;
    let ouw = 0.5 * cs2 * (uu - ww) + (cc - ss) * uw;
    o[(U, W)] = ouw;
    o[(W, U)] = ouw;
    let ouk = c * uk - s * wk;
    let owk = s * uk + c * wk;
    o[(U, K)] = ouk;
    o[(K, U)] = ouk;
    o[(W, K)] = owk;
    o[(K, W)] = owk;
    o
}

/// `R B Rᵀ` for any `B`.
#[inline(always)]
fn turn_mat<const U: usize, const W: usize>(c: Real, s: Real, m: &Matrix3<Real>) -> Matrix3<Real> {
    let mut o = *m;
    // Rows: R B.
    for k in 0..3 {
        let (u, w) = (m[(U, k)], m[(W, k)]);
        o[(U, k)] = c * u - s * w;
        o[(W, k)] = s * u + c * w;
    }
    // Columns: (R B) Rᵀ.
    for k in 0..3 {
        let (u, w) = (o[(k, U)], o[(k, W)]);
        o[(k, U)] = c * u - s * w;
        o[(k, W)] = s * u + c * w;
    }
    o
}

/// `R v` with `R` the rotation of `li`, a transform of a joint of shape `shape`.
#[inline]
pub(crate) fn rot(shape: RotationShape, r: &Matrix3<Real>, v: &Vector3<Real>) -> Vector3<Real> {
    match shape {
        RotationShape::AboutX => {
            let (c, s) = cs::<1, 2>(r);
            turn::<1, 2>(c, s, v)
        }
        RotationShape::AboutY => {
            let (c, s) = cs::<2, 0>(r);
            turn::<2, 0>(c, s, v)
        }
        RotationShape::AboutZ => {
            let (c, s) = cs::<0, 1>(r);
            turn::<0, 1>(c, s, v)
        }
        RotationShape::General => r * v,
    }
}

/// `Rᵀ v`.
#[inline]
pub(crate) fn rot_t(shape: RotationShape, r: &Matrix3<Real>, v: &Vector3<Real>) -> Vector3<Real> {
    match shape {
        RotationShape::AboutX => {
            let (c, s) = cs::<1, 2>(r);
            turn::<1, 2>(c, -s, v)
        }
        RotationShape::AboutY => {
            let (c, s) = cs::<2, 0>(r);
            turn::<2, 0>(c, -s, v)
        }
        RotationShape::AboutZ => {
            let (c, s) = cs::<0, 1>(r);
            turn::<0, 1>(c, -s, v)
        }
        RotationShape::General => r.tr_mul(v),
    }
}

/// `R S Rᵀ` for a symmetric `S`.
#[inline]
fn rot_sym(shape: RotationShape, r: &Matrix3<Real>, m: &Matrix3<Real>) -> Matrix3<Real> {
    match shape {
        RotationShape::AboutX => {
            let (c, s) = cs::<1, 2>(r);
            turn_sym::<1, 2, 0>(c, s, m)
        }
        RotationShape::AboutY => {
            let (c, s) = cs::<2, 0>(r);
            turn_sym::<2, 0, 1>(c, s, m)
        }
        RotationShape::AboutZ => {
            let (c, s) = cs::<0, 1>(r);
            turn_sym::<0, 1, 2>(c, s, m)
        }
        RotationShape::General => r * m * r.transpose(),
    }
}

/// `R B Rᵀ` for any `B`.
#[inline]
fn rot_mat(shape: RotationShape, r: &Matrix3<Real>, m: &Matrix3<Real>) -> Matrix3<Real> {
    match shape {
        RotationShape::AboutX => {
            let (c, s) = cs::<1, 2>(r);
            turn_mat::<1, 2>(c, s, m)
        }
        RotationShape::AboutY => {
            let (c, s) = cs::<2, 0>(r);
            turn_mat::<2, 0>(c, s, m)
        }
        RotationShape::AboutZ => {
            let (c, s) = cs::<0, 1>(r);
            turn_mat::<0, 1>(c, s, m)
        }
        RotationShape::General => r * m * r.transpose(),
    }
}

/// `A R`: the base → body rotation from the base → parent rotation `a` and the joint's `r`.
#[inline]
fn rot_compose(shape: RotationShape, a: &Matrix3<Real>, r: &Matrix3<Real>) -> Matrix3<Real> {
    #[inline(always)]
    fn cols<const U: usize, const W: usize>(a: &Matrix3<Real>, c: Real, s: Real) -> Matrix3<Real> {
        let mut o = *a;
        for k in 0..3 {
            let (u, w) = (a[(k, U)], a[(k, W)]);
            o[(k, U)] = c * u + s * w;
            o[(k, W)] = c * w - s * u;
        }
        o
    }
    match shape {
        RotationShape::AboutX => {
            let (c, s) = cs::<1, 2>(r);
            cols::<1, 2>(a, c, s)
        }
        RotationShape::AboutY => {
            let (c, s) = cs::<2, 0>(r);
            cols::<2, 0>(a, c, s)
        }
        RotationShape::AboutZ => {
            let (c, s) = cs::<0, 1>(r);
            cols::<0, 1>(a, c, s)
        }
        RotationShape::General => a * r,
    }
}

/// `oMi = oMλ · λMi` for body `b` with joint transform `li` (`parent` is `oMλ`).
#[inline]
pub(crate) fn compose(parent: &Transform, b: &Body, li: &Transform) -> Transform {
    Transform {
        rotation: rot_compose(b.shape.rotation, &parent.rotation, &li.rotation),
        translation: parent.rotation * li.translation + parent.translation,
    }
}

/// Motion in the parent frame → the same motion in the body frame (`λXi⁻¹ m`).
#[inline]
pub(crate) fn act_inv_motion(b: &Body, li: &Transform, m: &Motion) -> Motion {
    let sh = b.shape.rotation;
    Motion {
        linear: rot_t(
            sh,
            &li.rotation,
            &(m.linear - li.translation.cross(&m.angular)),
        ),
        angular: rot_t(sh, &li.rotation, &m.angular),
    }
}

/// Force in the body frame → the same force in the parent frame (`λXi* f`).
#[inline]
pub(crate) fn act_force(b: &Body, li: &Transform, f: &Force) -> Force {
    let sh = b.shape.rotation;
    let linear = rot(sh, &li.rotation, &f.linear);
    let angular = rot(sh, &li.rotation, &f.angular) + li.translation.cross(&linear);
    Force { linear, angular }
}

/// Rigid inertia in the body frame → the same inertia in the parent frame.
#[inline]
pub(crate) fn act_inertia(b: &Body, li: &Transform, y: &Inertia) -> Inertia {
    let sh = b.shape.rotation;
    let p = &li.translation;
    let rh = rot(sh, &li.rotation, &y.h);
    let h = rh + p * y.mass;
    // I_o' = R I_o Rᵀ − p hᵀ − (R h) pᵀ + (p·(R h + h)) 1 with h = R h + m p (symmetric).
    let d = p.dot(&rh) + p.dot(&h);
    let mut io = rot_sym(sh, &li.rotation, &y.inertia_origin);
    for a in 0..3 {
        for k in a..3 {
            let e = io[(a, k)] - p[a] * h[k] - rh[a] * p[k] + if a == k { d } else { 0.0 };
            io[(a, k)] = e;
            io[(k, a)] = e;
        }
    }
    Inertia {
        mass: y.mass,
        h,
        inertia_origin: io,
    }
}

/// Articulated inertia in the body frame → the same inertia in the parent frame.
#[inline]
pub(crate) fn act_articulated(
    b: &Body,
    li: &Transform,
    ia: &ArticulatedInertia,
) -> ArticulatedInertia {
    let sh = b.shape.rotation;
    let r = &li.rotation;
    let a = rot_sym(sh, r, &ia.a);
    let bb = rot_mat(sh, r, &ia.b);
    let c = rot_sym(sh, r, &ia.c);
    // Shift the reference point by p: with T = [[1, −[p]], [0, 1]], I' = Tᵀ I T.
    let sp = super::spatial::skew(&li.translation);
    let b2 = bb - a * sp;
    let c2 = c + sp * b2 - bb.transpose() * sp;
    ArticulatedInertia { a, b: b2, c: c2 }
}

/// The signed coordinate index of a unit coordinate axis, `None` for a general axis.
#[inline]
fn axis_index(axis: AxisShape) -> Option<(usize, bool)> {
    match axis {
        AxisShape::X(pos) => Some((0, pos)),
        AxisShape::Y(pos) => Some((1, pos)),
        AxisShape::Z(pos) => Some((2, pos)),
        AxisShape::General => None,
    }
}

/// `±x` by the axis sign.
#[inline(always)]
fn signed(x: Real, pos: bool) -> Real {
    if pos { x } else { -x }
}

/// `Y S`: the momentum of inertia `y` (body frame) moving with the joint's unit motion `S`.
#[inline]
pub(crate) fn inertia_times_axis(b: &Body, y: &Inertia) -> Force {
    let revolute = !matches!(b.joint.kind, JointKind::Prismatic);
    match (revolute, axis_index(b.shape.axis)) {
        (true, Some((k, pos))) => {
            // (−h × a, I a) with a = ±e_k.
            let h = &y.h;
            let l = match k {
                0 => Vector3::new(0.0, -h.z, h.y),
                1 => Vector3::new(h.z, 0.0, -h.x),
                _ => Vector3::new(-h.y, h.x, 0.0),
            };
            let col = y.inertia_origin.column(k).into_owned();
            if pos {
                Force {
                    linear: l,
                    angular: col,
                }
            } else {
                Force {
                    linear: -l,
                    angular: -col,
                }
            }
        }
        _ => y.mul_motion(&joint_motion(b, 1.0)),
    }
}

/// `IA S`: an articulated inertia (body frame) times the joint's unit motion `S`.
#[inline]
pub(crate) fn articulated_times_axis(b: &Body, ia: &ArticulatedInertia) -> Force {
    let revolute = !matches!(b.joint.kind, JointKind::Prismatic);
    match (revolute, axis_index(b.shape.axis)) {
        (true, Some((k, pos))) => {
            // IA (0, a) = (B a, C a) with a = ±e_k.
            let (l, a) = (ia.b.column(k).into_owned(), ia.c.column(k).into_owned());
            if pos {
                Force {
                    linear: l,
                    angular: a,
                }
            } else {
                Force {
                    linear: -l,
                    angular: -a,
                }
            }
        }
        _ => ia.mul_motion(&joint_motion(b, 1.0)),
    }
}

/// The joint's unit motion `S` expressed in the base frame, from the body placement `o`.
#[inline]
pub(crate) fn joint_axis_world(b: &Body, o: &Transform) -> Motion {
    let revolute = !matches!(b.joint.kind, JointKind::Prismatic);
    let axis = match axis_index(b.shape.axis) {
        Some((k, pos)) => {
            let col = o.rotation.column(k).into_owned();
            if pos { col } else { -col }
        }
        None => o.rotation * b.joint.axis,
    };
    if revolute {
        Motion {
            linear: o.translation.cross(&axis),
            angular: axis,
        }
    } else {
        Motion {
            linear: axis,
            angular: Vector3::zeros(),
        }
    }
}

/// `S·s`: the joint's motion for joint velocity (or acceleration) `s`, in the body frame.
#[inline]
pub(crate) fn joint_motion(b: &Body, s: Real) -> Motion {
    let w = match axis_index(b.shape.axis) {
        Some((k, pos)) => {
            let mut w = Vector3::zeros();
            w[k] = signed(s, pos);
            w
        }
        None => b.joint.axis * s,
    };
    match b.joint.kind {
        JointKind::Revolute | JointKind::Continuous => Motion {
            linear: Vector3::zeros(),
            angular: w,
        },
        JointKind::Prismatic => Motion {
            linear: w,
            angular: Vector3::zeros(),
        },
    }
}

/// `Sᵀ f`: the joint-axis component of a body-frame force.
#[inline]
pub(crate) fn project_force(b: &Body, f: &Force) -> Real {
    let v = match b.joint.kind {
        JointKind::Revolute | JointKind::Continuous => &f.angular,
        JointKind::Prismatic => &f.linear,
    };
    match axis_index(b.shape.axis) {
        Some((k, pos)) => signed(v[k], pos),
        None => b.joint.axis.dot(v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::spatial::{axis_angle, rpy_to_matrix};
    use crate::model::tree::{Joint, JointLimits, JointShape};

    fn body(kind: JointKind, axis: Vector3<Real>, placement: Transform) -> Body {
        let joint = Joint {
            name: "j".into(),
            kind,
            axis,
            placement,
            limits: JointLimits {
                lower: -1.0,
                upper: 1.0,
                velocity: 1.0,
                effort: 1.0,
            },
        };
        let shape = JointShape::of(&joint);
        Body {
            parent: None,
            joint,
            link: "l".into(),
            inertia: Inertia::zero(),
            shape,
        }
    }

    fn close3(a: &Matrix3<Real>, b: &Matrix3<Real>) -> bool {
        (a - b).norm() <= 1e-13 * (1.0 + b.norm())
    }

    /// Every structured operation equals the general one, for every axis, sign and kind.
    #[test]
    fn structured_operations_equal_the_general_ones() {
        let t = Vector3::new(0.1, -0.3, 0.25);
        let y = Inertia::from_com(
            1.7,
            Vector3::new(0.05, -0.02, 0.11),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.5),
        );
        let ia = ArticulatedInertia {
            a: Matrix3::new(2.0, 0.1, 0.2, 0.1, 3.0, 0.3, 0.2, 0.3, 4.0),
            b: Matrix3::new(0.1, -0.2, 0.3, 0.4, 0.5, -0.6, 0.7, 0.8, 0.9),
            c: y.inertia_origin,
        };
        let m = Motion::new(Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.3, 0.7, -1.1));
        let f = Force {
            linear: Vector3::new(-0.4, 1.5, 2.0),
            angular: Vector3::new(0.9, -0.1, 0.6),
        };
        let parent = Transform::new(rpy_to_matrix(0.4, -0.2, 1.3), Vector3::new(0.5, 0.1, -0.2));
        let mut checked = 0;
        for kind in [JointKind::Revolute, JointKind::Prismatic] {
            for axis in [
                Vector3::x(),
                -Vector3::x(),
                Vector3::y(),
                -Vector3::y(),
                Vector3::z(),
                -Vector3::z(),
            ] {
                let b = body(kind, axis, Transform::new(Matrix3::identity(), t));
                assert_ne!(b.shape.rotation, RotationShape::General);
                let q = 0.77;
                let li = crate::model::kinematics::joint_transform(&b, q);
                if kind != JointKind::Prismatic {
                    assert!(close3(&li.rotation, &axis_angle(&axis, q)));
                }
                let o = compose(&parent, &b, &li);
                assert!(close3(&o.rotation, &parent.compose(&li).rotation));
                let g = li.act_inv_motion(&m);
                let s = act_inv_motion(&b, &li, &m);
                assert!((g.linear - s.linear).norm() < 1e-14);
                assert!((g.angular - s.angular).norm() < 1e-14);
                let g = li.act_force(&f);
                let s = act_force(&b, &li, &f);
                assert!((g.linear - s.linear).norm() < 1e-14);
                assert!((g.angular - s.angular).norm() < 1e-14);
                let g = li.act_inertia(&y);
                let s = act_inertia(&b, &li, &y);
                assert!((g.h - s.h).norm() < 1e-14);
                assert!(close3(&s.inertia_origin, &g.inertia_origin));
                let g = li.act_articulated(&ia);
                let s = act_articulated(&b, &li, &ia);
                assert!(close3(&s.a, &g.a) && close3(&s.b, &g.b) && close3(&s.c, &g.c));
                let ys = y.mul_motion(&Motion {
                    linear: if kind == JointKind::Prismatic {
                        axis
                    } else {
                        Vector3::zeros()
                    },
                    angular: if kind == JointKind::Prismatic {
                        Vector3::zeros()
                    } else {
                        axis
                    },
                });
                let w = o.act_motion(&joint_motion(&b, 1.0));
                let s = joint_axis_world(&b, &o);
                assert!((w.linear - s.linear).norm() < 1e-15);
                assert!((w.angular - s.angular).norm() < 1e-15);
                let s = inertia_times_axis(&b, &y);
                assert!((ys.linear - s.linear).norm() < 1e-15);
                assert!((ys.angular - s.angular).norm() < 1e-15);
                let us = ia.mul_motion(&joint_motion(&b, 1.0));
                let s = articulated_times_axis(&b, &ia);
                assert!((us.linear - s.linear).norm() < 1e-15);
                assert!((us.angular - s.angular).norm() < 1e-15);
                let dot = match kind {
                    JointKind::Prismatic => axis.dot(&f.linear),
                    _ => axis.dot(&f.angular),
                };
                assert_eq!(project_force(&b, &f), dot);
                checked += 1;
            }
        }
        assert_eq!(checked, 12);
        // A rotated placement takes the general path.
        let b = body(
            JointKind::Revolute,
            Vector3::z(),
            Transform::new(rpy_to_matrix(0.1, 0.0, 0.0), t),
        );
        assert_eq!(b.shape.rotation, RotationShape::General);
    }
}
