//! Blocked duration intervals of one DOF: the durations, between its step-1 candidate
//! durations, for which it has no profile (only with a moving or accelerating target).
//!
//! ## A target at rest has none, whatever the start
//! With `vf = af = 0` there is no blocked duration, also when the start moves or accelerates
//! (or brakes first): if a profile reaches the target at rest after `T`, the same profile
//! followed by a rest at the target (zero jerk, `v = a = 0`, inside every limit since
//! `v_min < 0 < v_max`, `a_min < 0 < a_max`) reaches it after any `T' > T` too, so every
//! duration from `t_min` on has a profile. A moving target has no such rest to append, and
//! that is where blocked intervals come from.
//!
//! ## Every gap between consecutive candidate durations is all feasible or all blocked
//! Let `F` be the set of durations for which the DOF has a profile (of any family) and
//! `d_0 = t_min < d_1 < … < d_m` its distinct step-1 candidate durations. `F` is closed (a
//! limit of profiles of durations `T_k → T` is a profile of duration `T`: the segment
//! durations stay bounded and the end-state and limit constraints are closed). A boundary
//! point `T*` of `F` other than `t_min` is a duration that the profiles of `F` reach only from
//! one side: a profile there is *extremal in time* among the profiles near it, and the
//! profiles extremal in time are exactly the ones step 1 enumerates (Ruckig's argument, and
//! ours: on the peak family the durations of the profiles with cruise `vc` are
//! `τ(vc) = T(vc) + (Δp − D(vc))/vc` on the set where the cruise time `(Δp − D)/vc` is `≥ 0`,
//! whose ends are the roots of `D = Δp` (zero cruise) and the velocity limits (cruise at the
//! limit), both step-1 candidates; likewise the plateau families end at a zero plateau or at
//! the acceleration limit). So every boundary of `F` is some `d_k`, and `F` meets each open
//! gap `(d_k, d_{k+1})` either in the whole gap or not at all: one probe anywhere inside a
//! gap decides it. Above `d_m` every duration is feasible (a cruise at a velocity `vc → 0`
//! of the sign of `Δp − D(0)` lasts as long as needed), and below `t_min` none is.
//!
//! This is not tuned to any test: `blocked_intervals_agree_with_step2` decides every gap of
//! the README's slow closed-loop input and of 20 000 random moving-target problems (the
//! bound, else step 2 at the gap's midpoint, then at 0.3 and 0.7 of it), probes each gap at
//! four other points with an oracle independent of the derivation where it can be (step 2, or
//! rsruckig with that minimum duration), and asserts that every probe agrees with the gap's
//! state: a failure of the argument above, or of step 1's completeness, shows there as a
//! *mixed* gap. None in 300 000 problems (35 359 gaps); the largest number of blocked gaps of
//! one DOF seen there is 4 (more than the two intervals the former pairing kept).

//! ## How a gap is decided, and what it costs
//! Lazily, once per gap and calculation, only when the synchronization loop reaches it
//! ([`Gaps`]): first the closed-form bound of `step2_bound` at the gap's midpoint (a proof of
//! infeasibility under the jerk limit alone, so a proof for the whole gap); if that does not
//! speak, the gap is taken as feasible and step 2 is the constructive witness at the duration
//! the loop tries. If step 2 finds no profile there, the gap is blocked (by the argument
//! above, no point of it has one); step 2 is never asked again inside it. Only a failure at a
//! duration already shown feasible in this calculation (a step-1 candidate's, one above
//! `d_m`, or a second point of a gap where step 2 already succeeded) contradicts the argument:
//! that is where the calculator's missed-root search stays as the safety net (counted in
//! `CalculationWork::missed_root`).

#[cfg(test)]
use super::calculator::CalculationWork;
use super::step1::{Family, MAX_CANDIDATES, PositionProblem, Step1};
#[cfg(test)]
use super::step2::step2;
use super::step2_bound::infeasible;
use crate::Real;

