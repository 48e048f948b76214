//! Eqn (9) end to end: the supervisor feeding a time-optimal jerk-limited OTG over long random
//! target sequences (jumps, noise, dropouts, freezes, NaN, velocities up to 10× the limits,
//! targets far outside), from random viable states. At every 1 ms cycle the OTG output must
//! satisfy eqn (4) and stay inside the workspace (box and a convex polytope) within 1e-9 m; for
//! the box, every planned trajectory's position extrema must be inside too. When the targets stay
//! inside and slow, the output must converge to them.
//!
//! The OTG here is the dev-dependency `rsruckig` (a Ruckig port) with unsynchronised axes, as
//! a stand-in time-optimal OTG until the project's `otg` module is merged; it checks the
//! braking-distance argument of `target::adapt` (assumption (R)) against a real time-optimal
//! OTG. Cases: `OTG_SERVO_TARGET_WORKSPACE_CASES` (default 24 per workspace, 8 s each).

mod target_common;

use nalgebra::Vector3;
use otg_servo::Real;
use otg_servo::limits::workspace::Workspace;
use otg_servo::target::{
    Adaptation, MotionState, Supervisor, SupervisorConfig, Verdict, is_viable,
};
use otg_servo::vision::TargetMeasurement;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use target_common::{ProjectOtg, StandInOtg, T, TestOtg, meas};

const BOX: &str = include_str!("../examples/supervisor.toml");
const POLY: &str = include_str!("../examples/supervisor_polytope.toml");

