//! Building a [`Model`] from a URDF document (parsed with urdf-rs), with validation.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use super::error::LoadError;
use super::spatial::{Inertia, Transform, rpy_to_matrix};
use super::tree::{
    Body, CollisionShape, Frame, FrameId, FrameKind, Geometry, Joint, JointKind, JointLimits,
    JointShape, Link, LinkInertial, Model, STANDARD_GRAVITY,
};
use crate::math::Real;

impl Model {
    /// Loads a URDF file. See [`Model::from_urdf_str`] for what is accepted.
    pub fn from_urdf(path: impl AsRef<Path>) -> Result<Model, LoadError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
            path: path.to_owned(),
            source,
        })?;
        Model::from_urdf_str(&text)
    }

    /// Builds a model from URDF text.
    ///
    /// Accepted: one tree of links; joints `revolute`, `continuous`, `prismatic`, `fixed`; link
    /// inertials with mass > 0 and a positive-definite inertia, or no inertial (massless link).
    /// Every other input gives a [`LoadError`] naming the element; no input panics.
    pub fn from_urdf_str(text: &str) -> Result<Model, LoadError> {
        let robot = parse(text)?;
        build(&robot)
    }
}

fn parse(text: &str) -> Result<urdf_rs::Robot, LoadError> {
    // urdf-rs should never panic, but it is third-party code fed with arbitrary text: a panic is
    // turned into an error instead of tearing down the caller.
    match std::panic::catch_unwind(|| urdf_rs::read_from_string(text)) {
        Ok(Ok(robot)) => Ok(robot),
        Ok(Err(source)) => Err(LoadError::Xml { source }),
        Err(payload) => {
            let reason = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "parser panic".to_owned());
            Err(LoadError::ParserPanic { reason })
        }
    }
}

fn finite3(
    v: &[Real; 3],
    element: impl Fn() -> String,
    field: &'static str,
) -> Result<Vector3<Real>, LoadError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(LoadError::NonFinite {
            element: element(),
            field,
        })
    }
}

fn pose(p: &urdf_rs::Pose, element: impl Fn() -> String) -> Result<Transform, LoadError> {
    let xyz = finite3(&p.xyz.0, &element, "origin xyz")?;
    let rpy = finite3(&p.rpy.0, &element, "origin rpy")?;
    Ok(Transform::new(rpy_to_matrix(rpy.x, rpy.y, rpy.z), xyz))
}

fn inertial(link: &urdf_rs::Link) -> Result<Option<LinkInertial>, LoadError> {
    let name = || format!("link `{}` <inertial>", link.name);
    let i = &link.inertial;
    let m = i.mass.value;
    let t = &i.inertia;
    let raw = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    if !m.is_finite() {
        return Err(LoadError::InvalidMass {
            link: link.name.clone(),
            mass: m,
        });
    }
    if raw.iter().any(|x| !x.is_finite()) {
        return Err(LoadError::NonFinite {
            element: name(),
            field: "inertia",
        });
    }
    let frame = pose(&i.origin, name)?;
    if m == 0.0 && raw.iter().all(|x| *x == 0.0) {
        // No <inertial> (urdf-rs fills zeros) or an explicitly massless link.
        return Ok(None);
    }
    if m <= 0.0 {
        return Err(LoadError::InvalidMass {
            link: link.name.clone(),
            mass: m,
        });
    }
    let local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let eig = local.symmetric_eigenvalues();
    let min = eig.iter().cloned().fold(Real::INFINITY, Real::min);
    if min <= 0.0 {
        return Err(LoadError::InvalidInertia {
            link: link.name.clone(),
            reason: format!("smallest principal moment {min:e} kg·m² ≤ 0"),
        });
    }
    let r = frame.rotation;
    Ok(Some(LinkInertial {
        mass: m,
        com: frame.translation,
        inertia: r * local * r.transpose(),
    }))
}

