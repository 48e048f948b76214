//! [`Osc`]: construction (sizes everything once) and the per-cycle [`Osc::update`].

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector, Matrix6xX, UnitQuaternion, Vector3, Vector6};

use super::active_set::ActiveSet;
use super::config::{OscConfig, OscError, QpMethod, non_negative, per_joint, positive};
use super::status::{FallbackReason, JointState, OscReport, OscStatus, QpPath, SolverFailure};
use super::workspace::Workspace;
use crate::limits::collision::{CollisionModel, Proximity};
use crate::math::Real;
use crate::model::{
    Data, FrameId, Model, ReferenceFrame, compute_all_terms, frame_classical_acceleration,
    frame_jacobian, frame_placement, frame_velocity, generalized_gravity,
};
use crate::otg::CartesianReference;

/// Per-joint limits as used by the q̈ bounds (margins applied).
#[derive(Clone, Debug)]
struct JointBounds {
    lower: Vec<Real>,
    upper: Vec<Real>,
    velocity: Vec<Real>,
    braking: Vec<Real>,
    acceleration: Vec<Real>,
    horizon: Real,
}

/// Collision dampers: the geometry and the damper parameters.
#[derive(Clone, Debug)]
struct Dampers {
    model: CollisionModel,
    proximities: Vec<Proximity>,
    safety: Real,
    influence: Real,
    damping: Real,
    horizon: Real,
}

/// Which stages of the current cycle are done.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    Empty,
    Model,
    Assembled,
}

/// Row layout of the constraint matrix `A q̈ ≤ b` (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QpLayout {
    /// Number of decision variables (= nv).
    pub variables: usize,
    /// First row of the torque upper bounds (`M q̈ ≤ τ_max − h`), nv rows.
    pub torque_upper: usize,
    /// First row of the torque lower bounds (`−M q̈ ≤ τ_max + h`), nv rows.
    pub torque_lower: usize,
    /// First row of the joint upper q̈ bounds, nv rows.
    pub acceleration_upper: usize,
    /// First row of the joint lower q̈ bounds, nv rows.
    pub acceleration_lower: usize,
    /// First workspace row, one per half-space.
    pub workspace: usize,
    /// First collision row, one per reserved pair.
    pub collision: usize,
    /// Total number of rows.
    pub rows: usize,
}

/// A view of the QP solved in the last [`Osc::update`], dense, in clarabel's form
/// `min ½ xᵀ P x + cᵀ x  s.t.  A x + s = b, s ≥ 0` with `x = q̈`.
#[derive(Clone, Copy, Debug)]
pub struct QpView<'a> {
    /// Row layout.
    pub layout: QpLayout,
    /// Cost Hessian P (full symmetric), nv×nv.
    pub p: &'a DMatrix<Real>,
    /// Cost gradient c, nv.
    pub c: &'a [Real],
    /// Constraint matrix A, rows×nv.
    pub a: &'a DMatrix<Real>,
    /// Constraint bounds b, rows.
    pub b: &'a [Real],
    /// Primal solution x = q̈ [rad/s²].
    pub x: &'a [Real],
    /// Slacks s ≥ 0.
    pub s: &'a [Real],
    /// Duals z ≥ 0.
    pub z: &'a [Real],
}

/// The operational-space QP controller. Build once with [`Osc::new`], call [`Osc::update`]
/// every control cycle.
pub struct Osc {
    model: Model,
    data: Data,
    tool: FrameId,
    n: usize,
    config: OscConfig,
    posture: Vec<Real>,
    tau_max: Vec<Real>,
    damping: Vec<Real>,
    joints: JointBounds,
    workspace: Option<Workspace>,
    dampers: Option<Dampers>,
    layout: QpLayout,
    // Per-cycle buffers.
    jac: Matrix6xX<Real>,
    point_row: DVector<Real>,
    task: Vector6<Real>,
    drift: Vector6<Real>,
    p: DMatrix<Real>,
    c: Vec<Real>,
    a: DMatrix<Real>,
    b: Vec<Real>,
    p_nz: Vec<Real>,
    a_nz: Vec<Real>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
    solver: DefaultSolver<Real>,
    active_set: ActiveSet,
    /// Rows active at the last solution (the next cycle's working-set guess), at most nv.
    warm: Vec<usize>,
    /// The last solution: q̈, slacks `b − A q̈`, duals (whichever path produced it).
    x: Vec<Real>,
    s: Vec<Real>,
    z: Vec<Real>,
    report: OscReport,
    stage: Stage,
}

