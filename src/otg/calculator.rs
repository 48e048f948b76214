//! The calculator: brake, step 1 for every DOF, synchronization, step 2, phase
//! synchronization, checks and the fallback. Fixed-size, no heap.

use super::blocked::Gaps;
use super::brake::brake;
use super::input::{ControlInterface, Limits, OtgInput, Synchronization};
use super::profile::Profile;
use super::step1::{Candidate, Family, PositionProblem, Step1, end_tolerances, step1_into};
use super::step2::{missed_root, step2_with};
use super::step2_newton::Halves;
use super::trajectory::Trajectory;
use super::transition::{Transition, transition};
use super::velocity::{velocity_candidates, velocity_step1, velocity_step2};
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

/// What one calculation did: counts of its expensive steps (to find the paths behind slow
/// calls; see `examples/10_otg_tail.rs`). Plain counters, no cost worth measuring.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CalculationWork {
    /// Synchronized durations tried (0 when no DOF is synchronized).
    pub durations_tried: u32,
    /// Step-2 solves (a profile of a prescribed duration), all DOFs.
    pub step2: u32,
    /// Durations skipped for a DOF without a step-2 solve because they lie in one of its
    /// blocked gaps (shown by the closed-form bound of `step2_bound`, or by an earlier step-2
    /// failure in the same gap; `blocked.rs`).
    pub step2_infeasible: u32,
    /// Step-2 solves that needed the sampled search of the peak family.
    pub step2_grid: u32,
    /// Step-2 solves that needed the head / tail search.
    pub step2_turn: u32,
    /// Step-2 solves that needed the alternating-family search.
    pub step2_alternating: u32,
    /// Searches for a root step 1 missed: the safety net, run only when step 2 fails where a
    /// profile is known to exist (a step-1 candidate's duration, one above them all, or a gap
    /// where step 2 already found one); unreached on the test families.
    pub missed_root: u32,
    /// Step-2 roots of the peak family where the bracketed Newton reached its iteration cap
    /// and bounded Brent finished (`step2_newton`).
    pub step2_fallback: u32,
    /// Gaps between a DOF's candidate durations shown blocked by step 2's failure (the ones
    /// the closed-form bound did not show are counted in `step2_infeasible`).
    pub gaps_blocked: u32,
}

/// Synchronization tries per DOF beyond the first: every try moves to a larger candidate
/// duration, and each DOF offers at most `MAX_CANDIDATES` step-1 durations (its blocked-interval
/// ends among them) plus one found by [`missed_root`].
const MAX_TRIES: usize = super::step1::MAX_CANDIDATES + 1;

/// Final-position tolerance of a profile (as the peer), plus 1e-12 of the position magnitudes.
const TOL_P: Real = 1e-8;

/// Per-DOF work of one calculation. The generator keeps one per DOF between calculations
/// ([`Plans`]), so that a calculation does not initialize them (1.4 kB per DOF); every field is
/// set or reset before it is read ([`calculate`]).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct DofPlan {
    /// Profile holding the brake segments (and, once built, the main part).
    start: Profile,
    problem: Option<PositionProblem>,
    s1: Option<Step1>,
    vel: Option<Transition>,
    /// Velocity interface: durations where its patterns start to be feasible (without brake).
    vel_starts: [Real; 4],
    brake: Real,
    t_min: Real,
    sync: bool,
    /// What is known about the gaps between the DOF's candidate durations (`blocked.rs`).
    gaps: Gaps,
    /// A zero-cruise profile step 1 missed (the end of a blocked interval), found when step 2
    /// failed at a synchronized duration inside that interval.
    missed: Option<Candidate>,
    /// The duration (without brake) after which [`missed_root`] last searched: its answer
    /// (`missed`) stays valid for every later failure before `missed`'s duration, and a
    /// search that found nothing is never repeated (there is nothing longer).
    missed_after: Option<Real>,
}

/// The per-DOF work space of a generator's calculations (no state carried from one to the
/// next: [`calculate`] resets what it reads).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plans<const N: usize>([DofPlan; N]);

impl<const N: usize> Default for Plans<N> {
    fn default() -> Self {
        Self([DofPlan::default(); N])
    }
}

