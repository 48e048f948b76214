//! The trajectory checker: samples a trajectory every cycle and at every switching time and
//! asserts the contract of issue #2 (eqn (4) of the paper, final state, optimality bounds), and
//! the closed-loop `update` + `pass_to_input` contract.
//!
//! It works on any generator through the [`Sampled`] and [`Generator`] traits, so that it is
//! run on rsruckig's trajectories too (`tests/otg_harness.rs`): a failure then points at the
//! algorithm under test, not at the checker.
//!
//! Tolerances: the absolute bounds (limits + 1e-12, |Δa| <= j_max·T + 1e-12, final
//! p, v within 1e-8 and a within 1e-10), each plus 16 ulp of the magnitudes involved, since an
//! absolute 1e-12 is below one ulp once a value exceeds about 4e3 (the high-limit family goes to
//! 1e6); the final position also gets 1e-12 of the largest |p| of the DOF on the trajectory
//! (positions reach 1e5 there, where 1e-8 is only ~700 ulp); every bound also allows for the
//! rounding of the sample time itself (4 ulp of t, times the next derivative). Continuity
//! between samples (the sampled p, v must be the integral of a jerk bounded by j_max) and the
//! reported position extrema are checked to 1e-9 plus 64 ulp; the start state to 1e-12.

use super::case::{Case, Interface, Sync};

/// A computed trajectory as the checker sees it.
pub trait Sampled<const N: usize> {
    /// Total duration [s].
    fn duration(&self) -> f64;
    /// Position, velocity, acceleration of every DOF at time `t`.
    fn state(&self, t: f64) -> ([f64; N], [f64; N], [f64; N]);
    /// Appends the absolute times of every segment boundary of `dof` (brake included).
    fn switching_times(&self, dof: usize, out: &mut Vec<f64>);
    /// Time-optimal duration of each DOF on its own.
    fn independent_min_durations(&self) -> [f64; N];
    /// (min, t_min, max, t_max) of the position of each DOF, where the generator reports them.
    fn position_extrema(&self) -> Option<[(f64, f64, f64, f64); N]>;
}

/// The outcome of one `update` call, as the checker sees it.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    Working,
    Finished,
    Fallback(String),
    Error(String),
}

/// The output of one `update` call.
#[derive(Clone, Debug)]
pub struct Cycle<const N: usize> {
    pub status: Status,
    pub p: [f64; N],
    pub v: [f64; N],
    pub a: [f64; N],
    pub time: f64,
    pub new_calculation: bool,
    pub duration: f64,
}

/// A trajectory generator with a Ruckig-like cycle interface.
pub trait Generator<const N: usize> {
    type Traj: Sampled<N>;
    /// Offline calculation of the whole trajectory.
    fn calculate(&mut self, case: &Case<N>) -> Result<Self::Traj, String>;
    /// Replaces the whole input of the next `update`.
    fn set_input(&mut self, case: &Case<N>);
    /// Replaces only the target state of the input.
    fn set_target(&mut self, pf: &[f64; N], vf: &[f64; N], af: &[f64; N]);
    /// One control cycle.
    fn update(&mut self) -> Cycle<N>;
    /// Feeds the last output state back into the input.
    fn pass_to_input(&mut self);
    /// The trajectory stored in the last output.
    fn output_trajectory(&self) -> Self::Traj;
}

/// What a successful check measured.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    pub duration: f64,
    pub samples: usize,
    /// Largest deviation from the straight line p0 → pf over all samples (phase checks).
    pub line_deviation: f64,
    /// Longer than `MAX_SAMPLES` cycles: sampled coarser than every cycle.
    pub coarse: bool,
}

/// Uniform samples per trajectory at most (20 s at 1 ms).
pub const MAX_SAMPLES: usize = 20_000;

const ULP16: f64 = 16.0 * f64::EPSILON;
const ULP64: f64 = 64.0 * f64::EPSILON;

fn tol(abs: f64, scale: f64) -> f64 {
    abs + ULP16 * scale.abs()
}

