//! Tail latency of `Otg::update` (a recomputation on every call) against rsruckig on the same
//! inputs in the same run: mean / p99 / p99.9 / max per family, the ratios, and our slowest
//! calls with the path they took ([`CalculationWork`]) and their input (a CLI input line).
//!
//! Families: `wide` (random inputs of `tests/common/families.rs`), `tracking` (the target
//! streams of the tracking families, retargeted every cycle, the state being our previous
//! output, time synchronization), `tracking_paper` (3 DOF, the paper scenario's limits) and
//! `tracking_none` (6 DOF, paper limits, unsynchronized: what the Cartesian OTG of the servo
//! loop does). Every call is timed as the best of 3 repetitions, each preceded by a call with
//! another input so that it recomputes.
//!
//! `cargo run --profile test-opt --example 10_otg_tail [calls per row, default 20000] [slowest shown, default 3]`
//! or `... --example 10_otg_tail replay '<input line>'` to time one printed input alone, or
//! `... --example 10_otg_tail work [scale, default 1]` to sum every [`CalculationWork`] counter
//! over the families' CI cases (the default counts of `tests/otg_families.rs` times `scale`,
//! same seeds, one calculation per case or recomputing tracking cycle). The counters are read
//! by name from their `Debug` form, so the same source counts older builds too.
//!
//! For instruction counts near the 1-DOF p99: `... 10_otg_tail band [calls, default 20000]`
//! prints the input lines of the wide 1-DOF calls at our p98–p99.5 (the `wide` row's inputs),
//! and `... 10_otg_tail count <file> ours|rsruckig [rounds, default 3]` recalculates each line
//! of such a file `rounds` times with one generator, each call alternating with a copy of the
//! input whose target is moved by 1e-12 (so that both recalculate and both are band inputs):
//! run it under `valgrind --tool=callgrind` and read the largest inclusive count of a line
//! naming `Otg<_>::update` or `Ruckig<_,E>::update` (`callgrind_annotate --inclusive=yes`;
//! the generator is inlined into `count`, so its own symbol holds only part), divided by
//! `2 · rounds · lines`.

#[path = "../tests/common/mod.rs"]
#[macro_use]
#[allow(unused_macros)]
mod common;

use std::hint::black_box;
use std::time::Instant;

use common::case::{Case, Sync};
use common::families::Family;
use common::tracking::{TargetStream, Tracking};
use common::{case_rng, ours, ruckig};
use otg_servo::otg::{CalculationWork, Otg, OtgInput, OtgOutput, OtgStatus};
use rsruckig::prelude::{InputParameter, OutputParameter, Ruckig, ThrowErrorHandler};

const REPEAT: usize = 3;

struct Stats {
    mean: f64,
    p99: f64,
    p999: f64,
    max: f64,
}

fn stats(us: &[f64]) -> Stats {
    let mut us = us.to_vec();
    us.sort_by(f64::total_cmp);
    let n = us.len().max(1);
    let q = |f: f64| us[((n as f64 * f) as usize).min(n - 1)];
    Stats {
        mean: us.iter().sum::<f64>() / n as f64,
        p99: q(0.99),
        p999: q(0.999),
        max: us[n - 1],
    }
}

/// One timed call: ours and rsruckig on the same input, our path and the input line.
struct Call {
    ours: f64,
    theirs: f64,
    work: CalculationWork,
    bad: bool,
    input: String,
}

/// Both generators with a second input each (alternated so that every call recomputes).
struct Bench<const N: usize> {
    otg: Otg<N>,
    out: OtgOutput<N>,
    rk: Ruckig<N, ThrowErrorHandler>,
    rk_out: OutputParameter<N>,
    other: OtgInput<N>,
    other_rk: InputParameter<N>,
}

impl<const N: usize> Bench<N> {
    fn new() -> Self {
        let family = Family::Wide;
        Self {
            otg: Otg::new(0.001),
            out: OtgOutput::default(),
            rk: Ruckig::new(None, 0.001),
            rk_out: OutputParameter::new(None),
            other: ours::to_input(&family.draw::<N>(&mut case_rng(1, 1))),
            other_rk: ruckig::to_input(&family.draw::<N>(&mut case_rng(1, 1))),
        }
    }