impl std::fmt::Debug for Osc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Osc")
            .field("tool", &self.tool)
            .field("layout", &self.layout)
            .field("report", &self.report)
            .finish_non_exhaustive()
    }
}

/// Upper-triangle CSC pattern of a dense n×n matrix: (colptr, rowval).
fn upper_pattern(n: usize) -> (Vec<usize>, Vec<usize>) {
    let mut colptr = vec![0];
    let mut rowval = Vec::new();
    for j in 0..n {
        rowval.extend(0..=j);
        colptr.push(rowval.len());
    }
    (colptr, rowval)
}

/// Pattern of A: the torque blocks and the task rows dense, the q̈ bounds diagonal.
fn constraint_pattern(l: &QpLayout) -> (Vec<usize>, Vec<usize>) {
    let n = l.variables;
    let mut colptr = vec![0];
    let mut rowval = Vec::new();
    for j in 0..n {
        rowval.extend(l.torque_upper..l.torque_upper + n);
        rowval.extend(l.torque_lower..l.torque_lower + n);
        rowval.push(l.acceleration_upper + j);
        rowval.push(l.acceleration_lower + j);
        rowval.extend(l.workspace..l.rows);
        colptr.push(rowval.len());
    }
    (colptr, rowval)
}

fn scatter(dense: &DMatrix<Real>, colptr: &[usize], rowval: &[usize], nz: &mut [Real]) {
    for j in 0..colptr.len() - 1 {
        for k in colptr[j]..colptr[j + 1] {
            nz[k] = dense[(rowval[k], j)];
        }
    }
}

fn scatter_upper(dense: &DMatrix<Real>, nz: &mut [Real]) {
    let mut k = 0;
    for j in 0..dense.ncols() {
        for i in 0..=j {
            nz[k] = dense[(i, j)];
            k += 1;
        }
    }
}

/// Orientation error `log(R_ref Rᵀ)` as a rotation vector in the base frame [rad].
pub fn orientation_error(
    reference: &UnitQuaternion<Real>,
    current: &nalgebra::Matrix3<Real>,
) -> Vector3<Real> {
    let r =
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*current));
    (reference * r.inverse()).scaled_axis()
}

fn reference_is_finite(r: &CartesianReference) -> bool {
    let q = r.pose.rotation.quaternion();
    r.time.is_finite()
        && r.pose.translation.vector.iter().all(|x| x.is_finite())
        && q.coords.iter().all(|x| x.is_finite())
        && r.linear_velocity.iter().all(|x| x.is_finite())
        && r.angular_velocity.iter().all(|x| x.is_finite())
        && r.linear_acceleration.iter().all(|x| x.is_finite())
        && r.angular_acceleration.iter().all(|x| x.is_finite())
}

/// The acceleration bound toward a boundary at distance `d` [m or rad] for the velocity `v`
/// toward it, deceleration `a`, horizon `T`: inside (`d ≥ 0`) `(√(2 a d) − v)/T`, so that the
/// velocity stays under the braking curve; beyond it (`d < 0`) the curve points back,
/// `(−√(2 a |d|) − v)/T`, but asks for at most `a` more than stopping within `T`
/// (`−v/T − a`), so that a state far outside does not make the QP infeasible.
#[inline]
fn braking_bound(d: Real, v: Real, a: Real, horizon: Real) -> Real {
    if d >= 0.0 {
        ((2.0 * a * d).sqrt() - v) / horizon
    } else {
        ((-(2.0 * a * -d).sqrt() - v) / horizon).max(-v / horizon - a)
    }
}

