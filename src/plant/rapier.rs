//! [`RapierPlant`]: the robot as a `rapier3d-f64` multibody built from the URDF [`Model`].

use nalgebra::{Isometry3, Matrix3, SVector, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::{DMat3, DQuat, DVec3};
use rapier3d_f64::prelude::GenericJointBuilder;
use rapier3d_f64::prelude::{
    BroadPhaseBvh, CCDSolver, Collider, ColliderBuilder, ColliderHandle, ColliderSet, Group,
    ImpulseJointSet, IntegrationParameters, InteractionGroups, InteractionTestMode, IslandManager,
    JointAxesMask, JointAxis, MassProperties, MultibodyIndex, MultibodyJointSet, NarrowPhase,
    PhysicsPipeline, Pose, RigidBodyBuilder, RigidBodyHandle, RigidBodySet, SharedShape,
    SoftBodySet,
};

use super::error::PlantError;
use super::scene::{BallContact, Scene};
use super::{CommandStatus, JointMeasurement, Plant, StepStatus, clamp_command};
use crate::math::Real;
use crate::model::{Geometry, JointKind, Model, Transform};

/// Whether the simulated joints have hard stops at the URDF position limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum JointStops {
    /// Stops at the URDF `<limit lower upper>` of every revolute / prismatic joint (rapier joint
    /// limits: a one-sided velocity constraint that engages past the limit). The default: the real
    /// robot has them.
    #[default]
    Urdf,
    /// No stops: the joints move freely (continuous joints never have stops). For comparisons
    /// with a plant that has none (the exact ABA plant) over large motions.
    None,
}

/// Parameters of a [`RapierPlant`], with their defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RapierConfig<const N: usize> {
    /// Control period = rapier step `IntegrationParameters::dt` [s], in (0, 0.1] (default 1 ms;
    /// rapier's own default of 1/60 s would be far too coarse).
    pub period: Real,
    /// Substeps per step (rapier's `num_solver_iterations`: each runs the multibody dynamics on
    /// `period / substeps`, i.e. semi-implicit Euler at that rate; in 1..=1000, default 4 = 0.25 ms;
    /// the error against the exact dynamics shrinks linearly with it, the cost grows linearly).
    pub substeps: usize,
    /// Viscous joint damping per joint [N·m·s/rad or N·s/m] (rapier's multibody damping, applied
    /// implicitly; default 0: the model has no friction, and rapier's own default of 0.1 per DOF
    /// would bias the plant against the controller's model).
    pub damping: [Real; N],
    /// Dry (Coulomb) joint friction per joint [N·m or N] (rapier's `frictions`, MuJoCo's
    /// `frictionloss`; default 0).
    pub friction: [Real; N],
    /// Joint stops at the URDF limits (default [`JointStops::Urdf`]).
    pub joint_stops: JointStops,
    /// Whether the ball pushes the robot (default [`BallContact::Sensor`]: it does not).
    pub ball_contact: BallContact,
}

impl<const N: usize> Default for RapierConfig<N> {
    fn default() -> Self {
        Self {
            period: 1e-3,
            substeps: 4,
            damping: [0.0; N],
            friction: [0.0; N],
            joint_stops: JointStops::Urdf,
            ball_contact: BallContact::Sensor,
        }
    }
}

/// Collision groups of the scene: robot links touch obstacles (and a solid ball) only; links never
/// touch each other (self-collision avoidance is the controller's job, and the URDF primitives of
/// neighbouring links overlap at every joint by construction).
pub(super) const ROBOT: Group = Group::GROUP_1;
pub(super) const OBSTACLE: Group = Group::GROUP_2;
pub(super) const BALL: Group = Group::GROUP_3;
pub(super) const OCCLUDER: Group = Group::GROUP_4;