    /// Times one input; our output stays in `self.out`.
    fn time(&mut self, case: &Case<N>) -> Call {
        let a = ours::to_input(case);
        let b = ruckig::to_input(case);
        let (mut best_a, mut best_b) = (f64::INFINITY, f64::INFINITY);
        let mut bad = false;
        for _ in 0..REPEAT {
            let _ = black_box(self.rk.update(&self.other_rk, &mut self.rk_out));
            let t0 = Instant::now();
            let _ = black_box(self.rk.update(black_box(&b), &mut self.rk_out));
            best_b = best_b.min(t0.elapsed().as_secs_f64() * 1e6);
            black_box(self.otg.update(&self.other, &mut self.out));
            let t0 = Instant::now();
            let s = black_box(self.otg.update(black_box(&a), &mut self.out));
            best_a = best_a.min(t0.elapsed().as_secs_f64() * 1e6);
            bad |= !matches!(s, OtgStatus::Working | OtgStatus::Finished);
        }
        Call {
            ours: best_a,
            theirs: best_b,
            work: self.out.trajectory.work(),
            bad,
            input: String::new(),
        }
    }
}

/// `n` wide-family inputs.
fn wide<const N: usize>(n: usize) -> Vec<Call> {
    let family = Family::Wide;
    let mut bench = Bench::<N>::new();
    (0..n as u64)
        .map(|index| {
            let mut rng = case_rng(family.seed() ^ 0x7131, index);
            let _ = family.dofs(&mut rng);
            let case = family.draw::<N>(&mut rng);
            let mut call = bench.time(&case);
            call.input = case.json_line();
            call
        })
        .collect()
}

/// `n` cycles of tracking episodes (1000 cycles each), the state being our previous output.
fn tracking<const N: usize>(setup: Tracking, sync: Sync, n: usize) -> Vec<Call> {
    let mut bench = Bench::<N>::new();
    let mut calls = Vec::with_capacity(n);
    let mut index = 0;
    while calls.len() < n {
        let mut c = Case::<N> {
            sync,
            ..Case::default()
        };
        let mut stream = TargetStream::new(setup, index, &mut c);
        index += 1;
        for _ in 0..1000 {
            if calls.len() == n {
                break;
            }
            stream.next(&mut c);
            let mut call = bench.time(&c);
            call.input = c.json_line();
            calls.push(call);
            let o = &bench.out;
            (c.p0, c.v0, c.a0) = (o.new_position, o.new_velocity, o.new_acceleration);
        }
    }
    calls
}

fn row(name: &str, dofs: usize, calls: &[Call]) {
    let o = stats(&calls.iter().map(|c| c.ours).collect::<Vec<_>>());
    let r = stats(&calls.iter().map(|c| c.theirs).collect::<Vec<_>>());
    let bad = calls.iter().filter(|c| c.bad).count();
    let tries = calls
        .iter()
        .map(|c| c.work.durations_tried)
        .max()
        .unwrap_or(0);
    let s2 = calls.iter().map(|c| c.work.step2).max().unwrap_or(0);
    println!(
        "| {name} | {dofs} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | \
         {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {tries} / {s2} | {bad} |",
        o.mean,
        o.p99,
        o.p999,
        o.max,
        r.mean,
        r.p99,
        r.p999,
        r.max,
        o.mean / r.mean,
        o.p99 / r.p99,
        o.p999 / r.p999,
        o.max / r.max,
        o.p999 / o.p99,
    );
}

/// `replay <input line>`: that input alone, 20 000 timed recomputations (for a profiler).
fn replay<const N: usize>(v: &serde_json::Value) {
    let case = Case::<N>::from_json(v);
    let mut bench = Bench::<N>::new();
    let calls: Vec<Call> = (0..20_000).map(|_| bench.time(&case)).collect();
    let o = stats(&calls.iter().map(|c| c.ours).collect::<Vec<_>>());
    let r = stats(&calls.iter().map(|c| c.theirs).collect::<Vec<_>>());
    println!(
        "replay: ours mean {:.1} max {:.1} µs, rsruckig mean {:.1} max {:.1} µs, {:?}",
        o.mean, o.max, r.mean, r.max, calls[0].work
    );
}

/// Counter sums by name, in first-seen order.
#[derive(Default)]
struct WorkSum {
    calculations: u64,
    counters: Vec<(String, u64)>,
}

impl WorkSum {
    fn add(&mut self, w: &CalculationWork) {
        self.calculations += 1;
        let text = format!("{w:?}");
        let body = text
            .split_once('{')
            .map_or("", |x| x.1)
            .trim_end_matches('}');
        for field in body.split(',') {
            let Some((name, value)) = field.split_once(':') else {
                continue;
            };
            let (name, value) = (name.trim(), value.trim().parse::<u64>().unwrap_or(0));
            match self.counters.iter_mut().find(|(n, _)| n == name) {
                Some((_, v)) => *v += value,
                None => self.counters.push((name.to_string(), value)),
            }
        }
    }
}

