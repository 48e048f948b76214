//! Spatial algebra on fixed-size nalgebra types: rigid transforms, motions (twists), forces
//! (wrenches), rigid-body and articulated-body inertias.
//!
//! Conventions (as in Pinocchio): a spatial vector is stored **linear part first, then angular**;
//! a motion `(v, ω)` is the velocity of the point at the frame origin and the angular velocity,
//! both expressed in that frame; a force `(f, n)` is the force and the moment about the frame
//! origin. A [`Transform`] `aXb = (R, p)` maps coordinates of frame `b` into frame `a`:
//! `x_a = R x_b + p`. No 6×6 matrix is formed: every operation works on 3-vector / 3×3 blocks.

use nalgebra::{Matrix3, Vector3};

use crate::math::Real;

/// Skew-symmetric matrix `[a]×` with `[a]× b = a × b`.
#[inline]
pub fn skew(a: &Vector3<Real>) -> Matrix3<Real> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation of angle `angle` [rad] about the unit axis `axis` (Rodrigues' formula).
#[inline]
pub fn axis_angle(axis: &Vector3<Real>, angle: Real) -> Matrix3<Real> {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// Rotation from URDF roll-pitch-yaw angles [rad]: `R = Rz(yaw) · Ry(pitch) · Rx(roll)`.
pub fn rpy_to_matrix(roll: Real, pitch: Real, yaw: Real) -> Matrix3<Real> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// A rigid transform `aXb`: rotation `R` (orthonormal) and translation `p` [m], mapping frame-`b`
/// coordinates into frame `a` (`x_a = R x_b + p`). Equivalent to Pinocchio's `SE3`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Rotation: columns are the axes of `b` expressed in `a`.
    pub rotation: Matrix3<Real>,
    /// Origin of `b` expressed in `a` [m].
    pub translation: Vector3<Real>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A transform from its rotation and translation [m].
    #[inline]
    pub fn new(rotation: Matrix3<Real>, translation: Vector3<Real>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// Composition `aXc = aXb · bXc` (`self` is `aXb`).
    #[inline]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// The inverse `bXa`.
    #[inline]
    pub fn inverse(&self) -> Transform {
        let rt = self.rotation.transpose();
        Transform {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// Maps a point of frame `b` into frame `a`.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<Real>) -> Vector3<Real> {
        self.rotation * p + self.translation
    }

    /// Motion expressed in `b` → the same motion expressed in `a`.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        let linear = self.rotation * m.linear + self.translation.cross(&angular);
        Motion { linear, angular }
    }

    /// Motion expressed in `a` → the same motion expressed in `b`.
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let rt = self.rotation.transpose();
        Motion {
            linear: rt * (m.linear - self.translation.cross(&m.angular)),
            angular: rt * m.angular,
        }
    }

    /// Force expressed in `b` → the same force expressed in `a`.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        let angular = self.rotation * f.angular + self.translation.cross(&linear);
        Force { linear, angular }
    }

    /// Rigid inertia expressed in `b` → the same inertia expressed in `a`.
    #[inline]
    pub fn act_inertia(&self, y: &Inertia) -> Inertia {
        let r = &self.rotation;
        let p = &self.translation;
        let rh = r * y.h;
        // −[Rh][p] − [p][Rh] − m[p]², with [a][b] = b aᵀ − (a·b) 1 (outer products, no 3×3 products).
        let pr = p * rh.transpose();
        let pp = p * p.transpose();
        let diag = 2.0 * p.dot(&rh) + y.mass * p.norm_squared();
        let mut io = r * y.inertia_origin * r.transpose() - pr - pr.transpose() - pp * y.mass;
        io[(0, 0)] += diag;
        io[(1, 1)] += diag;
        io[(2, 2)] += diag;
        Inertia {
            mass: y.mass,
            h: rh + p * y.mass,
            inertia_origin: io,
        }
    }

    /// Articulated inertia expressed in `b` → the same inertia expressed in `a`
    /// (the congruence `aXb* · I · bXa`, computed block-wise).
    #[inline]
    pub fn act_articulated(&self, ia: &ArticulatedInertia) -> ArticulatedInertia {
        let r = &self.rotation;
        let rt = r.transpose();
        // Rotate every block.
        let a = r * ia.a * rt;
        let b = r * ia.b * rt;
        let c = r * ia.c * rt;
        // Shift the reference point by p: with T = [[1, -[p]], [0, 1]], I' = Tᵀ I T.
        let sp = skew(&self.translation);
        let b2 = b - a * sp;
        let c2 = c + sp * b2 - b.transpose() * sp;
        ArticulatedInertia { a, b: b2, c: c2 }
    }
}

