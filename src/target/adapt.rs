//! Eqn (9): adapt the target velocity so that the OTG's whole trajectory stays inside the
//! workspace, not only its end point.
//!
//! # The argument
//!
//! Each position axis `k` of the Cartesian OTG runs its own time-optimal jerk-limited profile
//! (no time synchronisation between the position axes, see below) from the current state
//! `(p0, v0, a0)` to the target `(pt, vt, 0)`. Let `B0 = p0 + brake_range(v0, a0)` be the range
//! swept by the least-excursion brake of the current state (it ends at `s0`; when the
//! acceleration already opposes the velocity the axis first creeps on, so the end is not always
//! the extreme — [`brake_range`]), and `d(v)` the brake distance from speed `v` at zero
//! acceleration ([`braking`](super::braking)). We use one assumption about the OTG:
//!
//! **(R)** the profile of axis `k` stays inside
//! `H_k = [min(B0, pt − d(|vt|)), max(B0, pt + d(|vt|))]`.
//!
//! Reason: a time-optimal profile first removes whatever motion points away from the target
//! (its excursion is the brake's, `B0`); it then moves monotonically towards `pt`, except that
//! to pass `pt` at speed `|vt|` it needs a run-up of at least `d(|vt|)` behind `pt` (time
//! reversal of the brake); and after `pt` it must be able to stop within `d(|vt|)` if the
//! target stops moving (the next cycle's target can always be `vt = 0`).
//!
//! (R) is not true of every time-optimal profile: when the axis must *turn round* (the target
//! lies behind `s0`, or `vt` points back against the motion) and `vt != 0`, a time-optimal OTG
//! may brake less hard and overshoot `B0` (it trades excursion for time; seen with Ruckig, by
//! up to 1.5 mm). The **reversal rule** removes that case: on an axis that must turn round,
//! `vt = 0`. The axis gets its target velocity back as soon as it moves towards the target.
//! Targets are also kept [`NUMERICAL_INSET`] inside, since an OTG reaches its targets to about
//! 1e-8 m, not exactly.
//!
//! Evidence, not proof: `tests/target_workspace_otg.rs` drives a time-optimal OTG (Ruckig) with
//! this adaptation over long random target sequences and checks every cycle and, for the box,
//! every planned trajectory's position extrema (no violation in 4.8 M cycles); without the
//! reversal rule 0.4–0.6 % of the cycles leave by up to 0.84 mm, and with eqn (8) alone
//! (the paper's limiter) about 25 % leave by up to 0.28 m.
//!
//! Under (R) the whole trajectory lies in the box `H = H_x × H_y × H_z`, so it is inside a convex
//! workspace whenever every corner of `H` is: for each face `n · x <= b`,
//! `Σ_k max(n_k lo_k, n_k hi_k) <= b` (the support value of `H`).
//!
//! * **Box workspace** `[P_min, P_max]`: the condition separates per axis. The current state is
//!   *viable* when `B0 ⊂ [P_min, P_max]`; the target then needs
//!   `P_min + d(|vt|) <= pt <= P_max − d(|vt|)`, i.e.
//!   `|vt| <= min(V_max, d⁻¹(pt − P_min), d⁻¹(P_max − pt))` ([`max_speed_within`]).
//!   This is the function `f` of eqn (9): `vt` is lower the nearer `pt` is to a limit and zero
//!   on it, as Sec. VI of the paper asks, and it needs no state beyond the viability check.
//! * **Convex polytope**: the support condition couples the axes, and an axis-independent motion
//!   from `p0` to `pt` may cut a corner of a slanted face even at `vt = 0`. The adaptation is a
//!   reference governor along the segment from `g = s0` (projected into the workspace) to the
//!   desired target: `pt(λ) = g + λ (p_des − g)`, `vt(λ) = λ v_des`, with the largest
//!   `λ ∈ [0, 1]` that satisfies every face. Every face's support value is convex in `λ`
//!   (linear in `pt`, plus `|n_k| d(λ|v_k|)` with `d` convex), so the feasible set is an
//!   interval `[0, λ*]` once `λ = 0` is feasible, and bisection finds `λ*` exactly.
//!   `λ = 0` is feasible exactly when the current state is viable (`H` of the brake alone
//!   inside), which is the invariant the governor keeps from cycle to cycle.
//!
//! A non-viable current state (e.g. an initial state outside, or limits changed on the fly)
//! cannot be fixed by choosing a target: the functions return the projected brake end point at
//! rest and report [`Adaptation::NotViable`]. The target acceleration is always zero (as in
//! the paper's eqn (5)); a non-zero one would only lengthen the brake after `pt`.
//!
//! Time synchronisation of the position axes (all axes finishing together) breaks (R): an axis
//! slowed down to a longer duration with `vt != 0` may swing behind its start. The Cartesian
//! OTG therefore runs its position axes unsynchronised, or needs position-limit awareness of
//! its own (see the README's supervisor section).

