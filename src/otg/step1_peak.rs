//! Step 1's peak family: the displacement `D(vp)`, duration `T(vp)` and slope `D'(vp)` of the
//! two halves, with everything that depends only on the start (target) state and the limits
//! computed once per step-1 call.
//!
//! Each half is the time-optimal transition from its end state `(v0, a0)` to `(vp, 0)`
//! ([`transition`](super::transition::transition) with a zero target acceleration). For a
//! fixed `(v0, a0)` that transition has two directions (up when `vp − v0 ≥ a0·|a0|/(2J)`) and
//! in each direction two shapes (no plateau: peak acceleration `u = √(a0²/2 + J·s·(vp − v0))`;
//! plateau at the limit `L` when `u > L`). The direction's limit, `L²`, the plateau's fixed
//! first and last segment times and `1/J` are constants here; an evaluation picks the
//! direction and shape by two comparisons and runs the same closed form as `transition`
//! (segment `τ` of jerk `j` from `v` to `v'` moves `τ·(v + v')/2 − j·τ³/12`), so it gives the
//! same value up to rounding, at about a third of the instructions. The slope of one half is
//! `s·vp/u + u/(2J)` with `u` its peak acceleration (the limit on a plateau), the closed form
//! of [`HalfSlope`](super::step1::HalfSlope), from the same `u`.
//!
//! [`PeakEval::root`] is step 1's root finder on a monotone interval (bracketed Halley steps on
//! this slope and its derivative, bisection otherwise); the hot path never calls `transition`
//! for a peak profile. [`PeakEval::min_duration`] and [`PeakEval::min_residual`] bound `T` and
//! `D − Δp` on an interval from each half's own shape, [`PeakEval::piece_residual`] bounds
//! `D − Δp` on one smooth piece, so that step 1 can pass over stretches without a root search.

use super::step1::{HalfSlope, PositionProblem, sorted3};
use crate::Real;
use crate::otg::roots::curved_root;
use crate::otg::transition::goes_up;

/// One direction (`s = ±1`) of a half: its constants.
#[derive(Clone, Copy, Debug)]
struct Direction {
    /// `s`.
    s: Real,
    /// Acceleration limit in that direction, mirrored to positive [unit/s²].
    lim: Real,
    /// `lim²`.
    lim2: Real,
    /// `1 / lim`.
    inv_lim: Real,
    /// Velocity change (mirrored) that the two jerk segments of a plateau profile make:
    /// `(2·lim² − a0²)/(2J)` [unit/s].
    plateau_dv: Real,
    /// First segment's duration on a plateau profile, `(lim − s·a0)/J ≥ 0` [s].
    t0_plateau: Real,
    /// Last segment's duration on a plateau profile, `lim/J` [s].
    t2_plateau: Real,
    /// `s·J/12` (the jerk term of the displacement).
    jerk_12: Real,
}

/// One half: the transition from `(v0, a0)` to `(vp, 0)` as a function of `vp`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PeakHalf {
    v0: Real,
    a0: Real,
    jm: Real,
    inv_j: Real,
    /// `a0²/2`.
    h: Real,
    /// Up when `vp − v0 ≥ direct`: `a0·|a0|/(2J)` [unit/s].
    direct: Real,
    up: Direction,
    down: Direction,
}

/// One half at one `vp`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HalfAt {
    /// Displacement [unit].
    pub displacement: Real,
    /// Duration [s].
    pub duration: Real,
    /// `d displacement / d vp` [s] (infinite where the peak acceleration vanishes).
    pub slope: Real,
    /// `d² displacement / d vp²` [s²/unit].
    pub curvature: Real,
}

/// What both halves of one problem share: `1/J`, `J/12` and the reciprocals of the two
/// acceleration limits (the halves mirror the limits, so these four divisions serve both).
#[derive(Clone, Copy, Debug)]
struct Shared {
    jm: Real,
    inv_j: Real,
    j_12: Real,
    /// `(a_max, 1/a_max)` and `(−a_min, 1/(−a_min))`.
    upper: (Real, Real),
    lower: (Real, Real),
}

impl Shared {
    fn new(a_max: Real, a_min: Real, jm: Real) -> Self {
        Self {
            jm,
            inv_j: 1.0 / jm,
            j_12: jm / 12.0,
            upper: (a_max, 1.0 / a_max),
            lower: (-a_min, 1.0 / -a_min),
        }
    }
}