/// A spatial motion vector (twist or spatial acceleration): linear part [m/s or m/s²] of the
/// frame origin, then angular part [rad/s or rad/s²], both in the frame the vector is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Linear part (of the point at the frame origin).
    pub linear: Vector3<Real>,
    /// Angular part.
    pub angular: Vector3<Real>,
}

impl Motion {
    /// The zero motion.
    #[inline]
    pub fn zero() -> Self {
        Self {
            linear: Vector3::zeros(),
            angular: Vector3::zeros(),
        }
    }

    /// A motion from its linear and angular parts.
    #[inline]
    pub fn new(linear: Vector3<Real>, angular: Vector3<Real>) -> Self {
        Self { linear, angular }
    }

    /// Spatial cross product `self × m` (motion on motion).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }

    /// Dual cross product `self ×* f` (motion on force).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        }
    }

    /// Sum of two motions.
    #[inline]
    pub fn add(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.linear + m.linear,
            angular: self.angular + m.angular,
        }
    }

    /// This motion scaled by `s`.
    #[inline]
    pub fn scale(&self, s: Real) -> Motion {
        Motion {
            linear: self.linear * s,
            angular: self.angular * s,
        }
    }

    /// Power pairing `self · f` (a scalar: velocity · force).
    #[inline]
    pub fn dot(&self, f: &Force) -> Real {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }
}

/// A spatial force vector (wrench): force [N] then moment about the frame origin [N·m].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Force.
    pub linear: Vector3<Real>,
    /// Moment about the frame origin.
    pub angular: Vector3<Real>,
}

impl Force {
    /// The zero force.
    #[inline]
    pub fn zero() -> Self {
        Self {
            linear: Vector3::zeros(),
            angular: Vector3::zeros(),
        }
    }

    /// Sum of two forces.
    #[inline]
    pub fn add(&self, f: &Force) -> Force {
        Force {
            linear: self.linear + f.linear,
            angular: self.angular + f.angular,
        }
    }
}

/// Rigid-body spatial inertia about a frame origin: mass `m` [kg], first moment `h = m·c`
/// [kg·m] (`c` the centre of mass) and rotational inertia about the frame **origin** [kg·m²]
/// (not about the CoM), all expressed in that frame. Additive: the inertia of two bodies
/// rigidly joined is the sum of their inertias expressed in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass [kg].
    pub mass: Real,
    /// First moment of mass `m·c` [kg·m].
    pub h: Vector3<Real>,
    /// Rotational inertia about the frame origin [kg·m²].
    pub inertia_origin: Matrix3<Real>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// The inertia of nothing (massless).
    #[inline]
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            h: Vector3::zeros(),
            inertia_origin: Matrix3::zeros(),
        }
    }

    /// From mass [kg], centre of mass [m] and rotational inertia about the CoM [kg·m²].
    pub fn from_com(mass: Real, com: Vector3<Real>, inertia_com: Matrix3<Real>) -> Self {
        let sc = skew(&com);
        Self {
            mass,
            h: com * mass,
            inertia_origin: inertia_com - sc * sc * mass,
        }
    }

    /// Centre of mass [m] (zero for a massless inertia).
    pub fn com(&self) -> Vector3<Real> {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass [kg·m²].
    pub fn inertia_com(&self) -> Matrix3<Real> {
        let c = self.com();
        let sc = skew(&c);
        self.inertia_origin + sc * sc * self.mass
    }

    /// Sum of two inertias expressed in the same frame.
    #[inline]
    pub fn add(&self, y: &Inertia) -> Inertia {
        Inertia {
            mass: self.mass + y.mass,
            h: self.h + y.h,
            inertia_origin: self.inertia_origin + y.inertia_origin,
        }
    }

    /// Momentum `I·v` of this body moving with `v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force {
            linear: v.linear * self.mass - self.h.cross(&v.angular),
            angular: self.inertia_origin * v.angular + self.h.cross(&v.linear),
        }
    }
}