fn cases() -> usize {
    std::env::var("OTG_SERVO_TARGET_WORKSPACE_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(24)
}

/// The test configuration: the example with gates wide enough that fast and jumping targets
/// reach eqn (9) (only some jumps are rejected) and a random safe-state policy.
fn config(base: &str, policy: usize) -> SupervisorConfig {
    let mut text = base
        .replace("max_target_speed = 3.0", "max_target_speed = 15.0")
        .replace("jump_tolerance = 0.03", "jump_tolerance = 0.8");
    let start = text.find("[supervisor.safe_state]").unwrap();
    let end = text.find("[supervisor.initial_state]").unwrap();
    let safe = match policy % 3 {
        0 => "policy = \"safe_pose\"\nposition = [-0.449718, 0.0, 0.531362]\n",
        1 => "policy = \"stop\"\n",
        _ => "policy = \"hold_last\"\ngrace_period = 0.15\nthen = \"stop\"\n",
    };
    text.replace_range(start..end, &format!("[supervisor.safe_state]\n{safe}\n"));
    SupervisorConfig::from_toml_str(&text).unwrap()
}

/// A random viable state: inside, within the limits, able to brake inside.
fn random_viable_state(rng: &mut ChaCha8Rng, config: &SupervisorConfig) -> MotionState {
    let (lo, hi) = config.workspace.bounds();
    loop {
        let p = Vector3::from_fn(|k, _| rng.random_range(lo[k]..hi[k]));
        if !config.workspace.contains(&p, 0.0) {
            continue;
        }
        let l = &config.limits.axes;
        let s = MotionState {
            position: p,
            velocity: Vector3::from_fn(|k, _| rng.random_range(-1.0..1.0) * l[k].max_velocity),
            acceleration: Vector3::from_fn(|k, _| {
                rng.random_range(-1.0..1.0) * l[k].max_acceleration
            }),
        };
        // Velocity that the acceleration still adds must stay within the limit (eqn (4)).
        let keeps_v = (0..3).all(|k| {
            let (v, a) = (s.velocity[k], s.acceleration[k]);
            (v + a * a.abs() / (2.0 * l[k].max_jerk)).abs() <= l[k].max_velocity
        });
        if keeps_v && is_viable(&s, &config.workspace, &config.limits, 0.0) {
            return s;
        }
    }
}

/// A random vision log over `[0, duration)`: (hand-over time, measurement) at 60 Hz, made of
/// segments of smooth motion (often far outside, up to 10× the velocity limits), jumps, noise,
/// dropouts, freezes, invalid flags and NaN.
fn random_stream(
    rng: &mut ChaCha8Rng,
    duration: Real,
    center: Vector3<Real>,
) -> Vec<(Real, TargetMeasurement)> {
    let mut out = Vec::new();
    let mut t = 0.0;
    let mut k = 0usize;
    while t < duration {
        let seg_end = t + rng.random_range(0.2..1.5);
        let kind = rng.random_range(0..6);
        let amp = Vector3::from_fn(|_, _| rng.random_range(0.0..1.5));
        let omega = Vector3::from_fn(|_, _| rng.random_range(0.5..8.0));
        let phase = Vector3::from_fn(|_, _| rng.random_range(0.0..6.3));
        let offset = center + Vector3::from_fn(|_, _| rng.random_range(-0.6..0.6));
        let jump_to = center + Vector3::from_fn(|_, _| rng.random_range(-2.0..2.0));
        let jump_v = Vector3::from_fn(|_, _| rng.random_range(-10.0..10.0));
        let noise = rng.random_range(0.0..0.02);
        let mut frozen: Option<TargetMeasurement> = None;
        while t < seg_end && t < duration {
            let latency = rng.random_range(0.0..0.02);
            let p = offset + Vector3::from_fn(|i, _| amp[i] * (omega[i] * t + phase[i]).sin());
            let v = Vector3::from_fn(|i, _| amp[i] * omega[i] * (omega[i] * t + phase[i]).cos());
            let jitter = Vector3::from_fn(|_, _| rng.random_range(-noise..noise));
            let m = match kind {
                0 | 1 => Some(meas(t, (p + jitter).into(), v.into())),
                2 => Some(meas(t, (jump_to + jitter).into(), jump_v.into())),
                3 => {
                    // Dropouts, invalid flags and NaN mixed into smooth motion.
                    match rng.random_range(0..5) {
                        0 => None,
                        1 => Some(TargetMeasurement {
                            valid: false,
                            ..meas(t, p.into(), v.into())
                        }),
                        2 => Some(meas(t, [Real::NAN, p.y, p.z], v.into())),
                        _ => Some(meas(t, p.into(), v.into())),
                    }
                }
                4 => {
                    // Freeze: the tracker hands over the same measurement again and again.
                    let f = *frozen.get_or_insert(meas(t, p.into(), v.into()));
                    Some(f)
                }
                _ => None,
            };
            if let Some(m) = m {
                out.push((t + latency, m));
            }
            k += 1;
            t = k as Real / 60.0;
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[derive(Default, Debug)]
struct Stats {
    cycles: u64,
    worst_margin: Real,
    sample_violations: u64,
    plan_checks: u64,
    plan_violations: u64,
    worst_plan_excess: Real,
    eqn4_violations: u64,
    peer_failures: u64,
    non_viable: u64,
    reduced: u64,
    /// Cycles within 1 mm of the projection margin (where targets are put) of a face.
    near_wall: u64,
}

/// Eqn (4) between two consecutive states, with rounding slack.
fn eqn4_ok(prev: &MotionState, next: &MotionState, config: &SupervisorConfig) -> bool {
    let eps = 1e-9;
    (0..3).all(|k| {
        let l = &config.limits.axes[k];
        let (v0, a0) = (prev.velocity[k].abs(), prev.acceleration[k].abs());
        let dp = (next.position[k] - prev.position[k]).abs();
        let dv = (next.velocity[k] - prev.velocity[k]).abs();
        let da = (next.acceleration[k] - prev.acceleration[k]).abs();
        dp <= v0 * T + 0.5 * a0 * T * T + l.max_jerk * T * T * T / 6.0 + eps
            && dv <= a0 * T + 0.5 * l.max_jerk * T * T + eps
            && da <= l.max_jerk * T + eps
            && next.velocity[k].abs() <= l.max_velocity + eps
            && next.acceleration[k].abs() <= l.max_acceleration + eps
    })
}

/// `eqn9 = false` is the control: the measured velocity (capped at V_max) goes to the OTG with
/// the projected position, i.e. eqn (8) alone.
fn run_suite<O: TestOtg>(
    base: &str,
    seed: u64,
    eqn9: bool,
    make: impl Fn(&SupervisorConfig, &MotionState) -> O,
) -> Stats {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = Stats {
        worst_margin: Real::NEG_INFINITY,
        worst_plan_excess: Real::NEG_INFINITY,
        ..Stats::default()
    };
    let duration = 8.0;
    for case in 0..cases() {
        let config = config(base, case);
        let (lo, hi) = config.workspace.bounds();
        let stream = random_stream(&mut rng, duration - 1.0, (lo + hi) * 0.5);
        let mut state = random_viable_state(&mut rng, &config);
        let mut config_state = config.clone();
        config_state.initial_state = state;
        let ws: Workspace = config.workspace.clone();
        let mut otg = make(&config, &state);
        let mut sup = Supervisor::new(config_state);
        let n = (duration / T) as usize;
        for i in 0..n {
            let now = i as Real * T;
            let j = stream.partition_point(|(t, _)| *t <= now);
            let latest = if j == 0 { None } else { Some(&stream[j - 1].1) };
            let cmd = sup.update(now, latest, &state);
            match cmd.adaptation {
                Adaptation::NotViable => stats.non_viable += 1,
                Adaptation::Reduced => stats.reduced += 1,
                Adaptation::Unchanged => {}
            }
            let mut v_target = cmd.velocity;
            if !eqn9
                && matches!(cmd.verdict, Verdict::Tracking | Verdict::Clamped)
                && let Some(m) = latest
            {
                v_target = Vector3::from_fn(|k, _| {
                    let vmax = config.limits.axes[k].max_velocity;
                    m.velocity[k].clamp(-vmax, vmax)
                });
            }
            let next = otg.step(&cmd.position, &v_target);
            stats.cycles += 1;
            if !eqn4_ok(&state, &next, &config) {
                stats.eqn4_violations += 1;
            }
            let excess = ws.max_excess(&next.position);
            if excess > -(config.margin + 1e-3) {
                stats.near_wall += 1;
            }
            stats.worst_margin = stats.worst_margin.max(excess);
            if excess > 1e-9 {
                stats.sample_violations += 1;
            }
            if otg.recalculated() && matches!(ws, Workspace::Box(_)) {
                let ext = otg.extrema();
                stats.plan_checks += 1;
                let mut worst = Real::NEG_INFINITY;
                for k in 0..3 {
                    worst = worst.max(lo[k] - ext[k].0).max(ext[k].1 - hi[k]);
                }
                stats.worst_plan_excess = stats.worst_plan_excess.max(worst);
                if worst > 1e-9 {
                    stats.plan_violations += 1;
                }
            }
            state = next;
        }
        stats.peer_failures += otg.failures();
    }
    stats
}

fn assert_inside(label: &str, s: &Stats, planned: bool) {
    eprintln!("{label}: {s:?}");
    assert!(
        s.near_wall > s.cycles / 100 && s.reduced > s.cycles / 100,
        "{label}: walls not exercised: {s:?}"
    );
    assert_eq!(s.eqn4_violations, 0, "{label}: {s:?}");
    assert_eq!(s.sample_violations, 0, "{label}: {s:?}");
    assert_eq!(s.non_viable, 0, "{label}: {s:?}");
    assert!(s.worst_margin <= 1e-9, "{label}: {s:?}");
    if planned {
        assert!(
            s.plan_checks > 0 && s.plan_violations == 0,
            "{label}: {s:?}"
        );
    }
}

#[test]
fn box_workspace_is_never_left() {
    let seed = 0x5eed_0005;
    // The project OTG's extrema include the constant-velocity continuation of DOFs that end
    // early (see the README): samples only.
    assert_inside(
        "box, otg",
        &run_suite(BOX, seed, true, ProjectOtg::new),
        false,
    );
    assert_inside(
        "box, rsruckig",
        &run_suite(BOX, seed, true, StandInOtg::new),
        true,
    );
}

#[test]
fn polytope_workspace_is_never_left() {
    let seed = 0x5eed_0105;
    assert_inside(
        "polytope, otg",
        &run_suite(POLY, seed, true, ProjectOtg::new),
        false,
    );
    assert_inside(
        "polytope, rsruckig",
        &run_suite(POLY, seed, true, StandInOtg::new),
        false,
    );
}

/// The control: with eqn (8) alone (the paper's limiter) the same streams leave the workspace,
/// so the suites above can fail.
#[test]
fn without_eqn9_the_workspace_is_left() {
    for (base, seed) in [(BOX, 0x5eed_0005), (POLY, 0x5eed_0105)] {
        let s = run_suite(base, seed, false, ProjectOtg::new);
        eprintln!("control (eqn (8) only): {s:?}");
        assert!(s.sample_violations > 0 && s.worst_margin > 1e-3, "{s:?}");
    }
}

/// Targets that stay inside and slow: the output converges to them.
#[test]
fn converges_to_slow_targets_inside() {
    converge(ProjectOtg::new);
    converge(StandInOtg::new);
}

fn converge<O: TestOtg>(make: impl Fn(&SupervisorConfig, &MotionState) -> O) {
    for (base, seed) in [(BOX, 11u64), (POLY, 12u64)] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for case in 0..cases().min(12) {
            let config = config(base, case);
            let (lo, hi) = config.workspace.bounds();
            // A goal 3 cm inside (below the polytope's 1 cm margin: reachable as is).
            let goal = loop {
                let g = Vector3::from_fn(|k, _| rng.random_range(lo[k]..hi[k]));
                if config.workspace.max_excess(&g) <= -0.03 {
                    break g;
                }
            };
            let start = random_viable_state(&mut rng, &config);
            let mut cfg = config.clone();
            cfg.initial_state = start;
            let mut sup = Supervisor::new(cfg);
            let mut otg = make(&config, &start);
            let mut state = start;
            // The target drifts slowly (2 cm/s) towards the goal for 1 s, then stays.
            let first = goal - Vector3::new(0.02, 0.0, 0.0);
            for i in 0..6000 {
                let now = i as Real * T;
                let tf = (now * 60.0).floor() / 60.0;
                let s = (tf / 1.0).min(1.0);
                let v = if s < 1.0 { [0.02, 0.0, 0.0] } else { [0.0; 3] };
                let m = meas(tf, (first + (goal - first) * s).into(), v);
                let cmd = sup.update(now, Some(&m), &state);
                state = otg.step(&cmd.position, &cmd.velocity);
            }
            let err = (state.position - goal).norm();
            assert!(
                err < 1e-6 && state.velocity.norm() < 1e-6,
                "case {case}: error {err} m, |v| {} from {start:?} to {goal}",
                state.velocity.norm()
            );
        }
    }
}
