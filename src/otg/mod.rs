//! On-line trajectory generation (stage: target → **otg** → osc).
//!
//! Every control cycle, [`Otg::update`] computes from the arbitrary current state `(p, v, a)`
//! of every DOF a time-optimal, time-synchronized, jerk-limited trajectory to a target
//! `(p, v, a)` under per-DOF limits (`v`, `a`, `j`; optional asymmetric `v_min`, `a_min`) and
//! outputs the state one cycle ahead (eqn (4) of the paper holds whatever the targets do).
//!
//! ```
//! use otg_servo::otg::{Otg, OtgInput, OtgOutput, OtgStatus};
//! let mut otg = Otg::<1>::new(0.001);
//! let mut input = OtgInput::<1>::default(); // limits 1, 1, 1
//! input.target_position = [1.0];
//! let mut output = OtgOutput::default();
//! let mut status = otg.update(&input, &mut output);
//! assert!((output.duration() - 3.174_802_103_9).abs() < 1e-9);
//! while status == OtgStatus::Working {
//!     output.pass_to_input(&mut input);
//!     status = otg.update(&input, &mut output);
//! }
//! assert_eq!(status, OtgStatus::Finished);
//! assert!((output.new_position[0] - 1.0).abs() < 1e-8);
//! ```
//!
//! ## Algorithm (files named by what they solve)
//! - [`input`](OtgInput): plain data with safe defaults; `validate` rejects NaN/inf, limits that
//!   are not > 0 (max) / < 0 (min), target velocity / acceleration outside the limits, and
//!   target accelerations that cannot be reached within the velocity limits.
//! - `brake`: a pre-trajectory (≤ 3 constant-jerk segments) for states outside the limits.
//! - `transition`: time-optimal velocity transitions (the halves of every profile).
//! - `step1`: per-DOF time-optimal profile = half 1 to a peak velocity, cruise, half 2; the
//!   candidates are the roots of the displacement in the peak velocity, plus cruises at the
//!   limits; `step1_peak` evaluates that displacement from per-call constants, `step1_turn`
//!   holds the head / tail families (a turning acceleration instead of a peak velocity).
//! - `blocked`: the blocked duration intervals: each gap between consecutive candidate
//!   durations is feasible or blocked as a whole, decided once, lazily (closed-form bound of
//!   `step2_bound`, else step 2 as the witness).
//! - `step2`: a profile of a prescribed duration (cruise at a free velocity); `step2_newton`
//!   its peak-family roots by bracketed Newton on closed-form slopes.
//! - `velocity`: the velocity interface (steps 1 and 2).
//! - `roots`: bounded Brent and bracketed Newton / Halley: every iteration count is capped, so a
//!   worst-case time exists.
//! - `calculator`: synchronization (time, phase, time-if-necessary, none, minimum duration),
//!   checks and the fallback ([`FallbackKind`]).
//! - [`Trajectory`]: per-DOF profiles, sampling, extrema, switching times.
//! - [`DynOtg`]: the same generator for a DOF count chosen at run time (1–16), vector input
//!   and output, lengths checked by name; an `Otg<N>` inside, so its results are bit-identical.
//!
//! ## Fallback
//! If step 2 finds no profile of the synchronized duration for a DOF, that DOF follows its own
//! time-optimal profile ([`FallbackKind::Unsynchronized`]). If step 1 finds no valid profile,
//! that DOF brakes to rest ([`FallbackKind::Brake`]). Either way the output is continuous and
//! within the limits this cycle, and the trajectory is recomputed next cycle.
//!
//! ## Disabled DOFs
//! A DOF with `enabled[i] == false` continues from its current state with zero jerk.
//!
//! ## Profile families
//! - *Peak*: half 1 to a peak velocity at zero acceleration, cruise, half 2 (every profile
//!   whose acceleration crosses zero between the halves, and the cruises at the limits).
//! - *Head* / *Tail*: a first (last) jerk segment to a turning acceleration, a plateau there,
//!   and a time-optimal transition (profiles whose acceleration turns without crossing zero).
//! - *Snap*: near-degenerate inputs (nothing, the acceleration change alone, or the velocity
//!   transition alone, when that already ends within the final-state tolerances
//!   1e-8 / 1e-8 / 1e-10, as the peer accepts).
//! - *Alternating* (step 2 only): four jerk segments `s, −s, s, −s` without plateaus, for
//!   durations inside a gap of the other families (the acceleration turns three times).
//!
//! Synchronization tries durations in increasing order (the largest minimal duration, then
//! every DOF's step-1 candidate durations outside every DOF's known blocked gaps, and for the
//! velocity interface the left ends of its feasible duration intervals) and keeps the first
//! one for which every synchronized DOF has a valid profile of exactly that duration.
//!
//! ## Known limits
//! - Step 2 covers cruises at any velocity, the head / tail families with a free plateau (its
//!   time in closed form; when the grid of turning accelerations finds nothing, the edges of
//!   the feasible range are searched too), the alternating family and the snapped profiles,
//!   by sampled searches, not the peer's closed forms per profile shape: a hole (a duration
//!   where rsruckig has a valid profile and step 2 none) cannot be excluded. The blocked-gap
//!   audit shows none in 1.86 M probes of 4 M problems since session 13 (156 before: roots
//!   next to infeasible stretches of the turning acceleration, `step2.rs`). When step 2
//!   fails where a profile is known to exist, a denser search of that DOF (the safety net,
//!   at most once per answer; unreached on the test families) looks for the end of a blocked
//!   interval step 1 missed and offers it as a later synchronization candidate. Measured (README, OTG section): 0 failures in the 220 000 CI
//!   cases and in 1 000 368 cases; of the 21 failures of the 10 M run, 20 are fixed or were
//!   the peer's (a profile beyond the jerk limit) and 1 is a time-optimal profile step 1
//!   misses (target_va 53772); 0 fallback cycles in the paper scenario.
//! - Work per calculation is bounded: at most `N·(MAX_CANDIDATES + 1) + 1` synchronized
//!   durations are tried, each building the DOFs until the first that fails (the one that
//!   failed last is tried first), every search has a fixed number of grid points and every
//!   root finder a fixed iteration cap. [`Trajectory::work`] counts what one calculation did.
//! - Speed: step 1 isolates the roots of the displacement exactly per smooth piece, in the
//!   peak velocity and in the head / tail families' turning acceleration (stationary points
//!   from polynomials of degree ≤ 3), then one bracketed iteration per monotone part (Halley
//!   steps on the peak family's closed-form slope and curvature, Newton steps in the head / tail
//!   families); step 2's peak roots by Newton. The whole `update` needs about 0.73× rsruckig's
//!   instructions at the end of session 10; its times against rsruckig are in the README (OTG
//!   section).

// Per-DOF arrays are indexed in parallel throughout; index loops read clearer here.
#![allow(clippy::needless_range_loop)]

mod blocked;
mod brake;
mod calculator;
pub mod cartesian;
mod dynamic;
mod input;
#[allow(clippy::module_inception)]
mod otg;
mod profile;
mod reference;
mod roots;
mod step1;
mod step1_peak;
mod step1_turn;
mod step2;
mod step2_bound;
mod step2_newton;
mod trajectory;
mod transition;
mod velocity;

pub use calculator::{CalculationWork, FallbackKind};
pub use dynamic::{DofCountError, DynOtg, DynOtgInput, DynOtgOutput, MAX_DYN_DOFS};
pub use input::{
    ControlInterface, InputError, InputErrorReason, InputField, OtgInput, Synchronization,
};
pub use otg::{Otg, OtgOutput, OtgStatus};
pub use profile::PositionExtrema;
pub use reference::CartesianReference;
pub use trajectory::Trajectory;

#[cfg(test)]
mod oracle_tests;
