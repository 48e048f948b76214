//! Cycle budget of the control part (supervisor + OTG + model update + QP) over ≥ 100 000
//! cycles of the paper scenario: the 25 s run is recorded once in simulated time, then its
//! inputs are replayed 4× through fresh controllers; prints mean, p99, p99.9 and max per
//! stage against the 1 ms cycle.
//!
//! `cargo run --release --example 09_servo_cycle_budget [-- SCENARIO [REPEATS]]`

use otg_servo::osc::JointState;
use otg_servo::servo::{CycleStats, Scenario, ServoController, Simulation, tool_pose};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map_or(
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/paper.toml"),
        |s| s.as_str(),
    );
    let repeats: usize = args.get(2).map_or(Ok(4), |s| s.parse())?;
    let sc = Scenario::load(path)?;
    eprintln!("recording {} ({} cycles)...", sc.name, sc.cycles());
    let mut sim = Simulation::new(&sc)?;
    let q0 = sim.start_configuration();
    let cycles = sim.record()?;
    let tool = sc.model.frame_id(&sc.osc.tool_frame)?;
    let start = tool_pose(&sc.model, tool, &q0)?;
    let n = cycles.len() * repeats;
    let (mut sup, mut otg, mut osc, mut all) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut mismatches = 0;
    for _ in 0..repeats {
        let mut controller = ServoController::new(&sc, &start, &q0)?;
        let mut joint = JointState::at_rest(&q0);
        for c in &cycles {
            joint.q.copy_from_slice(&c.q);
            joint.v.copy_from_slice(&c.v);
            let out = controller.cycle(c.time, c.measurement.as_ref(), &joint);
            if out.tau != c.tau {
                mismatches += 1;
            }
            sup.push(out.times.supervisor_us);
            otg.push(out.times.otg_us);
            osc.push(out.times.osc_us);
            all.push(out.times.control_us);
        }
    }
    println!(
        "{n} cycles of `{}` ({repeats} replays), replay mismatches: {mismatches}",
        sc.name
    );
    println!(
        "| stage | mean µs | p99 µs | p99.9 µs | max µs | mean / 1 ms |\n|---|---|---|---|---|---|"
    );
    for (name, v) in [
        ("supervisor", &sup),
        ("OTG (3 DOF)", &otg),
        ("model + QP (osc)", &osc),
        ("control part (sum)", &all),
    ] {
        let s = CycleStats::of(v);
        println!(
            "| {name} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} % |",
            s.mean,
            s.p99,
            s.p999,
            s.max,
            s.mean / 10.0
        );
    }
    Ok(())
}
