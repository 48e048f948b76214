#![cfg(feature = "vision")]
//! The vision stage in simulated time: a 1 kHz loop steps [`SimulatedVision`] for 1 s with a
//! moving ball. Measurements arrive at the frame rate, each at the first tick at or after
//! capture + rig latency + processing latency; a covered camera yields an invalid one; and
//! two runs with the same seed are bit-identical.

mod vision_common;

use nalgebra::{Point3, Vector3};
use otg_servo::vision::{Camera, Fault, SimulatedVision, TargetMeasurement};

fn run() -> Vec<(u32, TargetMeasurement)> {
    let (rig, tracker) = vision_common::setup(6.0, 61);
    let start = rig.rig().left.base_from_camera * Point3::new(0.0, 0.0, 1.4);
    let mut sim = SimulatedVision::new(rig, tracker, 0.005).expect("sim");
    let mut out = Vec::new();
    for ms in 0..1000_u32 {
        let now = f64::from(ms) * 1e-3;
        if ms == 500 {
            sim.rig_mut().inject(Fault::CoveredCamera {
                camera: Camera::Right,
            });
        }
        let ball = start + Vector3::new(0.2, -0.1, 0.05) * now;
        if let Some(m) = sim.step(now, ball).expect("step") {
            out.push((ms, m));
        }
    }
    out
}

#[test]
fn measurements_arrive_at_capture_plus_latency_and_runs_are_identical() {
    let a = run();
    // Frame 0 was the colour-model sample; frames k/60 s for k = 1..=59 follow, each available
    // 8 ms (rig) + 5 ms (processing) after capture.
    assert_eq!(a.len(), 59, "{} measurements", a.len());
    for (i, (ms, m)) in a.iter().enumerate() {
        let k = i + 1;
        let capture = k as f64 / 60.0;
        assert!(
            (m.capture_time - capture).abs() < 1e-12,
            "frame {k}: capture {}",
            m.capture_time
        );
        let available = m.capture_time + 0.008 + 0.005;
        let due = (0..2000_u32)
            .find(|&t| f64::from(t) * 1e-3 >= available)
            .unwrap_or(u32::MAX);
        assert!(f64::from(due) * 1e-3 - (capture + 0.013) < 1.001e-3);
        assert_eq!(*ms, due, "frame {k} delivered at {ms} ms, due at {due} ms");
    }
    let invalid: Vec<usize> = a
        .iter()
        .enumerate()
        .filter(|(_, (_, m))| !m.valid)
        .map(|(i, _)| i + 1)
        .collect();
    // The first frame captured at or after 0.5 s (k = 30) saw the covered camera.
    assert_eq!(invalid, vec![30], "invalid frames {invalid:?}");
    let b = run();
    assert_eq!(a, b, "two runs with the same seed differ");
}