impl DofPlan {
    /// Everything a calculation reads before writing it, as [`Default`] has it (the profile
    /// `start` is restarted and the step-1 slot `s1` set by the calculation itself; `gaps` is
    /// read only with `s1` and `vel_starts` only with `vel`, each set with it).
    #[inline]
    fn reset(&mut self) {
        self.problem = None;
        self.vel = None;
        self.brake = 0.0;
        self.t_min = 0.0;
        self.sync = false;
        self.missed = None;
        self.missed_after = None;
    }
}

/// Appends half 1, the cruise and half 2 (reversed) of a family candidate.
///
/// A cruise starts from the exactly known state `(vp, 0)`: integrating half 1 leaves a
/// rounding residue in the acceleration (of the order of ε times the largest acceleration on
/// the way, far above what [`Profile::push`] snaps), and a residue of 1e-14 over a 97 s cruise
/// took the velocity 1.1e-12 past its limit (asymmetric case 179010 of the 10 M run).
/// `halves`: those of `c.vp` if already evaluated. A peak candidate is pushed from its halves
/// directly (the segments [`PositionProblem::segments`] would list, in the same order: it
/// skips the zero durations that [`Profile::push`] skips).
#[inline]
fn push_candidate(p: &mut Profile, pb: &PositionProblem, c: &Candidate, halves: Option<&Halves>) {
    if c.family == Family::Peak {
        let (h1, h2) = halves.copied().unwrap_or_else(|| pb.halves(c.vp));
        let before = p.count;
        for k in 0..3 {
            p.push(h1.j[k], h1.t[k]);
        }
        if c.tc > 0.0 {
            let k = p.count;
            let a_scale = pb.lim.a_max.max(-pb.lim.a_min);
            if k > before
                && (p.v[k] - c.vp).abs() <= 1e-9 * (1.0 + c.vp.abs())
                && p.a[k].abs() <= 1e-9 * (1.0 + a_scale)
            {
                p.v[k] = c.vp;
                p.a[k] = 0.0;
            }
            p.push(0.0, c.tc);
        }
        for k in (0..3).rev() {
            p.push(h2.j[k], h2.t[k]);
        }
        return;
    }
    let (seg, n) = pb.segments(c);
    for &(j, t) in &seg[..n] {
        p.push(j, t);
    }
}

#[inline]
fn push_transition(p: &mut Profile, tr: &Transition) {
    for k in 0..3 {
        p.push(tr.j[k], tr.t[k]);
    }
}

