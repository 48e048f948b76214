//! The brake pre-trajectory: brings a state that is outside the limits (or must leave them,
//! because its acceleration carries the velocity past a limit) back inside, as fast as the jerk
//! allows, before step 1 plans the main profile.
//!
//! Position interface: (1) an acceleration outside `[a_min, a_max]` is brought to the limit at
//! full jerk; (2) if the velocity is above `v_max`, or will be once the acceleration is brought
//! to zero (`v + a|a|/(2J) > v_max`), the jerk stays at `-J` until the acceleration reaches
//! `a_min` and the acceleration stays there, until the velocity is back at `v_max` with a
//! non-positive acceleration (and never so long that `v - a²/(2J)` falls below `v_min`);
//! mirrored for `v_min`. A velocity above `v_max` whose rest velocity `v − a²/(2J)` is already
//! below `v_min` must dip below `v_min` whatever the jerk: it gets the mirrored brake (`+J` until
//! the velocity is back up at `v_min`), as the peer does. Velocity interface: only (1).

use super::input::Limits;
use crate::Real;

/// Up to three brake segments `(jerk, duration)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Brake {
    pub seg: [(Real, Real); 3],
    pub count: usize,
}

impl Brake {
    fn push(&mut self, j: Real, t: Real, v: &mut Real, a: &mut Real) {
        if t > 0.0 && self.count < 3 {
            self.seg[self.count] = (j, t);
            self.count += 1;
            *v += t * (*a + 0.5 * j * t);
            *a += j * t;
        }
    }
}

#[allow(clippy::too_many_arguments)]
/// Velocity brake towards `v_max` for the up case (`s = 1`), or mirrored (`s = -1`), in the
/// mirrored frame where the limits are `v_hi` (to get under), `v_lo` and `a_lo < 0`.
fn velocity_brake(
    b: &mut Brake,
    s: Real,
    v: &mut Real,
    a: &mut Real,
    v_hi: Real,
    v_lo: Real,
    a_lo: Real,
    jm: Real,
) {
    // Mirrored state.
    let (w, c) = (s * *v, s * *a);
    let rest = w + c * c.abs() / (2.0 * jm);
    if !(w > v_hi || rest > v_hi) {
        return;
    }
    let t_to_a_lo = ((c - a_lo) / jm).max(0.0);
    let t_to_v_hi = (c + (c * c + 2.0 * jm * (w - v_hi)).max(0.0).sqrt()) / jm;
    let t_to_rest_lo = c / jm + (0.5 * c * c + jm * (w - v_lo)).max(0.0).sqrt() / jm;
    let t_stop = t_to_v_hi.min(t_to_rest_lo);
    let mut mb = Brake::default();
    let (mut mw, mut mc) = (w, c);
    if t_stop <= t_to_a_lo {
        mb.push(-jm, t_stop, &mut mw, &mut mc);
    } else {
        mb.push(-jm, t_to_a_lo, &mut mw, &mut mc);
        // Plateau at a_lo until v = v_hi, or until the rest velocity would reach v_lo.
        let t_hi = (mw - v_hi) / -a_lo;
        let t_lo = (mw - (v_lo + a_lo * a_lo / (2.0 * jm))) / -a_lo;
        let t1 = t_hi.min(t_lo).max(0.0);
        mb.push(0.0, t1, &mut mw, &mut mc);
    }
    for k in 0..mb.count {
        let (j, t) = mb.seg[k];
        b.push(s * j, t, v, a);
    }
}

/// The brake segments for a start state `(v, a)`; returns the brake and the state after it.
#[inline]
pub(crate) fn brake(v0: Real, a0: Real, lim: &Limits, position: bool) -> (Brake, Real, Real) {
    let mut b = Brake::default();
    let (mut v, mut a) = (v0, a0);
    let jm = lim.j_max;
    if a > lim.a_max {
        b.push(-jm, (a - lim.a_max) / jm, &mut v, &mut a);
        a = lim.a_max;
    } else if a < lim.a_min {
        b.push(jm, (lim.a_min - a) / jm, &mut v, &mut a);
        a = lim.a_min;
    }
    if position {
        let rest = v + a * a.abs() / (2.0 * jm);
        // A velocity above v_max whose rest velocity is already below v_min must dip below
        // v_min whatever the jerk: that is the mirrored brake (back up to v_min), not the
        // brake towards v_max (brake 15893 of the 400 000-case run took 7 % longer).
        if rest > lim.v_max || (v > lim.v_max && rest >= lim.v_min) {
            velocity_brake(
                &mut b, 1.0, &mut v, &mut a, lim.v_max, lim.v_min, lim.a_min, jm,
            );
        } else if v < lim.v_min || rest < lim.v_min {
            velocity_brake(
                &mut b, -1.0, &mut v, &mut a, -lim.v_min, -lim.v_max, -lim.a_max, jm,
            );
        }
    }
    (b, v, a)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIM: Limits = Limits {
        v_max: 1.0,
        v_min: -1.0,
        a_max: 1.0,
        a_min: -1.0,
        j_max: 1.0,
    };

    fn inside(v: Real, a: Real) -> bool {
        let rest = v + a * a.abs() / 2.0;
        (-1.0 - 1e-12..=1.0 + 1e-12).contains(&v)
            && a.abs() <= 1.0 + 1e-12
            && rest.abs() <= 1.0 + 1e-12
    }

    /// Regression (brake case 15893 of the 400 000-case run): above `v_max` and decelerating
    /// so hard that the velocity must dip below `v_min`; the brake is the mirrored one (`+J`
    /// until the velocity is back at `v_min`), not the brake towards `v_max` (none).
    #[test]
    fn above_v_max_dipping_below_v_min() {
        let lim = Limits {
            a_max: 3.0,
            a_min: -3.0,
            ..LIM
        };
        let (b, v, a) = brake(1.2, -2.5, &lim, true);
        assert_eq!(b.count, 1);
        assert!(b.seg[0].0 > 0.0);
        assert!((v - lim.v_min).abs() < 1e-12 && a > 0.0, "{v} {a}");
        let rest = v + a * a.abs() / (2.0 * lim.j_max);
        assert!(rest <= lim.v_max + 1e-12, "{rest}");
    }

    #[test]
    fn no_brake_inside() {
        let (b, v, a) = brake(0.3, 0.2, &LIM, true);
        assert_eq!(b.count, 0);
        assert_eq!((v, a), (0.3, 0.2));
    }

    #[test]
    fn brakes_back_inside() {
        for (v0, a0) in [
            (2.0, 0.0),
            (0.9, 0.8),
            (-3.0, 2.0),
            (0.0, 3.0),
            (1.5, -1.5),
            (-0.8, -0.9),
        ] {
            let (b, v, a) = brake(v0, a0, &LIM, true);
            assert!(b.count > 0, "{v0} {a0}");
            assert!(inside(v, a), "{v0} {a0} -> {v} {a}");
        }
    }
}
