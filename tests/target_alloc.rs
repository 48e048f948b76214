//! Real-time discipline: `Supervisor::update`, `adapt_target` and the workspace projection do not
//! allocate. A counting global allocator counts allocations made on this test's thread while
//! the flag is set (tests run on several threads).

mod alloc_support;
use alloc_support::allocations;

mod target_common;

use nalgebra::Vector3;
use otg_servo::Real;
use otg_servo::target::{MotionState, Supervisor, SupervisorConfig, adapt_target};
use otg_servo::vision::TargetMeasurement;
use target_common::{T, meas};

/// A stream with every kind of fault, pre-built before counting.
fn measurements() -> Vec<TargetMeasurement> {
    (0..600)
        .map(|k| {
            let t = k as Real / 60.0;
            let mut m = meas(
                t,
                [-0.3 + 0.6 * (t * 0.7).sin(), 0.4 * t.cos(), 0.6],
                [0.3, -0.2, 0.0],
            );
            match k % 37 {
                5 => m.valid = false,
                9 => m.position.x = Real::NAN,
                13 => m.position.y += 2.0,
                17 => m.position.x = 5.0,
                _ => {}
            }
            m
        })
        .collect()
}

fn run(config_text: &str) -> usize {
    let config = SupervisorConfig::from_toml_str(config_text).unwrap();
    let mut sup = Supervisor::new(config);
    let ms = measurements();
    let mut state = MotionState::at_rest(Vector3::new(-0.449718, 0.0, 0.531362));
    allocations(|| {
        for i in 0..10_000 {
            let now = i as Real * T;
            // Frames stop between 4 and 5 s: watchdog and recovery paths.
            let k = (now * 60.0) as usize;
            let latest = if (4.0..5.0).contains(&now) {
                None
            } else {
                ms.get(k.min(599))
            };
            let cmd = sup.update(now, latest, &state);
            // A crude follower so that the state moves (not the OTG: the supervisor is tested).
            state.position += (cmd.position - state.position) * 0.01;
            while let Some(e) = sup.events_mut().pop() {
                std::hint::black_box(e);
            }
        }
    })
}

#[test]
fn supervisor_update_does_not_allocate_box() {
    assert_eq!(run(include_str!("../examples/supervisor.toml")), 0);
}

#[test]
fn supervisor_update_does_not_allocate_polytope() {
    assert_eq!(run(include_str!("../examples/supervisor_polytope.toml")), 0);
}

#[test]
fn adapt_and_project_do_not_allocate() {
    let config =
        SupervisorConfig::from_toml_str(include_str!("../examples/supervisor_polytope.toml"))
            .unwrap();
    let state = MotionState {
        position: Vector3::new(0.1, 0.0, 0.8),
        velocity: Vector3::new(0.3, 0.1, 0.2),
        acceleration: Vector3::new(-1.0, 0.0, 0.5),
    };
    let n = allocations(|| {
        for i in 0..1000 {
            let x = i as Real * 0.003 - 1.5;
            let p = config
                .workspace
                .project(&Vector3::new(x, 0.7, 1.2))
                .unwrap();
            std::hint::black_box(adapt_target(
                &p,
                &Vector3::new(2.0, -1.0, 0.5),
                &state,
                &config.workspace,
                &config.limits,
            ));
        }
    });
    assert_eq!(n, 0);
}