fn geometry(link: &str, g: &urdf_rs::Geometry) -> Result<Geometry, LoadError> {
    let bad = |reason: String| LoadError::InvalidGeometry {
        link: link.to_owned(),
        reason,
    };
    let positive = |x: Real| x.is_finite() && x > 0.0;
    Ok(match g {
        urdf_rs::Geometry::Sphere { radius } => {
            if !positive(*radius) {
                return Err(bad(format!("sphere radius {radius}")));
            }
            Geometry::Sphere { radius: *radius }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            if !positive(*radius) || !positive(*length) {
                return Err(bad(format!("cylinder radius {radius}, length {length}")));
            }
            Geometry::Cylinder {
                radius: *radius,
                length: *length,
            }
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            if !(positive(*radius) && length.is_finite() && *length >= 0.0) {
                return Err(bad(format!("capsule radius {radius}, length {length}")));
            }
            Geometry::Capsule {
                radius: *radius,
                length: *length,
            }
        }
        urdf_rs::Geometry::Box { size } => {
            if !size.0.iter().all(|x| positive(*x)) {
                return Err(bad(format!("box size {:?}", size.0)));
            }
            Geometry::Box {
                size: Vector3::new(size.0[0], size.0[1], size.0[2]),
            }
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let s = scale.as_ref().map(|s| s.0).unwrap_or([1.0; 3]);
            if !s.iter().all(|x| x.is_finite()) {
                return Err(bad(format!("mesh scale {s:?}")));
            }
            Geometry::Mesh {
                filename: filename.clone(),
                scale: Vector3::new(s[0], s[1], s[2]),
            }
        }
    })
}

/// Where a link sits: on which body (None = base) and where in its frame.
#[derive(Clone, Copy)]
struct Attach {
    body: Option<usize>,
    placement: Transform,
}

fn joint_kind(j: &urdf_rs::Joint) -> Result<Option<JointKind>, LoadError> {
    use urdf_rs::JointType as T;
    match j.joint_type {
        T::Revolute => Ok(Some(JointKind::Revolute)),
        T::Continuous => Ok(Some(JointKind::Continuous)),
        T::Prismatic => Ok(Some(JointKind::Prismatic)),
        T::Fixed => Ok(None),
        ref other => Err(LoadError::UnsupportedJoint {
            joint: j.name.clone(),
            kind: format!("{other:?}").to_lowercase(),
        }),
    }
}

fn limits(j: &urdf_rs::Joint, kind: JointKind) -> Result<JointLimits, LoadError> {
    let l = &j.limit;
    let bad = |reason: String| LoadError::InvalidLimits {
        joint: j.name.clone(),
        reason,
    };
    if l.lower.is_nan() || l.upper.is_nan() || l.velocity.is_nan() || l.effort.is_nan() {
        return Err(bad("NaN value".to_owned()));
    }
    if l.velocity < 0.0 || l.effort < 0.0 {
        return Err(bad(format!(
            "negative velocity {} or effort {}",
            l.velocity, l.effort
        )));
    }
    let (lower, upper) = match kind {
        JointKind::Continuous => (Real::NEG_INFINITY, Real::INFINITY),
        _ => {
            if l.lower > l.upper {
                return Err(bad(format!("lower {} > upper {}", l.lower, l.upper)));
            }
            (l.lower, l.upper)
        }
    };
    Ok(JointLimits {
        lower,
        upper,
        velocity: l.velocity,
        effort: l.effort,
    })
}

