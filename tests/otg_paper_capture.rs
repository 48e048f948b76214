#![cfg(feature = "vision")]
//! Captures the OTG inputs of the paper scenario's fallback cycles (the supervisor + OTG part
//! of the closed loop, replayed from a recorded run), one JSON line each, in the format of the
//! `otg-servo otg` tool. Ignored (the recording runs the whole 25 s scenario, ~1 min):
//! `cargo test --profile test-opt --test otg_paper_capture -- --ignored --nocapture`.

use otg_servo::otg::OtgStatus;
use otg_servo::servo::{Scenario, ServoController, Simulation, tool_pose};

#[test]
#[ignore]
fn paper_fallback_inputs() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/paper.toml");
    let sc = Scenario::load(path).expect("paper scenario");
    let mut sim = Simulation::new(&sc).expect("simulation");
    let q0 = sim.start_configuration();
    let cycles = sim.record().expect("record");
    let tool = sc.model.frame_id(&sc.osc.tool_frame).expect("tool frame");
    let start = tool_pose(&sc.model, tool, &q0).expect("tool pose");
    let mut controller = ServoController::new(&sc, &start, &q0).expect("controller");
    let ax = &sc.supervisor.limits.axes;
    let (mut fallbacks, mut total) = (0usize, 0usize);
    for c in &cycles {
        let s = controller.motion_state();
        let (cmd, status, _, _) = controller.plan(c.time, c.measurement.as_ref());
        total += 1;
        if let OtgStatus::Fallback(k) = status {
            fallbacks += 1;
            let line = serde_json::json!({
                "id": format!("t={} {k:?}", c.time),
                "current_position": s.position.as_slice(),
                "current_velocity": s.velocity.as_slice(),
                "current_acceleration": s.acceleration.as_slice(),
                "target_position": cmd.position.as_slice(),
                "target_velocity": cmd.velocity.as_slice(),
                "max_velocity": ax.iter().map(|a| a.max_velocity).collect::<Vec<_>>(),
                "max_acceleration": ax.iter().map(|a| a.max_acceleration).collect::<Vec<_>>(),
                "max_jerk": ax.iter().map(|a| a.max_jerk).collect::<Vec<_>>(),
            });
            println!("{line}");
        }
    }
    eprintln!("paper scenario: {fallbacks} fallback cycles of {total}");
}