/// What is known about one gap between consecutive distinct candidate durations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum Gap {
    /// Nothing evaluated yet.
    #[default]
    Unknown,
    /// The bound did not rule it out: feasible unless step 2 finds no profile in it.
    Open,
    /// No duration inside has a profile.
    Blocked,
    /// Step 2 found a profile inside (so every duration inside has one).
    Feasible,
}

/// Where a duration lies relative to the candidate durations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Place {
    /// Below the minimal duration.
    Below,
    /// At candidate duration `k` (within `1e-12` relative).
    At(usize),
    /// Inside gap `k`, `(d[k], d[k + 1])`.
    Inside(usize),
    /// Above the largest candidate duration.
    Above,
}

/// The gaps of one DOF: its sorted distinct candidate durations (without brake) and what is
/// known about each gap between them. Fixed size, no heap; decided lazily (module doc), and
/// built lazily too: the durations are read from step 1's candidates on the first question
/// about a duration other than the minimal one (a DOF that only ever gets its own
/// time-optimal duration, e.g. the one that sets the synchronized duration, never needs them).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Gaps {
    d: [Real; MAX_CANDIDATES],
    n: usize,
    state: [Gap; MAX_CANDIDATES],
    /// Whether `d[..n]` holds the candidate durations, sorted and free of near-duplicates.
    sorted: bool,
    /// Every gap is feasible (a target at rest, or a snapped DOF; module doc).
    all_feasible: bool,
    /// The smallest candidate duration (`d[0]` once sorted).
    d_min: Real,
}

/// Where [`Gaps::witness`] asks step 2 (fractions of the gap, in order).
#[cfg(test)]
const WITNESS: [Real; 3] = [0.5, 0.3, 0.7];

/// Two candidate durations closer than this (relative to `1 + t`) are one.
const SAME: Real = 1e-12;

impl Gaps {
    /// The gaps of `s1`; with a target at rest (or a snapped, near-degenerate DOF, whose
    /// held profiles end within the tolerances only) every gap is feasible (module doc).
    /// Copies nothing yet: the questions pass `s1` again ([`Self::blocked`],
    /// [`Self::record`]).
    #[inline]
    pub fn new(pb: &PositionProblem, s1: &Step1) -> Self {
        let at_rest = pb.vf == 0.0 && pb.af == 0.0;
        let snapped = s1.count > 0 && s1.candidates[s1.best].family == Family::Snap;
        Self {
            d: [0.0; MAX_CANDIDATES],
            n: s1.count,
            state: [Gap::Unknown; MAX_CANDIDATES],
            sorted: false,
            all_feasible: at_rest || snapped,
            // The time-optimal candidate's duration is the smallest (step 1 takes the
            // first of the smallest; every duration is finite).
            d_min: if s1.count > 0 {
                s1.t_min()
            } else {
                Real::INFINITY
            },
        }
    }

    /// Copies the candidate durations of `s1` (the step 1 `Self::new` got), sorts them
    /// (insertion sort, `n ≤ MAX_CANDIDATES`) and drops near-duplicates, once.
    #[inline]
    fn sort(&mut self, s1: &Step1) {
        if self.sorted {
            return;
        }
        self.sorted = true;
        for (d, c) in self.d.iter_mut().zip(&s1.candidates[..self.n]) {
            *d = c.duration;
        }
        if self.all_feasible {
            self.state = [Gap::Feasible; MAX_CANDIDATES];
        }
        for i in 1..self.n {
            let mut k = i;
            while k > 0 && self.d[k - 1] > self.d[k] {
                self.d.swap(k - 1, k);
                k -= 1;
            }
        }
        let mut m = 0;
        for i in 0..self.n {
            let x = self.d[i];
            if m == 0 || x - self.d[m - 1] > SAME * (1.0 + x) {
                self.d[m] = x;
                m += 1;
            }
        }
        self.n = m;
    }

