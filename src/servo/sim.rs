//! The closed loop in simulated time: vision (synthetic stereo rig + tracker, 60 Hz, delivered
//! at capture + latency) → [`ServoController`] → rapier plant, as fast as possible and
//! deterministic.

use std::time::Instant;

use nalgebra::{Isometry3, Point3, Rotation3, SVector, UnitQuaternion, Vector3};

use super::controller::{ServoController, inverse_kinematics, tool_pose};
use super::human::BallMotion;
use super::report::{CycleReport, VisionEvent};
use super::scenario::{DOF, FaultKind, FaultSpec, OcclusionModel, Scenario, ServoError};
use crate::Real;
use crate::model::{Data, FrameId, Model, forward_kinematics, frame_placement};
use crate::osc::JointState;
use crate::plant::{OccluderId, Plant, RapierPlant, Sight};
#[cfg(feature = "vision")]
use crate::vision::{
    BallTracker, Cameras, ColorModel, ColorModelParams, Fault, SimulatedVision, StereoFrame,
    StereoSource, SyntheticRig,
};
use crate::vision::{Camera, TargetMeasurement};

/// Where an occluder waits while it covers nothing [m].
const PARKED: [Real; 3] = [0.0, 0.0, -50.0];

/// The scripted scene around the robot, shared by both modes: the human's ball, the occluders
/// that the fault schedule moves in front of the cameras, and the cameras' lines of sight to
/// the ball through the plant's scene.
pub(super) struct SceneDriver {
    pub(super) human: BallMotion,
    faults: Vec<FaultSpec>,
    /// Occluder in front of each camera (left, right).
    occluders: [OccluderId; 2],
    /// Camera poses (left, right), base frame.
    cameras: [Isometry3<Real>; 2],
    /// What can hide the ball, and its radius [m].
    occlusion: OcclusionModel,
    ball_radius: Real,
}

impl SceneDriver {
    /// Whether a fault of a kind `pred` accepts is active at `t` [s].
    pub(super) fn fault_active(&self, t: Real, pred: impl Fn(FaultKind) -> bool) -> bool {
        self.faults.iter().any(|f| pred(f.kind) && f.active(t))
    }

    /// Puts a hand in front of each camera covered at `t` [s], parks the others.
    pub(super) fn place_occluders(&self, plant: &mut RapierPlant<DOF>, t: Real) {
        for (c, cam) in [Camera::Left, Camera::Right].into_iter().enumerate() {
            let covered = self.fault_active(t, |k| k == FaultKind::CoverCamera(cam));
            let pose = if covered {
                self.cameras[c] * Isometry3::translation(0.0, 0.0, 0.05)
            } else {
                Isometry3::translation(PARKED[0], PARKED[1], PARKED[2])
            };
            plant.set_occluder_pose(self.occluders[c], &pose);
        }
    }

    /// What each camera (left, right) sees of the ball at `ball` [m], per the scenario's
    /// [`OcclusionModel`].
    pub(super) fn sights(
        &self,
        plant: &RapierPlant<DOF>,
        ball: &Vector3<Real>,
    ) -> [CameraSight; 2] {
        std::array::from_fn(|c| self.sight(plant, c, ball))
    }

    fn sight(&self, plant: &RapierPlant<DOF>, c: usize, ball: &Vector3<Real>) -> CameraSight {
        let cam = &self.cameras[c];
        let eye = Point3::from(cam.translation.vector);
        let centre = plant.line_of_sight(&eye, &Point3::from(*ball));
        if let Sight::Occluder { .. } = centre {
            return CameraSight::Covered;
        }
        if self.occlusion == OcclusionModel::Occluders {
            return CameraSight::Clear;
        }
        // The centre and 8 points at 0.9 r around it, in the plane through the centre normal
        // to the optical axis (the silhouette, for a ball small against its distance).
        let local = cam.inverse_transform_point(&Point3::from(*ball));
        let mut hidden = usize::from(centre != Sight::Clear);
        let (mut dx, mut dy) = (0.0, 0.0);
        for i in 0..8 {
            let (sin, cos) = (i as Real * std::f64::consts::FRAC_PI_4).sin_cos();
            let rim = Point3::new(
                local.x + 0.9 * self.ball_radius * cos,
                local.y + 0.9 * self.ball_radius * sin,
                local.z,
            );
            if plant.line_of_sight(&eye, &(cam * rim)) != Sight::Clear {
                hidden += 1;
                dx += cos;
                dy += sin;
            }
        }
        if hidden == 0 {
            CameraSight::Clear
        } else {
            CameraSight::Hidden {
                fraction: hidden as Real / 9.0,
                // Camera x, y are the image's u, v: the angle is the image-plane direction.
                direction: dy.atan2(dx),
            }
        }
    }
}

