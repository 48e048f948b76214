//! The Cartesian use of the OTG: one [`Otg<6>`](Otg) for the tool frame — 3 position DOFs as in
//! the paper plus 3 orientation DOFs — fed by the supervisor's
//! [`TargetCommand`], producing the [`CartesianReference`] the controller consumes.
//!
//! # Coordinates
//!
//! * Position DOFs 0–2: the tool-frame origin in the base frame [m], limits B per base axis.
//! * Orientation DOFs 3–5: exponential coordinates θ [rad] of the tool orientation *relative to
//!   a reference orientation* `R_ref` (configured; pick one near the working orientations):
//!   `R = exp([θ]×) · R_ref`, i.e. θ is the rotation vector, in the base frame, that takes
//!   `R_ref` to `R`. θ is taken with `|θ| <= π` (nalgebra's `scaled_axis`), so targets more
//!   than π away from `R_ref` wrap: keep the working orientations well inside that ball.
//!   Limits B apply per component of θ̇, θ̈, θ⃛.
//! * Conversion to angular velocity and acceleration, base frame: `ω = J_l(θ) θ̇` and
//!   `α = J_l(θ) θ̈ + J̇_l(θ, θ̇) θ̇`, with the left Jacobian of SO(3)
//!   `J_l(θ) = I + (1 − cos φ)/φ² [θ]× + (φ − sin φ)/φ³ [θ]×²`, `φ = |θ|` (series near 0);
//!   `J̇_l` is the directional derivative of `J_l` along θ̇ (central difference, step 1e-6).
//!
//! All DOFs run unsynchronised (`Synchronization::None`): the supervisor's workspace argument
//! (`target::adapt`, assumption (R)) needs each position axis on its own time-optimal profile.
//!
//! Hot path: [`CartesianOtg::update`] does not allocate, lock, log or format.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use super::{CartesianReference, Otg, OtgInput, OtgOutput, OtgStatus, Synchronization};
use crate::Real;
use crate::target::{AxisLimits, CartesianLimits, MotionState, TargetCommand};

/// Configuration of the Cartesian OTG.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartesianOtgConfig {
    /// Control cycle [s].
    pub cycle_time: Real,
    /// Limits B of the position DOFs (per base axis) [m/s, m/s², m/s³].
    pub position_limits: CartesianLimits,
    /// Limits B of the orientation DOFs (per component of θ) [rad/s, rad/s², rad/s³].
    pub orientation_limits: [AxisLimits; 3],
    /// Reference orientation `R_ref` of the exponential coordinates, base frame.
    pub reference_orientation: UnitQuaternion<Real>,
}

/// Exponential coordinates θ of `q` relative to `reference` (`q = exp(θ) · reference`) [rad].
pub fn orientation_coordinates(
    q: &UnitQuaternion<Real>,
    reference: &UnitQuaternion<Real>,
) -> Vector3<Real> {
    (q * reference.inverse()).scaled_axis()
}

/// The orientation with exponential coordinates θ relative to `reference`.
pub fn orientation_from_coordinates(
    theta: &Vector3<Real>,
    reference: &UnitQuaternion<Real>,
) -> UnitQuaternion<Real> {
    UnitQuaternion::from_scaled_axis(*theta) * reference
}

/// The input of an `Otg<3>` over the three position DOFs with the supervisor's limits B per base
/// axis (`limits`, [m/s, m/s², m/s³]), starting from `state` (base frame [m, m/s, m/s²]) with the
/// target at the current position (zero target velocity and acceleration), unsynchronised
/// ([`Synchronization::None`], the supervisor's workspace argument, see the module docs).
///
/// The one place that turns the supervisor's [`CartesianLimits`] into OTG limits: the 6-DOF
/// [`CartesianOtg::new`] takes its position DOFs from it. Set-up time.
pub fn position_input(limits: &CartesianLimits, state: &MotionState) -> OtgInput<3> {
    let mut input = OtgInput::<3> {
        synchronization: Synchronization::None,
        ..OtgInput::default()
    };
    for k in 0..3 {
        let l = &limits.axes[k];
        input.max_velocity[k] = l.max_velocity;
        input.max_acceleration[k] = l.max_acceleration;
        input.max_jerk[k] = l.max_jerk;
        input.current_position[k] = state.position[k];
        input.current_velocity[k] = state.velocity[k];
        input.current_acceleration[k] = state.acceleration[k];
    }
    input.target_position = input.current_position;
    input
}

