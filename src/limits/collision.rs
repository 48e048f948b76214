//! Collision geometry on parry shapes: the robot's URDF collision primitives, scene obstacles,
//! and the per-cycle nearest-pair query that the controller turns into velocity dampers.
//!
//! ```text
//! CollisionModel::new(&model, &config)          // shapes in body frames, pair list (set-up)
//! every cycle: CollisionModel::update(&model, &data, &mut proximities)   // after FK
//!   → the ≤ K nearest pairs closer than the influence distance, nearest first
//! ```
//!
//! Pairs: every robot shape against every obstacle, and robot shapes of *non-adjacent* bodies
//! against each other (adjacent = same body, or parent and child body; the fixed base counts as
//! the parent of the root bodies), minus the pairs of [`CollisionConfig::excluded_link_pairs`].
//! A bounding-sphere test rejects far pairs before the exact parry `contact` query.

use nalgebra::{Isometry3, Vector3};
use parry3d_f64::math::{Matrix as PMat3, Pose, Rotation, Vector as PVec3};
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;
use thiserror::Error;

use crate::math::Real;
use crate::model::{Data, Geometry, Model, Transform};

/// A static obstacle of the scene, in the robot base frame.
#[derive(Clone, Debug)]
pub struct Obstacle {
    /// Name used in reports.
    pub name: String,
    /// The parry shape, in its own frame.
    pub shape: SharedShape,
    /// Pose of the shape's frame in the base frame [m, rotation].
    pub pose: Isometry3<Real>,
}

impl Obstacle {
    /// A sphere of `radius` [m] centred at `center` (base frame) [m].
    pub fn ball(name: &str, center: Vector3<Real>, radius: Real) -> Self {
        Self {
            name: name.to_owned(),
            shape: SharedShape::ball(radius),
            pose: Isometry3::translation(center.x, center.y, center.z),
        }
    }

    /// A box of full side lengths `size` [m] at `pose` (base frame).
    pub fn cuboid(name: &str, pose: Isometry3<Real>, size: Vector3<Real>) -> Self {
        Self {
            name: name.to_owned(),
            shape: SharedShape::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z),
            pose,
        }
    }
}

/// Which robot-robot pairs are checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SelfCollision {
    /// No robot-robot pairs.
    Off,
    /// Shapes of non-adjacent bodies (see the module docs).
    NonAdjacent,
}

/// Collision avoidance parameters. The velocity damper on a pair at distance d is
/// `ḋ ≥ −ξ (d − d_s) / (d_i − d_s)` when `d < d_i` (see the controller docs for its q̈ form).
#[derive(Clone, Debug)]
pub struct CollisionConfig {
    /// Scene obstacles (base frame). Default none.
    pub obstacles: Vec<Obstacle>,
    /// Robot-robot pairs. Default [`SelfCollision::NonAdjacent`].
    pub self_collision: SelfCollision,
    /// Link-name pairs never checked against each other (in either order). Default none.
    pub excluded_link_pairs: Vec<(String, String)>,
    /// Safety distance d_s the dampers keep [m]. Default 0.03.
    pub safety_distance: Real,
    /// Influence distance d_i where the dampers start acting [m] (> d_s). Default 0.15.
    pub influence_distance: Real,
    /// Damper gain ξ [m/s]: the approach speed allowed at d = d_i. Default 0.3.
    pub damping: Real,
    /// Horizon over which the damper's velocity bound must be met [s]. Default 0.01.
    pub horizon: Real,
    /// Number of constraint rows reserved in the QP (the nearest pairs get them). Default 6.
    pub max_constraints: usize,
}

impl Default for CollisionConfig {
    fn default() -> Self {
        Self {
            obstacles: Vec::new(),
            self_collision: SelfCollision::NonAdjacent,
            excluded_link_pairs: Vec::new(),
            safety_distance: 0.03,
            influence_distance: 0.15,
            damping: 0.3,
            horizon: 0.01,
            max_constraints: 6,
        }
    }
}

/// Why a collision model could not be built.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CollisionError {
    /// A URDF collision element uses a mesh (only primitives are supported).
    #[error(
        "link `{link}`: mesh collision geometry `{filename}` is not supported (use primitives)"
    )]
    MeshGeometry {
        /// The link.
        link: String,
        /// The mesh file.
        filename: String,
    },
    /// A distance parameter is out of range.
    #[error("{field} = {value}: {reason}")]
    InvalidParameter {
        /// The field.
        field: &'static str,
        /// The value.
        value: Real,
        /// The range.
        reason: &'static str,
    },
    /// An excluded pair names a link the model does not have.
    #[error("excluded_link_pairs: link `{link}` does not exist")]
    UnknownLink {
        /// The name.
        link: String,
    },
    /// An obstacle's pose is not finite.
    #[error("obstacle `{name}`: pose is not finite")]
    NonFiniteObstacle {
        /// The obstacle.
        name: String,
    },
}

