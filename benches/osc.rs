//! Per-cycle cost of the controller, split into model update, QP assembly and solve, plus the
//! whole `Osc::update`, on recorded closed-loop states with and without active constraints;
//! the solve and the whole update both with the default method (active-set step, clarabel
//! only when it misses) and side by side with clarabel every cycle (`*_clarabel`, incl. its
//! `update_*`).
//!
//! `cargo bench --bench osc`

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use otg_servo::limits::collision::{Obstacle, SelfCollision};
use otg_servo::model::{Data, Model, forward_kinematics, frame_placement};
use otg_servo::osc::{JointState, Osc, OscConfig, QpMethod, Workspace};
use otg_servo::otg::CartesianReference;
use otg_servo::plant::ExactPlant;

const LWR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/kuka_lwr4/kuka_lwr4.urdf"
);
const Q0: [f64; 7] = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0];

struct Scenario {
    name: &'static str,
    osc: Osc,
    ipm: Osc,
    inputs: Vec<(CartesianReference, JointState)>,
}

fn start_pose(model: &Model) -> Isometry3<f64> {
    let mut d = Data::new(model);
    forward_kinematics(model, &mut d, &Q0).unwrap();
    let x = frame_placement(model, &d, model.frame_id("lwr_flange").unwrap());
    Isometry3::from_parts(
        Translation3::from(x.translation),
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
            x.rotation,
        )),
    )
}

/// Records 500 closed-loop cycles of a step toward `goal` (inputs drawn before timing).
fn scenario(name: &'static str, model: &Model, config: OscConfig, active: bool) -> Scenario {
    let start = start_pose(model);
    let mut goal = start;
    goal.translation.vector += if active {
        Vector3::new(0.1, 0.1, -0.05)
    } else {
        Vector3::new(0.02, 0.0, 0.0)
    };
    let mut ipm_config = config.clone();
    ipm_config.solver.method = QpMethod::Clarabel;
    let ipm = Osc::new(model, ipm_config).unwrap();
    let mut osc = Osc::new(model, config).unwrap();
    let mut plant = ExactPlant::new(model, &Q0, &[0.0; 7]).unwrap();
    let mut tau = [0.0; 7];
    let mut inputs = Vec::new();
    for k in 0..1500 {
        let r = CartesianReference::at_rest(k as f64 * 1e-3, goal);
        osc.update(&r, plant.state(), &mut tau);
        if k >= 1000 || !active {
            inputs.push((r, plant.state().clone()));
        }
        plant.step(&tau, 1e-3).unwrap();
        if inputs.len() == 500 {
            break;
        }
    }
    Scenario {
        name,
        osc,
        ipm,
        inputs,
    }
}

fn scenarios() -> Vec<Scenario> {
    let model = Model::from_urdf(LWR).unwrap();
    let c = start_pose(&model).translation.vector;
    let mut free = OscConfig::new("lwr_flange");
    free.posture.posture = Q0.to_vec();
    free.collision.self_collision = SelfCollision::Off;
    let mut constrained = OscConfig::new("lwr_flange");
    constrained.posture.posture = Q0.to_vec();
    constrained.collision.excluded_link_pairs = vec![("lwr_link_5".into(), "lwr_link_7".into())];
    constrained.workspace = Some(Workspace::cuboid(
        c - Vector3::new(0.3, 0.3, 0.3),
        c + Vector3::new(0.06, 0.3, 0.3),
    ));
    constrained.collision.obstacles = vec![Obstacle::ball(
        "ball",
        c + Vector3::new(0.0, 0.2, 0.0),
        0.05,
    )];
    vec![
        scenario("free", &model, free, false),
        scenario("active", &model, constrained, true),
    ]
}

fn bench(c: &mut Criterion) {
    for mut s in scenarios() {
        let mut group = c.benchmark_group(format!("osc/{}", s.name));
        let n = s.inputs.len();
        let mut k = 0;
        let mut tau = [0.0; 7];
        group.bench_function("model_update", |b| {
            b.iter(|| {
                let (r, st) = &s.inputs[k % n];
                k += 1;
                black_box(s.osc.update_model(r, st)).ok();
            })
        });
        // Assembly and solve each need the previous stage: time only their own part.
        group.bench_function("qp_assembly", |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for i in 0..iters as usize {
                    let (r, st) = &s.inputs[i % n];
                    s.osc.update_model(r, st).ok();
                    let t0 = Instant::now();
                    black_box(s.osc.assemble_qp(r, st)).ok();
                    total += t0.elapsed();
                }
                total
            })
        });
        for (label, use_ipm) in [("solve", false), ("solve_clarabel", true)] {
            group.bench_function(label, |b| {
                b.iter_custom(|iters| {
                    let osc = if use_ipm { &mut s.ipm } else { &mut s.osc };
                    let mut total = Duration::ZERO;
                    for i in 0..iters as usize {
                        let (r, st) = &s.inputs[i % n];
                        osc.update_model(r, st).ok();
                        osc.assemble_qp(r, st).ok();
                        let t0 = Instant::now();
                        black_box(osc.solve_qp(st, &mut tau));
                        total += t0.elapsed();
                    }
                    total
                })
            });
        }
        group.bench_function("whole_update", |b| {
            b.iter(|| {
                let (r, st) = &s.inputs[k % n];
                k += 1;
                black_box(s.osc.update(r, st, &mut tau));
            })
        });
        group.bench_function("whole_update_clarabel", |b| {
            b.iter(|| {
                let (r, st) = &s.inputs[k % n];
                k += 1;
                black_box(s.ipm.update(r, st, &mut tau));
            })
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
