//! Step 1's head / tail families: profiles whose acceleration turns without crossing zero
//! (a first jerk segment to a turning acceleration `a1`, a plateau there, then the
//! time-optimal transition to the target; the tail family is its time reverse).

use super::profile::integrate;
use super::roots::{brent, cubic_roots_in};
use super::step1::{Candidate, Family, PositionProblem, Step1, check};
use super::transition::{Transition, transition};
use crate::Real;

impl PositionProblem {
    /// Head family: `(D, T, transition)` for sign `s`, turning acceleration `a1`, plateau `tp`.
    #[inline]
    pub fn head(&self, s: Real, a1: Real, tp: Real) -> (Real, Real, Real, Transition) {
        let l = &self.lim;
        let tau = (s * (a1 - self.a0) / l.j_max).max(0.0);
        let (p1, v1, _) = integrate(0.0, self.v0, self.a0, s * l.j_max, tau);
        let (p1, v1, _) = integrate(p1, v1, a1, 0.0, tp);
        let tr = transition(v1, a1, self.vf, self.af, l.a_max, l.a_min, l.j_max);
        (p1 + tr.displacement, tau + tp + tr.duration, tau, tr)
    }

    /// `dD/da1` of [`Self::head`] without plateau (`tp = 0`), inside a smooth piece.
    ///
    /// `D = p1(a1) + X(v1(a1), a1)` with `X` the inner transition's displacement, so
    /// `dD/da1 = s·v1/J + X_v·s·a1/J + X_a`. The partials of `X` follow from the sensitivities
    /// of its end state: lengthening segment `k` (end state `(v_k, a_k)`, remaining time
    /// `R_k`) by `δ` moves the end by `δ·(v_k + a_k·R_k + j_k·R_k²/2, a_k + j_k·R_k, j_k)`, a
    /// start change `(δv, δa)` by `(T·δv + T²/2·δa, δv + T·δa, δa)`; the durations re-time so
    /// that the end velocity and acceleration stay (and, with a plateau, so that the first
    /// segment still ends at the limit).
    pub fn head_slope(&self, s: Real, a1: Real) -> Real {
        self.head_with_slope(s, a1).2
    }

    /// `(D, T, dD/da1)` of [`Self::head`] without plateau: one evaluation for both.
    #[inline]
    pub fn head_with_slope(&self, s: Real, a1: Real) -> (Real, Real, Real) {
        let jm = self.lim.j_max;
        let (d, t, tau, tr) = self.head(s, a1, 0.0);
        let (_, v1, _) = integrate(0.0, self.v0, self.a0, s * jm, tau);
        let (xv, xa) = transition_partials(&tr, v1, a1);
        (d, t, s * v1 / jm + xv * s * a1 / jm + xa)
    }
}

/// `(∂X/∂v, ∂X/∂a)` of a transition's displacement `X` with respect to its start state
/// `(v, a)` (see [`PositionProblem::head_slope`]).
fn transition_partials(tr: &Transition, v: Real, a: Real) -> (Real, Real) {
    let t = tr.t;
    let j = tr.j;
    let total = t[0] + t[1] + t[2];
    // End state and remaining time after each segment.
    let (mut vk, mut ak) = (v, a);
    let mut sens = [(0.0, 0.0, 0.0); 3];
    let mut rem = total;
    for k in 0..3 {
        vk += ak * t[k] + 0.5 * j[k] * t[k] * t[k];
        ak += j[k] * t[k];
        rem -= t[k];
        let r = rem.max(0.0);
        sens[k] = (vk + ak * r + 0.5 * j[k] * r * r, ak + j[k] * r, j[k]);
    }
    let start = [(total, 1.0, 0.0), (0.5 * total * total, total, 1.0)];
    let mut out = [0.0; 2];
    for (i, &(ps, vs, as_)) in start.iter().enumerate() {
        let (d0, d1, d2);
        if t[1] > 0.0 {
            // The first segment ends at the limit: `a + j0·t0` fixed.
            d0 = -as_ / j[0];
            d2 = -(as_ + j[0] * d0) / j[2];
            d1 = -(vs + sens[0].1 * d0 + sens[2].1 * d2) / sens[1].1;
        } else {
            // No plateau: `t0`, `t2` re-time to keep the end velocity and acceleration.
            let det = sens[0].1 * j[2] - sens[2].1 * j[0];
            d0 = (-vs * j[2] + sens[2].1 * as_) / det;
            d2 = (-sens[0].1 * as_ + j[0] * vs) / det;
            d1 = 0.0;
        }
        out[i] = ps + sens[0].0 * d0 + sens[1].0 * d1 + sens[2].0 * d2;
    }
    (out[0], out[1])
}

