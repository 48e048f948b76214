//! Quick differential checks against rsruckig (the dev-dependency oracle) while iterating; the
//! big suites live in `tests/otg_*.rs`. Case count: `OTG_SERVO_CORE_CASES` (default 2000).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rsruckig::prelude as rk;

use super::*;
use crate::Real;

fn cases() -> usize {
    std::env::var("OTG_SERVO_CORE_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000)
}

fn ruckig_duration<const N: usize>(inp: &OtgInput<N>) -> Option<Real> {
    let mut r = rk::InputParameter::<N>::new(None);
    r.current_position = rk::DataArrayOrVec::Stack(inp.current_position);
    r.current_velocity = rk::DataArrayOrVec::Stack(inp.current_velocity);
    r.current_acceleration = rk::DataArrayOrVec::Stack(inp.current_acceleration);
    r.target_position = rk::DataArrayOrVec::Stack(inp.target_position);
    r.target_velocity = rk::DataArrayOrVec::Stack(inp.target_velocity);
    r.target_acceleration = rk::DataArrayOrVec::Stack(inp.target_acceleration);
    r.max_velocity = rk::DataArrayOrVec::Stack(inp.max_velocity);
    r.max_acceleration = rk::DataArrayOrVec::Stack(inp.max_acceleration);
    r.max_jerk = rk::DataArrayOrVec::Stack(inp.max_jerk);
    r.min_velocity = inp.min_velocity.map(rk::DataArrayOrVec::Stack);
    r.min_acceleration = inp.min_acceleration.map(rk::DataArrayOrVec::Stack);
    if inp.control_interface == ControlInterface::Velocity {
        r.control_interface = rk::ControlInterface::Velocity;
    }
    let mut otg = rk::Ruckig::<N, rk::IgnoreErrorHandler>::new(None, 0.001);
    let mut traj = rk::Trajectory::new(None);
    match otg.calculate(&r, &mut traj) {
        Ok(rk::RuckigResult::Working) => Some(traj.get_duration()),
        _ => None,
    }
}

fn random_input<const N: usize>(rng: &mut ChaCha8Rng, kind: usize) -> OtgInput<N> {
    let mut inp = OtgInput::<N>::default();
    for i in 0..N {
        let vmax: Real = rng.random_range(0.1..5.0);
        let amax: Real = rng.random_range(0.1..5.0);
        let jmax: Real = rng.random_range(0.1..10.0);
        inp.max_velocity[i] = vmax;
        inp.max_acceleration[i] = amax;
        inp.max_jerk[i] = jmax;
        inp.current_position[i] = rng.random_range(-5.0..5.0);
        inp.target_position[i] = rng.random_range(-5.0..5.0);
        if kind >= 1 && kind != 3 {
            inp.current_velocity[i] = rng.random_range(-vmax..vmax);
            let a0: Real = rng.random_range(-amax..amax);
            // Keep the start inside the limits (no brake) for the optimality check.
            let rest = inp.current_velocity[i] + a0 * a0.abs() / (2.0 * jmax);
            if rest.abs() < vmax {
                inp.current_acceleration[i] = a0;
            }
        }
        if kind == 2 || kind == 4 {
            inp.target_velocity[i] = rng.random_range(-vmax..vmax);
            let af: Real = rng.random_range(-amax..amax);
            let before = inp.target_velocity[i] - af * af.abs() / (2.0 * jmax);
            if before.abs() < vmax {
                inp.target_acceleration[i] = af;
            }
        }
    }
    match kind {
        3 => {
            let mut vmin = [0.0; N];
            let mut amin = [0.0; N];
            for i in 0..N {
                vmin[i] = -rng.random_range(0.1..5.0);
                amin[i] = -rng.random_range(0.1..5.0);
                let (vf, af) = (inp.target_velocity[i], inp.target_acceleration[i]);
                let _ = (vf, af);
            }
            inp.min_velocity = Some(vmin);
            inp.min_acceleration = Some(amin);
            for i in 0..N {
                inp.current_velocity[i] = 0.0;
                inp.current_acceleration[i] = 0.0;
            }
        }
        4 => inp.control_interface = ControlInterface::Velocity,
        5 => {
            for i in 0..N {
                let e: Real = 10f64.powf(rng.random_range(-17.0..-6.0));
                inp.target_position[i] = inp.current_position[i] + e * rng.random_range(-1.0..1.0);
                inp.current_velocity[i] = e * rng.random_range(-1.0..1.0);
                inp.current_acceleration[i] = e * rng.random_range(-1.0..1.0);
                inp.target_velocity[i] = 0.0;
                inp.target_acceleration[i] = 0.0;
            }
        }
        6 => {
            for i in 0..N {
                inp.current_velocity[i] = inp.max_velocity[i] * rng.random_range(-2.0..2.0);
                inp.current_acceleration[i] = inp.max_acceleration[i] * rng.random_range(-2.0..2.0);
            }
        }
        _ => {}
    }
    inp
}

fn compare<const N: usize>(kind: usize, seed: u64) -> (usize, usize, usize, Real) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut otg = Otg::<N>::new(0.001);
    let (mut worse, mut fallbacks, mut oracle_fail) = (0, 0, 0);
    let mut max_rel: Real = 0.0;
    for c in 0..cases() {
        let inp = random_input::<N>(&mut rng, kind);
        let mut traj = Trajectory::<N>::default();
        let st = otg.calculate(&inp, &mut traj);
        if st != OtgStatus::Working {
            fallbacks += 1;
            if fallbacks < 4 {
                eprintln!("kind {kind} case {c}: {st:?} {inp:?}");
            }
            continue;
        }
        let ours = traj.duration();
        match ruckig_duration(&inp) {
            Some(theirs) => {
                let rel = (ours - theirs) / theirs.max(1e-300);
                if rel > 1e-9 {
                    worse += 1;
                    if worse < 4 {
                        eprintln!("kind {kind} case {c}: ours {ours} ruckig {theirs} {inp:?}");
                    }
                }
                max_rel = max_rel.max(rel);
            }
            None => oracle_fail += 1,
        }
    }
    (worse, fallbacks, oracle_fail, max_rel)
}

