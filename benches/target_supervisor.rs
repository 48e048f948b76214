//! Cost of one supervisor cycle (`Supervisor::update`: gates, watchdog, eqn (8) projection and the
//! eqn (9) adaptation), box and polytope workspace, on pre-drawn measurements and states.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use otg_servo::Real;
use otg_servo::target::{MotionState, Supervisor, SupervisorConfig, adapt_target};
use otg_servo::vision::{MeasurementQuality, TargetMeasurement};
use std::hint::black_box;

fn inputs() -> Vec<(TargetMeasurement, MotionState)> {
    (0..1000)
        .map(|i| {
            let t = i as Real * 0.001;
            let k = (t * 60.0).floor() / 60.0;
            let m = TargetMeasurement {
                capture_time: k,
                // Often outside the workspace, fast: the adaptation has work to do.
                position: Vector3::new(-0.3 + 0.8 * (3.0 * k).sin(), 0.7 * (2.0 * k).cos(), 0.6),
                velocity: Vector3::new(2.4 * (3.0 * k).cos(), -1.4 * (2.0 * k).sin(), 0.0),
                orientation: None,
                valid: true,
                quality: MeasurementQuality::default(),
            };
            let s = MotionState {
                position: Vector3::new(-0.3 + 0.4 * (3.0 * t).sin(), 0.3 * (2.0 * t).cos(), 0.6),
                velocity: Vector3::new(0.5 * (3.0 * t).cos(), -0.4 * (2.0 * t).sin(), 0.0),
                acceleration: Vector3::new(-(3.0 * t).sin(), 0.5, 0.0),
            };
            (m, s)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let data = inputs();
    for (name, text) in [
        ("box", include_str!("../examples/supervisor.toml")),
        (
            "polytope",
            include_str!("../examples/supervisor_polytope.toml"),
        ),
    ] {
        let config = SupervisorConfig::from_toml_str(text).expect("example config");
        let mut sup = Supervisor::new(config.clone());
        let mut i = 0usize;
        c.bench_function(&format!("supervisor_update_{name}"), |b| {
            b.iter(|| {
                let (m, s) = &data[i % data.len()];
                i += 1;
                black_box(sup.update(i as Real * 0.001, Some(m), s))
            })
        });
        let mut i = 0usize;
        c.bench_function(&format!("adapt_target_{name}"), |b| {
            b.iter(|| {
                let (m, s) = &data[i % data.len()];
                i += 1;
                let p = config.workspace.project(&m.position).unwrap_or(s.position);
                black_box(adapt_target(
                    &p,
                    &m.velocity,
                    s,
                    &config.workspace,
                    &config.limits,
                ))
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