/// Tolerance of a limit: 1e-12 plus 64 ulp of the limit.
fn tol_limit(limit: f64) -> f64 {
    1e-12 + ULP64 * limit.abs()
}

fn all_finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// Checks one trajectory of `case` against the contract, sampling every `cycle`
/// seconds and at every switching time. Returns the first violation as a message.
pub fn check_trajectory<const N: usize, S: Sampled<N>>(
    case: &Case<N>,
    traj: &S,
    cycle: f64,
) -> Result<Stats, String> {
    let d = traj.duration();
    if !d.is_finite() || d < 0.0 {
        return Err(format!("duration {d} is not a finite non-negative number"));
    }
    if let Some(md) = case.minimum_duration
        && d < md * (1.0 - 1e-12)
    {
        return Err(format!("duration {d} is below the minimum duration {md}"));
    }
    let position = case.interface == Interface::Position;
    let tmins = traj.independent_min_durations();
    for dof in 0..N {
        if !case.enabled[dof] {
            continue;
        }
        let tm = tmins[dof];
        if !tm.is_finite() || tm < 0.0 {
            return Err(format!(
                "independent min duration {tm} of DOF {dof} is not finite"
            ));
        }
        if d < tm - 1e-12 * d.max(1.0) {
            return Err(format!(
                "duration {d} is shorter than the independent min duration {tm} of DOF {dof}"
            ));
        }
    }

    // Sample times: every cycle, every switching time, and the end.
    // Every cycle, except for trajectories longer than MAX_SAMPLES cycles (rare, counted in
    // `Stats::coarse`): those get MAX_SAMPLES uniform samples plus every switching time.
    let step = cycle.max(d / MAX_SAMPLES as f64);
    let steps = (d / step).floor() as usize;
    let mut times = Vec::with_capacity(steps + 8 * N + 2);
    times.extend((0..=steps).map(|k| k as f64 * step));
    let mut ends = [0.0f64; N];
    let mut sw = Vec::with_capacity(16);
    for (dof, end) in ends.iter_mut().enumerate() {
        sw.clear();
        traj.switching_times(dof, &mut sw);
        for &t in &sw {
            if !t.is_finite() || t < -1e-12 || t > d + 1e-9 * d.max(1.0) {
                return Err(format!(
                    "switching time {t} of DOF {dof} lies outside [0, {d}]"
                ));
            }
            *end = (*end).max(t);
            times.push(t.clamp(0.0, d));
        }
    }
    times.push(d);
    times.sort_by(f64::total_cmp);
    times.dedup();

    // Start state.
    let (p, v, a) = traj.state(0.0);
    for dof in 0..N {
        let ok_p = !position || (p[dof] - case.p0[dof]).abs() <= tol(1e-12, case.p0[dof]);
        let ok_v = (v[dof] - case.v0[dof]).abs() <= tol(1e-12, case.v0[dof]);
        let ok_a = (a[dof] - case.a0[dof]).abs() <= tol(1e-12, case.a0[dof]);
        if !(ok_p && ok_v && ok_a) {
            return Err(format!(
                "state at t = 0 of DOF {dof} is ({}, {}, {}), not the current state ({}, {}, {})",
                p[dof], v[dof], a[dof], case.p0[dof], case.v0[dof], case.a0[dof]
            ));
        }
    }

    // Up to where each DOF is checked: the duration when synchronized, else its own end.
    let sync_all = matches!(case.sync, Sync::Time | Sync::Phase);
    let horizon: [f64; N] = std::array::from_fn(|dof| if sync_all { d } else { ends[dof] });
    let mut released = [false; N];
    let mut pscale = [0.0f64; N];
    let dir: [f64; N] = std::array::from_fn(|dof| case.pf[dof] - case.p0[dof]);
    let lead = (0..N).fold(0, |m, i| if dir[i].abs() > dir[m].abs() { i } else { m });
    let mut line_deviation: f64 = 0.0;
    let (mut pp, mut vp, mut ap) = (p, v, a);
    let mut tp = 0.0;
    let mut positions = Vec::with_capacity(times.len());
    for &t in &times {
        let (p, v, a) = traj.state(t);
        positions.push(p);
        if !(all_finite(&p) && all_finite(&v) && all_finite(&a)) {
            return Err(format!(
                "non-finite state at t = {t}: p {p:?} v {v:?} a {a:?}"
            ));
        }
        let h = t - tp;
        // Rounding of the sample times themselves.
        let dt = 4.0 * f64::EPSILON * t;
        for dof in 0..N {
            // A DOF that ended before the duration (modes none / time-if-necessary) is
            // extrapolated by the generator; that part is not its trajectory.
            if !case.enabled[dof] || t > horizon[dof] {
                continue;
            }
            pscale[dof] = pscale[dof].max(p[dof].abs());
            let (vmin, vmax) = (case.vmin_of(dof), case.vmax[dof]);
            let (amin, amax) = (case.amin_of(dof), case.amax[dof]);
            if !released[dof] {
                released[dof] = is_safe(case, dof, v[dof], a[dof]);
            }
            if !released[dof] && position {
                let (lo, hi) = unsafe_start_velocity_range(case, dof);
                if v[dof] > hi + tol_limit(hi) || v[dof] < lo - tol_limit(lo) {
                    return Err(format!(
                        "velocity {} of DOF {dof} at t = {t} (before a safe state) outside \
                         [{lo}, {hi}], the limits widened only by what the start forces",
                        v[dof]
                    ));
                }
            }
            if released[dof] {
                if position && (v[dof] > vmax + tol_limit(vmax) || v[dof] < vmin - tol_limit(vmin))
                {
                    return Err(format!(
                        "velocity {} of DOF {dof} at t = {t} outside [{vmin}, {vmax}]",
                        v[dof]
                    ));
                }
                if a[dof] > amax + tol_limit(amax) || a[dof] < amin - tol_limit(amin) {
                    return Err(format!(
                        "acceleration {} of DOF {dof} at t = {t} outside [{amin}, {amax}]",
                        a[dof]
                    ));
                }
            }
            if h > 0.0 {
                let j = case.jmax[dof];
                let da = (a[dof] - ap[dof]).abs();
                if da > j * (h + 2.0 * dt) + tol(1e-12, a[dof].abs() + ap[dof].abs() + j * h) {
                    return Err(format!(
                        "|Δa| = {da} of DOF {dof} over [{tp}, {t}] exceeds j_max·Δt = {}",
                        j * h
                    ));
                }
                let rv = (v[dof] - vp[dof] - ap[dof] * h).abs();
                let bound_v = j * h * h / 2.0
                    + 1e-9
                    + ULP64 * (v[dof].abs() + vp[dof].abs() + ap[dof].abs() * h)
                    + 2.0 * dt * (ap[dof].abs() + j * h);
                if rv > bound_v {
                    return Err(format!(
                        "velocity of DOF {dof} over [{tp}, {t}] is not the integral of a jerk \
                         bounded by j_max: residual {rv} > {bound_v}"
                    ));
                }
                if position {
                    let rp = (p[dof] - pp[dof] - vp[dof] * h - ap[dof] * h * h / 2.0).abs();
                    let bound_p = j * h * h * h / 6.0
                        + 1e-9
                        + ULP64 * (p[dof].abs() + pp[dof].abs() + vp[dof].abs() * h)
                        + 2.0 * dt * (vp[dof].abs() + ap[dof].abs() * h + j * h * h);
                    if rp > bound_p {
                        return Err(format!(
                            "position of DOF {dof} over [{tp}, {t}] is not the integral of a \
                             jerk bounded by j_max: residual {rp} > {bound_p}"
                        ));
                    }
                }
            }
        }
        if case.sync == Sync::Phase && position && dir[lead] != 0.0 {
            let s = (p[lead] - case.p0[lead]) / dir[lead];
            for dof in 0..N {
                let dev = (p[dof] - case.p0[dof] - s * dir[dof]).abs();
                line_deviation = line_deviation.max(dev);
            }
        }
        (pp, vp, ap, tp) = (p, v, a, t);
    }

    // Final state: at the duration in the synchronized modes (a DOF may reach its target
    // earlier and continue at the target velocity, which must then end at the target state
    // at the duration), else at each DOF's own end, and at the duration when at rest.
    let synchronized = matches!(case.sync, Sync::Time | Sync::Phase);
    for dof in 0..N {
        if !case.enabled[dof] {
            continue;
        }
        let mut at = vec![if synchronized { d } else { ends[dof] }];
        if !synchronized && case.vf[dof] == 0.0 && case.af[dof] == 0.0 {
            at.push(d);
        }
        for t in at {
            let (p, v, a) = traj.state(t);
            // Plus what the rounding of the end time itself moves the state by.
            let dt = 4.0 * f64::EPSILON * t;
            let (sp, sv, sa) = (v[dof].abs() * dt, a[dof].abs() * dt, case.jmax[dof] * dt);
            let ep = (p[dof] - case.pf[dof]).abs();
            let ev = (v[dof] - case.vf[dof]).abs();
            let ea = (a[dof] - case.af[dof]).abs();
            if (position && ep > tol(1e-8, case.pf[dof]) + 1e-12 * pscale[dof] + sp)
                || ev > tol(1e-8, case.vf[dof]) + sv
                || ea > tol(1e-10, case.af[dof]) + sa
            {
                return Err(format!(
                    "final state of DOF {dof} at t = {t} is ({}, {}, {}), target ({}, {}, {}): \
                     errors {ep:e}, {ev:e}, {ea:e}",
                    p[dof], v[dof], a[dof], case.pf[dof], case.vf[dof], case.af[dof]
                ));
            }
        }
    }

    // Position extrema bound every sample and are attained at their reported times.
    if let Some(ext) = traj.position_extrema().filter(|_| position) {
        for (&t, p) in times.iter().zip(&positions) {
            for dof in 0..N {
                let (lo, _, hi, _) = ext[dof];
                if !case.enabled[dof] {
                    continue;
                }
                if p[dof] < lo - tol(1e-9, lo) || p[dof] > hi + tol(1e-9, hi) {
                    return Err(format!(
                        "position {} of DOF {dof} at t = {t} outside the reported extrema \
                         [{lo}, {hi}]",
                        p[dof]
                    ));
                }
            }
        }
        for (dof, &(lo, tlo, hi, thi)) in ext.iter().enumerate() {
            if !case.enabled[dof] {
                continue;
            }
            let plo = traj.state(tlo).0[dof];
            let phi = traj.state(thi).0[dof];
            if (plo - lo).abs() > tol(1e-9, lo) || (phi - hi).abs() > tol(1e-9, hi) {
                return Err(format!(
                    "extrema of DOF {dof} are not attained: p({tlo}) = {plo} vs min {lo}, \
                     p({thi}) = {phi} vs max {hi}"
                ));
            }
        }
    }

    Ok(Stats {
        duration: d,
        samples: times.len(),
        line_deviation,
        coarse: step > cycle,
    })
}

