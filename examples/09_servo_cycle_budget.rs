//! Cycle budget of the control part (supervisor + OTG + model update + QP) over ≥ 100 000
//! cycles of the paper scenario: the 25 s run is recorded once in simulated time, then its
//! inputs are replayed 4× through fresh controllers; prints mean, p99, p99.9 and max per
//! stage (supervisor, Cartesian OTG, the controller's model update, its QP, the whole control
//! part) against the 1 ms cycle, and where the slowest cycles of the whole control part spent
//! their time.
//!
//! Peer, side by side in the same run: rsruckig's `Ruckig<6>` fed, every cycle, the same
//! 6-DOF input as our Cartesian OTG (the OTG state of the previous cycle, the supervisor's
//! position target and the orientation target in the same exponential coordinates, the same
//! limits B, time synchronisation). Ours includes the coordinate conversion to the
//! `CartesianReference` (left Jacobian of SO(3)); rsruckig's figure is its `update` alone.
//!
//! Wall-clock times include whatever the OS did meanwhile (on a shared machine without real-time
//! priority, preemption). The control part is therefore also measured in the thread's CPU time
//! (`CLOCK_THREAD_CPUTIME_ID`, read around the same call, each read a system call of ~0.3 µs);
//! a cycle whose wall time exceeds its CPU time by more than 50 µs counts as *preempted*.
//!
//! The measuring thread asks for `SCHED_FIFO` priority 80 first, as a real 1 kHz controller
//! runs (`OTG_SERVO_RT_PRIORITY=<1..99>` sets another, `0` keeps normal scheduling); it prints
//! whether the OS granted it (it needs root or `CAP_SYS_NICE`).
//!
//! `cargo run --profile test-opt --example 09_servo_cycle_budget [-- SCENARIO [REPEATS]]`

use std::time::Instant;

use otg_servo::osc::JointState;
use otg_servo::otg::cartesian::orientation_coordinates;
use otg_servo::servo::realtime::set_realtime_priority;
use otg_servo::servo::{CycleStats, Scenario, ServoController, Simulation, tool_pose};
use rsruckig::prelude::{
    DataArrayOrVec, InputParameter, OutputParameter, Ruckig, Synchronization, ThrowErrorHandler,
};

