//! Blocked duration intervals of one DOF from its step-1 candidates: the durations between the
//! second and third, and the fourth and fifth, distinct candidate durations, for which no
//! profile of the DOF exists (only with a moving or accelerating target; at rest every
//! duration from `t_min` on is reachable).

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
