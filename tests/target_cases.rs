//! Table of cases → expected verdict of the supervisor (eqns (5)–(8)), plus the event log.

mod target_common;

use nalgebra::Vector3;
use otg_servo::Real;
use otg_servo::target::{
    FaultReason, MotionState, Supervisor, SupervisorConfig, TargetCommand, Verdict, brake_end,
};
use otg_servo::vision::TargetMeasurement;
use target_common::{Stream, T, config_with_safe_state, meas};

const SAFE: [Real; 3] = [-0.449718, 0.0, 0.531362];
const P: [Real; 3] = [-0.3, 0.1, 0.6];
const SAFE_POSE: &str = "policy = \"safe_pose\"\nposition = [-0.449718, 0.0, 0.531362]";
const HOLD: &str = "policy = \"hold_last\"\ngrace_period = 0.2\nthen = \"safe_pose\"\nposition = [-0.449718, 0.0, 0.531362]";

/// Runs the supervisor at 1 kHz over `[0, until]` with the OTG state frozen at `state`;
/// returns the command of every cycle.
fn run(
    config: SupervisorConfig,
    stream: &Stream,
    until: Real,
    state: MotionState,
) -> (Supervisor, Vec<TargetCommand>) {
    let mut sup = Supervisor::new(config);
    let n = (until / T).round() as usize;
    let out = (0..=n)
        .map(|i| {
            let now = i as Real * T;
            sup.update(now, stream.latest(now), &state)
        })
        .collect();
    (sup, out)
}

fn at(cmds: &[TargetCommand], t: Real) -> TargetCommand {
    cmds[(t / T).round() as usize]
}

/// Good frames at 60 Hz on [0, 1) s, 5 ms latency, target at P, with frame `bad` replaced.
fn good_with(bad: usize, replace: impl Fn(TargetMeasurement) -> TargetMeasurement) -> Stream {
    Stream::default().frames(0.0, 1.0, 0.005, |k, t| {
        let m = meas(t, P, [0.0; 3]);
        Some(if k == bad { replace(m) } else { m })
    })
}

fn rest() -> MotionState {
    MotionState::at_rest(Vector3::from(SAFE))
}

struct Case {
    name: &'static str,
    safe_state: &'static str,
    stream: Stream,
    check: Real,
    expected: Verdict,
}

