//! [`DynOtg`]: the OTG for a DOF count chosen at run time (1 to [`MAX_DYN_DOFS`]), with
//! vector inputs and outputs.
//!
//! Inside it is an [`Otg<N>`] for the chosen `N` (one monomorphised generator per count, so
//! the computation is exactly the fixed-size one, bit for bit). `update` copies the vectors
//! into the fixed-size input, runs [`Otg::update`] and copies the result back: it allocates
//! nothing once the output has the right length (`tests/otg_alloc.rs`). An input array of the
//! wrong length is rejected before any computation with an [`InputError`] naming the field,
//! its length and the DOF count ([`InputErrorReason::WrongLength`]).

use super::{
    ControlInterface, InputError, InputErrorReason, InputField, Otg, OtgInput, OtgOutput,
    OtgStatus, PositionExtrema, Synchronization,
};
use crate::Real;

/// Largest DOF count of a [`DynOtg`].
pub const MAX_DYN_DOFS: usize = 16;

/// The input of one [`DynOtg`] cycle: as [`OtgInput`], one vector entry per DOF.
#[derive(Clone, Debug, PartialEq)]
pub struct DynOtgInput {
    /// Current position [unit].
    pub current_position: Vec<Real>,
    /// Current velocity [unit/s].
    pub current_velocity: Vec<Real>,
    /// Current acceleration [unit/s²].
    pub current_acceleration: Vec<Real>,
    /// Target position [unit].
    pub target_position: Vec<Real>,
    /// Target velocity [unit/s].
    pub target_velocity: Vec<Real>,
    /// Target acceleration [unit/s²].
    pub target_acceleration: Vec<Real>,
    /// Maximal velocity, > 0 [unit/s].
    pub max_velocity: Vec<Real>,
    /// Maximal acceleration, > 0 [unit/s²].
    pub max_acceleration: Vec<Real>,
    /// Maximal jerk, > 0 [unit/s³].
    pub max_jerk: Vec<Real>,
    /// Minimal velocity, < 0 [unit/s]; `None` means `-max_velocity`.
    pub min_velocity: Option<Vec<Real>>,
    /// Minimal acceleration, < 0 [unit/s²]; `None` means `-max_acceleration`.
    pub min_acceleration: Option<Vec<Real>>,
    /// Whether each DOF is controlled.
    pub enabled: Vec<bool>,
    /// Synchronization mode.
    pub synchronization: Synchronization,
    /// Control interface.
    pub control_interface: ControlInterface,
    /// Lower bound of the trajectory duration [s], if any.
    pub minimum_duration: Option<Real>,
}

impl DynOtgInput {
    /// The defaults of [`OtgInput`] for `dofs` DOFs: zeros, limits 1.0, all enabled, time
    /// synchronization, position interface.
    pub fn new(dofs: usize) -> Self {
        let d = OtgInput::<1>::default();
        Self {
            current_position: vec![0.0; dofs],
            current_velocity: vec![0.0; dofs],
            current_acceleration: vec![0.0; dofs],
            target_position: vec![0.0; dofs],
            target_velocity: vec![0.0; dofs],
            target_acceleration: vec![0.0; dofs],
            max_velocity: vec![d.max_velocity[0]; dofs],
            max_acceleration: vec![d.max_acceleration[0]; dofs],
            max_jerk: vec![d.max_jerk[0]; dofs],
            min_velocity: None,
            min_acceleration: None,
            enabled: vec![true; dofs],
            synchronization: d.synchronization,
            control_interface: d.control_interface,
            minimum_duration: d.minimum_duration,
        }
    }