impl Osc {
    /// Validates `config` against `model` and sizes everything: model buffers, the QP's sparsity
    /// pattern, clarabel's solver. Set-up time (allocates).
    pub fn new(model: &Model, config: OscConfig) -> Result<Self, OscError> {
        let n = model.nv();
        let tool = model
            .frame_id(&config.tool_frame)
            .map_err(OscError::ToolFrame)?;
        positive("period", config.period)?;
        let g = &config.gains;
        positive("gains.position_stiffness", g.position_stiffness)?;
        positive("gains.position_damping", g.position_damping)?;
        positive("gains.orientation_stiffness", g.orientation_stiffness)?;
        positive("gains.orientation_damping", g.orientation_damping)?;
        let w = &config.weights;
        positive("weights.position", w.position)?;
        positive("weights.orientation", w.orientation)?;
        non_negative("weights.posture", w.posture)?;
        positive("weights.regularization", w.regularization)?;
        non_negative("posture.stiffness", config.posture.stiffness)?;
        non_negative("posture.damping", config.posture.damping)?;
        let posture = if config.posture.posture.is_empty() {
            vec![0.0; n]
        } else if config.posture.posture.len() != n {
            return Err(OscError::WrongLength {
                field: "posture.posture",
                expected: n,
                got: config.posture.posture.len(),
            });
        } else if let Some((joint, &value)) = config
            .posture
            .posture
            .iter()
            .enumerate()
            .find(|(_, x)| !x.is_finite())
        {
            return Err(OscError::InvalidJointValue {
                field: "posture.posture",
                joint,
                value,
                reason: "must be finite",
            });
        } else {
            config.posture.posture.clone()
        };
        let limits = model.joint_limits();
        let tau_max = per_joint(
            "torque_limits",
            &config.torque_limits,
            n,
            |i| limits[i].effort,
            true,
        )?;
        let damping = per_joint(
            "fallback_damping",
            &config.fallback_damping,
            n,
            |_| 5.0,
            false,
        )?;
        let jl = &config.joint_limits;
        non_negative("joint_limits.position_margin", jl.position_margin)?;
        positive("joint_limits.horizon", jl.horizon)?;
        let braking = per_joint(
            "joint_limits.braking_acceleration",
            &jl.braking_acceleration,
            n,
            |_| 5.0,
            true,
        )?;
        let acceleration = per_joint(
            "joint_limits.max_acceleration",
            &jl.max_acceleration,
            n,
            |_| 50.0,
            true,
        )?;
        let mut lower = Vec::with_capacity(n);
        let mut upper = Vec::with_capacity(n);
        for (i, l) in limits.iter().enumerate() {
            let (lo, hi) = (l.lower + jl.position_margin, l.upper - jl.position_margin);
            if lo >= hi {
                return Err(OscError::InvalidJointValue {
                    field: "joint_limits.position_margin",
                    joint: i,
                    value: jl.position_margin,
                    reason: "leaves an empty position range for this joint",
                });
            }
            lower.push(lo);
            upper.push(hi);
        }
        let joints = JointBounds {
            lower,
            upper,
            velocity: limits.iter().map(|l| l.velocity).collect(),
            braking,
            acceleration,
            horizon: jl.horizon,
        };
        let workspace = config
            .workspace
            .as_ref()
            .map(Workspace::validated)
            .transpose()?;
        let cc = &config.collision;
        let cm = CollisionModel::new(model, cc)?;
        let dampers = if cm.pairs().is_empty() || cc.max_constraints == 0 {
            None
        } else {
            Some(Dampers {
                model: cm,
                proximities: vec![Proximity::default(); cc.max_constraints],
                safety: cc.safety_distance,
                influence: cc.influence_distance,
                damping: cc.damping,
                horizon: cc.horizon,
            })
        };
        let nw = workspace.as_ref().map_or(0, |w| w.half_spaces.len());
        let nc = dampers.as_ref().map_or(0, |d| d.proximities.len());
        let layout = QpLayout {
            variables: n,
            torque_upper: 0,
            torque_lower: n,
            acceleration_upper: 2 * n,
            acceleration_lower: 3 * n,
            workspace: 4 * n,
            collision: 4 * n + nw,
            rows: 4 * n + nw + nc,
        };
        // The initial problem: identity Hessian, the fixed pattern with placeholder values
        // (structural zeros are kept: `input_sparse_dropzeros` is off).
        let (p_colptr, p_rowval) = upper_pattern(n);
        let mut p_nz = vec![0.0; p_rowval.len()];
        let mut eye = DMatrix::zeros(n, n);
        eye.fill_with_identity();
        scatter_upper(&eye, &mut p_nz);
        let (a_colptr, a_rowval) = constraint_pattern(&layout);
        let mut a0 = DMatrix::zeros(layout.rows, n);
        for j in 0..n {
            a0[(layout.torque_upper + j, j)] = 1.0;
            a0[(layout.torque_lower + j, j)] = -1.0;
            a0[(layout.acceleration_upper + j, j)] = 1.0;
            a0[(layout.acceleration_lower + j, j)] = -1.0;
        }
        let mut a_nz = vec![0.0; a_rowval.len()];
        scatter(&a0, &a_colptr, &a_rowval, &mut a_nz);
        let p_csc = CscMatrix::new(n, n, p_colptr, p_rowval, p_nz.clone());
        let a_csc = CscMatrix::new(
            layout.rows,
            n,
            a_colptr.clone(),
            a_rowval.clone(),
            a_nz.clone(),
        );
        let s = &config.solver;
        if s.max_iter == 0 {
            return Err(OscError::InvalidParameter {
                field: "solver.max_iter",
                value: 0.0,
                reason: "must be ≥ 1",
            });
        }
        positive("solver.tolerance", s.tolerance)?;
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .equilibrate_enable(s.equilibrate)
            .iterative_refinement_enable(s.iterative_refinement)
            .max_iter(s.max_iter)
            .tol_gap_abs(s.tolerance)
            .tol_gap_rel(s.tolerance)
            .tol_feas(s.tolerance)
            .tol_ktratio(s.tolerance.sqrt().min(1e-4))
            .build()
            .map_err(|_| OscError::InvalidParameter {
                field: "solver",
                value: s.tolerance,
                reason: "settings rejected by clarabel",
            })?;
        let b0 = vec![1.0; layout.rows];
        let c0 = vec![0.0; n];
        let solver = DefaultSolver::new(
            &p_csc,
            &c0,
            &a_csc,
            &b0,
            &[SupportedConeT::NonnegativeConeT(layout.rows)],
            settings,
        )
        .map_err(OscError::Solver)?;
        Ok(Self {
            model: model.clone(),
            data: Data::new(model),
            tool,
            n,
            posture,
            tau_max,
            damping,
            joints,
            workspace,
            dampers,
            layout,
            jac: Matrix6xX::zeros(n),
            point_row: DVector::zeros(n),
            task: Vector6::zeros(),
            drift: Vector6::zeros(),
            p: DMatrix::zeros(n, n),
            c: c0,
            a: a0,
            b: b0,
            p_nz,
            a_nz,
            a_colptr,
            a_rowval,
            solver,
            active_set: ActiveSet::new(n, layout.rows),
            warm: Vec::with_capacity(n),
            x: vec![0.0; n],
            s: vec![0.0; layout.rows],
            z: vec![0.0; layout.rows],
            report: OscReport::default(),
            stage: Stage::Empty,
            config,
        })
    }
}

