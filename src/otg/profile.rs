//! One DOF's trajectory: a chain of constant-jerk segments (brake part, then main part).

use crate::Real;

/// The largest number of constant-jerk segments one DOF can have
/// (3 brake + 3 + cruise + 3, with room to spare).
pub(crate) const MAX_SEGMENTS: usize = 12;

/// Segments of a profile that [`Profile::restart_from`] copies entry by entry (a brake part
/// has at most three).
const SHORT: usize = 3;

/// Minimum and maximum position of one DOF along the trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PositionExtrema {
    /// Smallest position [unit].
    pub min: Real,
    /// Largest position [unit].
    pub max: Real,
    /// Time of the smallest position [s].
    pub t_min: Real,
    /// Time of the largest position [s].
    pub t_max: Real,
}

/// Velocity tolerance of the limit checks [unit/s]: 1e-12 relative (0 without a finite
/// limit, the velocity interface).
#[inline]
fn velocity_tolerance(v_min: Real, v_max: Real) -> Real {
    if v_max.is_finite() {
        1e-12 * (1.0 + v_max.abs().max(v_min.abs()))
    } else {
        0.0
    }
}

/// Exact state after a constant-jerk segment (`j/6` as a product: a division there sat in
/// the dependency chain of every segment of a profile).
#[inline]
pub(crate) fn integrate(p: Real, v: Real, a: Real, j: Real, t: Real) -> (Real, Real, Real) {
    const SIXTH: Real = 1.0 / 6.0;
    (
        p + t * (v + t * (a / 2.0 + t * j * SIXTH)),
        v + t * (a + t * j / 2.0),
        a + t * j,
    )
}

/// A DOF's profile: segment `k` starts at time `t[k]` in state `(p[k], v[k], a[k])` and has
/// jerk `j[k]`; after the last segment the state continues with zero jerk.
///
/// Only the entries of the `count` segments (and the end state at `count`) are meaningful:
/// nothing reads the ones beyond, [`Self::restart_from`] leaves them as they were, and
/// equality compares the used entries only.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Profile {
    pub count: usize,
    pub brake_count: usize,
    pub t: [Real; MAX_SEGMENTS + 1],
    pub j: [Real; MAX_SEGMENTS],
    pub p: [Real; MAX_SEGMENTS + 1],
    pub v: [Real; MAX_SEGMENTS + 1],
    pub a: [Real; MAX_SEGMENTS + 1],
}

impl PartialEq for Profile {
    /// Same segments and states (the entries beyond `count` are not part of the profile).
    fn eq(&self, other: &Self) -> bool {
        let n = self.count;
        n == other.count
            && n <= MAX_SEGMENTS
            && self.brake_count == other.brake_count
            && self.t[..=n] == other.t[..=n]
            && self.j[..n] == other.j[..n]
            && self.p[..=n] == other.p[..=n]
            && self.v[..=n] == other.v[..=n]
            && self.a[..=n] == other.a[..=n]
    }
}

impl Default for Profile {
    fn default() -> Self {
        Self::start(0.0, 0.0, 0.0)
    }
}

impl Profile {
    /// An empty profile resting in `(p, v, a)` (continuing with zero jerk).
    #[inline]
    pub fn start(p: Real, v: Real, a: Real) -> Self {
        let mut s = Self {
            count: 0,
            brake_count: 0,
            t: [0.0; MAX_SEGMENTS + 1],
            j: [0.0; MAX_SEGMENTS],
            p: [0.0; MAX_SEGMENTS + 1],
            v: [0.0; MAX_SEGMENTS + 1],
            a: [0.0; MAX_SEGMENTS + 1],
        };
        s.p[0] = p;
        s.v[0] = v;
        s.a[0] = a;
        s
    }

    /// Makes this profile the empty one resting in `(p, v, a)` (equal under [`PartialEq`] to
    /// [`Self::start`]`(p, v, a)`) in place: only the entries that are part of an empty
    /// profile are written.
    #[inline]
    pub fn restart(&mut self, p: Real, v: Real, a: Real) {
        self.count = 0;
        self.brake_count = 0;
        self.t[0] = 0.0;
        self.p[0] = p;
        self.v[0] = v;
        self.a[0] = a;
    }