/// Whether a state of `dof` is inside the limits and not bound to leave them: |a| within, v
/// within, and v still within once a is brought to zero at full jerk. Before the first safe
/// state the limits are not checked: leaving an unsafe start takes the time physics needs.
/// From the first safe state on they are, whatever the generator calls its brake part (a
/// brake ending at the limit up to rounding once exempted a main profile that peaked 8 %
/// above it: tracking episode 2083 of the 10 M run).
pub fn is_safe<const N: usize>(case: &Case<N>, dof: usize, v: f64, a: f64) -> bool {
    let (vmin, vmax) = (case.vmin_of(dof), case.vmax[dof]);
    let (amin, amax) = (case.amin_of(dof), case.amax[dof]);
    let j = case.jmax[dof];
    if a > amax + tol(1e-12, amax) || a < amin - tol(1e-12, amin) {
        return false;
    }
    if case.interface == Interface::Velocity {
        return true;
    }
    let v_at_a_zero = v + a * a.abs() / (2.0 * j);
    let lo = vmin - tol(1e-12, vmin);
    let hi = vmax + tol(1e-12, vmax);
    (lo..=hi).contains(&v) && (lo..=hi).contains(&v_at_a_zero)
}

/// The velocity range a trajectory from the start of `dof` may use before its first safe
/// state: the limits, widened only by what the start forces. Bringing the acceleration to zero
/// at full jerk gives the smallest unavoidable excursion, `v0 + a0·|a0| / (2·j_max)`; from there
/// (or from a start velocity beyond a limit) a brake returns to the limit it left without
/// crossing the other one. Before session 8 a head profile from such a start swung past the
/// *opposite* velocity limit (e.g. to -0.54 with v_min = -0.112, target_va case 22621 of the
/// 1 M run) and was counted "shorter than rsruckig": only [`is_safe`] guarded this part, and
/// the state was never safe during the swing.
pub fn unsafe_start_velocity_range<const N: usize>(case: &Case<N>, dof: usize) -> (f64, f64) {
    let (v0, a0) = (case.v0[dof], case.a0[dof]);
    let forced = v0 + a0 * a0.abs() / (2.0 * case.jmax[dof]);
    let lo = case.vmin_of(dof).min(v0).min(forced);
    let hi = case.vmax[dof].max(v0).max(forced);
    (lo, hi)
}

