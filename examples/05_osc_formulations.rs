//! Which QP formulation and clarabel settings: the same recorded closed-loop states solved
//! side by side by (a) the controller's q̈-only QP (7 variables, τ = M q̈ + h eliminated) under
//! several solver settings and (b) the (q̈, τ) QP with 14 variables and the dynamics as an
//! equality, built from the same data. Prints median / p99 / max solve times and the ratio.
//!
//! `cargo run --release --example 05_osc_formulations [-- cycles]`

use std::time::Instant;

use anyhow::Context;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use otg_servo::limits::collision::Obstacle;
use otg_servo::model::{Data, Model, forward_kinematics, frame_placement};
use otg_servo::osc::{JointState, Osc, OscConfig, QpView, SolverConfig, Workspace};
use otg_servo::otg::CartesianReference;
use otg_servo::plant::ExactPlant;

const LWR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/kuka_lwr4/kuka_lwr4.urdf"
);
const Q0: [f64; 7] = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0];

/// The (q̈, τ) QP: x = (q̈, τ), the q̈ cost of the controller, `M q̈ − τ = −h` (zero cone),
/// `|τ| ≤ τ_max`, and the controller's q̈ rows (joint bounds, workspace, collision).
struct TorqueQp {
    n: usize,
    solver: DefaultSolver<f64>,
    p_nz: Vec<f64>,
    a_nz: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    /// (row, col) of every A nonzero, in CSC order.
    a_index: Vec<(usize, usize)>,
    rows_eq: usize,
}

impl TorqueQp {
    fn new(qp: &QpView<'_>, tolerance: f64) -> anyhow::Result<Self> {
        let n = qp.layout.variables;
        let extra = qp.layout.rows - qp.layout.acceleration_upper; // q̈ rows reused
        let m = n + 2 * n + extra;
        // P: upper triangle of the q̈ block; τ block empty.
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        for j in 0..n {
            rowval.extend(0..=j);
            colptr.push(rowval.len());
        }
        for _ in n..2 * n {
            colptr.push(rowval.len());
        }
        let p_nz = vec![0.0; rowval.len()];
        let p = CscMatrix::new(2 * n, 2 * n, colptr, rowval, p_nz.clone());
        // A: rows 0..n equality (M | −I), n..3n τ box (±I on τ), then the q̈ rows.
        let mut a_index = Vec::new();
        let mut colptr = vec![0];
        for j in 0..2 * n {
            if j < n {
                for i in 0..n {
                    a_index.push((i, j));
                }
                for r in 0..extra {
                    a_index.push((3 * n + r, j));
                }
            } else {
                a_index.push((j - n, j));
                a_index.push((n + (j - n), j));
                a_index.push((2 * n + (j - n), j));
            }
            colptr.push(a_index.len());
        }
        let rowval: Vec<usize> = a_index.iter().map(|&(r, _)| r).collect();
        let a_nz = vec![1.0; a_index.len()];
        let a = CscMatrix::new(m, 2 * n, colptr, rowval, a_nz.clone());
        let b = vec![1.0; m];
        let c = vec![0.0; 2 * n];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .equilibrate_enable(false)
            .iterative_refinement_enable(false)
            .tol_gap_abs(tolerance)
            .tol_gap_rel(tolerance)
            .tol_feas(tolerance)
            .build()
            .map_err(|e| anyhow::anyhow!("settings: {e:?}"))?;
        let cones = [
            SupportedConeT::ZeroConeT(n),
            SupportedConeT::NonnegativeConeT(2 * n + extra),
        ];
        let solver = DefaultSolver::new(&p, &c, &a, &b, &cones, settings)?;
        Ok(Self {
            n,
            solver,
            p_nz,
            a_nz,
            b,
            c,
            a_index,
            rows_eq: n,
        })
    }

