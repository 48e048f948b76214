//! Failure handling: forced solver failure, NaN reference, NaN state, wrong lengths → the
//! documented fallback torque with the right status; configuration errors name the field.

mod osc_support;

use nalgebra::Vector3;
use osc_support::{Q0, config, lwr, tool_pose};
use otg_servo::limits::collision::{CollisionError, Obstacle};
use otg_servo::model::{Data, generalized_gravity};
use otg_servo::osc::{
    FallbackReason, JointState, Osc, OscError, OscStatus, QpMethod, QpPath, SolverFailure,
    Workspace,
};
use otg_servo::otg::CartesianReference;

/// τ = clamp(g(q) − D q̇, ±τ_max), computed here from the model.
fn expected_fallback(q: &[f64], v: &[f64], damping: f64, tau_max: &[f64]) -> Vec<f64> {
    let model = lwr();
    let mut d = Data::new(&model);
    let g = generalized_gravity(&model, &mut d, q).unwrap();
    (0..7)
        .map(|i| (g[i] - damping * v[i]).clamp(-tau_max[i], tau_max[i]))
        .collect()
}

fn moving_state() -> JointState {
    let mut s = JointState::at_rest(&Q0);
    s.v[1] = 0.4;
    s.v[3] = -0.3;
    s
}

#[test]
fn forced_solver_failure_gives_the_fallback_torque() {
    let model = lwr();
    let mut cfg = config();
    cfg.solver.max_iter = 1;
    // clarabel every cycle: the active-set step would solve this QP without it.
    cfg.solver.method = QpMethod::Clarabel;
    let mut osc = Osc::new(&model, cfg).unwrap();
    let s = moving_state();
    let mut goal = tool_pose(&model, &Q0);
    goal.translation.vector.x += 0.05;
    let mut tau = [f64::NAN; 7];
    let status = osc.update(&CartesianReference::at_rest(0.0, goal), &s, &mut tau);
    assert_eq!(
        status,
        OscStatus::Fallback(FallbackReason::Solver(SolverFailure::MaxIterations))
    );
    let expected = expected_fallback(s.q.as_slice(), s.v.as_slice(), 5.0, osc.torque_limits());
    for i in 0..7 {
        assert!(
            (tau[i] - expected[i]).abs() < 1e-12,
            "τ[{i}] {} vs {}",
            tau[i],
            expected[i]
        );
    }
}

/// The same QP with the active-set step on: solved without clarabel (its iteration limit of 1
/// does not matter), so the step really replaces the solver on such cycles.
#[test]
fn the_active_set_step_solves_without_clarabel() {
    let model = lwr();
    let mut cfg = config();
    cfg.solver.max_iter = 1;
    let mut osc = Osc::new(&model, cfg).unwrap();
    let s = moving_state();
    let mut goal = tool_pose(&model, &Q0);
    goal.translation.vector.x += 0.05;
    let mut tau = [f64::NAN; 7];
    let status = osc.update(&CartesianReference::at_rest(0.0, goal), &s, &mut tau);
    assert_eq!(status, OscStatus::Solved);
    let report = *osc.report();
    assert!(
        matches!(report.path, QpPath::Unconstrained | QpPath::ActiveSet),
        "{report:?}"
    );
    assert_eq!(report.iterations, 0);
    assert!(tau.iter().all(|t| t.is_finite()));
}

#[test]
fn infeasible_constraints_give_the_fallback_torque() {
    // Torque limits too small to hold the arm against gravity, and |q̈| ≤ 0.01 rad/s² so that
    // it may not fall either: the QP is infeasible.
    let model = lwr();
    let mut cfg = config();
    cfg.torque_limits = vec![1.0; 7];
    cfg.joint_limits.max_acceleration = vec![0.01; 7];
    let mut osc = Osc::new(&model, cfg).unwrap();
    let s = JointState::at_rest(&Q0);
    let mut tau = [0.0; 7];
    let status = osc.update(
        &CartesianReference::at_rest(0.0, tool_pose(&model, &Q0)),
        &s,
        &mut tau,
    );
    assert!(
        matches!(
            status,
            OscStatus::Fallback(FallbackReason::Solver(
                SolverFailure::PrimalInfeasible | SolverFailure::AlmostPrimalInfeasible
            ))
        ),
        "{status:?}"
    );
    assert!(tau.iter().all(|t| t.is_finite() && t.abs() <= 1.0));
}

#[test]
fn a_nan_reference_gives_the_fallback_torque() {
    let model = lwr();
    let mut osc = Osc::new(&model, config()).unwrap();
    let s = moving_state();
    let good = CartesianReference::at_rest(0.0, tool_pose(&model, &Q0));
    let expected = expected_fallback(s.q.as_slice(), s.v.as_slice(), 5.0, osc.torque_limits());
    let mut cases = Vec::new();
    let mut r = good;
    r.pose.translation.vector.y = f64::NAN;
    cases.push(r);
    let mut r = good;
    r.angular_acceleration.z = f64::INFINITY;
    cases.push(r);
    let mut r = good;
    r.linear_velocity.x = f64::NAN;
    cases.push(r);
    for r in cases {
        let mut tau = [0.0; 7];
        let status = osc.update(&r, &s, &mut tau);
        assert_eq!(
            status,
            OscStatus::Fallback(FallbackReason::NonFiniteReference)
        );
        for i in 0..7 {
            assert!((tau[i] - expected[i]).abs() < 1e-12);
        }
    }
    // And the next good reference is solved again.
    let mut tau = [0.0; 7];
    assert!(osc.update(&good, &s, &mut tau).is_solved());
}