    /// Copies into the fixed-size input, checking every length first.
    fn to_fixed<const N: usize>(&self, out: &mut OtgInput<N>) -> Result<(), InputError> {
        let wrong = |field, len: usize| InputError {
            field,
            dof: len,
            value: N as Real,
            reason: InputErrorReason::WrongLength,
        };
        let arrays = [
            (InputField::CurrentPosition, &self.current_position),
            (InputField::CurrentVelocity, &self.current_velocity),
            (InputField::CurrentAcceleration, &self.current_acceleration),
            (InputField::TargetPosition, &self.target_position),
            (InputField::TargetVelocity, &self.target_velocity),
            (InputField::TargetAcceleration, &self.target_acceleration),
            (InputField::MaxVelocity, &self.max_velocity),
            (InputField::MaxAcceleration, &self.max_acceleration),
            (InputField::MaxJerk, &self.max_jerk),
        ];
        for (field, v) in arrays {
            if v.len() != N {
                return Err(wrong(field, v.len()));
            }
        }
        for (field, v) in [
            (InputField::MinVelocity, &self.min_velocity),
            (InputField::MinAcceleration, &self.min_acceleration),
        ] {
            if let Some(v) = v
                && v.len() != N
            {
                return Err(wrong(field, v.len()));
            }
        }
        if self.enabled.len() != N {
            return Err(wrong(InputField::Enabled, self.enabled.len()));
        }
        let copy = |dst: &mut [Real; N], src: &[Real]| dst.copy_from_slice(src);
        copy(&mut out.current_position, &self.current_position);
        copy(&mut out.current_velocity, &self.current_velocity);
        copy(&mut out.current_acceleration, &self.current_acceleration);
        copy(&mut out.target_position, &self.target_position);
        copy(&mut out.target_velocity, &self.target_velocity);
        copy(&mut out.target_acceleration, &self.target_acceleration);
        copy(&mut out.max_velocity, &self.max_velocity);
        copy(&mut out.max_acceleration, &self.max_acceleration);
        copy(&mut out.max_jerk, &self.max_jerk);
        out.min_velocity = self.min_velocity.as_ref().map(|v| {
            let mut a = [0.0; N];
            a.copy_from_slice(v);
            a
        });
        out.min_acceleration = self.min_acceleration.as_ref().map(|v| {
            let mut a = [0.0; N];
            a.copy_from_slice(v);
            a
        });
        out.enabled.copy_from_slice(&self.enabled);
        out.synchronization = self.synchronization;
        out.control_interface = self.control_interface;
        out.minimum_duration = self.minimum_duration;
        Ok(())
    }
}

/// The output of one [`DynOtg`] cycle: as [`OtgOutput`], one vector entry per DOF.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DynOtgOutput {
    /// Position for the next cycle [unit].
    pub new_position: Vec<Real>,
    /// Velocity for the next cycle [unit/s].
    pub new_velocity: Vec<Real>,
    /// Acceleration for the next cycle [unit/s²].
    pub new_acceleration: Vec<Real>,
    /// Time on the current trajectory [s].
    pub time: Real,
    /// Duration of the current trajectory [s].
    pub duration: Real,
    /// Time-optimal duration of each DOF on its own [s].
    pub independent_min_durations: Vec<Real>,
    /// Whether this cycle computed a new trajectory.
    pub new_calculation: bool,
    /// Duration of this cycle's computation [µs] (0 without a new calculation).
    pub calculation_duration_us: Real,
}

impl DynOtgOutput {
    /// Copies the new state into the current state of `input` (the OTG's state feedback).
    pub fn pass_to_input(&self, input: &mut DynOtgInput) {
        refill(&mut input.current_position, &self.new_position);
        refill(&mut input.current_velocity, &self.new_velocity);
        refill(&mut input.current_acceleration, &self.new_acceleration);
    }

    fn set<const N: usize>(&mut self, o: &OtgOutput<N>) {
        refill(&mut self.new_position, &o.new_position);
        refill(&mut self.new_velocity, &o.new_velocity);
        refill(&mut self.new_acceleration, &o.new_acceleration);
        refill(
            &mut self.independent_min_durations,
            &o.independent_min_durations(),
        );
        self.time = o.time;
        self.duration = o.duration();
        self.new_calculation = o.new_calculation;
        self.calculation_duration_us = o.calculation_duration_us;
    }
}

/// `dst` := `src`, reusing `dst`'s storage (no allocation once its capacity suffices).
fn refill(dst: &mut Vec<Real>, src: &[Real]) {
    dst.clear();
    dst.extend_from_slice(src);
}

/// The generator, input and output of one DOF count.
#[derive(Clone, Debug)]
struct Fixed<const N: usize> {
    otg: Otg<N>,
    input: OtgInput<N>,
    output: OtgOutput<N>,
}

impl<const N: usize> Fixed<N> {
    fn new(cycle_time: Real) -> Box<Self> {
        Box::new(Self {
            otg: Otg::new(cycle_time),
            input: OtgInput::default(),
            output: OtgOutput::default(),
        })
    }

    fn update(&mut self, input: &DynOtgInput, output: &mut DynOtgOutput) -> OtgStatus {
        if let Err(e) = input.to_fixed(&mut self.input) {
            return OtgStatus::InvalidInput(e);
        }
        let status = self.otg.update(&self.input, &mut self.output);
        if !matches!(status, OtgStatus::InvalidInput(_)) {
            output.set(&self.output);
        }
        status
    }