/// Generalized coordinate of one joint inside the rapier multibody.
#[derive(Clone, Copy, Debug)]
struct JointSlot {
    /// Rigid body of the child link.
    body: RigidBodyHandle,
    /// Rigid body of the parent (the fixed base for the first joint).
    parent: RigidBodyHandle,
    /// Link id inside the multibody.
    link: usize,
    /// Index into the generalized velocity vector.
    dof: usize,
    /// Index into the joint's 6-D coordinate vector (3 = angular x, 0 = linear x).
    coord: usize,
    /// Joint axis in the child body frame (unit).
    axis: Vector3<Real>,
    /// Revolute (torque) or prismatic (force).
    prismatic: bool,
}

/// The robot (fixed base) as a `rapier3d-f64` 0.36 multibody, with its scene: a kinematic ball,
/// static obstacles and movable occluders.
///
/// Built from the same parsed URDF [`Model`] the controller uses:
/// * one dynamic rigid body per model body (the URDF links rigidly attached to one moving joint,
///   merged), with the model's mass, centre of mass and inertia (colliders have density 0, so they
///   add no mass), never allowed to sleep;
/// * one multibody joint per model joint: local frame 1 = the joint origin in the parent body,
///   local frame 2 = identity in the child, rotated so that rapier's free axis (local x) is the
///   URDF axis; all other axes locked; the URDF limits as stops ([`JointStops`]);
///   armature = the model's armature, so plant and model have the same M(q);
/// * collision primitives of the URDF as colliders (cylinders, capsules, spheres, boxes; meshes are
///   skipped); self-contacts of the multibody off;
/// * gravity = the model's gravity, in the base frame (the rapier world frame is the base frame).
///
/// Torques: τ_j acts as a torque `+τ_j·a_j` on the child link and `−τ_j·a_j` on the parent link,
/// with `a_j` the joint axis in world coordinates at the start of the step (rapier multibody joints
/// have no generalized-force input; the equal and opposite pair projects to exactly τ_j on joint j
/// and 0 on every other joint). Torques persist in rapier, so they are reset after every step.
///
/// Integration: rapier's semi-implicit scheme with [`RapierConfig::substeps`] substeps of
/// `period / substeps`; measured against the model's ABA + RK4 in `tests/plant_rapier.rs`.
///
/// Not real-time itself: rapier allocates during its step (mass-matrix LU factorizations). It
/// stands in for the robot, outside the controller's cycle budget.
pub struct RapierPlant<const N: usize> {
    config: RapierConfig<N>,
    gravity: Vector3<Real>,
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    pub(super) bodies: RigidBodySet,
    pub(super) colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibodies: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    multibody: MultibodyIndex,
    base: RigidBodyHandle,
    joints: [JointSlot; N],
    effort: SVector<Real, N>,
    /// Accepted command, applied during the next step.
    tau_command: SVector<Real, N>,
    steps: u64,
    last: JointMeasurement<N>,
    fault: bool,
    pub(super) scene: Scene,
}

