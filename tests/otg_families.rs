//! The randomized families of issue #2 against our `Otg`, with rsruckig as the optimality
//! oracle. For every case: status Working, the trajectory passes the checker of
//! `tests/common/checker.rs` (limits, |Δa| <= j_max·T, final state, duration >= every
//! independent minimum), the duration equals rsruckig's to 1e-9 relative wherever rsruckig
//! succeeds (shorter is allowed, it passed every check), and every 16th case with a duration
//! under 5 s also runs in closed loop (`update` + `pass_to_input`). Trajectories longer than
//! 20 s (a few %, counted) are sampled at 20 000 uniform points plus every switching time.
//!
//! Case counts: `OTG_SERVO_OTG_<FAMILY>_CASES`, or all scaled by `OTG_SERVO_OTG_CASES` (the
//! total; default 220 000). One reported case re-runs alone with `OTG_SERVO_OTG_CASE=<index>`.
//! `cargo test --profile test-opt --test otg_families -- --nocapture` prints one table row per
//! family.

mod common;

use common::case::{Case, Sync};
use common::checker::{Generator, Sampled, check_closed_loop, check_cycle, check_trajectory};
use common::families::Family;
use common::ours::OurGenerator;
use common::ruckig::{RuckigGenerator, profile_defect};
use common::tracking::{TargetStream, Tracking};
use common::{CYCLE, case_count, case_rng, only_case};

/// Relative duration tolerance against rsruckig.
const REL: f64 = 1e-9;

#[derive(Default)]
struct Tally {
    cases: usize,
    failures: usize,
    /// Cycles of the tracking families whose status was a fallback (each also a failure).
    fallbacks: usize,
    ruckig_errors: usize,
    ruckig_jerk_violations: usize,
    shorter: usize,
    max_mismatch: f64,
    closed_loops: usize,
    coarse: usize,
    messages: Vec<String>,
}

impl Tally {
    fn fail(&mut self, msg: String) {
        self.failures += 1;
        if self.messages.len() < 5 {
            self.messages.push(msg);
        }
    }

    fn report(&self, name: &str, secs: f64) {
        println!(
            "| {name} | {} | {} | {} | {} | {} | {:.1e} | {} | {} | {secs:.1} |",
            self.cases,
            self.failures,
            self.ruckig_errors,
            self.ruckig_jerk_violations,
            self.shorter,
            self.max_mismatch,
            self.closed_loops,
            self.coarse
        );
        if self.fallbacks > 0 {
            println!(
                "  {name}: {} fallback cycles of {} ({:.3} %)",
                self.fallbacks,
                self.cases,
                100.0 * self.fallbacks as f64 / self.cases as f64
            );
        }
        for m in &self.messages {
            println!("  FAIL {m}");
        }
        assert_eq!(
            self.failures, 0,
            "{name}: {} of {} cases failed",
            self.failures, self.cases
        );
    }
}

