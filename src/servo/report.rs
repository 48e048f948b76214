//! Per-cycle reports ([`CycleReport`]) and the run summary ([`Summary`]).

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::controller::ControlOutput;
use super::scenario::{DOF, Scenario};
use crate::Real;
use crate::limits::collision::{CollisionConfig, CollisionModel, Proximity, SelfCollision};
use crate::model::{Data, forward_kinematics};
use crate::osc::OscStatus;
use crate::otg::OtgStatus;
use crate::plant::{CommandStatus, StepStatus};
use crate::target::Verdict;

/// What the vision stage delivered in a cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VisionEvent {
    /// Nothing new.
    None,
    /// A new valid measurement.
    Valid,
    /// A new measurement flagged invalid.
    Invalid,
}

/// Everything one cycle did, with the status of every stage and the per-stage durations.
/// Plain data, `Copy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleReport {
    /// Cycle index.
    pub cycle: u64,
    /// Control-clock time [s].
    pub time: Real,
    /// True ball position, base frame [m].
    pub ball: Vector3<Real>,
    /// True ball velocity [m/s].
    pub ball_velocity: Vector3<Real>,
    /// Vision outcome of this cycle.
    pub vision: VisionEvent,
    /// Position of the newest measurement handed to the supervisor [m], if any.
    pub measurement: Option<Vector3<Real>>,
    /// Supervisor, OTG and controller outputs and times.
    pub control: ControlOutput,
    /// Tool position at the measured joint state of this cycle [m].
    pub tool_position: Vector3<Real>,
    /// Tool orientation at the measured joint state of this cycle, base frame.
    pub tool_orientation: UnitQuaternion<Real>,
    /// Measured joint positions [rad].
    pub q: [Real; DOF],
    /// Measured joint velocities [rad/s].
    pub v: [Real; DOF],
    /// Plant's answer to the torque command.
    pub command_status: CommandStatus,
    /// Plant's step outcome.
    pub step_status: StepStatus,
    /// Robot-obstacle contact pairs after the step.
    pub obstacle_contacts: usize,
    /// Vision stage duration (simulation: rendering + tracking) [µs].
    pub vision_us: Real,
    /// Plant step duration [µs].
    pub plant_us: Real,
}

impl CycleReport {
    /// The report with every wall-clock duration set to 0: what must be bit-identical between
    /// two simulated runs.
    pub fn without_times(mut self) -> Self {
        self.vision_us = 0.0;
        self.plant_us = 0.0;
        self.control.times = Default::default();
        self
    }

    /// Tracking error: tool position vs the OTG reference [m].
    pub fn tracking_error(&self) -> Real {
        (self.tool_position - self.control.reference.pose.translation.vector).norm()
    }

    /// Orientation tracking error: angle between the tool orientation and the OTG reference
    /// orientation [rad].
    pub fn orientation_error(&self) -> Real {
        self.tool_orientation
            .angle_to(&self.control.reference.pose.rotation)
    }
}

/// Statistics of the control part's duration [µs].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct CycleStats {
    /// Mean.
    pub mean: Real,
    /// 99th percentile.
    pub p99: Real,
    /// 99.9th percentile.
    pub p999: Real,
    /// Maximum.
    pub max: Real,
}

impl CycleStats {
    /// Statistics of `samples` (sorts a copy).
    pub fn of(samples: &[Real]) -> Self {
        if samples.is_empty() {
            return Self::default();
        }
        let mut s = samples.to_vec();
        s.sort_by(|a, b| a.total_cmp(b));
        let q = |p: Real| s[((p * (s.len() - 1) as Real).round() as usize).min(s.len() - 1)];
        Self {
            mean: s.iter().sum::<Real>() / s.len() as Real,
            p99: q(0.99),
            p999: q(0.999),
            max: s[s.len() - 1],
        }
    }
}

/// A switch away from tracking.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SafetyEvent {
    /// Time of the switch [s].
    pub t_s: Real,
    /// Why (the supervisor's fault name).
    pub reason: String,
    /// Verdict switched to (`holding` / `safe`).
    pub verdict: String,
    /// Time the OTG reached the safe target at rest [s], if it did before tracking resumed.
    pub safe_reached_s: Option<Real>,
    /// Arrival time the OTG predicted in the cycle of the switch (switch + trajectory duration) [s].
    pub predicted_s: Real,
    /// Time tracking resumed [s], if it did.
    pub recovered_s: Option<Real>,
}