/// Checks the per-cycle invariants of one output against the previous state: finite, limits
/// (for the DOFs `released` from their unsafe start, see [`is_safe`]), |Δa| <= j_max·T.
pub fn check_cycle<const N: usize>(
    case: &Case<N>,
    prev_a: &[f64; N],
    out: &Cycle<N>,
    cycle: f64,
    released: &[bool; N],
) -> Result<(), String> {
    if !(all_finite(&out.p) && all_finite(&out.v) && all_finite(&out.a)) {
        return Err(format!("non-finite output at time {}: {out:?}", out.time));
    }
    for dof in 0..N {
        if !case.enabled[dof] {
            continue;
        }
        let j = case.jmax[dof];
        let da = (out.a[dof] - prev_a[dof]).abs();
        // Plus the rounding of the sample time itself.
        let dt = 8.0 * f64::EPSILON * out.time;
        if da > j * (cycle + dt) + tol(1e-12, out.a[dof].abs() + prev_a[dof].abs() + j * cycle) {
            return Err(format!(
                "|Δa| = {da} of DOF {dof} in one cycle exceeds j_max·T = {}",
                j * cycle
            ));
        }
        if !released[dof] {
            continue;
        }
        let (vmin, vmax) = (case.vmin_of(dof), case.vmax[dof]);
        let (amin, amax) = (case.amin_of(dof), case.amax[dof]);
        if case.interface == Interface::Position
            && (out.v[dof] > vmax + tol_limit(vmax) || out.v[dof] < vmin - tol_limit(vmin))
        {
            return Err(format!(
                "output velocity {} of DOF {dof} outside [{vmin}, {vmax}]",
                out.v[dof]
            ));
        }
        if out.a[dof] > amax + tol_limit(amax) || out.a[dof] < amin - tol_limit(amin) {
            return Err(format!(
                "output acceleration {} of DOF {dof} outside [{amin}, {amax}]",
                out.a[dof]
            ));
        }
    }
    Ok(())
}

