//! Per-call timing of the model algorithms on the LWR IV, in the same call pattern as
//! `tests/pinocchio_timing.cpp` (64 pre-drawn states cycled, 15 rounds of 20 000 calls: median and
//! best round, µs per call), plus the worst cases criterion does not show: p99.9 and max of
//! single-call times over 20 000 individually timed calls.
//!
//! `cargo run --release --example 04_dynamics_timing [URDF] [FRAME] [ONLY]`, with `ONLY` a
//! comma-separated list of the algorithm names printed (default: all) and `OTG_SERVO_TIMING_CALLS`
//! the calls per round (default 20 000; small values suit `valgrind --tool=callgrind`, whose
//! instruction counts do not depend on the machine's load). Side by side with Pinocchio:
//! `bash tests/pinocchio_timing.sh`.

#[path = "../tests/model_support/mod.rs"]
mod model_support;

use std::hint::black_box;
use std::time::Instant;

use nalgebra::Matrix6xX;
use otg_servo::model::{
    Data, Model, ReferenceFrame, aba, compute_all_terms, crba, forward_kinematics,
    forward_kinematics_acceleration, frame_classical_acceleration, frame_jacobian, frame_placement,
    generalized_gravity, nonlinear_effects, rnea,
};

const ROUNDS: usize = 15;

/// Calls per round: `OTG_SERVO_TIMING_CALLS`, default 20 000.
fn calls() -> usize {
    std::env::var("OTG_SERVO_TIMING_CALLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(20_000)
}

fn bench(only: &[String], name: &str, n: usize, mut f: impl FnMut(usize)) {
    if !only.is_empty() && !only.iter().any(|o| o == name) {
        return;
    }
    let calls = calls();
    for i in 0..calls {
        f(i % n);
    }
    let mut per_call: Vec<f64> = (0..ROUNDS)
        .map(|_| {
            let t0 = Instant::now();
            for i in 0..calls {
                f(i % n);
            }
            t0.elapsed().as_secs_f64() * 1e6 / calls as f64
        })
        .collect();
    per_call.sort_by(f64::total_cmp);
    let mut single: Vec<f64> = (0..calls)
        .map(|i| {
            let t0 = Instant::now();
            f(i % n);
            t0.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    single.sort_by(f64::total_cmp);
    let p999 = single[(calls * 999) / 1000];
    let max = single[calls - 1];
    println!(
        "{name} {:.4} {:.4} {p999:.3} {max:.3}",
        per_call[ROUNDS / 2],
        per_call[0]
    );
}

fn main() -> anyhow::Result<()> {
    let root = env!("CARGO_MANIFEST_DIR");
    let args: Vec<String> = std::env::args().collect();
    let urdf = args
        .get(1)
        .cloned()
        .unwrap_or_else(|| format!("{root}/robots/kuka_lwr4/kuka_lwr4.urdf"));
    let model = Model::from_urdf(&urdf)?;
    let frame = match args.get(2) {
        Some(name) => model.frame_id(name)?,
        None => model.last_link_frame(),
    };
    let mut d = Data::new(&model);
    let nv = model.nv();
    let mut rng = model_support::rng(7);
    let states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..64)
        .map(|_| model_support::random_state(&model, &mut rng))
        .collect();
    let n = states.len();
    let zero = vec![0.0; nv];
    let mut j = Matrix6xX::zeros(nv);
    let only: Vec<String> = args
        .get(3)
        .map(|s| s.split(',').map(str::to_owned).collect())
        .unwrap_or_default();
    println!("# name median_us best_round_us p99.9_single_us max_single_us");
    bench(&only, "forward_kinematics", n, |k| {
        forward_kinematics(&model, &mut d, &states[k].0).unwrap();
        black_box(frame_placement(&model, &d, frame));
    });
    bench(&only, "frame_jacobian", n, |k| {
        forward_kinematics(&model, &mut d, &states[k].0).unwrap();
        frame_jacobian(&model, &d, frame, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
        black_box(&j);
    });
    bench(&only, "jdot_qdot", n, |k| {
        forward_kinematics_acceleration(&model, &mut d, &states[k].0, &states[k].1, &zero).unwrap();
        black_box(frame_classical_acceleration(&model, &d, frame));
    });
    bench(&only, "rnea", n, |k| {
        let (q, v, a) = &states[k];
        black_box(rnea(&model, &mut d, q, v, a).unwrap()[0]);
    });
    bench(&only, "nonlinear_effects", n, |k| {
        black_box(nonlinear_effects(&model, &mut d, &states[k].0, &states[k].1).unwrap()[0]);
    });
    bench(&only, "generalized_gravity", n, |k| {
        black_box(generalized_gravity(&model, &mut d, &states[k].0).unwrap()[0]);
    });
    bench(&only, "crba", n, |k| {
        black_box(crba(&model, &mut d, &states[k].0).unwrap()[(0, 0)]);
    });
    bench(&only, "aba", n, |k| {
        let (q, v, a) = &states[k];
        black_box(aba(&model, &mut d, q, v, a).unwrap()[0]);
    });
    bench(&only, "whole_update", n, |k| {
        compute_all_terms(&model, &mut d, &states[k].0, &states[k].1).unwrap();
        frame_jacobian(&model, &d, frame, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
        black_box(frame_classical_acceleration(&model, &d, frame));
    });
    Ok(())
}
