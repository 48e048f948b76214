//! The scripted "human" who moves the ball: seeded smooth random motion with sudden jumps and
//! stops, inside a box.
//!
//! The script is a sequence of segments drawn once at construction from the seed:
//! * **move**: a quintic (minimum-jerk) blend from the current point to a uniformly drawn point
//!   of the box, over a duration drawn from `move_duration`;
//! * **jump**: a sudden quick move of `jump_distance` (drawn) over `jump_duration`, the way a
//!   hand jerks the ball (peak speed 1.875 · distance / duration);
//! * **stop**: the ball rests for a duration drawn from `stop_duration`.
//!
//! [`BallMotion::position`] is a binary search and a polynomial: no allocation, usable every cycle.

use nalgebra::Vector3;
use serde::Deserialize;
use thiserror::Error;

use crate::Real;
use crate::math::SplitMix;

/// An invalid `[ball]` table.
#[derive(Debug, Error, PartialEq)]
#[error("ball.{field} = {value}: {expected}")]
pub struct HumanError {
    /// The field below `[ball]`.
    pub field: &'static str,
    /// The value found.
    pub value: String,
    /// What was expected.
    pub expected: &'static str,
}

/// The `[ball]` table of a scenario (base frame, SI units).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallMotionSpec {
    /// Seed of the script.
    pub seed: u64,
    /// Centre of the box the ball stays in [m]; also the start point.
    pub center: [Real; 3],
    /// Half side lengths of that box [m].
    pub half_extent: [Real; 3],
    /// Range of the duration of a smooth move [s].
    pub move_duration: [Real; 2],
    /// Range of the duration of a stop [s].
    pub stop_duration: [Real; 2],
    /// Probability that a segment is a stop.
    pub stop_probability: Real,
    /// Probability that a segment is a jump.
    pub jump_probability: Real,
    /// Range of the length of a jump [m].
    pub jump_distance: [Real; 2],
    /// Duration of a jump [s].
    pub jump_duration: Real,
    /// The ball rests at the centre until this time [s].
    pub start_delay: Real,
}

impl BallMotionSpec {
    /// Checks every field.
    ///
    /// # Errors
    /// [`HumanError`] naming the field.
    pub fn validate(self) -> Result<Self, HumanError> {
        let err = |field, value: String, expected| HumanError {
            field,
            value,
            expected,
        };
        if !self.center.iter().all(|x| x.is_finite()) {
            return Err(err(
                "center",
                format!("{:?}", self.center),
                "expected finite numbers",
            ));
        }
        if !self.half_extent.iter().all(|x| x.is_finite() && *x >= 0.0) {
            return Err(err(
                "half_extent",
                format!("{:?}", self.half_extent),
                "expected finite numbers >= 0",
            ));
        }
        for (field, r, strict) in [
            ("move_duration", self.move_duration, true),
            ("stop_duration", self.stop_duration, true),
            ("jump_distance", self.jump_distance, false),
        ] {
            let ok = r.iter().all(|x| x.is_finite())
                && r[0] <= r[1]
                && if strict { r[0] > 0.0 } else { r[0] >= 0.0 };
            if !ok {
                return Err(err(
                    field,
                    format!("{r:?}"),
                    "expected [min, max] with 0 < min <= max (jump_distance: 0 <= min)",
                ));
            }
        }
        for (field, p) in [
            ("stop_probability", self.stop_probability),
            ("jump_probability", self.jump_probability),
        ] {
            if !(p.is_finite() && (0.0..=1.0).contains(&p)) {
                return Err(err(
                    field,
                    p.to_string(),
                    "expected a probability in [0, 1]",
                ));
            }
        }
        if self.stop_probability + self.jump_probability > 1.0 {
            return Err(err(
                "jump_probability",
                self.jump_probability.to_string(),
                "expected stop_probability + jump_probability <= 1",
            ));
        }
        if !(self.jump_duration.is_finite() && self.jump_duration > 0.0) {
            return Err(err(
                "jump_duration",
                self.jump_duration.to_string(),
                "expected a finite value > 0",
            ));
        }
        if !(self.start_delay.is_finite() && self.start_delay >= 0.0) {
            return Err(err(
                "start_delay",
                self.start_delay.to_string(),
                "expected a finite value >= 0",
            ));
        }
        Ok(self)
    }
}