/// Left Jacobian of SO(3) at θ: `ω = J_l(θ) θ̇` for `R = exp([θ]×) R_ref`.
pub fn left_jacobian(theta: &Vector3<Real>) -> Matrix3<Real> {
    let phi2 = theta.norm_squared();
    let k = theta.cross_matrix();
    let (c1, c2) = if phi2 < 1e-8 {
        // Series: (1 − cos φ)/φ² = 1/2 − φ²/24, (φ − sin φ)/φ³ = 1/6 − φ²/120.
        (0.5 - phi2 / 24.0, 1.0 / 6.0 - phi2 / 120.0)
    } else {
        let phi = phi2.sqrt();
        ((1.0 - phi.cos()) / phi2, (phi - phi.sin()) / (phi2 * phi))
    };
    Matrix3::identity() + k * c1 + k * k * c2
}

/// The Cartesian OTG: `Otg<6>` plus the coordinate conversions.
#[derive(Clone, Debug)]
pub struct CartesianOtg {
    config: CartesianOtgConfig,
    otg: Otg<6>,
    input: OtgInput<6>,
    output: OtgOutput<6>,
    time: Real,
}

impl CartesianOtg {
    /// A Cartesian OTG at rest at `pose` at control time `time` [s].
    pub fn new(config: CartesianOtgConfig, time: Real, pose: &Isometry3<Real>) -> Self {
        let mut input = OtgInput::<6> {
            synchronization: Synchronization::None,
            ..OtgInput::default()
        };
        let theta = orientation_coordinates(&pose.rotation, &config.reference_orientation);
        let rest = MotionState::at_rest(pose.translation.vector);
        let position = position_input(&config.position_limits, &rest);
        for k in 0..3 {
            input.max_velocity[k] = position.max_velocity[k];
            input.max_acceleration[k] = position.max_acceleration[k];
            input.max_jerk[k] = position.max_jerk[k];
            input.current_position[k] = position.current_position[k];
            let o = &config.orientation_limits[k];
            input.max_velocity[k + 3] = o.max_velocity;
            input.max_acceleration[k + 3] = o.max_acceleration;
            input.max_jerk[k + 3] = o.max_jerk;
            input.current_position[k + 3] = theta[k];
        }
        input.target_position = input.current_position;
        let output = OtgOutput {
            new_position: input.current_position,
            ..OtgOutput::default()
        };
        Self {
            otg: Otg::new(config.cycle_time),
            config,
            input,
            output,
            time,
        }
    }

    /// The same OTG with another synchronisation of its six DOFs (default
    /// [`Synchronization::None`], see the module docs). Set-up time.
    pub fn with_synchronization(mut self, synchronization: Synchronization) -> Self {
        self.input.synchronization = synchronization;
        self
    }

    /// The configuration.
    pub fn config(&self) -> &CartesianOtgConfig {
        &self.config
    }

    /// The current state of the position DOFs (the supervisor's `state` argument).
    pub fn position_state(&self) -> MotionState {
        MotionState {
            position: Vector3::from_fn(|k, _| self.input.current_position[k]),
            velocity: Vector3::from_fn(|k, _| self.input.current_velocity[k]),
            acceleration: Vector3::from_fn(|k, _| self.input.current_acceleration[k]),
        }
    }

    /// The OTG output of the last cycle (trajectory, extrema, timing).
    pub fn output(&self) -> &OtgOutput<6> {
        &self.output
    }

