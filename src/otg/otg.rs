//! The cycle interface: [`Otg::update`] once per control cycle, Ruckig-like.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use super::calculator::{FallbackKind, Plans, calculate};
use super::input::{InputError, OtgInput};
use super::trajectory::Trajectory;
use crate::Real;

/// The outcome of one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OtgStatus {
    /// On the trajectory, not yet at its end.
    Working,
    /// This cycle's output is the target state (the time reached the duration).
    Finished,
    /// A numerical step failed; the documented fallback produced this output (continuous,
    /// within the limits); the trajectory is recomputed in the next cycle.
    Fallback(FallbackKind),
    /// The input was rejected before any computation; the output is untouched.
    InvalidInput(InputError),
}

/// The output of one cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OtgOutput<const N: usize> {
    /// Position for the next cycle [unit].
    pub new_position: [Real; N],
    /// Velocity for the next cycle [unit/s].
    pub new_velocity: [Real; N],
    /// Acceleration for the next cycle [unit/s²].
    pub new_acceleration: [Real; N],
    /// The trajectory being followed.
    pub trajectory: Trajectory<N>,
    /// Time on the current trajectory [s].
    pub time: Real,
    /// Whether this cycle computed a new trajectory.
    pub new_calculation: bool,
    /// Duration of this cycle's computation [µs] (0 without a new calculation).
    pub calculation_duration_us: Real,
    /// Which calculation `trajectory` holds (unique over all generators; none by default).
    pub(crate) calculation: CalculationId,
}

/// A calculation, unique over every generator of the process: the generator's number (one per
/// generator and per clone, never 0) and its own count of calculations. The default (`0, 0`)
/// is no calculation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct CalculationId {
    generator: u64,
    count: u64,
}

impl<const N: usize> Default for OtgOutput<N> {
    fn default() -> Self {
        Self {
            new_position: [0.0; N],
            new_velocity: [0.0; N],
            new_acceleration: [0.0; N],
            trajectory: Trajectory::default(),
            time: 0.0,
            new_calculation: false,
            calculation_duration_us: 0.0,
            calculation: CalculationId::default(),
        }
    }
}

impl<const N: usize> OtgOutput<N> {
    /// Copies the new state into the current state of `input` (the OTG's state feedback).
    pub fn pass_to_input(&self, input: &mut OtgInput<N>) {
        input.current_position = self.new_position;
        input.current_velocity = self.new_velocity;
        input.current_acceleration = self.new_acceleration;
    }

    /// Duration of the trajectory [s].
    pub fn duration(&self) -> Real {
        self.trajectory.duration()
    }

    /// Time-optimal duration of each DOF on its own [s].
    pub fn independent_min_durations(&self) -> [Real; N] {
        self.trajectory.independent_min_durations()
    }
}

/// Source of generator numbers: unique over the process (one per generator and per clone), so
/// that with each generator's own count of calculations an output is never taken to hold a
/// trajectory it does not hold. Drawn at construction: the cycle needs no atomic operation (a
/// locked read-modify-write there drained the store buffer behind every calculation).
static GENERATORS: AtomicU64 = AtomicU64::new(1);

/// A fresh generator number.
fn generator_number() -> u64 {
    GENERATORS.fetch_add(1, Ordering::Relaxed)
}

/// The on-line trajectory generator for `N` DOFs.
///
/// The trajectory being followed lives in the output ([`OtgOutput::trajectory`], as in the
/// peer), not in the generator: `update` samples it from there and copies nothing per cycle.
/// Pass the same output every cycle; an output that does not hold this generator's last
/// trajectory (a fresh one, or one another generator wrote) makes the next `update`
/// recompute, so the result never depends on which output is passed.
#[derive(Debug)]
pub struct Otg<const N: usize> {
    cycle_time: Real,
    /// The last input, with its current state replaced by the last output.
    last: Option<OtgInput<N>>,
    /// The last calculation used a fallback: recompute in the next cycle.
    retry: bool,
    time: Real,
    /// This generator's number ([`GENERATORS`]).
    generator: u64,
    /// The last calculation (by this generator, or by the one it was cloned from; none yet:
    /// the default). The next one is `(generator, count + 1)`: after a clone the count goes on
    /// under the new number.
    calculation: CalculationId,
    /// The calculations' per-DOF work space.
    plans: Plans<N>,
}

