//! The control part of one cycle (supervisor + OTG + model update + QP) on the recorded inputs
//! of a closed-loop run of the paper scenario (first 5 s: tracking with a moving ball).
//! Worst cases: `cargo run --release --example 09_servo_cycle_budget`.

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use otg_servo::osc::JointState;
use otg_servo::servo::{ReplayCycle, Scenario, ServoController, Simulation, tool_pose};

fn setup() -> (Scenario, Vec<ReplayCycle>, [f64; 7]) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/paper.toml");
    let mut sc = Scenario::load(path).expect("paper scenario");
    sc.duration = 5.0;
    let mut sim = Simulation::new(&sc).expect("simulation");
    let q0 = sim.start_configuration();
    let cycles = sim.record().expect("run");
    (sc, cycles, q0)
}

fn bench(c: &mut Criterion) {
    let (sc, cycles, q0) = setup();
    let tool = sc.model.frame_id(&sc.osc.tool_frame).expect("tool");
    let start = tool_pose(&sc.model, tool, &q0).expect("pose");
    let mut group = c.benchmark_group("cycle");
    group.measurement_time(Duration::from_secs(10));
    group.bench_function("supervisor+otg+osc (paper, replayed)", |b| {
        let mut controller = ServoController::new(&sc, &start, &q0).expect("controller");
        let mut joint = JointState::at_rest(&q0);
        let mut k = 0;
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                if k == cycles.len() {
                    k = 0;
                    controller = ServoController::new(&sc, &start, &q0).expect("controller");
                }
                let c = &cycles[k];
                joint.q.copy_from_slice(&c.q);
                joint.v.copy_from_slice(&c.v);
                let t0 = Instant::now();
                let out = controller.cycle(c.time, c.measurement.as_ref(), &joint);
                total += t0.elapsed();
                std::hint::black_box(out);
                k += 1;
            }
            total
        });
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
