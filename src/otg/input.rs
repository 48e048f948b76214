//! The OTG input (plain data with safe defaults) and its validation.

use core::fmt;

use crate::Real;

/// How the durations of the DOFs are synchronized.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Synchronization {
    /// All DOFs reach their targets at the same time (the smallest feasible common duration).
    #[default]
    Time,
    /// Time synchronization, and straight-line motion when the input is collinear
    /// (falls back to [`Synchronization::Time`] otherwise).
    Phase,
    /// Only DOFs with a non-zero target velocity or acceleration are synchronized; the others
    /// follow their own time-optimal profile.
    TimeIfNecessary,
    /// Every DOF follows its own time-optimal profile.
    None,
}

/// What the target prescribes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ControlInterface {
    /// Target position, velocity and acceleration.
    #[default]
    Position,
    /// Target velocity and acceleration only (the target position is ignored).
    Velocity,
}

/// The input of one OTG cycle for `N` DOFs.
///
/// All limits are per DOF; `min_*` default (`None`) to the negated `max_*`.
/// [`Default`] gives zeros, limits 1.0, all DOFs enabled, time synchronization, position
/// interface, no minimum duration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OtgInput<const N: usize> {
    /// Current position [unit].
    pub current_position: [Real; N],
    /// Current velocity [unit/s].
    pub current_velocity: [Real; N],
    /// Current acceleration [unit/s²].
    pub current_acceleration: [Real; N],
    /// Target position [unit] (ignored by the velocity interface).
    pub target_position: [Real; N],
    /// Target velocity [unit/s], within the velocity limits.
    pub target_velocity: [Real; N],
    /// Target acceleration [unit/s²], within the acceleration limits.
    pub target_acceleration: [Real; N],
    /// Maximal velocity, > 0 [unit/s].
    pub max_velocity: [Real; N],
    /// Maximal acceleration, > 0 [unit/s²].
    pub max_acceleration: [Real; N],
    /// Maximal jerk, > 0 [unit/s³].
    pub max_jerk: [Real; N],
    /// Minimal velocity, < 0 [unit/s]; `None` means `-max_velocity`.
    pub min_velocity: Option<[Real; N]>,
    /// Minimal acceleration, < 0 [unit/s²]; `None` means `-max_acceleration`.
    pub min_acceleration: Option<[Real; N]>,
    /// Whether each DOF is controlled; a disabled DOF keeps its current acceleration (zero jerk).
    pub enabled: [bool; N],
    /// Synchronization mode.
    pub synchronization: Synchronization,
    /// Control interface.
    pub control_interface: ControlInterface,
    /// Lower bound of the trajectory duration [s], if any.
    pub minimum_duration: Option<Real>,
}

impl<const N: usize> Default for OtgInput<N> {
    fn default() -> Self {
        Self {
            current_position: [0.0; N],
            current_velocity: [0.0; N],
            current_acceleration: [0.0; N],
            target_position: [0.0; N],
            target_velocity: [0.0; N],
            target_acceleration: [0.0; N],
            max_velocity: [1.0; N],
            max_acceleration: [1.0; N],
            max_jerk: [1.0; N],
            min_velocity: None,
            min_acceleration: None,
            enabled: [true; N],
            synchronization: Synchronization::Time,
            control_interface: ControlInterface::Position,
            minimum_duration: None,
        }
    }
}

/// The input field an [`InputError`] refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputField {
    /// `current_position`
    CurrentPosition,
    /// `current_velocity`
    CurrentVelocity,
    /// `current_acceleration`
    CurrentAcceleration,
    /// `target_position`
    TargetPosition,
    /// `target_velocity`
    TargetVelocity,
    /// `target_acceleration`
    TargetAcceleration,
    /// `max_velocity`
    MaxVelocity,
    /// `max_acceleration`
    MaxAcceleration,
    /// `max_jerk`
    MaxJerk,
    /// `min_velocity`
    MinVelocity,
    /// `min_acceleration`
    MinAcceleration,
    /// `minimum_duration`
    MinimumDuration,
    /// `enabled`
    Enabled,
}

impl InputField {
    /// The snake-case name of the field, as in [`OtgInput`].
    pub fn name(self) -> &'static str {
        match self {
            Self::CurrentPosition => "current_position",
            Self::CurrentVelocity => "current_velocity",
            Self::CurrentAcceleration => "current_acceleration",
            Self::TargetPosition => "target_position",
            Self::TargetVelocity => "target_velocity",
            Self::TargetAcceleration => "target_acceleration",
            Self::MaxVelocity => "max_velocity",
            Self::MaxAcceleration => "max_acceleration",
            Self::MaxJerk => "max_jerk",
            Self::MinVelocity => "min_velocity",
            Self::MinAcceleration => "min_acceleration",
            Self::MinimumDuration => "minimum_duration",
            Self::Enabled => "enabled",
        }
    }
}

