//! The QP on random states and references: constraints hold, KKT residuals are small, the
//! torques are `M q̈ + h` (checked with RNEA), and without active inequalities the solution is
//! Khatib's operational-space control law.
//!
//! Case count: `OTG_SERVO_OSC_QP_CASES` (default 150).

mod osc_support;

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector6};
use osc_support::{cases, config, constrained_config, lwr, random_reference, random_state, rng};
use otg_servo::limits::collision::SelfCollision;
use otg_servo::model::{
    Data, ReferenceFrame, compute_all_terms, frame_classical_acceleration, frame_jacobian,
    frame_placement, frame_velocity, rnea,
};
use otg_servo::osc::{Osc, OscStatus, orientation_error};
use rand::Rng;

#[test]
fn random_problems_satisfy_constraints_and_kkt() {
    let model = lwr();
    let mut osc = Osc::new(&model, constrained_config(&model)).unwrap();
    let mut d = Data::new(&model);
    let mut r = rng(4);
    let n_cases = cases("OSC_QP", 150);
    let (mut solved, mut active_cases) = (0, 0);
    let mut worst_kkt: f64 = 0.0;
    let mut tau = vec![0.0; 7];
    let ws = osc.config().workspace.clone().unwrap();
    let mut reasons = Vec::new();
    let mut case = 0;
    while case < n_cases {
        let s = random_state(&model, &mut r, 0.5);
        // States with the tool already outside the workspace are a different question (the
        // braking rows may then be infeasible by design: the fallback brakes).
        if ws.depth(&osc_support::tool_position(&model, s.q.as_slice())) < 0.0 {
            continue;
        }
        case += 1;
        let scale = r.random_range(0.3..3.0);
        let reference = random_reference(&model, &s, &mut r, scale);
        let status = osc.update(&reference, &s, &mut tau);
        if !status.is_solved() {
            // Infeasible combinations are allowed (the fallback handles them) but must be rare.
            assert!(matches!(status, OscStatus::Fallback(_)));
            reasons.push(status);
            continue;
        }
        solved += 1;
        let qp = osc.qp();
        let x = DVector::from_column_slice(qp.x);
        let z = DVector::from_column_slice(qp.z);
        let sl = DVector::from_column_slice(qp.s);
        let b = DVector::from_column_slice(qp.b);
        let c = DVector::from_column_slice(qp.c);
        // Primal feasibility A x ≤ b.
        let ax = qp.a * &x;
        for i in 0..b.len() {
            assert!(
                ax[i] <= b[i] + 1e-6 * (1.0 + b[i].abs()),
                "case {case} row {i}: {} > {}",
                ax[i],
                b[i]
            );
        }
        if z.iter().any(|&zi| zi > 1e-6) {
            active_cases += 1;
        }
        // KKT: stationarity, primal residual, sign, complementarity (relative to data scale).
        let stat = qp.p * &x + &c + qp.a.transpose() * &z;
        let scale = 1.0 + c.amax() + (qp.p * &x).amax() + (qp.a.transpose() * &z).amax();
        let kkt = (stat.amax() / scale)
            .max((&ax + &sl - &b).amax() / (1.0 + b.amax()))
            .max(
                sl.iter()
                    .zip(z.iter())
                    .map(|(a, b)| (a * b).abs())
                    .fold(0.0, f64::max)
                    / scale,
            );
        worst_kkt = worst_kkt.max(kkt);
        assert!(z.min() >= -1e-9 && sl.min() >= -1e-9);
        assert!(kkt < 1e-5, "case {case}: KKT residual {kkt:e}");
        // Torques: τ = M q̈ + h checked with RNEA, within the limits.
        let t = rnea(&model, &mut d, s.q.as_slice(), s.v.as_slice(), qp.x).unwrap();
        for i in 0..7 {
            assert!(
                (t[i] - tau[i]).abs() < 1e-6 * (1.0 + t[i].abs()),
                "τ[{i}] {} vs rnea {}",
                tau[i],
                t[i]
            );
            assert!(tau[i].abs() <= osc.torque_limits()[i] + 1e-9);
        }
    }
    println!(
        "{solved}/{n_cases} solved, {active_cases} with active inequalities, worst KKT {worst_kkt:.1e}; fallbacks: {reasons:?}"
    );
    assert!(solved * 10 >= n_cases * 9, "only {solved}/{n_cases} solved");
    assert!(
        active_cases > 0,
        "no case had an active inequality: the suite is too easy"
    );
}

/// Khatib: q̈ = M⁻¹Jᵀ Λ (ẍ* − J̇q̇), Λ = (J M⁻¹ Jᵀ)⁻¹, the solution of
/// min ½ q̈ᵀ M q̈ s.t. J q̈ + J̇q̇ = ẍ*. With posture weight 0 the unconstrained QP's solution is
/// (JᵀJ + ε M)⁻¹ Jᵀ (ẍ* − J̇q̇) (checked exactly), which tends to Khatib's law as the
/// M-weighted regularization ε → 0 (checked at ε = 1e-4 with a 0.01 kg·m² armature, so that
/// the null-space curvature ε·M stays well above clarabel's tolerance: relative error O(ε)).
const EPS: f64 = 1e-4;

