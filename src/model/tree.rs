//! The immutable kinematic tree: bodies (one per moving joint), joints, frames, links with their
//! URDF inertials and collision geometry.

use nalgebra::{Matrix3, Vector3};

use super::error::LoadError;
use super::spatial::{Inertia, Transform};
use crate::math::Real;

/// Standard gravity used by default, pointing along −z of the base frame [m/s²].
pub const STANDARD_GRAVITY: Real = 9.81;

/// Index of a frame in [`Model::frames`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameId(pub usize);

/// The type of a moving joint (one degree of freedom each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis` [rad], with position limits.
    Revolute,
    /// Rotation about `axis` [rad] without position limits (URDF `continuous`). Unlike
    /// Pinocchio (which stores cos/sin, nq = 2), the configuration is the angle itself.
    Continuous,
    /// Translation along `axis` [m].
    Prismatic,
}

/// Limits of one joint, from the URDF `<limit>` element (SI units: rad or m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit [rad or m] (−∞ for continuous joints).
    pub lower: Real,
    /// Upper position limit [rad or m] (+∞ for continuous joints).
    pub upper: Real,
    /// Velocity limit, symmetric [rad/s or m/s].
    pub velocity: Real,
    /// Effort limit, symmetric [N·m or N].
    pub effort: Real,
}

/// A moving joint (one degree of freedom).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint frame (which is the child body frame).
    pub axis: Vector3<Real>,
    /// Placement of the joint frame in the parent body frame at q = 0 (fixed joints above it merged).
    pub placement: Transform,
    /// Position, velocity and effort limits.
    pub limits: JointLimits,
}

/// A rigid body of the tree: the links rigidly attached to the child side of one moving joint,
/// merged. Body `i` is moved by joint `i` and its velocity index is `i` (nq = nv = number of bodies).
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Parent body index, `None` when the parent is the fixed base (the URDF root link).
    /// Bodies are in topological order: `parent < index`.
    pub parent: Option<usize>,
    /// The joint that moves this body.
    pub joint: Joint,
    /// The URDF link at the joint frame (the joint's child link).
    pub link: String,
    /// Spatial inertia of all links merged into this body, expressed in the body (joint) frame.
    pub inertia: Inertia,
    /// Structure the hot loops exploit (axis along a frame axis, unrotated joint placement).
    pub(crate) shape: JointShape,
}

/// The joint axis when it is ± a coordinate axis (then the joint rotation is a plane rotation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AxisShape {
    /// ± x, with the sign.
    X(bool),
    /// ± y.
    Y(bool),
    /// ± z.
    Z(bool),
    /// Any other unit axis.
    General,
}

/// Structure of the parent → body rotation `R(q)` of a joint, whatever `q`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RotationShape {
    /// A rotation about the parent's x axis (`R` acts in the y–z plane only).
    AboutX,
    /// About y (acts in the z–x plane).
    AboutY,
    /// About z (acts in the x–y plane); also used for the identity (prismatic, unrotated).
    AboutZ,
    /// Any rotation.
    General,
}

/// Precomputed structure of a joint, used to skip multiplications in the hot loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct JointShape {
    pub(crate) axis: AxisShape,
    /// The joint placement's rotation is exactly the identity.
    pub(crate) unrotated: bool,
    /// Structure of the parent → body rotation (from `axis`, `unrotated` and the joint kind).
    pub(crate) rotation: RotationShape,
}

