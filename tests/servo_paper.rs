#![cfg(feature = "vision")]
//! The paper scenario end to end (25 s, camera covered at 6.515 s): every summary field has a
//! bound, so a regression of any stage fails here.
//!
//! `ball_rms_mm` bound: the scripted human's jumps (0.08–0.18 m in 0.15 s: peak 2.25 m/s,
//! 46 m/s²) exceed the limits B (1 m/s, 5 m/s², 50 m/s³) by design, so the OTG lags the ball
//! by up to a jump length while they last; between jumps the lag is the vision latency
//! (13 ms + up to one frame, compensated by the measured velocity) plus the depth noise of
//! the 0.2 m-baseline rig at ~2.5 m (a few mm). Measured: 37 mm; bound 55 mm.

mod servo_support;

#[test]
fn paper_scenario_summary_is_within_its_bounds() {
    let sc = servo_support::scenario("paper");
    let (_, s) = servo_support::run(&sc);
    println!("{}", serde_json::to_string_pretty(&s).unwrap());
    let t = sc.supervisor.cycle_time;
    assert_eq!(s.cycles, 25_000);
    assert!((s.duration_s - 25.0).abs() < 1e-9);
    assert!(
        s.tracking_rms_mm < 0.5,
        "tracking RMS {} mm",
        s.tracking_rms_mm
    );
    assert!(
        s.tracking_max_mm < 2.0,
        "tracking max {} mm",
        s.tracking_max_mm
    );
    assert!(s.ball_rms_mm < 55.0, "ball RMS {} mm", s.ball_rms_mm);
    // Orientation: the paper scenario holds the start orientation (tracking = safe = 0), so the
    // OTG's orientation DOFs stay at rest and the tool keeps its orientation within the
    // controller's tracking error (measured 0.003 mrad RMS, 0.010 mrad max).
    assert_eq!(s.scenario, "paper");
    assert!(
        s.orientation_rms_mrad < 0.5,
        "orientation RMS {} mrad",
        s.orientation_rms_mrad
    );
    assert!(
        s.orientation_max_mrad < 2.0,
        "orientation max {} mrad",
        s.orientation_max_mrad
    );
    assert!(s.final_orientation_error_mrad < 2.0);
    assert!(s.max_orientation_jerk_ratio <= 1.0 + 1e-9);
    assert!(s.max_orientation_velocity_ratio <= 1.0 + 1e-9);
    assert!(s.max_orientation_acceleration_ratio <= 1.0 + 1e-9);
    assert!(
        s.ball_rms_cycles > 15_000,
        "{} tracking cycles",
        s.ball_rms_cycles
    );
    assert!(
        s.max_jerk_ratio <= 1.0 + 1e-9,
        "jerk ratio {}",
        s.max_jerk_ratio
    );
    assert!(s.max_velocity_ratio <= 1.0 + 1e-9);
    assert!(s.max_acceleration_ratio <= 1.0 + 1e-9);
    assert!(
        s.max_torque_ratio < 0.6,
        "torque ratio {}",
        s.max_torque_ratio
    );
    assert_eq!(s.torque_saturations, 0);
    assert!(
        s.min_joint_margin_rad > 0.05,
        "joint margin {}",
        s.min_joint_margin_rad
    );
    // No obstacles in the paper scenario: the distance is the controller's self-collision pairs,
    // kept above its safety distance.
    let d = s
        .min_obstacle_distance_m
        .expect("self-collision pairs within influence");
    assert!(d > sc.osc.collision.safety_distance, "min distance {d} m");
    assert_eq!(s.min_scene_obstacle_distance_m, None, "no scene obstacles");
    assert_eq!(s.obstacle_contact_cycles, 0);
    assert_eq!(s.workspace_violations, 0);
    assert_eq!(s.tool_workspace_violations, 0);
    // OTG fallbacks (e.g. unsynchronized profiles, within B): none since session 2's step-2
    // fixes (24 before them with the 6-DOF Cartesian OTG, 378 with the former position-only
    // Otg<3>; the inputs that fell back are pinned in tests/otg_regressions.rs).
    assert_eq!(s.otg_failures, 0, "{} OTG fallbacks", s.otg_failures);
    assert_eq!(s.qp_fallbacks, 0);
    // 60 Hz for 25 s (the first frame teaches the colour model); 1.485 s covered ≈ 89 frames.
    assert!(s.vision_valid + s.vision_invalid >= 1495);
    assert!(
        (88..=91).contains(&s.vision_invalid),
        "{} invalid",
        s.vision_invalid
    );
    assert_eq!(s.safety_events.len(), 1, "{:?}", s.safety_events);
    let e = &s.safety_events[0];
    assert!(e.t_s >= 6.515 && e.t_s <= 6.515 + sc.supervisor.watchdog_timeout + t + 1e-9);
    assert_eq!(e.reason, "invalid");
    let reached = e.safe_reached_s.expect("safe position reached");
    let (actual, predicted) = (reached - e.t_s, e.predicted_s - e.t_s);
    assert!(
        (actual - predicted).abs() <= 0.05 * predicted,
        "{actual} s vs {predicted} s"
    );
    let back = e.recovered_s.expect("tracking resumed");
    assert!((8.0..=8.2).contains(&back), "resumed at {back} s");
    // Cycle times are measured, not asserted against a budget (see benches/cycle.rs); they must
    // be consistent statistics.
    for c in [
        s.cycle_us,
        s.otg_us,
        s.model_us,
        s.qp_us,
        s.plant_us,
        s.vision_us,
    ] {
        assert!(c.mean > 0.0 && c.p99 <= c.p999 && c.p999 <= c.max && c.mean <= c.max);
    }
    // The stages add up to at most the whole control part (they are timed inside it).
    assert!(s.otg_us.mean + s.model_us.mean + s.qp_us.mean <= s.cycle_us.mean * (1.0 + 1e-9));
}