/// The summary of a run (`summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Cycles run.
    pub cycles: usize,
    /// Duration covered [s]: the robot periods up to the last report (cycles × T in simulated
    /// time; more in real time when the controller skipped states).
    pub duration_s: Real,
    /// RMS of tool position vs OTG reference [mm].
    pub tracking_rms_mm: Real,
    /// Max of tool position vs OTG reference [mm].
    pub tracking_max_mm: Real,
    /// RMS of tool vs true ball while tracking [mm] (after the first second of each tracking phase).
    pub ball_rms_mm: Real,
    /// Cycles counted in `ball_rms_mm`.
    pub ball_rms_cycles: usize,
    /// RMS of the angle between tool orientation and OTG reference orientation [mrad].
    pub orientation_rms_mrad: Real,
    /// Max of that angle [mrad].
    pub orientation_max_mrad: Real,
    /// Angle between the tool orientation and the orientation target at the end of the run
    /// [mrad].
    pub final_orientation_error_mrad: Real,
    /// Max over cycles and axes of |ΔA| / (J_max·T·n) of the OTG output, n the robot periods
    /// between two reports (1 in simulated time; more where a real-time controller skipped
    /// states and its OTG moved by all of them).
    pub max_jerk_ratio: Real,
    /// Max over cycles and axes of |V| / V_max of the OTG output.
    pub max_velocity_ratio: Real,
    /// Max over cycles and axes of |A| / A_max of the OTG output.
    pub max_acceleration_ratio: Real,
    /// As `max_jerk_ratio`, for the orientation DOFs (exponential coordinates θ).
    pub max_orientation_jerk_ratio: Real,
    /// As `max_velocity_ratio`, for the orientation DOFs.
    pub max_orientation_velocity_ratio: Real,
    /// As `max_acceleration_ratio`, for the orientation DOFs.
    pub max_orientation_acceleration_ratio: Real,
    /// Max over cycles and joints of |τ_j| / τ_max_j.
    pub max_torque_ratio: Real,
    /// Smallest distance of a joint to its position limit [rad].
    pub min_joint_margin_rad: Real,
    /// Smallest pair distance seen by the controller's collision model [m] (null: none within
    /// its influence distance).
    pub min_obstacle_distance_m: Option<Real>,
    /// Smallest distance between the robot's collision shapes and the scenario's obstacles
    /// over the run [m], recomputed from the measured joint positions (self-collision pairs
    /// left out; null: no obstacles, or none within 1 m).
    pub min_scene_obstacle_distance_m: Option<Real>,
    /// Cycles with a robot-obstacle contact in the plant.
    pub obstacle_contact_cycles: usize,
    /// Cycles whose OTG reference was outside the workspace.
    pub workspace_violations: usize,
    /// Cycles whose tool position was more than 5 mm outside the workspace.
    pub tool_workspace_violations: usize,
    /// Cycles with an OTG fallback or rejected input.
    pub otg_failures: usize,
    /// Cycles with the controller's fallback torque.
    pub qp_fallbacks: usize,
    /// Cycles where the plant clamped the torque command.
    pub torque_saturations: usize,
    /// Valid measurements received.
    pub vision_valid: usize,
    /// Invalid measurements received.
    pub vision_invalid: usize,
    /// Switches away from tracking.
    pub safety_events: Vec<SafetyEvent>,
    /// Control part (supervisor + OTG + controller) per cycle [µs].
    pub cycle_us: CycleStats,
    /// Supervisor + OTG per cycle [µs].
    pub otg_us: CycleStats,
    /// The controller's model update per cycle [µs].
    pub model_us: CycleStats,
    /// The controller's QP (assembly + solve) per cycle [µs].
    pub qp_us: CycleStats,
    /// Plant step per cycle [µs] (not part of the budget).
    pub plant_us: CycleStats,
    /// Vision simulation per cycle [µs] (not part of the budget).
    pub vision_us: CycleStats,
}

/// The smallest robot-obstacle distance of the run (outside the cycle: allocates).
fn scene_obstacle_distance(scenario: &Scenario, reports: &[CycleReport]) -> Option<Real> {
    if scenario.obstacles.is_empty() {
        return None;
    }
    let config = CollisionConfig {
        obstacles: scenario.obstacles.clone(),
        self_collision: SelfCollision::Off,
        influence_distance: 1.0,
        ..CollisionConfig::default()
    };
    let mut collision = CollisionModel::new(&scenario.model, &config).ok()?;
    let mut data = Data::new(&scenario.model);
    let mut nearest = [Proximity::default(); 1];
    let mut min: Option<Real> = None;
    for r in reports {
        if forward_kinematics(&scenario.model, &mut data, &r.q).is_err() {
            continue;
        }
        if collision.update(&data, &mut nearest) > 0 {
            let d = nearest[0].distance;
            min = Some(min.map_or(d, |m: Real| m.min(d)));
        }
    }
    min
}

