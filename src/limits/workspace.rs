//! Cartesian workspace of the tool-frame origin: an axis-aligned box (the paper's
//! `P_min <= P <= P_max`, eqn (8)) or any convex polyhedron, on parry shapes.
//!
//! Both shapes are stored as what the hot path needs: the box as a parry [`Aabb`], the polytope
//! as a parry [`ConvexPolyhedron`] (for projection) plus its half-spaces `n_f · x <= b_f` with
//! unit outward normals (for containment, support values and the velocity adaptation of
//! eqn (9) in `target`). Everything is sized at construction; no method allocates.
//!
//! Frame: robot base frame; unit: metre.

use nalgebra::Vector3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Vector as ParryVector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::ConvexPolyhedron;
use thiserror::Error;

use crate::Real;

/// Setup-time errors of workspace construction.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum WorkspaceError {
    /// A coordinate is NaN or infinite.
    #[error("workspace {field} is not finite: {value}")]
    NotFinite {
        /// Which field (e.g. `min[2]`, `points[4][0]`).
        field: String,
        /// The offending value.
        value: Real,
    },
    /// A box whose `min` is not strictly below its `max` on some axis.
    #[error("workspace box is empty on axis {axis}: min {min} >= max {max}")]
    EmptyBox {
        /// Axis index (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// Lower bound [m].
        min: Real,
        /// Upper bound [m].
        max: Real,
    },
    /// Too few points, or points that span no volume (coplanar / collinear / duplicate).
    #[error(
        "workspace polytope from {count} points has no interior (need >= 4 points spanning a volume)"
    )]
    Degenerate {
        /// Number of points given.
        count: usize,
    },
}

/// One half-space `normal · x <= offset` of a workspace, base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace {
    /// Unit outward normal, base frame [-].
    pub normal: Vector3<Real>,
    /// Offset: `normal · x <= offset` inside [m].
    pub offset: Real,
}

impl HalfSpace {
    /// Signed distance of `p` to the plane, positive outside [m].
    #[inline]
    pub fn excess(&self, p: &Vector3<Real>) -> Real {
        self.normal.dot(p) - self.offset
    }
}

/// The workspace of the tool-frame origin (eqn (8)): a box or a convex polytope.
#[derive(Clone, Debug)]
pub enum Workspace {
    /// Axis-aligned box `min <= p <= max`, as in the paper.
    Box(Aabb),
    /// Convex polytope: the convex hull of the configured points.
    Polytope(Polytope),
}

/// A convex polytope workspace: parry's hull plus its half-spaces.
#[derive(Clone, Debug)]
pub struct Polytope {
    shape: ConvexPolyhedron,
    halfspaces: Vec<HalfSpace>,
}

impl Polytope {
    /// The parry shape (convex hull of the configured points).
    pub fn shape(&self) -> &ConvexPolyhedron {
        &self.shape
    }

    /// The faces as half-spaces with unit outward normals.
    pub fn halfspaces(&self) -> &[HalfSpace] {
        &self.halfspaces
    }
}

fn to_parry(p: &Vector3<Real>) -> ParryVector {
    ParryVector::new(p.x, p.y, p.z)
}

fn from_parry(p: ParryVector) -> Vector3<Real> {
    Vector3::new(p.x, p.y, p.z)
}

fn check_finite(field: impl Fn() -> String, value: Real) -> Result<(), WorkspaceError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(WorkspaceError::NotFinite {
            field: field(),
            value,
        })
    }
}

/// Half-spaces of a box, in the order −x, +x, −y, +y, −z, +z.
fn box_halfspaces(aabb: &Aabb) -> [HalfSpace; 6] {
    let mins = from_parry(aabb.mins);
    let maxs = from_parry(aabb.maxs);
    let mut out = [HalfSpace {
        normal: Vector3::zeros(),
        offset: 0.0,
    }; 6];
    for k in 0..3 {
        let mut n = Vector3::zeros();
        n[k] = -1.0;
        out[2 * k] = HalfSpace {
            normal: n,
            offset: -mins[k],
        };
        n[k] = 1.0;
        out[2 * k + 1] = HalfSpace {
            normal: n,
            offset: maxs[k],
        };
    }
    out
}

