#![cfg(feature = "vision")]
//! Allocations of the control part of the cycle, counted by a global allocator armed on this
//! thread only, over the cycles of a recorded closed-loop run replayed through a fresh
//! controller: supervisor + OTG + glue allocate nothing; the QP controller allocates nothing on
//! its exact paths (unconstrained, active set) and, on the cycles that need clarabel, only what
//! clarabel's `solve` allocates for its internal timers (one allocation per solve).

mod alloc_support;
mod servo_support;

use alloc_support::allocations;

use otg_servo::osc::{JointState, QpPath};
use otg_servo::servo::{ServoController, Simulation, inverse_kinematics, tool_pose};

#[test]
fn the_control_part_does_not_allocate() {
    let mut sc = servo_support::scenario("smoke");
    sc.duration = 2.0;
    // Record a closed-loop run (the measurements and joint states the loop saw).
    let mut sim = Simulation::new(&sc).expect("simulation");
    let q0 = sim.start_configuration();
    let cycles = sim.record().expect("run");
    let model = &sc.model;
    let tool = model.frame_id(&sc.osc.tool_frame).unwrap();
    let q = inverse_kinematics(
        model,
        tool,
        &sc.q_seed,
        &sc.supervisor.initial_state.position,
    )
    .unwrap();
    assert_eq!(q, q0);
    let start = tool_pose(model, tool, &q0).unwrap();
    let mut controller = ServoController::new(&sc, &start, &q0).unwrap();
    let mut joint = JointState::at_rest(&q0);
    let (mut plan_allocations, mut osc_allocations, mut clarabel_cycles) = (0, 0, 0);
    for (k, c) in cycles.iter().enumerate() {
        joint.q.copy_from_slice(&c.q);
        joint.v.copy_from_slice(&c.v);
        let counted = k >= 10;
        let mut reference = None;
        let n = allocations(|| reference = Some(controller.plan(c.time, c.measurement.as_ref()).2));
        let reference = reference.expect("planned");
        plan_allocations += if counted { n } else { 0 };
        let mut tau = None;
        let n = allocations(|| tau = Some(controller.control(&reference, &joint).1));
        let tau = tau.expect("controlled");
        if counted {
            // Only clarabel's `solve` may allocate (once per call, its timers); the exact
            // unconstrained and active-set paths of the QP must not.
            if controller.osc().report().path == QpPath::Clarabel {
                clarabel_cycles += 1;
                osc_allocations += n;
            } else {
                assert_eq!(n, 0, "cycle {k}: {n} allocations without clarabel");
            }
        }
        // The replay reproduces the closed loop exactly.
        assert_eq!(tau, c.tau, "cycle {k}");
    }
    let n = cycles.len() - 10;
    assert_eq!(
        plan_allocations, 0,
        "supervisor + OTG: {plan_allocations} allocations in {n} cycles"
    );
    println!(
        "controller: {osc_allocations} allocations in {clarabel_cycles} clarabel cycles of {n}"
    );
    assert!(
        osc_allocations <= clarabel_cycles,
        "controller: {osc_allocations} allocations in {clarabel_cycles} clarabel solves"
    );
}

/// Counts the heap operations of every control cycle in the real-time control thread.
struct CountingHook {
    /// (allocations, heap operations) per cycle, reserved at set-up.
    counts: Vec<(usize, usize)>,
}

impl otg_servo::servo::realtime::CycleHook for CountingHook {
    fn around(&mut self, cycle: &mut dyn FnMut()) {
        let ((), c) = alloc_support::count(cycle);
        self.counts.push((c.allocations, c.heap_operations()));
    }
}

#[test]
fn the_real_time_control_thread_does_not_allocate() {
    use otg_servo::servo::realtime::{RealtimeConfig, run_with};
    let mut sc = servo_support::scenario("smoke");
    sc.duration = 2.0;
    sc.faults.clear();
    let config = RealtimeConfig {
        duration: sc.duration,
        measurements_after: None,
        timeout: 30.0,
        priority: None,
    };
    let hook = CountingHook {
        counts: Vec::with_capacity(40_000),
    };
    let (run, hook) = run_with(&sc, &config, hook).expect("real-time run");
    let n = hook.counts.len();
    println!(
        "real time: {n} control cycles ({} overruns, {} missed commands, {} received \
         measurements), heap operations of the first 10: {:?}",
        run.overruns,
        run.missed_commands,
        run.received,
        &hook.counts[..10.min(n)]
    );
    // One hook call per control cycle, and the reports follow the same cycles.
    assert_eq!(n, run.lateness_us.len());
    assert!(n >= 100 && run.reports.len() + 1 >= n);
    assert!(run.received > 0, "no measurement reached the controller");
    let (mut clarabel_cycles, mut clarabel_allocations) = (0, 0);
    for (k, (r, (allocations, operations))) in run.reports.iter().zip(&hook.counts).enumerate() {
        if k < 10 {
            continue;
        }
        if r.control.qp_path == QpPath::Clarabel {
            clarabel_cycles += 1;
            clarabel_allocations += allocations;
            assert!(*allocations <= 1, "cycle {k}: {allocations} allocations");
        } else {
            assert_eq!(*operations, 0, "cycle {k}: {operations} heap operations");
        }
    }
    println!("{clarabel_allocations} allocations in {clarabel_cycles} clarabel cycles");
}