/// Why a value was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputErrorReason {
    /// NaN or infinite.
    NotFinite,
    /// A maximal limit that is not > 0.
    NotPositive,
    /// A minimal limit that is not < 0.
    NotNegative,
    /// Negative minimum duration.
    Negative,
    /// A target velocity or acceleration outside its limits.
    OutsideLimits,
    /// The target acceleration cannot be reached at the target velocity without leaving the
    /// velocity limits (just before the target, `v - a|a|/(2 j)` lies outside them).
    TargetUnreachable,
    /// [`DynOtg`](super::DynOtg) only: the array has `dof` entries (the error's `dof`), not
    /// the OTG's DOF count (the error's `value`).
    WrongLength,
}

impl InputErrorReason {
    fn text(self) -> &'static str {
        match self {
            Self::NotFinite => "is not finite",
            Self::NotPositive => "must be > 0",
            Self::NotNegative => "must be < 0",
            Self::Negative => "must be >= 0",
            Self::OutsideLimits => "is outside the limits",
            Self::TargetUnreachable => {
                "cannot be reached at the target velocity within the velocity limits"
            }
            Self::WrongLength => "has the wrong number of entries",
        }
    }
}

/// A rejected input: field, DOF, value and reason. Produced before any computation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputError {
    /// The offending field.
    pub field: InputField,
    /// The DOF index (0 for `minimum_duration`).
    pub dof: usize,
    /// The offending value.
    pub value: Real,
    /// Why it was rejected.
    pub reason: InputErrorReason,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.reason == InputErrorReason::WrongLength {
            return write!(
                f,
                "invalid input: {} has {} entries, expected {} (one per DOF)",
                self.field.name(),
                self.dof,
                self.value
            );
        }
        write!(
            f,
            "invalid input: {}[{}] = {} {}",
            self.field.name(),
            self.dof,
            self.value,
            self.reason.text()
        )
    }
}

impl std::error::Error for InputError {}

/// The limits of one DOF after defaults are applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Limits {
    pub v_max: Real,
    pub v_min: Real,
    pub a_max: Real,
    pub a_min: Real,
    pub j_max: Real,
}

impl<const N: usize> OtgInput<N> {
    /// The limits of DOF `dof` (defaults applied).
    pub(crate) fn limits(&self, dof: usize) -> Limits {
        Limits {
            v_max: self.max_velocity[dof],
            v_min: self
                .min_velocity
                .map_or(-self.max_velocity[dof], |m| m[dof]),
            a_max: self.max_acceleration[dof],
            a_min: self
                .min_acceleration
                .map_or(-self.max_acceleration[dof], |m| m[dof]),
            j_max: self.max_jerk[dof],
        }
    }

    /// Checks every field; the first offending value is reported.
    ///
    /// Hot: no allocation. A valid input (the cycle's normal case) is recognised by one
    /// conjunction of every condition, without a branch per field; only an invalid one is
    /// scanned field by field for the first offending value.
    pub fn validate(&self) -> Result<(), InputError> {
        if self.is_valid() {
            return Ok(());
        }
        self.first_error()
    }

    /// A sufficient condition for [`Self::first_error`] to find nothing, cheap to evaluate:
    /// and-ed without early exit, with one finiteness test per group of values (a sum is
    /// finite only if every term is; a finite sum that overflows only sends the input to the
    /// full scan). `is_valid_implies_no_error` checks it on random inputs.
    fn is_valid(&self) -> bool {
        let mut ok = self
            .minimum_duration
            .is_none_or(|d| d.is_finite() & (d >= 0.0));
        let position = self.control_interface == ControlInterface::Position;
        for i in 0..N {
            let lim = self.limits(i);
            let (vf, af) = (self.target_velocity[i], self.target_acceleration[i]);
            let state = self.current_position[i]
                + self.current_velocity[i]
                + self.current_acceleration[i]
                + self.target_position[i]
                + vf
                + af;
            // All positive once the signs hold: no cancellation hides an infinity.
            let limits = lim.v_max + lim.a_max + lim.j_max - lim.v_min - lim.a_min;
            let signs = (lim.v_max > 0.0)
                & (lim.a_max > 0.0)
                & (lim.j_max > 0.0)
                & (lim.v_min < 0.0)
                & (lim.a_min < 0.0);
            let v_before = vf - af * af.abs() / (2.0 * lim.j_max);
            let tol = 1e-12 * (1.0 + lim.v_max.abs().max(lim.v_min.abs()));
            let target = (vf <= lim.v_max)
                & (vf >= lim.v_min)
                & (af <= lim.a_max)
                & (af >= lim.a_min)
                & (!position | ((v_before <= lim.v_max + tol) & (v_before >= lim.v_min - tol)));
            ok &= state.is_finite() & limits.is_finite() & signs & (!self.enabled[i] | target);
        }
        ok
    }