fn vec_to_glam(v: &Vector3<Real>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

fn vec_from_glam(v: DVec3) -> Vector3<Real> {
    Vector3::new(v.x, v.y, v.z)
}

pub(super) fn iso_to_pose(iso: &Isometry3<Real>) -> Pose {
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        vec_to_glam(&iso.translation.vector),
        DQuat::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

pub(super) fn pose_to_iso(p: &Pose) -> Isometry3<Real> {
    let r = p.rotation;
    Isometry3::from_parts(
        Translation3::new(p.translation.x, p.translation.y, p.translation.z),
        UnitQuaternion::new_normalize(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z)),
    )
}

fn transform_to_iso(t: &Transform) -> Isometry3<Real> {
    let rot = nalgebra::Rotation3::from_matrix_unchecked(t.rotation);
    Isometry3::from_parts(
        Translation3::from(t.translation),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

/// A rotation taking the x axis to `axis` (unit).
fn x_to(axis: &Vector3<Real>) -> UnitQuaternion<Real> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

fn mat3_to_glam(m: &Matrix3<Real>) -> DMat3 {
    // Both column-major.
    let s = m.as_slice();
    DMat3::from_cols_array(&[s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8]])
}

/// A parry shape for a URDF primitive, with the extra rotation it needs (parry cylinders are
/// along local y, URDF ones along z). `None` for meshes.
fn shape_of(g: &Geometry) -> Option<(SharedShape, Isometry3<Real>)> {
    let y_to_z = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
    match g {
        Geometry::Sphere { radius } => Some((SharedShape::ball(*radius), Isometry3::identity())),
        Geometry::Cylinder { radius, length } => {
            Some((SharedShape::cylinder(0.5 * length, *radius), y_to_z))
        }
        Geometry::Capsule { radius, length } => Some((
            SharedShape::capsule_z(0.5 * length, *radius),
            Isometry3::identity(),
        )),
        Geometry::Box { size } => Some((
            SharedShape::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z),
            Isometry3::identity(),
        )),
        Geometry::Mesh { .. } => None,
    }
}

fn check_config<const N: usize>(c: &RapierConfig<N>) -> Result<(), PlantError> {
    let bad = |field: String, value: Real, reason| PlantError::InvalidConfig {
        field,
        value,
        reason,
    };
    if !(c.period.is_finite() && c.period > 0.0 && c.period <= 0.1) {
        return Err(bad("period".into(), c.period, "must be in (0, 0.1] s"));
    }
    if c.substeps == 0 || c.substeps > 1000 {
        return Err(bad(
            "substeps".into(),
            c.substeps as Real,
            "must be in 1..=1000",
        ));
    }
    for (name, values) in [("damping", &c.damping), ("friction", &c.friction)] {
        for (j, d) in values.iter().enumerate() {
            if !(d.is_finite() && *d >= 0.0) {
                return Err(bad(format!("{name}[{j}]"), *d, "must be finite and ≥ 0"));
            }
        }
    }
    Ok(())
}

impl<const N: usize> RapierPlant<N> {
    /// Builds the plant for `model` at the joint state `(q0, v0)` [rad or m, rad/s or m/s].
    ///
    /// Fails when the model does not have `N` joints, a moving body has no mass, the configuration
    /// is invalid, or the initial state is not finite / outside the joint limits.
    pub fn new(
        model: &Model,
        config: RapierConfig<N>,
        q0: &SVector<Real, N>,
        v0: &SVector<Real, N>,
    ) -> Result<Self, PlantError> {
        if model.nv() != N || N > 32 {
            return Err(PlantError::DofMismatch {
                robot: model.name().to_owned(),
                expected: N,
                found: model.nv(),
            });
        }
        check_config(&config)?;
        for (j, b) in model.bodies().iter().enumerate() {
            let l = &b.joint.limits;
            let bad = |field, value, reason| PlantError::InvalidInitialState {
                joint: b.joint.name.clone(),
                field,
                value,
                reason,
            };
            if !q0[j].is_finite() {
                return Err(bad("q", q0[j], "not finite"));
            }
            if !v0[j].is_finite() {
                return Err(bad("v", v0[j], "not finite"));
            }
            if config.joint_stops == JointStops::Urdf && (q0[j] < l.lower || q0[j] > l.upper) {
                return Err(bad("q", q0[j], "outside the joint limits"));
            }
            if b.inertia.mass <= 0.0 {
                return Err(PlantError::UnsupportedJoint {
                    joint: b.joint.name.clone(),
                    reason: "the body it moves has no mass",
                });
            }
        }

        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut multibodies = MultibodyJointSet::new();
        let base = bodies.insert(RigidBodyBuilder::fixed().can_sleep(false));

        // Rigid bodies: placed at q = 0 (forward kinematics below moves them to q0).
        let mut placements = Vec::with_capacity(N);
        let mut handles = Vec::with_capacity(N);
        for b in model.bodies() {
            let local = transform_to_iso(&b.joint.placement);
            let world = match b.parent {
                Some(p) => placements[p] * local,
                None => local,
            };
            placements.push(world);
            let y = &b.inertia;
            let mprops = MassProperties::with_inertia_matrix(
                vec_to_glam(&y.com()),
                y.mass,
                mat3_to_glam(&y.inertia_com()),
            );
            let rb = RigidBodyBuilder::dynamic()
                .pose(iso_to_pose(&world))
                .additional_mass_properties(mprops)
                .can_sleep(false)
                .linear_damping(0.0)
                .angular_damping(0.0);
            handles.push(bodies.insert(rb));
        }

        // Colliders of every link, on the body the link is attached to.
        let robot_groups = |ball: BallContact| {
            let filter = match ball {
                BallContact::Sensor => OBSTACLE,
                BallContact::Solid => OBSTACLE | BALL,
            };
            InteractionGroups::new(ROBOT, filter, InteractionTestMode::And)
        };
        for link in model.links() {
            let frame = model.frame(link.frame);
            let link_in_body = transform_to_iso(&frame.placement);
            for shape in &link.collisions {
                let Some((s, fix)) = shape_of(&shape.geometry) else {
                    continue;
                };
                let rel = link_in_body * transform_to_iso(&shape.origin) * fix;
                let c = ColliderBuilder::new(s)
                    .density(0.0)
                    .position(iso_to_pose(&rel))
                    .collision_groups(robot_groups(config.ball_contact))
                    .build();
                let parent = match frame.body {
                    Some(b) => handles[b],
                    None => base,
                };
                colliders.insert_with_parent(c, parent, &mut bodies);
            }
        }

        // Joints, parents before children.
        let mut multibody = None;
        for (j, b) in model.bodies().iter().enumerate() {
            let (locked, axis_id) = match b.joint.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX)
                }
                JointKind::Prismatic => (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX),
            };
            let r = x_to(&b.joint.axis);
            let frame2 = Isometry3::from_parts(Translation3::identity(), r);
            let frame1 = transform_to_iso(&b.joint.placement) * frame2;
            let mut builder = GenericJointBuilder::new(locked)
                .local_frame1(iso_to_pose(&frame1))
                .local_frame2(iso_to_pose(&frame2))
                .contacts_enabled(false);
            let l = &b.joint.limits;
            if config.joint_stops == JointStops::Urdf && b.joint.kind != JointKind::Continuous {
                builder = builder.limits(axis_id, [l.lower, l.upper]);
            }
            let parent = match b.parent {
                Some(p) => handles[p],
                None => base,
            };
            if multibodies
                .insert(parent, handles[j], builder.build(), true)
                .is_none()
            {
                return Err(PlantError::UnsupportedJoint {
                    joint: b.joint.name.clone(),
                    reason: "rapier refused the multibody joint (not a tree)",
                });
            }
            multibody = multibodies.rigid_body_link(handles[j]).map(|l| l.multibody);
        }
        let multibody = multibody.ok_or_else(|| PlantError::UnsupportedJoint {
            joint: String::new(),
            reason: "the model has no moving joint",
        })?;

        // Fix the root, then read the slots (link ids and velocity indices).
        let mb = multibodies
            .get_multibody_mut(multibody)
            .ok_or(PlantError::UnsupportedJoint {
                joint: String::new(),
                reason: "multibody lost while building",
            })?;
        mb.set_self_contacts_enabled(false);
        mb.forward_kinematics(&bodies, true);
        let mut slots = Vec::with_capacity(N);
        for (j, b) in model.bodies().iter().enumerate() {
            let link_id = multibodies
                .rigid_body_link(handles[j])
                .map(|l| l.id)
                .unwrap_or(usize::MAX);
            let parent = match b.parent {
                Some(p) => handles[p],
                None => base,
            };
            let prismatic = b.joint.kind == JointKind::Prismatic;
            slots.push((link_id, parent, prismatic, b.joint.axis));
        }
        let mb = multibodies
            .get_multibody_mut(multibody)
            .ok_or(PlantError::UnsupportedJoint {
                joint: String::new(),
                reason: "multibody lost while building",
            })?;
        if mb.ndofs() != N {
            return Err(PlantError::DofMismatch {
                robot: model.name().to_owned(),
                expected: N,
                found: mb.ndofs(),
            });
        }
        let mut joints = [JointSlot {
            body: base,
            parent: base,
            link: 0,
            dof: 0,
            coord: 3,
            axis: Vector3::x(),
            prismatic: false,
        }; N];
        let mut q_disp = vec![0.0; N];
        for (j, (link_id, parent, prismatic, axis)) in slots.into_iter().enumerate() {
            let link = mb.link(link_id).ok_or(PlantError::UnsupportedJoint {
                joint: model.bodies()[j].joint.name.clone(),
                reason: "its link is missing from the multibody",
            })?;
            joints[j] = JointSlot {
                body: handles[j],
                parent,
                link: link_id,
                dof: link.assembly_id(),
                coord: if prismatic { 0 } else { 3 },
                axis,
                prismatic,
            };
            q_disp[joints[j].dof] = q0[j];
        }
        for (j, s) in joints.iter().enumerate() {
            mb.damping_mut()[s.dof] = config.damping[j];
            mb.frictions_mut()[s.dof] = config.friction[j];
            mb.armature_mut()[s.dof] = model.armature()[j];
        }
        // Initial state: displace from q = 0, then the velocities.
        mb.apply_displacements(&q_disp);
        mb.forward_kinematics(&bodies, true);
        mb.update_rigid_bodies(&mut bodies, true);
        {
            let mut v = mb.generalized_velocity_mut();
            for (j, s) in joints.iter().enumerate() {
                v[s.dof] = v0[j];
            }
        }

        let params = IntegrationParameters {
            dt: config.period,
            num_solver_iterations: config.substeps,
            ..IntegrationParameters::default()
        };
        let gravity = model.gravity();
        let effort = SVector::<Real, N>::from_fn(|j, _| model.bodies()[j].joint.limits.effort);
        let mut plant = Self {
            config,
            gravity,
            params,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibodies,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            multibody,
            base,
            joints,
            effort,
            tau_command: SVector::zeros(),
            steps: 0,
            last: JointMeasurement {
                time: 0.0,
                q: SVector::zeros(),
                v: SVector::zeros(),
                tau: SVector::zeros(),
            },
            fault: false,
            scene: Scene::default(),
        };
        // A zero-length step applies the set-up to rapier's derived state (mass properties from
        // the additional mass, world centres of mass, broad phase) without moving anything, so the
        // first real step starts from consistent data.
        plant.params.dt = 0.0;
        plant.physics_step();
        plant.params.dt = plant.config.period;
        if let Some((q, v)) = plant.read_joints() {
            plant.last.q = q;
            plant.last.v = v;
        }
        Ok(plant)
    }

    /// The configuration the plant was built with.
    pub fn config(&self) -> &RapierConfig<N> {
        &self.config
    }

    /// Number of steps taken since construction.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The effort limits used for clamping [N·m or N] (the URDF `<limit effort>`).
    pub fn effort_limits(&self) -> &SVector<Real, N> {
        &self.effort
    }

    /// Pose of the rigid body moved by joint `j` (= the model's body `j` frame) in the base frame,
    /// at the current step, or `None` for an index ≥ N.
    pub fn body_pose(&self, j: usize) -> Option<Isometry3<Real>> {
        let s = self.joints.get(j)?;
        self.bodies.get(s.body).map(|rb| pose_to_iso(rb.position()))
    }

    /// Joint positions and velocities read from the multibody (`None` when not finite).
    fn read_joints(&self) -> Option<(SVector<Real, N>, SVector<Real, N>)> {
        let mb = self.multibodies.get_multibody(self.multibody)?;
        let vel = mb.generalized_velocity();
        let mut q = SVector::<Real, N>::zeros();
        let mut v = SVector::<Real, N>::zeros();
        for (j, s) in self.joints.iter().enumerate() {
            q[j] = mb.link(s.link)?.joint().coords()[s.coord];
            v[j] = vel[s.dof];
        }
        (q.iter().all(|x| x.is_finite()) && v.iter().all(|x| x.is_finite())).then_some((q, v))
    }

    /// Applies the accepted command as equal and opposite link torques (forces for prismatic
    /// joints) about / along the world-frame joint axes.
    fn apply_command(&mut self) {
        for (j, s) in self.joints.iter().enumerate() {
            let Some(child) = self.bodies.get(s.body) else {
                continue;
            };
            let axis = child.rotation() * vec_to_glam(&s.axis);
            let w = axis * self.tau_command[j];
            // A prismatic joint's reaction acts at the same point as its action (the child's
            // centre of mass), so the pair has no moment about the ancestors' axes.
            let at = child.center_of_mass();
            if let Some(rb) = self.bodies.get_mut(s.body) {
                if s.prismatic {
                    rb.add_force(w, true);
                } else {
                    rb.add_torque(w, true);
                }
            }
            if s.parent != self.base
                && let Some(rb) = self.bodies.get_mut(s.parent)
            {
                if s.prismatic {
                    rb.add_force_at_point(-w, at, true);
                } else {
                    rb.add_torque(-w, true);
                }
            }
        }
    }

    fn clear_command(&mut self) {
        for s in &self.joints {
            if let Some(rb) = self.bodies.get_mut(s.body) {
                rb.reset_torques(false);
                rb.reset_forces(false);
            }
        }
    }

    pub(super) fn physics_step(&mut self) {
        self.pipeline.step(
            vec_to_glam(&self.gravity),
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibodies,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }

    /// World-frame linear velocity of the centre of mass of body `j` [m/s] (diagnostics).
    pub fn body_com_velocity(&self, j: usize) -> Option<Vector3<Real>> {
        let s = self.joints.get(j)?;
        self.bodies.get(s.body).map(|rb| vec_from_glam(rb.linvel()))
    }

    pub(super) fn collider_handles_of_robot(&self) -> impl Iterator<Item = ColliderHandle> + '_ {
        std::iter::once(self.base)
            .chain(self.joints.iter().map(|s| s.body))
            .filter_map(|h| self.bodies.get(h))
            .flat_map(|rb| rb.colliders().iter().copied())
    }

    pub(super) fn collider(&self, h: ColliderHandle) -> Option<&Collider> {
        self.colliders.get(h)
    }

    pub(super) fn narrow_phase(&self) -> &NarrowPhase {
        &self.narrow_phase
    }

    pub(super) fn remove_body(&mut self, h: RigidBodyHandle) {
        let _ = self.bodies.remove(
            h,
            &mut self.islands,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibodies,
            &mut self.soft_bodies,
            true,
        );
    }
}

impl<const N: usize> Plant<N> for RapierPlant<N> {
    fn period(&self) -> Real {
        self.config.period
    }

    fn measurement(&self) -> JointMeasurement<N> {
        self.last
    }

    fn command(&mut self, tau: &SVector<Real, N>) -> CommandStatus {
        let mut out = self.tau_command;
        let status = clamp_command(tau, &self.effort, &mut out);
        if !matches!(status, CommandStatus::NonFinite { .. }) {
            self.tau_command = out;
        }
        status
    }

    fn step(&mut self) -> StepStatus {
        if self.fault {
            return StepStatus::Fault;
        }
        self.scene_before_step();
        self.apply_command();
        self.physics_step();
        self.clear_command();
        self.steps += 1;
        match self.read_joints() {
            Some((q, v)) => {
                self.last = JointMeasurement {
                    time: self.steps as Real * self.config.period,
                    q,
                    v,
                    tau: self.tau_command,
                };
                StepStatus::Ok
            }
            None => {
                self.fault = true;
                StepStatus::Fault
            }
        }
    }
}