    /// Makes this profile equal to `start` under [`PartialEq`] by copying its first entries
    /// only when it has at most [`SHORT`] segments (a build restarts from the brake part, at
    /// most three segments, often: the whole struct is 528 bytes). Fixed-size copies, so no
    /// branch on the length.
    #[inline]
    pub fn restart_from(&mut self, start: &Profile) {
        if start.count > SHORT {
            *self = *start;
            return;
        }
        self.count = start.count;
        self.brake_count = start.brake_count;
        self.t[..=SHORT].copy_from_slice(&start.t[..=SHORT]);
        self.j[..SHORT].copy_from_slice(&start.j[..SHORT]);
        self.p[..=SHORT].copy_from_slice(&start.p[..=SHORT]);
        self.v[..=SHORT].copy_from_slice(&start.v[..=SHORT]);
        self.a[..=SHORT].copy_from_slice(&start.a[..=SHORT]);
    }

    /// Appends a segment of jerk `j` and duration `dur` (skipped when `dur <= 0`).
    #[inline]
    pub fn push(&mut self, j: Real, dur: Real) {
        if dur <= 0.0 || self.count >= MAX_SEGMENTS {
            return;
        }
        let k = self.count;
        let (p, v, mut a) = integrate(self.p[k], self.v[k], self.a[k], j, dur);
        // A jerk segment that ends at zero acceleration in exact arithmetic (every half of a
        // profile before a cruise) leaves a rounding residue; a following cruise would then
        // drift its velocity past the limit over a long time. Snap the residue to zero.
        if j != 0.0 && a.abs() <= 8.0 * Real::EPSILON * (self.a[k].abs() + j.abs() * dur) {
            a = 0.0;
        }
        self.j[k] = j;
        self.t[k + 1] = self.t[k] + dur;
        self.p[k + 1] = p;
        self.v[k + 1] = v;
        self.a[k + 1] = a;
        self.count += 1;
    }

    /// Total duration [s].
    #[inline]
    pub fn duration(&self) -> Real {
        self.t[self.count]
    }

    /// Duration of the brake pre-trajectory [s].
    #[inline]
    pub fn brake_duration(&self) -> Real {
        self.t[self.brake_count]
    }

    /// Final state.
    #[inline]
    pub fn end(&self) -> (Real, Real, Real) {
        let k = self.count;
        (self.p[k], self.v[k], self.a[k])
    }

    /// State at time `t` (before 0: the start state; after the end: zero jerk).
    #[inline]
    pub fn at(&self, t: Real) -> (Real, Real, Real) {
        if t <= 0.0 {
            return (self.p[0], self.v[0], self.a[0]);
        }
        let mut k = 0;
        while k < self.count && t >= self.t[k + 1] {
            k += 1;
        }
        let j = if k < self.count { self.j[k] } else { 0.0 };
        integrate(self.p[k], self.v[k], self.a[k], j, t - self.t[k])
    }

    /// Position extrema over `[0, horizon]` (`horizon` ≥ the profile's duration; beyond it the
    /// state continues with zero jerk).
    pub fn extrema(&self, horizon: Real) -> PositionExtrema {
        let mut e = PositionExtrema {
            min: self.p[0],
            max: self.p[0],
            t_min: 0.0,
            t_max: 0.0,
        };
        let mut consider = |p: Real, t: Real| {
            if p < e.min {
                e.min = p;
                e.t_min = t;
            }
            if p > e.max {
                e.max = p;
                e.t_max = t;
            }
        };
        for k in 0..=self.count {
            let (t0, dur, j) = if k < self.count {
                (self.t[k], self.t[k + 1] - self.t[k], self.j[k])
            } else {
                (self.t[k], horizon - self.t[k], 0.0)
            };
            if dur <= 0.0 {
                continue;
            }
            let (v, a) = (self.v[k], self.a[k]);
            // Roots of v + a τ + j τ²/2 in (0, dur).
            let mut roots = [Real::NAN; 2];
            if j.abs() > 0.0 {
                let disc = a * a - 2.0 * j * v;
                if disc >= 0.0 {
                    let s = disc.sqrt();
                    let q = -0.5 * (a + a.signum() * s);
                    if q != 0.0 {
                        roots[0] = q / (0.5 * j);
                        roots[1] = v / q;
                    } else {
                        roots[0] = 0.0;
                    }
                }
            } else if a != 0.0 {
                roots[0] = -v / a;
            }
            for r in roots {
                if r > 0.0 && r < dur {
                    let (p, _, _) = integrate(self.p[k], v, a, j, r);
                    consider(p, t0 + r);
                }
            }
            let (p, _, _) = integrate(self.p[k], v, a, j, dur);
            consider(p, t0 + dur);
        }
        e
    }