impl JointShape {
    pub(crate) fn of(joint: &Joint) -> JointShape {
        let a = joint.axis;
        let axis = if a.y == 0.0 && a.z == 0.0 && a.x.abs() == 1.0 {
            AxisShape::X(a.x > 0.0)
        } else if a.x == 0.0 && a.z == 0.0 && a.y.abs() == 1.0 {
            AxisShape::Y(a.y > 0.0)
        } else if a.x == 0.0 && a.y == 0.0 && a.z.abs() == 1.0 {
            AxisShape::Z(a.z > 0.0)
        } else {
            AxisShape::General
        };
        let unrotated = joint.placement.rotation == Matrix3::identity();
        let rotation = match (joint.kind, unrotated, axis) {
            (_, false, _)
            | (JointKind::Revolute | JointKind::Continuous, _, AxisShape::General) => {
                RotationShape::General
            }
            (JointKind::Prismatic, true, _) => RotationShape::AboutZ,
            (_, true, AxisShape::X(_)) => RotationShape::AboutX,
            (_, true, AxisShape::Y(_)) => RotationShape::AboutY,
            (_, true, AxisShape::Z(_)) => RotationShape::AboutZ,
        };
        JointShape {
            axis,
            unrotated,
            rotation,
        }
    }
}

/// What a frame stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link's frame.
    Link,
    /// A URDF joint's frame (moving or fixed); for a moving joint it coincides with its body.
    Joint,
}

/// A named frame rigidly attached to a body (or to the fixed base).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Link or joint name.
    pub name: String,
    /// Link or joint.
    pub kind: FrameKind,
    /// Body the frame is attached to; `None` for the fixed base.
    pub body: Option<usize>,
    /// Placement of the frame in its body's frame (in the base frame when `body` is `None`).
    pub placement: Transform,
}

/// A link's inertial as written in the URDF, expressed in the **link** frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertial {
    /// Mass [kg].
    pub mass: Real,
    /// Centre of mass in the link frame [m].
    pub com: Vector3<Real>,
    /// Rotational inertia about the CoM, axes of the link frame [kg·m²] (the URDF `<inertial>`
    /// `rpy` is applied).
    pub inertia: Matrix3<Real>,
}

/// A collision primitive, in a plain form (the `limits` module turns it into parry shapes).
/// Cylinders and capsules have their axis along the local z of their origin frame, centred at it.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Sphere of this radius [m].
    Sphere {
        /// Radius [m].
        radius: Real,
    },
    /// Cylinder along local z.
    Cylinder {
        /// Radius [m].
        radius: Real,
        /// Total length [m].
        length: Real,
    },
    /// Capsule along local z: a cylinder of `length` with hemispherical caps (total length
    /// `length + 2·radius`, as in URDF 1.2 / urdf-rs).
    Capsule {
        /// Radius [m].
        radius: Real,
        /// Length of the cylindrical part [m].
        length: Real,
    },
    /// Box with these full side lengths [m].
    Box {
        /// Side lengths along local x, y, z [m].
        size: Vector3<Real>,
    },
    /// A mesh file (not turned into a primitive; kept so the caller can decide).
    Mesh {
        /// File name as written in the URDF.
        filename: String,
        /// Scale along x, y, z.
        scale: Vector3<Real>,
    },
}

/// One `<collision>` element of a link.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionShape {
    /// Optional name.
    pub name: Option<String>,
    /// Placement of the shape in the link frame.
    pub origin: Transform,
    /// The primitive.
    pub geometry: Geometry,
}

/// A URDF link with what the other modules need from it.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Link name.
    pub name: String,
    /// The link's frame (its body and placement in it).
    pub frame: FrameId,
    /// Inertial, `None` for a massless link (no `<inertial>`, or mass 0 with zero inertia).
    pub inertial: Option<LinkInertial>,
    /// Collision primitives.
    pub collisions: Vec<CollisionShape>,
}

/// An immutable rigid-body tree built from a URDF ([`Model::from_urdf`]).
///
/// * `nq = nv = `[`Model::nv`]: one coordinate per moving joint, in depth-first order from the root
///   (children in the order their joints appear in the file); body `i`, joint `i` and velocity
///   index `i` are the same thing.
/// * The base frame is the URDF root link's frame; it is fixed ("world" in the algorithms).
/// * Fixed joints are merged: their child links' inertias are added to the parent body and they
///   become frames.
/// * Gravity defaults to `(0, 0, −9.81)` m/s² in the base frame ([`Model::set_gravity`]).
/// * Armature (rotor inertia reflected to the joint, [kg·m²] or [kg]) defaults to zero per joint
///   ([`Model::set_armature`]); it is added to the diagonal of M (CRBA), to τ = … + armature·q̈
///   (RNEA) and to the joint pivots of ABA, so all algorithms stay consistent.
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) bodies: Vec<Body>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) links: Vec<Link>,
    pub(crate) gravity: Vector3<Real>,
    pub(crate) armature: Vec<Real>,
    pub(crate) last_link: FrameId,
}

