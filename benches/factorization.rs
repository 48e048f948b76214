//! Does faer pay for the crate's dense factorizations? Every one of them is small and fixed:
//! the LWR IV's 7×7 mass matrix M(q) (`model::mass_matrix_factorize` / `mass_matrix_solve`,
//! an in-place Cholesky on the model's buffers) and the 7×7 Hessian of the controller's QP.
//! This bench factorizes and solves `M x = b` for the same 64 pre-drawn mass matrices with
//! - ours: `mass_matrix_factorize` + `mass_matrix_solve` (in place, no allocation),
//! - nalgebra fixed-size: `Matrix7::cholesky` + `solve_mut` (on the stack),
//! - nalgebra dynamic: `DMatrix::cholesky` (clones into a new heap matrix every call),
//! - faer 0.24: `llt::factor::cholesky_in_place` + `llt::solve::solve_in_place` into
//!   preallocated memory (sequential, no allocation).
//!
//! `cargo bench --bench factorization`; the README's model section has the table.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{Mat, Par};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use otg_servo::model::{Data, Model, crba, mass_matrix_factorize, mass_matrix_solve};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type Matrix7<T> = SMatrix<T, 7, 7>;
type Vector7<T> = SVector<T, 7>;

/// 64 mass matrices of the LWR IV at random configurations within its joint limits, and
/// right-hand sides.
fn problems(model: &Model) -> Vec<(Vec<f64>, Matrix7<f64>, Vector7<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut d = Data::new(model);
    (0..64)
        .map(|_| {
            let q: Vec<f64> = model
                .joint_limits()
                .iter()
                .map(|l| rng.random_range(l.lower..=l.upper))
                .collect();
            let m = crba(model, &mut d, &q).expect("crba");
            let m = Matrix7::from_fn(|i, j| m[(i, j)]);
            let b = Vector7::from_fn(|_, _| rng.random_range(-10.0..10.0));
            (q, m, b)
        })
        .collect()
}

fn factorization(c: &mut Criterion) {
    let model = Model::from_urdf(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/kuka_lwr4/kuka_lwr4.urdf"
    ))
    .expect("LWR URDF loads");
    assert_eq!(model.nv(), 7);
    let p = problems(&model);
    let mut group = c.benchmark_group("cholesky_7x7_factor_and_solve");

    // One `Data` per problem, its mass matrix already computed by CRBA: the bench times the
    // factorization and the solve only.
    let mut datas: Vec<Data> = p
        .iter()
        .map(|(q, _, _)| {
            let mut d = Data::new(&model);
            crba(&model, &mut d, q).expect("crba");
            d
        })
        .collect();
    let mut k = 0;
    group.bench_function("ours_in_place", |bch| {
        bch.iter(|| {
            k = (k + 1) % p.len();
            let d = &mut datas[k];
            mass_matrix_factorize(&model, d).expect("SPD");
            let mut x = [0.0; 7];
            x.copy_from_slice(p[k].2.as_slice());
            mass_matrix_solve(&model, d, &mut x).expect("solve");
            black_box(x)
        })
    });

    let mut k = 0;
    group.bench_function("nalgebra_fixed", |bch| {
        bch.iter(|| {
            k = (k + 1) % p.len();
            let (_, m, b) = &p[k];
            let chol = black_box(*m).cholesky().expect("SPD");
            let mut x = *b;
            chol.solve_mut(&mut x);
            black_box(x)
        })
    });

    let mut k = 0;
    let dyn_p: Vec<(DMatrix<f64>, DVector<f64>)> = p
        .iter()
        .map(|(_, m, b)| {
            (
                DMatrix::from_fn(7, 7, |i, j| m[(i, j)]),
                DVector::from_column_slice(b.as_slice()),
            )
        })
        .collect();
    group.bench_function("nalgebra_dynamic_allocating", |bch| {
        bch.iter(|| {
            k = (k + 1) % dyn_p.len();
            let (m, b) = &dyn_p[k];
            let chol = m.clone().cholesky().expect("SPD");
            black_box(chol.solve(b))
        })
    });

    let mut k = 0;
    let mut a = Mat::<f64>::zeros(7, 7);
    let mut x = Mat::<f64>::zeros(7, 1);
    let scratch = llt::factor::cholesky_in_place_scratch::<f64>(7, Par::Seq, Default::default())
        .or(llt::solve::solve_in_place_scratch::<f64>(7, 1, Par::Seq));
    let mut buffer = MemBuffer::new(scratch);
    group.bench_function("faer_in_place", |bch| {
        bch.iter(|| {
            k = (k + 1) % p.len();
            let (_, m, b) = &p[k];
            for j in 0..7 {
                for i in 0..7 {
                    a[(i, j)] = m[(i, j)];
                }
                x[(j, 0)] = b[j];
            }
            let stack = MemStack::new(&mut buffer);
            llt::factor::cholesky_in_place(
                a.as_mut(),
                Default::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .expect("SPD");
            let stack = MemStack::new(&mut buffer);
            llt::solve::solve_in_place(a.as_ref(), x.as_mut(), Par::Seq, stack);
            black_box(x[(0, 0)])
        })
    });
    group.finish();
}

criterion_group!(benches, factorization);
criterion_main!(benches);