    /// Where `t` lies if that needs no sorted durations: at or below the minimal one (the
    /// first step of [`Self::locate`], whose `d[0]` is the minimum).
    #[inline]
    fn locate_at_minimum(&self, t: Real) -> Option<Place> {
        if self.n == 0 {
            return None;
        }
        if (t - self.d_min).abs() <= SAME * (1.0 + t.abs()) {
            Some(Place::At(0))
        } else if t < self.d_min {
            Some(Place::Below)
        } else {
            None
        }
    }

    /// Where `t` lies, sorting first if needed.
    #[inline]
    fn place(&mut self, s1: &Step1, t: Real) -> Place {
        if let Some(p) = self.locate_at_minimum(t) {
            return p;
        }
        self.sort(s1);
        self.locate(t)
    }

    /// Where duration `t` (without brake) lies; needs the sorted durations ([`Self::place`]
    /// sorts them first).
    fn locate(&self, t: Real) -> Place {
        debug_assert!(self.sorted);
        let eps = SAME * (1.0 + t.abs());
        for k in 0..self.n {
            if (t - self.d[k]).abs() <= eps {
                return Place::At(k);
            }
            if t < self.d[k] {
                return if k == 0 {
                    Place::Below
                } else {
                    Place::Inside(k - 1)
                };
            }
        }
        Place::Above
    }

    /// The state of gap `k`, evaluating the closed-form bound at its midpoint first if
    /// nothing is known yet.
    fn probe(&mut self, pb: &PositionProblem, k: usize) -> Gap {
        if self.state[k] == Gap::Unknown {
            let mid = 0.5 * (self.d[k] + self.d[k + 1]);
            self.state[k] = if infeasible(pb, mid) {
                Gap::Blocked
            } else {
                Gap::Open
            };
        }
        self.state[k]
    }

    /// Whether duration `t` (without brake) is known to have no profile, evaluating the bound
    /// for its gap if needed. Never for a candidate duration or one above them.
    #[inline]
    pub fn blocked(&mut self, pb: &PositionProblem, s1: &Step1, t: Real) -> bool {
        let place = self.place(s1, t);
        if let Place::Inside(k) = place {
            self.probe(pb, k) == Gap::Blocked
        } else {
            place == Place::Below
        }
    }

    /// The end `d[k + 1]` of the gap containing `t` if that gap is already known blocked (no
    /// evaluation). Before the durations are sorted no gap has been decided at all.
    pub fn known_blocked_end(&self, t: Real) -> Option<Real> {
        if !self.sorted {
            return None;
        }
        match self.locate(t) {
            Place::Inside(k) if self.state[k] == Gap::Blocked => Some(self.d[k + 1]),
            _ => None,
        }
    }

    /// Records step 2's answer at `t` (without brake). Returns `true` when a failure
    /// contradicts what is known (a candidate duration, one above them, or a gap where step 2
    /// already succeeded): the calculator's safety net then searches for a missed root.
    #[inline]
    pub fn record(&mut self, s1: &Step1, t: Real, found: bool) -> bool {
        // `if let`, not a `match`: a jump table on the place was a mispredicted indirect
        // branch; the common answers (at the minimum, above) share one test.
        let place = self.place(s1, t);
        if let Place::Inside(k) = place {
            if found {
                self.state[k] = Gap::Feasible;
                false
            } else if self.state[k] == Gap::Feasible {
                true
            } else {
                self.state[k] = Gap::Blocked;
                false
            }
        } else {
            !found && place != Place::Below
        }
    }