    fn at_time(&self, t: Real, p: &mut [Real], v: &mut [Real], a: &mut [Real]) {
        let (pp, vv, aa) = self.output.trajectory.at_time(t);
        p.copy_from_slice(&pp);
        v.copy_from_slice(&vv);
        a.copy_from_slice(&aa);
    }

    fn extrema(&self, out: &mut Vec<PositionExtrema>) {
        out.clear();
        out.extend_from_slice(&self.output.trajectory.position_extrema());
    }
}

macro_rules! dyn_otg {
    ($($n:literal => $v:ident),*) => {
        #[derive(Clone, Debug)]
        enum Inner {
            $($v(Box<Fixed<$n>>),)*
        }

        impl Inner {
            fn new(dofs: usize, cycle_time: Real) -> Option<Self> {
                match dofs {
                    $($n => Some(Self::$v(Fixed::<$n>::new(cycle_time))),)*
                    _ => None,
                }
            }
        }

        macro_rules! each {
            ($self:expr, $f:ident => $body:expr) => {
                match $self {
                    $(Inner::$v($f) => $body,)*
                }
            };
        }
    };
}

dyn_otg!(1 => D1, 2 => D2, 3 => D3, 4 => D4, 5 => D5, 6 => D6, 7 => D7, 8 => D8, 9 => D9,
    10 => D10, 11 => D11, 12 => D12, 13 => D13, 14 => D14, 15 => D15, 16 => D16);

/// A DOF count a [`DynOtg`] does not support (0 or more than [`MAX_DYN_DOFS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("a DynOtg has 1 to {MAX_DYN_DOFS} DOFs, not {0}")]
pub struct DofCountError(pub usize);

/// The on-line trajectory generator for a DOF count chosen at run time.
///
/// ```
/// use otg_servo::otg::{DynOtg, DynOtgInput, DynOtgOutput, OtgStatus};
/// let mut otg = DynOtg::new(2, 0.001).unwrap();
/// let mut input = DynOtgInput::new(2);
/// input.target_position = vec![1.0, -0.5];
/// let mut output = DynOtgOutput::default();
/// assert_eq!(otg.update(&input, &mut output), OtgStatus::Working);
/// assert!((output.duration - 3.174_802_103_9).abs() < 1e-9);
/// input.max_jerk = vec![1.0]; // one entry for two DOFs
/// let OtgStatus::InvalidInput(e) = otg.update(&input, &mut output) else { panic!() };
/// assert_eq!(e.to_string(), "invalid input: max_jerk has 1 entries, expected 2 (one per DOF)");
/// ```
#[derive(Clone, Debug)]
pub struct DynOtg {
    dofs: usize,
    inner: Inner,
}

impl DynOtg {
    /// An OTG for `dofs` DOFs (1 to [`MAX_DYN_DOFS`]) with control cycle `cycle_time` [s].
    pub fn new(dofs: usize, cycle_time: Real) -> Result<Self, DofCountError> {
        Inner::new(dofs, cycle_time)
            .map(|inner| Self { dofs, inner })
            .ok_or(DofCountError(dofs))
    }

    /// The DOF count.
    pub fn dofs(&self) -> usize {
        self.dofs
    }

    /// One cycle, as [`Otg::update`]. An input array whose length is not [`DynOtg::dofs`]
    /// gives [`OtgStatus::InvalidInput`] ([`InputErrorReason::WrongLength`]) and leaves the
    /// output untouched. Allocates only to grow `output`'s vectors to the DOF count (the first
    /// call with a fresh output).
    pub fn update(&mut self, input: &DynOtgInput, output: &mut DynOtgOutput) -> OtgStatus {
        each!(&mut self.inner, f => f.update(input, output))
    }

    /// The state of the current trajectory at time `t` [s] (0 = the last calculation's start)
    /// into `p`, `v`, `a`; `None` unless all three have [`DynOtg::dofs`] entries.
    pub fn at_time(&self, t: Real, p: &mut [Real], v: &mut [Real], a: &mut [Real]) -> Option<()> {
        if p.len() != self.dofs || v.len() != self.dofs || a.len() != self.dofs {
            return None;
        }
        each!(&self.inner, f => f.at_time(t, p, v, a));
        Some(())
    }

    /// Per-DOF position extrema of the current trajectory (allocates).
    pub fn position_extrema(&self) -> Vec<PositionExtrema> {
        let mut out = Vec::with_capacity(self.dofs);
        each!(&self.inner, f => f.extrema(&mut out));
        out
    }
}
