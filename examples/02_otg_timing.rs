//! Worst-case timing of `Otg::update` with a recomputation on every call, against rsruckig on
//! the same pre-drawn inputs in the same run: mean, p99 and max per DOF count, and the ratios
//! (ours / rsruckig). Criterion (`benches/otg.rs`) reports typical times only.
//!
//! `cargo run --release --example 02_otg_timing [inputs per DOF count, default 20000] [DOF counts,
//! comma-separated, default 1,3,6,7]` (one DOF count alone is what a per-count profile needs, e.g.
//! `valgrind --tool=callgrind target/release/examples/02_otg_timing 100 1`).
//!
//! What the calculations do over the families' CI cases (missed-root searches, durations
//! tried, every other `CalculationWork` counter): `10_otg_tail work`.

#[path = "../tests/common/mod.rs"]
#[macro_use]
#[allow(unused_macros)]
mod common;

use std::hint::black_box;
use std::time::Instant;

use common::families::Family;
use common::{case_rng, ours, ruckig};
use otg_servo::otg::{Otg, OtgOutput, OtgStatus};
use rsruckig::prelude::{OutputParameter, Ruckig, RuckigResult, ThrowErrorHandler};

struct Stats {
    mean: f64,
    p99: f64,
    max: f64,
}

fn stats(mut us: Vec<f64>) -> Stats {
    us.sort_by(f64::total_cmp);
    let n = us.len().max(1);
    Stats {
        mean: us.iter().sum::<f64>() / n as f64,
        p99: us[(n * 99 / 100).min(n - 1)],
        max: us[n - 1],
    }
}

/// Times every call of both generators on `n` inputs of `N` DOFs; each input is solved
/// `REPEAT` times (alternating with another input so that every call recomputes) and the
/// fastest repetition kept, which removes most preemption noise of a shared machine.
fn run<const N: usize>(n: usize) -> (Stats, Stats, usize, usize) {
    const REPEAT: usize = 3;
    let family = Family::Wide;
    let mut ours_us = Vec::with_capacity(n);
    let mut theirs_us = Vec::with_capacity(n);
    let mut ours_bad = 0;
    let mut theirs_bad = 0;
    let mut otg = Otg::<N>::new(0.001);
    let mut out = OtgOutput::<N>::default();
    let mut rk = Ruckig::<N, ThrowErrorHandler>::new(None, 0.001);
    let mut rk_out = OutputParameter::<N>::new(None);
    let other = ours::to_input(&family.draw::<N>(&mut case_rng(1, 1)));
    let other_rk = ruckig::to_input(&family.draw::<N>(&mut case_rng(1, 1)));
    for index in 0..n as u64 {
        let mut rng = case_rng(family.seed() ^ 0x7131, index);
        let _ = family.dofs(&mut rng);
        let case = family.draw::<N>(&mut rng);
        let a = ours::to_input(&case);
        let b = ruckig::to_input(&case);
        let mut best_a = f64::INFINITY;
        let mut best_b = f64::INFINITY;
        for _ in 0..REPEAT {
            black_box(otg.update(&other, &mut out));
            let t0 = Instant::now();
            let s = black_box(otg.update(black_box(&a), &mut out));
            best_a = best_a.min(t0.elapsed().as_secs_f64() * 1e6);
            if !matches!(s, OtgStatus::Working | OtgStatus::Finished) {
                ours_bad += 1;
            }
            let _ = black_box(rk.update(&other_rk, &mut rk_out));
            let t0 = Instant::now();
            let r = black_box(rk.update(black_box(&b), &mut rk_out));
            best_b = best_b.min(t0.elapsed().as_secs_f64() * 1e6);
            if !matches!(r, Ok(RuckigResult::Working | RuckigResult::Finished)) {
                theirs_bad += 1;
            }
        }
        ours_us.push(best_a);
        theirs_us.push(best_b);
    }
    (
        stats(ours_us),
        stats(theirs_us),
        ours_bad / REPEAT,
        theirs_bad / REPEAT,
    )
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    println!("update with recomputation, {n} wide-family inputs per DOF count, µs (best of 3)");
    println!(
        "| DOF | ours mean | ours p99 | ours max | rsruckig mean | rsruckig p99 | rsruckig max \
         | ratio mean | ratio p99 | ratio max | not Working (ours / rsruckig) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let dofs: Vec<usize> = match std::env::args().nth(2) {
        Some(list) => list
            .split(',')
            .filter_map(|d| d.trim().parse().ok())
            .collect(),
        None => vec![1, 3, 6, 7],
    };
    macro_rules! row {
        ($($k:literal)*) => {$(
            if dofs.contains(&$k) {
                let (o, r, ob, rb) = run::<$k>(n);
                println!(
                    "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {} / {} |",
                    $k, o.mean, o.p99, o.max, r.mean, r.p99, r.max,
                    o.mean / r.mean, o.p99 / r.p99, o.max / r.max, ob, rb
                );
            }
        )*};
    }
    row!(1 3 6 7);
}