/// Articulated-body inertia (a symmetric positive semi-definite 6×6 map motion → force), in blocks
/// `[[a, b], [bᵀ, c]]` (linear-then-angular ordering; `a`, `c` symmetric).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia {
    /// Linear–linear block [kg].
    pub a: Matrix3<Real>,
    /// Linear–angular block [kg·m].
    pub b: Matrix3<Real>,
    /// Angular–angular block [kg·m²].
    pub c: Matrix3<Real>,
}

impl Default for ArticulatedInertia {
    fn default() -> Self {
        Self {
            a: Matrix3::zeros(),
            b: Matrix3::zeros(),
            c: Matrix3::zeros(),
        }
    }
}

impl ArticulatedInertia {
    /// The articulated form of a rigid inertia.
    #[inline]
    pub fn from_rigid(y: &Inertia) -> Self {
        Self {
            a: Matrix3::from_diagonal_element(y.mass),
            b: -skew(&y.h),
            c: y.inertia_origin,
        }
    }

    /// `I·v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force {
            linear: self.a * v.linear + self.b * v.angular,
            angular: self.b.tr_mul(&v.linear) + self.c * v.angular,
        }
    }

    /// In-place sum `self += other`.
    #[inline]
    pub fn add_assign(&mut self, other: &ArticulatedInertia) {
        self.a += other.a;
        self.b += other.b;
        self.c += other.c;
    }

    /// `self − u uᵀ / d` for a force-like column `u` (the articulated-body projection).
    #[inline]
    pub fn sub_rank_one(&self, u: &Force, inv_d: Real) -> ArticulatedInertia {
        let ul = u.linear * inv_d;
        let ua = u.angular * inv_d;
        ArticulatedInertia {
            a: self.a - ul * u.linear.transpose(),
            b: self.b - ul * u.angular.transpose(),
            c: self.c - ua * u.angular.transpose(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_transform() -> Transform {
        Transform::new(rpy_to_matrix(0.3, -0.7, 1.1), Vector3::new(0.2, -0.5, 0.9))
    }

    #[test]
    fn motion_action_round_trips() {
        let x = sample_transform();
        let m = Motion::new(Vector3::new(1.0, 2.0, -3.0), Vector3::new(-0.5, 0.25, 2.0));
        let back = x.act_inv_motion(&x.act_motion(&m));
        assert!((back.linear - m.linear).norm() < 1e-14);
        assert!((back.angular - m.angular).norm() < 1e-14);
    }

    #[test]
    fn power_is_frame_invariant_and_inertia_transform_is_consistent() {
        let x = sample_transform();
        let y = Inertia::from_com(
            2.0,
            Vector3::new(0.1, -0.2, 0.3),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.5),
        );
        let v = Motion::new(Vector3::new(0.3, -1.0, 0.2), Vector3::new(1.0, 0.5, -0.7));
        // I_a (X v) = X* (I_b v)
        let lhs = x.act_inertia(&y).mul_motion(&x.act_motion(&v));
        let rhs = x.act_force(&y.mul_motion(&v));
        assert!((lhs.linear - rhs.linear).norm() < 1e-13);
        assert!((lhs.angular - rhs.angular).norm() < 1e-13);
        let art = x
            .act_articulated(&ArticulatedInertia::from_rigid(&y))
            .mul_motion(&x.act_motion(&v));
        assert!((art.linear - rhs.linear).norm() < 1e-13);
        assert!((art.angular - rhs.angular).norm() < 1e-13);
        // Kinetic energy is frame invariant.
        let e_b = v.dot(&y.mul_motion(&v));
        let e_a = x.act_motion(&v).dot(&lhs);
        assert!((e_a - e_b).abs() < 1e-13);
    }

    use proptest::prelude::*;

    fn v3() -> impl Strategy<Value = Vector3<Real>> {
        (-2.0..2.0, -2.0..2.0, -2.0..2.0).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }

    fn transform() -> impl Strategy<Value = Transform> {
        (v3(), v3()).prop_map(|(rpy, p)| Transform::new(rpy_to_matrix(rpy.x, rpy.y, rpy.z), p))
    }

    fn inertia() -> impl Strategy<Value = Inertia> {
        (0.1..5.0, v3(), v3(), v3()).prop_map(|(m, c, d, rpy)| {
            let r = rpy_to_matrix(rpy.x, rpy.y, rpy.z);
            let principal = Matrix3::from_diagonal(&d.map(|x| 0.01 + x.abs()));
            Inertia::from_com(m, c * 0.1, r * principal * r.transpose())
        })
    }

    fn close(a: &Vector3<Real>, b: &Vector3<Real>) -> bool {
        (a - b).norm() <= 1e-12 * (1.0 + b.norm())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        #[test]
        fn actions_are_consistent(x in transform(), y in transform(), lin in v3(), ang in v3(), fl in v3(), fa in v3(), i in inertia()) {
            let m = Motion::new(lin, ang);
            let f = Force { linear: fl, angular: fa };
            // Inverse and composition.
            let back = x.act_inv_motion(&x.act_motion(&m));
            prop_assert!(close(&back.linear, &m.linear) && close(&back.angular, &m.angular));
            let two = x.compose(&y).act_motion(&m);
            let seq = x.act_motion(&y.act_motion(&m));
            prop_assert!(close(&two.linear, &seq.linear) && close(&two.angular, &seq.angular));
            let xi = x.inverse().act_motion(&m);
            let xinv = x.act_inv_motion(&m);
            prop_assert!(close(&xi.linear, &xinv.linear) && close(&xi.angular, &xinv.angular));
            // Power is frame invariant: (X v)·(X* f) = v·f.
            prop_assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() <= 1e-11 * (1.0 + m.dot(&f).abs()));
            // Duality of the cross products: (v × m)·f = −m·(v ×* f).
            let v = Motion::new(fl, lin);
            prop_assert!((v.cross_motion(&m).dot(&f) + m.dot(&v.cross_force(&f))).abs() <= 1e-11);
            // Rigid and articulated inertia transforms agree: (X I) (X v) = X* (I v).
            let lhs = x.act_inertia(&i).mul_motion(&x.act_motion(&m));
            let art = x.act_articulated(&ArticulatedInertia::from_rigid(&i)).mul_motion(&x.act_motion(&m));
            let rhs = x.act_force(&i.mul_motion(&m));
            prop_assert!(close(&lhs.linear, &rhs.linear) && close(&lhs.angular, &rhs.angular));
            prop_assert!(close(&art.linear, &rhs.linear) && close(&art.angular, &rhs.angular));
            // CoM form round trip.
            let again = Inertia::from_com(i.mass, i.com(), i.inertia_com());
            prop_assert!((again.inertia_origin - i.inertia_origin).norm() <= 1e-12);
        }

        #[test]
        fn axis_angle_is_a_rotation_about_the_axis(axis in v3(), angle in -4.0..4.0f64) {
            prop_assume!(axis.norm() > 1e-3);
            let a = axis.normalize();
            let r = axis_angle(&a, angle);
            prop_assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-14);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
            prop_assert!(close(&(r * a), &a));
            prop_assert!(((r.trace() - 1.0) / 2.0 - angle.cos()).abs() < 1e-14);
        }
    }

    #[test]
    fn axis_angle_matches_rpy_about_z() {
        let r1 = axis_angle(&Vector3::z(), 0.4);
        let r2 = rpy_to_matrix(0.0, 0.0, 0.4);
        assert!((r1 - r2).norm() < 1e-15);
    }
}