    /// The first offending value, field by field (`Ok` if there is none).
    fn first_error(&self) -> Result<(), InputError> {
        let err = |field, dof, value, reason| InputError {
            field,
            dof,
            value,
            reason,
        };
        if let Some(d) = self.minimum_duration {
            if !d.is_finite() {
                return Err(err(
                    InputField::MinimumDuration,
                    0,
                    d,
                    InputErrorReason::NotFinite,
                ));
            }
            if d < 0.0 {
                return Err(err(
                    InputField::MinimumDuration,
                    0,
                    d,
                    InputErrorReason::Negative,
                ));
            }
        }
        for i in 0..N {
            let finite = [
                (InputField::CurrentPosition, self.current_position[i]),
                (InputField::CurrentVelocity, self.current_velocity[i]),
                (
                    InputField::CurrentAcceleration,
                    self.current_acceleration[i],
                ),
                (InputField::TargetPosition, self.target_position[i]),
                (InputField::TargetVelocity, self.target_velocity[i]),
                (InputField::TargetAcceleration, self.target_acceleration[i]),
            ];
            for (field, value) in finite {
                if !value.is_finite() {
                    return Err(err(field, i, value, InputErrorReason::NotFinite));
                }
            }
            let positive = [
                (InputField::MaxVelocity, self.max_velocity[i]),
                (InputField::MaxAcceleration, self.max_acceleration[i]),
                (InputField::MaxJerk, self.max_jerk[i]),
            ];
            for (field, value) in positive {
                if !value.is_finite() {
                    return Err(err(field, i, value, InputErrorReason::NotFinite));
                }
                if value <= 0.0 {
                    return Err(err(field, i, value, InputErrorReason::NotPositive));
                }
            }
            let lim = self.limits(i);
            for (field, value) in [
                (InputField::MinVelocity, lim.v_min),
                (InputField::MinAcceleration, lim.a_min),
            ] {
                if !value.is_finite() {
                    return Err(err(field, i, value, InputErrorReason::NotFinite));
                }
                if value >= 0.0 {
                    return Err(err(field, i, value, InputErrorReason::NotNegative));
                }
            }
            if !self.enabled[i] {
                continue;
            }
            let vf = self.target_velocity[i];
            let af = self.target_acceleration[i];
            if vf > lim.v_max || vf < lim.v_min {
                return Err(err(
                    InputField::TargetVelocity,
                    i,
                    vf,
                    InputErrorReason::OutsideLimits,
                ));
            }
            if af > lim.a_max || af < lim.a_min {
                return Err(err(
                    InputField::TargetAcceleration,
                    i,
                    af,
                    InputErrorReason::OutsideLimits,
                ));
            }
            if self.control_interface == ControlInterface::Position {
                // The velocity just before the target, had the acceleration been brought there
                // from zero at full jerk.
                let v_before = vf - af * af.abs() / (2.0 * lim.j_max);
                let tol = 1e-12 * (1.0 + lim.v_max.abs().max(lim.v_min.abs()));
                if v_before > lim.v_max + tol || v_before < lim.v_min - tol {
                    return Err(err(
                        InputField::TargetAcceleration,
                        i,
                        af,
                        InputErrorReason::TargetUnreachable,
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid() {
        assert_eq!(OtgInput::<3>::default().validate(), Ok(()));
    }

    /// `is_valid` against the field-by-field scan, on random inputs with every kind of bad
    /// value (NaN, infinities, zero and wrong-signed limits, targets outside or at their
    /// limits, disabled DOFs, both interfaces): it never passes an invalid input, and it
    /// passes every valid one of these (whose sums do not overflow).
    #[test]
    fn is_valid_implies_no_error() {
        let mut r = crate::math::SplitMix(29);
        let specials = [
            Real::NAN,
            Real::INFINITY,
            Real::NEG_INFINITY,
            0.0,
            -0.0,
            -1.0,
            1.0,
            1e300,
            -1e300,
        ];
        let (mut valid, mut invalid) = (0, 0);
        for _ in 0..50_000 {
            let mut inp = OtgInput::<3>::default();
            for i in 0..3 {
                inp.current_position[i] = r.range([-2.0, 2.0]);
                inp.current_velocity[i] = r.range([-2.0, 2.0]);
                inp.current_acceleration[i] = r.range([-2.0, 2.0]);
                inp.target_position[i] = r.range([-2.0, 2.0]);
                inp.target_velocity[i] = r.range([-1.2, 1.2]);
                inp.target_acceleration[i] = r.range([-1.2, 1.2]);
                inp.max_velocity[i] = r.range([0.5, 2.0]);
                inp.max_acceleration[i] = r.range([0.5, 2.0]);
                inp.max_jerk[i] = r.range([0.5, 2.0]);
                inp.enabled[i] = r.uniform() < 0.9;
            }
            if r.uniform() < 0.3 {
                inp.min_velocity = Some([-r.range([0.5, 2.0]), -1.0, -1.5]);
            }
            if r.uniform() < 0.3 {
                inp.min_acceleration = Some([-r.range([0.5, 2.0]), -1.0, -1.5]);
            }
            if r.uniform() < 0.2 {
                inp.minimum_duration = Some(r.range([-1.0, 3.0]));
            }
            if r.uniform() < 0.5 {
                inp.control_interface = ControlInterface::Velocity;
            }
            // One field of one DOF (or none) set to a special value.
            let field = (r.uniform() * 14.0) as usize;
            let i = (r.uniform() * 3.0) as usize;
            let x = specials[(r.uniform() * specials.len() as f64) as usize % specials.len()];
            match field {
                0 => inp.current_position[i] = x,
                1 => inp.current_velocity[i] = x,
                2 => inp.current_acceleration[i] = x,
                3 => inp.target_position[i] = x,
                4 => inp.target_velocity[i] = x,
                5 => inp.target_acceleration[i] = x,
                6 => inp.max_velocity[i] = x,
                7 => inp.max_acceleration[i] = x,
                8 => inp.max_jerk[i] = x,
                9 => inp.min_velocity.get_or_insert([-1.0; 3])[i] = x,
                10 => inp.min_acceleration.get_or_insert([-1.0; 3])[i] = x,
                11 => inp.minimum_duration = Some(x),
                // A target exactly at a limit.
                12 => inp.target_velocity[i] = inp.max_velocity[i],
                _ => {}
            }
            let first = inp.first_error();
            assert_eq!(inp.is_valid(), first.is_ok(), "{inp:?}: {first:?}");
            // The same error (its value compared bit for bit: NaN is not equal to itself).
            let key = |r: Result<(), InputError>| {
                r.map_err(|e| (e.field, e.dof, e.value.to_bits(), e.reason))
            };
            assert_eq!(key(inp.validate()), key(first));
            if first.is_ok() {
                valid += 1;
            } else {
                invalid += 1;
            }
        }
        assert!(valid > 5_000 && invalid > 5_000, "{valid} {invalid}");
    }

    #[test]
    fn nan_is_named() {
        let mut inp = OtgInput::<3>::default();
        inp.target_position[2] = Real::NAN;
        let e = inp.validate().unwrap_err();
        assert_eq!(e.field, InputField::TargetPosition);
        assert_eq!(e.dof, 2);
        assert!(e.to_string().contains("target_position[2]"));
    }

    #[test]
    fn min_above_max_and_bad_target() {
        let mut inp = OtgInput::<2> {
            min_velocity: Some([-1.0, 0.5]),
            ..Default::default()
        };
        assert_eq!(inp.validate().unwrap_err().field, InputField::MinVelocity);
        inp.min_velocity = None;
        inp.target_velocity[1] = 1.5;
        assert_eq!(
            inp.validate().unwrap_err().reason,
            InputErrorReason::OutsideLimits
        );
        inp.target_velocity[1] = 1.0;
        inp.target_acceleration[1] = -0.5;
        assert_eq!(
            inp.validate().unwrap_err().reason,
            InputErrorReason::TargetUnreachable
        );
        inp.max_jerk[0] = 0.0;
        assert_eq!(inp.validate().unwrap_err().field, InputField::MaxJerk);
    }
}
