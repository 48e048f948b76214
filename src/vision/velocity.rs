//! Target velocity by a low-pass filtered difference (the paper's estimator).
//!
//! Each new valid position gives the raw difference `u_k = (p_k − p_{k−1}) / (t_k − t_{k−1})`,
//! filtered by the first-order low pass `v_k = α v_{k−1} + (1 − α) u_k`.
//!
//! **Noise figure.** With white position noise of standard deviation `σ_p` per axis and a
//! constant period `T`, the steady-state standard deviation of `v` per axis is
//!
//! ```text
//! σ_v = (σ_p / T) · (1 − α) · √(2 / (1 + α))
//! ```
//!
//! ([`LowPassVelocity::noise_std`]). For a ball in uniform motion the estimate is unbiased once
//! the start-up transient (time constant `T / (1 − α)`) has decayed; a change of velocity is
//! followed with the lag `α T / (1 − α)`. Default `α = 0.85`: at 60 Hz, σ_v ≈ 9.2 · σ_p [1/s]
//! and a lag of 94 ms.

use nalgebra::Vector3;

use crate::Real;

/// Low-pass filtered difference of successive positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LowPassVelocity {
    alpha: Real,
    max_gap: Real,
    last: Option<(Real, Vector3<Real>)>,
    velocity: Vector3<Real>,
    primed: bool,
}

impl LowPassVelocity {
    /// A filter with smoothing factor `alpha` ∈ [0, 1) and the longest gap between samples
    /// `max_gap` [s] after which the filter restarts.
    ///
    /// Out-of-range `alpha` is clamped into [0, 0.999]; a non-positive `max_gap` means 1 s.
    pub fn new(alpha: Real, max_gap: Real) -> Self {
        let alpha = if alpha.is_finite() {
            alpha.clamp(0.0, 0.999)
        } else {
            0.85
        };
        let max_gap = if max_gap.is_finite() && max_gap > 0.0 {
            max_gap
        } else {
            1.0
        };
        Self {
            alpha,
            max_gap,
            last: None,
            velocity: Vector3::zeros(),
            primed: false,
        }
    }

    /// The smoothing factor α.
    pub fn alpha(&self) -> Real {
        self.alpha
    }

    /// Steady-state standard deviation of the estimate per axis [m/s] for white position
    /// noise `sigma_p` [m] sampled every `period` [s] (see the module docs).
    pub fn noise_std(alpha: Real, sigma_p: Real, period: Real) -> Real {
        (sigma_p / period) * (1.0 - alpha) * (2.0 / (1.0 + alpha)).sqrt()
    }

    /// Feeds a valid position `p` [m] measured at `t` [s]; returns the velocity estimate [m/s].
    ///
    /// The first sample (or the first after a gap longer than `max_gap`, or a non-increasing
    /// time) gives zero velocity; the second initializes the filter with the raw difference.
    /// Does not allocate.
    pub fn update(&mut self, t: Real, p: Vector3<Real>) -> Vector3<Real> {
        match self.last {
            Some((t0, p0)) if t > t0 && t - t0 <= self.max_gap => {
                let raw = (p - p0) / (t - t0);
                self.velocity = if self.primed {
                    self.velocity * self.alpha + raw * (1.0 - self.alpha)
                } else {
                    raw
                };
                self.primed = true;
            }
            _ => {
                self.velocity = Vector3::zeros();
                self.primed = false;
            }
        }
        self.last = Some((t, p));
        self.velocity
    }

    /// The current estimate [m/s] (zero until two samples have been seen).
    pub fn velocity(&self) -> Vector3<Real> {
        self.velocity
    }

    /// Whether the estimate is based on at least one difference.
    pub fn is_primed(&self) -> bool {
        self.primed
    }

    /// Forgets all samples.
    pub fn reset(&mut self) {
        self.last = None;
        self.velocity = Vector3::zeros();
        self.primed = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_motion_without_noise_is_exact() {
        let mut f = LowPassVelocity::new(0.9, 0.1);
        let v = Vector3::new(0.3, -0.2, 0.1);
        let mut est = Vector3::zeros();
        for k in 0..10 {
            let t = k as Real / 60.0;
            est = f.update(t, v * t);
        }
        assert!((est - v).norm() < 1e-12, "{est:?}");
    }

    #[test]
    fn gap_restarts_the_filter() {
        let mut f = LowPassVelocity::new(0.5, 0.05);
        f.update(0.0, Vector3::zeros());
        f.update(0.01, Vector3::new(0.01, 0.0, 0.0));
        assert!(f.is_primed());
        let v = f.update(1.0, Vector3::new(5.0, 0.0, 0.0));
        assert_eq!(v, Vector3::zeros());
        assert!(!f.is_primed());
    }

    #[test]
    fn noise_formula_matches_white_noise_simulation() {
        // Deterministic pseudo-noise from a linear congruential generator (Box–Muller).
        let mut state: u64 = 12345;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as Real + 0.5) / (1u64 << 53) as Real
        };
        let (alpha, sigma, period) = (0.85, 0.004, 1.0 / 60.0);
        let mut f = LowPassVelocity::new(alpha, 1.0);
        let (mut sum_sq, mut count) = (0.0, 0);
        for k in 0..20000 {
            let n = (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
            let v = f.update(k as Real * period, Vector3::new(sigma * n, 0.0, 0.0));
            if k > 200 {
                sum_sq += v.x * v.x;
                count += 1;
            }
        }
        let measured = (sum_sq / count as Real).sqrt();
        let predicted = LowPassVelocity::noise_std(alpha, sigma, period);
        assert!(
            (measured / predicted - 1.0).abs() < 0.05,
            "{measured} vs {predicted}"
        );
    }
}