/// Whether the head / tail families can add nothing to the candidates of `s`, shown in
/// closed form when `a0` and `af` do not have opposite signs.
///
/// Take `af = 0` first. The head family then needs `s·a0 < 0` and its first segment stops
/// short of zero; its transition either turns away from zero (and comes back without crossing
/// it) or goes on through zero, and then the whole profile is a zero-cruise peak profile (half
/// 1 up to where the acceleration crosses zero, half 2 the rest). The tail family is the time
/// reverse, and a target acceleration of the sign of `a0` adds only turns on the same side.
/// So every head / tail profile that is not already a peak candidate keeps the acceleration at
/// one sign `σ` (that of `a0`, or of `af` when `a0 = 0`): the velocity runs monotonically from
/// `v0` to `vf` (so `σ·(vf − v0) > 0`) and the displacement lies between `min(v0, vf)·T` and
/// `max(v0, vf)·T`. None exists when these fail; with a target at rest (no blocked intervals
/// needed) none is shorter than the best candidate either when
/// `(|Δp| − p_tol) / max(|v0|, |vf|)` is at least the best duration.
pub(super) fn turns_add_nothing(pb: &PositionProblem, s: &Step1) -> bool {
    if pb.a0 * pb.af < 0.0 {
        return false;
    }
    let sigma = if pb.a0 != 0.0 {
        pb.a0.signum()
    } else {
        pb.af.signum()
    };
    let (v0, vf, dp, tol) = (pb.v0, pb.vf, pb.dp, pb.p_tol);
    if sigma * (vf - v0) <= 0.0 {
        return true;
    }
    if (v0.min(vf) >= 0.0 && dp < -tol) || (v0.max(vf) <= 0.0 && dp > tol) {
        return true;
    }
    if vf != 0.0 || pb.af != 0.0 || s.count == 0 {
        return false;
    }
    let mut best = Real::INFINITY;
    for c in &s.candidates[..s.count] {
        best = best.min(c.duration);
    }
    dp.abs() - tol >= v0.abs().max(vf.abs()) * best * (1.0 + 1e-9)
}

/// Grid cells of the turning-acceleration range of the head / tail families (further split
/// by [`turn_splits`] and at turning points; the plateau range is split exactly, see
/// [`plateau_splits`]).
const TURN_SAMPLES: usize = 4;

/// Slopes `|dD/da1|` at or below this [s²] count as zero when looking for turning points.
const SLOPE_FLOOR: Real = 1e-12;

/// The parameter ranges of the head family of sign `s` (±1): `a1` from `a0` to the returned
/// `hi` without plateau, then (only when `hi` is the acceleration limit) the plateau time at
/// the limit in `[0, tp_end]` (`tp_end ≤ 0`: no plateau range). `None`: no such profile.
///
/// The shape `s, −s, s` with turning accelerations `a1`, `a2` is already in the peak family
/// when the middle segment crosses zero; otherwise `a1` lies on the far side of zero from the
/// limit (needs `s·a0 < 0`) or `a2` on the near side (needs `s·af > 0`).
fn turn_ranges(pb: &PositionProblem, s: Real) -> Option<((Real, Real), Real)> {
    let l = &pb.lim;
    let lim_a = if s > 0.0 { l.a_max } else { l.a_min };
    let (a0s, afs) = (s * pb.a0, s * pb.af);
    if !(a0s < 0.0 || afs > 0.0) {
        return None;
    }
    let hi = if afs > 0.0 { lim_a } else { 0.0 };
    if afs <= 0.0 {
        return Some(((pb.a0, hi), 0.0));
    }
    // The plateau ends where the velocity would leave its limit.
    let (_, v1, _) = integrate(
        0.0,
        pb.v0,
        pb.a0,
        s * l.j_max,
        (s * (lim_a - pb.a0) / l.j_max).max(0.0),
    );
    let v_lim = if s > 0.0 { l.v_max } else { l.v_min };
    let tp_end = (v_lim - lim_a * lim_a.abs() / (2.0 * l.j_max) - v1) / lim_a;
    Some(((pb.a0, hi), tp_end))
}

