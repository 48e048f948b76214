//! Watchdog timing: a measurement stream that stops at t0 switches the verdict at
//! t0 + watchdog_timeout (± one cycle), measured on the control clock, and the OTG reaches the
//! safe pose in the time it predicted at the switch. The paper's safe position is the default of
//! the example and is reachable by the KUKA LWR IV.
//!
//! The OTG is the `rsruckig` stand-in (see `target_common`) until the project's `otg` is merged.

mod target_common;

use nalgebra::Vector3;
use otg_servo::Real;
use otg_servo::target::{
    FaultReason, MotionState, SafeStatePolicy, Supervisor, SupervisorConfig, Verdict,
};
use target_common::{ProjectOtg, StandInOtg, Stream, T, TestOtg, meas};

const EXAMPLE: &str = include_str!("../examples/supervisor.toml");
const SAFE_MM: [Real; 3] = [-449.718, 0.000, 531.362];

#[test]
fn verdict_switches_at_the_timeout_and_the_safe_pose_is_reached_as_predicted() {
    watchdog_with("otg", ProjectOtg::new);
    watchdog_with("rsruckig", StandInOtg::new);
}

fn watchdog_with<O: TestOtg>(label: &str, make: impl Fn(&SupervisorConfig, &MotionState) -> O) {
    let config = SupervisorConfig::from_toml_str(EXAMPLE).unwrap();
    let timeout = config.watchdog_timeout;
    let safe = Vector3::from(SAFE_MM) / 1000.0;
    // The ball moves at 0.3 m/s along y around (−0.2, 0, 0.7) until the camera is covered.
    for &t0 in &[2.0, 2.0071, 2.5133] {
        let stream = Stream::default().frames(0.0, t0, 0.004, |_, t| {
            let y = 0.3 * (t - 1.0);
            Some(meas(t, [-0.2, y.clamp(-0.5, 0.5), 0.7], [0.0, 0.3, 0.0]))
        });
        // The last frame is seen by the control loop in the first cycle at or after its hand-over.
        let handed = stream.items.last().map(|(t, _)| *t).unwrap();
        let last_arrival = (handed / T - 1e-9).ceil() * T;
        let start = MotionState::at_rest(safe);
        let mut otg = make(&config, &start);
        let mut sup = Supervisor::new(config.clone());
        let mut state = start;
        let mut switch = None;
        let mut predicted_arrival = None;
        let mut reached = None;
        for i in 0..6000 {
            let now = i as Real * T;
            let cmd = sup.update(now, stream.latest(now), &state);
            state = otg.step(&cmd.position, &cmd.velocity);
            if now > 1.0 && switch.is_none() && cmd.verdict == Verdict::Safe(FaultReason::Stale) {
                switch = Some(now);
                // The trajectory computed in this cycle ends at the safe pose at rest.
                assert!(otg.recalculated());
                assert_eq!(cmd.position, safe);
                predicted_arrival = Some(now - T + otg.duration());
            }
            if switch.is_some()
                && reached.is_none()
                && (state.position - safe).norm() < 1e-8
                && state.velocity.norm() < 1e-8
            {
                reached = Some(now);
            }
        }
        let switch = switch.expect("the watchdog fired");
        assert!(
            (switch - (last_arrival + timeout)).abs() <= T + 1e-9,
            "t0 {t0}: last frame {last_arrival}, switch {switch}"
        );
        let (predicted, reached) = (
            predicted_arrival.unwrap(),
            reached.expect("safe pose reached"),
        );
        assert!(
            (reached - predicted).abs() <= T + 1e-9,
            "t0 {t0}: predicted {predicted}, reached {reached}"
        );
        eprintln!(
            "{label}: stream stops at {last_arrival:.4} s → safe at {switch:.3} s, safe pose reached at \
             {reached:.3} s (predicted {predicted:.4} s, {:.3} s after the switch)",
            reached - switch
        );
    }
}