#[test]
fn a_nan_state_or_wrong_lengths_never_give_nan() {
    let model = lwr();
    let mut osc = Osc::new(&model, config()).unwrap();
    let r = CartesianReference::at_rest(0.0, tool_pose(&model, &Q0));
    let mut tau = [f64::NAN; 7];
    let mut s = JointState::at_rest(&Q0);
    s.v[2] = f64::NAN;
    let status = osc.update(&r, &s, &mut tau);
    assert_eq!(status, OscStatus::Fallback(FallbackReason::NonFiniteState));
    // q̇ unusable: gravity compensation only.
    let g = expected_fallback(&Q0, &[0.0; 7], 0.0, osc.torque_limits());
    for i in 0..7 {
        assert!((tau[i] - g[i]).abs() < 1e-12);
    }
    s.q[0] = f64::NAN;
    assert_eq!(
        osc.update(&r, &s, &mut tau),
        OscStatus::Fallback(FallbackReason::NonFiniteState)
    );
    assert_eq!(tau, [0.0; 7]);
    let short = JointState::at_rest(&Q0[..6]);
    assert_eq!(
        osc.update(&r, &short, &mut tau),
        OscStatus::Fallback(FallbackReason::DimensionMismatch)
    );
    assert!(tau.iter().all(|t| t.is_finite()));
    let mut short_tau = [0.0; 6];
    assert_eq!(
        osc.update(&r, &JointState::at_rest(&Q0), &mut short_tau),
        OscStatus::Fallback(FallbackReason::DimensionMismatch)
    );
}

#[test]
fn stages_out_of_order_are_reported() {
    let model = lwr();
    let mut osc = Osc::new(&model, config()).unwrap();
    let s = JointState::at_rest(&Q0);
    let r = CartesianReference::at_rest(0.0, tool_pose(&model, &Q0));
    assert_eq!(osc.assemble_qp(&r, &s), Err(FallbackReason::StageOrder));
    let mut tau = [0.0; 7];
    assert_eq!(
        osc.solve_qp(&s, &mut tau),
        OscStatus::Fallback(FallbackReason::StageOrder)
    );
    osc.update_model(&r, &s).unwrap();
    osc.assemble_qp(&r, &s).unwrap();
    assert!(osc.solve_qp(&s, &mut tau).is_solved());
}

fn field_of(e: OscError) -> String {
    e.to_string()
}

#[test]
fn configuration_errors_name_the_field() {
    let model = lwr();
    let bad = |f: &dyn Fn(&mut otg_servo::osc::OscConfig)| {
        let mut c = config();
        f(&mut c);
        field_of(Osc::new(&model, c).unwrap_err())
    };
    assert!(bad(&|c| c.tool_frame = "nope".into()).contains("tool_frame"));
    assert!(bad(&|c| c.gains.position_stiffness = -1.0).contains("gains.position_stiffness"));
    assert!(bad(&|c| c.gains.orientation_damping = f64::NAN).contains("gains.orientation_damping"));
    assert!(bad(&|c| c.weights.regularization = 0.0).contains("weights.regularization"));
    assert!(bad(&|c| c.posture.posture = vec![0.0; 3]).contains("posture.posture"));
    assert!(bad(&|c| c.torque_limits = vec![10.0; 8]).contains("torque_limits"));
    assert!(
        bad(&|c| c.torque_limits = vec![10.0, 10.0, -1.0, 10.0, 10.0, 10.0, 10.0])
            .contains("torque_limits[2]")
    );
    assert!(
        bad(&|c| c.joint_limits.position_margin = 3.0).contains("joint_limits.position_margin")
    );
    assert!(bad(&|c| c.period = 0.0).contains("period"));
    assert!(bad(&|c| c.solver.max_iter = 0).contains("solver.max_iter"));
    assert!(
        bad(&|c| c.workspace = Some(Workspace {
            half_spaces: vec![(Vector3::zeros(), 1.0)],
            braking_acceleration: 1.0,
            horizon: 0.01,
        }))
        .contains("workspace")
    );
    let mut c = config();
    c.collision.influence_distance = 0.01;
    let e = Osc::new(&model, c).unwrap_err();
    assert!(
        matches!(
            e,
            OscError::Collision(CollisionError::InvalidParameter {
                field: "collision.influence_distance",
                ..
            })
        ),
        "{e}"
    );
    let mut c = config();
    c.collision.excluded_link_pairs = vec![("lwr_link_1".into(), "no_such_link".into())];
    assert!(
        Osc::new(&model, c)
            .unwrap_err()
            .to_string()
            .contains("no_such_link")
    );
    let mut c = config();
    let mut o = Obstacle::ball("bad", Vector3::zeros(), 0.1);
    o.pose.translation.vector.x = f64::NAN;
    c.collision.obstacles = vec![o];
    assert!(Osc::new(&model, c).unwrap_err().to_string().contains("bad"));
}
