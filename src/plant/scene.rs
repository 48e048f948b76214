//! The scene around the simulated robot: the ball (a kinematic body moved by a pose each step),
//! static obstacles and movable occluders, all given as parry shapes, and a line-of-sight query.

use nalgebra::{Isometry3, Point3};
use rapier3d_f64::parry::query::Ray;
use rapier3d_f64::prelude::{
    ColliderBuilder, ColliderHandle, InteractionGroups, InteractionTestMode, RigidBodyBuilder,
    RigidBodyHandle, SharedShape,
};

use super::error::PlantError;
use super::rapier::{BALL, OBSTACLE, OCCLUDER, ROBOT, RapierPlant, iso_to_pose, pose_to_iso};
use crate::math::Real;

/// Whether the ball is a solid the robot can touch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BallContact {
    /// The ball is a sensor: it never pushes the robot (a held ball yields to the robot). Default.
    #[default]
    Sensor,
    /// The ball is solid: a kinematic body whose contacts push the robot links.
    Solid,
}

/// Index of an occluder, in the order they were added.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OccluderId(pub usize);

/// Result of [`RapierPlant::line_of_sight`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sight {
    /// Nothing lies on the segment.
    Clear,
    /// An occluder is in the way, at this distance from the start [m].
    Occluder {
        /// Which occluder.
        id: OccluderId,
        /// Distance from the start of the segment [m].
        distance: Real,
    },
    /// A robot link (or the base) is in the way.
    Robot {
        /// Distance from the start of the segment [m].
        distance: Real,
    },
    /// An obstacle is in the way.
    Obstacle {
        /// Distance from the start of the segment [m].
        distance: Real,
    },
}

/// Handles of the scene objects.
#[derive(Default)]
pub(super) struct Scene {
    ball: Option<(RigidBodyHandle, ColliderHandle)>,
    ball_next: Option<Isometry3<Real>>,
    obstacles: Vec<ColliderHandle>,
    occluders: Vec<ColliderHandle>,
}

fn check_pose(object: &'static str, pose: &Isometry3<Real>) -> Result<(), PlantError> {
    let finite = pose.translation.vector.iter().all(|x| x.is_finite())
        && pose.rotation.coords.iter().all(|x| x.is_finite());
    if finite {
        Ok(())
    } else {
        Err(PlantError::InvalidScene {
            object,
            reason: format!("pose is not finite: {pose:?}"),
        })
    }
}