#[test]
fn a_hung_vision_thread_is_caught_by_the_control_clock() {
    // The vision thread keeps handing over the same (last) measurement: no new capture time.
    let config = SupervisorConfig::from_toml_str(EXAMPLE).unwrap();
    let frozen = meas(0.5, [-0.2, 0.0, 0.7], [0.0; 3]);
    let mut sup = Supervisor::new(config.clone());
    let state = MotionState::at_rest(Vector3::new(-0.2, 0.0, 0.7));
    let mut first_safe = None;
    for i in 500..1000 {
        let now = i as Real * T;
        let cmd = sup.update(now, Some(&frozen), &state);
        if cmd.verdict == Verdict::Tracking {
            assert!(
                first_safe.is_none(),
                "returned to tracking on a frozen stream"
            );
        }
        if first_safe.is_none() && cmd.verdict == Verdict::Safe(FaultReason::Stale) {
            first_safe = Some(now);
        }
    }
    let t = first_safe.expect("watchdog fired");
    assert!(
        (t - (0.5 + config.watchdog_timeout)).abs() <= T + 1e-9,
        "{t}"
    );
}

/// The example's default safe position is the paper's, and the LWR reaches it with the tool
/// pointing down and every joint inside its limits (planar inverse kinematics of the
/// shoulder (A2) – elbow (A3) – wrist (A5) chain with E1 = A4 = A6 = 0, checked by forward
/// kinematics; axes and limits from FACTS §4).
#[test]
fn paper_safe_position_is_the_default_and_reachable_by_the_lwr() {
    let config = SupervisorConfig::from_toml_str(EXAMPLE).unwrap();
    let safe = Vector3::from(SAFE_MM) / 1000.0;
    match config.safe_state {
        SafeStatePolicy::SafePose(p) => assert!((p - safe).norm() < 1e-12),
        other => panic!("example safe state {other:?}"),
    }
    assert!(config.workspace.contains(&safe, 0.0));
    // LWR IV: shoulder at z = 0.3105, upper arm 0.40, forearm 0.39, flange 0.078 (FACTS §4).
    let (shoulder, l1, l2, flange) = (0.3105, 0.40, 0.39, 0.078);
    // Tool pointing down: the wrist centre is above the flange point. A1 turns the arm plane
    // to contain the point; work in that plane (radial r, height h above the shoulder).
    let wrist = safe + Vector3::new(0.0, 0.0, flange);
    // A1 turns the arm plane to contain the point, within ±90° (the arm then leans backwards
    // when the point is behind): signed radial coordinate `rs`, height `h` above the shoulder.
    let mut a1 = wrist.y.atan2(wrist.x);
    let mut rs = wrist.x.hypot(wrist.y);
    if a1.abs() > std::f64::consts::FRAC_PI_2 {
        a1 -= a1.signum() * std::f64::consts::PI;
        rs = -rs;
    }
    let h = wrist.z - shoulder;
    let cos_q4 = (rs * rs + h * h - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    assert!(cos_q4.abs() <= 1.0, "out of reach");
    let wrap = |x: Real| {
        (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    let deg = |x: Real| x.to_degrees();
    // Both elbow solutions; joint angles from vertical: upper arm q2, forearm q2 + q4,
    // tool q2 + q4 + q6 = π (pointing down).
    let solutions = [1.0, -1.0].map(|sign: Real| {
        let q4 = sign * cos_q4.acos();
        let q2 = rs.atan2(h) - (l2 * q4.sin()).atan2(l1 + l2 * q4.cos());
        let q6 = wrap(std::f64::consts::PI - (q2 + q4));
        (q2, q4, q6)
    });
    let within = |&(q2, q4, q6): &(Real, Real, Real)| {
        deg(a1).abs() <= 170.0 && [q2, q4, q6].iter().all(|q| deg(*q).abs() <= 120.0)
    };
    let &(q2, q4, q6) = solutions
        .iter()
        .find(|s| within(s))
        .unwrap_or_else(|| panic!("no solution within the joint limits: {solutions:?}"));
    // Forward kinematics in the plane.
    let th = q2 + q4 + q6;
    let rad = l1 * q2.sin() + l2 * (q2 + q4).sin() + flange * th.sin();
    let z = shoulder + l1 * q2.cos() + l2 * (q2 + q4).cos() + flange * th.cos();
    let fk = Vector3::new(rad * a1.cos(), rad * a1.sin(), z);
    assert!((fk - safe).norm() < 1e-9, "fk {fk} vs {safe}");
    let a1_used = a1;
    eprintln!(
        "LWR at the safe position: A1 {:.1}°, A2 {:.1}°, A3 {:.1}°, A5 {:.1}° (E1 = A4 = A6 = 0)",
        deg(a1_used),
        deg(q2),
        deg(q4),
        deg(q6)
    );
}