fn build(robot: &urdf_rs::Robot) -> Result<Model, LoadError> {
    if robot.links.is_empty() {
        return Err(LoadError::NoLinks);
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(LoadError::DuplicateLink {
                name: l.name.clone(),
            });
        }
    }
    let mut joint_names: HashMap<&str, ()> = HashMap::new();
    // parent_joint[link] = joint index; children[link] = joint indices in file order.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut joint_ends: Vec<(usize, usize)> = Vec::with_capacity(robot.joints.len());
    for (ji, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(LoadError::DuplicateJoint {
                name: j.name.clone(),
            });
        }
        let find = |role: &'static str, link: &str| {
            link_index
                .get(link)
                .copied()
                .ok_or_else(|| LoadError::UnknownLink {
                    joint: j.name.clone(),
                    role,
                    link: link.to_owned(),
                })
        };
        let p = find("parent", &j.parent.link)?;
        let c = find("child", &j.child.link)?;
        if p == c {
            return Err(LoadError::Loop {
                link: j.child.link.clone(),
                reason: format!("joint `{}` connects the link to itself", j.name),
            });
        }
        if let Some(other) = parent_joint[c] {
            return Err(LoadError::Loop {
                link: j.child.link.clone(),
                reason: format!(
                    "it is the child of both joints `{}` and `{}`",
                    robot.joints[other].name, j.name
                ),
            });
        }
        parent_joint[c] = Some(ji);
        children[p].push(ji);
        joint_ends.push((p, c));
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [] => {
            return Err(LoadError::Loop {
                link: robot.links[0].name.clone(),
                reason: "every link has a parent joint, so there is no root".to_owned(),
            });
        }
        [r] => *r,
        [a, b, ..] => {
            return Err(LoadError::MultipleRoots {
                first: robot.links[*a].name.clone(),
                second: robot.links[*b].name.clone(),
            });
        }
    };

    // Validate link contents first (independent of the tree).
    let mut inertials = Vec::with_capacity(robot.links.len());
    let mut collisions = Vec::with_capacity(robot.links.len());
    for l in &robot.links {
        inertials.push(inertial(l)?);
        let mut shapes = Vec::with_capacity(l.collision.len());
        for c in &l.collision {
            let origin = pose(&c.origin, || format!("link `{}` <collision>", l.name))?;
            shapes.push(CollisionShape {
                name: c.name.clone(),
                origin,
                geometry: geometry(&l.name, &c.geometry)?,
            });
        }
        collisions.push(shapes);
    }

    // Depth-first traversal from the root, children in file order (explicit stack: no recursion
    // depth limit on long chains).
    let mut attach: Vec<Option<Attach>> = vec![None; robot.links.len()];
    attach[root] = Some(Attach {
        body: None,
        placement: Transform::identity(),
    });
    let mut bodies: Vec<Body> = Vec::new();
    let mut joint_frames: Vec<Frame> = Vec::new();
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    while let Some(ji) = stack.pop() {
        let j = &robot.joints[ji];
        let (p, c) = joint_ends[ji];
        let Some(parent) = attach[p] else {
            return Err(LoadError::Loop {
                link: robot.links[p].name.clone(),
                reason: "unreachable parent".to_owned(),
            });
        };
        let origin = pose(&j.origin, || format!("joint `{}`", j.name))?;
        let placement = parent.placement.compose(&origin);
        match joint_kind(j)? {
            None => {
                attach[c] = Some(Attach {
                    body: parent.body,
                    placement,
                });
                joint_frames.push(Frame {
                    name: j.name.clone(),
                    kind: FrameKind::Joint,
                    body: parent.body,
                    placement,
                });
            }
            Some(kind) => {
                let raw = j.axis.xyz.0;
                let axis = finite3(&raw, || format!("joint `{}`", j.name), "axis xyz")?;
                let n = axis.norm();
                if n < 1e-12 {
                    return Err(LoadError::InvalidAxis {
                        joint: j.name.clone(),
                        axis: raw,
                        reason: "zero length",
                    });
                }
                let index = bodies.len();
                let joint = Joint {
                    name: j.name.clone(),
                    kind,
                    axis: axis / n,
                    placement,
                    limits: limits(j, kind)?,
                };
                let shape = JointShape::of(&joint);
                bodies.push(Body {
                    parent: parent.body,
                    joint,
                    link: robot.links[c].name.clone(),
                    inertia: Inertia::zero(),
                    shape,
                });
                attach[c] = Some(Attach {
                    body: Some(index),
                    placement: Transform::identity(),
                });
                joint_frames.push(Frame {
                    name: j.name.clone(),
                    kind: FrameKind::Joint,
                    body: Some(index),
                    placement: Transform::identity(),
                });
            }
        }
        stack.extend(children[c].iter().rev().copied());
    }

    let mut links = Vec::with_capacity(robot.links.len());
    let mut frames = Vec::with_capacity(robot.links.len() + joint_frames.len());
    for (li, l) in robot.links.iter().enumerate() {
        let Some(at) = attach[li] else {
            return Err(LoadError::Loop {
                link: l.name.clone(),
                reason: "the link is on a cycle of joints not connected to the root".to_owned(),
            });
        };
        if let (Some(b), Some(inr)) = (at.body, inertials[li]) {
            let y = at
                .placement
                .act_inertia(&Inertia::from_com(inr.mass, inr.com, inr.inertia));
            bodies[b].inertia = bodies[b].inertia.add(&y);
        }
        frames.push(Frame {
            name: l.name.clone(),
            kind: FrameKind::Link,
            body: at.body,
            placement: at.placement,
        });
        links.push(Link {
            name: l.name.clone(),
            frame: FrameId(li),
            inertial: inertials[li],
            collisions: std::mem::take(&mut collisions[li]),
        });
    }
    frames.extend(joint_frames);
    let nv = bodies.len();
    Ok(Model {
        name: robot.name.clone(),
        bodies,
        frames,
        links,
        gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        armature: vec![0.0; nv],
        last_link: FrameId(robot.links.len() - 1),
    })
}
