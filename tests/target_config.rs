//! Scenario-file configuration of the supervisor: the examples load, bad values are rejected
//! with errors that name the field and the value.

use otg_servo::limits::workspace::Workspace;
use otg_servo::target::{SafeStatePolicy, SupervisorConfig};

const EXAMPLE: &str = include_str!("../examples/supervisor.toml");
const POLYTOPE: &str = include_str!("../examples/supervisor_polytope.toml");

#[test]
fn examples_load() {
    let c = SupervisorConfig::from_toml_str(EXAMPLE).unwrap();
    assert!(matches!(c.workspace, Workspace::Box(_)));
    match c.safe_state {
        SafeStatePolicy::SafePose(p) => {
            assert!((p - nalgebra::Vector3::new(-0.449718, 0.0, 0.531362)).norm() < 1e-12)
        }
        other => panic!("example safe state is {other:?}"),
    }
    assert_eq!(c.max_latency, 0.1);
    let c = SupervisorConfig::from_toml_str(POLYTOPE).unwrap();
    assert!(matches!(c.workspace, Workspace::Polytope(_)));
    assert!(c.workspace.num_halfspaces() >= 8);
    assert!(matches!(c.safe_state, SafeStatePolicy::HoldLast { .. }));
}

/// Replaces the first line starting with `key` by `line`.
fn with(key: &str, line: &str) -> String {
    let mut done = false;
    EXAMPLE
        .lines()
        .map(|l| {
            if !done && l.trim_start().starts_with(key) {
                done = true;
                line.to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn errors_name_the_field_and_the_value() {
    let cases = [
        (
            with("watchdog_timeout", "watchdog_timeout = -1.0"),
            "watchdog_timeout",
            "-1",
        ),
        (
            with("watchdog_timeout", "watchdog_timeout = 0.0001"),
            "watchdog_timeout",
            "0.0001",
        ),
        (
            with("max_jerk", "max_jerk = [50.0, 0.0, 50.0]"),
            "limits.max_jerk[1]",
            "0",
        ),
        (
            with("max_velocity", "max_velocity = [1.0, 1.0, nan]"),
            "limits.max_velocity[2]",
            "NaN",
        ),
        (
            with("recovery_samples", "recovery_samples = 0"),
            "recovery_samples",
            "0",
        ),
        (
            with("position = [-0.449718", "position = [0.9, 0.0, 0.5]"),
            "safe_state.position",
            "0.9",
        ),
        (with("min = ", "min = [0.3, -0.6, 0.25]"), "axis 0", "0.3"),
        (
            with("jump_tolerance", "jump_tolerance = \"far\""),
            "jump_tolerance",
            "string",
        ),
        (with("kind = ", "kind = \"sphere\""), "sphere", "sphere"),
        (with("policy = ", "policy = \"panic\""), "panic", "panic"),
        (with("margin", "margn = 0.0"), "margn", "margn"),
    ];
    for (text, field, value) in cases {
        let err = SupervisorConfig::from_toml_str(&text)
            .err()
            .unwrap_or_else(|| panic!("accepted a bad {field}"));
        let msg = err.to_string();
        assert!(msg.contains(field) && msg.contains(value), "{field}: {msg}");
    }
}

#[test]
fn non_viable_initial_state_is_rejected() {
    // 1 m/s towards +x, 1 cm from the wall at x = 0.2: the brake needs 12 cm.
    let text = EXAMPLE.replace(
        "[supervisor.initial_state]\nposition = [-0.449718, 0.0, 0.531362]",
        "[supervisor.initial_state]\nposition = [0.19, 0.0, 0.5]\nvelocity = [1.0, 0.0, 0.0]",
    );
    assert_ne!(text, EXAMPLE);
    let msg = SupervisorConfig::from_toml_str(&text)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("initial_state"), "{msg}");
}