/// The closest points of one pair, base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proximity {
    /// Signed distance [m] (negative when penetrating).
    pub distance: Real,
    /// Body carrying shape A (a robot shape), `None` for the fixed base.
    pub body_a: Option<usize>,
    /// Body carrying shape B, `None` for an obstacle or the fixed base.
    pub body_b: Option<usize>,
    /// Closest point on A [m].
    pub point_a: Vector3<Real>,
    /// Closest point on B [m].
    pub point_b: Vector3<Real>,
    /// Unit normal from A toward B: `d = normal · (point_b − point_a)`.
    pub normal: Vector3<Real>,
    /// Index of shape A in [`CollisionModel::robot_shapes`].
    pub shape_a: usize,
    /// What B is.
    pub other: PairOther,
}

impl Default for Proximity {
    fn default() -> Self {
        Self {
            distance: Real::INFINITY,
            body_a: None,
            body_b: None,
            point_a: Vector3::zeros(),
            point_b: Vector3::zeros(),
            normal: Vector3::z(),
            shape_a: 0,
            other: PairOther::Obstacle(0),
        }
    }
}

/// The second member of a pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairOther {
    /// An obstacle, by index in the configuration.
    Obstacle(usize),
    /// A robot shape, by index in [`CollisionModel::robot_shapes`].
    Robot(usize),
}

/// One robot collision primitive, attached to a body.
#[derive(Clone, Debug)]
pub struct RobotShape {
    /// URDF link name.
    pub link: String,
    /// Body the link belongs to, `None` for the fixed base.
    pub body: Option<usize>,
    /// Placement of the parry shape in the body frame (in the base frame when `body` is None).
    pub placement: Transform,
    /// The parry shape.
    pub shape: SharedShape,
    /// Bounding-sphere centre in the shape frame [m] and radius [m].
    bound_center: PVec3,
    bound_radius: Real,
}

/// Robot and scene shapes with the pair list; [`CollisionModel::update`] is the hot query.
#[derive(Clone, Debug)]
pub struct CollisionModel {
    robot: Vec<RobotShape>,
    obstacles: Vec<(Obstacle, Pose, PVec3, Real)>,
    pairs: Vec<(usize, PairOther)>,
    /// World pose and bounding-sphere centre of every robot shape (scratch, per cycle).
    world: Vec<(Pose, PVec3)>,
    influence: Real,
}

fn to_pvec(v: &Vector3<Real>) -> PVec3 {
    PVec3::new(v.x, v.y, v.z)
}

fn to_nvec(v: PVec3) -> Vector3<Real> {
    Vector3::new(v.x, v.y, v.z)
}

fn to_pose(t: &Transform) -> Pose {
    let r = &t.rotation;
    let m = PMat3::from_cols(
        PVec3::new(r[(0, 0)], r[(1, 0)], r[(2, 0)]),
        PVec3::new(r[(0, 1)], r[(1, 1)], r[(2, 1)]),
        PVec3::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]),
    );
    Pose::from_parts(to_pvec(&t.translation), Rotation::from_mat3(&m))
}

fn iso_to_transform(iso: &Isometry3<Real>) -> Transform {
    Transform::new(
        iso.rotation.to_rotation_matrix().into_inner(),
        iso.translation.vector,
    )
}