impl PeakHalf {
    /// The half from `(v0, a0)` (`a_min ≤ a0 ≤ a_max`) with the up and down limits
    /// `(lim, 1/lim)` (positive).
    #[inline]
    fn with(v0: Real, a0: Real, up: (Real, Real), down: (Real, Real), c: &Shared) -> Self {
        let inv_j = c.inv_j;
        let direction = |s: Real, (lim, inv_lim): (Real, Real)| Direction {
            s,
            lim,
            lim2: lim * lim,
            inv_lim,
            plateau_dv: (2.0 * lim * lim - a0 * a0) * (0.5 * inv_j),
            t0_plateau: ((lim - s * a0) * inv_j).max(0.0),
            t2_plateau: (lim * inv_j).max(0.0),
            jerk_12: s * c.j_12,
        };
        Self {
            v0,
            a0,
            jm: c.jm,
            inv_j,
            h: 0.5 * a0 * a0,
            direct: a0 * 0.5 * a0.abs() * inv_j,
            up: direction(1.0, up),
            down: direction(-1.0, down),
        }
    }

    /// The half of the negated problem (every velocity and acceleration negated): the same
    /// numbers with the directions exchanged and their signs turned.
    #[inline]
    fn negated(&self) -> Self {
        let turn = |d: &Direction| Direction {
            s: -d.s,
            jerk_12: -d.jerk_12,
            ..*d
        };
        Self {
            v0: -self.v0,
            a0: -self.a0,
            direct: -self.direct,
            up: turn(&self.down),
            down: turn(&self.up),
            ..*self
        }
    }

    /// The minimum (`side = 1`; `side = −1`: the maximum) of this half's displacement on
    /// `[lo, hi]` (`lo ≤ hi`; `∓∞` where not shown). The half is continuous and has four smooth
    /// pieces in `vp`, bounded by the plateau onsets and the change of direction
    /// (`v0 − plateau_dv↓ ≤ v0 + direct ≤ v0 + plateau_dv↑`): down with a plateau, down, up, up
    /// with a plateau. On each its slope is `N/(J·u)` with `u > 0` and `N = n0 + n1·vp`
    /// ([`HalfSlope`](super::step1::HalfSlope): `n0 = L²/2`, `n1 = s·J` on a plateau,
    /// `n0 = (a0²/2 − s·J·v0)/2`, `n1 = 3/2·s·J` without). So the minimum is where the sign of
    /// `N` turns from `−` to `+` (the maximum: from `+` to `−`), an end of the interval counting
    /// as such on its outer side, inside a piece or at a piece boundary; the half is evaluated
    /// there only.
    pub fn extreme_on(&self, lo: Real, hi: Real, side: Real) -> Real {
        let min = |x: Real, y: Real| if x < y { x } else { y };
        // The boundaries (the half's three of `PositionProblem::breakpoints`), kept ascending.
        let [b0, b1, b2] = sorted3(
            self.v0 - self.down.plateau_dv,
            self.turning_velocity(),
            self.v0 + self.up.plateau_dv,
        );
        // `side·N` on each piece, so that the search is always for a minimum of `side·D`.
        let free = |d: &Direction| {
            let n0 = 0.5 * (self.h - self.jm * d.s * self.v0);
            (side * n0, side * 1.5 * d.s * self.jm)
        };
        let plateau = |d: &Direction| (side * 0.5 * d.lim2, side * d.s * self.jm);
        let pieces = [
            (b0, plateau(&self.down)),
            (b1, free(&self.down)),
            (b2, free(&self.up)),
            (hi, plateau(&self.up)),
        ];
        let (mut least, mut found) = (Real::INFINITY, false);
        // Whether the slope of `side·D` just left of the current point is `≤ 0` (at `lo`:
        // taken so).
        let mut falling = true;
        let mut a = lo;
        for (end, (n0, n1)) in pieces {
            let b = min(end, hi);
            // Empty (or NaN) pieces are passed over.
            if b.partial_cmp(&a) != Some(core::cmp::Ordering::Greater) {
                continue;
            }
            let (na, nb) = (n0 + n1 * a, n0 + n1 * b);
            if na.is_nan() || nb.is_nan() {
                return side * Real::NEG_INFINITY;
            }
            if falling && na >= 0.0 {
                least = min(least, side * self.at(a).displacement);
                found = true;
            }
            if na < 0.0 && nb > 0.0 {
                least = min(least, side * self.at(-n0 / n1).displacement);
                found = true;
            }
            falling = nb <= 0.0;
            a = b;
        }
        if falling {
            least = min(least, side * self.at(hi).displacement);
            found = true;
        }
        side * if found { least } else { Real::NEG_INFINITY }
    }