    /// Decides an open gap `k` with step 2 as the constructive witness, at the fractions
    /// [`WITNESS`] of the gap (the first profile found ends it): feasible if one exists,
    /// blocked otherwise. Several points, because step 2 searches by sampling: a hole (a
    /// duration where rsruckig has a profile and step 2 finds none; 8e-5 of the audit's probes
    /// before session 13, none in 1.86 M since) cannot be excluded, and a hole is no proof
    /// that a gap is blocked. The calculator takes its failure at the duration it tries as the
    /// witness instead (one point: a further failing step 2 is the slow path), so a hole there
    /// costs at most the rest of that gap in that calculation (a later candidate is used).
    #[cfg(test)]
    pub fn witness(
        &mut self,
        pb: &PositionProblem,
        s1: &Step1,
        k: usize,
        work: &mut CalculationWork,
    ) -> Gap {
        self.sort(s1);
        if self.state[k] == Gap::Open {
            let (lo, hi) = (self.d[k], self.d[k + 1]);
            let found = WITNESS
                .iter()
                .any(|f| step2(pb, s1, lo + f * (hi - lo), work).is_some());
            self.state[k] = if found { Gap::Feasible } else { Gap::Blocked };
        }
        self.state[k]
    }

    /// Number of distinct candidate durations.
    #[cfg(test)]
    pub fn len(&mut self, s1: &Step1) -> usize {
        self.sort(s1);
        self.n
    }

    /// Decides every gap as the calculator would (the bound at the midpoint, else step 2 at
    /// the midpoint as the witness) and returns the blocked intervals, ascending.
    #[cfg(test)]
    pub fn decide_all(
        &mut self,
        pb: &PositionProblem,
        s1: &Step1,
    ) -> ([(Real, Real); MAX_CANDIDATES], usize) {
        self.sort(s1);
        let mut work = CalculationWork::default();
        let mut out = [(0.0, 0.0); MAX_CANDIDATES];
        let mut m = 0;
        for k in 0..self.n.saturating_sub(1) {
            if self.probe(pb, k) == Gap::Open {
                self.witness(pb, s1, k, &mut work);
            }
            if self.state[k] == Gap::Blocked {
                out[m] = (self.d[k], self.d[k + 1]);
                m += 1;
            }
        }
        (out, m)
    }
}

/// The exact blocked intervals against step 2, probed at points other than the derivation's.
#[cfg(test)]
mod tests {
    use super::super::brake::brake;
    use super::super::input::Limits;
    use super::super::profile::Profile;
    use super::super::step1::step1;
    use super::*;
    use crate::math::SplitMix;

    /// The closed loop's slow retarget (README, closed-loop section): 3 DOF, limits 1 / 5 / 50.
    fn replay_problems() -> [PositionProblem; 3] {
        let p0 = [-0.44293, -0.05576, 0.56144];
        let v0 = [-0.29881, 0.38001, -0.03995];
        let a0 = [0.65862, -2.32724, 1.09773];
        let pf = [-0.46605, 0.01401, 0.54988];
        let vf = [-0.15663, 0.45757, -0.06733];
        let lim = Limits {
            v_max: 1.0,
            v_min: -1.0,
            a_max: 5.0,
            a_min: -5.0,
            j_max: 50.0,
        };
        core::array::from_fn(|i| {
            let (b, vb, ab) = brake(v0[i], a0[i], &lim, true);
            let mut pr = Profile::start(p0[i], v0[i], a0[i]);
            for k in 0..b.count {
                pr.push(b.seg[k].0, b.seg[k].1);
            }
            PositionProblem {
                v0: vb,
                a0: ab,
                vf: vf[i],
                af: 0.0,
                dp: pf[i] - pr.end().0,
                lim,
                p_tol: 1e-8,
                optimum_only: false,
            }
        })
    }

    /// Audit counts.
    #[derive(Default)]
    struct Audit {
        gaps: usize,
        blocked: usize,
        /// Blocked gaps shown by the bound (the others by step 2's witness).
        proven: usize,
        false_blocks: usize,
        unreported: usize,
        /// Gaps where the oracle finds a profile at some probes and none at others.
        mixed: usize,
        /// Probes where step 2 finds no profile but rsruckig finds one of that duration.
        step2_holes: usize,
        most_intervals: usize,
    }