use nalgebra::Vector3;

use super::braking::{
    AxisLimits, brake_displacement, brake_distance, brake_range, max_speed_within,
};
use crate::Real;
use crate::limits::workspace::Workspace;

/// The current Cartesian state of the OTG's position axes, base frame (plain data).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionState {
    /// Position of the tool-frame origin [m].
    pub position: Vector3<Real>,
    /// Velocity [m/s].
    pub velocity: Vector3<Real>,
    /// Acceleration [m/s²].
    pub acceleration: Vector3<Real>,
}

impl MotionState {
    /// At rest at `position`.
    pub fn at_rest(position: Vector3<Real>) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
        }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.position.iter().all(|c| c.is_finite())
            && self.velocity.iter().all(|c| c.is_finite())
            && self.acceleration.iter().all(|c| c.is_finite())
    }
}

/// Cartesian limits B of the three position axes (per axis, base frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartesianLimits {
    /// One entry per axis x, y, z.
    pub axes: [AxisLimits; 3],
}

/// What eqn (9) did to the target (a per-cycle outcome, `Copy`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Adaptation {
    /// The desired target was kept as it is.
    Unchanged,
    /// The target velocity was reduced (box) or the target pulled towards the brake point
    /// (polytope) to keep the trajectory inside.
    Reduced,
    /// The current state cannot brake inside the workspace; the target is the projected brake
    /// end point at rest.
    NotViable,
}

/// An OTG target for the position axes: `(pt, vt, 0)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptedTarget {
    /// Target position [m].
    pub position: Vector3<Real>,
    /// Target velocity [m/s].
    pub velocity: Vector3<Real>,
    /// What was done.
    pub adaptation: Adaptation,
}

/// Where the least-excursion brake of `state` ends, per axis [m].
pub fn brake_end(state: &MotionState, limits: &CartesianLimits) -> Vector3<Real> {
    Vector3::from_fn(|k, _| {
        state.position[k]
            + brake_displacement(state.velocity[k], state.acceleration[k], &limits.axes[k])
    })
}

/// Braking room kept free of the walls for the OTG's own rounding (it reaches its targets to
/// ~1e-8 m, not exactly) [m].
pub const NUMERICAL_INSET: Real = 1e-6;

/// True when reaching `(pt, vt)` needs the axis to turn round against its current motion
/// (the target lies behind the brake end point `s0`, or `vt` points back): then a time-optimal
/// OTG may trade a longer excursion for time, and the target velocity is set to zero.
#[inline]
fn must_reverse(p0: Real, s0: Real, pt: Real, vt: Real) -> bool {
    let dir = s0 - p0;
    dir != 0.0 && ((pt - s0) * dir < 0.0 || vt * dir < 0.0)
}

/// Bounds of the box `H` of assumption (R) for the current state alone: the range of the
/// current state's brake path per axis (it contains `p0` and `s0`).
fn state_hull(state: &MotionState, limits: &CartesianLimits) -> (Vector3<Real>, Vector3<Real>) {
    let mut lo = state.position;
    let mut hi = state.position;
    for k in 0..3 {
        let (a, b) = brake_range(state.velocity[k], state.acceleration[k], &limits.axes[k]);
        lo[k] += a;
        hi[k] += b;
    }
    (lo, hi)
}

