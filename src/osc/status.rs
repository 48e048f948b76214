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
    /// clarabel ended without a solution, for this reason.
    Solver(SolverFailure),
    /// The solution gave a NaN or infinite torque.
    NonFiniteTorque,
    /// A stage method ([`Osc::assemble_qp`](super::Osc::assemble_qp),
    /// [`Osc::solve_qp`](super::Osc::solve_qp)) was called without its previous stage.
    StageOrder,
}

/// Why clarabel ended without a (possibly reduced-accuracy) solution: clarabel's status
/// without its two solved cases, in the crate's own type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverFailure {
    /// The constraints admit no q̈ (certificate found).
    PrimalInfeasible,
    /// The cost is unbounded below (cannot happen with P positive definite).
    DualInfeasible,
    /// Infeasible to reduced accuracy.
    AlmostPrimalInfeasible,
    /// Unbounded to reduced accuracy.
    AlmostDualInfeasible,
    /// The iteration limit [`SolverConfig::max_iter`](super::SolverConfig::max_iter) was hit.
    MaxIterations,
    /// clarabel's time limit was hit.
    MaxTime,
    /// A numerical error (factorization failure) inside clarabel.
    NumericalError,
    /// clarabel stopped making progress.
    InsufficientProgress,
    /// The problem could not be handed to clarabel, or clarabel returned no status.
    Unsolved,
}

impl SolverFailure {
    /// The failure for a clarabel status (`None` for `Solved` / `AlmostSolved`).
    pub(crate) fn from_clarabel(status: SolverStatus) -> Option<Self> {
        Some(match status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => return None,
            SolverStatus::PrimalInfeasible => Self::PrimalInfeasible,
            SolverStatus::DualInfeasible => Self::DualInfeasible,
            SolverStatus::AlmostPrimalInfeasible => Self::AlmostPrimalInfeasible,
            SolverStatus::AlmostDualInfeasible => Self::AlmostDualInfeasible,
            SolverStatus::MaxIterations => Self::MaxIterations,
            SolverStatus::MaxTime => Self::MaxTime,
            SolverStatus::NumericalError => Self::NumericalError,
            SolverStatus::InsufficientProgress => Self::InsufficientProgress,
            SolverStatus::Unsolved | SolverStatus::CallbackTerminated => Self::Unsolved,
        })
    }
}

/// Which way the last update's QP was solved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QpPath {
    /// No QP was solved (fallback before the solve, or no update yet).
    #[default]
    NotSolved,
    /// Fast path: the equality-free optimum `q̈ = −P⁻¹ c` satisfied every row (verified); no
    /// constraint is active and clarabel was not called.
    Unconstrained,
    /// The warm active-set step found the optimum with [`OscReport::active_rows`] active rows
    /// (KKT verified); clarabel was not called.
    ActiveSet,
    /// clarabel solved the QP.
    Clarabel,
}

/// Figures of the last update (for logging outside the cycle and for the benches).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OscReport {
    /// clarabel iterations (0 when clarabel was not called).
    pub iterations: u32,
    /// How the QP was solved.
    pub path: QpPath,
    /// Rows active at the solution (working set of the active-set step, or rows with
    /// clarabel's dual `z > s`).
    pub active_rows: usize,
    /// Working-set changes of the active-set step (also counted when it then missed).
    pub active_set_corrections: u32,
    /// Collision pairs that got a constraint row this cycle.
    pub collision_rows: usize,
    /// Smallest pair distance seen this cycle [m] (∞ if none within the influence distance).
    pub min_distance: Real,
    /// Duration of the whole update [µs].
    pub calculation_time_us: Real,
}