/// Head-family candidates of `pb` (or, with `tail`, of the reversed problem, stored as tail
/// candidates of the original).
///
/// The turning acceleration `a1` (no plateau) is cut into cells by [`turn_splits`] (a grid of
/// [`TURN_SAMPLES`] cells plus both sides of the continue/turn switch, where `D` jumps); a
/// cell whose end slopes ([`PositionProblem::head_slope`]) differ in sign is split again at
/// the turning point of `D` (Brent on the slope). This is not a proof of monotony: a cell
/// with two turning points and the same end slopes can still hide two roots (none seen on
/// the dense test `every_checked_sign_change_of_the_turn_range_is_a_candidate`). The
/// plateau time at the limit is split into monotone pieces in closed form
/// ([`plateau_splits`]), so no root there is lost. Each root is tested against its
/// closed-form residual before `check`.
pub(super) fn turn_candidates<F: FnMut(Candidate)>(pb: &PositionProblem, tail: bool, out: &mut F) {
    let l = pb.lim;
    for s in [1i8, -1] {
        let sf = Real::from(s);
        let lim_a = if s > 0 { l.a_max } else { l.a_min };
        let fam = if tail {
            Family::Tail(s)
        } else {
            Family::Head(s)
        };
        // The last evaluation `((a1, tp), T, D − Δp)`: a root found by Brent is its last
        // evaluated point, whose duration and residual are then reused.
        let last = core::cell::Cell::new(((Real::NAN, Real::NAN), Real::NAN, Real::NAN));
        let eval = |a1: Real, tp: Real| {
            let (d, t, _, _) = pb.head(sf, a1, tp);
            last.set(((a1, tp), t, d - pb.dp));
            d - pb.dp
        };
        let add = |out: &mut F, a1: Real, tp: Real, orig: &PositionProblem| {
            let (key, t, g) = last.get();
            let (t, g) = if key == (a1, tp) {
                (t, g)
            } else {
                let (d, t, _, _) = pb.head(sf, a1, tp);
                (t, d - pb.dp)
            };
            // Closed-form end test first: `D` is the profile's end position up to rounding
            // far below the tolerance, so a root that misses `Δp` by twice the tolerance (a
            // sign change across a jump of `D`) fails `check` anyway; skip the Profile.
            if g.is_nan() || g.abs() >= 2.0 * pb.p_tol {
                return;
            }
            let c = Candidate {
                family: fam,
                vp: a1,
                tc: tp,
                duration: t,
            };
            if check(orig, &c) {
                out(c);
            }
        };
        let orig = if tail { pb.reversed() } else { *pb };
        let Some(((lo, hi), tp_end)) = turn_ranges(pb, sf) else {
            continue;
        };
        // D − Δp at `a1 = hi` without plateau, the start of the plateau range below.
        let mut at_hi: Option<Real> = None;
        if (hi - lo) * sf > 0.0 {
            let g = |a1: Real| eval(a1, 0.0);
            let slope = |a1: Real| pb.head_slope(sf, a1);
            // One sub-interval `(xa, xb]`: a root where the sign changes.
            let piece = |out: &mut F, xa: Real, ga: Real, xb: Real, gb: Real| {
                if gb == 0.0 {
                    add(out, xb, 0.0, &orig);
                } else if ga != 0.0 && (ga < 0.0) != (gb < 0.0) {
                    let x = brent(g, xa, xb, ga, gb);
                    add(out, x, 0.0, &orig);
                }
            };
            // D − Δp and the slope at one point, from one evaluation of the head profile.
            let g_and_slope = |a1: Real| {
                let (d, t, sl) = pb.head_with_slope(sf, a1);
                last.set(((a1, 0.0), t, d - pb.dp));
                (d - pb.dp, sl)
            };
            let mut sp = [0.0; TURN_SAMPLES + 7];
            let ns = turn_splits(pb, sf, lo, hi, &mut sp);
            let mut xa = lo;
            let (mut ga, mut da) = g_and_slope(xa);
            for k in 0..=ns {
                let xb = if k == ns { hi } else { sp[k] };
                let (gb, db) = g_and_slope(xb);
                // Slopes within rounding of zero (D constant while the inner transition
                // continues) are no turning point.
                if da.abs() > SLOPE_FLOOR && db.abs() > SLOPE_FLOOR && (da < 0.0) != (db < 0.0) {
                    // A turning point of D inside the cell: split there, so that two
                    // roots on either side of it are both seen.
                    let xm = brent(slope, xa, xb, da, db);
                    let gm = g(xm);
                    piece(out, xa, ga, xm, gm);
                    piece(out, xm, gm, xb, gb);
                } else {
                    piece(out, xa, ga, xb, gb);
                }
                xa = xb;
                ga = gb;
                da = db;
            }
            at_hi = Some(ga);
        }
        // Plateau at the limit, up to where the velocity would leave its limit.
        if tp_end > 0.0 {
            let g = |tp: Real| eval(lim_a, tp);
            let mut xa = 0.0;
            // With `afs > 0` the range above ended at `hi = lim_a`.
            let mut ga = at_hi.unwrap_or_else(|| g(xa));
            // Monotone sub-intervals of D(tp), see [`plateau_splits`]: only their ends are
            // evaluated, and each with a sign change holds one root.
            let mut sp = [0.0; 7];
            let ns = plateau_splits(pb, sf, tp_end, &mut sp);
            for i in 0..=ns {
                let xb = if i < ns { sp[i] } else { tp_end };
                let gb = g(xb);
                if gb == 0.0 {
                    add(out, lim_a, xb, &orig);
                } else if ga != 0.0 && (ga < 0.0) != (gb < 0.0) {
                    let x = brent(g, xa, xb, ga, gb);
                    add(out, lim_a, x, &orig);
                }
                xa = xb;
                ga = gb;
            }
        }
    }
}