#[test]
fn without_active_inequalities_the_solution_is_khatibs_law() {
    let mut model = lwr();
    model.set_armature(&[0.01; 7]).unwrap();
    let mut cfg = config();
    cfg.weights.posture = 0.0;
    cfg.weights.regularization = EPS;
    cfg.collision.self_collision = SelfCollision::Off;
    cfg.solver.tolerance = 1e-9;
    let gains = cfg.gains;
    let mut coarse_cfg = cfg.clone();
    coarse_cfg.weights.regularization = 10.0 * EPS;
    let mut coarse = Osc::new(&model, coarse_cfg).unwrap();
    let mut osc = Osc::new(&model, cfg).unwrap();
    let mut d = Data::new(&model);
    let tool = model.frame_id(osc_support::TOOL).unwrap();
    let mut r = rng(7);
    let mut j = Matrix6xX::zeros(7);
    let mut tau = vec![0.0; 7];
    let (mut compared, mut worst, mut worst_task) = (0, 0.0f64, 0.0f64);
    for _ in 0..cases("OSC_QP", 150) {
        let s = random_state(&model, &mut r, 0.1);
        let reference = random_reference(&model, &s, &mut r, 0.3);
        let status = osc.update(&reference, &s, &mut tau);
        assert!(status.is_solved(), "{status:?}");
        if osc.qp().z.iter().any(|&zi| zi > 1e-7) {
            continue;
        }
        // Independent assembly of Khatib's law from the model.
        compute_all_terms(&model, &mut d, s.q.as_slice(), s.v.as_slice()).unwrap();
        frame_jacobian(&model, &d, tool, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
        let x = frame_placement(&model, &d, tool);
        let vel = frame_velocity(&model, &d, tool, ReferenceFrame::LocalWorldAligned);
        let drift = frame_classical_acceleration(&model, &d, tool);
        let e_p = reference.pose.translation.vector - x.translation;
        let e_o = orientation_error(&reference.pose.rotation, &x.rotation);
        let lin = reference.linear_acceleration
            + gains.position_damping * (reference.linear_velocity - vel.linear)
            + gains.position_stiffness * e_p
            - drift.linear;
        let ang = reference.angular_acceleration
            + gains.orientation_damping * (reference.angular_velocity - vel.angular)
            + gains.orientation_stiffness * e_o
            - drift.angular;
        let rhs = Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);
        let m: DMatrix<f64> = d.mass_matrix().clone();
        let minv = m.clone().try_inverse().unwrap();
        let jd = DMatrix::from_column_slice(6, 7, j.as_slice());
        // Away from singularities only (there the regularized QP is a damped least squares).
        let sigma_min = jd.clone().svd(false, false).singular_values.min();
        if sigma_min < 0.15 {
            continue;
        }
        compared += 1;
        let lambda = (&jd * &minv * jd.transpose()).try_inverse().unwrap();
        let qdd = &minv * jd.transpose() * lambda * DVector::from_column_slice(rhs.as_slice());
        let x_qp = DVector::from_column_slice(osc.qp().x);
        let rhs_d = DVector::from_column_slice(rhs.as_slice());
        let closed =
            (jd.transpose() * &jd + EPS * &m).try_inverse().unwrap() * jd.transpose() * &rhs_d;
        let err_closed = (&x_qp - &closed).amax() / (1.0 + closed.amax());
        assert!(
            err_closed < 1e-4,
            "QP {x_qp} vs closed form {closed}: {err_closed:e}"
        );
        let err = (&x_qp - &qdd).amax() / (1.0 + qdd.amax());
        worst = worst.max(err);
        assert!(
            err < 2e-3,
            "QP {x_qp} vs Khatib {qdd}: relative error {err:e}"
        );
        // Convergence: ten times the regularization gives about ten times the distance.
        let mut tau_coarse = vec![0.0; 7];
        assert!(coarse.update(&reference, &s, &mut tau_coarse).is_solved());
        let x_coarse = DVector::from_column_slice(coarse.qp().x);
        let err_coarse = (&x_coarse - &qdd).amax() / (1.0 + qdd.amax());
        assert!(
            err < 0.3 * err_coarse + 1e-6,
            "ε: {err:e}, 10 ε: {err_coarse:e}"
        );
        // The task is met: J q̈ = ẍ* − J̇q̇.
        let task_err = (&jd * &x_qp - &rhs_d).amax() / (1.0 + rhs_d.amax());
        worst_task = worst_task.max(task_err);
        assert!(task_err < 1e-3, "task residual {task_err:e}");
    }
    println!(
        "compared {compared} cases: worst relative error to Khatib {worst:.2e}, task residual {worst_task:.2e}"
    );
    assert!(
        compared >= 10,
        "only {compared} cases without active inequalities"
    );
}