impl Workspace {
    /// An axis-aligned box `min <= p <= max` [m], base frame.
    ///
    /// # Errors
    /// [`WorkspaceError::NotFinite`] or [`WorkspaceError::EmptyBox`].
    pub fn new_box(min: [Real; 3], max: [Real; 3]) -> Result<Self, WorkspaceError> {
        for k in 0..3 {
            check_finite(|| format!("min[{k}]"), min[k])?;
            check_finite(|| format!("max[{k}]"), max[k])?;
            if min[k] >= max[k] {
                return Err(WorkspaceError::EmptyBox {
                    axis: k,
                    min: min[k],
                    max: max[k],
                });
            }
        }
        Ok(Self::Box(Aabb::new(
            ParryVector::new(min[0], min[1], min[2]),
            ParryVector::new(max[0], max[1], max[2]),
        )))
    }

    /// The convex hull of `points` [m], base frame.
    ///
    /// # Errors
    /// [`WorkspaceError::NotFinite`] or [`WorkspaceError::Degenerate`].
    pub fn new_polytope(points: &[[Real; 3]]) -> Result<Self, WorkspaceError> {
        for (i, p) in points.iter().enumerate() {
            for (k, &c) in p.iter().enumerate() {
                check_finite(|| format!("points[{i}][{k}]"), c)?;
            }
        }
        let degenerate = WorkspaceError::Degenerate {
            count: points.len(),
        };
        if points.len() < 4 {
            return Err(degenerate);
        }
        let pts: Vec<ParryVector> = points
            .iter()
            .map(|p| ParryVector::new(p[0], p[1], p[2]))
            .collect();
        let shape = ConvexPolyhedron::from_convex_hull(&pts).ok_or(degenerate.clone())?;
        let adj = shape.vertices_adj_to_face();
        let verts = shape.points();
        let mut halfspaces = Vec::with_capacity(shape.faces().len());
        for face in shape.faces() {
            let n = from_parry(face.normal);
            let norm = n.norm();
            if norm.is_nan() || norm <= 0.5 {
                return Err(degenerate);
            }
            let n = n / norm;
            let first = face.first_vertex_or_edge as usize;
            let count = face.num_vertices_or_edges as usize;
            // The offset is the largest support value over the face's vertices, so that
            // every hull vertex satisfies the half-space exactly.
            let mut offset = Real::NEG_INFINITY;
            for &vi in &adj[first..first + count] {
                offset = offset.max(n.dot(&from_parry(verts[vi as usize])));
            }
            halfspaces.push(HalfSpace { normal: n, offset });
        }
        // A hull with a tiny volume is as useless as a flat one.
        let (lo, hi) = verts.iter().fold(
            (
                Vector3::repeat(Real::INFINITY),
                Vector3::repeat(Real::NEG_INFINITY),
            ),
            |(lo, hi), v| {
                let v = from_parry(*v);
                (lo.inf(&v), hi.sup(&v))
            },
        );
        let extent = (hi - lo).min();
        if halfspaces.len() < 4 || extent.is_nan() || extent <= 1e-9 {
            return Err(degenerate);
        }
        Ok(Self::Polytope(Polytope { shape, halfspaces }))
    }

    /// Number of half-spaces (6 for a box).
    pub fn num_halfspaces(&self) -> usize {
        match self {
            Self::Box(_) => 6,
            Self::Polytope(p) => p.halfspaces.len(),
        }
    }

    /// Calls `f` on each half-space (box: −x, +x, −y, +y, −z, +z). Hot-path safe.
    #[inline]
    pub fn for_each_halfspace(&self, mut f: impl FnMut(&HalfSpace)) {
        match self {
            Self::Box(aabb) => box_halfspaces(aabb).iter().for_each(f),
            Self::Polytope(p) => p.halfspaces.iter().for_each(&mut f),
        }
    }

    /// The largest `normal · p − offset` over all faces: ≤ 0 inside, > 0 outside [m]
    /// (for a polytope this is a lower bound of the Euclidean distance outside).
    pub fn max_excess(&self, p: &Vector3<Real>) -> Real {
        let mut worst = Real::NEG_INFINITY;
        self.for_each_halfspace(|h| worst = worst.max(h.excess(p)));
        worst
    }

    /// True when `p` is inside or within `tolerance` [m] of every face.
    pub fn contains(&self, p: &Vector3<Real>, tolerance: Real) -> bool {
        self.max_excess(p) <= tolerance
    }

    /// Axis-aligned bounds of the workspace `(min, max)` [m].
    pub fn bounds(&self) -> (Vector3<Real>, Vector3<Real>) {
        match self {
            Self::Box(aabb) => (from_parry(aabb.mins), from_parry(aabb.maxs)),
            Self::Polytope(p) => p.shape.points().iter().fold(
                (
                    Vector3::repeat(Real::INFINITY),
                    Vector3::repeat(Real::NEG_INFINITY),
                ),
                |(lo, hi), v| {
                    let v = from_parry(*v);
                    (lo.inf(&v), hi.sup(&v))
                },
            ),
        }
    }