    /// rsruckig's answer for the 1-DOF problem with `minimum_duration = t`: whether its
    /// trajectory lasts exactly `t` (to 1e-9 relative) within the jerk limit, i.e. it has a
    /// profile of that duration. Only for problems without a brake (whose durations are
    /// rsruckig's too). Its step 2 can return a profile whose jerk exceeds the limit (seen
    /// 16× the limit; README, "rsruckig jerk violations"): that is no profile.
    fn ruckig_has(pb: &PositionProblem, t: Real) -> bool {
        use rsruckig::prelude as rk;
        let l = &pb.lim;
        let mut r = rk::InputParameter::<1>::new(None);
        r.current_position = rk::DataArrayOrVec::Stack([0.0]);
        r.current_velocity = rk::DataArrayOrVec::Stack([pb.v0]);
        r.current_acceleration = rk::DataArrayOrVec::Stack([pb.a0]);
        r.target_position = rk::DataArrayOrVec::Stack([pb.dp]);
        r.target_velocity = rk::DataArrayOrVec::Stack([pb.vf]);
        r.target_acceleration = rk::DataArrayOrVec::Stack([pb.af]);
        r.max_velocity = rk::DataArrayOrVec::Stack([l.v_max]);
        r.min_velocity = Some(rk::DataArrayOrVec::Stack([l.v_min]));
        r.max_acceleration = rk::DataArrayOrVec::Stack([l.a_max]);
        r.min_acceleration = Some(rk::DataArrayOrVec::Stack([l.a_min]));
        r.max_jerk = rk::DataArrayOrVec::Stack([l.j_max]);
        r.minimum_duration = Some(t);
        let mut otg = rk::Ruckig::<1, rk::IgnoreErrorHandler>::new(None, 0.001);
        let mut traj = rk::Trajectory::new(None);
        matches!(otg.calculate(&r, &mut traj), Ok(rk::RuckigResult::Working))
            && (traj.get_duration() - t).abs() <= 1e-9 * t.max(1.0)
            && traj.get_profiles()[0][0]
                .j
                .iter()
                .all(|j| j.abs() <= l.j_max * (1.0 + 1e-9))
    }

    /// Probes every gap between consecutive distinct candidate durations (wider than 1e-9
    /// relative) at 4 interior points other than the midpoint the derivation uses, with an
    /// oracle independent of the derivation where possible: step 2, or rsruckig with that
    /// minimum duration (problems without brake). A gap reported blocked where the oracle
    /// finds a profile is a false block; one reported feasible where it finds none at any
    /// probe is unreported; one where it finds some but not all is mixed (a gap that is
    /// neither, against the module doc's argument).
    fn audit(pb: &PositionProblem, verbose: bool, a: &mut Audit) {
        let Some(s) = step1(pb) else {
            return;
        };
        let mut gaps = Gaps::new(pb, &s);
        let (blocked, nb) = gaps.decide_all(pb, &s);
        a.most_intervals = a.most_intervals.max(nb);
        let no_brake = brake(pb.v0, pb.a0, &pb.lim, true).0.count == 0;
        let mut w = CalculationWork::default();
        for k in 1..gaps.len(&s) {
            let (lo, hi) = (gaps.d[k - 1], gaps.d[k]);
            if hi - lo <= 1e-9 * (1.0 + hi) {
                continue;
            }
            a.gaps += 1;
            let mut found = 0;
            for f in [0.2, 0.4, 0.6, 0.8] {
                let t = lo + f * (hi - lo);
                let ours = step2(pb, &s, t, &mut w).is_some();
                let theirs = no_brake && ruckig_has(pb, t);
                a.step2_holes += usize::from(theirs && !ours);
                if theirs && !ours {
                    eprintln!("{pb:?}: step 2 finds no profile of duration {t:e}, rsruckig one");
                }
                found += usize::from(ours || theirs);
            }
            let mid = 0.5 * (lo + hi);
            let reported = blocked[..nb].iter().any(|&(a, b)| mid > a && mid < b);
            a.blocked += usize::from(reported);
            a.proven += usize::from(reported && infeasible(pb, mid));
            a.false_blocks += usize::from(reported && found > 0);
            a.unreported += usize::from(!reported && found == 0);
            a.mixed += usize::from(found > 0 && found < 4);
            if verbose || (reported && found > 0) || (!reported && found < 4) {
                eprintln!(
                    "{pb:?} gap ({lo}, {hi}): reported blocked {reported}, profiles at {found} of 4"
                );
            }
        }
    }

