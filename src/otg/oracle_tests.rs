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

#[test]
fn durations_match_ruckig() {
    let mut total_bad = 0;
    for kind in 0..7 {
        let r1 = compare::<1>(kind, 1 + kind as u64);
        let r3 = compare::<3>(kind, 100 + kind as u64);
        eprintln!(
            "kind {kind}: 1 DOF (worse, fallback, oracle fail, max rel) {r1:?}; 3 DOF {r3:?}"
        );
        total_bad += r1.0 + r1.1 + r3.0 + r3.1;
    }
    assert_eq!(total_bad, 0);
}

#[test]
#[ignore]
fn debug_case() {
    let mut rng = ChaCha8Rng::seed_from_u64(102);
    for c in 0..=175 {
        let inp = random_input::<3>(&mut rng, 2);
        if c != 175 {
            continue;
        }
        for i in 0..3 {
            let mut one = OtgInput::<1>::default();
            one.current_position = [inp.current_position[i]];
            one.current_velocity = [inp.current_velocity[i]];
            one.current_acceleration = [inp.current_acceleration[i]];
            one.target_position = [inp.target_position[i]];
            one.target_velocity = [inp.target_velocity[i]];
            one.target_acceleration = [inp.target_acceleration[i]];
            one.max_velocity = [inp.max_velocity[i]];
            one.max_acceleration = [inp.max_acceleration[i]];
            one.max_jerk = [inp.max_jerk[i]];
            let pb = step1::PositionProblem {
                v0: one.current_velocity[0],
                a0: one.current_acceleration[0],
                vf: one.target_velocity[0],
                af: one.target_acceleration[0],
                dp: one.target_position[0] - one.current_position[0],
                lim: one.limits(0),
            };
            let s = step1::step1(&pb).unwrap();
            eprintln!("dof {i}: ruckig {:?}", ruckig_duration(&one));
            for k in 0..s.count {
                eprintln!("   cand {:?}", s.candidates[k]);
            }
            eprintln!("   blocked {:?} n {}", s.blocked, s.blocked_count);
        }
        let mut traj = Trajectory::<3>::default();
        let mut otg = Otg::<3>::new(0.001);
        let st = otg.calculate(&inp, &mut traj);
        eprintln!(
            "{st:?} ours {} ruckig {:?}",
            traj.duration(),
            ruckig_duration(&inp)
        );
    }
}

fn one(p0: Real, v0: Real, a0: Real, pf: Real, vmax: Real, amax: Real, jmax: Real) -> OtgInput<1> {
    let mut inp = OtgInput::<1>::default();
    inp.current_position = [p0];
    inp.current_velocity = [v0];
    inp.current_acceleration = [a0];
    inp.target_position = [pf];
    inp.max_velocity = [vmax];
    inp.max_acceleration = [amax];
    inp.max_jerk = [jmax];
    inp
}

#[test]
#[ignore]
fn debug_one() {
    for inp in [
        one(
            -1.378983866951653,
            2.174059027822156e-12,
            2.4787773436527945e-12,
            -1.3789838669494763,
            1.7256025752041848,
            1.5863235872981352,
            4.926259326887745,
        ),
        one(
            0.5577417503193383,
            -1.414717527098905,
            3.252947495373566,
            3.268106924002643,
            2.0352326745013003,
            2.4219246938706287,
            0.615498439461256,
        ),
    ] {
        let lim = inp.limits(0);
        let (b, vb, ab) = brake::brake(
            inp.current_velocity[0],
            inp.current_acceleration[0],
            &lim,
            true,
        );
        eprintln!("brake {b:?} -> {vb} {ab}");
        let mut pr = profile::Profile::start(
            inp.current_position[0],
            inp.current_velocity[0],
            inp.current_acceleration[0],
        );
        for k in 0..b.count {
            pr.push(b.seg[k].0, b.seg[k].1);
        }
        let pb = step1::PositionProblem {
            v0: vb,
            a0: ab,
            vf: 0.0,
            af: 0.0,
            dp: inp.target_position[0] - pr.end().0,
            lim,
        };
        let s = step1::step1(&pb);
        eprintln!("{s:?}");
        let mut traj = Trajectory::<1>::default();
        let st = Otg::<1>::new(0.001).calculate(&inp, &mut traj);
        eprintln!(
            "{st:?} ours {} ruckig {:?} {:?}",
            traj.duration(),
            ruckig_duration(&inp),
            traj.profiles[0]
        );
    }
}