/// Families: 0 rest to rest, 1 moving start, 2 moving target, 3 asymmetric limits,
/// 4 velocity interface, 5 near-degenerate, 6 start outside the limits (brake).
/// Families 0, 1, 3, 5 must match rsruckig exactly (no longer duration, no fallback); the
/// others are allowed at most 1 % of cases (over both DOF counts) with a longer duration or a
/// fallback.
#[test]
fn durations_match_ruckig() {
    for kind in 0..7 {
        let r1 = compare::<1>(kind, 1 + kind as u64);
        let r3 = compare::<3>(kind, 100 + kind as u64);
        eprintln!(
            "kind {kind}: 1 DOF (worse, fallback, oracle fail, max rel) {r1:?}; 3 DOF {r3:?}"
        );
        let bad = r1.0 + r1.1 + r3.0 + r3.1;
        if matches!(kind, 0 | 1 | 3 | 5) {
            assert_eq!(bad, 0, "kind {kind}");
        } else {
            assert!(
                bad * 100 <= 2 * cases(),
                "kind {kind}: {bad} of {}",
                2 * cases()
            );
        }
    }
}

fn to_ruckig<const N: usize>(inp: &OtgInput<N>) -> rk::InputParameter<N> {
    let mut r = rk::InputParameter::<N>::new(None);
    r.current_position = rk::DataArrayOrVec::Stack(inp.current_position);
    r.current_velocity = rk::DataArrayOrVec::Stack(inp.current_velocity);
    r.current_acceleration = rk::DataArrayOrVec::Stack(inp.current_acceleration);
    r.target_position = rk::DataArrayOrVec::Stack(inp.target_position);
    r.max_velocity = rk::DataArrayOrVec::Stack(inp.max_velocity);
    r.max_acceleration = rk::DataArrayOrVec::Stack(inp.max_acceleration);
    r.max_jerk = rk::DataArrayOrVec::Stack(inp.max_jerk);
    r
}

/// Side-by-side calculation time, ours vs rsruckig, on the same pre-drawn inputs (moving
/// start, rest target). Run:
/// `cargo test --profile test-opt --lib otg::oracle_tests::timing -- --ignored --nocapture`.
#[test]
#[ignore]
fn timing() {
    fn run<const N: usize>() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let inputs: Vec<OtgInput<N>> = (0..5000).map(|_| random_input::<N>(&mut rng, 1)).collect();
        let rk_inputs: Vec<_> = inputs.iter().map(to_ruckig).collect();
        let mut ours = Vec::with_capacity(inputs.len());
        let mut theirs = Vec::with_capacity(inputs.len());
        let mut otg = Otg::<N>::new(0.001);
        let mut rk_otg = rk::Ruckig::<N, rk::IgnoreErrorHandler>::new(None, 0.001);
        let mut traj = Trajectory::<N>::default();
        let mut rk_traj = rk::Trajectory::new(None);
        for (inp, r) in inputs.iter().zip(&rk_inputs) {
            let t0 = std::time::Instant::now();
            let _ = otg.calculate(inp, &mut traj);
            ours.push(t0.elapsed().as_secs_f64() * 1e6);
            let t0 = std::time::Instant::now();
            let _ = rk_otg.calculate(r, &mut rk_traj);
            theirs.push(t0.elapsed().as_secs_f64() * 1e6);
        }
        let stats = |v: &mut Vec<Real>| {
            v.sort_by(|a, b| a.total_cmp(b));
            (v[v.len() / 2], v[v.len() * 99 / 100], v[v.len() - 1])
        };
        let (o, t) = (stats(&mut ours), stats(&mut theirs));
        eprintln!(
            "{N} DOF: ours median {:.2} p99 {:.2} max {:.2} us | rsruckig median {:.2} p99 {:.2} max {:.2} us | ratio median {:.2} p99 {:.2}",
            o.0,
            o.1,
            o.2,
            t.0,
            t.1,
            t.2,
            o.0 / t.0,
            o.1 / t.1
        );
    }
    run::<1>();
    run::<3>();
    run::<6>();
    run::<7>();
}