/// What one camera sees of the ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum CameraSight {
    /// Nothing in the way.
    Clear,
    /// An occluder (a `cover_camera` fault's hand) is on the line to the ball's centre.
    Covered,
    /// The robot or an obstacle hides part of the ball ([`OcclusionModel::Scene`] only).
    Hidden {
        /// Share of the 9 sample rays that are blocked [-].
        fraction: Real,
        /// Image-plane direction from the ball's centre towards the hidden side [rad].
        direction: Real,
    },
}

/// Renders `sights` into the rig's next frame. The rig takes one fault per frame: a covered
/// camera first (the right one if both are), else a partial occlusion of one camera, or of both
/// (the larger share, from the left camera's side).
#[cfg(feature = "vision")]
pub(super) fn inject_sights(rig: &mut SyntheticRig, sights: &[CameraSight; 2]) {
    let cams = [Camera::Left, Camera::Right];
    let mut covered = false;
    for (c, cam) in cams.into_iter().enumerate() {
        if sights[c] == CameraSight::Covered {
            rig.inject(Fault::CoveredCamera { camera: cam });
            covered = true;
        }
    }
    if covered {
        return;
    }
    let partial = |cameras, fraction, direction| Fault::PartialOcclusion {
        cameras,
        fraction,
        direction,
    };
    match *sights {
        [
            CameraSight::Hidden {
                fraction: a,
                direction,
            },
            CameraSight::Hidden { fraction: b, .. },
        ] => rig.inject(partial(Cameras::Both, a.max(b), direction)),
        [
            CameraSight::Hidden {
                fraction,
                direction,
            },
            _,
        ] => rig.inject(partial(Cameras::One(Camera::Left), fraction, direction)),
        [
            _,
            CameraSight::Hidden {
                fraction,
                direction,
            },
        ] => rig.inject(partial(Cameras::One(Camera::Right), fraction, direction)),
        _ => {}
    }
}

/// Every stage of `scenario` but the vision: inverse kinematics to the start position, the
/// plant with the obstacles, the ball and the camera occluders, the scene driver, the
/// controller. Set-up time.
pub(super) struct LoopParts {
    pub(super) controller: ServoController,
    pub(super) plant: RapierPlant<DOF>,
    pub(super) scene: SceneDriver,
    pub(super) model: Model,
    pub(super) tool: FrameId,
    pub(super) q0: [Real; DOF],
}

impl LoopParts {
    pub(super) fn new(scenario: &Scenario) -> Result<Self, ServoError> {
        let model = scenario.model.clone();
        let tool = model.frame_id(&scenario.osc.tool_frame)?;
        let start = scenario.supervisor.initial_state.position;
        let q0 = inverse_kinematics(&model, tool, &scenario.q_seed, &start)?;
        let start_pose = tool_pose(&model, tool, &q0)?;
        let controller = ServoController::new(scenario, &start_pose, &q0)?;
        let qv = SVector::<Real, DOF>::from(q0);
        let mut plant = RapierPlant::new(&model, scenario.plant, &qv, &SVector::zeros())?;
        for o in &scenario.obstacles {
            plant.add_obstacle(o.shape.clone(), &o.pose)?;
        }
        let ball0 = Vector3::from(scenario.ball.center);
        plant.set_ball(
            ball_radius(scenario),
            &Isometry3::translation(ball0.x, ball0.y, ball0.z),
        )?;
        let rig = scenario.vision.rig;
        let cameras = [rig.left.base_from_camera, rig.right.base_from_camera];
        let parked = Isometry3::translation(PARKED[0], PARKED[1], PARKED[2]);
        let hand = rapier3d_f64::prelude::SharedShape::cuboid(0.06, 0.06, 0.02);
        let occluders = [
            plant.add_occluder(hand.clone(), &parked)?,
            plant.add_occluder(hand, &parked)?,
        ];
        let scene = SceneDriver {
            human: BallMotion::new(&scenario.ball, scenario.duration),
            faults: scenario.faults.clone(),
            occluders,
            cameras,
            occlusion: scenario.vision.occlusion,
            ball_radius: ball_radius(scenario),
        };
        Ok(Self {
            controller,
            plant,
            scene,
            model,
            tool,
            q0,
        })
    }
}

