//! Scenario files: the shipped ones load; bad values are rejected with the field named.

use std::path::Path;

use otg_servo::servo::{BallMotion, Scenario};

fn text(name: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/examples/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .expect("scenario file")
}

fn dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios")
}

fn error_of(edited: &str) -> String {
    match Scenario::from_toml_str(edited, &dir()) {
        Ok(_) => panic!("accepted an invalid scenario"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn shipped_scenarios_load() {
    for name in ["paper", "smoke"] {
        let s = Scenario::from_toml_str(&text(name), &dir()).expect(name);
        assert_eq!(s.name, name);
        assert_eq!(s.faults.len(), 1);
        assert_eq!(s.osc.collision.obstacles.len(), s.obstacles.len());
    }
    let o = Scenario::from_toml_str(&text("obstacle"), &dir()).expect("obstacle");
    assert!(o.faults.is_empty());
    assert_eq!(o.obstacles.len(), 1);
    assert_eq!(o.osc.collision.obstacles.len(), 1);
    let p = Scenario::from_toml_str(&text("paper"), &dir()).unwrap();
    assert_eq!(p.cycles(), 25_000);
    assert_eq!(p.orientation.safe, nalgebra::Vector3::zeros());
    let s = Scenario::from_toml_str(&text("smoke"), &dir()).unwrap();
    assert!((s.orientation.safe - nalgebra::Vector3::new(0.0, 0.25, 0.0)).norm() < 1e-12);
    assert!((p.faults[0].start - 6.515).abs() < 1e-12);
}

#[test]
fn invalid_fields_are_named() {
    let t = text("smoke");
    let cases = [
        ("duration = 3.0", "duration = -1.0", "scenario.duration"),
        ("substeps = 4", "substeps = 0", "plant.substeps"),
        (
            "camera = \"left\"",
            "camera = \"middle\"",
            "faults[0].camera",
        ),
        ("end = 2.2", "end = 1.0", "faults[0].end"),
        (
            "safe = [0.0, 0.25, 0.0]",
            "safe = [0.0, 3.0, 0.0]",
            "orientation.safe",
        ),
        (
            "max_jerk = [50.0, 50.0, 50.0]        # [rad/s^3]",
            "max_jerk = [50.0, 0.0, 50.0]",
            "orientation.max_jerk[1]",
        ),
        (
            "tracking = [0.0, 0.0, 0.0]",
            "tracking = [0.0, nan, 0.0]",
            "orientation.tracking",
        ),
        (
            "stop_probability = 0.25",
            "stop_probability = 1.5",
            "ball.stop_probability",
        ),
        (
            "position_stiffness = 400.0",
            "position_stiffness = -4.0",
            "gains.position_stiffness",
        ),
        (
            "watchdog_timeout = 0.05",
            "watchdog_timeout = 0.0",
            "watchdog_timeout",
        ),
        (
            "tool_frame = \"lwr_flange\"",
            "tool_frame = \"nope\"",
            "nope",
        ),
        ("noise_std = 4.0", "noise_std = -4.0", "vision.noise_std"),
        ("[ball]", "[ball]\nspeed = 3", "speed"),
    ];
    for (from, to, field) in cases {
        assert!(t.contains(from), "{from}");
        let msg = error_of(&t.replacen(from, to, 1));
        assert!(
            msg.contains(field),
            "{to}: message `{msg}` does not name {field}"
        );
    }
    let msg = error_of(&t.replace(
        "urdf = \"../../robots/kuka_lwr4/kuka_lwr4.urdf\"",
        "urdf = \"missing.urdf\"",
    ));
    assert!(msg.contains("missing.urdf"), "{msg}");
}

#[test]
fn the_ball_script_is_seeded_continuous_and_stays_in_its_box() {
    let s = Scenario::from_toml_str(&text("paper"), &dir()).unwrap();
    let a = BallMotion::new(&s.ball, s.duration);
    let b = BallMotion::new(&s.ball, s.duration);
    assert_eq!(a.segments(), b.segments());
    let mut other = s.ball;
    other.seed += 1;
    assert_ne!(BallMotion::new(&other, s.duration).segments(), a.segments());
    let c = nalgebra::Vector3::from(s.ball.center);
    let h = nalgebra::Vector3::from(s.ball.half_extent);
    let mut prev = a.position(0.0);
    let mut max_speed: f64 = 0.0;
    let mut stops = 0;
    for k in 1..=25_000 {
        let t = f64::from(k) * 1e-3;
        let (p, v) = a.state(t);
        for i in 0..3 {
            assert!((p[i] - c[i]).abs() <= h[i] + 1e-12, "left the box at {t}");
        }
        // Continuous position, velocity consistent with the finite difference.
        let fd = (p - prev) / 1e-3;
        assert!((fd - v).norm() < 0.05, "t = {t}: fd {fd:?} vs v {v:?}");
        max_speed = max_speed.max(v.norm());
        if v.norm() == 0.0 {
            stops += 1;
        }
        prev = p;
    }
    // Jumps reach speeds a hand does, below the supervisor's plausibility gate.
    assert!(max_speed > 0.5, "max speed {max_speed}");
    assert!(
        max_speed < s.supervisor.max_target_speed,
        "max speed {max_speed}"
    );
    assert!(stops > 1000, "stopped {stops} ms");
}