impl<const N: usize> Clone for Otg<N> {
    /// The same state, under a new generator number: the clone's calculations are its own,
    /// while an output holding the last calculation before the clone is recognized by both.
    fn clone(&self) -> Self {
        Self {
            cycle_time: self.cycle_time,
            last: self.last,
            retry: self.retry,
            time: self.time,
            generator: generator_number(),
            calculation: self.calculation,
            plans: Plans::default(),
        }
    }
}

impl<const N: usize> Otg<N> {
    /// An OTG with control cycle `cycle_time` [s] (e.g. 0.001).
    pub fn new(cycle_time: Real) -> Self {
        Self {
            cycle_time,
            last: None,
            retry: false,
            time: 0.0,
            generator: generator_number(),
            calculation: CalculationId::default(),
            plans: Plans::default(),
        }
    }

    /// The control cycle [s].
    pub fn cycle_time(&self) -> Real {
        self.cycle_time
    }

    /// One cycle: recompute the trajectory if `input` changed (other than by being the last
    /// output passed back) or `output` does not hold this generator's last trajectory, advance
    /// the time by one cycle and write the state there.
    ///
    /// Hot: no allocation, locking, logging or formatting.
    pub fn update(&mut self, input: &OtgInput<N>, output: &mut OtgOutput<N>) -> OtgStatus {
        if let Err(e) = input.validate() {
            return OtgStatus::InvalidInput(e);
        }
        let mut fallback = None;
        output.new_calculation = false;
        output.calculation_duration_us = 0.0;
        if self.retry
            || self.calculation == CalculationId::default()
            || output.calculation != self.calculation
            || self.last.as_ref() != Some(input)
        {
            let t0 = Instant::now();
            fallback = calculate(input, &mut output.trajectory, &mut self.plans);
            self.calculation = CalculationId {
                generator: self.generator,
                count: self.calculation.count + 1,
            };
            output.calculation = self.calculation;
            self.retry = fallback.is_some();
            self.time = 0.0;
            output.new_calculation = true;
            output.calculation_duration_us = t0.elapsed().as_secs_f64() * 1e6;
        }
        self.time += self.cycle_time;
        let (p, v, a) = output.trajectory.at_time(self.time);
        output.new_position = p;
        output.new_velocity = v;
        output.new_acceleration = a;
        output.time = self.time;
        let mut last = *input;
        output.pass_to_input(&mut last);
        self.last = Some(last);
        match fallback {
            Some(k) => OtgStatus::Fallback(k),
            None if self.time >= output.trajectory.duration() => OtgStatus::Finished,
            None => OtgStatus::Working,
        }
    }