impl CollisionModel {
    /// Builds the shapes and the pair list. Set-up time (allocates).
    pub fn new(model: &Model, config: &CollisionConfig) -> Result<Self, CollisionError> {
        let check = |field, value: Real, ok: bool, reason| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(CollisionError::InvalidParameter {
                    field,
                    value,
                    reason,
                })
            }
        };
        check(
            "collision.safety_distance",
            config.safety_distance,
            config.safety_distance >= 0.0,
            "must be finite and ≥ 0",
        )?;
        check(
            "collision.influence_distance",
            config.influence_distance,
            config.influence_distance > config.safety_distance,
            "must be finite and > safety_distance",
        )?;
        check(
            "collision.damping",
            config.damping,
            config.damping > 0.0,
            "must be finite and > 0",
        )?;
        check(
            "collision.horizon",
            config.horizon,
            config.horizon > 0.0,
            "must be finite and > 0",
        )?;
        let mut robot = Vec::new();
        // Cylinders: parry's axis is y, the URDF's is z.
        let y_to_z = Transform::new(
            nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)
                .into_inner(),
            Vector3::zeros(),
        );
        for link in model.links() {
            let frame = model.frame(link.frame);
            for c in &link.collisions {
                let base = frame.placement.compose(&c.origin);
                let (shape, placement) = match &c.geometry {
                    Geometry::Sphere { radius } => (SharedShape::ball(*radius), base),
                    Geometry::Cylinder { radius, length } => (
                        SharedShape::cylinder(0.5 * length, *radius),
                        base.compose(&y_to_z),
                    ),
                    Geometry::Capsule { radius, length } => {
                        (SharedShape::capsule_z(0.5 * length, *radius), base)
                    }
                    Geometry::Box { size } => (
                        SharedShape::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z),
                        base,
                    ),
                    Geometry::Mesh { filename, .. } => {
                        return Err(CollisionError::MeshGeometry {
                            link: link.name.clone(),
                            filename: filename.clone(),
                        });
                    }
                };
                let bs = shape.compute_local_bounding_sphere();
                robot.push(RobotShape {
                    link: link.name.clone(),
                    body: frame.body,
                    placement,
                    shape,
                    bound_center: bs.center,
                    bound_radius: bs.radius,
                });
            }
        }
        for (a, b) in &config.excluded_link_pairs {
            for name in [a, b] {
                if !model.links().iter().any(|l| &l.name == name) {
                    return Err(CollisionError::UnknownLink { link: name.clone() });
                }
            }
        }
        let excluded = |x: &str, y: &str| {
            config
                .excluded_link_pairs
                .iter()
                .any(|(a, b)| (a == x && b == y) || (a == y && b == x))
        };
        let parent = |b: Option<usize>| b.and_then(|i| model.bodies()[i].parent);
        let adjacent = |a: Option<usize>, b: Option<usize>| {
            a == b || (a.is_some() && parent(a) == b) || (b.is_some() && parent(b) == a)
        };
        let mut pairs = Vec::new();
        let mut obstacles = Vec::new();
        for (k, o) in config.obstacles.iter().enumerate() {
            let t = iso_to_transform(&o.pose);
            if !(t.rotation.iter().all(|x| x.is_finite())
                && t.translation.iter().all(|x| x.is_finite()))
            {
                return Err(CollisionError::NonFiniteObstacle {
                    name: o.name.clone(),
                });
            }
            let pose = to_pose(&t);
            let bs = o.shape.compute_local_bounding_sphere();
            obstacles.push((o.clone(), pose, pose * bs.center, bs.radius));
            for i in 0..robot.len() {
                pairs.push((i, PairOther::Obstacle(k)));
            }
        }
        if config.self_collision == SelfCollision::NonAdjacent {
            for i in 0..robot.len() {
                for j in i + 1..robot.len() {
                    let (a, b) = (&robot[i], &robot[j]);
                    if !adjacent(a.body, b.body) && !excluded(&a.link, &b.link) {
                        pairs.push((i, PairOther::Robot(j)));
                    }
                }
            }
        }
        let world = vec![(Pose::IDENTITY, PVec3::ZERO); robot.len()];
        Ok(Self {
            robot,
            obstacles,
            pairs,
            world,
            influence: config.influence_distance,
        })
    }

    /// The robot's collision primitives.
    pub fn robot_shapes(&self) -> &[RobotShape] {
        &self.robot
    }

    /// The checked pairs (robot shape index, other member).
    pub fn pairs(&self) -> &[(usize, PairOther)] {
        &self.pairs
    }

    /// The nearest pairs closer than the influence distance, after a forward-kinematics pass on
    /// `data`: writes up to `out.len()` of them into `out`, nearest first, and returns how many.
    /// Hot path: no allocation (parry's queries on primitives do not allocate, see
    /// `tests/osc_alloc.rs`).
    pub fn update(&mut self, data: &Data, out: &mut [Proximity]) -> usize {
        for (k, s) in self.robot.iter().enumerate() {
            let t = match s.body {
                Some(b) => data.body_placement(b).compose(&s.placement),
                None => s.placement,
            };
            let pose = to_pose(&t);
            self.world[k] = (pose, pose * s.bound_center);
        }
        let mut count = 0;
        for &(i, other) in &self.pairs {
            let (pose_a, center_a) = self.world[i];
            let sa = &self.robot[i];
            let (pose_b, center_b, radius_b, shape_b, body_b) = match other {
                PairOther::Obstacle(k) => {
                    let o = &self.obstacles[k];
                    (o.1, o.2, o.3, &o.0.shape, None)
                }
                PairOther::Robot(j) => {
                    let s = &self.robot[j];
                    (
                        self.world[j].0,
                        self.world[j].1,
                        s.bound_radius,
                        &s.shape,
                        s.body,
                    )
                }
            };
            let gap = (center_a - center_b).length() - sa.bound_radius - radius_b;
            if gap > self.influence {
                continue;
            }
            let Ok(Some(c)) = query::contact(
                &pose_a,
                sa.shape.as_ref(),
                &pose_b,
                shape_b.as_ref(),
                self.influence,
            ) else {
                continue;
            };
            let p = Proximity {
                distance: c.dist,
                body_a: sa.body,
                body_b,
                point_a: to_nvec(c.point1),
                point_b: to_nvec(c.point2),
                normal: to_nvec(c.normal1),
                shape_a: i,
                other,
            };
            // Insertion into the sorted prefix `out[..count]`.
            if count < out.len() {
                out[count] = p;
                count += 1;
            } else if out.last().is_some_and(|l| p.distance < l.distance) {
                out[count - 1] = p;
            } else {
                continue;
            }
            let mut k = count - 1;
            while k > 0 && out[k].distance < out[k - 1].distance {
                out.swap(k, k - 1);
                k -= 1;
            }
        }
        count
    }
}