    /// [`Self::extreme_on`] on `[lo, hi]` inside one smooth piece of this half, whose slope
    /// numerator `n0 + n1·vp` ([`HalfSlope`]) the caller has: the half is monotone on each side
    /// of the numerator's zero, so its minimum (`side = 1`) is at that zero where the numerator
    /// turns from `−` to `+`, at an end where it keeps one sign, and at the lower of both ends
    /// where it turns from `+` to `−`. One evaluation (two in the last case), without the piece
    /// search of `extreme_on`.
    #[inline]
    fn extreme_on_piece(&self, lo: Real, hi: Real, (n0, n1): (Real, Real), side: Real) -> Real {
        let (na, nb) = (side * (n0 + n1 * lo), side * (n0 + n1 * hi));
        let d = |x: Real| side * self.at(x).displacement;
        let least = if na >= 0.0 && nb >= 0.0 {
            d(lo)
        } else if na <= 0.0 && nb <= 0.0 {
            d(hi)
        } else if na < 0.0 && nb > 0.0 {
            d((-n0 / n1).clamp(lo, hi))
        } else if na > 0.0 && nb < 0.0 {
            d(lo).min(d(hi))
        } else {
            // NaN: nothing shown.
            Real::NEG_INFINITY
        };
        side * least
    }

    /// The turning velocity `v0 + a0·|a0|/(2J)`: the half is the ramp of its acceleration to
    /// zero alone there, shortest, and changes direction.
    #[inline]
    fn turning_velocity(&self) -> Real {
        self.v0 + self.direct
    }

    /// Displacement, duration, slope and curvature at peak velocity `vp` (the case split of
    /// `transition`: direction, then plateau when `a0²/2 + J·s·(vp − v0) > lim²`).
    #[inline(always)]
    pub fn at(&self, vp: Real) -> HalfAt {
        let dv = vp - self.v0;
        let d = if goes_up(dv, self.direct, self.a0) {
            &self.up
        } else {
            &self.down
        };
        let (b0, dvs) = (d.s * self.a0, d.s * dv);
        let sq = self.h + self.jm * dvs;
        let (t0, t1, t2, peak, inv_peak, rises);
        if sq > d.lim2 {
            t0 = d.t0_plateau;
            t1 = ((dvs - d.plateau_dv) * d.inv_lim).max(0.0);
            t2 = d.t2_plateau;
            peak = d.lim;
            inv_peak = d.inv_lim;
            rises = 0.0;
        } else {
            let ap = sq.max(0.0).sqrt().max(b0.max(0.0));
            t0 = ((ap - b0) * self.inv_j).max(0.0);
            t1 = 0.0;
            t2 = ap * self.inv_j;
            peak = ap;
            inv_peak = 1.0 / ap;
            rises = 1.0;
        }
        let ap_s = d.s * peak;
        let v1 = self.v0 + 0.5 * (self.a0 + ap_s) * t0;
        let v2 = v1 + ap_s * t1;
        let v3 = v2 + 0.5 * ap_s * t2;
        let cubes = (t2 * t2 * t2 - t0 * t0 * t0) * d.jerk_12;
        HalfAt {
            displacement: 0.5 * (t0 * (self.v0 + v1) + t1 * (v1 + v2) + t2 * (v2 + v3)) + cubes,
            duration: t0 + t1 + t2,
            slope: d.s * vp * inv_peak + 0.5 * peak * self.inv_j,
            // Without a plateau `u' = s·J/(2u)`: `(s·vp/u + u/(2J))' = 5/4·s/u − J·vp/(2u³)`;
            // on a plateau `u` is the limit: `s/u`.
            curvature: d.s * inv_peak * (1.0 + 0.25 * rises)
                - rises * 0.5 * self.jm * vp * inv_peak * inv_peak * inv_peak,
        }
    }
}

