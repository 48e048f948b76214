//! The calculator: brake, step 1 for every DOF, synchronization, step 2, phase
//! synchronization, checks and the fallback. Fixed-size, no heap.

use super::brake::brake;
use super::input::{ControlInterface, Limits, OtgInput, Synchronization};
use super::profile::Profile;
use super::step1::{Candidate, PositionProblem, Step1, step1};
use super::step2::step2;
use super::trajectory::Trajectory;
use super::transition::{Transition, transition};
use super::velocity::{velocity_step1, velocity_step2};
use crate::Real;

/// Which documented fallback produced a trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FallbackKind {
    /// Step 2 found no profile of the synchronized duration for some DOF; that DOF follows
    /// its own time-optimal profile (it arrives early, the others are synchronized).
    Unsynchronized,
    /// Step 1 found no valid profile for some DOF; that DOF brakes to rest at full jerk
    /// (within its limits) and the trajectory is recomputed in the next cycle.
    Brake,
}

/// Final-state tolerances of a profile (as the peer): position, velocity, acceleration.
const TOL_P: Real = 1e-8;
const TOL_V: Real = 1e-8;
const TOL_A: Real = 1e-10;

/// Per-DOF work of one calculation.
#[derive(Clone, Copy, Debug, Default)]
struct DofPlan {
    /// Profile holding the brake segments (and, once built, the main part).
    start: Profile,
    problem: Option<PositionProblem>,
    s1: Option<Step1>,
    vel: Option<Transition>,
    brake: Real,
    t_min: Real,
    sync: bool,
}

/// Appends half 1, the cruise and half 2 (reversed) of a family candidate.
fn push_candidate(p: &mut Profile, pb: &PositionProblem, c: &Candidate) {
    let (seg, n) = pb.segments(c);
    for &(j, t) in &seg[..n] {
        p.push(j, t);
    }
}

fn push_transition(p: &mut Profile, tr: &Transition) {
    for k in 0..3 {
        p.push(tr.j[k], tr.t[k]);
    }
}

/// Whether a built profile ends in the target state and respects the limits.
fn valid(p: &Profile, lim: &Limits, pf: Option<Real>, vf: Real, af: Real) -> bool {
    let (pe, ve, ae) = p.end();
    let pos_ok = pf.is_none_or(|pf| (pe - pf).abs() <= TOL_P);
    pos_ok
        && (ve - vf).abs() <= TOL_V
        && (ae - af).abs() <= TOL_A
        && p.within_limits(lim.v_min, lim.v_max, lim.a_min, lim.a_max)
}

/// Snaps the last state onto the target (removes rounding residue below the tolerances).
fn snap(p: &mut Profile, pf: Option<Real>, vf: Real, af: Real) {
    let k = p.count;
    if let Some(pf) = pf {
        p.p[k] = pf;
    }
    p.v[k] = vf;
    p.a[k] = af;
}

/// A braking profile: from the start state to rest at full jerk (the fallback).
fn brake_to_rest(p0: Real, v0: Real, a0: Real, lim: &Limits) -> Profile {
    let mut p = Profile::start(p0, v0, a0);
    let (b, v, a) = brake(v0, a0, lim, false);
    for k in 0..b.count {
        p.push(b.seg[k].0, b.seg[k].1);
    }
    p.brake_count = p.count;
    let tr = transition(v, a, 0.0, 0.0, lim.a_max, lim.a_min, lim.j_max);
    push_transition(&mut p, &tr);
    p
}

