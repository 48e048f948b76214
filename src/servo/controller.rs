//! The control part of one cycle: supervisor → OTG → reference → QP controller. This is what
//! the cycle budget measures (`benches/cycle.rs`, `examples/09_servo_cycle_budget.rs`).

use std::time::Instant;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::scenario::{DOF, Scenario, ServoError};
use crate::Real;
use crate::model::{Data, FrameId, Model, ReferenceFrame, compute_frame_jacobian, frame_placement};
use crate::osc::{JointState, Osc, OscStatus};
use crate::otg::{CartesianReference, Otg, OtgInput, OtgOutput, OtgStatus, Synchronization};
use crate::target::{MotionState, Supervisor, TargetCommand};
use crate::vision::TargetMeasurement;

/// Per-stage durations of the control part [µs].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlTimes {
    /// Supervisor update.
    pub supervisor_us: Real,
    /// OTG update.
    pub otg_us: Real,
    /// QP controller (model update + QP).
    pub osc_us: Real,
    /// The whole control part (supervisor + OTG + controller).
    pub control_us: Real,
}

/// What the control part produced in one cycle. Plain data, `Copy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput {
    /// The supervisor's OTG target and verdict.
    pub command: TargetCommand,
    /// OTG outcome.
    pub otg_status: OtgStatus,
    /// The reference handed to the controller (the OTG's new state).
    pub reference: CartesianReference,
    /// Duration of the current OTG trajectory [s] (the predicted time to the target).
    pub otg_duration: Real,
    /// Time on the current OTG trajectory [s].
    pub otg_time: Real,
    /// Controller outcome.
    pub osc_status: OscStatus,
    /// Joint torques [N·m].
    pub tau: [Real; DOF],
    /// Smallest pair distance the controller saw [m] (∞ if none within its influence distance).
    pub min_distance: Real,
    /// Stage durations.
    pub times: ControlTimes,
}

/// Supervisor + OTG (`Otg<3>` on the tool position, constant tool orientation) + QP controller.
pub struct ServoController {
    supervisor: Supervisor,
    otg: Otg<3>,
    input: OtgInput<3>,
    output: OtgOutput<3>,
    orientation: UnitQuaternion<Real>,
    osc: Osc,
    tau: Vec<Real>,
}

/// Tool pose at `q` (set-up helper; allocates a `Data`).
pub fn tool_pose(model: &Model, tool: FrameId, q: &[Real]) -> Result<Isometry3<Real>, ServoError> {
    let mut d = Data::new(model);
    crate::model::forward_kinematics(model, &mut d, q).map_err(|e| ServoError::Field {
        field: "robot.q_seed".into(),
        value: format!("{q:?}"),
        expected: match e {
            crate::model::DynamicsError::DimensionMismatch { .. } => "expected 7 joint angles",
            _ => "expected a configuration the model can evaluate",
        },
    })?;
    Ok(to_isometry(&frame_placement(model, &d, tool)))
}

fn to_isometry(x: &crate::model::Transform) -> Isometry3<Real> {
    Isometry3::from_parts(
        Translation3::from(x.translation),
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
            x.rotation,
        )),
    )
}

/// Position-only inverse kinematics (damped least squares) from `seed` to `goal` [m], within
/// the joint limits. Set-up time.
pub fn inverse_kinematics(
    model: &Model,
    tool: FrameId,
    seed: &[Real; DOF],
    goal: &Vector3<Real>,
) -> Result<[Real; DOF], ServoError> {
    let mut d = Data::new(model);
    let mut q = *seed;
    let limits = model.joint_limits();
    let mut residual = Real::INFINITY;
    for _ in 0..200 {
        let Ok(j) =
            compute_frame_jacobian(model, &mut d, &q, tool, ReferenceFrame::LocalWorldAligned)
        else {
            break;
        };
        let jp = j.fixed_rows::<3>(0).into_owned();
        let p = frame_placement(model, &d, tool).translation;
        let e = goal - p;
        residual = e.norm();
        if residual < 1e-9 {
            return Ok(q);
        }
        let lambda2 = 1e-4;
        let jjt = &jp * jp.transpose() + nalgebra::Matrix3::identity() * lambda2;
        let Some(inv) = jjt.try_inverse() else { break };
        let dq = jp.transpose() * (inv * e);
        for k in 0..DOF {
            q[k] += dq[k];
            let l = &limits[k];
            if l.lower.is_finite() && l.upper.is_finite() {
                q[k] = q[k].clamp(l.lower + 0.1, l.upper - 0.1);
            }
        }
    }
    if residual < 1e-6 {
        Ok(q)
    } else {
        Err(ServoError::Unreachable { residual })
    }
}