/// `D(vp) − Δp` and the duration of both halves at one `vp`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PeakAt {
    /// `D(vp) − Δp` [unit].
    pub residual: Real,
    /// `T(vp)` [s].
    pub duration: Real,
    /// `D'(vp)` [s].
    pub slope: Real,
    /// `D''(vp)` [s²/unit].
    pub curvature: Real,
    /// Rounding of `residual`: `ε·(|D1| + |D2| + |Δp|)` [unit].
    pub noise: Real,
}

/// Both halves of the peak family of one problem.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PeakEval {
    h1: PeakHalf,
    h2: PeakHalf,
    dp: Real,
}

impl PeakEval {
    /// Half 1 from `(v0, a0)`, half 2 from `(vf, −af)` with the limits mirrored (as
    /// [`PositionProblem::halves`]).
    pub fn new(pb: &PositionProblem) -> Self {
        let l = &pb.lim;
        let c = Shared::new(l.a_max, l.a_min, l.j_max);
        Self {
            h1: PeakHalf::with(pb.v0, pb.a0, c.upper, c.lower, &c),
            h2: PeakHalf::with(pb.vf, -pb.af, c.lower, c.upper, &c),
            dp: pb.dp,
        }
    }

    /// The evaluator of [`PositionProblem::negated`], without its divisions: `D` and the
    /// slope there at `−vp` are those here at `vp` negated, `T` the same.
    pub fn negated(&self) -> Self {
        Self {
            h1: self.h1.negated(),
            h2: self.h2.negated(),
            dp: -self.dp,
        }
    }

    /// Residual, duration, slope and rounding at `vp` (inlined, so that callers that use
    /// only the residual and duration do not compute the slope).
    #[inline(always)]
    pub fn at(&self, vp: Real) -> PeakAt {
        let (a, b) = (self.h1.at(vp), self.h2.at(vp));
        PeakAt {
            residual: a.displacement + b.displacement - self.dp,
            duration: a.duration + b.duration,
            slope: a.slope + b.slope,
            curvature: a.curvature + b.curvature,
            noise: Real::EPSILON * (a.displacement.abs() + b.displacement.abs() + self.dp.abs()),
        }
    }

    /// A lower bound of `T(vp)` on `[lo, hi]` (`lo ≤ hi`). A half's duration falls while its
    /// peak velocity approaches `v0 + a0·|a0|/(2J)`, where it is the ramp of the acceleration
    /// to zero alone (`|a0|/J`), and rises beyond (every segment time of either direction and
    /// shape grows with the velocity change past that point): its minimum on the interval is
    /// at that velocity clamped into it.
    #[inline]
    pub fn min_duration(&self, lo: Real, hi: Real) -> Real {
        let at = |h: &PeakHalf| h.at(h.turning_velocity().max(lo).min(hi)).duration;
        at(&self.h1) + at(&self.h2)
    }

    /// The least `T(vp)` on `[lo, hi]` (`lo ≤ hi`), from `T` at the ends (`(lo, t_lo)`,
    /// `(hi, t_hi)`; evaluated here where NaN) and at the halves' turning velocities inside.
    /// On each side of its turning velocity a half's duration is concave in `vp` (`(2u − s·a0)/J`
    /// with `u` the square root of a linear function without a plateau, linear with one, the
    /// slopes `1/u` and `1/lim` equal at the plateau's onset), so `T` is concave between
    /// consecutive turning velocities and takes its least value on such a stretch at one of
    /// its ends. Tighter than [`Self::min_duration`] where the halves' durations move opposite
    /// ways (between the turning velocities), at up to four evaluations.
    pub fn least_duration(&self, (lo, t_lo): (Real, Real), (hi, t_hi): (Real, Real)) -> Real {
        let t = |x: Real, t: Real| if t.is_nan() { self.eval(x).1 } else { t };
        let mut least = t(lo, t_lo).min(t(hi, t_hi));
        for h in [&self.h1, &self.h2] {
            let turn = h.turning_velocity();
            if turn > lo && turn < hi {
                least = least.min(self.eval(turn).1);
            }
        }
        least
    }

    /// A lower bound of `D − Δp` on `[lo, hi]` (`lo ≤ hi`), less a rounding margin (positive:
    /// no root there; `−∞` where it shows nothing): the sum of the two halves' minima there
    /// ([`PeakHalf::extreme_on`]).
    pub fn min_residual(&self, lo: Real, hi: Real) -> Real {
        self.residual_bound(
            self.h1.extreme_on(lo, hi, 1.0),
            self.h2.extreme_on(lo, hi, 1.0),
            1.0,
            lo,
            hi,
        )
    }