/// The points strictly between `lo` and `hi` (ordered from `lo`) that split the turning range
/// of the head family of sign `s` into cells: the grid of [`TURN_SAMPLES`] cells, and a point
/// on each side of every switch of the inner transition between continuing and turning
/// (where `D` jumps). Returns the count (≤ `TURN_SAMPLES + 3`).
///
/// With `v1 = v0 + s·(a1² − a0²)/(2J)` the switch is where `vf − v1` equals the direct change
/// `(a1 + af)·|af − a1|/(2J)`; on the branch `σ = sign(af − a1)` that reads
/// `(s − σ)·a1² = 2J·(vf − v0) + s·a0² − σ·af²` (no switch when `σ = s`).
fn turn_splits(pb: &PositionProblem, s: Real, lo: Real, hi: Real, out: &mut [Real]) -> usize {
    let jm = pb.lim.j_max;
    let (a_lo, a_hi) = (lo.min(hi), lo.max(hi));
    let mut n = 0;
    let mut push = |out: &mut [Real], x: Real| {
        if x > a_lo && x < a_hi && n < out.len() {
            out[n] = x;
            n += 1;
        }
    };
    for k in 1..TURN_SAMPLES {
        push(out, lo + (hi - lo) * (k as Real) / (TURN_SAMPLES as Real));
    }
    let sigma = -s;
    let rhs =
        (2.0 * jm * (pb.vf - pb.v0) + s * pb.a0 * pb.a0 - sigma * pb.af * pb.af) / (s - sigma);
    if rhs >= 0.0 {
        let r = rhs.sqrt();
        for x in [r, -r] {
            // The branch holds: `sign(af − x) = σ`.
            if (pb.af - x) * sigma >= 0.0 {
                let gap = 1e-9 * x.abs() + 1e-12;
                push(out, x - gap);
                push(out, x + gap);
            }
        }
    }
    // Insertion sort, in the direction from `lo` to `hi`.
    let dir = if hi >= lo { 1.0 } else { -1.0 };
    for i in 1..n {
        let mut k = i;
        while k > 0 && (out[k - 1] - out[k]) * dir > 0.0 {
            out.swap(k - 1, k);
            k -= 1;
        }
    }
    n
}