/// Whether a built profile ends in the target state and respects the limits. Leading
/// segments that start with the velocity still outside its limits and bring it back (a brake
/// that cannot avoid an overshoot with the given jerk) become part of the brake
/// ([`Profile::absorb_outside_start`]).
#[inline]
fn valid(p: &mut Profile, lim: &Limits, pf: Option<Real>, vf: Real, af: Real) -> bool {
    if pf.is_some() {
        p.absorb_outside_start(lim.v_min, lim.v_max);
    }
    let (pe, ve, ae) = p.end();
    let (tv, ta) = end_tolerances(lim, p.duration());
    let pos_ok = pf.is_none_or(|pf| (pe - pf).abs() <= TOL_P + 1e-12 * p.p[0].abs().max(pf.abs()));
    pos_ok
        && (ve - vf).abs() <= tv
        && (ae - af).abs() <= ta
        && if pf.is_some() {
            p.within_limits(lim.v_min, lim.v_max, lim.a_min, lim.a_max)
        } else {
            // The velocity interface limits the acceleration only (as the peer).
            p.within_limits(Real::NEG_INFINITY, Real::INFINITY, lim.a_min, lim.a_max)
        }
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

/// The smallest duration `> after` among the synchronized DOFs' step-1 candidate durations
/// (each a duration at which that DOF surely has a profile), skipping every duration inside
/// a gap already known blocked for some synchronized DOF (such a gap is jumped over whole).
fn next_candidate<const N: usize>(plans: &[DofPlan; N], mut after: Real) -> Option<Real> {
    // Every jump passes at least one candidate duration: bounded by their number.
    for _ in 0..N * (super::step1::MAX_CANDIDATES + 2) {
        let t = smallest_candidate(plans, after)?;
        let mut end: Option<Real> = None;
        for d in plans.iter().filter(|d| d.sync && d.s1.is_some()) {
            if let Some(e) = d.gaps.known_blocked_end(t - d.brake) {
                end = Some(end.map_or(e + d.brake, |x: Real| x.max(e + d.brake)));
            }
        }
        match end {
            // The next try is the blocked gap's end (a candidate) or beyond.
            Some(e) => after = e - 2e-12 * (1.0 + e.abs()),
            None => return Some(t),
        }
    }
    None
}

/// The smallest candidate duration `> after` of the synchronized DOFs, unfiltered.
fn smallest_candidate<const N: usize>(plans: &[DofPlan; N], after: Real) -> Option<Real> {
    let mut best = Real::INFINITY;
    let eps = 1e-12 * (1.0 + after.abs());
    for d in plans.iter().filter(|d| d.sync) {
        if d.vel.is_some() {
            for &t0 in &d.vel_starts {
                let t = t0 + d.brake;
                if t > after + eps && t < best {
                    best = t;
                }
            }
        }
        if let Some(s) = &d.s1 {
            for k in 0..s.count {
                let t = s.candidates[k].duration + d.brake;
                if t > after + eps && t < best {
                    best = t;
                }
            }
        }
        if let Some(c) = &d.missed {
            let t = c.duration + d.brake;
            if t > after + eps && t < best {
                best = t;
            }
        }
    }
    best.is_finite().then_some(best)
}

/// Whether DOF `d` surely has no profile of duration `t` (with brake): `t` lies in one of its
/// blocked gaps (the closed-form bound is evaluated once per gap, when first needed).
#[inline]
fn shown_infeasible(d: &mut DofPlan, t: Real) -> bool {
    match (&d.problem, &d.s1) {
        (Some(pb), Some(s1)) => d.gaps.blocked(pb, s1, t - d.brake),
        _ => false,
    }
}

/// The missed-root search of DOF `d` after step 2 failed at `t` (without brake) where a
/// profile is known to exist, unless an earlier search already answered for `t`.
fn safety_net(d: &mut DofPlan, t: Real, work: &mut CalculationWork) {
    let answered = match (d.missed_after, &d.missed) {
        (Some(_), None) => true,
        (Some(_), Some(c)) => c.duration > t + 1e-12 * (1.0 + t),
        (None, _) => false,
    };
    if let (Some(pb), false) = (&d.problem, answered) {
        work.missed_root += 1;
        d.missed = missed_root(pb, t);
        d.missed_after = Some(t);
    }
}

/// Whether a synchronized profile really lasts `t` (its own time-optimal one always does).
#[inline]
fn lasts(p: &Profile, t: Real, own: bool) -> bool {
    own || (p.duration() - t).abs() <= 1e-10 * t.max(1.0)
}

/// Builds into `out` the profile of DOF `i` with duration `t_i` (its own time-optimal one
/// when `t_i` is its minimal duration); `false` if no valid profile was found (`out` is then
/// unspecified). Step 2 builds its candidates there directly.
fn build_dof<const N: usize>(
    inp: &OtgInput<N>,
    i: usize,
    d: &DofPlan,
    t_i: Real,
    work: &mut CalculationWork,
    out: &mut Profile,
) -> bool {
    let lim = inp.limits(i);
    let (vf, af) = (inp.target_velocity[i], inp.target_acceleration[i]);
    let own = t_i - d.t_min <= 1e-12 * (1.0 + t_i);
    if let (Some(pb), Some(s1)) = (&d.problem, &d.s1) {
        let pf = Some(inp.target_position[i]);
        // The real profile of a candidate, built in `out` and checked (the only check of a
        // step-2 profile: step 2 goes on searching when this rejects one).
        let build = |out: &mut Profile, c: &Candidate, halves: Option<&Halves>| {
            out.restart_from(&d.start);
            push_candidate(out, pb, c, halves);
            valid(out, &lim, pf, vf, af) && lasts(out, t_i, own)
        };
        if own {
            return build(out, &s1.candidates[s1.best], None);
        }
        let t = t_i - d.brake;
        if step2_with(pb, s1, t, work, |c, h| build(out, c, h)).is_some() {
            return true;
        }
        match d
            .missed
            .filter(|c| (c.duration - t).abs() <= 1e-12 * (1.0 + t))
        {
            Some(c) => build(out, &c, None),
            None => false,
        }
    } else if let Some(tr) = &d.vel {
        let tr2 = if own {
            *tr
        } else {
            let (_, vb, ab) = d.start.end();
            match velocity_step2(vb, ab, vf, af, &lim, t_i - d.brake) {
                Some(tr2) => tr2,
                None => return false,
            }
        };
        out.restart_from(&d.start);
        push_transition(out, &tr2);
        valid(out, &lim, None, vf, af) && lasts(out, t_i, own)
    } else {
        false
    }
}

/// Computes the trajectory for a validated input. Returns the fallback used, if any.
pub(crate) fn calculate<const N: usize>(
    inp: &OtgInput<N>,
    traj: &mut Trajectory<N>,
    plans: &mut Plans<N>,
) -> Option<FallbackKind> {
    let position = inp.control_interface == ControlInterface::Position;
    let mut fallback: Option<FallbackKind> = None;
    let plans = &mut plans.0;
    let mut work = CalculationWork::default();
    // One enabled DOF without a minimum duration always takes its own time-optimal profile,
    // and so does every DOF that is not synchronized (a minimum duration only lengthens the
    // trajectory; a target at rest is held after arriving, see the end of this function).
    let alone = inp.minimum_duration.is_none() && inp.enabled.iter().filter(|&&e| e).count() == 1;

    // Which DOFs are synchronized: all, none, or those with a moving or accelerating target.
    let sync_all = matches!(
        inp.synchronization,
        Synchronization::Time | Synchronization::Phase
    );
    let sync_if_necessary = inp.synchronization == Synchronization::TimeIfNecessary;

    // Brake and step 1.
    for i in 0..N {
        let lim = inp.limits(i);
        let (p0, v0, a0) = (
            inp.current_position[i],
            inp.current_velocity[i],
            inp.current_acceleration[i],
        );
        let d = &mut plans[i];
        d.reset();
        d.start.restart(p0, v0, a0);
        if !inp.enabled[i] {
            d.s1 = None;
            continue;
        }
        let (b, vb, ab) = brake(v0, a0, &lim, position);
        for k in 0..b.count {
            d.start.push(b.seg[k].0, b.seg[k].1);
        }
        d.start.brake_count = d.start.count;
        d.brake = d.start.duration();
        let (vf, af) = (inp.target_velocity[i], inp.target_acceleration[i]);
        d.sync = sync_all || (sync_if_necessary && (vf != 0.0 || af != 0.0));
        if position {
            let (pb_, _, _) = d.start.end();
            let pb = PositionProblem {
                v0: vb,
                a0: ab,
                vf,
                af,
                dp: inp.target_position[i] - pb_,
                p_tol: TOL_P + 1e-12 * p0.abs().max(inp.target_position[i].abs()),
                lim,
                optimum_only: alone || !d.sync,
            };
            d.problem = Some(pb);
            step1_into(&pb, &mut d.s1);
            match &d.s1 {
                Some(s) => {
                    d.t_min = d.brake + s.t_min();
                    d.gaps = Gaps::new(&pb, s);
                }
                None => fallback = Some(FallbackKind::Brake),
            }
        } else {
            d.s1 = None;
            let tr = velocity_step1(vb, ab, vf, af, &lim);
            d.t_min = d.brake + tr.duration;
            d.vel = Some(tr);
            d.vel_starts = velocity_candidates(vb, ab, vf, af, &lim);
        }
    }

    // The synchronized duration: the smallest duration ≥ every minimal duration for which
    // every synchronized DOF has a profile. Tried in increasing order: the largest minimal
    // duration, then the step-1 candidate durations above it that lie in no DOF's known
    // blocked gap (at most `N · MAX_CANDIDATES` tries).
    let mut lower = inp.minimum_duration.unwrap_or(0.0);
    for d in plans.iter() {
        lower = lower.max(d.t_min);
    }
    for i in 0..N {
        traj.independent[i] = plans[i].t_min;
    }
    let mut t_sync = lower;
    let mut synced = false;
    let out = &mut traj.profiles;
    // The DOF that failed the last try is tried first (it is the likeliest to fail again).
    let mut first = 0;
    for _ in 0..MAX_TRIES * N + 1 {
        work.durations_tried += 1;
        // First what the gaps say for every DOF (the closed-form bound once per gap), then
        // the builds: a duration inside a blocked gap costs no search and no build of the
        // others, and a step-2 failure blocks its whole gap (`blocked.rs`).
        let mut failed = None;
        for k in 0..N {
            let i = (first + k) % N;
            if inp.enabled[i] && plans[i].sync && shown_infeasible(&mut plans[i], t_sync) {
                failed = Some(i);
                break;
            }
        }
        let proven = failed.is_some();
        if proven {
            work.step2_infeasible += 1;
        } else {
            for k in 0..N {
                let i = (first + k) % N;
                if !(inp.enabled[i] && plans[i].sync) {
                    continue;
                }
                let ok = build_dof(inp, i, &plans[i], t_sync, &mut work, &mut out[i]);
                let d = &mut plans[i];
                if let Some(s1) = &d.s1 {
                    let t = t_sync - d.brake;
                    let contradiction = d.gaps.record(s1, t, ok);
                    work.gaps_blocked += u32::from(!ok && !contradiction);
                    // Safety net: step 2 failed where a profile is known to exist, so step 1
                    // may have missed a root; its end is then a later candidate (searched at
                    // most once per DOF and answer).
                    if contradiction {
                        safety_net(d, t, &mut work);
                    }
                }
                if !ok {
                    failed = Some(i);
                    break;
                }
            }
        }
        let Some(i) = failed else {
            synced = true;
            break;
        };
        first = i;
        match next_candidate(plans, t_sync) {
            Some(t) => t_sync = t,
            None => break,
        }
    }
    let mut duration: Real = 0.0;
    for i in 0..N {
        let d = &plans[i];
        if !inp.enabled[i] {
            out[i] = d.start;
            continue;
        }
        let ok = if d.sync && synced {
            true
        } else if d.sync {
            // Fallback: synchronized where possible at the lower bound, own profile otherwise.
            build_dof(inp, i, d, lower, &mut work, &mut out[i]) || {
                fallback.get_or_insert(FallbackKind::Unsynchronized);
                build_dof(inp, i, d, d.t_min, &mut work, &mut out[i])
            }
        } else {
            // Not synchronized: its own time-optimal profile (as the peer; a minimum duration
            // only lengthens the trajectory).
            build_dof(inp, i, d, d.t_min, &mut work, &mut out[i])
        };
        // No NaN or infinity ever leaves the calculator: brake instead.
        let (pe, ve, ae) = out[i].end();
        if !(ok
            && pe.is_finite()
            && ve.is_finite()
            && ae.is_finite()
            && out[i].duration().is_finite())
        {
            fallback = Some(FallbackKind::Brake);
            out[i] = brake_to_rest(
                inp.current_position[i],
                inp.current_velocity[i],
                inp.current_acceleration[i],
                &inp.limits(i),
            );
        }
        duration = duration.max(out[i].duration());
    }
    if let Some(m) = inp.minimum_duration {
        duration = duration.max(m);
    }
    // An unsynchronized DOF with a target at rest must still be there at the end of the
    // trajectory. A snapped profile (near-degenerate input) ends only within the tolerances,
    // and continuing with its residual velocity can drift out of them before the others
    // arrive (near_degenerate case 547658 of the 10 M run: 1.00002e-8 off after 17 ms): such
    // a DOF gets a profile of the whole duration instead.
    for i in 0..N {
        let d = &plans[i];
        let (pf, vf, af) = (
            inp.target_position[i],
            inp.target_velocity[i],
            inp.target_acceleration[i],
        );
        if !position || !inp.enabled[i] || d.sync || vf != 0.0 || af != 0.0 {
            continue;
        }
        if out[i].duration() >= duration {
            continue;
        }
        let lim = inp.limits(i);
        let (pe, ve, ae) = out[i].at(duration);
        let (tv, ta) = end_tolerances(&lim, duration);
        let tp = TOL_P + 1e-12 * out[i].p[0].abs().max(pf.abs());
        if (pe - pf).abs() <= tp && ve.abs() <= tv && ae.abs() <= ta {
            continue;
        }
        let mut p = out[i];
        if build_dof(inp, i, d, duration, &mut work, &mut p) {
            out[i] = p;
        }
    }
    traj.duration = duration;
    traj.work = work;

    if inp.synchronization == Synchronization::Phase && position && fallback.is_none() {
        phase(inp, plans, traj);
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
        let lim = inp.limits(i);
        if k.abs() * inp.max_jerk[r] > lim.j_max * (1.0 + 1e-12) {
            return;
        }
        for s in 0..refp.count {
            p.push(k * refp.j[s], refp.t[s + 1] - refp.t[s]);
        }
        let (vf, af) = (inp.target_velocity[i], inp.target_acceleration[i]);
        if !valid(&mut p, &lim, Some(inp.target_position[i]), vf, af) {
            return;
        }
        out[i] = p;
    }
    traj.profiles = out;
}
