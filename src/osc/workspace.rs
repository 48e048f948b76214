//! The end-effector workspace: a convex polytope `{p : nᵢ·p ≤ cᵢ}` for the tool-frame origin.
//!
//! The geometry is the supervisor's: [`Workspace::from_limits`] takes the box or polytope of
//! [`crate::limits::workspace::Workspace`] (parry shapes, as the `target` stage uses them), so
//! one configured workspace serves both stages; this type adds the controller's braking
//! parameters.

use nalgebra::Vector3;

use super::config::OscError;
use crate::math::Real;

/// A convex region for the tool-frame origin, base frame, as half-spaces `n·p ≤ c`, with the
/// braking parameters of its constraint (see the module docs of [`osc`](super)).
#[derive(Clone, Debug, PartialEq)]
pub struct Workspace {
    /// Outward unit normals and offsets `(n, c)`: the inside is `n·p ≤ c` [m].
    pub half_spaces: Vec<(Vector3<Real>, Real)>,
    /// Deceleration of the tool along a face normal assumed available for braking [m/s²].
    /// Default 2.
    pub braking_acceleration: Real,
    /// Horizon over which the velocity bound must be met [s]. Default 0.003 (the overshoot
    /// past a face is about `braking_acceleration · horizon²`: 18 µm).
    pub horizon: Real,
}

impl Workspace {
    /// The half-spaces of the supervisor's workspace (box: six faces; polytope: its hull's
    /// faces), with the default braking parameters (2 m/s², 0.003 s). Set-up time (allocates).
    pub fn from_limits(geometry: &crate::limits::workspace::Workspace) -> Self {
        let mut half_spaces = Vec::with_capacity(geometry.num_halfspaces());
        geometry.for_each_halfspace(|h| half_spaces.push((h.normal, h.offset)));
        Self {
            half_spaces,
            braking_acceleration: 2.0,
            horizon: 0.003,
        }
    }

    /// The axis-aligned box `min ≤ p ≤ max` [m] (six half-spaces).
    pub fn cuboid(min: Vector3<Real>, max: Vector3<Real>) -> Self {
        let mut half_spaces = Vec::with_capacity(6);
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = 1.0;
            half_spaces.push((e, max[k]));
            half_spaces.push((-e, -min[k]));
        }
        Self {
            half_spaces,
            braking_acceleration: 2.0,
            horizon: 0.003,
        }
    }

    /// Signed distance of `p` to the boundary, positive inside [m] (min over the faces).
    pub fn depth(&self, p: &Vector3<Real>) -> Real {
        self.half_spaces
            .iter()
            .map(|(n, c)| c - n.dot(p))
            .fold(Real::INFINITY, Real::min)
    }

    /// Checks normals (finite, non-zero: normalised here), offsets, braking parameters.
    pub(crate) fn validated(&self) -> Result<Self, OscError> {
        if self.half_spaces.is_empty() {
            return Err(OscError::InvalidWorkspace {
                reason: "no half-space given",
            });
        }
        let mut out = self.clone();
        for (n, c) in &mut out.half_spaces {
            let len = n.norm();
            if !(len.is_finite() && len > 1e-12 && c.is_finite()) {
                return Err(OscError::InvalidWorkspace {
                    reason: "a half-space normal is zero or not finite, or an offset is not finite",
                });
            }
            *n /= len;
            *c /= len;
        }
        super::config::positive("workspace.braking_acceleration", self.braking_acceleration)?;
        super::config::positive("workspace.horizon", self.horizon)?;
        Ok(out)
    }
}