impl Model {
    /// Robot name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of degrees of freedom (= nq = number of moving joints = number of bodies).
    #[inline]
    pub fn nv(&self) -> usize {
        self.bodies.len()
    }

    /// Whether the tree is one serial chain (`parent(i) = i − 1`, body 0 on the base).
    #[inline]
    pub(crate) fn is_chain(&self) -> bool {
        self.bodies
            .iter()
            .enumerate()
            .all(|(i, b)| b.parent == i.checked_sub(1))
    }

    /// The bodies in topological order.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// All frames (links, then joints, in load order).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// All URDF links in file order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// A frame by id. Panics only on an id not obtained from this model.
    pub fn frame(&self, id: FrameId) -> &Frame {
        &self.frames[id.0]
    }

    /// Moving-joint names, in coordinate order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.bodies.iter().map(|b| b.joint.name.as_str()).collect()
    }

    /// Joint limits in coordinate order.
    pub fn joint_limits(&self) -> Vec<JointLimits> {
        self.bodies.iter().map(|b| b.joint.limits).collect()
    }

    /// Coordinate index of the moving joint `name`.
    pub fn joint_index(&self, name: &str) -> Result<usize, LoadError> {
        self.bodies
            .iter()
            .position(|b| b.joint.name == name)
            .ok_or_else(|| LoadError::UnknownJoint {
                name: name.to_owned(),
            })
    }

    /// The frame named `name`: a link frame if a link has this name, otherwise a joint frame.
    pub fn frame_id(&self, name: &str) -> Result<FrameId, LoadError> {
        let find = |kind| {
            self.frames
                .iter()
                .position(|f| f.kind == kind && f.name == name)
        };
        find(FrameKind::Link)
            .or_else(|| find(FrameKind::Joint))
            .map(FrameId)
            .ok_or_else(|| LoadError::UnknownFrame {
                name: name.to_owned(),
            })
    }

    /// The frame of the last `<link>` in the URDF file (the CLI's default frame).
    pub fn last_link_frame(&self) -> FrameId {
        self.last_link
    }

    /// Gravity in the base frame [m/s²].
    pub fn gravity(&self) -> Vector3<Real> {
        self.gravity
    }

    /// Sets gravity in the base frame [m/s²] (set-up time).
    pub fn set_gravity(&mut self, gravity: Vector3<Real>) {
        self.gravity = gravity;
    }

    /// Per-joint armature in coordinate order [kg·m² or kg].
    pub fn armature(&self) -> &[Real] {
        &self.armature
    }

    /// Sets the per-joint armature (rotor inertia reflected through the gear, added to the
    /// diagonal of M) [kg·m² for revolute, kg for prismatic]; each value finite and ≥ 0.
    pub fn set_armature(&mut self, armature: &[Real]) -> Result<(), LoadError> {
        if armature.len() != self.nv() {
            return Err(LoadError::InvalidParameter {
                parameter: "armature",
                reason: format!(
                    "{} values given, the model has {} joints",
                    armature.len(),
                    self.nv()
                ),
            });
        }
        if let Some((i, a)) = armature
            .iter()
            .enumerate()
            .find(|(_, a)| !(a.is_finite() && **a >= 0.0))
        {
            return Err(LoadError::InvalidParameter {
                parameter: "armature",
                reason: format!(
                    "joint `{}`: {a} is not a finite value ≥ 0",
                    self.bodies[i].joint.name
                ),
            });
        }
        self.armature.copy_from_slice(armature);
        Ok(())
    }

    /// Total mass of the moving bodies [kg] (links on the fixed base excluded).
    pub fn moving_mass(&self) -> Real {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }
}