/// The smallest duration `≥ lower` that no synchronized DOF blocks.
fn synchronize<const N: usize>(plans: &[DofPlan; N], lower: Real) -> Real {
    let blocked = |t: Real| {
        plans.iter().any(|d| {
            d.sync
                && d.s1.is_some_and(|s| {
                    (0..s.blocked_count).any(|k| {
                        let (lo, hi) = s.blocked[k];
                        t > lo + d.brake && t < hi + d.brake
                    })
                })
        })
    };
    if !blocked(lower) {
        return lower;
    }
    let mut best = Real::INFINITY;
    for d in plans.iter().filter(|d| d.sync) {
        if let Some(s) = d.s1 {
            for k in 0..s.blocked_count {
                let hi = s.blocked[k].1 + d.brake;
                if hi >= lower && hi < best && !blocked(hi) {
                    best = hi;
                }
            }
        }
    }
    if best.is_finite() { best } else { lower }
}

/// Computes the trajectory for a validated input. Returns the fallback used, if any.
pub(crate) fn calculate<const N: usize>(
    inp: &OtgInput<N>,
    traj: &mut Trajectory<N>,
) -> Option<FallbackKind> {
    let position = inp.control_interface == ControlInterface::Position;
    let mut fallback: Option<FallbackKind> = None;
    let mut plans = [DofPlan::default(); N];

    // Brake and step 1.
    for i in 0..N {
        let lim = inp.limits(i);
        let (p0, v0, a0) = (
            inp.current_position[i],
            inp.current_velocity[i],
            inp.current_acceleration[i],
        );
        let d = &mut plans[i];
        d.start = Profile::start(p0, v0, a0);
        if !inp.enabled[i] {
            continue;
        }
        let (b, vb, ab) = brake(v0, a0, &lim, position);
        for k in 0..b.count {
            d.start.push(b.seg[k].0, b.seg[k].1);
        }
        d.start.brake_count = d.start.count;
        d.brake = d.start.duration();
        let (vf, af) = (inp.target_velocity[i], inp.target_acceleration[i]);
        if position {
            let (pb_, _, _) = d.start.end();
            let pb = PositionProblem {
                v0: vb,
                a0: ab,
                vf,
                af,
                dp: inp.target_position[i] - pb_,
                lim,
            };
            d.problem = Some(pb);
            d.s1 = step1(&pb);
            match d.s1 {
                Some(s) => d.t_min = d.brake + s.t_min(),
                None => fallback = Some(FallbackKind::Brake),
            }
        } else {
            let tr = velocity_step1(vb, ab, vf, af, &lim);
            d.t_min = d.brake + tr.duration;
            d.vel = Some(tr);
        }
        d.sync = match inp.synchronization {
            Synchronization::None => false,
            Synchronization::TimeIfNecessary => vf != 0.0 || af != 0.0,
            Synchronization::Time | Synchronization::Phase => true,
        };
    }

    // The synchronized duration.
    let mut lower = inp.minimum_duration.unwrap_or(0.0);
    for d in plans.iter() {
        lower = lower.max(d.t_min);
    }
    let t_sync = synchronize(&plans, lower);

    // Step 2 and profiles.
    let mut duration: Real = 0.0;
    for i in 0..N {
        let lim = inp.limits(i);
        let d = plans[i];
        let (vf, af) = (inp.target_velocity[i], inp.target_acceleration[i]);
        let pf = position.then_some(inp.target_position[i]);
        traj.independent[i] = d.t_min;
        let mut prof = d.start;
        if !inp.enabled[i] {
            traj.profiles[i] = prof;
            continue;
        }
        let t_i = if d.sync {
            t_sync
        } else {
            // Own profile, stretched to the minimum duration if one is given.
            match inp.minimum_duration {
                Some(m) if m > d.t_min => m,
                _ => d.t_min,
            }
        };
        let mut ok = false;
        if let (Some(pb), Some(s1)) = (d.problem, d.s1) {
            let best = s1.candidates[s1.best];
            let c = if t_i - d.t_min <= 1e-12 * (1.0 + t_i) {
                Some(best)
            } else {
                step2(&pb, &s1, t_i - d.brake)
            };
            let mut attempt = prof;
            if let Some(c) = c {
                push_candidate(&mut attempt, &pb, &c);
                ok = valid(&attempt, &lim, pf, vf, af);
            }
            if !ok {
                attempt = prof;
                push_candidate(&mut attempt, &pb, &best);
                if valid(&attempt, &lim, pf, vf, af) {
                    fallback.get_or_insert(FallbackKind::Unsynchronized);
                    ok = true;
                }
            }
            prof = attempt;
        } else if let Some(tr) = d.vel {
            let tr2 = if t_i - d.t_min <= 1e-12 * (1.0 + t_i) {
                Some(tr)
            } else {
                let (_, vb, ab) = d.start.end();
                velocity_step2(vb, ab, vf, af, &lim, t_i - d.brake)
            };
            let mut attempt = prof;
            if let Some(t2) = tr2 {
                push_transition(&mut attempt, &t2);
                ok = valid(&attempt, &lim, None, vf, af);
            }
            if !ok {
                attempt = prof;
                push_transition(&mut attempt, &tr);
                if valid(&attempt, &lim, None, vf, af) {
                    fallback.get_or_insert(FallbackKind::Unsynchronized);
                    ok = true;
                }
            }
            prof = attempt;
        }
        if ok {
            snap(&mut prof, pf, vf, af);
        } else {
            fallback = Some(FallbackKind::Brake);
            let (p0, v0, a0) = (
                inp.current_position[i],
                inp.current_velocity[i],
                inp.current_acceleration[i],
            );
            prof = brake_to_rest(p0, v0, a0, &lim);
        }
        duration = duration.max(prof.duration());
        traj.profiles[i] = prof;
    }
    traj.duration = duration;

    if inp.synchronization == Synchronization::Phase && position && fallback.is_none() {
        phase(inp, &plans, traj);
    }
    fallback
}

