//! Errors of the model module: [`LoadError`] at set-up (URDF problems, unknown names),
//! [`DynamicsError`] (a small `Copy` enum) from the per-cycle algorithms.

use std::path::PathBuf;

use thiserror::Error;

use crate::math::Real;

/// Why a robot model could not be built from a URDF, or a name could not be resolved.
///
/// Every variant names the URDF element (link, joint, frame) and the reason.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The URDF file could not be read.
    #[error("cannot read URDF file `{path}`")]
    Io {
        /// The path given.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not well-formed URDF XML (urdf-rs could not parse it).
    #[error("malformed URDF XML: {source}")]
    Xml {
        /// The parser's error.
        #[source]
        source: urdf_rs::UrdfError,
    },
    /// The XML parser panicked on this input (caught; reported as malformed XML).
    #[error("malformed URDF XML: the parser rejected the document ({reason})")]
    ParserPanic {
        /// The panic message, when it was a string.
        reason: String,
    },
    /// The robot has no `<link>`.
    #[error("the URDF has no <link> element")]
    NoLinks,
    /// Two `<link>` elements share a name.
    #[error("link `{name}` is defined twice")]
    DuplicateLink {
        /// The repeated name.
        name: String,
    },
    /// Two `<joint>` elements share a name.
    #[error("joint `{name}` is defined twice")]
    DuplicateJoint {
        /// The repeated name.
        name: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("joint `{joint}`: {role} link `{link}` does not exist")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The missing link name.
        link: String,
    },
    /// The joints do not form a tree (a link with two parents, or a cycle).
    #[error("kinematic loop at link `{link}`: {reason}")]
    Loop {
        /// A link on the loop.
        link: String,
        /// What was found.
        reason: String,
    },
    /// More than one link has no parent joint (the robot is not one connected tree).
    #[error("links `{first}` and `{second}` both have no parent joint: the URDF is not one tree")]
    MultipleRoots {
        /// The first root link.
        first: String,
        /// Another root link.
        second: String,
    },
    /// A joint type the model does not support (floating, planar, spherical).
    #[error(
        "joint `{joint}`: unsupported joint type `{kind}` (supported: revolute, continuous, prismatic, fixed)"
    )]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// The URDF type.
        kind: String,
    },
    /// A joint's axis is zero or not finite.
    #[error("joint `{joint}`: invalid axis {axis:?} ({reason})")]
    InvalidAxis {
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [Real; 3],
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A joint's `<limit>` is inconsistent.
    #[error("joint `{joint}`: invalid <limit>: {reason}")]
    InvalidLimits {
        /// The joint.
        joint: String,
        /// Why.
        reason: String,
    },
    /// A link's mass is negative, not finite, or zero while it has a non-zero inertia.
    #[error("link `{link}`: non-positive or invalid mass {mass} kg")]
    InvalidMass {
        /// The link.
        link: String,
        /// The mass as written [kg].
        mass: Real,
    },
    /// A link's inertia tensor is not symmetric positive definite (or not finite).
    #[error("link `{link}`: inertia is not positive definite ({reason})")]
    InvalidInertia {
        /// The link.
        link: String,
        /// Why (e.g. the smallest eigenvalue).
        reason: String,
    },
    /// A number in an element is NaN or infinite where a finite value is required.
    #[error("{element}: non-finite value in `{field}`")]
    NonFinite {
        /// The element (e.g. `joint \`a1\``).
        element: String,
        /// The attribute.
        field: &'static str,
    },
    /// A collision geometry has non-positive or non-finite dimensions.
    #[error("link `{link}`: invalid collision geometry ({reason})")]
    InvalidGeometry {
        /// The link.
        link: String,
        /// Why.
        reason: String,
    },
    /// No frame (link or joint) has this name.
    #[error("frame `{name}` does not exist in the model")]
    UnknownFrame {
        /// The name asked for.
        name: String,
    },
    /// No moving joint has this name.
    #[error("joint `{name}` does not exist in the model (or is fixed)")]
    UnknownJoint {
        /// The name asked for.
        name: String,
    },
    /// A per-joint parameter vector (armature) has the wrong length or an invalid value.
    #[error("invalid {parameter}: {reason}")]
    InvalidParameter {
        /// The parameter.
        parameter: &'static str,
        /// Why.
        reason: String,
    },
}

/// A per-cycle failure of a dynamics algorithm. `Copy`, allocation-free.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum DynamicsError {
    /// An input vector has the wrong length.
    #[error("argument `{argument}` has length {got}, expected {expected}")]
    DimensionMismatch {
        /// Argument name (`"q"`, `"v"`, `"a"`, `"tau"`, …).
        argument: &'static str,
        /// Expected length (the model's `nv`, or 6).
        expected: usize,
        /// Length passed.
        got: usize,
    },
    /// The mass matrix (or an articulated-body pivot) is not positive definite at this joint
    /// index: the configuration is degenerate (e.g. massless moving bodies, zero armature).
    #[error("mass matrix not positive definite (pivot at joint index {joint})")]
    NotPositiveDefinite {
        /// Joint index where the pivot was ≤ 0.
        joint: usize,
    },
}