fn header() {
    println!(
        "\n| family | cases | failures | rsruckig errors | rsruckig jerk violations | shorter than \
         rsruckig | max rel. duration mismatch | closed loops | sampled coarser (> 20 s) | s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
}

/// Compares our duration with rsruckig's on the same case.
fn compare(tally: &mut Tally, ours: f64, theirs: f64) -> Result<(), String> {
    let tol = REL * theirs + 1e-15;
    if ours > theirs + tol {
        return Err(format!("duration {ours} longer than rsruckig's {theirs}"));
    }
    if ours < theirs - tol {
        tally.shorter += 1;
    } else if theirs > 1e-6 {
        // (Relative mismatches of near-zero durations are rounding noise; those are held to
        // the absolute 1e-15 above.)
        tally.max_mismatch = tally.max_mismatch.max((ours - theirs).abs() / theirs);
    }
    Ok(())
}

fn one<const N: usize>(family: Family, index: u64, tally: &mut Tally) {
    let mut rng = case_rng(family.seed(), index);
    let _ = family.dofs(&mut rng);
    let case: Case<N> = family.draw(&mut rng);
    tally.cases += 1;
    if only_case() == Some(index) {
        // A re-run case prints its input line (for `otg-servo otg`, examples/10 and fixtures).
        println!("{} case {index} input: {}", family.name(), case.json_line());
    }
    let label = |msg: String| {
        format!(
            "{} case {index} ({N} DOF): {msg}\n    input: {}",
            family.name(),
            case.json_line()
        )
    };
    let mut ours = OurGenerator::<N>::new(CYCLE);
    let mut ruckig = RuckigGenerator::<N>::new(CYCLE);
    let traj = match ours.calculate(&case) {
        Ok(t) => t,
        Err(e) => return tally.fail(label(format!("status {e}"))),
    };
    let stats = match check_trajectory(&case, &traj, CYCLE) {
        Ok(s) => s,
        Err(e) => return tally.fail(label(e)),
    };
    tally.coarse += usize::from(stats.coarse);
    match ruckig.calculate(&case) {
        Ok(rt) => {
            let defect = profile_defect(&case, &rt).is_some();
            if defect {
                // A profile beyond the jerk limit bounds nothing: its duration is no optimum
                // that ours must reach (high case 78128 of the 10 M run: rsruckig's 5.098 s
                // used 5.9 × j_max on DOF 4).
                tally.ruckig_jerk_violations += 1;
            } else if let Err(e) = compare(tally, stats.duration, rt.duration()) {
                return tally.fail(label(e));
            }
            // rsruckig's straight line only binds where it kept the jerk limits itself.
            // (And only for moves longer than 1e-6: below, the line is rounding noise.)
            let span = (0..N)
                .map(|d| (case.pf[d] - case.p0[d]).abs())
                .fold(0.0, f64::max);
            if case.sync == Sync::Phase && !defect && span > 1e-6 {
                let scale = 1.0 + span;
                let theirs = check_trajectory(&case, &rt, CYCLE).map(|s| s.line_deviation);
                if let Ok(dev) = theirs
                    && dev <= 1e-9 * scale
                    && stats.line_deviation > 1e-9 * scale
                {
                    return tally.fail(label(format!(
                        "rsruckig's phase-synchronized trajectory is a straight line, ours \
                         deviates by {}",
                        stats.line_deviation
                    )));
                }
            }
        }
        Err(_) => tally.ruckig_errors += 1,
    }
    if index.is_multiple_of(16) && stats.duration <= 5.0 {
        tally.closed_loops += 1;
        if let Err(e) = check_closed_loop(&case, &mut ours, CYCLE) {
            tally.fail(label(format!("closed loop: {e}")));
        }
    }
}

fn run(family: Family, default: usize) {
    let n = case_count(family.name(), default) as u64;
    let start = std::time::Instant::now();
    let mut tally = Tally::default();
    for index in 0..n {
        if only_case().is_some_and(|c| c != index) {
            continue;
        }
        let mut rng = case_rng(family.seed(), index);
        let dofs = family.dofs(&mut rng);
        with_dofs!(dofs, one(family, index, &mut tally));
    }
    header();
    tally.report(family.name(), start.elapsed().as_secs_f64());
}

#[test]
fn family_wide() {
    run(Family::Wide, 34_000);
}

#[test]
fn family_high() {
    run(Family::High, 10_000);
}

#[test]
fn family_near_degenerate() {
    run(Family::NearDegenerate, 40_000);
}

#[test]
fn family_asymmetric() {
    run(Family::Asymmetric, 8_000);
}

#[test]
fn family_target_va() {
    run(Family::TargetVa, 10_000);
}

#[test]
fn family_velocity() {
    run(Family::Velocity, 20_000);
}

#[test]
fn family_brake() {
    run(Family::Brake, 8_000);
}

#[test]
fn family_phase() {
    run(Family::Phase, 10_000);
}

/// Cycles per tracking episode (before the final freeze).
const EPISODE: usize = 1000;

/// One tracking episode: the target moves, jumps, freezes and stops with jitter, retargeted
/// every cycle, the state always being the previous output; then the target freezes and the
/// OTG must reach it. Every cycle is a case: status Working/Finished and eqn (4) against the
/// previous output; every 10th cycle the duration equals rsruckig's on the same input; from
/// every 100th cycle on, the next recomputed trajectory passes the whole checker.
fn episode<const N: usize>(setup: Tracking, index: u64, tally: &mut Tally) {
    let mut c = Case::<N>::default();
    let mut stream = TargetStream::new(setup, index, &mut c);
    let mut check_next = false;
    let mut ours = OurGenerator::<N>::new(CYCLE);
    let mut ruckig = RuckigGenerator::<N>::new(CYCLE);
    ours.set_input(&c);
    let all = [true; N];
    let label = |k: usize, msg: String, c: &Case<N>| {
        format!(
            "tracking episode {index} ({N} DOF) cycle {k}: {msg}\n    input: {}",
            c.json_line()
        )
    };
    for k in 0..EPISODE {
        stream.next(&mut c);
        ours.set_target(&c.pf, &c.vf, &c.af);
        let out = ours.update();
        tally.cases += 1;
        match &out.status {
            common::checker::Status::Working | common::checker::Status::Finished => {}
            // A fallback is a failure, but its output is still continuous and within the
            // limits (checked below), so the episode goes on: every fallback cycle is counted.
            common::checker::Status::Fallback(_) => {
                tally.fallbacks += 1;
                tally.fail(label(k, format!("status {:?}", out.status), &c));
            }
            s => return tally.fail(label(k, format!("status {s:?}"), &c)),
        }
        if let Err(e) = check_cycle(&c, &c.a0, &out, CYCLE, &all) {
            return tally.fail(label(k, e, &c));
        }
        if k.is_multiple_of(10)
            && let Ok(rt) = ruckig.calculate(&c)
        {
            // Without a new calculation the OTG continues on its stored trajectory: compare
            // the time that remains on it from this cycle's input state.
            let remaining = if out.new_calculation {
                out.duration
            } else {
                out.duration - (out.time - CYCLE)
            };
            if let Err(e) = compare(tally, remaining, rt.duration()) {
                return tally.fail(label(k, e, &c));
            }
        }
        // The whole trajectory, at the first recomputation from every 100th cycle on (without
        // one, the stored trajectory starts where it was computed, not at this input).
        check_next |= k.is_multiple_of(100);
        if check_next && out.new_calculation {
            check_next = false;
            if let Err(e) = check_trajectory(&c, &ours.output_trajectory(), CYCLE) {
                return tally.fail(label(k, e, &c));
            }
        }
        ours.pass_to_input();
        (c.p0, c.v0, c.a0) = (out.p, out.v, out.a);
    }
    // Freeze at rest: the OTG must arrive, within the duration computed at the freeze.
    c.pf = stream.base();
    c.vf = [0.0; N];
    ours.set_target(&c.pf, &c.vf, &c.af);
    let mut bound = usize::MAX;
    for k in 0.. {
        let out = ours.update();
        if k == 0 {
            bound = (out.duration / CYCLE) as usize + 2;
        }
        if let Err(e) = check_cycle(&c, &c.a0, &out, CYCLE, &all) {
            return tally.fail(label(EPISODE + k, e, &c));
        }
        if out.status == common::checker::Status::Finished {
            let err = (0..N)
                .map(|d| (out.p[d] - c.pf[d]).abs().max(out.v[d].abs()))
                .fold(0.0, f64::max);
            if err > 1e-8 {
                tally.fail(label(
                    EPISODE + k,
                    format!("Finished {err:e} away from the frozen target"),
                    &c,
                ));
            }
            return;
        }
        if k > bound {
            return tally.fail(label(
                EPISODE + k,
                "did not reach the frozen target".into(),
                &c,
            ));
        }
        ours.pass_to_input();
        (c.p0, c.v0, c.a0) = (out.p, out.v, out.a);
    }
}

#[test]
fn family_tracking() {
    let n = case_count("tracking", 60_000).div_ceil(EPISODE) as u64;
    let start = std::time::Instant::now();
    let mut tally = Tally::default();
    for index in 0..n {
        if only_case().is_some_and(|c| c != index) {
            continue;
        }
        let dofs = [1, 3, 6, 7][index as usize % 4];
        with_dofs!(dofs, episode(Tracking::Random, index, &mut tally));
    }
    header();
    tally.report("tracking", start.elapsed().as_secs_f64());
}

/// The paper scenario's retargeting (reproducer of its `Fallback(Unsynchronized)` cycles): the
/// supervisor's 3-DOF Cartesian limits of `examples/scenarios/paper.toml` (1 m/s, 5 m/s²,
/// 50 m/s³), targets within ±0.5 m that move, jump, freeze and stop with jitter, either a new
/// jittered target every cycle or one held for 17 cycles (a camera frame at 60 Hz), the target
/// velocity a jittered estimate; the state is always the previous output. Same checks as
/// [`family_tracking`]; every cycle counts as a case.
#[test]
fn family_tracking_paper() {
    let n = case_count("tracking_paper", 20_000).div_ceil(EPISODE) as u64;
    let start = std::time::Instant::now();
    let mut tally = Tally::default();
    for index in 0..n {
        if only_case().is_some_and(|c| c != index) {
            continue;
        }
        episode::<3>(Tracking::Paper, index, &mut tally);
    }
    header();
    tally.report("tracking_paper", start.elapsed().as_secs_f64());
}