/// Phase synchronization: when start, target and all velocities and accelerations are
/// collinear (and no DOF brakes), every DOF follows the limiting DOF's profile scaled by its
/// share of the displacement, i.e. a straight line. Kept only if every scaled profile respects
/// its own limits; otherwise the time-synchronized trajectory stays.
fn phase<const N: usize>(inp: &OtgInput<N>, plans: &[DofPlan; N], traj: &mut Trajectory<N>) {
    // Reference: the enabled DOF with the largest independent duration.
    let mut r = usize::MAX;
    for i in 0..N {
        if !inp.enabled[i] || plans[i].brake > 0.0 {
            return;
        }
        if r == usize::MAX || plans[i].t_min > plans[r].t_min {
            r = i;
        }
    }
    if r == usize::MAX {
        return;
    }
    let dr = inp.target_position[r] - inp.current_position[r];
    if dr == 0.0 {
        return;
    }
    let refp = traj.profiles[r];
    let mut out = traj.profiles;
    for i in 0..N {
        if i == r {
            continue;
        }
        let k = (inp.target_position[i] - inp.current_position[i]) / dr;
        let same = |x: Real, xr: Real| (x - k * xr).abs() <= 1e-12 * (1.0 + x.abs());
        if !(same(inp.current_velocity[i], inp.current_velocity[r])
            && same(inp.current_acceleration[i], inp.current_acceleration[r])
            && same(inp.target_velocity[i], inp.target_velocity[r])
            && same(inp.target_acceleration[i], inp.target_acceleration[r]))
        {
            return;
        }
        let mut p = Profile::start(
            inp.current_position[i],
            inp.current_velocity[i],
            inp.current_acceleration[i],
        );
        for s in 0..refp.count {
            p.push(k * refp.j[s], refp.t[s + 1] - refp.t[s]);
        }
        let lim = inp.limits(i);
        let (vf, af) = (inp.target_velocity[i], inp.target_acceleration[i]);
        if !valid(&p, &lim, Some(inp.target_position[i]), vf, af) {
            return;
        }
        snap(&mut p, Some(inp.target_position[i]), vf, af);
        out[i] = p;
    }
    traj.profiles = out;
}