    /// Absorbs into the brake part the leading segments that start with the velocity still
    /// outside `[v_min, v_max]` (beyond the tolerance of [`Self::within_limits`]) and do not
    /// carry it further out: the rest of an overshoot the brake could not avoid with the given
    /// jerk. A segment starting within the tolerance stays in the main part, so a brake that
    /// ends at the limit up to rounding does not exempt the following segments from the limit
    /// check (tracking episode 2083 of the 10 M run: a brake ending 1 ulp above `v_max`
    /// exempted a main profile that peaked 8 % above it). Nor does a segment that carries the
    /// velocity back past the *opposite* limit, at its end or at an interior extremum
    /// (regression fixture `target_va 452779`: a main profile starting 0.0127 below `v_min` on
    /// its way up was absorbed whole and peaked 2.4 % above `v_max`).
    #[inline]
    pub fn absorb_outside_start(&mut self, v_min: Real, v_max: Real) {
        let tol_v = velocity_tolerance(v_min, v_max);
        while self.brake_count < self.count {
            let (k, v) = (self.brake_count, self.v[self.brake_count]);
            let next = self.v[k + 1];
            let (interior, vx) =
                interior_extremum(v, self.a[k], self.j[k], self.t[k + 1] - self.t[k]);
            let vx = if interior { vx } else { next };
            let back = if v > v_max + tol_v {
                next <= v && next.min(vx) >= v_min - tol_v
            } else if v < v_min - tol_v {
                next >= v && next.max(vx) <= v_max + tol_v
            } else {
                false
            };
            if !back {
                break;
            }
            self.brake_count += 1;
        }
    }

    /// Whether velocity and acceleration stay within the limits (plus `tol`) after the brake
    /// part, checked at segment boundaries and at interior velocity extrema.
    #[inline]
    pub fn within_limits(&self, v_min: Real, v_max: Real, a_min: Real, a_max: Real) -> bool {
        let tol_v = velocity_tolerance(v_min, v_max);
        let tol_a = 1e-12 * (1.0 + a_max.abs().max(a_min.abs()));
        let inside = |v: Real, a: Real| {
            (v <= v_max + tol_v)
                & (v >= v_min - tol_v)
                & (a <= a_max + tol_a)
                & (a >= a_min - tol_a)
        };
        let (b, n) = (self.brake_count, self.count.min(MAX_SEGMENTS));
        if b > n {
            return true;
        }
        // Segment `k` of the main part: its start state, jerk and start / end times (slices,
        // so that the loop needs no bounds checks). Every condition is evaluated and and-ed
        // without early exit (a rejection is rare; data-dependent exits were ≈ 6 mispredicted
        // branches per call). A segment without jerk needs no test of its own (see
        // `interior_extremum`).
        let segments = self.v[b..n]
            .iter()
            .zip(&self.a[b..n])
            .zip(&self.j[b..n])
            .zip(self.t[b..=n].windows(2));
        let mut ok = inside(self.v[n], self.a[n]);
        for (((&v, &a), &j), t) in segments {
            let (interior, vx) = interior_extremum(v, a, j, t[1] - t[0]);
            let outside = (vx > v_max + tol_v) | (vx < v_min - tol_v);
            ok &= inside(v, a) & !(interior & outside);
        }
        ok
    }
}