    /// Copies the controller's QP data in, solves, returns (status, q̈).
    fn solve(&mut self, qp: &QpView<'_>, tau_max: &[f64]) -> SolverStatus {
        let n = self.n;
        let l = qp.layout;
        let mut k = 0;
        for j in 0..n {
            for i in 0..=j {
                self.p_nz[k] = qp.p[(i, j)];
                k += 1;
            }
        }
        for (k, &(r, j)) in self.a_index.iter().enumerate() {
            self.a_nz[k] = if j < n {
                if r < n {
                    qp.a[(l.torque_upper + r, j)] // M
                } else {
                    qp.a[(l.acceleration_upper + r - 3 * n, j)]
                }
            } else if r < n {
                -1.0
            } else if r < 2 * n {
                1.0
            } else {
                -1.0
            };
        }
        for (i, &t) in tau_max.iter().enumerate() {
            let h = t - qp.b[l.torque_upper + i];
            self.b[i] = -h;
            self.b[self.rows_eq + i] = t;
            self.b[2 * n + i] = t;
        }
        for r in l.acceleration_upper..l.rows {
            self.b[3 * n + r - l.acceleration_upper] = qp.b[r];
        }
        self.c[..n].copy_from_slice(qp.c);
        let _ = self.solver.update_P(&self.p_nz);
        let _ = self.solver.update_A(&self.a_nz);
        let _ = self.solver.update_q(&self.c);
        let _ = self.solver.update_b(&self.b);
        self.solver.solve();
        self.solver.solution.status
    }
}

fn stats(mut t: Vec<f64>) -> (f64, f64, f64) {
    t.sort_by(f64::total_cmp);
    let n = t.len();
    (t[n / 2], t[((n as f64 - 1.0) * 0.99) as usize], t[n - 1])
}