#[test]
fn table_of_cases() {
    // Frame 12 is captured at 0.2 s and handed over at 0.205 s.
    let t_bad = 12.0 * target_common::T_VISION + 0.005;
    let cases = vec![
        Case {
            name: "fresh valid",
            safe_state: SAFE_POSE,
            stream: good_with(usize::MAX, |m| m),
            check: 0.5,
            expected: Verdict::Tracking,
        },
        Case {
            name: "no measurement yet",
            safe_state: SAFE_POSE,
            stream: Stream::default(),
            check: 0.5,
            expected: Verdict::Safe(FaultReason::NoMeasurement),
        },
        Case {
            name: "stale (watchdog)",
            safe_state: SAFE_POSE,
            stream: Stream::default().frames(0.0, 0.3, 0.005, |_, t| Some(meas(t, P, [0.0; 3]))),
            check: 0.5,
            expected: Verdict::Safe(FaultReason::Stale),
        },
        Case {
            name: "invalid flag",
            safe_state: SAFE_POSE,
            stream: good_with(12, |m| TargetMeasurement { valid: false, ..m }),
            check: t_bad,
            expected: Verdict::Safe(FaultReason::Invalid),
        },
        Case {
            name: "NaN position",
            safe_state: SAFE_POSE,
            stream: good_with(12, |m| TargetMeasurement {
                position: Vector3::new(Real::NAN, 0.0, 0.5),
                ..m
            }),
            check: t_bad,
            expected: Verdict::Safe(FaultReason::NonFinite),
        },
        Case {
            name: "infinite velocity",
            safe_state: SAFE_POSE,
            stream: good_with(12, |m| TargetMeasurement {
                velocity: Vector3::new(0.0, Real::INFINITY, 0.0),
                ..m
            }),
            check: t_bad,
            expected: Verdict::Safe(FaultReason::NonFinite),
        },
        Case {
            name: "outlier jump",
            safe_state: SAFE_POSE,
            stream: good_with(12, |m| TargetMeasurement {
                position: m.position + Vector3::new(0.0, 0.5, 0.0),
                ..m
            }),
            check: t_bad,
            expected: Verdict::Safe(FaultReason::Outlier),
        },
        Case {
            name: "outlier speed",
            safe_state: SAFE_POSE,
            stream: good_with(12, |m| TargetMeasurement {
                velocity: Vector3::new(10.0, 0.0, 0.0),
                ..m
            }),
            check: t_bad,
            expected: Verdict::Safe(FaultReason::Outlier),
        },
        Case {
            name: "timestamp going backwards",
            safe_state: SAFE_POSE,
            stream: good_with(12, |m| TargetMeasurement {
                capture_time: m.capture_time - 0.05,
                ..m
            }),
            check: t_bad,
            expected: Verdict::Safe(FaultReason::Outlier),
        },
        Case {
            name: "latency",
            safe_state: SAFE_POSE,
            stream: Stream::default().frames(0.0, 1.0, 0.2, |_, t| Some(meas(t, P, [0.0; 3]))),
            check: 0.5,
            expected: Verdict::Safe(FaultReason::Latency),
        },
        Case {
            name: "target outside the workspace",
            safe_state: SAFE_POSE,
            stream: Stream::default().frames(0.0, 1.0, 0.005, |_, t| {
                Some(meas(t, [0.5, 0.1, 0.6], [0.0; 3]))
            }),
            check: 0.5,
            expected: Verdict::Clamped,
        },
        Case {
            name: "hold last during the grace period",
            safe_state: HOLD,
            stream: Stream::default().frames(0.0, 0.3, 0.005, |_, t| Some(meas(t, P, [0.0; 3]))),
            check: 0.4,
            expected: Verdict::Holding(FaultReason::Stale),
        },
        Case {
            name: "safe after the grace period",
            safe_state: HOLD,
            stream: Stream::default().frames(0.0, 0.3, 0.005, |_, t| Some(meas(t, P, [0.0; 3]))),
            check: 0.7,
            expected: Verdict::Safe(FaultReason::Stale),
        },
        Case {
            name: "recovery: not before the hysteresis",
            safe_state: SAFE_POSE,
            // Invalid until frame 30 (0.5 s), then good: 4 good frames by 0.555 s.
            stream: Stream::default().frames(0.0, 1.0, 0.005, |k, t| {
                Some(TargetMeasurement {
                    valid: k >= 30,
                    ..meas(t, P, [0.0; 3])
                })
            }),
            check: 0.5 + 3.0 * target_common::T_VISION + 0.006,
            expected: Verdict::Safe(FaultReason::Invalid),
        },
        Case {
            name: "recovery: after the hysteresis",
            safe_state: SAFE_POSE,
            // 5 good frames by 0.572 s, spanning 0.0667 s < recovery_time 0.08 s: resumes at 0.585 s.
            stream: Stream::default().frames(0.0, 1.0, 0.005, |k, t| {
                Some(TargetMeasurement {
                    valid: k >= 30,
                    ..meas(t, P, [0.0; 3])
                })
            }),
            check: 0.5 + 5.0 * target_common::T_VISION + 0.006,
            expected: Verdict::Tracking,
        },
        Case {
            name: "flicker never recovers",
            safe_state: SAFE_POSE,
            stream: Stream::default().frames(0.0, 1.0, 0.005, |k, t| {
                Some(TargetMeasurement {
                    valid: k < 10 || k % 4 != 0,
                    ..meas(t, P, [0.0; 3])
                })
            }),
            check: 0.99,
            expected: Verdict::Safe(FaultReason::Invalid),
        },
    ];
    let mut failures = Vec::new();
    for case in cases {
        let (_, cmds) = run(
            config_with_safe_state(case.safe_state),
            &case.stream,
            1.0,
            rest(),
        );
        let got = at(&cmds, case.check).verdict;
        if got != case.expected {
            failures.push(format!(
                "{}: expected {:?}, got {:?}",
                case.name, case.expected, got
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn recovery_happens_exactly_when_the_hysteresis_is_met() {
    let stream = Stream::default().frames(0.0, 1.0, 0.005, |k, t| {
        Some(TargetMeasurement {
            valid: k >= 30,
            ..meas(t, P, [0.0; 3])
        })
    });
    let (_, cmds) = run(config_with_safe_state(SAFE_POSE), &stream, 1.0, rest());
    let first = cmds
        .iter()
        .position(|c| c.verdict == Verdict::Tracking)
        .expect("tracking resumes");
    // Good frames are handed over at 0.505 + k/60 s; the 5th at 0.5717 s. The window from the
    // first (0.505 s) reaches recovery_time = 0.08 s at 0.585 s: tracking resumes then (± 1 cycle).
    let resume = 0.505 + 0.08;
    assert!(
        (first as Real * T - resume).abs() <= 1.01 * T,
        "resumed at {}",
        first as Real * T
    );
}

#[test]
fn targets_and_events_follow_the_policies() {
    // Safe pose: the target is the safe position at rest.
    let stream =
        Stream::default().frames(0.0, 0.3, 0.005, |_, t| Some(meas(t, P, [0.1, 0.0, 0.0])));
    let (mut sup, cmds) = run(config_with_safe_state(SAFE_POSE), &stream, 1.0, rest());
    let c = at(&cmds, 0.5);
    assert_eq!(c.position, Vector3::from(SAFE));
    assert_eq!(c.velocity, Vector3::zeros());
    // Tracking: the measured target moved on by its velocity to the cycle.
    let c = at(&cmds, 0.2);
    assert_eq!(c.verdict, Verdict::Tracking);
    let captured = (0.2 / target_common::T_VISION - 0.3).floor() * target_common::T_VISION;
    let expected_x = P[0] + 0.1 * (0.2 - captured);
    assert!(
        (c.position.x - expected_x).abs() < 1e-12,
        "{} vs {expected_x}",
        c.position.x
    );
    // Events: safe(no measurement) → tracking → safe(stale), with times.
    let mut events = Vec::new();
    while let Some(e) = sup.events_mut().pop() {
        events.push(e);
    }
    assert_eq!(events.len(), 2, "{events:?}");
    assert_eq!(events[0].from, Verdict::Safe(FaultReason::NoMeasurement));
    assert_eq!(events[0].to, Verdict::Tracking);
    assert_eq!(events[1].to, Verdict::Safe(FaultReason::Stale));

    // Hold last: the last accepted position at rest, then the safe pose.
    let (_, cmds) = run(config_with_safe_state(HOLD), &stream, 1.0, rest());
    let held = at(&cmds, 0.4);
    assert_eq!(held.verdict, Verdict::Holding(FaultReason::Stale));
    assert!((held.position - Vector3::from(P)).norm() < 0.01);
    assert_eq!(held.velocity, Vector3::zeros());
    assert_eq!(at(&cmds, 0.7).position, Vector3::from(SAFE));

    // Stop: the end point of the current state's brake.
    let moving = MotionState {
        position: Vector3::from(P),
        velocity: Vector3::new(0.5, 0.0, -0.2),
        acceleration: Vector3::new(1.0, 0.0, 0.0),
    };
    let config = config_with_safe_state("policy = \"stop\"");
    let expected = brake_end(&moving, &config.limits);
    let (_, cmds) = run(config, &stream, 1.0, moving);
    let c = at(&cmds, 0.5);
    assert_eq!(c.verdict, Verdict::Safe(FaultReason::Stale));
    assert!((c.position - expected).norm() < 1e-12);
}

#[test]
fn a_non_finite_control_clock_fails_safe() {
    let mut sup = Supervisor::new(config_with_safe_state(SAFE_POSE));
    let m = meas(0.0, P, [0.0; 3]);
    for i in 0..200 {
        sup.update(
            i as Real * T,
            Some(&meas(i as Real * T, P, [0.0; 3])),
            &rest(),
        );
    }
    assert_eq!(sup.verdict(), Verdict::Tracking);
    let cmd = sup.update(Real::NAN, Some(&m), &rest());
    assert_eq!(cmd.verdict, Verdict::Safe(FaultReason::Stale));
    assert_eq!(cmd.position, Vector3::from(SAFE));
}

#[test]
fn outside_targets_are_projected_and_velocity_is_zero_on_the_wall() {
    let stream = Stream::default().frames(0.0, 1.0, 0.005, |_, t| {
        Some(meas(t, [0.5, 0.1, 0.6], [1.0, 0.0, 0.0]))
    });
    let (_, cmds) = run(config_with_safe_state(SAFE_POSE), &stream, 1.0, rest());
    let c = at(&cmds, 0.5);
    assert_eq!(c.verdict, Verdict::Clamped);
    assert!((c.position.x - 0.2).abs() <= 1.01e-6, "{}", c.position.x);
    assert!(c.velocity.x.abs() < 1e-9, "{}", c.velocity.x);
}