fn tracking(v: Verdict) -> bool {
    matches!(v, Verdict::Tracking | Verdict::Clamped)
}

impl Summary {
    /// Computes the summary of `reports` of `scenario`.
    pub fn new(scenario: &Scenario, reports: &[CycleReport]) -> Self {
        let t = scenario.supervisor.cycle_time;
        let axes = &scenario.supervisor.limits.axes;
        let tau_max = scenario.torque_limits();
        let joint_limits = scenario.model.joint_limits();
        let ws = &scenario.supervisor.workspace;
        let mut s = Summary {
            scenario: scenario.name.clone(),
            cycles: reports.len(),
            duration_s: reports.last().map_or(0.0, |r| (r.cycle + 1) as Real * t),
            tracking_rms_mm: 0.0,
            tracking_max_mm: 0.0,
            ball_rms_mm: 0.0,
            ball_rms_cycles: 0,
            orientation_rms_mrad: 0.0,
            orientation_max_mrad: 0.0,
            final_orientation_error_mrad: 0.0,
            max_jerk_ratio: 0.0,
            max_velocity_ratio: 0.0,
            max_acceleration_ratio: 0.0,
            max_orientation_jerk_ratio: 0.0,
            max_orientation_velocity_ratio: 0.0,
            max_orientation_acceleration_ratio: 0.0,
            max_torque_ratio: 0.0,
            min_joint_margin_rad: Real::INFINITY,
            min_obstacle_distance_m: None,
            min_scene_obstacle_distance_m: scene_obstacle_distance(scenario, reports),
            obstacle_contact_cycles: 0,
            workspace_violations: 0,
            tool_workspace_violations: 0,
            otg_failures: 0,
            qp_fallbacks: 0,
            torque_saturations: 0,
            vision_valid: 0,
            vision_invalid: 0,
            safety_events: Vec::new(),
            cycle_us: CycleStats::default(),
            otg_us: CycleStats::default(),
            model_us: CycleStats::default(),
            qp_us: CycleStats::default(),
            plant_us: CycleStats::default(),
            vision_us: CycleStats::default(),
        };
        let rot = &scenario.orientation.limits;
        let mut sq = 0.0;
        let mut rot_sq = 0.0;
        let mut ball_sq = 0.0;
        let mut prev_a: Option<Vector3<Real>> = None;
        let mut prev_rot_a: Option<Vector3<Real>> = None;
        let mut tracking_since: Option<Real> = None;
        let mut prev_verdict = None;
        let mut prev_cycle: Option<u64> = None;
        for r in reports {
            // The OTG moved by every robot period since the previous report (more than one
            // when a real-time controller skipped states): the jerk bound scales with them.
            let periods = prev_cycle.map_or(1, |p| r.cycle.saturating_sub(p).max(1)) as Real;
            prev_cycle = Some(r.cycle);
            let c = &r.control;
            let e = r.tracking_error();
            sq += e * e;
            s.tracking_max_mm = s.tracking_max_mm.max(e * 1e3);
            let er = r.orientation_error();
            rot_sq += er * er;
            s.orientation_max_mrad = s.orientation_max_mrad.max(er * 1e3);
            let [_, dth, ddth] = c.orientation_coordinates;
            for k in 0..3 {
                if let Some(pa) = prev_rot_a {
                    s.max_orientation_jerk_ratio = s
                        .max_orientation_jerk_ratio
                        .max((ddth[k] - pa[k]).abs() / (rot[k].max_jerk * t * periods));
                }
                s.max_orientation_velocity_ratio = s
                    .max_orientation_velocity_ratio
                    .max(dth[k].abs() / rot[k].max_velocity);
                s.max_orientation_acceleration_ratio = s
                    .max_orientation_acceleration_ratio
                    .max(ddth[k].abs() / rot[k].max_acceleration);
            }
            prev_rot_a = Some(ddth);
            let verdict = c.command.verdict;
            if tracking(verdict) {
                let since = *tracking_since.get_or_insert(r.time);
                if r.time - since >= 1.0 {
                    let b = (r.tool_position - r.ball).norm();
                    ball_sq += b * b;
                    s.ball_rms_cycles += 1;
                }
            } else {
                tracking_since = None;
            }
            let a = c.reference.linear_acceleration;
            let v = c.reference.linear_velocity;
            for k in 0..3 {
                if let Some(pa) = prev_a {
                    s.max_jerk_ratio = s
                        .max_jerk_ratio
                        .max((a[k] - pa[k]).abs() / (axes[k].max_jerk * t * periods));
                }
                s.max_velocity_ratio = s.max_velocity_ratio.max(v[k].abs() / axes[k].max_velocity);
                s.max_acceleration_ratio = s
                    .max_acceleration_ratio
                    .max(a[k].abs() / axes[k].max_acceleration);
            }
            prev_a = Some(a);
            for j in 0..DOF {
                s.max_torque_ratio = s.max_torque_ratio.max(c.tau[j].abs() / tau_max[j]);
                let l = &joint_limits[j];
                let margin = (r.q[j] - l.lower).min(l.upper - r.q[j]);
                s.min_joint_margin_rad = s.min_joint_margin_rad.min(margin);
            }
            if c.min_distance.is_finite() {
                let d = s.min_obstacle_distance_m.unwrap_or(Real::INFINITY);
                s.min_obstacle_distance_m = Some(d.min(c.min_distance));
            }
            if r.obstacle_contacts > 0 {
                s.obstacle_contact_cycles += 1;
            }
            if !ws.contains(&c.reference.pose.translation.vector, 1e-9) {
                s.workspace_violations += 1;
            }
            if !ws.contains(&r.tool_position, 5e-3) {
                s.tool_workspace_violations += 1;
            }
            if matches!(
                c.otg_status,
                OtgStatus::Fallback(_) | OtgStatus::InvalidInput(_)
            ) {
                s.otg_failures += 1;
            }
            if matches!(c.osc_status, OscStatus::Fallback(_)) {
                s.qp_fallbacks += 1;
            }
            if matches!(r.command_status, CommandStatus::Saturated { .. }) {
                s.torque_saturations += 1;
            }
            match r.vision {
                super::report::VisionEvent::Valid => s.vision_valid += 1,
                super::report::VisionEvent::Invalid => s.vision_invalid += 1,
                super::report::VisionEvent::None => {}
            }
            // Safety events.
            if let Some(pv) = prev_verdict
                && tracking(pv)
                && !tracking(verdict)
            {
                s.safety_events.push(SafetyEvent {
                    t_s: r.time,
                    reason: verdict.reason().map_or("none", |x| x.name()).to_owned(),
                    verdict: verdict.name().to_owned(),
                    safe_reached_s: None,
                    predicted_s: r.time + c.otg_duration - c.otg_time,
                    recovered_s: None,
                });
            }
            if let Some(ev) = s.safety_events.last_mut()
                && ev.recovered_s.is_none()
            {
                if tracking(verdict) {
                    ev.recovered_s = Some(r.time);
                } else if ev.safe_reached_s.is_none()
                    && matches!(verdict, Verdict::Safe(_))
                    && (c.reference.pose.translation.vector - c.command.position).norm() < 1e-6
                    && c.reference.linear_velocity.norm() < 1e-6
                    && c.reference.pose.rotation.angle_to(&c.orientation_target) < 1e-6
                    && c.reference.angular_velocity.norm() < 1e-6
                {
                    ev.safe_reached_s = Some(r.time);
                }
            }
            prev_verdict = Some(verdict);
        }
        let n = reports.len().max(1) as Real;
        s.tracking_rms_mm = (sq / n).sqrt() * 1e3;
        s.orientation_rms_mrad = (rot_sq / n).sqrt() * 1e3;
        if let Some(r) = reports.last() {
            s.final_orientation_error_mrad =
                r.tool_orientation.angle_to(&r.control.orientation_target) * 1e3;
        }
        s.ball_rms_mm = (ball_sq / s.ball_rms_cycles.max(1) as Real).sqrt() * 1e3;
        let col = |f: fn(&CycleReport) -> Real| reports.iter().map(f).collect::<Vec<_>>();
        s.cycle_us = CycleStats::of(&col(|r| r.control.times.control_us));
        s.otg_us = CycleStats::of(&col(|r| {
            r.control.times.supervisor_us + r.control.times.otg_us
        }));
        s.model_us = CycleStats::of(&col(|r| r.control.times.model_us));
        s.qp_us = CycleStats::of(&col(|r| r.control.times.qp_us));
        s.plant_us = CycleStats::of(&col(|r| r.plant_us));
        s.vision_us = CycleStats::of(&col(|r| r.vision_us));
        s
    }
}