/// The whole simulated experiment of a scenario, stepped one control cycle at a time.
pub struct Simulation {
    period: Real,
    cycles: usize,
    cycle: usize,
    controller: ServoController,
    plant: RapierPlant<DOF>,
    #[cfg(feature = "vision")]
    vision: SimulatedVision,
    scene: SceneDriver,
    latest: Option<TargetMeasurement>,
    joint: JointState,
    model: Model,
    data: Data,
    tool: FrameId,
    start_q: [Real; DOF],
}

/// The simulated vision stage of `scenario`: the synthetic rig, a colour model learned from
/// its first frame, the tracker, the delay line.
#[cfg(feature = "vision")]
pub(super) fn build_vision(scenario: &Scenario) -> Result<SimulatedVision, ServoError> {
    let rig = scenario.vision.rig;
    let mut srig = SyntheticRig::new(rig, scenario.vision.scene)?;
    let sample = srig.ground_truth().position;
    let mut frame = StereoFrame::default();
    srig.grab(&mut frame)?;
    let mask = srig.ball_mask(Camera::Left, &sample)?;
    let color = ColorModel::learn(&frame.left, &mask, ColorModelParams::default())?;
    let tracker = BallTracker::new(rig, color, scenario.vision.tracker)?;
    Ok(SimulatedVision::new(
        srig,
        tracker,
        scenario.vision.processing_latency,
    )?)
}

impl Simulation {
    /// Builds every stage of `scenario`: inverse kinematics to the start position, the plant
    /// with the obstacles and the camera occluders, the colour model learned from one frame of
    /// the rig, the tracker, the controller.
    ///
    /// # Errors
    /// Any stage's set-up error.
    pub fn new(scenario: &Scenario) -> Result<Self, ServoError> {
        let LoopParts {
            controller,
            plant,
            scene,
            model,
            tool,
            q0,
        } = LoopParts::new(scenario)?;
        #[cfg(feature = "vision")]
        let vision = build_vision(scenario)?;
        let data = Data::new(&model);
        Ok(Self {
            period: scenario.supervisor.cycle_time,
            cycles: scenario.cycles(),
            cycle: 0,
            controller,
            plant,
            #[cfg(feature = "vision")]
            vision,
            scene,
            latest: None,
            joint: JointState::at_rest(&q0),
            model,
            data,
            tool,
            start_q: q0,
        })
    }

    /// Number of cycles of the scenario.
    pub fn cycles(&self) -> usize {
        self.cycles
    }

    /// Cycles done so far.
    pub fn cycle_index(&self) -> usize {
        self.cycle
    }

    /// The start configuration found by the inverse kinematics [rad].
    pub fn start_configuration(&self) -> [Real; DOF] {
        self.start_q
    }

    /// The control part (for its event log and configuration).
    pub fn controller_mut(&mut self) -> &mut ServoController {
        &mut self.controller
    }

    /// The plant.
    pub fn plant(&self) -> &RapierPlant<DOF> {
        &self.plant
    }

    /// The ball script.
    pub fn human(&self) -> &BallMotion {
        &self.scene.human
    }

    /// One control cycle: vision, control part, plant step. Returns its report, or `None` once
    /// the scenario's duration is over.
    ///
    /// # Errors
    /// A rendering failure of the synthetic rig.
    pub fn step(&mut self) -> Result<Option<CycleReport>, ServoError> {
        let t = self.cycle as Real * self.period;
        self.step_at(t)
    }

    /// As [`Self::step`], with the control clock reading `t` [s] instead of `k·T` (e.g. a
    /// wall-clock time; the real-time mode itself runs the stages in threads of their own, see
    /// [`super::realtime`]).
    ///
    /// # Errors
    /// As [`Self::step`].
    pub fn step_at(&mut self, t: Real) -> Result<Option<CycleReport>, ServoError> {
        match self.control_at(t)? {
            Some(pending) => Ok(Some(self.actuate(pending))),
            None => Ok(None),
        }
    }