/// What a segment of the script is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentKind {
    /// A smooth move.
    Move,
    /// A sudden quick move.
    Jump,
    /// At rest.
    Stop,
}

/// One segment: from `p0` at `t0` to `p1` at `t1` (quintic blend).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// What it is.
    pub kind: SegmentKind,
    /// Start time [s].
    pub t0: Real,
    /// End time [s].
    pub t1: Real,
    /// Start point [m].
    pub p0: Vector3<Real>,
    /// End point [m].
    pub p1: Vector3<Real>,
}

/// The ball's scripted trajectory over `[0, duration]`.
#[derive(Clone, Debug)]
pub struct BallMotion {
    segments: Vec<Segment>,
}

impl BallMotion {
    /// Draws the script for `duration` [s] from a validated spec.
    pub fn new(spec: &BallMotionSpec, duration: Real) -> Self {
        let mut rng = SplitMix(spec.seed ^ 0x5EED_BA11_0000_0001);
        let c = Vector3::from(spec.center);
        let h = Vector3::from(spec.half_extent);
        let lo = c - h;
        let hi = c + h;
        let mut segments = Vec::new();
        let mut t = 0.0;
        let mut p = c;
        if spec.start_delay > 0.0 {
            segments.push(Segment {
                kind: SegmentKind::Stop,
                t0: 0.0,
                t1: spec.start_delay,
                p0: p,
                p1: p,
            });
            t = spec.start_delay;
        }
        while t < duration + 1.0 {
            let u = rng.uniform();
            let (kind, dt, q) = if u < spec.stop_probability {
                (SegmentKind::Stop, rng.range(spec.stop_duration), p)
            } else if u < spec.stop_probability + spec.jump_probability {
                let d = rng.range(spec.jump_distance);
                let dir = Vector3::new(
                    rng.uniform() - 0.5,
                    rng.uniform() - 0.5,
                    rng.uniform() - 0.5,
                );
                let dir = if dir.norm() > 1e-9 {
                    dir.normalize()
                } else {
                    Vector3::x()
                };
                // Jump away from the nearer walls: reflect components that would leave the box.
                let mut q = p + dir * d;
                for k in 0..3 {
                    if q[k] > hi[k] || q[k] < lo[k] {
                        q[k] = p[k] - dir[k] * d;
                    }
                    q[k] = q[k].clamp(lo[k], hi[k]);
                }
                (SegmentKind::Jump, spec.jump_duration, q)
            } else {
                let q = Vector3::new(
                    lo.x + (hi.x - lo.x) * rng.uniform(),
                    lo.y + (hi.y - lo.y) * rng.uniform(),
                    lo.z + (hi.z - lo.z) * rng.uniform(),
                );
                (SegmentKind::Move, rng.range(spec.move_duration), q)
            };
            segments.push(Segment {
                kind,
                t0: t,
                t1: t + dt,
                p0: p,
                p1: q,
            });
            t += dt;
            p = q;
        }
        Self { segments }
    }

    /// The segments of the script.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    fn segment(&self, t: Real) -> Option<&Segment> {
        let i = self.segments.partition_point(|s| s.t1 <= t);
        self.segments.get(i).or(self.segments.last())
    }

    /// Ball position at `t` [m] and velocity [m/s], base frame. Hot path (no allocation).
    pub fn state(&self, t: Real) -> (Vector3<Real>, Vector3<Real>) {
        let Some(s) = self.segment(t) else {
            return (Vector3::zeros(), Vector3::zeros());
        };
        let d = s.t1 - s.t0;
        let u = ((t - s.t0) / d).clamp(0.0, 1.0);
        let blend = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let rate = 30.0 * u * u * (1.0 - u) * (1.0 - u) / d;
        let delta = s.p1 - s.p0;
        (s.p0 + delta * blend, delta * rate)
    }

    /// Ball position at `t` [m], base frame. Hot path (no allocation).
    pub fn position(&self, t: Real) -> Vector3<Real> {
        self.state(t).0
    }
}
