//! One 1 ms plant step: the rapier multibody plant (1 / 4 / 8 substeps) side by side with its peer,
//! the model's own ABA integrated by one RK4 step (what an exact plant does per cycle).
//!
//! `cargo bench --bench plant`. Inputs are pre-drawn; each iteration commands a torque and steps.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use otg_servo::model::{Data, Model, aba};
use otg_servo::plant::{Plant, RapierConfig, RapierPlant};
use std::hint::black_box;

type V7 = SVector<f64, 7>;

const LWR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/robots/kuka_lwr4/kuka_lwr4.urdf"
);

fn torques(n: usize) -> Vec<V7> {
    // A smooth, moderate torque profile on top of nothing (the arm moves under gravity).
    (0..n)
        .map(|k| V7::from_fn(|j, _| 2.0 * ((k as f64) * 0.003 + j as f64).sin()))
        .collect()
}

fn bench_plant(c: &mut Criterion) {
    let model = match Model::from_urdf(LWR) {
        Ok(m) => m,
        Err(e) => panic!("cannot load {LWR}: {e}"),
    };
    let q0 = V7::from_column_slice(&[0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]);
    let taus = torques(4096);
    let mut group = c.benchmark_group("plant_step_1ms");
    for substeps in [1usize, 4, 8] {
        let config = RapierConfig::<7> {
            substeps,
            ..RapierConfig::default()
        };
        let mut plant = match RapierPlant::<7>::new(&model, config, &q0, &V7::zeros()) {
            Ok(p) => p,
            Err(e) => panic!("plant: {e}"),
        };
        let mut k = 0usize;
        group.bench_function(format!("rapier_{substeps}_substeps"), |b| {
            b.iter(|| {
                plant.command(&taus[k % taus.len()]);
                k += 1;
                black_box(plant.step())
            })
        });
    }
    // Peer: one RK4 step of q̈ = ABA(q, q̇, τ) at 1 ms (4 ABA calls).
    let mut data = Data::new(&model);
    let (mut q, mut v) = (q0, V7::zeros());
    let mut k = 0usize;
    group.bench_function("aba_rk4_1_step", |b| {
        b.iter(|| {
            let tau = taus[k % taus.len()];
            k += 1;
            let h = 1e-3;
            let mut acc = |q: &V7, v: &V7| -> V7 {
                match aba(
                    &model,
                    &mut data,
                    q.as_slice(),
                    v.as_slice(),
                    tau.as_slice(),
                ) {
                    Ok(a) => V7::from_column_slice(a.as_slice()),
                    Err(_) => V7::zeros(),
                }
            };
            let a1 = acc(&q, &v);
            let (q2, v2) = (q + v * (h / 2.0), v + a1 * (h / 2.0));
            let a2 = acc(&q2, &v2);
            let (q3, v3) = (q + v2 * (h / 2.0), v + a2 * (h / 2.0));
            let a3 = acc(&q3, &v3);
            let (q4, v4) = (q + v3 * h, v + a3 * h);
            let a4 = acc(&q4, &v4);
            q += (v + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
            v += (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
            // Keep the state bounded over millions of iterations (restart when it runs away).
            if !(q.amax() < 10.0 && v.amax() < 100.0) {
                q = q0;
                v = V7::zeros();
            }
            black_box(q[0])
        })
    });
    group.finish();
}

criterion_group!(benches, bench_plant);
criterion_main!(benches);