    /// The first half of a cycle at control time `t` [s]: read the joint state, move the ball
    /// and the occluders, run the vision, run the control part. What a real controller does
    /// before it hands τ to the robot interface; [`Self::actuate`] is the robot's half. `None`
    /// once the scenario's duration is over.
    ///
    /// # Errors
    /// As [`Self::step`].
    pub fn control_at(&mut self, t: Real) -> Result<Option<PendingCycle>, ServoError> {
        if self.cycle >= self.cycles {
            return Ok(None);
        }
        let m = self.plant.measurement();
        self.joint.q.copy_from(&m.q);
        self.joint.v.copy_from(&m.v);
        let (ball, ball_velocity) = self.scene.human.state(t);
        // Occluders: a hand in front of each covered camera.
        self.scene.place_occluders(&mut self.plant, t);
        // Vision.
        let tv = Instant::now();
        let stalled = self.scene.fault_active(t, |k| k == FaultKind::Stall);
        #[cfg_attr(not(feature = "vision"), allow(unused_mut))]
        let mut event = VisionEvent::None;
        #[cfg(feature = "vision")]
        {
            if self.vision.rig().next_capture_time() <= t {
                let sights = self.scene.sights(&self.plant, &ball);
                inject_sights(self.vision.rig_mut(), &sights);
            }
            if let Some(meas) = self.vision.step(t, Point3::from(ball))?
                && !stalled
            {
                event = if meas.valid {
                    VisionEvent::Valid
                } else {
                    VisionEvent::Invalid
                };
                self.latest = Some(meas);
            }
        }
        #[cfg(not(feature = "vision"))]
        let _ = stalled;
        let vision_us = tv.elapsed().as_secs_f64() * 1e6;
        // Control part.
        let control = self.controller.cycle(t, self.latest.as_ref(), &self.joint);
        Ok(Some(PendingCycle {
            time: t,
            ball,
            ball_velocity,
            vision: event,
            control,
            vision_us,
        }))
    }

    /// The second half of a cycle (the robot's): the plant applies the torques of `pending`
    /// for one period; the tool pose at the measured state is computed for the report. Not part
    /// of the control budget.
    pub fn actuate(&mut self, pending: PendingCycle) -> CycleReport {
        let PendingCycle {
            time: t,
            ball,
            ball_velocity,
            vision: event,
            control: out,
            vision_us,
        } = pending;
        // Tool pose at the measured state (outside the control budget).
        let (tool, tool_orientation) =
            match forward_kinematics(&self.model, &mut self.data, self.joint.q.as_slice()) {
                Ok(()) => {
                    let x = frame_placement(&self.model, &self.data, self.tool);
                    (
                        x.translation,
                        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                            x.rotation,
                        )),
                    )
                }
                Err(_) => (
                    Vector3::repeat(Real::NAN),
                    UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(
                        Real::NAN,
                        Real::NAN,
                        Real::NAN,
                        Real::NAN,
                    )),
                ),
            };
        // Plant.
        let tp = Instant::now();
        self.plant
            .set_ball_pose(&Isometry3::translation(ball.x, ball.y, ball.z));
        let command_status = self.plant.command(&SVector::from(out.tau));
        let step_status = self.plant.step();
        let contacts = self.plant.obstacle_contacts();
        let plant_us = tp.elapsed().as_secs_f64() * 1e6;
        let mut q = [0.0; DOF];
        let mut v = [0.0; DOF];
        q.copy_from_slice(self.joint.q.as_slice());
        v.copy_from_slice(self.joint.v.as_slice());
        let report = CycleReport {
            cycle: self.cycle as u64,
            time: t,
            ball,
            ball_velocity,
            vision: event,
            measurement: self.latest.map(|m| m.position),
            control: out,
            tool_position: tool,
            tool_orientation,
            q,
            v,
            command_status,
            step_status,
            obstacle_contacts: contacts,
            vision_us,
            plant_us,
        };
        self.cycle += 1;
        report
    }

    /// Runs the remaining cycles, calling `progress` with every report.
    ///
    /// # Errors
    /// As [`Self::step`].
    pub fn run(
        &mut self,
        mut progress: impl FnMut(&CycleReport),
    ) -> Result<Vec<CycleReport>, ServoError> {
        let mut reports = Vec::with_capacity(self.cycles - self.cycle);
        while let Some(r) = self.step()? {
            progress(&r);
            reports.push(r);
        }
        Ok(reports)
    }
}

