#![cfg(feature = "vision")]
//! The closed loop in rapier driven *at* an obstacle (`examples/scenarios/obstacle.toml`): the
//! scripted human moves the ball along the base y axis through a post (a sphere shared by the
//! plant and the controller); the tool follows the ball until the controller's collision
//! dampers hold it off the post, then tracks again once the ball is back on the near side.
//!
//! Tolerance of the distance bound: the dampers bound the approach speed per cycle (at the
//! acceleration level, horizon 10 ms), so the distance may dip below the safety distance d_s by
//! what one horizon of the remaining approach speed covers; we allow 5 mm (measured: none,
//! 32.5 mm vs d_s = 30 mm).

mod servo_support;

use nalgebra::Vector3;
use servo_support::{run, scenario};

#[test]
fn the_tool_driven_at_an_obstacle_keeps_the_safety_distance_and_tracks_again() {
    let sc = scenario("obstacle");
    let (reports, s) = run(&sc);
    println!("{}", serde_json::to_string_pretty(&s).unwrap());
    assert_eq!(sc.obstacles.len(), 1);
    let post = sc.obstacles[0].pose.translation.vector;
    let radius = 0.04;
    let d_s = sc.osc.collision.safety_distance;
    // The run really drives the tool at the post: the ball passes through its centre and the
    // OTG reference (which knows nothing of obstacles) enters it.
    let near = |p: &Vector3<f64>| (p - post).norm();
    let ball_min = reports
        .iter()
        .map(|r| near(&r.ball))
        .fold(f64::INFINITY, f64::min);
    let reference_min = reports
        .iter()
        .map(|r| near(&r.control.reference.pose.translation.vector))
        .fold(f64::INFINITY, f64::min);
    assert!(ball_min < 0.01, "ball came only {ball_min} m near the post");
    assert!(
        reference_min < radius,
        "reference came only {reference_min} m near the post centre"
    );
    // The robot keeps the safety distance (recomputed from the measured joint positions, and
    // as seen by the controller) and never touches the post in rapier.
    let d = s
        .min_scene_obstacle_distance_m
        .expect("the post within 1 m of the robot");
    assert!(d >= d_s - 0.005, "robot-post distance {d} m, d_s {d_s} m");
    let dc = s.min_obstacle_distance_m.expect("post within influence");
    assert!(dc >= d_s - 0.005, "controller's distance {dc} m");
    assert_eq!(s.obstacle_contact_cycles, 0);
    assert_eq!(s.qp_fallbacks, 0);
    assert_eq!(s.torque_saturations, 0);
    assert!(s.max_torque_ratio < 1.0);
    assert!(s.min_joint_margin_rad > 0.05);
    assert!(s.max_jerk_ratio <= 1.0 + 1e-9);
    assert!(s.safety_events.is_empty(), "{:?}", s.safety_events);
    // While the post blocks it the tool is far from its reference (measured 119 mm) ...
    assert!(s.tracking_max_mm > 50.0, "max {} mm", s.tracking_max_mm);
    // ... and tracking resumes once the ball is back on the near side (it leaves the post's
    // influence at 2.37 s): from 3 s on the tool is on its reference again (measured 0.04 mm
    // max) and on the ball within the vision latency and noise (measured 5.4 mm RMS).
    let late: Vec<_> = reports.iter().filter(|r| r.time >= 3.0).collect();
    assert!(late.len() >= 1900);
    let late_max = late.iter().map(|r| r.tracking_error()).fold(0.0, f64::max);
    assert!(late_max < 1e-3, "tracking error {late_max} m after 3 s");
    let late_ball = (late
        .iter()
        .map(|r| (r.tool_position - r.ball).norm_squared())
        .sum::<f64>()
        / late.len() as f64)
        .sqrt();
    assert!(
        late_ball < 0.015,
        "tool vs ball RMS {late_ball} m after 3 s"
    );
    assert!(late.iter().all(|r| near(&r.ball) > radius + d_s));
}