impl Osc {
    /// One control cycle: model update, task acceleration, QP assembly in place, clarabel
    /// solve, torques `τ = M q̈ + h` written into `torques` [N·m] (length nv).
    ///
    /// Never writes a NaN: on any failure `torques` holds the fallback torque and the status
    /// says why. Hot path: the controller's own work does not allocate, lock, log or format
    /// (see `tests/osc_alloc.rs` for clarabel's `solve`).
    pub fn update(
        &mut self,
        reference: &CartesianReference,
        state: &JointState,
        torques: &mut [Real],
    ) -> OscStatus {
        let start = Instant::now();
        let status = self.cycle(reference, state, torques);
        self.report.calculation_time_us = start.elapsed().as_secs_f64() * 1e6;
        status
    }

    /// Figures of the last update.
    pub fn report(&self) -> &OscReport {
        &self.report
    }

    /// The QP of the last update (dense copies of P, c, A, b) and its solution, from whichever
    /// path solved it ([`OscReport::path`]): on the active-set paths `s = max(b − A q̈, 0)` and
    /// `z` the verified multipliers (zero off the active rows).
    pub fn qp(&self) -> QpView<'_> {
        QpView {
            layout: self.layout,
            p: &self.p,
            c: &self.c,
            a: &self.a,
            b: &self.b,
            x: &self.x,
            s: &self.s,
            z: &self.z,
        }
    }

    /// The model the controller was built with.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The validated configuration.
    pub fn config(&self) -> &OscConfig {
        &self.config
    }

    /// The torque limits in use [N·m].
    pub fn torque_limits(&self) -> &[Real] {
        &self.tau_max
    }

    /// The controlled frame.
    pub fn tool_frame(&self) -> FrameId {
        self.tool
    }

    /// The collision model, if any pair is checked.
    pub fn collision_model(&self) -> Option<&CollisionModel> {
        self.dampers.as_ref().map(|d| &d.model)
    }

    /// The fallback torque `τ = clamp(g(q) − D q̇, ±τ_max)` into `torques` (zeros when q is not
    /// finite; g(q) alone when only q̇ is not). Hot path: no allocation.
    pub fn fallback_torque(&mut self, state: &JointState, torques: &mut [Real]) {
        let n = self.n;
        if torques.len() != n {
            return;
        }
        torques.fill(0.0);
        if state.q.len() != n || !state.q.iter().all(|x| x.is_finite()) {
            return;
        }
        let Ok(g) = generalized_gravity(&self.model, &mut self.data, state.q.as_slice()) else {
            return;
        };
        let v_ok = state.v.len() == n && state.v.iter().all(|x| x.is_finite());
        for i in 0..n {
            let d = if v_ok {
                self.damping[i] * state.v[i]
            } else {
                0.0
            };
            let t = g[i] - d;
            torques[i] = if t.is_finite() {
                t.clamp(-self.tau_max[i], self.tau_max[i])
            } else {
                0.0
            };
        }
    }

    fn fail(
        &mut self,
        reason: FallbackReason,
        state: &JointState,
        torques: &mut [Real],
    ) -> OscStatus {
        self.fallback_torque(state, torques);
        OscStatus::Fallback(reason)
    }

    fn cycle(
        &mut self,
        reference: &CartesianReference,
        state: &JointState,
        torques: &mut [Real],
    ) -> OscStatus {
        if torques.len() != self.n {
            return OscStatus::Fallback(FallbackReason::DimensionMismatch);
        }
        if let Err(reason) = self
            .update_model(reference, state)
            .and_then(|()| self.assemble_qp(reference, state))
        {
            return self.fail(reason, state, torques);
        }
        self.solve_qp(state, torques)
    }

    /// Stage 1 of [`Osc::update`] (public for the benches and tests): input checks, then the
    /// model update (FK, M, h, g, drift, tool Jacobian). Hot path: no allocation.
    pub fn update_model(
        &mut self,
        reference: &CartesianReference,
        state: &JointState,
    ) -> Result<(), FallbackReason> {
        let n = self.n;
        self.stage = Stage::Empty;
        self.report.iterations = 0;
        self.report.path = QpPath::NotSolved;
        self.report.active_rows = 0;
        self.report.active_set_corrections = 0;
        self.report.collision_rows = 0;
        self.report.min_distance = Real::INFINITY;
        if state.q.len() != n || state.v.len() != n {
            return Err(FallbackReason::DimensionMismatch);
        }
        if !(state.q.iter().all(|x| x.is_finite()) && state.v.iter().all(|x| x.is_finite())) {
            return Err(FallbackReason::NonFiniteState);
        }
        if !reference_is_finite(reference) {
            return Err(FallbackReason::NonFiniteReference);
        }
        let (q, v) = (state.q.as_slice(), state.v.as_slice());
        compute_all_terms(&self.model, &mut self.data, q, v).map_err(FallbackReason::Model)?;
        frame_jacobian(
            &self.model,
            &self.data,
            self.tool,
            ReferenceFrame::LocalWorldAligned,
            &mut self.jac,
        )
        .map_err(FallbackReason::Model)?;
        self.stage = Stage::Model;
        Ok(())
    }

    /// Stage 2 of [`Osc::update`]: task acceleration, cost and constraint assembly into the
    /// dense P, c, A, b (handed to clarabel by [`Osc::solve_qp`] only when clarabel is needed).
    /// Needs a successful [`Osc::update_model`] with the same inputs. Hot path: no allocation.
    pub fn assemble_qp(
        &mut self,
        reference: &CartesianReference,
        state: &JointState,
    ) -> Result<(), FallbackReason> {
        if self.stage != Stage::Model {
            return Err(FallbackReason::StageOrder);
        }
        self.assemble(reference, state.q.as_slice(), state.v.as_slice());
        self.stage = Stage::Assembled;
        Ok(())
    }

    /// Task acceleration, cost and constraints, in place.
    fn assemble(&mut self, reference: &CartesianReference, q: &[Real], v: &[Real]) {
        let n = self.n;
        let (model, data) = (&self.model, &self.data);
        let x = frame_placement(model, data, self.tool);
        let vel = frame_velocity(model, data, self.tool, ReferenceFrame::LocalWorldAligned);
        let acc = frame_classical_acceleration(model, data, self.tool);
        self.drift.fixed_rows_mut::<3>(0).copy_from(&acc.linear);
        self.drift.fixed_rows_mut::<3>(3).copy_from(&acc.angular);
        let g = &self.config.gains;
        let e_p = reference.pose.translation.vector - x.translation;
        let e_o = orientation_error(&reference.pose.rotation, &x.rotation);
        let lin = reference.linear_acceleration
            + g.position_damping * (reference.linear_velocity - vel.linear)
            + g.position_stiffness * e_p;
        let ang = reference.angular_acceleration
            + g.orientation_damping * (reference.angular_velocity - vel.angular)
            + g.orientation_stiffness * e_o;
        self.task.fixed_rows_mut::<3>(0).copy_from(&lin);
        self.task.fixed_rows_mut::<3>(3).copy_from(&ang);

        // Cost: P = Jᵀ W J + w_post I + w_reg M,  c = Jᵀ W (J̇q̇ − ẍ*) − w_post q̈_post.
        let w = &self.config.weights;
        let weight = |k: usize| if k < 3 { w.position } else { w.orientation };
        let m = data.mass_matrix();
        let pc = &self.config.posture;
        for j in 0..n {
            for i in 0..=j {
                let mut s = w.regularization * m[(i, j)];
                for k in 0..6 {
                    s += weight(k) * self.jac[(k, i)] * self.jac[(k, j)];
                }
                if i == j {
                    s += w.posture;
                }
                self.p[(i, j)] = s;
                self.p[(j, i)] = s;
            }
            let post = pc.stiffness * (self.posture[j] - q[j]) - pc.damping * v[j];
            let mut s = -w.posture * post;
            for k in 0..6 {
                s += weight(k) * self.jac[(k, j)] * (self.drift[k] - self.task[k]);
            }
            self.c[j] = s;
        }

        // Torque limits: −τ_max ≤ M q̈ + h ≤ τ_max.
        let l = self.layout;
        let h = data.nle();
        for i in 0..n {
            for j in 0..n {
                self.a[(l.torque_upper + i, j)] = m[(i, j)];
                self.a[(l.torque_lower + i, j)] = -m[(i, j)];
            }
            self.b[l.torque_upper + i] = self.tau_max[i] - h[i];
            self.b[l.torque_lower + i] = self.tau_max[i] + h[i];
        }

        // Joint limits as q̈ bounds.
        let jb = &self.joints;
        for i in 0..n {
            let t = jb.horizon;
            let amax = jb.acceleration[i];
            let ub = amax
                .min((jb.velocity[i] - v[i]) / t)
                .min(braking_bound(jb.upper[i] - q[i], v[i], jb.braking[i], t))
                .max(-amax);
            let lb = (-amax)
                .max((-jb.velocity[i] - v[i]) / t)
                .max(-braking_bound(q[i] - jb.lower[i], -v[i], jb.braking[i], t))
                .min(amax);
            let (lb, ub) = if lb > ub {
                let mid = 0.5 * (lb + ub);
                (mid, mid)
            } else {
                (lb, ub)
            };
            self.b[l.acceleration_upper + i] = ub;
            self.b[l.acceleration_lower + i] = -lb;
        }

        // Workspace: n·p̈ ≤ braking bound, p̈ = J_p q̈ + J̇_p q̇.
        if let Some(ws) = &self.workspace {
            for (r, (nrm, off)) in ws.half_spaces.iter().enumerate() {
                let row = l.workspace + r;
                for j in 0..n {
                    self.a[(row, j)] = nrm.x * self.jac[(0, j)]
                        + nrm.y * self.jac[(1, j)]
                        + nrm.z * self.jac[(2, j)];
                }
                let depth = off - nrm.dot(&x.translation);
                self.b[row] = braking_bound(
                    depth,
                    nrm.dot(&vel.linear),
                    ws.braking_acceleration,
                    ws.horizon,
                ) - nrm.dot(&acc.linear);
            }
        }

        // Collision dampers: ḋ + T d̈ ≥ −ξ (d − d_s)/(d_i − d_s).
        if let Some(dm) = &mut self.dampers {
            let count = dm.model.update(&self.data, &mut dm.proximities);
            self.report.collision_rows = count;
            for k in 0..dm.proximities.len() {
                let row = l.collision + k;
                if k >= count {
                    for j in 0..n {
                        self.a[(row, j)] = 0.0;
                    }
                    self.b[row] = 1.0;
                    continue;
                }
                let p = dm.proximities[k];
                self.report.min_distance = self.report.min_distance.min(p.distance);
                self.point_row.fill(0.0);
                let (va, aa) = point_terms(
                    &self.model,
                    &self.data,
                    p.body_a,
                    &p.point_a,
                    &p.normal,
                    1.0,
                    &mut self.point_row,
                );
                let (vb, ab) = point_terms(
                    &self.model,
                    &self.data,
                    p.body_b,
                    &p.point_b,
                    &p.normal,
                    -1.0,
                    &mut self.point_row,
                );
                // ḋ = n·(v_b − v_a); the rows hold n·(J_a − J_b).
                let d_dot = vb - va;
                let bound = dm.damping * (p.distance - dm.safety) / (dm.influence - dm.safety);
                for j in 0..n {
                    self.a[(row, j)] = self.point_row[j];
                }
                self.b[row] = (bound + d_dot) / dm.horizon + (ab - aa);
            }
        }
    }

    /// Stage 3 of [`Osc::update`]: the QP's solution and `τ = M q̈ + h` into `torques` (the
    /// fallback torque on failure). Needs a successful [`Osc::assemble_qp`].
    ///
    /// With [`QpMethod::ActiveSetThenClarabel`] the exact active-set step runs first (the
    /// equality-free optimum, or the previous cycle's active rows as equalities, with bounded
    /// corrections; accepted only on verified KKT conditions, see the module docs); only when
    /// it misses are P, c, A, b written into clarabel (`update_P/q/A/b`) and `solve()` called.
    /// The active-set paths allocate nothing; clarabel's `solve()` makes one allocation and one
    /// free per call (its timer tree, `tests/osc_alloc.rs`).
    pub fn solve_qp(&mut self, state: &JointState, torques: &mut [Real]) -> OscStatus {
        if torques.len() != self.n {
            return OscStatus::Fallback(FallbackReason::DimensionMismatch);
        }
        if self.stage != Stage::Assembled {
            return self.fail(FallbackReason::StageOrder, state, torques);
        }
        self.stage = Stage::Empty;
        let status = match self.solve_active_set() {
            Some(status) => status,
            None => match self.solve_clarabel() {
                Ok(status) => status,
                Err(reason) => return self.fail(reason, state, torques),
            },
        };
        let m = self.data.mass_matrix();
        let h = self.data.nle();
        let mut finite = true;
        for i in 0..self.n {
            let mut t = h[i];
            for j in 0..self.n {
                t += m[(i, j)] * self.x[j];
            }
            finite &= t.is_finite();
            torques[i] = t.clamp(-self.tau_max[i], self.tau_max[i]);
        }
        if !finite {
            self.warm.clear();
            return self.fail(FallbackReason::NonFiniteTorque, state, torques);
        }
        status
    }

    /// The active-set step from the previous cycle's active rows; `None` when it is off or
    /// misses (then clarabel is called).
    fn solve_active_set(&mut self) -> Option<OscStatus> {
        let cfg = self.config.solver;
        if cfg.method != QpMethod::ActiveSetThenClarabel {
            return None;
        }
        let outcome = self.active_set.solve(
            &self.p,
            &self.c,
            &self.a,
            &self.b,
            &self.warm,
            cfg.active_set_corrections,
        );
        self.report.active_set_corrections = self.active_set.corrections();
        if outcome.is_err() {
            return None;
        }
        self.x.copy_from_slice(self.active_set.x());
        self.z.fill(0.0);
        self.warm.clear();
        let (rows, lambda) = self.active_set.active();
        for (&r, &l) in rows.iter().zip(lambda) {
            self.z[r] = l;
            self.warm.push(r);
        }
        for r in 0..self.layout.rows {
            let mut ax = 0.0;
            for j in 0..self.n {
                ax += self.a[(r, j)] * self.x[j];
            }
            self.s[r] = (self.b[r] - ax).max(0.0);
        }
        self.report.active_rows = rows.len();
        self.report.path = if rows.is_empty() {
            QpPath::Unconstrained
        } else {
            QpPath::ActiveSet
        };
        Some(OscStatus::Solved)
    }

    /// P, c, A, b into clarabel in place, `solve()`, the solution copied out and the active
    /// rows (`z > s`) kept as the next cycle's guess.
    fn solve_clarabel(&mut self) -> Result<OscStatus, FallbackReason> {
        self.warm.clear();
        scatter_upper(&self.p, &mut self.p_nz);
        scatter(&self.a, &self.a_colptr, &self.a_rowval, &mut self.a_nz);
        self.solver
            .update_P(&self.p_nz)
            .and_then(|()| self.solver.update_q(&self.c))
            .and_then(|()| self.solver.update_A(&self.a_nz))
            .and_then(|()| self.solver.update_b(&self.b))
            .map_err(|_| FallbackReason::Solver(SolverFailure::Unsolved))?;
        self.solver.solve();
        let sol = &self.solver.solution;
        self.report.iterations = sol.iterations;
        self.report.path = QpPath::Clarabel;
        if let Some(failure) = SolverFailure::from_clarabel(sol.status) {
            return Err(FallbackReason::Solver(failure));
        }
        let status = if sol.status == SolverStatus::Solved {
            OscStatus::Solved
        } else {
            OscStatus::AlmostSolved
        };
        self.x.copy_from_slice(&sol.x);
        self.s.copy_from_slice(&sol.s);
        self.z.copy_from_slice(&sol.z);
        for r in 0..self.layout.rows {
            if self.z[r] > self.s[r] && self.warm.len() < self.n {
                self.warm.push(r);
            }
        }
        self.report.active_rows = self.warm.len();
        Ok(status)
    }
}

