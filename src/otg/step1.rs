//! Step 1 (position interface): the time-optimal profile of one DOF, and its blocked
//! duration intervals.
//!
//! Every profile is written as *half 1* (the time-optimal velocity transition from the start
//! state `(v0, a0)` to a peak velocity `vp` at zero acceleration), an optional cruise at `vp`,
//! and *half 2* (the time-optimal transition from `(vp, 0)` to the target `(vf, af)`, computed
//! backwards in time). The displacement `D(vp)` of the two halves is a continuous, piecewise
//! smooth function of `vp`; its breakpoints are where a half changes direction or starts an
//! acceleration plateau. Step 1 candidates are the roots of `D(vp) = Δp` on `[v_min, v_max]`
//! (found per smooth piece by bracketing on a small fixed grid and bounded Brent iterations)
//! and the cruises at `v_max` / `v_min` when `D` there falls short. The shortest candidate is
//! time-optimal; the others give the blocked intervals (durations for which no profile exists).

use super::input::Limits;
use super::roots::brent;
use super::transition::{Transition, transition};
use crate::Real;

/// Largest number of step-1 candidates kept.
pub(crate) const MAX_CANDIDATES: usize = 12;

/// Interior sample fractions of every smooth piece of `D(vp)`.
const PIECE_SAMPLES: [Real; 3] = [0.25, 0.5, 0.75];

/// The position problem of one DOF after the brake.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PositionProblem {
    pub v0: Real,
    pub a0: Real,
    pub vf: Real,
    pub af: Real,
    /// Displacement still to go after the brake [unit].
    pub dp: Real,
    pub lim: Limits,
}

/// A profile of the family: peak velocity and cruise time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Candidate {
    /// Peak velocity [unit/s].
    pub vp: Real,
    /// Cruise time at `vp` [s].
    pub tc: Real,
    /// Total duration (without brake) [s].
    pub duration: Real,
}

impl PositionProblem {
    /// The two halves for peak velocity `vp`.
    #[inline]
    pub fn halves(&self, vp: Real) -> (Transition, Transition) {
        let l = &self.lim;
        let h1 = transition(self.v0, self.a0, vp, 0.0, l.a_max, l.a_min, l.j_max);
        let h2 = transition(self.vf, -self.af, vp, 0.0, -l.a_min, -l.a_max, l.j_max);
        (h1, h2)
    }

    /// `(D(vp), T(vp))`: displacement and duration of the two halves.
    #[inline]
    pub fn eval(&self, vp: Real) -> (Real, Real) {
        let (h1, h2) = self.halves(vp);
        (h1.displacement + h2.displacement, h1.duration + h2.duration)
    }

    /// The sorted breakpoints of `D` inside `(v_min, v_max)`, with both ends; returns the count.
    pub fn breakpoints(&self, out: &mut [Real; 8]) -> usize {
        let l = &self.lim;
        let j2 = 2.0 * l.j_max;
        let (v0, a0, vf, af) = (self.v0, self.a0, self.vf, self.af);
        let inner = [
            v0 + a0 * a0.abs() / j2,
            v0 + (2.0 * l.a_max * l.a_max - a0 * a0) / j2,
            v0 - (2.0 * l.a_min * l.a_min - a0 * a0) / j2,
            vf - af * af.abs() / j2,
            vf + (2.0 * l.a_min * l.a_min - af * af) / j2,
            vf - (2.0 * l.a_max * l.a_max - af * af) / j2,
        ];
        out[0] = l.v_min;
        let mut n = 1;
        for x in inner {
            if x > l.v_min && x < l.v_max {
                out[n] = x;
                n += 1;
            }
        }
        out[n] = l.v_max;
        n += 1;
        // Insertion sort (n ≤ 8).
        for i in 1..n {
            let mut k = i;
            while k > 0 && out[k - 1] > out[k] {
                out.swap(k - 1, k);
                k -= 1;
            }
        }
        n
    }
}

/// The result of step 1 for one DOF.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Step1 {
    pub candidates: [Candidate; MAX_CANDIDATES],
    pub count: usize,
    /// Index of the time-optimal candidate.
    pub best: usize,
    /// Blocked open intervals `(lo, hi)` of the duration (without brake) [s].
    pub blocked: [(Real, Real); 2],
    pub blocked_count: usize,
}

impl Step1 {
    /// Time-optimal duration (without brake) [s].
    pub fn t_min(&self) -> Real {
        self.candidates[self.best].duration
    }

