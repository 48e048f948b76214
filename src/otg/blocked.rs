//! Blocked duration intervals of one DOF from its step-1 candidates: the durations between the
//! second and third, and the fourth and fifth, distinct candidate durations, for which no
//! profile of the DOF exists (only with a moving or accelerating target).
//!
//! ## A target at rest has none, whatever the start
//! With `vf = af = 0` no interval is computed, also when the start moves or accelerates (or
//! brakes first). That is not a gap: if a profile reaches the target at rest after `T`, the
//! same profile followed by a rest at the target (zero jerk, `v = a = 0`, inside every limit
//! since `v_min < 0 < v_max`, `a_min < 0 < a_max`) reaches it after any `T' > T` too, so every
//! duration from `t_min` on has a profile. A moving target has no such rest to append, and
//! that is where blocked intervals come from.
//!
//! The intervals are not used to exclude durations: with an even number of distinct candidate
//! durations the pairing is off (DOF 0 of the README's slow closed-loop input: 0.1028,
//! 0.1086, 0.1097 and 0.2889 s give the interval (0.1086, 0.1097), while 0.178–0.219 s are
//! blocked too), and the
//! synchronization loop tests each duration with the closed-form bound of `step2_bound`
//! instead, which is exact where it speaks.

use super::step1::{MAX_CANDIDATES, PositionProblem, Step1};

/// Fills `s.blocked` from the candidates of `s`.
pub(crate) fn blocked_intervals(pb: &PositionProblem, s: &mut Step1) {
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
}
