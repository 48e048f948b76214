//! Our `Otg::update` with a recomputation on every call vs rsruckig's `update` on the *same*
//! pre-drawn inputs (the wide family of `tests/common/families.rs`), side by side in one run,
//! at 1, 3, 6 and 7 DOF. Worst cases: `cargo run --release --example 02_otg_timing`.
//!
//! `cargo bench --bench otg`

#[path = "../tests/common/mod.rs"]
#[allow(unused_macros)]
mod common;

use std::hint::black_box;

use common::families::Family;
use common::{case_rng, ours, ruckig};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use otg_servo::otg::{Otg, OtgInput, OtgOutput};
use rsruckig::prelude::{InputParameter, OutputParameter, Ruckig, ThrowErrorHandler};

/// Inputs per DOF count; consecutive inputs differ, so every call recomputes.
const INPUTS: usize = 1000;

fn inputs<const N: usize>() -> (Vec<OtgInput<N>>, Vec<InputParameter<N>>) {
    let family = Family::Wide;
    let mut ours_in = Vec::with_capacity(INPUTS);
    let mut theirs = Vec::with_capacity(INPUTS);
    let mut index = 0;
    while ours_in.len() < INPUTS {
        let mut rng = case_rng(family.seed() ^ 0xbe4c, index);
        index += 1;
        let _ = family.dofs(&mut rng);
        let case = family.draw::<N>(&mut rng);
        // Only inputs both generators solve, so that both do the same work.
        let mut r = Ruckig::<N, ThrowErrorHandler>::new(None, 0.001);
        let mut t = rsruckig::prelude::Trajectory::new(None);
        if r.calculate(&ruckig::to_input(&case), &mut t).is_err() {
            continue;
        }
        ours_in.push(ours::to_input(&case));
        theirs.push(ruckig::to_input(&case));
    }
    (ours_in, theirs)
}

fn bench_dofs<const N: usize>(c: &mut Criterion) {
    let (ours_in, theirs) = inputs::<N>();
    let mut group = c.benchmark_group("otg_update_recompute");
    group.bench_function(BenchmarkId::new("ours", N), |b| {
        let mut otg = Otg::<N>::new(0.001);
        let mut out = OtgOutput::<N>::default();
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % INPUTS;
            black_box(otg.update(black_box(&ours_in[k]), &mut out));
        });
    });
    group.bench_function(BenchmarkId::new("rsruckig", N), |b| {
        let mut otg = Ruckig::<N, ThrowErrorHandler>::new(None, 0.001);
        let mut out = OutputParameter::<N>::new(None);
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % INPUTS;
            let _ = black_box(otg.update(black_box(&theirs[k]), &mut out));
        });
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_dofs::<1>(c);
    bench_dofs::<3>(c);
    bench_dofs::<6>(c);
    bench_dofs::<7>(c);
}

criterion_group!(otg, benches);
criterion_main!(otg);