/// The calling thread's CPU time [µs].
fn thread_cpu_us() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant Linux supports.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as f64 * 1e6 + ts.tv_nsec as f64 * 1e-3
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map_or(
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/paper.toml"),
        |s| s.as_str(),
    );
    let repeats: usize = args.get(2).map_or(Ok(4), |s| s.parse())?;
    let priority: i32 = std::env::var("OTG_SERVO_RT_PRIORITY").map_or(Ok(80), |s| s.parse())?;
    let sc = Scenario::load(path)?;
    eprintln!("recording {} ({} cycles)...", sc.name, sc.cycles());
    let mut sim = Simulation::new(&sc)?;
    let q0 = sim.start_configuration();
    let cycles = sim.record()?;
    let tool = sc.model.frame_id(&sc.osc.tool_frame)?;
    let start = tool_pose(&sc.model, tool, &q0)?;
    let n = cycles.len() * repeats;
    let mut cpu = Vec::with_capacity(n);
    let (mut sup, mut otg, mut model, mut qp, mut all, mut peer) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut mismatches = 0;
    let mut peer_errors = 0;
    // The OTG input of the slowest OTG cycle (a CLI input line, for `10_otg_tail replay`).
    let mut slowest: (f64, serde_json::Value) = (f64::NEG_INFINITY, serde_json::Value::Null);
    let limits = &sc.supervisor.limits.axes;
    let rot = &sc.orientation.limits;
    let mut input = InputParameter::<6>::new(None);
    input.max_velocity = DataArrayOrVec::Stack(std::array::from_fn(|k| {
        if k < 3 {
            limits[k].max_velocity
        } else {
            rot[k - 3].max_velocity
        }
    }));
    input.max_acceleration = DataArrayOrVec::Stack(std::array::from_fn(|k| {
        if k < 3 {
            limits[k].max_acceleration
        } else {
            rot[k - 3].max_acceleration
        }
    }));
    input.max_jerk = DataArrayOrVec::Stack(std::array::from_fn(|k| {
        if k < 3 {
            limits[k].max_jerk
        } else {
            rot[k - 3].max_jerk
        }
    }));
    input.synchronization = Synchronization::Time;
    let scheduling = if priority == 0 {
        "normal scheduling (OTG_SERVO_RT_PRIORITY=0)".to_string()
    } else {
        match set_realtime_priority(priority) {
            Ok(()) => format!("SCHED_FIFO {priority}"),
            Err(e) => format!("normal scheduling (SCHED_FIFO {priority} refused: {e})"),
        }
    };
    for _ in 0..repeats {
        let mut controller = ServoController::new(&sc, &start, &q0)?;
        let mut joint = JointState::at_rest(&q0);
        let mut ruckig = Ruckig::<6, ThrowErrorHandler>::new(None, sc.supervisor.cycle_time);
        let mut ruckig_out = OutputParameter::<6>::new(None);
        let reference = controller.otg().config().reference_orientation;
        for c in &cycles {
            joint.q.copy_from_slice(&c.q);
            joint.v.copy_from_slice(&c.v);
            // The OTG state before this cycle (its last output).
            let prev = controller.otg().output();
            input.current_position = DataArrayOrVec::Stack(prev.new_position);
            input.current_velocity = DataArrayOrVec::Stack(prev.new_velocity);
            input.current_acceleration = DataArrayOrVec::Stack(prev.new_acceleration);
            let c0 = thread_cpu_us();
            let out = controller.cycle(c.time, c.measurement.as_ref(), &joint);
            cpu.push(thread_cpu_us() - c0);
            if out.tau != c.tau {
                mismatches += 1;
            }
            sup.push(out.times.supervisor_us);
            otg.push(out.times.otg_us);
            model.push(out.times.model_us);
            qp.push(out.times.qp_us);
            all.push(out.times.control_us);
            // The peer on the same input.
            let theta = orientation_coordinates(&out.orientation_target, &reference);
            let p = out.command.position;
            let v = out.command.velocity;
            input.target_position =
                DataArrayOrVec::Stack([p.x, p.y, p.z, theta.x, theta.y, theta.z]);
            input.target_velocity = DataArrayOrVec::Stack([v.x, v.y, v.z, 0.0, 0.0, 0.0]);
            let t0 = Instant::now();
            let r = ruckig.update(&input, &mut ruckig_out);
            peer.push(t0.elapsed().as_secs_f64() * 1e6);
            if out.times.otg_us > slowest.0 {
                let a = |x: &DataArrayOrVec<f64, 6>| x.iter().copied().collect::<Vec<f64>>();
                slowest = (
                    out.times.otg_us,
                    serde_json::json!({
                        "current_position": a(&input.current_position),
                        "current_velocity": a(&input.current_velocity),
                        "current_acceleration": a(&input.current_acceleration),
                        "target_position": a(&input.target_position),
                        "target_velocity": a(&input.target_velocity),
                        "max_velocity": a(&input.max_velocity),
                        "max_acceleration": a(&input.max_acceleration),
                        "max_jerk": a(&input.max_jerk),
                        "synchronization": "time",
                    }),
                );
            }
            if r.is_err() {
                peer_errors += 1;
            }
        }
    }
    println!(
        "{n} cycles of `{}` ({repeats} replays, {scheduling}), replay mismatches: {mismatches}",
        sc.name
    );
    println!(
        "| stage | mean µs | p99 µs | p99.9 µs | max µs | mean / 1 ms |\n|---|---|---|---|---|---|"
    );
    for (name, v) in [
        ("supervisor", &sup),
        ("Cartesian OTG (6 DOF, ours)", &otg),
        ("peer: rsruckig Ruckig<6>::update, same inputs", &peer),
        ("model update (osc)", &model),
        ("QP: assembly + solve (osc)", &qp),
        ("control part (sum)", &all),
        ("control part, thread CPU time", &cpu),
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
    let preempted: Vec<usize> = (0..all.len()).filter(|&i| all[i] - cpu[i] > 50.0).collect();
    let worst = preempted
        .iter()
        .map(|&i| all[i] - cpu[i])
        .fold(0.0, f64::max);
    println!(
        "preempted cycles (wall − CPU > 50 µs): {} of {n}, largest difference {worst:.1} µs",
        preempted.len()
    );
    // Attribution of the tail: the slowest 0.1 % of cycles of the whole control part, and the
    // share of each stage in them.
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_by(|&i, &j| all[j].total_cmp(&all[i]));
    let tail = &order[..(all.len() / 1000).max(1)];
    let share = |v: &[f64]| tail.iter().map(|&i| v[i]).sum::<f64>() / tail.len() as f64;
    println!(
        "slowest {} cycles (control part ≥ {:.1} µs), mean µs per stage: supervisor {:.1}, \
         OTG {:.1}, model {:.1}, QP {:.1}, total {:.1}",
        tail.len(),
        tail.last().map_or(0.0, |&i| all[i]),
        share(&sup),
        share(&otg),
        share(&model),
        share(&qp),
        share(&all)
    );
    let (a, b) = (CycleStats::of(&otg), CycleStats::of(&peer));
    println!(
        "OTG ours / rsruckig: mean {:.2}, p99 {:.2}, p99.9 {:.2}, max {:.2} (rsruckig errors: {peer_errors})",
        a.mean / b.mean,
        a.p99 / b.p99,
        a.p999 / b.p999,
        a.max / b.max
    );
    println!(
        "slowest OTG cycle ({:.1} µs; replay it alone with `10_otg_tail replay '<line>'`):\n{}",
        slowest.0, slowest.1
    );
    Ok(())
}