    /// One cycle: target the supervisor's command, advance one cycle, convert.
    ///
    /// An orientation-less command keeps the previous orientation target. On
    /// [`OtgStatus::InvalidInput`] (only possible with a non-finite command, which the supervisor
    /// never emits) the state is held unchanged and the status returned.
    ///
    /// Hot path: does not allocate, lock, log or format.
    pub fn update(&mut self, command: &TargetCommand) -> (CartesianReference, OtgStatus) {
        self.update_periods(command, 1)
    }

    /// As [`CartesianOtg::update`], but for a cycle that answers `periods` ≥ 1 robot periods
    /// (a controller that fell behind and skipped `periods − 1` robot states): the OTG moves
    /// `periods` cycles along its trajectory towards the target, so the reference keeps the
    /// robot's clock instead of lagging it. Exactly `periods` calls of [`CartesianOtg::update`]
    /// with the same command; only the first can recompute. The status is the first
    /// fallback or invalid-input status met, else the last one. `periods = 0` counts as 1.
    ///
    /// Hot path: does not allocate, lock, log or format.
    pub fn update_periods(
        &mut self,
        command: &TargetCommand,
        periods: u32,
    ) -> (CartesianReference, OtgStatus) {
        for k in 0..3 {
            self.input.target_position[k] = command.position[k];
            self.input.target_velocity[k] = command.velocity[k];
            self.input.target_acceleration[k] = 0.0;
            self.input.target_velocity[k + 3] = 0.0;
            self.input.target_acceleration[k + 3] = 0.0;
        }
        if let Some(q) = command.orientation {
            let theta = orientation_coordinates(&q, &self.config.reference_orientation);
            for k in 0..3 {
                self.input.target_position[k + 3] = theta[k];
            }
        }
        let mut status = OtgStatus::Working;
        for _ in 0..periods.max(1) {
            let s = self.otg.update(&self.input, &mut self.output);
            self.time += self.config.cycle_time;
            if !matches!(s, OtgStatus::InvalidInput(_)) {
                self.output.pass_to_input(&mut self.input);
            }
            if !matches!(status, OtgStatus::Fallback(_) | OtgStatus::InvalidInput(_)) {
                status = s;
            }
        }
        (self.reference(), status)
    }