impl<const N: usize> RapierPlant<N> {
    /// Adds (or replaces) the ball: a sphere of `radius` [m] at `pose` (base frame), a kinematic
    /// body moved by [`Self::set_ball_pose`]. Whether it pushes the robot is
    /// [`RapierConfig::ball_contact`](super::RapierConfig::ball_contact).
    pub fn set_ball(&mut self, radius: Real, pose: &Isometry3<Real>) -> Result<(), PlantError> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(PlantError::InvalidScene {
                object: "ball",
                reason: format!("radius {radius} m is not finite and > 0"),
            });
        }
        check_pose("ball", pose)?;
        if let Some((body, _)) = self.scene.ball.take() {
            self.remove_body(body);
        }
        let body = self
            .bodies
            .insert(RigidBodyBuilder::kinematic_position_based().pose(iso_to_pose(pose)));
        let solid = self.config().ball_contact == BallContact::Solid;
        let groups = InteractionGroups::new(
            BALL,
            if solid {
                ROBOT
            } else {
                rapier3d_f64::prelude::Group::NONE
            },
            InteractionTestMode::And,
        );
        let c = ColliderBuilder::ball(radius)
            .sensor(!solid)
            .density(0.0)
            .collision_groups(groups)
            .build();
        let collider = self.colliders.insert_with_parent(c, body, &mut self.bodies);
        self.scene.ball = Some((body, collider));
        self.scene.ball_next = None;
        Ok(())
    }

    /// Moves the ball to `pose` (base frame) during the next step (kinematic: it arrives there at
    /// the end of the step with the matching velocity). Ignored when there is no ball or the pose is
    /// not finite. Hot path (no allocation).
    pub fn set_ball_pose(&mut self, pose: &Isometry3<Real>) -> bool {
        if self.scene.ball.is_none() || check_pose("ball", pose).is_err() {
            return false;
        }
        self.scene.ball_next = Some(*pose);
        true
    }

    /// The ball's pose at the current step (base frame), if there is a ball.
    pub fn ball_pose(&self) -> Option<Isometry3<Real>> {
        let (body, _) = self.scene.ball?;
        self.bodies.get(body).map(|rb| pose_to_iso(rb.position()))
    }

    /// Adds a static obstacle of `shape` at `pose` (base frame); the robot links collide with it.
    /// Returns its index (in the order of addition).
    pub fn add_obstacle(
        &mut self,
        shape: SharedShape,
        pose: &Isometry3<Real>,
    ) -> Result<usize, PlantError> {
        check_pose("obstacle", pose)?;
        let c = ColliderBuilder::new(shape)
            .position(iso_to_pose(pose))
            .collision_groups(InteractionGroups::new(
                OBSTACLE,
                ROBOT,
                InteractionTestMode::And,
            ))
            .build();
        let h = self.colliders.insert(c);
        self.scene.obstacles.push(h);
        Ok(self.scene.obstacles.len() - 1)
    }

    /// Adds an occluder of `shape` at `pose` (base frame): it has no physics (nothing touches it)
    /// and only blocks lines of sight, e.g. a hand covering a camera.
    pub fn add_occluder(
        &mut self,
        shape: SharedShape,
        pose: &Isometry3<Real>,
    ) -> Result<OccluderId, PlantError> {
        check_pose("occluder", pose)?;
        let c = ColliderBuilder::new(shape)
            .sensor(true)
            .position(iso_to_pose(pose))
            .collision_groups(InteractionGroups::new(
                OCCLUDER,
                rapier3d_f64::prelude::Group::NONE,
                InteractionTestMode::And,
            ))
            .build();
        let h = self.colliders.insert(c);
        self.scene.occluders.push(h);
        Ok(OccluderId(self.scene.occluders.len() - 1))
    }

    /// Moves an occluder to `pose` (base frame), effective at once for [`Self::line_of_sight`].
    /// Returns false for an unknown id or a non-finite pose. Hot path (no allocation).
    pub fn set_occluder_pose(&mut self, id: OccluderId, pose: &Isometry3<Real>) -> bool {
        if check_pose("occluder", pose).is_err() {
            return false;
        }
        let Some(h) = self.scene.occluders.get(id.0) else {
            return false;
        };
        match self.colliders.get_mut(*h) {
            Some(c) => {
                c.set_position(iso_to_pose(pose));
                true
            }
            None => false,
        }
    }

    /// The first thing on the segment `from → to` (base frame) among occluders, obstacles and robot
    /// links (the ball is ignored), with robot links at their pose of the current step. A start point
    /// inside a shape (a camera covered by a hand) reports that shape at distance 0. Hot path (no
    /// allocation; a linear scan over the scene's colliders, which are few).
    pub fn line_of_sight(&self, from: &Point3<Real>, to: &Point3<Real>) -> Sight {
        let d = to - from;
        let len = d.norm();
        if !(len.is_finite() && len > 0.0) {
            return Sight::Clear;
        }
        let dir = d / len;
        let ray = Ray::new(
            rapier3d_f64::glamx::DVec3::new(from.x, from.y, from.z),
            rapier3d_f64::glamx::DVec3::new(dir.x, dir.y, dir.z),
        );
        let hit = |h: ColliderHandle| -> Option<Real> {
            let c = self.collider(h)?;
            c.shape().cast_ray(c.position(), &ray, len, true)
        };
        let mut best = Sight::Clear;
        let mut best_d = Real::INFINITY;
        for (i, h) in self.scene.occluders.iter().enumerate() {
            if let Some(t) = hit(*h).filter(|t| *t < best_d) {
                best_d = t;
                best = Sight::Occluder {
                    id: OccluderId(i),
                    distance: t,
                };
            }
        }
        for h in &self.scene.obstacles {
            if let Some(t) = hit(*h).filter(|t| *t < best_d) {
                best_d = t;
                best = Sight::Obstacle { distance: t };
            }
        }
        for h in self.collider_handles_of_robot() {
            if let Some(t) = hit(h).filter(|t| *t < best_d) {
                best_d = t;
                best = Sight::Robot { distance: t };
            }
        }
        best
    }

    /// Number of robot-link / obstacle collider pairs in contact after the last step (0 when the
    /// robot touches nothing).
    pub fn obstacle_contacts(&self) -> usize {
        self.scene
            .obstacles
            .iter()
            .map(|h| {
                self.narrow_phase()
                    .contact_pairs_with(*h)
                    .filter(|p| p.has_any_active_contact())
                    .count()
            })
            .sum()
    }

    /// Applies the pending ball pose before a step.
    pub(super) fn scene_before_step(&mut self) {
        if let (Some((body, _)), Some(pose)) = (self.scene.ball, self.scene.ball_next.take())
            && let Some(rb) = self.bodies.get_mut(body)
        {
            rb.set_next_kinematic_position(iso_to_pose(&pose));
        }
    }
}