    /// [`Self::min_residual`] (`side = 1`) or [`Self::max_residual`] (`side = −1`) on
    /// `[lo, hi]` inside one smooth piece of both halves, whose slopes `(s1, s2)` the caller
    /// has (as `peak_roots` for each of its pieces): each half's extreme from its slope
    /// numerator alone ([`PeakHalf::extreme_on_piece`]).
    pub fn piece_residual(
        &self,
        lo: Real,
        hi: Real,
        s: (&HalfSlope, &HalfSlope),
        side: Real,
    ) -> Real {
        self.residual_bound(
            self.h1.extreme_on_piece(lo, hi, (s.0.n0, s.0.n1), side),
            self.h2.extreme_on_piece(lo, hi, (s.1.n0, s.1.n1), side),
            side,
            lo,
            hi,
        )
    }

    /// `m1 + m2 − Δp` on `[lo, hi]` less (`side = 1`, a lower bound) or plus (`side = −1`) a
    /// rounding margin, from the halves' extremes `m1`, `m2` there. The margin is `1e-12` of
    /// the magnitudes plus what a half's direction change does: with `a0 = 0` the half's
    /// displacement grows like `2·|v|·√(|vp − v0|/J)` away from `v0` (`D` has a cusp there), so a
    /// breakpoint rounded by `δ` (an end of the interval, or its place among the half's pieces)
    /// moves the extreme by up to `2·|v|·√(δ/J)`; `δ = 8ε·M` and `|v| ≤ M = max(|lo|, |hi|)`,
    /// for each half (a random problem of `piece_residual_bounds_hold`: 5.2e-9 where the
    /// magnitudes' share alone was 4e-12).
    #[inline]
    fn residual_bound(&self, m1: Real, m2: Real, side: Real, lo: Real, hi: Real) -> Real {
        let big = lo.abs().max(hi.abs());
        let cusp = 4.0 * big * (8.0 * Real::EPSILON * big * self.h1.inv_j).sqrt();
        let margin = 1e-12 * (m1.abs() + m2.abs() + self.dp.abs()) + cusp;
        m1 + m2 - self.dp - side * margin
    }

    /// An upper bound of `D − Δp` on `[lo, hi]`, plus a rounding margin (negative: no root
    /// there; `+∞` where it shows nothing): the sum of the two halves' maxima there. Only the
    /// tests use it: step 1 bounds `D − Δp` from above on single pieces alone, with
    /// [`Self::piece_residual`].
    #[cfg(test)]
    pub fn max_residual(&self, lo: Real, hi: Real) -> Real {
        self.residual_bound(
            self.h1.extreme_on(lo, hi, -1.0),
            self.h2.extreme_on(lo, hi, -1.0),
            -1.0,
            lo,
            hi,
        )
    }

    /// The halves' turning velocities `v0 + a0·|a0|/(2J)` (where each is the ramp of its
    /// acceleration to zero alone, and changes direction), ascending.
    #[inline]
    pub fn turning_velocities(&self) -> (Real, Real) {
        let (x, y) = (self.h1.turning_velocity(), self.h2.turning_velocity());
        if x < y { (x, y) } else { (y, x) }
    }

    /// `(D(vp) − Δp, T(vp))`.
    #[inline]
    pub fn eval(&self, vp: Real) -> (Real, Real) {
        let p = self.at(vp);
        (p.residual, p.duration)
    }

