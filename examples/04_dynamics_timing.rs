//! Per-call timing of the model algorithms on the LWR IV, in the same call pattern as
//! `tests/pinocchio_timing.cpp` (64 pre-drawn states cycled, 15 rounds of 20 000 calls: median and
//! best round, µs per call), plus the worst cases criterion does not show: p99.9 and max of
//! single-call times over 20 000 individually timed calls.
//!
//! `cargo run --release --example 04_dynamics_timing [URDF] [FRAME]`; side by side with Pinocchio:
//! `bash tests/pinocchio_timing.sh`.

use std::hint::black_box;
use std::time::Instant;

use nalgebra::Matrix6xX;
use otg_servo::model::{
    Data, Model, ReferenceFrame, aba, compute_all_terms, crba, forward_kinematics,
    forward_kinematics_acceleration, frame_classical_acceleration, frame_jacobian, frame_placement,
    generalized_gravity, nonlinear_effects, rnea,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const CALLS: usize = 20_000;
const ROUNDS: usize = 15;

fn bench(name: &str, n: usize, mut f: impl FnMut(usize)) {
    for i in 0..CALLS {
        f(i % n);
    }
    let mut per_call: Vec<f64> = (0..ROUNDS)
        .map(|_| {
            let t0 = Instant::now();
            for i in 0..CALLS {
                f(i % n);
            }
            t0.elapsed().as_secs_f64() * 1e6 / CALLS as f64
        })
        .collect();
    per_call.sort_by(f64::total_cmp);
    let mut single: Vec<f64> = (0..CALLS)
        .map(|i| {
            let t0 = Instant::now();
            f(i % n);
            t0.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    single.sort_by(f64::total_cmp);
    let p999 = single[(CALLS * 999) / 1000];
    let max = single[CALLS - 1];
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
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..64)
        .map(|_| {
            let q = model
                .joint_limits()
                .iter()
                .map(|l| rng.random_range(l.lower.max(-3.0)..=l.upper.min(3.0)))
                .collect();
            let v = (0..nv).map(|_| rng.random_range(-2.0..2.0)).collect();
            let a = (0..nv).map(|_| rng.random_range(-5.0..5.0)).collect();
            (q, v, a)
        })
        .collect();
    let n = states.len();
    let zero = vec![0.0; nv];
    let mut j = Matrix6xX::zeros(nv);
    println!("# name median_us best_round_us p99.9_single_us max_single_us");
    bench("forward_kinematics", n, |k| {
        forward_kinematics(&model, &mut d, &states[k].0).unwrap();
        black_box(frame_placement(&model, &d, frame));
    });
    bench("frame_jacobian", n, |k| {
        forward_kinematics(&model, &mut d, &states[k].0).unwrap();
        frame_jacobian(&model, &d, frame, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
        black_box(&j);
    });
    bench("jdot_qdot", n, |k| {
        forward_kinematics_acceleration(&model, &mut d, &states[k].0, &states[k].1, &zero).unwrap();
        black_box(frame_classical_acceleration(&model, &d, frame));
    });
    bench("rnea", n, |k| {
        let (q, v, a) = &states[k];
        black_box(rnea(&model, &mut d, q, v, a).unwrap()[0]);
    });
    bench("nonlinear_effects", n, |k| {
        black_box(nonlinear_effects(&model, &mut d, &states[k].0, &states[k].1).unwrap()[0]);
    });
    bench("generalized_gravity", n, |k| {
        black_box(generalized_gravity(&model, &mut d, &states[k].0).unwrap()[0]);
    });
    bench("crba", n, |k| {
        black_box(crba(&model, &mut d, &states[k].0).unwrap()[(0, 0)]);
    });
    bench("aba", n, |k| {
        let (q, v, a) = &states[k];
        black_box(aba(&model, &mut d, q, v, a).unwrap()[0]);
    });
    bench("whole_update", n, |k| {
        compute_all_terms(&model, &mut d, &states[k].0, &states[k].1).unwrap();
        frame_jacobian(&model, &d, frame, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
        black_box(frame_classical_acceleration(&model, &d, frame));
    });
    Ok(())
}
