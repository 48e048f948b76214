//! `(sin x, cos x)` for joint angles, without the libm call: every kinematics pass needs one pair
//! per revolute joint, and glibc's `sincos` (≈ 120 instructions with the call) was ~15 % of a
//! 7-joint CRBA. Cody–Waite reduction by π/2 (two-part constant), then Taylor polynomials on
//! |r| ≤ π/4 (truncation < 7e-17) and the quadrant swap; error within a few units in the last
//! place of `f64::sin_cos` (tested below). Arguments with |x| ≥ 1e5 rad, infinities and NaN
//! take `f64::sin_cos`.

use crate::math::Real;

/// 2/π.
const TWO_OVER_PI: Real = std::f64::consts::FRAC_2_PI;
/// First 33 bits of π/2 (so that `k · PIO2_HI` is exact for |k| < 2^20).
const PIO2_HI: Real = Real::from_bits(0x3FF9_21FB_5440_0000);
/// π/2 − `PIO2_HI`.
const PIO2_LO: Real = Real::from_bits(0x3DD0_B461_1A62_6331);
/// 1.5 · 2^52: adding and subtracting it rounds to the nearest integer (|y| < 2^51).
const ROUND: Real = 6_755_399_441_055_744.0;

/// `(sin x, cos x)`. Hot path: no allocation, no call.
#[inline]
pub(crate) fn sin_cos(x: Real) -> (Real, Real) {
    if x.is_nan() || x.abs() >= 1.0e5 {
        return x.sin_cos();
    }
    let k = (x * TWO_OVER_PI + ROUND) - ROUND;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    // sin r = r − r³/3! + … + r¹⁵/15!; cos r = 1 − r²/2! + … + r¹⁶/16!.
    // As r·(1 + r²·p(r²)), so that sin(−0) = −0.
    let s = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0
                    + r2 * (-1.0 / 5040.0
                        + r2 * (1.0 / 362_880.0
                            + r2 * (-1.0 / 39_916_800.0
                                + r2 * (1.0 / 6_227_020_800.0
                                    + r2 * (-1.0 / 1_307_674_368_000.0))))))));
    let c = 1.0
        + r2 * (-0.5
            + r2 * (1.0 / 24.0
                + r2 * (-1.0 / 720.0
                    + r2 * (1.0 / 40_320.0
                        + r2 * (-1.0 / 3_628_800.0
                            + r2 * (1.0 / 479_001_600.0
                                + r2 * (-1.0 / 87_178_291_200.0
                                    + r2 * (1.0 / 20_922_789_888_000.0))))))));
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn worst(xs: impl Iterator<Item = Real>) -> (Real, Real) {
        let mut w: (Real, Real) = (0.0, 0.0);
        for x in xs {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            w.0 = w.0.max((s - s0).abs());
            w.1 = w.1.max((c - c0).abs());
        }
        w
    }

    #[test]
    fn matches_libm_over_joint_ranges_and_beyond() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let small = worst((0..200_000).map(|_| rng.random_range(-7.0..7.0)));
        let large = worst((0..200_000).map(|_| rng.random_range(-9.9e4..9.9e4)));
        // Around every quadrant boundary, where the reduction and the swap meet.
        let edges = worst((-40..40).flat_map(|k| {
            let b = k as Real * std::f64::consts::FRAC_PI_4;
            [b, b.next_up(), b.next_down(), b + 1e-9, b - 1e-9]
        }));
        for (name, (es, ec)) in [("small", small), ("large", large), ("edges", edges)] {
            assert!(es <= 4.5e-16 && ec <= 4.5e-16, "{name}: {es:e} {ec:e}");
        }
        // Exact values and the fallbacks.
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(-0.0).0.is_sign_negative());
        assert_eq!(sin_cos(3.0e5), 3.0e5f64.sin_cos());
        let (s, c) = sin_cos(Real::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(Real::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }
}