    /// Offline: validate `input` and compute its trajectory into `trajectory` (no cycle
    /// advance). Returns [`OtgStatus::Working`] on success.
    pub fn calculate(&mut self, input: &OtgInput<N>, trajectory: &mut Trajectory<N>) -> OtgStatus {
        if let Err(e) = input.validate() {
            return OtgStatus::InvalidInput(e);
        }
        match calculate(input, trajectory, &mut self.plans) {
            Some(k) => OtgStatus::Fallback(k),
            None => OtgStatus::Working,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(target: Real) -> OtgInput<1> {
        OtgInput::<1> {
            target_position: [target],
            ..Default::default()
        }
    }

    /// A random valid input of 3 DOFs: every DOF enabled or not, either interface, every
    /// synchronization, a minimum duration or none, states inside or outside the limits.
    fn random_input(r: &mut crate::math::SplitMix) -> OtgInput<3> {
        use super::super::input::{ControlInterface, Synchronization};
        let mut i = OtgInput::<3>::default();
        for k in 0..3 {
            let (vm, am, jm) = (
                r.range([1.0, 3.0]),
                r.range([0.5, 2.0]),
                r.range([1.0, 10.0]),
            );
            i.max_velocity[k] = vm;
            i.max_acceleration[k] = am;
            i.max_jerk[k] = jm;
            i.current_position[k] = r.range([-2.0, 2.0]);
            i.current_velocity[k] = r.range([-1.3, 1.3]) * vm;
            i.current_acceleration[k] = r.range([-1.2, 1.2]) * am;
            i.target_position[k] = r.range([-2.0, 2.0]);
            if r.uniform() < 0.5 {
                i.target_velocity[k] = r.range([-0.5, 0.5]) * vm;
                i.target_acceleration[k] = r.range([-0.5, 0.5]) * am;
            }
            i.enabled[k] = r.uniform() < 0.8;
        }
        i.control_interface = if r.uniform() < 0.8 {
            ControlInterface::Position
        } else {
            ControlInterface::Velocity
        };
        i.synchronization = match (4.0 * r.uniform()) as usize {
            0 => Synchronization::Time,
            1 => Synchronization::Phase,
            2 => Synchronization::TimeIfNecessary,
            _ => Synchronization::None,
        };
        if r.uniform() < 0.3 {
            i.minimum_duration = Some(r.range([0.0, 5.0]));
        }
        i
    }

    #[test]
    fn one_generator_calculates_as_fresh_ones() {
        // The per-DOF work space a generator keeps between calculations carries nothing from
        // one to the next: a sequence of unrelated inputs (DOFs enabled and disabled, both
        // interfaces, every synchronization) on one generator gives, bit for bit, the
        // trajectories and states of a fresh generator per input.
        let mut r = crate::math::SplitMix(71);
        let mut kept = Otg::<3>::new(0.001);
        let mut out = OtgOutput::<3>::default();
        let mut n = 0;
        for _ in 0..20_000 {
            let i = random_input(&mut r);
            if i.validate().is_err() {
                continue;
            }
            let (mut fresh, mut fresh_out) = (Otg::<3>::new(0.001), OtgOutput::<3>::default());
            let (a, b) = (kept.update(&i, &mut out), fresh.update(&i, &mut fresh_out));
            assert_eq!(a, b, "{i:?}");
            assert!(out.new_calculation);
            assert_eq!(out.trajectory, fresh_out.trajectory, "{i:?}");
            assert_eq!(
                (out.new_position, out.new_velocity, out.new_acceleration),
                (
                    fresh_out.new_position,
                    fresh_out.new_velocity,
                    fresh_out.new_acceleration
                )
            );
            n += 1;
        }
        assert!(n > 15_000, "{n}");
    }

    #[test]
    fn an_output_is_recognized_only_by_the_generator_that_filled_it() {
        let (mut a, mut b) = (Otg::<1>::new(0.001), Otg::<1>::new(0.001));
        let (mut oa, mut ob) = (OtgOutput::<1>::default(), OtgOutput::<1>::default());
        let (ia, ib) = (input(1.0), input(-1.0));
        a.update(&ia, &mut oa);
        b.update(&ib, &mut ob);
        // The same output and the input passed back: no new calculation.
        let mut next = ia;
        oa.pass_to_input(&mut next);
        a.update(&next, &mut oa);
        assert!(!oa.new_calculation);
        // Another generator's output (the same input otherwise) or a fresh one: recomputed.
        oa.pass_to_input(&mut next);
        let mut swapped = ob;
        a.update(&next, &mut swapped);
        assert!(swapped.new_calculation);
        // From the state 2 ms into the time-optimal trajectory: the rest of it.
        let rest = oa.trajectory.duration() - 0.002;
        assert!((swapped.trajectory.duration() - rest).abs() < 1e-9);
        swapped.pass_to_input(&mut next);
        let mut fresh = OtgOutput::<1>::default();
        a.update(&next, &mut fresh);
        assert!(fresh.new_calculation);
        // A clone recognizes the output of the calculation it was cloned after; the two then
        // count their own calculations under different numbers.
        let mut c = a.clone();
        let mut copy = fresh;
        fresh.pass_to_input(&mut next);
        c.update(&next, &mut copy);
        assert!(!copy.new_calculation);
        let (mut oc, mut oa2) = (OtgOutput::<1>::default(), OtgOutput::<1>::default());
        c.update(&ib, &mut oc);
        a.update(&ib, &mut oa2);
        assert!(oc.new_calculation && oa2.new_calculation);
        assert_eq!(oc.calculation.count, oa2.calculation.count);
        assert_ne!(oc.calculation, oa2.calculation);
        let mut back = ib;
        oc.pass_to_input(&mut back);
        a.update(&back, &mut oc);
        assert!(oc.new_calculation, "a clone's output is not its original's");
    }
}
