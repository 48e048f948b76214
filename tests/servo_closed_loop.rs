#![cfg(feature = "vision")]
//! The closed loop in rapier on the smoke scenario (3 s, camera covered at 1.515 s for 0.685 s):
//! tracking, the switch to the safe state (a position and a tool tilt of 0.25 rad), the arrival
//! in the OTG-predicted time, recovery, limits, and bit-identical reruns.

mod servo_support;

use nalgebra::UnitQuaternion;
use otg_servo::target::{FaultReason, Verdict};
use servo_support::{run, scenario};

#[test]
fn smoke_scenario_tracks_switches_to_safe_and_recovers_within_limits() {
    let sc = scenario("smoke");
    let (reports, s) = run(&sc);
    println!("{}", serde_json::to_string_pretty(&s).unwrap());
    let t = sc.supervisor.cycle_time;
    assert_eq!(s.cycles, 3000);
    // Tool vs OTG reference: the QP controller follows the jerk-limited reference closely
    // (measured 0.03 mm RMS, 0.07 mm max with the 6-DOF OTG; 0.45 / 2.5 mm with the former
    // position-only OTG).
    assert!(
        s.tracking_rms_mm < 1.0,
        "tracking RMS {} mm",
        s.tracking_rms_mm
    );
    assert!(
        s.tracking_max_mm < 5.0,
        "tracking max {} mm",
        s.tracking_max_mm
    );
    // Eqn (4): jerk, acceleration and velocity of the OTG output within B every cycle.
    assert!(
        s.max_jerk_ratio <= 1.0 + 1e-9,
        "jerk ratio {}",
        s.max_jerk_ratio
    );
    assert!(s.max_acceleration_ratio <= 1.0 + 1e-9);
    assert!(s.max_velocity_ratio <= 1.0 + 1e-9);
    // Torque and joint limits never reached, nothing hit, workspace kept.
    assert!(
        s.max_torque_ratio < 1.0,
        "torque ratio {}",
        s.max_torque_ratio
    );
    assert_eq!(s.torque_saturations, 0);
    assert!(
        s.min_joint_margin_rad > 0.05,
        "joint margin {}",
        s.min_joint_margin_rad
    );
    // The smoke scenario has a post beside the ball's box (plant + controller): never touched.
    assert_eq!(sc.obstacles.len(), 1);
    assert_eq!(s.obstacle_contact_cycles, 0);
    assert_eq!(s.workspace_violations, 0);
    assert_eq!(s.tool_workspace_violations, 0);
    // The OTG's step 2 occasionally falls back to unsynchronized profiles (a known limit of the
    // otg stage, reported); the output stays within B (checked above).
    assert!(s.otg_failures <= 100, "{} OTG fallbacks", s.otg_failures);
    assert_eq!(s.qp_fallbacks, 0);
    // The covered camera: exactly one safety event, switched within watchdog + 1 cycle of the
    // cover, because of invalid measurements.
    assert_eq!(s.safety_events.len(), 1, "{:?}", s.safety_events);
    let e = &s.safety_events[0];
    let cover = sc.faults[0];
    assert!(
        e.t_s >= cover.start,
        "switched at {} before the cover",
        e.t_s
    );
    assert!(
        e.t_s <= cover.start + sc.supervisor.watchdog_timeout + t + 1e-9,
        "switched at {} s, cover at {} s",
        e.t_s,
        cover.start
    );
    assert_eq!(e.verdict, "safe");
    // The safe position is reached in the time the OTG predicted at the switch (± 5 %).
    let reached = e.safe_reached_s.expect("safe position reached");
    let predicted = e.predicted_s - e.t_s;
    let actual = reached - e.t_s;
    assert!(
        (actual - predicted).abs() <= 0.05 * predicted,
        "reached after {actual} s, predicted {predicted} s"
    );
    // The tool is really there: within 2 mm of the safe position when the OTG arrives.
    let at = reports
        .iter()
        .find(|r| (r.time - reached).abs() < 0.5 * t)
        .expect("cycle of arrival");
    let safe = nalgebra::Vector3::new(-0.449718, 0.0, 0.531362);
    assert!((at.tool_position - safe).norm() < 2e-3);
    // Orientation: the safe state tilts the tool by `orientation.safe` (0.25 rad about base y)
    // relative to the start orientation, and tracking tilts it back; the tool follows the
    // jerk-limited orientation reference (measured 0.07 mrad max) and is at the safe
    // orientation when the OTG arrives.
    assert!(
        (sc.orientation.safe.norm() - 0.25).abs() < 1e-12,
        "the smoke scenario changes the orientation"
    );
    let start_rot = reports[0].tool_orientation;
    let safe_rot = UnitQuaternion::from_scaled_axis(sc.orientation.safe) * start_rot;
    let tilt = at.tool_orientation.angle_to(&safe_rot);
    assert!(
        tilt < 2e-3,
        "{tilt} rad from the safe orientation at arrival"
    );
    assert!(
        s.orientation_max_mrad < 5.0,
        "orientation error {} mrad",
        s.orientation_max_mrad
    );
    assert!(s.orientation_rms_mrad < 1.0);
    assert!(
        s.max_orientation_jerk_ratio <= 1.0 + 1e-9,
        "orientation jerk ratio {}",
        s.max_orientation_jerk_ratio
    );
    assert!(s.max_orientation_acceleration_ratio <= 1.0 + 1e-9);
    assert!(s.max_orientation_velocity_ratio <= 1.0 + 1e-9);
    // The orientation really moved (by the full tilt, twice: to safe at the start for lack of
    // a measurement and at the cover, back at each recovery).
    assert!(s.max_orientation_velocity_ratio > 0.5);
    let back_rot = reports
        .last()
        .map(|r| r.tool_orientation.angle_to(&start_rot));
    assert!(
        back_rot.is_some_and(|a| a < 2e-3),
        "end orientation {back_rot:?} rad from the tracking orientation"
    );
    assert!(s.final_orientation_error_mrad < 2.0);
    // Recovery after the cover is removed: tracking resumes within the recovery time plus a
    // few frames, and stays.
    let back = e.recovered_s.expect("tracking resumed");
    assert!(back >= cover.end, "resumed at {back} s while covered");
    assert!(back <= cover.end + 0.2, "resumed only at {back} s");
    let last = reports.last().expect("reports");
    assert!(matches!(
        last.control.command.verdict,
        Verdict::Tracking | Verdict::Clamped
    ));
    // Before the first measurement the supervisor holds the safe state for lack of one.
    assert_eq!(
        reports[0].control.command.verdict,
        Verdict::Safe(FaultReason::NoMeasurement)
    );
    // Vision: 60 Hz for 3 s; the frames seen while covered are the invalid ones.
    assert!(s.vision_valid + s.vision_invalid >= 175);
    let covered_frames = ((cover.end - cover.start) * 60.0).ceil() as usize;
    assert!(
        s.vision_invalid <= covered_frames + 1,
        "{} invalid",
        s.vision_invalid
    );
    assert!(
        s.vision_invalid + 1 >= covered_frames,
        "{} invalid",
        s.vision_invalid
    );
}

#[test]
fn two_simulated_runs_give_bit_identical_reports() {
    let mut sc = scenario("smoke");
    sc.duration = 1.0;
    let (a, _) = run(&sc);
    let (b, _) = run(&sc);
    assert_eq!(a.len(), 1000);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.without_times(), y.without_times(), "cycle {}", x.cycle);
    }
    // And the run did something: the robot moved.
    let moved = (a[999].tool_position - a[0].tool_position).norm();
    assert!(moved > 0.01, "moved only {moved} m");
}