/// Whether a segment (start velocity `v`, acceleration `a`, jerk `j`, duration `dur`) has a
/// velocity extremum strictly inside it, where its acceleration is zero, and the velocity there.
/// Without jerk `r = −a/j` is infinite or NaN, never inside `(0, dur)`.
#[inline]
fn interior_extremum(v: Real, a: Real, j: Real, dur: Real) -> (bool, Real) {
    let r = -a / j;
    ((r > 0.0) & (r < dur), v + a * r / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_and_sample_agree() {
        let mut p = Profile::start(1.0, 0.5, -0.2);
        p.push(2.0, 0.3);
        p.push(0.0, 0.1);
        p.push(-1.0, 0.7);
        let (pe, ve, ae) = p.end();
        let (ps, vs, as_) = p.at(p.duration());
        assert!((pe - ps).abs() < 1e-14 && (ve - vs).abs() < 1e-14 && (ae - as_).abs() < 1e-14);
        let (pm, _, _) = p.at(0.35);
        let (q, _, _) = integrate(p.p[1], p.v[1], p.a[1], 0.0, 0.05);
        assert!((pm - q).abs() < 1e-14);
    }

    /// Regression (tracking episode 2083 of the 10 M run): a brake ending 1 ulp above `v_max`
    /// does not make the segments after it part of the brake; an overshoot the brake could
    /// not avoid (the velocity still outside and coming back) does.
    #[test]
    fn absorb_outside_start_only_beyond_the_tolerance() {
        let v_max = 0.9247494592914983;
        let mut p = Profile::start(0.0, v_max + Real::EPSILON, -1e-7);
        p.push(2.2, 0.26);
        p.push(-2.2, 0.5);
        p.absorb_outside_start(-v_max, v_max);
        assert_eq!(p.brake_count, 0);
        assert!(!p.within_limits(-v_max, v_max, -1.0, 1.0));

        let mut q = Profile::start(0.0, 1.2, -1.0);
        q.push(1.0, 0.1);
        q.push(1.0, 0.9);
        q.push(0.0, 1.0);
        q.absorb_outside_start(-1.0, 1.0);
        assert_eq!(q.brake_count, 2, "{:?}", &q.v[..4]);

        // Outside and carried further out: not a brake, and not within the limits.
        let mut r = Profile::start(0.0, 1.2, 0.1);
        r.push(1.0, 0.1);
        r.push(-1.0, 2.0);
        r.absorb_outside_start(-1.0, 1.0);
        assert_eq!(r.brake_count, 0);
        assert!(!r.within_limits(-1.0, 1.0, -1.0, 1.0));

        // Outside below and carried back past the opposite limit, at the segment's end (`u`) or
        // at its interior extremum (`w`): not a brake, and not within the limits.
        let mut u = Profile::start(0.0, -1.1, 2.0);
        u.push(0.0, 1.2);
        u.absorb_outside_start(-1.0, 1.0);
        assert_eq!(u.brake_count, 0, "{:?}", &u.v[..2]);
        assert!(!u.within_limits(-1.0, 1.0, -3.0, 3.0));
        let mut w = Profile::start(0.0, -1.1, 2.2);
        w.push(-1.0, 3.4);
        assert!(w.v[1] < 1.0 && w.v[1] > w.v[0], "{:?}", &w.v[..2]);
        w.absorb_outside_start(-1.0, 1.0);
        assert_eq!(w.brake_count, 0);
        assert!(!w.within_limits(-1.0, 1.0, -3.0, 3.0));
        // Coming back into the band without passing the far limit is still absorbed.
        let mut x = Profile::start(0.0, -1.1, 1.0);
        x.push(-1.0, 1.0);
        x.absorb_outside_start(-1.0, 1.0);
        assert_eq!(x.brake_count, 1, "{:?}", &x.v[..2]);
    }

    /// A used profile restarted in place is the fresh one: equal, same samples, and the same
    /// again after the same segments.
    #[test]
    fn restart_is_start() {
        let mut p = Profile::start(1.0, 2.0, 3.0);
        p.push(1.0, 0.5);
        p.push(-1.0, 0.2);
        p.brake_count = 1;
        p.restart(-0.5, 0.25, -0.125);
        let mut q = Profile::start(-0.5, 0.25, -0.125);
        assert_eq!(p, q);
        assert_eq!(
            (p.duration(), p.end(), p.at(0.3)),
            (q.duration(), q.end(), q.at(0.3))
        );
        for prof in [&mut p, &mut q] {
            prof.push(2.0, 0.1);
            prof.push(0.0, 0.4);
        }
        assert_eq!(p, q);
        assert_eq!(p.at(0.3), q.at(0.3));
    }

    #[test]
    fn extrema_of_a_turn() {
        // v = 1 - t with a = -1: maximum at t = 1, p = 0.5.
        let mut p = Profile::start(0.0, 1.0, -1.0);
        p.push(0.0, 3.0);
        let e = p.extrema(3.0);
        assert!((e.max - 0.5).abs() < 1e-14 && (e.t_max - 1.0).abs() < 1e-14);
        assert!((e.min - (3.0 - 4.5)).abs() < 1e-14 && (e.t_min - 3.0).abs() < 1e-14);
    }
}
