//! The control part of one cycle (supervisor + OTG + model update + QP) on the recorded inputs
//! of a closed-loop run of the paper scenario (first 5 s: tracking with a moving ball).
//!
//! Criterion times the whole control part; every cycle's per-stage durations (from
//! [`ControlTimes`](otg_servo::servo::ControlTimes)) are also kept and printed at the end as a
//! table of mean / p99 / p99.9 / max per stage (supervisor, Cartesian OTG, model update, QP,
//! total), so that the tail is attributable. More cycles and the peer:
//! `cargo run --profile test-opt --example 09_servo_cycle_budget`.
//!
//! `cargo bench --profile test-opt --bench cycle` (the default bench profile rebuilds every
//! dependency).

use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use otg_servo::osc::JointState;
use otg_servo::servo::{
    ControlTimes, CycleStats, ReplayCycle, Scenario, ServoController, Simulation, tool_pose,
};

fn setup() -> (Scenario, Vec<ReplayCycle>, [f64; 7]) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/paper.toml");
    let mut sc = Scenario::load(path).expect("paper scenario");
    sc.duration = 5.0;
    let mut sim = Simulation::new(&sc).expect("simulation");
    let q0 = sim.start_configuration();
    let cycles = sim.record().expect("run");
    (sc, cycles, q0)
}

/// A stage's duration in one cycle's times [µs].
type Stage = fn(&ControlTimes) -> f64;

fn print_stages(times: &[ControlTimes]) {
    println!(
        "\nper-stage durations over the {} cycles criterion ran (warm-up included):",
        times.len()
    );
    println!("| stage | mean µs | p99 µs | p99.9 µs | max µs |\n|---|---|---|---|---|");
    let stages: [(&str, Stage); 5] = [
        ("supervisor", |t| t.supervisor_us),
        ("Cartesian OTG", |t| t.otg_us),
        ("model update", |t| t.model_us),
        ("QP (assembly + solve)", |t| t.qp_us),
        ("control part (total)", |t| t.control_us),
    ];
    for (name, f) in stages {
        let v: Vec<f64> = times.iter().map(f).collect();
        let s = CycleStats::of(&v);
        println!(
            "| {name} | {:.1} | {:.1} | {:.1} | {:.1} |",
            s.mean, s.p99, s.p999, s.max
        );
    }
}

fn bench(c: &mut Criterion) {
    let (sc, cycles, q0) = setup();
    let tool = sc.model.frame_id(&sc.osc.tool_frame).expect("tool");
    let start = tool_pose(&sc.model, tool, &q0).expect("pose");
    let mut times: Vec<ControlTimes> = Vec::with_capacity(1 << 20);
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
                times.push(out.times);
                std::hint::black_box(out);
                k += 1;
            }
            total
        });
    });
    group.finish();
    print_stages(&times);
}

criterion_group!(benches, bench);
criterion_main!(benches);