    /// The current state as a [`CartesianReference`].
    pub fn reference(&self) -> CartesianReference {
        let c = &self.input;
        let p = Vector3::new(
            c.current_position[0],
            c.current_position[1],
            c.current_position[2],
        );
        let v = Vector3::new(
            c.current_velocity[0],
            c.current_velocity[1],
            c.current_velocity[2],
        );
        let a = Vector3::new(
            c.current_acceleration[0],
            c.current_acceleration[1],
            c.current_acceleration[2],
        );
        let th = Vector3::new(
            c.current_position[3],
            c.current_position[4],
            c.current_position[5],
        );
        let dth = Vector3::new(
            c.current_velocity[3],
            c.current_velocity[4],
            c.current_velocity[5],
        );
        let ddth = Vector3::new(
            c.current_acceleration[3],
            c.current_acceleration[4],
            c.current_acceleration[5],
        );
        let j = left_jacobian(&th);
        let speed = dth.norm();
        let jdot = if speed > 0.0 {
            let h = 1e-6 / speed.max(1.0);
            (left_jacobian(&(th + dth * h)) - left_jacobian(&(th - dth * h))) / (2.0 * h)
        } else {
            Matrix3::zeros()
        };
        CartesianReference {
            time: self.time,
            pose: Isometry3::from_parts(
                Translation3::from(p),
                orientation_from_coordinates(&th, &self.config.reference_orientation),
            ),
            linear_velocity: v,
            angular_velocity: j * dth,
            linear_acceleration: a,
            angular_acceleration: j * ddth + jdot * dth,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> CartesianLimits {
        let axis = |v: Real| AxisLimits {
            max_velocity: v,
            max_acceleration: 10.0 * v,
            max_jerk: 100.0 * v,
        };
        CartesianLimits {
            axes: [axis(1.0), axis(2.0), axis(3.0)],
        }
    }

    fn config() -> CartesianOtgConfig {
        CartesianOtgConfig {
            cycle_time: 1e-3,
            position_limits: limits(),
            orientation_limits: [AxisLimits {
                max_velocity: 0.5,
                max_acceleration: 4.0,
                max_jerk: 40.0,
            }; 3],
            reference_orientation: UnitQuaternion::identity(),
        }
    }

    #[test]
    fn position_input_takes_the_limits_and_the_state_per_axis() {
        let state = MotionState {
            position: Vector3::new(0.1, -0.2, 0.3),
            velocity: Vector3::new(0.4, 0.0, -0.5),
            acceleration: Vector3::new(0.0, 1.5, 0.0),
        };
        let input = position_input(&limits(), &state);
        assert_eq!(input.validate(), Ok(()));
        assert_eq!(input.synchronization, Synchronization::None);
        for k in 0..3 {
            let v = (k + 1) as Real;
            assert_eq!(input.max_velocity[k], v);
            assert_eq!(input.max_acceleration[k], 10.0 * v);
            assert_eq!(input.max_jerk[k], 100.0 * v);
            assert_eq!(input.current_position[k], state.position[k]);
            assert_eq!(input.current_velocity[k], state.velocity[k]);
            assert_eq!(input.current_acceleration[k], state.acceleration[k]);
            assert_eq!(input.target_position[k], state.position[k]);
            assert_eq!(input.target_velocity[k], 0.0);
        }
    }

    #[test]
    fn the_cartesian_otg_uses_the_same_position_limits() {
        let config = config();
        let pose = Isometry3::translation(0.1, -0.2, 0.3);
        let otg = CartesianOtg::new(config, 0.0, &pose);
        let p = position_input(&limits(), &MotionState::at_rest(pose.translation.vector));
        for k in 0..3 {
            assert_eq!(otg.input.max_velocity[k], p.max_velocity[k]);
            assert_eq!(otg.input.max_acceleration[k], p.max_acceleration[k]);
            assert_eq!(otg.input.max_jerk[k], p.max_jerk[k]);
            assert_eq!(otg.input.current_position[k], p.current_position[k]);
            assert_eq!(otg.input.max_velocity[k + 3], 0.5);
        }
        assert_eq!(
            otg.position_state(),
            MotionState::at_rest(pose.translation.vector)
        );
    }

    #[test]
    fn a_cycle_of_several_periods_is_that_many_cycles() {
        let config = config();
        let pose = Isometry3::translation(0.1, -0.2, 0.3);
        let command = |x: Real| TargetCommand {
            time: 0.0,
            position: Vector3::new(x, 0.1, 0.4),
            velocity: Vector3::new(0.05, 0.0, -0.02),
            acceleration: Vector3::zeros(),
            orientation: Some(UnitQuaternion::from_euler_angles(0.1, 0.0, -0.2)),
            verdict: crate::target::Verdict::Tracking,
            adaptation: crate::target::Adaptation::Unchanged,
        };
        let mut one = CartesianOtg::new(config, 0.0, &pose);
        let mut many = one.clone();
        // A retarget every call, with 1, 3 and 2 periods per call.
        for (i, periods) in [1u32, 3, 2, 3].into_iter().enumerate() {
            let c = command(0.3 + 0.01 * i as Real);
            let (mut r1, mut s1) = one.update(&c);
            for _ in 1..periods {
                (r1, s1) = one.update(&c);
            }
            let (r, s) = many.update_periods(&c, periods);
            assert_eq!(s, s1);
            assert_eq!(r.pose, r1.pose);
            assert_eq!(r.angular_velocity, r1.angular_velocity);
            assert_eq!(r.linear_velocity, r1.linear_velocity);
            assert_eq!(r.linear_acceleration, r1.linear_acceleration);
            assert_eq!(r.time, r1.time);
            assert_eq!(many.output().new_position, one.output().new_position);
        }
        // It moved: 9 cycles towards the target.
        assert!((many.position_state().position - pose.translation.vector).norm() > 1e-6);
    }
}
