//! The computed trajectory of all DOFs: sample it at any time, read its extrema.

use super::calculator::CalculationWork;
use super::profile::{PositionExtrema, Profile};
use crate::Real;

/// A trajectory of `N` DOFs: one constant-jerk profile per DOF (brake part first), all starting
/// at `t = 0`. Plain data, `Copy`, no heap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trajectory<const N: usize> {
    pub(crate) profiles: [Profile; N],
    pub(crate) duration: Real,
    pub(crate) independent: [Real; N],
    pub(crate) work: CalculationWork,
}

impl<const N: usize> Default for Trajectory<N> {
    fn default() -> Self {
        Self {
            profiles: [Profile::default(); N],
            duration: 0.0,
            independent: [0.0; N],
            work: CalculationWork::default(),
        }
    }
}

impl<const N: usize> Trajectory<N> {
    /// Duration of the trajectory [s]: when every DOF is at its target.
    pub fn duration(&self) -> Real {
        self.duration
    }

    /// The time-optimal duration of each DOF on its own, including its brake [s].
    pub fn independent_min_durations(&self) -> [Real; N] {
        self.independent
    }

    /// Position, velocity and acceleration of every DOF at time `t` [s].
    ///
    /// Before 0 the start state; after the duration each DOF continues from its final state with
    /// zero jerk (constant velocity when the target acceleration is zero). Hot: no allocation.
    pub fn at_time(&self, t: Real) -> ([Real; N], [Real; N], [Real; N]) {
        let mut p = [0.0; N];
        let mut v = [0.0; N];
        let mut a = [0.0; N];
        for i in 0..N {
            (p[i], v[i], a[i]) = self.profiles[i].at(t);
        }
        (p, v, a)
    }

    /// What the calculation of this trajectory did (counts of its expensive steps).
    pub fn work(&self) -> CalculationWork {
        self.work
    }

    /// Minimum and maximum position of every DOF over `[0, duration]`.
    pub fn position_extrema(&self) -> [PositionExtrema; N] {
        let mut e = [PositionExtrema::default(); N];
        for i in 0..N {
            e[i] = self.profiles[i].extrema(self.duration);
        }
        e
    }

    /// Absolute times of every segment boundary of DOF `dof` (brake included), from the
    /// first segment's end to the profile's end [s]. Empty for an out-of-range `dof`.
    pub fn switching_times(&self, dof: usize) -> impl Iterator<Item = Real> + '_ {
        let (t, n): (&[Real], usize) = match self.profiles.get(dof) {
            Some(p) => (&p.t[..], p.count),
            None => (&[], 0),
        };
        t.iter().skip(1).take(n).copied()
    }

    /// Duration of the brake pre-trajectory of DOF `dof` [s]; 0 without brake.
    pub fn brake_duration(&self, dof: usize) -> Real {
        self.profiles.get(dof).map_or(0.0, |p| p.brake_duration())
    }
}