    /// The point of the workspace nearest to `p` (eqn (8)); `p` itself when inside.
    ///
    /// Box: per-axis clamp (exact). Polytope: parry's projection, then a few exact corrections
    /// onto violated faces, so that the result satisfies every half-space to within 1e-12 m.
    /// Non-finite input returns `None`. Hot-path safe: does not allocate.
    pub fn project(&self, p: &Vector3<Real>) -> Option<Vector3<Real>> {
        self.project_inset(p, 0.0)
    }

    /// Like [`project`](Self::project), into the workspace shrunk by `margin` [m] on every face
    /// (`n · x <= b − margin`): the nearest point of the workspace, then pushed inwards along the
    /// normals of the faces it is closer than `margin` to. A margin lets axis-independent motion
    /// slide along slanted polytope faces (see `target::adapt`). Hot-path safe.
    pub fn project_inset(&self, p: &Vector3<Real>, margin: Real) -> Option<Vector3<Real>> {
        let margin = margin.max(0.0);
        if !p.iter().all(|c| c.is_finite()) {
            return None;
        }
        match self {
            Self::Box(aabb) => {
                let lo = from_parry(aabb.mins);
                let hi = from_parry(aabb.maxs);
                let mid = (lo + hi) * 0.5;
                let lo = (lo + Vector3::repeat(margin)).inf(&mid);
                let hi = (hi - Vector3::repeat(margin)).sup(&mid);
                Some(p.sup(&lo).inf(&hi))
            }
            Self::Polytope(poly) => {
                if poly.halfspaces.iter().all(|h| h.excess(p) <= -margin) {
                    return Some(*p);
                }
                let mut q = if poly.halfspaces.iter().all(|h| h.excess(p) <= 0.0) {
                    *p
                } else {
                    from_parry(poly.shape.project_local_point(to_parry(p), true).point)
                };
                // GJK converges to ~1e-10; push back the residual (and the margin) along the
                // violated normals.
                for _ in 0..16 {
                    let mut moved = false;
                    for h in &poly.halfspaces {
                        let e = h.excess(&q) + margin;
                        if e > 0.0 {
                            q -= h.normal * (e + 1e-13);
                            moved = true;
                        }
                    }
                    if !moved {
                        break;
                    }
                }
                Some(q)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_projection_clamps_each_axis() {
        let ws = Workspace::new_box([-1.0, -1.0, 0.0], [1.0, 1.0, 2.0]).unwrap();
        let p = ws.project(&Vector3::new(3.0, -0.5, -4.0)).unwrap();
        assert_eq!(p, Vector3::new(1.0, -0.5, 0.0));
        assert!(ws.contains(&p, 0.0));
        assert!(!ws.contains(&Vector3::new(1.0 + 1e-6, 0.0, 1.0), 1e-9));
    }

    #[test]
    fn polytope_projection_of_outside_point_lands_on_boundary() {
        // A tetrahedron with a slanted face x + y + z <= 1.
        let ws = Workspace::new_polytope(&[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ])
        .unwrap();
        assert_eq!(ws.num_halfspaces(), 4);
        let p = ws.project(&Vector3::new(1.0, 1.0, 1.0)).unwrap();
        let expected = Vector3::repeat(1.0 / 3.0);
        assert!((p - expected).norm() < 1e-7, "{p}");
        assert!(ws.max_excess(&p) <= 1e-12);
        let inside = Vector3::new(0.1, 0.1, 0.1);
        assert_eq!(ws.project(&inside), Some(inside));
        assert_eq!(ws.project(&Vector3::new(Real::NAN, 0.0, 0.0)), None);
    }

    #[test]
    fn degenerate_shapes_are_rejected_with_the_field() {
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert!(matches!(
            Workspace::new_polytope(&flat),
            Err(WorkspaceError::Degenerate { count: 4 })
        ));
        assert_eq!(
            Workspace::new_box([0.0, 1.0, 0.0], [1.0, 1.0, 1.0]).unwrap_err(),
            WorkspaceError::EmptyBox {
                axis: 1,
                min: 1.0,
                max: 1.0
            }
        );
        let err = Workspace::new_polytope(&[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, Real::NAN, 0.0],
            [0.0, 0.0, 1.0],
        ])
        .unwrap_err();
        assert!(err.to_string().contains("points[2][1]"), "{err}");
    }
}