    fn add(&mut self, c: Candidate) {
        if !(c.duration.is_finite() && c.duration >= 0.0 && c.tc >= 0.0) {
            return;
        }
        for k in 0..self.count {
            let o = &self.candidates[k];
            let scale = 1.0 + o.vp.abs();
            if (o.vp - c.vp).abs() <= 1e-12 * scale && (o.tc - c.tc).abs() <= 1e-12 * (1.0 + o.tc) {
                return;
            }
        }
        if self.count < MAX_CANDIDATES {
            self.candidates[self.count] = c;
            self.count += 1;
        }
    }
}

/// Step 1 for one DOF; `None` when no candidate was found (numerical failure).
pub(crate) fn step1(pb: &PositionProblem) -> Option<Step1> {
    let mut s = Step1::default();
    let l = pb.lim;
    let dp = pb.dp;

    let mut pts = [0.0; 8];
    let n = pb.breakpoints(&mut pts);
    let g = |x: Real| pb.eval(x).0 - dp;

    // Cruise candidates at the velocity limits.
    let (d_hi, t_hi) = pb.eval(l.v_max);
    if d_hi < dp {
        let tc = (dp - d_hi) / l.v_max;
        s.add(Candidate {
            vp: l.v_max,
            tc,
            duration: t_hi + tc,
        });
    }
    let (d_lo, t_lo) = pb.eval(l.v_min);
    if d_lo > dp {
        let tc = (dp - d_lo) / l.v_min;
        s.add(Candidate {
            vp: l.v_min,
            tc,
            duration: t_lo + tc,
        });
    }

    // Roots of D(vp) = Δp, piece by piece.
    let mut xa = pts[0];
    let mut ga = d_lo - dp;
    let root = |s: &mut Step1, x: Real| {
        let (_, t) = pb.eval(x);
        s.add(Candidate {
            vp: x,
            tc: 0.0,
            duration: t,
        });
    };
    if ga == 0.0 {
        root(&mut s, xa);
    }
    for k in 0..n - 1 {
        let (lo, hi) = (pts[k], pts[k + 1]);
        let w = hi - lo;
        for i in 0..=PIECE_SAMPLES.len() {
            let xb = if i < PIECE_SAMPLES.len() {
                lo + PIECE_SAMPLES[i] * w
            } else {
                hi
            };
            let gb = if xb == l.v_max { d_hi - dp } else { g(xb) };
            if gb == 0.0 {
                root(&mut s, xb);
            } else if (ga < 0.0 && gb > 0.0) || (ga > 0.0 && gb < 0.0) {
                let x = brent(g, xa, xb, ga, gb);
                root(&mut s, x);
            }
            xa = xb;
            ga = gb;
        }
    }

    if s.count == 0 {
        return None;
    }
    let mut best = 0;
    for k in 1..s.count {
        if s.candidates[k].duration < s.candidates[best].duration {
            best = k;
        }
    }
    s.best = best;

    // Blocked intervals: only with a moving or accelerating target.
    if pb.vf != 0.0 || pb.af != 0.0 {
        let mut d = [0.0; MAX_CANDIDATES];
        let mut m = 0;
        for k in 0..s.count {
            d[m] = s.candidates[k].duration;
            m += 1;
        }
        let d = &mut d[..m];
        d.sort_unstable_by(|x, y| x.total_cmp(y));
        let mut u = [0.0; MAX_CANDIDATES];
        let mut nu = 0;
        for &x in d.iter() {
            if nu == 0 || x - u[nu - 1] > 1e-12 * (1.0 + x) {
                u[nu] = x;
                nu += 1;
            }
        }
        if nu >= 3 {
            s.blocked[0] = (u[1], u[2]);
            s.blocked_count = 1;
        }
        if nu >= 5 {
            s.blocked[1] = (u[3], u[4]);
            s.blocked_count = 2;
        }
    }
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Limits {
        Limits {
            v_max: 1.0,
            v_min: -1.0,
            a_max: 1.0,
            a_min: -1.0,
            j_max: 1.0,
        }
    }

    #[test]
    fn rest_to_rest_unit_limits() {
        let pb = PositionProblem {
            v0: 0.0,
            a0: 0.0,
            vf: 0.0,
            af: 0.0,
            dp: 1.0,
            lim: unit(),
        };
        let s = step1(&pb).unwrap();
        assert!((s.t_min() - 3.174_802_103_9).abs() < 1e-9, "{}", s.t_min());
    }

    #[test]
    fn long_move_cruises() {
        // 0 → 10 with v = a = j = 1: 2 s up, 2 s down (2 units), cruise 8 s.
        let pb = PositionProblem {
            v0: 0.0,
            a0: 0.0,
            vf: 0.0,
            af: 0.0,
            dp: 10.0,
            lim: unit(),
        };
        let s = step1(&pb).unwrap();
        assert!((s.t_min() - 12.0).abs() < 1e-12, "{}", s.t_min());
    }
}