    /// The root `(vp, T(vp))` of `D(vp) = Δp` in `[a, b]`, where `D` is monotone and
    /// `ga = D(a) − Δp`, `gb = D(b) − Δp` have opposite signs: [`curved_root`] with the
    /// closed-form slope and curvature (`D` is smooth on each piece and continuous across
    /// breakpoints). The returned point is the evaluated one of smallest residual (where `D`
    /// is steep, near a vanishing peak acceleration where it grows like a square root, the two
    /// sides of the sign change can differ by more than the rounding).
    pub fn root(&self, a: Real, b: Real, ga: Real, gb: Real) -> (Real, Real) {
        let point = |x: Real| {
            let p = self.at(x);
            (p.residual, p.duration, p.slope, p.curvature, p.noise)
        };
        let (vp, t, _) = curved_root(point, a, b, ga, gb);
        (vp, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negated_eval_is_that_of_the_negated_problem() {
        // Bit for bit (brake hand-over ties included: `vp − v0 = direct` exactly).
        let mut r = crate::math::SplitMix(43);
        for _ in 0..20_000 {
            let mut pb = PositionProblem::random(&mut r);
            if r.uniform() < 0.2 {
                pb.v0 = pb.lim.v_max - pb.a0 * 0.5 * pb.a0.abs() / pb.lim.j_max;
            }
            let (a, b) = (PeakEval::new(&pb.negated()), PeakEval::new(&pb).negated());
            let l = pb.lim;
            for i in 0..=20 {
                let vp = -(l.v_min + (l.v_max - l.v_min) * (i as Real) / 20.0);
                let (x, y) = (a.at(vp), b.at(vp));
                for (u, w) in [
                    (x.residual, y.residual),
                    (x.duration, y.duration),
                    (x.slope, y.slope),
                    (x.noise, y.noise),
                ] {
                    assert!(
                        u.to_bits() == w.to_bits() || (u.is_nan() && w.is_nan()),
                        "{pb:?} at {vp}: {u} vs {w}"
                    );
                }
            }
        }
    }

    #[test]
    fn curvature_is_the_slope_derivative() {
        // The closed-form `D''` equals the central difference of the closed-form slope inside
        // the smooth pieces (points near a breakpoint, where a half changes shape, skipped).
        let mut r = crate::math::SplitMix(47);
        let mut checked = 0;
        for _ in 0..5000 {
            let pb = PositionProblem::random(&mut r);
            let ev = PeakEval::new(&pb);
            let l = pb.lim;
            let mut pts = [0.0; 8];
            let n = pb.breakpoints(&mut pts);
            for i in 1..40 {
                let vp = l.v_min + (l.v_max - l.v_min) * (i as Real) / 40.0;
                let h = 1e-6 * (l.v_max - l.v_min);
                if pts[..n].iter().any(|&b| (b - vp).abs() < 1e3 * h) {
                    continue;
                }
                let c = ev.at(vp).curvature;
                let fd = (ev.at(vp + h).slope - ev.at(vp - h).slope) / (2.0 * h);
                if !(c.is_finite() && fd.is_finite()) {
                    continue;
                }
                assert!(
                    (c - fd).abs() <= 1e-5 * (1.0 + c.abs()),
                    "{pb:?} at {vp}: {c} vs {fd}"
                );
                checked += 1;
            }
        }
        eprintln!("curvature: {checked} points checked");
        assert!(checked > 100_000, "{checked}");
    }

    #[test]
    fn duration_bounds_hold() {
        // On random intervals `T` never falls below `min_duration` (the halves' own least
        // durations) nor below `least_duration` (up to rounding). `min_duration` is within
        // 0.1 % of the least sample on a fifth of them at least (6 632 of 20 000): not vacuous.
        // `least_duration` is `T` at one of the interval's points, so it is the least value,
        // and it is above `min_duration` by more than 0.1 % on two in three (13 359 of
        // 20 000), where the halves' durations move opposite ways.
        let mut r = crate::math::SplitMix(53);
        let (mut tight, mut tighter, mut n) = (0, 0, 0);
        for _ in 0..20_000 {
            let pb = PositionProblem::random(&mut r);
            let ev = PeakEval::new(&pb);
            let l = pb.lim;
            let (x, y) = (r.range([l.v_min, l.v_max]), r.range([l.v_min, l.v_max]));
            let (lo, hi) = (x.min(y), x.max(y));
            let bound = ev.min_duration(lo, hi);
            // The ends' durations given or left to it (NaN), as the scan has them or not.
            let mut given = |x: Real| {
                if r.uniform() < 0.5 {
                    ev.eval(x).1
                } else {
                    Real::NAN
                }
            };
            let (t_lo, t_hi) = (given(lo), given(hi));
            let least_bound = ev.least_duration((lo, t_lo), (hi, t_hi));
            let mut least = Real::INFINITY;
            for i in 0..=200 {
                let vp = lo + (hi - lo) * (i as Real) / 200.0;
                let t = ev.at(vp).duration;
                for b in [bound, least_bound] {
                    assert!(t >= b * (1.0 - 1e-12), "{pb:?} on [{lo}, {hi}]: {t} < {b}");
                }
                least = least.min(t);
            }
            n += 1;
            tight += usize::from(least <= bound * (1.0 + 1e-3));
            tighter += usize::from(least_bound > bound * (1.0 + 1e-3));
        }
        eprintln!(
            "min_duration within 0.1 % of the least sample on {tight} of {n} intervals, \
             least_duration 0.1 % above it on {tighter}"
        );
        assert!(tight * 5 > n, "{tight} of {n}");
        assert!(tighter * 5 > n, "{tighter} of {n}");
    }

    #[test]
    fn displacement_rises_beyond_the_turning_velocities() {
        // Above the larger turning velocity and zero (`extreme_roots`' `c`) and below the
        // smaller one and zero (its `low`) `D` rises with `vp`; `T` rises above and falls below:
        // on random problems, sampled over twice the velocity range beyond each.
        let mut r = crate::math::SplitMix(71);
        let mut inside = 0;
        for _ in 0..20_000 {
            let pb = PositionProblem::random(&mut r);
            let ev = PeakEval::new(&pb);
            let (low, high) = ev.turning_velocities();
            let (c, low) = (high.max(0.0), low.min(0.0));
            // Problems where the shortcut has a range inside the velocity limits.
            inside += usize::from(c < pb.lim.v_max) + usize::from(low > pb.lim.v_min);
            let span = 2.0 * (pb.lim.v_max - pb.lim.v_min);
            for (from, to, t_sign) in [(c, c + span, 1.0), (low - span, low, -1.0)] {
                let mut before = ev.at(from);
                for i in 1..=200 {
                    let p = ev.at(from + (to - from) * (i as Real) / 200.0);
                    let slack = 1e-12 * (p.residual.abs() + pb.dp.abs() + 1.0);
                    assert!(
                        p.residual >= before.residual - slack,
                        "{pb:?}: D falls at {i} of [{from}, {to}]"
                    );
                    assert!(
                        t_sign * (p.duration - before.duration)
                            >= -1e-12 * p.duration.max(before.duration),
                        "{pb:?}: T turns at {i} of [{from}, {to}]"
                    );
                    before = p;
                }
            }
        }
        // The ranges tested are those the shortcuts search: 38 823 of the 40 000 reach inside
        // the velocity limits.
        eprintln!("turning velocities: {inside} of 40 000 ranges inside the limits");
        assert!(inside > 30_000, "{inside}");
    }

    #[test]
    fn peak_eval_equals_the_transitions() {
        // On random problems and peak velocities across the whole velocity range (every
        // direction and shape of both halves): the residual and duration equal those of
        // `PositionProblem::eval` (two calls of `transition`) within a few ulp of the
        // magnitudes, and the slope equals the closed form of `HalfSlope` (`slope`).
        let mut r = crate::math::SplitMix(41);
        let mut plateaus = 0;
        for _ in 0..5000 {
            let pb = PositionProblem::random(&mut r);
            let ev = PeakEval::new(&pb);
            let l = pb.lim;
            for i in 0..=20 {
                let vp = l.v_min + (l.v_max - l.v_min) * (i as Real) / 20.0;
                let (d, t) = pb.eval(vp);
                let p = ev.at(vp);
                let (h1, h2) = pb.halves(vp);
                plateaus += usize::from(h1.t[1] > 0.0) + usize::from(h2.t[1] > 0.0);
                // The rounding of the segment sums: velocities times durations.
                let speed = pb.v0.abs() + pb.vf.abs() + 2.0 * vp.abs() + (l.a_max - l.a_min) * t;
                let scale = speed * t + pb.dp.abs();
                assert!(
                    (p.residual - (d - pb.dp)).abs() <= 8.0 * Real::EPSILON * scale,
                    "{pb:?} at {vp}: {} vs {}",
                    p.residual,
                    d - pb.dp
                );
                assert!(
                    (p.duration - t).abs() <= 8.0 * Real::EPSILON * t,
                    "{pb:?} at {vp}: {} vs {t}",
                    p.duration
                );
                let s = pb.slope(vp);
                if s.is_finite() {
                    assert!(
                        (p.slope - s).abs() <= 1e-9 * (1.0 + s.abs()),
                        "{pb:?} at {vp}: slope {} vs {s}",
                        p.slope
                    );
                }
            }
        }
        assert!(plateaus > 10_000, "{plateaus}");
    }
}