impl WorkSum {
    fn merge(&mut self, other: &WorkSum) {
        self.calculations += other.calculations;
        for (name, value) in &other.counters {
            match self.counters.iter_mut().find(|(n, _)| n == name) {
                Some((_, v)) => *v += value,
                None => self.counters.push((name.clone(), *value)),
            }
        }
    }
}

fn work_case<const N: usize>(family: Family, index: u64, sum: &mut WorkSum) {
    let mut rng = case_rng(family.seed(), index);
    let _ = family.dofs(&mut rng);
    let case: Case<N> = family.draw(&mut rng);
    let mut otg = Otg::<N>::new(0.001);
    let mut out = OtgOutput::<N>::default();
    let _ = otg.update(&ours::to_input(&case), &mut out);
    sum.add(&out.trajectory.work());
}

fn work_episode<const N: usize>(setup: Tracking, index: u64, sum: &mut WorkSum) {
    let mut c = Case::<N>::default();
    let mut stream = TargetStream::new(setup, index, &mut c);
    let mut otg = Otg::<N>::new(0.001);
    let mut out = OtgOutput::<N>::default();
    let mut input = ours::to_input(&c);
    for _ in 0..1000 {
        stream.next(&mut c);
        input.target_position = c.pf;
        input.target_velocity = c.vf;
        input.target_acceleration = c.af;
        let _ = otg.update(&input, &mut out);
        if out.new_calculation {
            sum.add(&out.trajectory.work());
        }
        out.pass_to_input(&mut input);
    }
}

/// `work [scale]`: every counter summed over the families' CI cases.
fn work(scale: f64) {
    let mut total = WorkSum::default();
    let mut rows: Vec<(String, WorkSum)> = Vec::new();
    let defaults = [34_000, 10_000, 40_000, 8_000, 10_000, 20_000, 8_000, 10_000];
    for (family, default) in Family::ALL.into_iter().zip(defaults) {
        let mut sum = WorkSum::default();
        for index in 0..(default as f64 * scale) as u64 {
            let mut rng = case_rng(family.seed(), index);
            let dofs = family.dofs(&mut rng);
            with_dofs!(dofs, work_case(family, index, &mut sum));
        }
        rows.push((family.name().to_string(), sum));
    }
    let mut sum = WorkSum::default();
    for index in 0..((60_000.0 * scale) as u64).div_ceil(1000) {
        let dofs = [1, 3, 6, 7][index as usize % 4];
        with_dofs!(dofs, work_episode(Tracking::Random, index, &mut sum));
    }
    rows.push(("tracking".into(), sum));
    let mut sum = WorkSum::default();
    for index in 0..((20_000.0 * scale) as u64).div_ceil(1000) {
        work_episode::<3>(Tracking::Paper, index, &mut sum);
    }
    rows.push(("tracking_paper".into(), sum));
    for (_, s) in &rows {
        total.merge(s);
    }
    rows.push(("total".into(), total));
    println!("CalculationWork summed over the families' CI cases (scale {scale})");
    let names: Vec<String> = rows[0].1.counters.iter().map(|c| c.0.clone()).collect();
    println!("| family | calculations | {} |", names.join(" | "));
    println!("|---|---|{}", "---|".repeat(names.len()));
    for (name, s) in &rows {
        let values: Vec<String> = s.counters.iter().map(|c| c.1.to_string()).collect();
        println!("| {name} | {} | {} |", s.calculations, values.join(" | "));
    }
}

/// The input lines of the wide 1-DOF calls at our p98–p99.5 of `n`.
fn band(n: usize) {
    let mut calls = wide::<1>(n);
    calls.sort_by(|a, b| a.ours.total_cmp(&b.ours));
    for c in &calls[n * 98 / 100..n * 995 / 1000] {
        println!("{}", c.input);
    }
}