/// A cycle whose control part has run ([`Simulation::control_at`]) and whose torques the
/// plant has not applied yet ([`Simulation::actuate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PendingCycle {
    /// Control-clock time [s].
    pub time: Real,
    /// True ball position [m].
    pub ball: Vector3<Real>,
    /// True ball velocity [m/s].
    pub ball_velocity: Vector3<Real>,
    /// Vision outcome.
    pub vision: VisionEvent,
    /// The control part's output (τ).
    pub control: super::controller::ControlOutput,
    /// Vision duration [µs].
    pub vision_us: Real,
}

/// The inputs of the control part in one cycle of a recorded run, for replaying it through a
/// fresh [`ServoController`] (benches, allocation tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayCycle {
    /// Control-clock time [s].
    pub time: Real,
    /// The newest measurement the supervisor was handed.
    pub measurement: Option<TargetMeasurement>,
    /// Joint positions [rad].
    pub q: [Real; DOF],
    /// Joint velocities [rad/s].
    pub v: [Real; DOF],
    /// The torques the loop computed [N·m] (to check the replay).
    pub tau: [Real; DOF],
}

impl Simulation {
    /// Runs the remaining cycles and records the control part's inputs of every cycle.
    ///
    /// # Errors
    /// As [`Self::step`].
    pub fn record(&mut self) -> Result<Vec<ReplayCycle>, ServoError> {
        let mut out = Vec::with_capacity(self.cycles - self.cycle);
        loop {
            let measurement = self.latest;
            let Some(r) = self.step()? else { break };
            // The supervisor saw the measurement as it was after this cycle's vision step.
            let measurement = if r.vision == VisionEvent::None {
                measurement
            } else {
                self.latest
            };
            out.push(ReplayCycle {
                time: r.time,
                measurement,
                q: r.q,
                v: r.v,
                tau: r.control.tau,
            });
        }
        Ok(out)
    }
}

fn ball_radius(scenario: &Scenario) -> Real {
    #[cfg(feature = "vision")]
    {
        scenario.vision.scene.ball_radius
    }
    #[cfg(not(feature = "vision"))]
    {
        let _ = scenario;
        0.03
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(occlusion: OcclusionModel) -> LoopParts {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/smoke.toml");
        let mut sc = Scenario::load(path).expect("smoke scenario");
        sc.vision.occlusion = occlusion;
        LoopParts::new(&sc).expect("loop")
    }

    #[test]
    fn the_robot_hides_a_ball_at_its_flange_only_in_the_scene_model() {
        let scene = parts(OcclusionModel::Scene);
        let occluders = parts(OcclusionModel::Occluders);
        // The start pose: the ball's centre at the flange, inside the wrist.
        let flange = tool_pose(&scene.model, scene.tool, &scene.q0)
            .expect("pose")
            .translation
            .vector;
        let hidden = scene.scene.sights(&scene.plant, &flange);
        for s in hidden {
            match s {
                CameraSight::Hidden {
                    fraction,
                    direction,
                } => {
                    assert!(fraction >= 0.5, "{s:?}");
                    assert!(direction.is_finite());
                }
                other => panic!("ball at the flange: {other:?}"),
            }
        }
        assert_eq!(
            occluders.scene.sights(&occluders.plant, &flange),
            [CameraSight::Clear; 2]
        );
        // Between the cameras and the robot, nothing is in the way.
        let free = Vector3::new(0.6, 0.0, 0.6);
        assert_eq!(
            scene.scene.sights(&scene.plant, &free),
            [CameraSight::Clear; 2]
        );
    }

    #[test]
    fn a_hand_in_front_of_a_camera_covers_it_in_both_models() {
        for occlusion in [OcclusionModel::Occluders, OcclusionModel::Scene] {
            let mut p = parts(occlusion);
            let mut scene = p.scene;
            scene.faults = vec![FaultSpec {
                kind: FaultKind::CoverCamera(Camera::Left),
                start: 0.0,
                end: 1.0,
            }];
            scene.place_occluders(&mut p.plant, 0.5);
            let free = Vector3::new(0.6, 0.0, 0.6);
            assert_eq!(
                scene.sights(&p.plant, &free),
                [CameraSight::Covered, CameraSight::Clear],
                "{occlusion:?}"
            );
            scene.place_occluders(&mut p.plant, 1.5);
            assert_eq!(scene.sights(&p.plant, &free), [CameraSight::Clear; 2]);
        }
    }
}