/// Adds `sign · nᵀ J_p` (the point Jacobian of `p` on `body`, base frame) into `row` and
/// returns `(n·v_p, n·a_p)`: the normal velocity [m/s] and drift acceleration (q̈ = 0) [m/s²] of
/// the body point at `p`. Zero for the fixed base.
fn point_terms(
    model: &Model,
    data: &Data,
    body: Option<usize>,
    p: &Vector3<Real>,
    normal: &Vector3<Real>,
    sign: Real,
    row: &mut DVector<Real>,
) -> (Real, Real) {
    let Some(b) = body else {
        return (0.0, 0.0);
    };
    let o = data.body_placement(b);
    let r = o.rotation.tr_mul(&(p - o.translation));
    let vl = data.body_velocity(b);
    let al = data.body_acceleration(b);
    let vp = vl.linear + vl.angular.cross(&r);
    let ap = al.linear + al.angular.cross(&r) + vl.angular.cross(&vp);
    let vel = normal.dot(&(o.rotation * vp));
    let acc = normal.dot(&(o.rotation * ap));
    let mut cursor = Some(b);
    while let Some(i) = cursor {
        let body = &model.bodies()[i];
        let oi = data.body_placement(i);
        let w = oi.rotation * body.joint.axis;
        let col = match body.joint.kind {
            crate::model::JointKind::Prismatic => w,
            _ => w.cross(&(p - oi.translation)),
        };
        row[i] += sign * normal.dot(&col);
        cursor = body.parent;
    }
    (vel, acc)
}