/// True when the current state can brake inside `workspace` (its hull `H` is inside within
/// `tolerance` [m]).
pub fn is_viable(
    state: &MotionState,
    workspace: &Workspace,
    limits: &CartesianLimits,
    tolerance: Real,
) -> bool {
    let (lo, hi) = state_hull(state, limits);
    hull_excess(workspace, &lo, &hi) <= tolerance
}

/// Largest support excess of the box `[lo, hi]` over the workspace faces [m] (≤ 0: inside).
fn hull_excess(workspace: &Workspace, lo: &Vector3<Real>, hi: &Vector3<Real>) -> Real {
    let mut worst = Real::NEG_INFINITY;
    workspace.for_each_halfspace(|h| {
        let mut s = 0.0;
        for k in 0..3 {
            s += (h.normal[k] * lo[k]).max(h.normal[k] * hi[k]);
        }
        worst = worst.max(s - h.offset);
    });
    worst
}

/// Eqn (9): adapt the desired target `(p_des, v_des)` to the workspace, the current state and
/// the limits B (see the module docs for the argument).
///
/// `p_des` must already be inside the workspace (eqn (8), [`Workspace::project`]); it is
/// projected again defensively. Hot path: does not allocate (the polytope case runs a fixed
/// 40-step bisection (λ to 1e-12) over the faces).
pub fn adapt_target(
    p_des: &Vector3<Real>,
    v_des: &Vector3<Real>,
    state: &MotionState,
    workspace: &Workspace,
    limits: &CartesianLimits,
) -> AdaptedTarget {
    let brake = brake_end(state, limits);
    let rest_at_brake = |ws: &Workspace| AdaptedTarget {
        position: ws.project(&brake).unwrap_or(state.position),
        velocity: Vector3::zeros(),
        adaptation: Adaptation::NotViable,
    };
    let Some(p_des) = workspace.project(p_des) else {
        return rest_at_brake(workspace);
    };
    if !v_des.iter().all(|c| c.is_finite()) || !state.is_finite() {
        return rest_at_brake(workspace);
    }
    // |vt| <= V_max per axis, keeping the direction.
    let mut scale: Real = 1.0;
    for k in 0..3 {
        let vmax = limits.axes[k].max_velocity;
        if v_des[k].abs() > vmax {
            scale = scale.min(vmax / v_des[k].abs());
        }
    }
    let v_cap = v_des * scale;
    if !is_viable(state, workspace, limits, 1e-9) {
        return rest_at_brake(workspace);
    }
    match workspace {
        Workspace::Box(_) => {
            let (lo, hi) = workspace.bounds();
            let mut v = v_cap;
            for k in 0..3 {
                let room = (p_des[k] - lo[k]).min(hi[k] - p_des[k]) - NUMERICAL_INSET;
                let vk = max_speed_within(room, &limits.axes[k]);
                v[k] = v[k].clamp(-vk, vk);
                if must_reverse(state.position[k], brake[k], p_des[k], v[k]) {
                    v[k] = 0.0;
                }
            }
            let adaptation = if v == *v_des {
                Adaptation::Unchanged
            } else {
                Adaptation::Reduced
            };
            AdaptedTarget {
                position: p_des,
                velocity: v,
                adaptation,
            }
        }
        Workspace::Polytope(_) => {
            let g = workspace.project(&brake).unwrap_or(state.position);
            let mut v_cap = v_cap;
            for k in 0..3 {
                if must_reverse(state.position[k], brake[k], p_des[k], v_cap[k]) {
                    v_cap[k] = 0.0;
                }
            }
            let (slo, shi) = state_hull(state, limits);
            let candidate = |lambda: Real| {
                let pt = g + (p_des - g) * lambda;
                let vt = v_cap * lambda;
                let mut lo = slo;
                let mut hi = shi;
                for k in 0..3 {
                    let d = brake_distance(vt[k].abs(), &limits.axes[k]);
                    lo[k] = lo[k].min(pt[k] - d);
                    hi[k] = hi[k].max(pt[k] + d);
                }
                (pt, vt, hull_excess(workspace, &lo, &hi))
            };
            let (pt, vt, excess) = candidate(1.0);
            if excess <= -NUMERICAL_INSET {
                let adaptation = if vt == *v_des {
                    Adaptation::Unchanged
                } else {
                    Adaptation::Reduced
                };
                return AdaptedTarget {
                    position: pt,
                    velocity: vt,
                    adaptation,
                };
            }
            // λ = 0 is the brake point at rest: inside by viability (up to 1e-12).
            let (mut ok, mut bad) = (0.0, 1.0);
            for _ in 0..40 {
                let mid = 0.5 * (ok + bad);
                if candidate(mid).2 <= -NUMERICAL_INSET {
                    ok = mid;
                } else {
                    bad = mid;
                }
            }
            let (pt, vt, _) = candidate(ok);
            AdaptedTarget {
                position: pt,
                velocity: vt,
                adaptation: Adaptation::Reduced,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> CartesianLimits {
        CartesianLimits {
            axes: [AxisLimits {
                max_velocity: 1.0,
                max_acceleration: 5.0,
                max_jerk: 50.0,
            }; 3],
        }
    }

    #[test]
    fn box_velocity_is_zero_on_the_wall_and_grows_inside() {
        let ws = Workspace::new_box([-1.0; 3], [1.0; 3]).unwrap();
        let state = MotionState::at_rest(Vector3::zeros());
        let v_des = Vector3::new(1.0, -1.0, 0.0);
        let mut last = -1.0;
        for &x in &[1.0, 0.999, 0.99, 0.9, 0.5] {
            let out = adapt_target(&Vector3::new(x, 0.0, 0.0), &v_des, &state, &ws, &limits());
            assert!(out.velocity.x >= last, "not monotone at {x}");
            last = out.velocity.x;
            let d = brake_distance(out.velocity.x.abs(), &limits().axes[0]);
            assert!(x + d <= 1.0 + 1e-12);
        }
        let wall = adapt_target(&Vector3::new(1.0, 0.0, 0.0), &v_des, &state, &ws, &limits());
        assert_eq!(wall.velocity.x, 0.0);
        assert_eq!(wall.velocity.y, -1.0);
        assert_eq!(wall.adaptation, Adaptation::Reduced);
        let free = adapt_target(&Vector3::zeros(), &v_des, &state, &ws, &limits());
        assert_eq!(free.adaptation, Adaptation::Unchanged);
    }

    #[test]
    fn non_viable_state_gets_the_projected_brake_point() {
        let ws = Workspace::new_box([-1.0; 3], [1.0; 3]).unwrap();
        let state = MotionState {
            position: Vector3::new(0.99, 0.0, 0.0),
            velocity: Vector3::new(1.0, 0.0, 0.0),
            acceleration: Vector3::zeros(),
        };
        let out = adapt_target(&Vector3::zeros(), &Vector3::zeros(), &state, &ws, &limits());
        assert_eq!(out.adaptation, Adaptation::NotViable);
        assert_eq!(out.position, Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(out.velocity, Vector3::zeros());
    }

    #[test]
    fn polytope_governor_keeps_the_hull_inside() {
        let ws = Workspace::new_polytope(&[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ])
        .unwrap();
        let state = MotionState::at_rest(Vector3::new(0.6, 0.05, 0.05));
        // Desired target across the slanted face's corner: the L-shaped axis motion would cut it.
        let p_des = Vector3::new(0.05, 0.6, 0.05);
        let out = adapt_target(
            &p_des,
            &Vector3::new(-1.0, 1.0, 0.0),
            &state,
            &ws,
            &limits(),
        );
        assert_eq!(out.adaptation, Adaptation::Reduced);
        let mut lo = state.position.inf(&out.position);
        let mut hi = state.position.sup(&out.position);
        for k in 0..3 {
            let d = brake_distance(out.velocity[k].abs(), &limits().axes[k]);
            lo[k] = lo[k].min(out.position[k] - d);
            hi[k] = hi[k].max(out.position[k] + d);
        }
        assert!(hull_excess(&ws, &lo, &hi) <= 1e-12);
        // Tight: a little further along the segment would leave.
        assert!(out.position.x < 0.6 && out.position.y > 0.05);
    }
}