impl ServoController {
    /// Builds the control part of `scenario` for a robot starting at `q0` with the tool pose
    /// `start` (whose position must be the supervisor's initial state).
    ///
    /// # Errors
    /// The controller configuration (validated against the model).
    pub fn new(
        scenario: &Scenario,
        start: &Isometry3<Real>,
        q0: &[Real; DOF],
    ) -> Result<Self, ServoError> {
        let mut osc_config = scenario.osc.clone();
        if osc_config.posture.posture.is_empty() {
            osc_config.posture.posture = q0.to_vec();
        }
        let osc = Osc::new(&scenario.model, osc_config)?;
        let sup = &scenario.supervisor;
        let mut input = OtgInput::<3>::default();
        let init = sup.initial_state;
        for k in 0..3 {
            let ax = &sup.limits.axes[k];
            input.max_velocity[k] = ax.max_velocity;
            input.max_acceleration[k] = ax.max_acceleration;
            input.max_jerk[k] = ax.max_jerk;
            input.current_position[k] = init.position[k];
            input.current_velocity[k] = init.velocity[k];
            input.current_acceleration[k] = init.acceleration[k];
            input.target_position[k] = init.position[k];
        }
        input.synchronization = Synchronization::Time;
        let output = OtgOutput {
            new_position: input.current_position,
            new_velocity: input.current_velocity,
            new_acceleration: input.current_acceleration,
            ..OtgOutput::default()
        };
        Ok(Self {
            supervisor: Supervisor::new(sup.clone()),
            otg: Otg::new(sup.cycle_time),
            input,
            output,
            orientation: start.rotation,
            osc,
            tau: vec![0.0; DOF],
        })
    }

    /// The supervisor (its event log, its configuration).
    pub fn supervisor_mut(&mut self) -> &mut Supervisor {
        &mut self.supervisor
    }

    /// The controller.
    pub fn osc(&self) -> &Osc {
        &self.osc
    }

    /// The OTG's current state (the last output, eqn (4)'s `M_{i−1}`).
    pub fn motion_state(&self) -> MotionState {
        let o = &self.output;
        MotionState {
            position: Vector3::from(o.new_position),
            velocity: Vector3::from(o.new_velocity),
            acceleration: Vector3::from(o.new_acceleration),
        }
    }

    /// Supervisor and OTG of one cycle (the part before the controller): the target command,
    /// the OTG status, the reference, and the instant the supervisor finished.
    ///
    /// Hot path: no allocation, locking, logging or formatting.
    pub fn plan(
        &mut self,
        now: Real,
        latest: Option<&TargetMeasurement>,
    ) -> (TargetCommand, OtgStatus, CartesianReference, Instant) {
        let state = self.motion_state();
        let command = self.supervisor.update(now, latest, &state);
        let t1 = Instant::now();
        for k in 0..3 {
            self.input.target_position[k] = command.position[k];
            self.input.target_velocity[k] = command.velocity[k];
            self.input.target_acceleration[k] = 0.0;
        }
        let otg_status = self.otg.update(&self.input, &mut self.output);
        if !matches!(otg_status, OtgStatus::InvalidInput(_)) {
            self.output.pass_to_input(&mut self.input);
        }
        let o = &self.output;
        let reference = CartesianReference {
            time: now,
            pose: Isometry3::from_parts(
                Translation3::new(o.new_position[0], o.new_position[1], o.new_position[2]),
                self.orientation,
            ),
            linear_velocity: Vector3::from(o.new_velocity),
            angular_velocity: Vector3::zeros(),
            linear_acceleration: Vector3::from(o.new_acceleration),
            angular_acceleration: Vector3::zeros(),
        };
        (command, otg_status, reference, t1)
    }

    /// The controller alone for `reference` and `joint`: status and torques [N·m].
    ///
    /// Hot path: the controller's own work does not allocate; clarabel's `solve` does (its
    /// internal timers, see `tests/servo_alloc.rs`).
    pub fn control(
        &mut self,
        reference: &CartesianReference,
        joint: &JointState,
    ) -> (OscStatus, [Real; DOF]) {
        let status = self.osc.update(reference, joint, &mut self.tau);
        let mut tau = [0.0; DOF];
        tau.copy_from_slice(&self.tau);
        (status, tau)
    }

    /// One control cycle at control time `now` [s]: the supervisor selects the target from the
    /// newest measurement `latest`, the OTG moves one cycle towards it, the controller computes
    /// the torques for the joint state `joint`.
    ///
    /// Hot path: the supervisor, the OTG and the glue do not allocate, lock, log or format;
    /// clarabel's `solve` inside the controller allocates once per cycle (its timers), measured
    /// by `tests/servo_alloc.rs`.
    pub fn cycle(
        &mut self,
        now: Real,
        latest: Option<&TargetMeasurement>,
        joint: &JointState,
    ) -> ControlOutput {
        let t0 = Instant::now();
        let (command, otg_status, reference, t1) = self.plan(now, latest);
        let t2 = Instant::now();
        let osc_status = self.osc.update(&reference, joint, &mut self.tau);
        let t3 = Instant::now();
        let mut tau = [0.0; DOF];
        tau.copy_from_slice(&self.tau);
        let us = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e6;
        ControlOutput {
            command,
            otg_status,
            reference,
            otg_duration: self.output.duration(),
            otg_time: self.output.time,
            osc_status,
            tau,
            min_distance: self.osc.report().min_distance,
            times: ControlTimes {
                supervisor_us: us(t0, t1),
                otg_us: us(t1, t2),
                osc_us: us(t2, t3),
                control_us: us(t0, t3),
            },
        }
    }
}