/// Recalculates every 1-DOF input line of `file` `rounds` times with `which` generator, each
/// call after one with the target moved by 1e-12.
fn count(file: &str, which: &str, rounds: usize) {
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("count: {file}: {e}"));
    let cases: Vec<Case<1>> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| Case::from_json(&serde_json::from_str(l).expect("count: an input line")))
        .collect();
    let moved = |c: &Case<1>| {
        let mut m = *c;
        m.pf[0] += 1e-12;
        m
    };
    let pairs: Vec<(Case<1>, Case<1>)> = cases.iter().map(|c| (moved(c), *c)).collect();
    match which {
        "ours" => {
            let inputs: Vec<_> = pairs
                .iter()
                .map(|(m, c)| (ours::to_input(m), ours::to_input(c)))
                .collect();
            let (mut otg, mut out) = (Otg::<1>::new(0.001), OtgOutput::<1>::default());
            for _ in 0..rounds {
                for (m, c) in &inputs {
                    black_box(otg.update(black_box(m), &mut out));
                    black_box(otg.update(black_box(c), &mut out));
                }
            }
        }
        "rsruckig" => {
            let inputs: Vec<_> = pairs
                .iter()
                .map(|(m, c)| (ruckig::to_input(m), ruckig::to_input(c)))
                .collect();
            let mut rk = Ruckig::<1, ThrowErrorHandler>::new(None, 0.001);
            let mut out = OutputParameter::<1>::new(None);
            for _ in 0..rounds {
                for (m, c) in &inputs {
                    let _ = black_box(rk.update(black_box(m), &mut out));
                    let _ = black_box(rk.update(black_box(c), &mut out));
                }
            }
        }
        _ => eprintln!("count: ours or rsruckig, not {which}"),
    }
    println!(
        "count: {} lines, {rounds} rounds, 2 calls each",
        cases.len()
    );
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some("band") {
        let n = std::env::args()
            .nth(2)
            .and_then(|s| s.parse().ok())
            .unwrap_or(20_000);
        return band(n);
    }
    if std::env::args().nth(1).as_deref() == Some("count") {
        let file = std::env::args().nth(2).unwrap_or_default();
        let which = std::env::args().nth(3).unwrap_or_else(|| "ours".into());
        let rounds = std::env::args()
            .nth(4)
            .and_then(|s| s.parse().ok())
            .unwrap_or(3);
        return count(&file, &which, rounds);
    }
    if std::env::args().nth(1).as_deref() == Some("work") {
        let scale = std::env::args()
            .nth(2)
            .and_then(|s| s.parse().ok())
            .unwrap_or(1.0);
        return work(scale);
    }
    if std::env::args().nth(1).as_deref() == Some("replay") {
        let line = std::env::args().nth(2).unwrap_or_default();
        let v: serde_json::Value = match serde_json::from_str(&line) {
            Ok(v) => v,
            Err(e) => return eprintln!("replay: not an input line: {e}"),
        };
        let n = v["max_jerk"].as_array().map_or(0, Vec::len);
        match n {
            1 => replay::<1>(&v),
            2 => replay::<2>(&v),
            3 => replay::<3>(&v),
            4 => replay::<4>(&v),
            5 => replay::<5>(&v),
            6 => replay::<6>(&v),
            7 => replay::<7>(&v),
            _ => eprintln!("replay: 1 to 7 DOFs, not {n}"),
        }
        return;
    }
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let show: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    println!("update with recomputation, {n} calls per row, µs (best of {REPEAT})");
    println!(
        "| family | DOF | ours mean | ours p99 | ours p99.9 | ours max | rsruckig mean | \
         rsruckig p99 | rsruckig p99.9 | rsruckig max | ratio mean | ratio p99 | ratio p99.9 | \
         ratio max | ours p99.9 / p99 | max durations tried / step-2 solves | not Working |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut per_row: Vec<(String, usize, Vec<Call>)> = Vec::new();
    macro_rules! wide_rows {
        ($($k:literal)*) => {$(
            let calls = wide::<$k>(n);
            row("wide", $k, &calls);
            per_row.push(("wide".into(), $k, calls));
        )*};
    }
    wide_rows!(1 3 6 7);
    macro_rules! tracking_rows {
        ($($name:literal $k:literal $setup:expr, $sync:expr;)*) => {$(
            let calls = tracking::<$k>($setup, $sync, n);
            row($name, $k, &calls);
            per_row.push(($name.into(), $k, calls));
        )*};
    }
    tracking_rows!(
        "tracking" 6 Tracking::Random, Sync::Time;
        "tracking" 7 Tracking::Random, Sync::Time;
        "tracking_paper" 3 Tracking::Paper, Sync::Time;
        "tracking_none" 6 Tracking::Paper, Sync::None;
    );
    println!("\nslowest calls (ours), with rsruckig on the same input:");
    for (name, dofs, mut calls) in per_row {
        calls.sort_by(|a, b| b.ours.total_cmp(&a.ours));
        for c in calls.iter().take(show) {
            println!(
                "- {name} {dofs} DOF: {:.1} µs (rsruckig {:.1}) {:?}\n    {}",
                c.ours, c.theirs, c.work, c.input
            );
        }
    }
}
