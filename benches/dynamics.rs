//! Per-call cost of the model algorithms on the 7-DOF LWR IV (and the branched robot's whole
//! update), on 64 pre-drawn random states cycled through. Goals (Pinocchio's C++ numbers on
//! this VM, FACTS.md §3): RNEA ≤ 0.9 µs, CRBA ≤ 0.5 µs, ABA ≤ 2 µs, whole update ≤ 3 µs.
//! Pinocchio side by side: `tests/pinocchio_timing.*` (see the README's model section).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Matrix6xX;
use otg_servo::model::{
    Data, Model, ReferenceFrame, aba, compute_all_terms, crba, forward_kinematics,
    forward_kinematics_acceleration, frame_classical_acceleration, frame_jacobian, frame_placement,
    generalized_gravity, mass_matrix_factorize, nonlinear_effects, rnea,
};

#[path = "../tests/model_support/mod.rs"]
mod model_support;

type State = (Vec<f64>, Vec<f64>, Vec<f64>);

/// `n` seeded random states (the model tests' distribution).
fn states(model: &Model, n: usize) -> Vec<State> {
    let mut rng = model_support::rng(7);
    (0..n)
        .map(|_| model_support::random_state(model, &mut rng))
        .collect()
}

fn bench_robot(c: &mut Criterion, label: &str, path: &str, frame_name: Option<&str>) {
    let model = Model::from_urdf(path).expect("robot URDF loads");
    let frame = match frame_name {
        Some(n) => model.frame_id(n).expect("frame exists"),
        None => model.last_link_frame(),
    };
    let mut d = Data::new(&model);
    let mut j = Matrix6xX::zeros(model.nv());
    let s = states(&model, 64);
    let mut group = c.benchmark_group(label);
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) % s.len();
        &s[k]
    };
    group.bench_function("forward_kinematics", |b| {
        b.iter(|| {
            let (q, _, _) = next();
            forward_kinematics(&model, &mut d, q).unwrap();
            black_box(frame_placement(&model, &d, frame))
        })
    });
    group.bench_function("frame_jacobian (FK + J, LWA)", |b| {
        b.iter(|| {
            let (q, _, _) = next();
            forward_kinematics(&model, &mut d, q).unwrap();
            frame_jacobian(&model, &d, frame, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
            black_box(&j);
        })
    });
    let zeros = vec![0.0; model.nv()];
    group.bench_function("jdot_qdot (FK with v, a = 0 + classical acc)", |b| {
        b.iter(|| {
            let (q, v, _) = next();
            forward_kinematics_acceleration(&model, &mut d, q, v, &zeros).unwrap();
            black_box(frame_classical_acceleration(&model, &d, frame))
        })
    });
    group.bench_function("rnea", |b| {
        b.iter(|| {
            let (q, v, a) = next();
            black_box(rnea(&model, &mut d, q, v, a).unwrap()[0])
        })
    });
    group.bench_function("nonlinear_effects", |b| {
        b.iter(|| {
            let (q, v, _) = next();
            black_box(nonlinear_effects(&model, &mut d, q, v).unwrap()[0])
        })
    });
    group.bench_function("generalized_gravity", |b| {
        b.iter(|| {
            let (q, _, _) = next();
            black_box(generalized_gravity(&model, &mut d, q).unwrap()[0])
        })
    });
    group.bench_function("crba", |b| {
        b.iter(|| {
            let (q, _, _) = next();
            black_box(crba(&model, &mut d, q).unwrap()[(0, 0)])
        })
    });
    group.bench_function("crba + cholesky", |b| {
        b.iter(|| {
            let (q, _, _) = next();
            crba(&model, &mut d, q).unwrap();
            mass_matrix_factorize(&model, &mut d).unwrap();
        })
    });
    group.bench_function("aba", |b| {
        b.iter(|| {
            let (q, v, a) = next();
            black_box(aba(&model, &mut d, q, v, a).unwrap()[0])
        })
    });
    group.bench_function("whole update (FK + M + h + g + J + Jdot qdot)", |b| {
        b.iter(|| {
            let (q, v, _) = next();
            compute_all_terms(&model, &mut d, q, v).unwrap();
            frame_jacobian(&model, &d, frame, ReferenceFrame::LocalWorldAligned, &mut j).unwrap();
            black_box(frame_classical_acceleration(&model, &d, frame))
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    let root = env!("CARGO_MANIFEST_DIR");
    bench_robot(
        c,
        "lwr",
        &format!("{root}/robots/kuka_lwr4/kuka_lwr4.urdf"),
        None,
    );
    bench_robot(
        c,
        "two_arm_torso",
        &format!("{root}/robots/test/two_arm_torso.urdf"),
        Some("left_tool"),
    );
}

criterion_group! {
    name = dynamics;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_millis(1500)).sample_size(40);
    targets = benches
}
criterion_main!(dynamics);