/// The points inside `(0, tp_end)` that split `D(tp) = head(s, lim_a, tp).0` into monotone
/// pieces, ascending; returns the count (≤ 7).
///
/// Mirrored by `s` (so that the plateau is at `L = s·lim_a > 0`, the other limit `M > 0`,
/// the target `(Vf, Af)`), the velocity at the plateau's end is `v1 = Vτ + L·tp` and D is the
/// head's displacement plus that of the transition from `(v1, L)` to `(Vf, Af)`; with
/// `X(v)` that transition's displacement, `dD/dtp = v1 + L·X'(v1)`. A start velocity change
/// shifts the segments before the last one and re-times the last one (anchored at the end),
/// so `X' = (T − t_last) − v_last/a_peak` (`v_last` the velocity where the last segment
/// starts, `a_peak` the signed peak acceleration). Three smooth pieces:
/// - the transition continues upward (`Vf − v1 ≥` the direct change): it extends the
///   plateau, and D is constant;
/// - it turns down without plateau, peak `−u`, `u² = (L² + Af²)/2 + J·(v1 − Vf)`: then
///   `J·u·dD/dtp = u³ + 3L/2·u² + (J·Vf + L²/2 − Af²/2)·u + L·(J·Vf − Af²/2)`, a cubic in `u`
///   (monotone in `tp`), split at its roots;
/// - it turns down with a plateau at `−M`: `dD/dtp` is linear in `v1`, zero at
///   `v1 = −L·(L + M)/(2J)`.
///
/// Extra points only cost an evaluation, so every candidate point is kept (the piece
/// boundaries and all the roots, whichever piece they fall in).
fn plateau_splits(pb: &PositionProblem, s: Real, tp_end: Real, out: &mut [Real; 7]) -> usize {
    let l = &pb.lim;
    let jm = l.j_max;
    let (lim_a, other) = if s > 0.0 {
        (l.a_max, l.a_min)
    } else {
        (l.a_min, l.a_max)
    };
    let (big_l, big_m) = (s * lim_a, -s * other);
    let (vf, af) = (s * pb.vf, s * pb.af);
    let (_, v_tau, _) = integrate(
        0.0,
        pb.v0,
        pb.a0,
        s * jm,
        (s * (lim_a - pb.a0) / jm).max(0.0),
    );
    let v_tau = s * v_tau;
    let tp_of = |v1: Real| (v1 - v_tau) / big_l;
    let mut n = 0;
    let mut push = |out: &mut [Real; 7], tp: Real| {
        if tp > 0.0 && tp < tp_end && n < 7 {
            out[n] = tp;
            n += 1;
        }
    };
    // Switch between continuing and turning, where D may jump (the transition does when the
    // turn passes the target acceleration): one point on each side, so that a sign change
    // across the jump is seen (and rejected by its residual) apart from any root beyond it.
    let direct = (big_l + af) * 0.5 * (af - big_l).abs() / jm;
    let t_sw = tp_of(vf - direct);
    let gap = 1e-9 * t_sw.abs() + 1e-12;
    push(out, t_sw - gap);
    push(out, t_sw + gap);
    // Onset of the plateau at −M when turning.
    let h = 0.5 * (big_l * big_l + af * af);
    let v_of_u = |u: Real| vf + (u * u - h) / jm;
    push(out, tp_of(v_of_u(big_m)));
    // Turning with a plateau: the zero of the linear slope.
    push(out, tp_of(-big_l * (big_l + big_m) / (2.0 * jm)));
    // Turning without plateau: the roots of the cubic in u on (0, M).
    let c = [
        big_l * (jm * vf - 0.5 * af * af),
        jm * vf + 0.5 * (big_l * big_l - af * af),
        1.5 * big_l,
        1.0,
    ];
    let mut r = [0.0; 3];
    let nr = cubic_roots_in(&c, 0.0, big_m, &mut r);
    for &u in &r[..nr] {
        push(out, tp_of(v_of_u(u)));
    }
    // Insertion sort (n ≤ 7).
    for i in 1..n {
        let mut k = i;
        while k > 0 && out[k - 1] > out[k] {
            out.swap(k - 1, k);
            k -= 1;
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::super::step1::step1;
    use super::*;

    /// For the head family of the problem and of its reverse (the tail family): the sign
    /// changes of D − Δp on a dense grid of parameter range `range` (0: turning acceleration
    /// without plateau, 1: plateau time at the limit), those whose root passes `check`, and
    /// those of the latter without a candidate of that family in their grid cell (the first
    /// few printed).
    fn dense_turn_misses(range: usize) -> (usize, usize, usize) {
        let mut r = crate::math::SplitMix(17);
        let (mut changes, mut kept, mut missed) = (0, 0, 0);
        for _ in 0..1500 {
            let mut pb = PositionProblem::random(&mut r);
            pb.dp *= 0.3;
            let s = step1(&pb).expect("step 1");
            for (tail, q) in [(false, pb), (true, pb.reversed())] {
                for sg in [1i8, -1] {
                    let sf = Real::from(sg);
                    let fam = if tail {
                        Family::Tail(sg)
                    } else {
                        Family::Head(sg)
                    };
                    let Some(((lo, hi), tp_end)) = turn_ranges(&q, sf) else {
                        continue;
                    };
                    let m = 1000;
                    {
                        let (a, b) = if range == 0 { (lo, hi) } else { (0.0, tp_end) };
                        if (range == 0 && (b - a) * sf <= 0.0) || (range == 1 && b <= 0.0) {
                            continue;
                        }
                        let at = |x: Real| {
                            if range == 0 { (x, 0.0) } else { (hi, x) }
                        };
                        let g = |x: Real| {
                            let (a1, tp) = at(x);
                            q.head(sf, a1, tp).0 - q.dp
                        };
                        let x_of = |i: usize| a + (b - a) * (i as Real) / (m as Real);
                        let mut prev = g(a);
                        for i in 1..=m {
                            let gi = g(x_of(i));
                            if gi != 0.0 && prev != 0.0 && (gi < 0.0) != (prev < 0.0) {
                                changes += 1;
                                let (xa, xb) = (x_of(i - 1), x_of(i));
                                let x = brent(g, xa, xb, prev, gi);
                                let (a1, tp) = at(x);
                                let c = Candidate {
                                    family: fam,
                                    vp: a1,
                                    tc: tp,
                                    duration: q.head(sf, a1, tp).1,
                                };
                                if check(&pb, &c) {
                                    kept += 1;
                                    let (ca, cb) = (xa.min(xb), xa.max(xb));
                                    let hit = s.candidates[..s.count].iter().any(|c| {
                                        let (cx, cy) = if range == 0 {
                                            (c.vp, c.tc)
                                        } else {
                                            (c.tc, c.vp - hi)
                                        };
                                        c.family == fam
                                            && cy.abs() <= 1e-12
                                            && cx >= ca - 1e-12 * (1.0 + ca.abs())
                                            && cx <= cb + 1e-12 * (1.0 + cb.abs())
                                    });
                                    // Skipped families: a duplicate of a candidate's
                                    // profile (see `turns_add_nothing`) or, at rest, no
                                    // shorter than the best.
                                    let skipped_dup = turns_add_nothing(&pb, &s)
                                        && s.candidates[..s.count].iter().any(|o| {
                                            (o.duration - c.duration).abs()
                                                <= 1e-9 * (1.0 + c.duration)
                                                || (pb.vf == 0.0
                                                    && pb.af == 0.0
                                                    && c.duration >= s.t_min())
                                        });
                                    if !hit && !skipped_dup {
                                        missed += 1;
                                        if missed < 4 {
                                            eprintln!(
                                                "{pb:?} {fam:?} range {range}: root {x} missed"
                                            );
                                        }
                                    }
                                }
                            }
                            prev = gi;
                        }
                    }
                }
            }
        }
        (changes, kept, missed)
    }

    #[test]
    fn head_slope_is_the_derivative_of_the_displacement() {
        // Against central differences inside the turning range; points within `h` of a
        // kink of the inner transition (its case switches) may disagree, a few at most.
        let mut r = crate::math::SplitMix(23);
        let (mut checked, mut bad) = (0, 0);
        for _ in 0..3000 {
            let pb = PositionProblem::random(&mut r);
            for sg in [1.0, -1.0] {
                let Some(((lo, hi), _)) = turn_ranges(&pb, sg) else {
                    continue;
                };
                if (hi - lo) * sg <= 0.0 {
                    continue;
                }
                let h = 1e-6 * (hi - lo).abs();
                for f in [0.13, 0.37, 0.61, 0.89] {
                    let x = lo + f * (hi - lo);
                    let d_of = |a1: Real| pb.head(sg, a1, 0.0).0;
                    let fd = (d_of(x + h) - d_of(x - h)) / (2.0 * h);
                    let d = pb.head_slope(sg, x);
                    let tol = 1e-5 * (1.0 + d.abs()) + 1e-13 * (1.0 + d_of(x).abs()) / h;
                    checked += 1;
                    if (fd - d).abs() > tol {
                        bad += 1;
                        if bad < 4 {
                            eprintln!("{pb:?} s {sg} at {x}: finite difference {fd}, slope {d}");
                        }
                    }
                }
            }
        }
        assert!(checked > 4000, "{checked}");
        assert!(bad * 1000 <= checked, "{bad} of {checked} disagree");
    }

    #[test]
    fn every_checked_sign_change_of_the_plateau_range_is_a_candidate() {
        // Exact isolation (monotone pieces from `plateau_splits`); on these problems the
        // 4-point grids of both ranges missed 5 roots before.
        let (changes, kept, missed) = dense_turn_misses(1);
        assert!(changes > 100 && kept > 50, "{changes} {kept}");
        assert_eq!(missed, 0, "{missed} of {kept} checked roots missed");
    }

    #[test]
    fn every_checked_sign_change_of_the_turn_range_is_a_candidate() {
        let (changes, kept, missed) = dense_turn_misses(0);
        assert!(changes > 100 && kept > 50, "{changes} {kept}");
        assert_eq!(missed, 0, "{missed} of {kept} checked roots missed");
    }

    #[test]
    fn skipped_turn_families_add_nothing() {
        // Wherever `turns_add_nothing` skips the head / tail families, running them anyway
        // adds no candidate whose duration is not already a candidate's (a duplicate of a
        // peak profile), and at rest none shorter than the best. Random problems with the
        // target acceleration zero or of the sign of a0, half of them at rest.
        let mut r = crate::math::SplitMix(31);
        let (mut skipped, mut found) = (0, 0);
        for i in 0..6000 {
            let mut pb = PositionProblem::random(&mut r);
            pb.dp *= 0.3;
            match i % 3 {
                0 => pb.af = 0.0,
                1 => pb.af = pb.af.abs().copysign(pb.a0),
                _ => {
                    pb.af = 0.0;
                    pb.vf = 0.0;
                }
            }
            let Some(s) = step1(&pb) else { continue };
            if !turns_add_nothing(&pb, &s) || s.count == 0 {
                continue;
            }
            skipped += 1;
            let mut all = Vec::new();
            turn_candidates(&pb, false, &mut |c| all.push(c));
            turn_candidates(&pb.reversed(), true, &mut |c| all.push(c));
            for c in &all {
                found += 1;
                let dup = s.candidates[..s.count]
                    .iter()
                    .any(|o| (o.duration - c.duration).abs() <= 1e-9 * (1.0 + c.duration));
                let at_rest = pb.vf == 0.0 && pb.af == 0.0;
                assert!(
                    dup || (at_rest && c.duration >= s.t_min()),
                    "{pb:?}: skipped {c:?} (candidates {:?})",
                    &s.candidates[..s.count]
                );
            }
        }
        eprintln!("{skipped} skipped, {found} head / tail candidates in them");
        assert!(skipped > 1000, "{skipped}");
    }
}