fn main() -> anyhow::Result<()> {
    let cycles: usize = match std::env::args().nth(1) {
        Some(s) => s.parse().context("cycles must be a number")?,
        None => 3000,
    };
    let model = Model::from_urdf(LWR)?;
    let mut d = Data::new(&model);
    forward_kinematics(&model, &mut d, &Q0)?;
    let x0 = frame_placement(&model, &d, model.frame_id("lwr_flange")?);
    let start = Isometry3::from_parts(
        Translation3::from(x0.translation),
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
            x0.rotation,
        )),
    );
    let c = start.translation.vector;
    let base = || {
        let mut config = OscConfig::new("lwr_flange");
        config.posture.posture = Q0.to_vec();
        config.collision.excluded_link_pairs = vec![("lwr_link_5".into(), "lwr_link_7".into())];
        config.workspace = Some(Workspace::cuboid(
            c - Vector3::new(0.3, 0.3, 0.3),
            c + Vector3::new(0.06, 0.3, 0.3),
        ));
        config.collision.obstacles = vec![Obstacle::ball(
            "ball",
            c + Vector3::new(0.0, 0.2, 0.0),
            0.05,
        )];
        config
    };
    // Record a closed-loop run: a step toward the workspace face and the obstacle.
    let mut goal = start;
    goal.translation.vector += Vector3::new(0.1, 0.1, -0.05);
    let reference = |t: f64| CartesianReference::at_rest(t, goal);
    let mut osc = Osc::new(&model, base())?;
    let mut plant = ExactPlant::new(&model, &Q0, &[0.0; 7])?;
    let mut tau = [0.0; 7];
    let mut states: Vec<JointState> = Vec::with_capacity(cycles);
    for k in 0..cycles {
        states.push(plant.state().clone());
        osc.update(&reference(k as f64 * 1e-3), plant.state(), &mut tau);
        plant.step(&tau, 1e-3)?;
    }
    println!(
        "{:<44} {:>8} {:>8} {:>8} {:>6} {:>6}",
        "formulation / settings", "p50 µs", "p99 µs", "max µs", "iters", "fails"
    );
    let variants = [
        (
            "q̈ (7 var), tol 1e-7, refinement on",
            SolverConfig {
                iterative_refinement: true,
                ..SolverConfig::default()
            },
        ),
        (
            "q̈ (7 var), tol 1e-8, refinement on (defaults)",
            SolverConfig {
                tolerance: 1e-8,
                iterative_refinement: true,
                ..SolverConfig::default()
            },
        ),
        (
            "q̈ (7 var), tol 1e-6, refinement on",
            SolverConfig {
                tolerance: 1e-6,
                iterative_refinement: true,
                ..SolverConfig::default()
            },
        ),
        (
            "q̈ (7 var), tol 1e-7, refinement on, equilibr.",
            SolverConfig {
                equilibrate: true,
                iterative_refinement: true,
                ..SolverConfig::default()
            },
        ),
        (
            "q̈ (7 var), tol 1e-7, no refinement (chosen)",
            SolverConfig::default(),
        ),
        (
            "q̈ (7 var), tol 1e-6, no refinement",
            SolverConfig {
                iterative_refinement: false,
                tolerance: 1e-6,
                ..SolverConfig::default()
            },
        ),
    ];
    // All variants on each recorded state in turn (interleaved, so that load on the shared
    // machine hits them alike).
    let mut oscs = Vec::new();
    for (_, solver) in &variants {
        let mut cfg = base();
        cfg.solver = *solver;
        oscs.push(Osc::new(&model, cfg)?);
    }
    let r0 = reference(0.0);
    oscs[0].update(&r0, &states[0], &mut tau);
    let chosen = 4;
    let mut big = TorqueQp::new(&oscs[chosen].qp(), 1e-7)?;
    let nv = variants.len();
    let mut times = vec![Vec::with_capacity(cycles); nv + 1];
    let mut iters = vec![0u64; nv + 1];
    let mut fails = vec![0usize; nv + 1];
    let mut worst_diff = 0.0f64;
    for (k, s) in states.iter().enumerate() {
        let r = reference(k as f64 * 1e-3);
        for (v, osc) in oscs.iter_mut().enumerate() {
            osc.update_model(&r, s).ok();
            osc.assemble_qp(&r, s).ok();
            let t0 = Instant::now();
            let status = osc.solve_qp(s, &mut tau);
            times[v].push(t0.elapsed().as_secs_f64() * 1e6);
            iters[v] += u64::from(osc.report().iterations);
            fails[v] += usize::from(!status.is_solved());
        }
        let qp = oscs[chosen].qp();
        let limits = oscs[chosen].torque_limits().to_vec();
        let t0 = Instant::now();
        let status = big.solve(&qp, &limits);
        times[nv].push(t0.elapsed().as_secs_f64() * 1e6);
        iters[nv] += u64::from(big.solver.solution.iterations);
        if matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            for i in 0..7 {
                worst_diff = worst_diff.max((big.solver.solution.x[i] - qp.x[i]).abs());
            }
        } else {
            fails[nv] += 1;
        }
    }
    let names: Vec<&str> = variants
        .iter()
        .map(|(n, _)| *n)
        .chain(["(q̈, τ) (14 var), tol 1e-7, no refinement"])
        .collect();
    let mut p50s = Vec::new();
    for v in 0..=nv {
        let (p50, p99, max) = stats(std::mem::take(&mut times[v]));
        p50s.push(p50);
        println!(
            "{:<44} {p50:>8.1} {p99:>8.1} {max:>8.1} {:>6.1} {:>6}",
            names[v],
            iters[v] as f64 / cycles as f64,
            fails[v]
        );
    }
    println!(
        "median ratio to the chosen row: {}; largest |q̈ difference| 14-var vs 7-var: {worst_diff:.1e} rad/s²",
        p50s.iter()
            .map(|p| format!("{:.2}", p / p50s[chosen]))
            .collect::<Vec<_>>()
            .join(" / ")
    );
    Ok(())
}
