//! Per-cycle outcomes: [`OscStatus`], [`FallbackReason`], the [`OscReport`] and [`JointState`].

use clarabel::solver::SolverStatus;
use nalgebra::DVector;

use crate::math::Real;
use crate::model::DynamicsError;

/// Joint positions and velocities of the robot (the plant's output, the controller's input).
#[derive(Clone, Debug, PartialEq)]
pub struct JointState {
    /// Joint positions [rad], one per joint.
    pub q: DVector<Real>,
    /// Joint velocities [rad/s], one per joint.
    pub v: DVector<Real>,
}

impl JointState {
    /// A state at `q` [rad] with zero velocity.
    pub fn at_rest(q: &[Real]) -> Self {
        Self {
            q: DVector::from_column_slice(q),
            v: DVector::zeros(q.len()),
        }
    }
}

/// What one [`Osc::update`](super::Osc::update) did. `Copy`; the loop must look at it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OscStatus {
    /// The QP was solved to full accuracy; the torques are its solution.
    Solved,
    /// clarabel returned `AlmostSolved` (reduced accuracy); the torques are its solution.
    AlmostSolved,
    /// The torques are the fallback `τ = g(q) − D q̇` clamped to the torque limits.
    Fallback(FallbackReason),
}

impl OscStatus {
    /// True when the torques come from the QP.
    pub fn is_solved(&self) -> bool {
        matches!(self, OscStatus::Solved | OscStatus::AlmostSolved)
    }
}

/// Why the fallback torque was output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FallbackReason {
    /// A field of the reference is NaN or infinite.
    NonFiniteReference,
    /// q or q̇ has a NaN or infinite entry (τ = 0 if q is not finite, g(q) if only q̇ is not).
    NonFiniteState,
    /// q, q̇ or the torque buffer has the wrong length (τ buffer left untouched if it is the
    /// torque buffer; zeros otherwise).
    DimensionMismatch,
    /// The model update failed.
    Model(DynamicsError),
    /// clarabel ended with this status (infeasible, iteration limit, numerical error, …).
    Solver(SolverStatus),
    /// The solution gave a NaN or infinite torque.
    NonFiniteTorque,
    /// A stage method ([`Osc::assemble_qp`](super::Osc::assemble_qp),
    /// [`Osc::solve_qp`](super::Osc::solve_qp)) was called without its previous stage.
    StageOrder,
}

/// Figures of the last update (for logging outside the cycle and for the benches).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OscReport {
    /// clarabel iterations.
    pub iterations: u32,
    /// Collision pairs that got a constraint row this cycle.
    pub collision_rows: usize,
    /// Smallest pair distance seen this cycle [m] (∞ if none within the influence distance).
    pub min_distance: Real,
    /// Duration of the whole update [µs].
    pub calculation_time_us: Real,
}
