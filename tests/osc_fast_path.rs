//! The exact paths that avoid clarabel (equality-free fast path, warm active-set step) against
//! clarabel on the same QPs.
//!
//! Case count: `OTG_SERVO_OSC_FAST_PATH_CASES` (default 300).

mod osc_support;

use nalgebra::{DMatrix, DVector};
use osc_support::{cases, constrained_config, lwr, random_reference, random_state, rng};
use otg_servo::osc::{Osc, OscStatus, QpMethod, QpPath};
use rand::Rng;

/// The QP's cost `½ xᵀ P x + cᵀ x`.
fn cost(p: &DMatrix<f64>, c: &[f64], x: &DVector<f64>) -> f64 {
    0.5 * x.dot(&(p * x)) + DVector::from_column_slice(c).dot(x)
}

/// Largest relative row violation `(A x − b)ᵣ / (1 + |bᵣ|)` (≤ 0 when every row holds).
fn worst_violation(a: &DMatrix<f64>, b: &[f64], x: &DVector<f64>) -> f64 {
    let ax = a * x;
    (0..b.len())
        .map(|r| (ax[r] - b[r]) / (1.0 + b[r].abs()))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// On random states and references (a third of them chained, as in a closed loop, so that
/// the warm start is exercised), every QP solved without clarabel has clarabel's solution of
/// the same QP, to solver tolerance: the same cost (never a worse one), the same q̈ in the
/// P-norm, and the same q̈ componentwise to clarabel's accuracy (loose along the flat
/// directions of P, where only the 1e-4 posture weight curves the cost).
#[test]
fn the_paths_without_clarabel_give_clarabels_solution() {
    let model = lwr();
    let cfg = constrained_config(&model);
    let mut fast = Osc::new(&model, cfg.clone()).unwrap();
    let mut reference_cfg = cfg;
    reference_cfg.solver.method = QpMethod::Clarabel;
    reference_cfg.solver.tolerance = 1e-9;
    let mut ipm = Osc::new(&model, reference_cfg).unwrap();
    let ws = fast.config().workspace.clone().unwrap();
    let mut r = rng(11);
    let n_cases = cases("OSC_FAST_PATH", 300);
    let mut paths = [0usize; 3];
    // Clarabel-path QPs that clarabel could not solve either (infeasible): the step's misses
    // that no solver could have avoided.
    let mut unsolvable = 0;
    let (mut worst, mut worst_active, mut worst_pnorm, mut worst_cost) =
        (0.0f64, 0.0f64, 0.0f64, f64::NEG_INFINITY);
    let mut tau = [0.0; 7];
    let mut tau_ipm = [0.0; 7];
    let mut case = 0;
    while case < n_cases {
        let mut s = random_state(&model, &mut r, 0.5);
        if ws.depth(&osc_support::tool_position(&model, s.q.as_slice())) < 0.0 {
            continue;
        }
        case += 1;
        let scale = r.random_range(0.3..4.0);
        let reference = random_reference(&model, &s, &mut r, scale);
        // A short chain of nearby states with the same reference: warm starts.
        let chain = if case % 3 == 0 { 4 } else { 1 };
        for _ in 0..chain {
            let status = fast.update(&reference, &s, &mut tau);
            let status_ipm = ipm.update(&reference, &s, &mut tau_ipm);
            let path = fast.report().path;
            match path {
                QpPath::Unconstrained => paths[0] += 1,
                QpPath::ActiveSet => paths[1] += 1,
                QpPath::Clarabel => {
                    paths[2] += 1;
                    unsolvable += usize::from(!status_ipm.is_solved());
                }
                QpPath::NotSolved => panic!("no QP solved: {status:?}"),
            }
            if matches!(path, QpPath::Unconstrained | QpPath::ActiveSet) {
                assert_eq!(status, OscStatus::Solved);
                assert_eq!(fast.report().iterations, 0);
                assert!(
                    status_ipm.is_solved(),
                    "case {case}: the active-set step accepted a QP clarabel calls {status_ipm:?}"
                );
                let x = DVector::from_column_slice(fast.qp().x);
                let x_ipm = DVector::from_column_slice(ipm.qp().x);
                let err = (&x - &x_ipm).amax() / (1.0 + x_ipm.amax());
                worst = worst.max(err);
                if path == QpPath::ActiveSet {
                    worst_active = worst_active.max(err);
                }
                let qp = ipm.qp();
                let (f, f_ipm) = (cost(qp.p, qp.c, &x), cost(qp.p, qp.c, &x_ipm));
                let dc = (f - f_ipm) / (1.0 + f_ipm.abs());
                worst_cost = worst_cost.max(dc);
                assert!(
                    dc < 1e-8,
                    "case {case} ({path:?}): cost {f} is worse than clarabel's {f_ipm}"
                );
                let d = &x - &x_ipm;
                let pnorm = (d.dot(&(qp.p * &d)) / (1.0 + x_ipm.dot(&(qp.p * &x_ipm)))).sqrt();
                worst_pnorm = worst_pnorm.max(pnorm);
                assert!(
                    pnorm < 1e-5,
                    "case {case} ({path:?}): P-norm difference {pnorm:e}"
                );
                assert!(
                    err < 1e-3,
                    "case {case} ({path:?}): q̈ {x} vs clarabel {x_ipm}: {err:e}"
                );
            }
            // Next state of the chain: a small explicit Euler step with the solved q̈.
            let qdd = DVector::from_column_slice(fast.qp().x);
            let v = s.v.clone();
            s.q += 1e-3 * &v;
            s.v += 1e-3 * &qdd;
        }
    }
    let total: usize = paths.iter().sum();
    println!(
        "{total} QPs: {} fast path, {} active-set step, {} clarabel ({unsolvable} of them \
         not solved by clarabel either); worst relative q̈ \
         difference to clarabel {worst:.1e} (active-set step {worst_active:.1e}), P-norm \
         {worst_pnorm:.1e}, cost above clarabel's at most {worst_cost:.1e} (relative)",
        paths[0], paths[1], paths[2]
    );
    assert!(
        paths[0] > 0 && paths[1] > 0,
        "both exact paths must occur for the suite to mean something: {paths:?}"
    );
}

/// The fast path is taken exactly when the equality-free optimum `−P⁻¹ c` (computed here
/// independently, by nalgebra's Cholesky) violates no row; with a row violated, it never is.
#[test]
fn the_fast_path_is_never_taken_when_a_row_is_violated() {
    let model = lwr();
    let mut osc = Osc::new(&model, constrained_config(&model)).unwrap();
    let mut r = rng(12);
    let n_cases = cases("OSC_FAST_PATH", 300);
    let (mut violated, mut feasible, mut fast_on_feasible) = (0, 0, 0);
    let mut tau = [0.0; 7];
    for case in 0..n_cases {
        let s = random_state(&model, &mut r, 0.5);
        let scale = r.random_range(0.05..3.0);
        let reference = random_reference(&model, &s, &mut r, scale);
        let status = osc.update(&reference, &s, &mut tau);
        let qp = osc.qp();
        let p = qp.p.clone();
        let Some(chol) = p.cholesky() else {
            panic!("case {case}: P not positive definite");
        };
        let x0 = -chol.solve(&DVector::from_column_slice(qp.c));
        let v = worst_violation(qp.a, qp.b, &x0);
        let path = osc.report().path;
        if v > 1e-9 {
            violated += 1;
            assert_ne!(
                path,
                QpPath::Unconstrained,
                "case {case}: a row is violated by {v:e} at −P⁻¹c, yet the fast path was taken"
            );
        } else if v < -1e-6 {
            feasible += 1;
            fast_on_feasible += usize::from(path == QpPath::Unconstrained);
        }
        if path == QpPath::Unconstrained {
            assert_eq!(status, OscStatus::Solved);
            let x = DVector::from_column_slice(qp.x);
            let err = (&x - &x0).amax() / (1.0 + x0.amax());
            assert!(
                err < 1e-9,
                "case {case}: fast path q̈ differs from −P⁻¹c by {err:e}"
            );
            assert!(qp.z.iter().all(|&z| z == 0.0));
        }
    }
    println!(
        "{n_cases} cases: {violated} with a violated row (never the fast path), {feasible} \
         strictly feasible ({fast_on_feasible} on the fast path)"
    );
    assert!(
        violated > n_cases / 10 && feasible > n_cases / 10,
        "the suite needs both kinds: {violated} violated, {feasible} feasible"
    );
    // A strictly feasible −P⁻¹c is the optimum: the step must find it (W empty after dropping
    // the warm rows, whose multipliers are then negative).
    assert_eq!(fast_on_feasible, feasible);
}