/// Runs `case` in closed loop (`update`, then `pass_to_input`) until Finished and checks the
/// cycle contract: one calculation at the first cycle only, time advancing by one cycle, each
/// output equal to the stored trajectory at that time, Working before the end and Finished
/// at it with the target state, and the per-cycle invariants of [`check_cycle`].
pub fn check_closed_loop<const N: usize, G: Generator<N>>(
    case: &Case<N>,
    g: &mut G,
    cycle: f64,
) -> Result<usize, String> {
    g.set_input(case);
    let mut prev_a = case.a0;
    let mut released = [false; N];
    let mut ends = [0.0f64; N];
    let mut traj = None;
    let mut duration = 0.0;
    let mut k = 0usize;
    loop {
        k += 1;
        let out = g.update();
        if let Status::Error(e) | Status::Fallback(e) = &out.status {
            return Err(format!("cycle {k}: status {e}"));
        }
        if k == 1 {
            if !out.new_calculation {
                return Err("first cycle did not calculate".into());
            }
            let t = g.output_trajectory();
            duration = t.duration();
            let mut sw = Vec::new();
            for (dof, end) in ends.iter_mut().enumerate() {
                sw.clear();
                t.switching_times(dof, &mut sw);
                *end = sw.iter().copied().fold(0.0, f64::max);
            }
            traj = Some(t);
        } else if out.new_calculation {
            return Err(format!(
                "cycle {k} recalculated although the input was passed back"
            ));
        }
        let Some(traj) = traj.as_ref() else {
            return Err("no trajectory".into());
        };
        let expected_time = k as f64 * cycle;
        if (out.time - expected_time).abs() > 1e-9 {
            return Err(format!(
                "cycle {k}: time {} instead of {expected_time}",
                out.time
            ));
        }
        for (dof, r) in released.iter_mut().enumerate() {
            if !*r {
                *r = is_safe(case, dof, out.v[dof], out.a[dof]);
            }
        }
        // A DOF past its own end (modes none / time-if-necessary) is extrapolated.
        let checked: [bool; N] = std::array::from_fn(|d| released[d] && out.time <= ends[d]);
        check_cycle(case, &prev_a, &out, cycle, &checked).map_err(|e| format!("cycle {k}: {e}"))?;
        let before_end = out.time < duration - 1e-9;
        let after_end = out.time > duration + 1e-9;
        match out.status {
            Status::Working if after_end => {
                return Err(format!(
                    "cycle {k}: Working at {} after the end {duration}",
                    out.time
                ));
            }
            Status::Finished if before_end => {
                return Err(format!(
                    "cycle {k}: Finished at {} before the end {duration}",
                    out.time
                ));
            }
            _ => {}
        }
        if out.status == Status::Working {
            let (p, v, a) = traj.state(out.time);
            for dof in 0..N {
                let bad = (out.p[dof] - p[dof]).abs() > tol(1e-10, p[dof])
                    || (out.v[dof] - v[dof]).abs() > tol(1e-10, v[dof])
                    || (out.a[dof] - a[dof]).abs() > tol(1e-10, a[dof]);
                if bad {
                    return Err(format!(
                        "cycle {k}: output of DOF {dof} ({}, {}, {}) differs from the \
                         trajectory at t = {} ({}, {}, {})",
                        out.p[dof], out.v[dof], out.a[dof], out.time, p[dof], v[dof], a[dof]
                    ));
                }
            }
        } else {
            // Finished: the target state (position possibly advanced by the target motion
            // during the fraction of a cycle past the end).
            let over = (out.time - duration).max(0.0);
            for dof in 0..N {
                let ended_early = ends[dof] < duration - 1e-9;
                let at_rest = case.vf[dof] == 0.0 && case.af[dof] == 0.0;
                if !case.enabled[dof] || (ended_early && !at_rest) {
                    continue;
                }
                let slack = case.vf[dof].abs() * over + case.af[dof].abs() * over * over;
                let ep = (out.p[dof] - case.pf[dof]).abs();
                let ev = (out.v[dof] - case.vf[dof]).abs();
                let ea = (out.a[dof] - case.af[dof]).abs();
                let position = case.interface == Interface::Position;
                if (position && ep > tol(1e-8, case.pf[dof]) + slack)
                    || ev > tol(1e-8, case.vf[dof]) + case.af[dof].abs() * over
                    || ea > tol(1e-10, case.af[dof])
                {
                    return Err(format!(
                        "cycle {k}: Finished with DOF {dof} at ({}, {}, {}), target ({}, {}, {})",
                        out.p[dof],
                        out.v[dof],
                        out.a[dof],
                        case.pf[dof],
                        case.vf[dof],
                        case.af[dof]
                    ));
                }
            }
            return Ok(k);
        }
        if k as f64 > duration / cycle + 2.0 {
            return Err(format!(
                "not Finished after {k} cycles, duration {duration}"
            ));
        }
        prev_a = out.a;
        g.pass_to_input();
    }
}
