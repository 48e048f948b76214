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