    /// Every gap's state agrees with the oracle (step 2 or rsruckig) at four other points (0
    /// false blocks, 0 gaps reported feasible where it finds nothing, 0 mixed gaps), and step 2
    /// finds a profile wherever rsruckig has one (0 holes), over the replay input and
    /// `OTG_SERVO_BLOCKED_CASES` (default 20 000, at least 4000) random moving-target problems.
    #[test]
    fn blocked_intervals_agree_with_step2() {
        let mut r = SplitMix(29);
        let mut a = Audit::default();
        for (i, pb) in replay_problems().iter().enumerate() {
            eprintln!("replay DOF {i}:");
            audit(pb, true, &mut a);
        }
        // The session-4 audit's 4000 problems first, then more of every displacement scale.
        let cases: usize = std::env::var("OTG_SERVO_BLOCKED_CASES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(20_000);
        for i in 0..cases.max(4000) {
            let mut pb = PositionProblem::random(&mut r);
            pb.dp *= if i < 4000 {
                0.3
            } else {
                [0.03, 0.3, 1.0][i % 3]
            };
            audit(&pb, false, &mut a);
        }
        eprintln!(
            "{} gaps, {} blocked ({} by the bound), {} false blocks, {} unreported, {} mixed; step 2 missed \
             rsruckig's profile at {} probes; at most {} blocked intervals per DOF",
            a.gaps,
            a.blocked,
            a.proven,
            a.false_blocks,
            a.unreported,
            a.mixed,
            a.step2_holes,
            a.most_intervals
        );
        assert!(a.gaps > 300 && a.blocked > 100, "{} {}", a.gaps, a.blocked);
        assert_eq!((a.false_blocks, a.unreported, a.mixed), (0, 0, 0));
        // No duration where rsruckig has a valid profile and step 2 none (before session 13:
        // 1 probe here with the default count, 156 with 4 000 000 problems; since: 0 there).
        assert_eq!(a.step2_holes, 0);
    }

    /// The replay input's known intervals (README, session 4): DOF 0 is blocked between its
    /// candidates 0.10969 and 0.28886 s and nowhere else; DOF 1 between 0.21879 and 0.30298.
    #[test]
    fn replay_intervals() {
        let pbs = replay_problems();
        for (i, want) in [(0, (0.10969, 0.28886)), (1, (0.21879, 0.30298))] {
            let s = step1(&pbs[i]).expect("step 1");
            let (b, n) = Gaps::new(&pbs[i], &s).decide_all(&pbs[i], &s);
            assert_eq!(n, 1, "DOF {i}: {:?}", &b[..n]);
            assert!(
                (b[0].0 - want.0).abs() < 1e-5 && (b[0].1 - want.1).abs() < 1e-5,
                "DOF {i}: {:?}",
                b[0]
            );
        }
    }

    /// A target at rest: no blocked gap whatever the start.
    #[test]
    fn target_at_rest_has_no_blocked_gap() {
        let mut r = SplitMix(3);
        for _ in 0..500 {
            let mut pb = PositionProblem::random(&mut r);
            (pb.vf, pb.af) = (0.0, 0.0);
            let s = step1(&pb).expect("step 1");
            let (_, n) = Gaps::new(&pb, &s).decide_all(&pb, &s);
            assert_eq!(n, 0, "{pb:?}");
        }
    }
}
