//! Operational-space QP controller (stage: otg → **osc** → plant).
//!
//! ```text
//! Osc::new(&model, OscConfig)                  // validates, sizes the QP pattern and clarabel once
//! every 1 ms: Osc::update(&CartesianReference, &JointState, &mut τ) -> OscStatus
//!   = update_model   (FK, M, h, g, drift J̇q̇, tool Jacobian J)
//!   + assemble_qp    (ẍ*, cost, constraint rows, parry distances; dense P, c, A, b)
//!   + solve_qp       (exact active-set step, clarabel only when it misses;
//!                     τ = M q̈ + h, or the fallback torque)
//! ```
//!
//! # The task acceleration
//!
//! For the tool frame (origin `p` [m], rotation `R`, twist `(ṗ, ω)` [m/s, rad/s], all in the
//! base frame, `J` its 6×n LOCAL_WORLD_ALIGNED Jacobian, `J̇q̇` its drift [m/s², rad/s²]) and the
//! reference `(p_r, R_r, ṗ_r, ω_r, p̈_r, ω̇_r)`:
//!
//! ```text
//! ẍ*_lin = p̈_r + K_d,p (ṗ_r − ṗ) + K_p,p (p_r − p)                  [m/s²]
//! ẍ*_ang = ω̇_r + K_d,o (ω_r − ω) + K_p,o log(R_r Rᵀ)                [rad/s²]
//! ```
//!
//! with `log(R_r Rᵀ)` the rotation vector (axis · angle, angle ≤ π) of the orientation error,
//! base frame, gains [`TaskGains`] [1/s², 1/s].
//!
//! # The QP (decision variables q̈ only: τ = M q̈ + h is eliminated)
//!
//! ```text
//! min over q̈ ∈ Rⁿ [rad/s²]:
//!     ½ ‖J q̈ + J̇q̇ − ẍ*‖²_W                       W = diag(w_p I₃, w_o I₃)   (pose task)
//!   + ½ w_post ‖q̈ − q̈_post‖²,  q̈_post = K_p,q (q_post − q) − K_d,q q̇          (posture)
//!   + ½ w_reg q̈ᵀ M q̈                                                         (regularization)
//! s.t.
//!   −τ_max ≤ M q̈ + h ≤ τ_max                                    [N·m]  (torque limits, 2n rows)
//!   q̈_lo ≤ q̈ ≤ q̈_hi                                           [rad/s²] (joint limits, 2n rows)
//!   nᵢ·(J_p q̈ + J̇_p q̇) ≤ (√(2 a_w dᵢ) − nᵢ·ṗ)/T_w          [m/s²]  (workspace, one per face)
//!   n_k·(J_a − J_b) q̈ ≤ (ξ (d_k − d_s)/(d_i − d_s) + ḋ_k)/T_c + n_k·(a_b − a_a)   (collision)
//! ```
//!
//! In clarabel's form `min ½ q̈ᵀ P q̈ + cᵀ q̈, A q̈ + s = b, s ≥ 0`:
//! `P = Jᵀ W J + w_post I + w_reg M` and `c = Jᵀ W (J̇q̇ − ẍ*) − w_post q̈_post`; the rows of `A`
//! in the order of [`QpLayout`]. `P`'s upper triangle and `A` keep one sparsity pattern for the
//! controller's life (dense M and task rows, diagonal joint rows; unused collision rows are
//! zero rows with `b = 1`), so every cycle only rewrites values (`update_P/q/A/b`, presolve off).
//!
//! # Solving it: an exact active-set step first, clarabel when it misses
//!
//! P is positive definite (`w_reg M` with M SPD), so the QP has one optimum. Each cycle
//! ([`QpMethod::ActiveSetThenClarabel`], the default):
//!
//! 1. the equality-free optimum `q̈₀ = −P⁻¹ c` (Cholesky of P); if it satisfies every row, it
//!    *is* the QP's optimum (KKT with zero multipliers): [`QpPath::Unconstrained`];
//! 2. otherwise, or when the previous cycle had active rows, those rows are taken as
//!    equalities and the small KKT system is solved by the Schur complement
//!    `(A_W P⁻¹ A_Wᵀ) λ = A_W q̈₀ − b_W`, `q̈ = q̈₀ − P⁻¹ A_Wᵀ λ`, with at most
//!    [`SolverConfig::active_set_corrections`] working-set changes (a row with `λ < 0` leaves,
//!    else the most violated row joins): [`QpPath::ActiveSet`];
//! 3. a point is accepted only when primal feasibility of every row, equality of the working
//!    rows, `λ ≥ 0` and stationarity `P q̈ + c + A_Wᵀ λ = 0` are verified to a relative
//!    1e-9 (tighter than clarabel's 1e-7); anything else — iteration limit, a dependent row,
//!    more than n active rows, an infeasible QP — goes to clarabel ([`QpPath::Clarabel`]),
//!    whose active rows (`z > s`) seed the next cycle's guess.
//!
//! The accepted point is therefore the QP's optimum, not an approximation: on random QPs its
//! cost is never above clarabel's and q̈ agrees to clarabel's accuracy (`tests/osc_fast_path.rs`).
//! [`QpMethod::Clarabel`] calls clarabel every cycle (the previous behaviour).
//!
//! With the posture weight 0 and no active inequality the solution is
//! `(JᵀJ + w_reg M)⁻¹ Jᵀ (ẍ* − J̇q̇)`, which tends to Khatib's operational-space law
//! `q̈ = M⁻¹Jᵀ Λ (ẍ* − J̇q̇)`, `Λ = (J M⁻¹ Jᵀ)⁻¹` (the solution of `min ½ q̈ᵀ M q̈` s.t.
//! `J q̈ = ẍ* − J̇q̇`) as `w_reg → 0`: the M-weighted regularization makes the QP dynamically
//! consistent (`tests/osc_qp.rs`).
//!
//! **Why q̈ only:** the (q̈, τ) QP with the dynamics as 7 equality rows has 14 variables and
//! the same inequalities; on the same recorded problems clarabel needs the same number of
//! iterations but each costs more (ratio in the README, `examples/05_osc_formulations.rs`).
//! It also makes the active-set step an n×n problem with one Cholesky.
//!
//! ## Joint limits as q̈ bounds over a horizon
//!
//! Per joint, with the position range shrunk by [`JointLimitConfig::position_margin`],
//! braking deceleration `a_b`, velocity limit `v_max`, acceleration box `a_max` and horizon `T`:
//!
//! ```text
//! q̈_hi = max(−a_max, min(a_max, (v_max − q̇)/T, (√(2 a_b (q_hi − q)) − q̇)/T))
//! q̈_lo = min( a_max, max(−a_max, (−v_max − q̇)/T, (−√(2 a_b (q − q_lo)) − q̇)/T))
//! ```
//!
//! The velocity toward a limit never exceeds the braking curve `√(2 a_b d)`, so the joint can
//! always stop before it. Beyond the shrunk limit (`d < 0`) the curve points back,
//! `−√(2 a_b |d|)`, with the demand capped at `a_b` beyond stopping within `T`, so that a joint
//! past the margin is pulled back without making the QP infeasible. The lag of the horizon lets a joint pass the shrunk limit by about
//! `a_b T²` (5·10⁻⁴ rad with the defaults), inside the margin (0.05 rad).
//!
//! ## Workspace
//!
//! [`Workspace`]: the tool-frame origin in a convex polytope `nᵢ·p ≤ cᵢ` (a box by
//! [`Workspace::cuboid`]); each face is a braking-curve row like the joints' with the face
//! distance `dᵢ = cᵢ − nᵢ·p` (overshoot ≈ `a_w T_w²`, 18 µm with the defaults).
//!
//! ## Collision avoidance (velocity dampers)
//!
//! [`crate::limits::collision`] gives, per cycle, the ≤ K nearest pairs (robot capsules /
//! cylinders / spheres from the URDF vs scene obstacles, and non-adjacent robot links) within
//! the influence distance `d_i`: distance `d`, witness points `p_a` (robot body a), `p_b`
//! (obstacle or body b) and unit normal `n` from a to b. With the point Jacobians `J_a`, `J_b`
//! of the witness points and their drift accelerations `a_a`, `a_b`, the damper
//! `ḋ + T_c d̈ ≥ −ξ (d − d_s)/(d_i − d_s)` (Faverjon–Tournassoud, as in mc_rtc) becomes the
//! linear row above on q̈ (`ḋ = n·(v_b − v_a)`). The distance then approaches the safety
//! distance `d_s` no faster than exponentially and does not cross it.
//!
//! # Failure handling
//!
//! If the inputs are not finite, the model update fails, clarabel does not return `Solved` /
//! `AlmostSolved`, or a torque is not finite, the output is the fallback torque
//! `τ = clamp(g(q) − D q̇, ±τ_max)` (gravity compensation plus joint damping `D`,
//! [`OscConfig::fallback_damping`]; `g(q)` alone when q̇ is not finite, zeros when q is not)
//! and the status is [`OscStatus::Fallback`] with the [`FallbackReason`]. The loop never
//! receives a NaN.
//!
//! # Allocation
//!
//! Cycles solved by the active-set step (fast path included) make **no heap operation at
//! all**. Only clarabel's `solve()` allocates: **one allocation and one free (404 bytes) per
//! call**. Its source (clarabel 0.11.1, `timers/timers.rs`) resets the "solve" timer at each
//! call, which clears that timer's map of sub-timers and so drops the nested "IP iteration"
//! timer with its own hash map (the free); re-inserting that timer's sub-timers allocates a
//! new map (the allocation). No setting or API turns the timers off (`solve()` unwraps
//! them). `tests/osc_alloc.rs` proves the cycles without clarabel allocation-free, the rest
//! of a clarabel cycle too, and fails if clarabel's figure grows.

mod active_set;
mod config;
mod controller;
mod status;
mod workspace;

pub use config::{
    JointLimitConfig, OscConfig, OscError, PostureConfig, QpMethod, SolverConfig, TaskGains,
    TaskWeights,
};
pub use controller::{Osc, QpLayout, QpView, orientation_error};
pub use status::{FallbackReason, JointState, OscReport, OscStatus, QpPath, SolverFailure};
pub use workspace::Workspace;
