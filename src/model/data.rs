//! [`Data`]: every buffer the algorithms use, sized once at [`Data::new`].

use nalgebra::{DMatrix, DVector, Matrix6xX};

use super::spatial::{ArticulatedInertia, Force, Inertia, Motion, Transform};
use super::tree::Model;
use crate::math::Real;

/// Work and result buffers for one [`Model`]. Create once (allocates), reuse every cycle: no
/// algorithm allocates. Results are read through the accessors (or returned by the algorithms).
///
/// Frames of the per-body quantities: placements are body → base; velocities and accelerations
/// are spatial motions of body `i` expressed in body frame `i` (LOCAL).
#[derive(Clone, Debug)]
pub struct Data {
    pub(crate) nv: usize,
    /// Parent body → body `i` at the current q.
    pub(crate) li_mi: Vec<Transform>,
    /// Base → body `i`.
    pub(crate) o_mi: Vec<Transform>,
    /// Body velocity (local).
    pub(crate) v: Vec<Motion>,
    /// Body acceleration (local): RNEA includes the gravity offset, FK does not.
    pub(crate) a: Vec<Motion>,
    /// Gravity-free body acceleration from the last kinematics pass with accelerations (local).
    pub(crate) a_kin: Vec<Motion>,
    /// Body forces (local).
    pub(crate) f: Vec<Force>,
    /// Gravity-only body forces (local), used by `compute_all_terms`.
    pub(crate) f_g: Vec<Force>,
    /// Composite rigid-body inertias (CRBA, trees), body `i`'s own frame.
    pub(crate) ycrb: Vec<Inertia>,
    /// Joint unit motions `S_i` in the base frame (CRBA).
    pub(crate) s_world: Vec<Motion>,
    /// Articulated inertias (local).
    pub(crate) ia: Vec<ArticulatedInertia>,
    /// Articulated bias forces (local).
    pub(crate) pa: Vec<Force>,
    /// ABA: U = IA·S.
    pub(crate) u: Vec<Force>,
    /// ABA: 1/D.
    pub(crate) d_inv: Vec<Real>,
    /// ABA: u = τ − Sᵀ pA.
    pub(crate) u_scalar: Vec<Real>,
    /// ABA: velocity-product acceleration c = v × S q̇.
    pub(crate) c: Vec<Motion>,
    pub(crate) m: DMatrix<Real>,
    pub(crate) chol: DMatrix<Real>,
    pub(crate) chol_valid: bool,
    pub(crate) minv: DMatrix<Real>,
    pub(crate) tau: DVector<Real>,
    pub(crate) nle: DVector<Real>,
    pub(crate) g: DVector<Real>,
    pub(crate) ddq: DVector<Real>,
    pub(crate) jacobian: Matrix6xX<Real>,
}

impl Data {
    /// Allocates all buffers for `model`.
    pub fn new(model: &Model) -> Data {
        let n = model.nv();
        Data {
            nv: n,
            li_mi: vec![Transform::identity(); n],
            o_mi: vec![Transform::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            a_kin: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            f_g: vec![Force::zero(); n],
            ycrb: vec![Inertia::zero(); n],
            s_world: vec![Motion::zero(); n],
            ia: vec![ArticulatedInertia::default(); n],
            pa: vec![Force::zero(); n],
            u: vec![Force::zero(); n],
            d_inv: vec![0.0; n],
            u_scalar: vec![0.0; n],
            c: vec![Motion::zero(); n],
            m: DMatrix::zeros(n, n),
            chol: DMatrix::zeros(n, n),
            chol_valid: false,
            minv: DMatrix::zeros(n, n),
            tau: DVector::zeros(n),
            nle: DVector::zeros(n),
            g: DVector::zeros(n),
            ddq: DVector::zeros(n),
            jacobian: Matrix6xX::zeros(n),
        }
    }

    /// Number of degrees of freedom these buffers are sized for.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// Placement of body `i` in the base frame (after any kinematics pass).
    pub fn body_placement(&self, i: usize) -> &Transform {
        &self.o_mi[i]
    }

    /// Spatial velocity of body `i`, local frame (after a pass with velocities).
    pub fn body_velocity(&self, i: usize) -> &Motion {
        &self.v[i]
    }

    /// Gravity-free spatial acceleration of body `i`, local frame (after
    /// [`forward_kinematics_acceleration`](super::forward_kinematics_acceleration) or
    /// [`compute_all_terms`](super::compute_all_terms)).
    pub fn body_acceleration(&self, i: usize) -> &Motion {
        &self.a_kin[i]
    }

    /// Joint-space mass matrix M(q), nv×nv, symmetric (after [`crba`](super::crba) or
    /// [`compute_all_terms`](super::compute_all_terms)).
    pub fn mass_matrix(&self) -> &DMatrix<Real> {
        &self.m
    }

    /// M⁻¹ (after [`mass_matrix_inverse`](super::mass_matrix_inverse)).
    pub fn mass_matrix_inv(&self) -> &DMatrix<Real> {
        &self.minv
    }

    /// Lower Cholesky factor L of M = L Lᵀ (after [`mass_matrix_factorize`](super::mass_matrix_factorize)).
    pub fn mass_matrix_cholesky(&self) -> &DMatrix<Real> {
        &self.chol
    }

    /// τ from the last [`rnea`](super::rnea) [N·m or N].
    pub fn tau(&self) -> &DVector<Real> {
        &self.tau
    }

    /// Nonlinear effects h(q, q̇) = C(q, q̇) q̇ + g(q) [N·m or N].
    pub fn nle(&self) -> &DVector<Real> {
        &self.nle
    }

    /// Generalized gravity g(q) [N·m or N].
    pub fn gravity_torque(&self) -> &DVector<Real> {
        &self.g
    }

    /// q̈ from the last [`aba`](super::aba) [rad/s² or m/s²].
    pub fn ddq(&self) -> &DVector<Real> {
        &self.ddq
    }

    /// Frame Jacobian from the last [`compute_frame_jacobian`](super::compute_frame_jacobian), 6×nv.
    pub fn jacobian(&self) -> &Matrix6xX<Real> {
        &self.jacobian
    }
}
