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
//!
//! The alternative, [`KalmanVelocity`], is a constant-velocity Kalman filter per axis (state
//! position and velocity, white-acceleration process noise of spectral density `q`, position
//! measurement noise `σ_p`); its noise figure is the steady-state velocity standard deviation
//! `√P_vv` of the Riccati recursion ([`KalmanVelocity::noise_std`]), which for a matched
//! filter is what the estimate's error has. Pick it with [`VelocityEstimator`].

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

/// Which velocity estimator the tracker runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VelocityEstimator {
    /// The paper's low-pass filtered difference ([`LowPassVelocity`]).
    LowPass {
        /// smoothing factor α ∈ [0, 1) [-]
        alpha: Real,
    },
    /// A constant-velocity Kalman filter per axis ([`KalmanVelocity`]).
    Kalman {
        /// white-acceleration spectral density q [m²/s³]
        acceleration_noise: Real,
        /// position measurement noise σ_p [m]
        position_noise: Real,
    },
}

impl Default for VelocityEstimator {
    fn default() -> Self {
        VelocityEstimator::LowPass { alpha: 0.85 }
    }
}

/// Constant-velocity Kalman filter, one per base axis (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KalmanVelocity {
    q: Real,
    r: Real,
    max_gap: Real,
    last_time: Option<Real>,
    /// per axis: position, velocity
    x: [[Real; 2]; 3],
    /// per axis: covariance [[pp, pv], [pv, vv]]
    p: [[Real; 3]; 3],
}

impl KalmanVelocity {
    /// A filter with process noise `acceleration_noise` q [m²/s³] and measurement noise
    /// `position_noise` σ_p [m], restarting after gaps longer than `max_gap` [s].
    /// Non-positive or non-finite values are replaced by q = 1, σ_p = 5 mm, gap 1 s.
    pub fn new(acceleration_noise: Real, position_noise: Real, max_gap: Real) -> Self {
        let ok = |v: Real| v.is_finite() && v > 0.0;
        Self {
            q: if ok(acceleration_noise) {
                acceleration_noise
            } else {
                1.0
            },
            r: if ok(position_noise) {
                position_noise * position_noise
            } else {
                2.5e-5
            },
            max_gap: if ok(max_gap) { max_gap } else { 1.0 },
            last_time: None,
            x: [[0.0; 2]; 3],
            p: [[0.0; 3]; 3],
        }
    }

    /// Steady-state velocity standard deviation per axis [m/s] for period `period` [s]
    /// (the Riccati recursion iterated to convergence).
    pub fn noise_std(acceleration_noise: Real, position_noise: Real, period: Real) -> Real {
        let mut f = Self::new(acceleration_noise, position_noise, 10.0 * period);
        let mut t = 0.0;
        f.update(t, Vector3::zeros());
        let mut vv = Real::INFINITY;
        for _ in 0..10_000 {
            t += period;
            f.update(t, Vector3::zeros());
            let next = f.p[0][2];
            if (next - vv).abs() <= 1e-15 * next.abs() {
                break;
            }
            vv = next;
        }
        f.p[0][2].sqrt()
    }

    /// Feeds a valid position `p` [m] measured at `t` [s]; returns the velocity estimate
    /// [m/s]. The first sample (or after a gap) starts the filter at zero velocity with a
    /// velocity variance of (10 m/s)². Does not allocate.
    pub fn update(&mut self, t: Real, p: Vector3<Real>) -> Vector3<Real> {
        match self.last_time {
            Some(t0) if t > t0 && t - t0 <= self.max_gap => {
                let dt = t - t0;
                for k in 0..3 {
                    let [pos, vel] = self.x[k];
                    let [pp, pv, vv] = self.p[k];
                    // Predict.
                    let (pos, vel) = (pos + vel * dt, vel);
                    let q = self.q;
                    let pp = pp + 2.0 * dt * pv + dt * dt * vv + q * dt.powi(3) / 3.0;
                    let pv = pv + dt * vv + q * dt * dt / 2.0;
                    let vv = vv + q * dt;
                    // Update with the position measurement.
                    let s = pp + self.r;
                    let (kp, kv) = (pp / s, pv / s);
                    let innovation = p[k] - pos;
                    self.x[k] = [pos + kp * innovation, vel + kv * innovation];
                    self.p[k] = [(1.0 - kp) * pp, (1.0 - kp) * pv, vv - kv * pv];
                }
            }
            _ => {
                for k in 0..3 {
                    self.x[k] = [p[k], 0.0];
                    self.p[k] = [self.r, 0.0, 100.0];
                }
            }
        }
        self.last_time = Some(t);
        self.velocity()
    }

    /// The current estimate [m/s].
    pub fn velocity(&self) -> Vector3<Real> {
        Vector3::new(self.x[0][1], self.x[1][1], self.x[2][1])
    }

    /// Forgets all samples.
    pub fn reset(&mut self) {
        self.last_time = None;
        self.x = [[0.0; 2]; 3];
        self.p = [[0.0; 3]; 3];
    }
}

/// The tracker's estimator, built from a [`VelocityEstimator`].
#[cfg(feature = "vision")]
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum VelocityFilter {
    LowPass(LowPassVelocity),
    Kalman(KalmanVelocity),
}

#[cfg(feature = "vision")]
impl VelocityFilter {
    pub(crate) fn new(estimator: VelocityEstimator, max_gap: Real) -> Self {
        match estimator {
            VelocityEstimator::LowPass { alpha } => {
                Self::LowPass(LowPassVelocity::new(alpha, max_gap))
            }
            VelocityEstimator::Kalman {
                acceleration_noise,
                position_noise,
            } => Self::Kalman(KalmanVelocity::new(
                acceleration_noise,
                position_noise,
                max_gap,
            )),
        }
    }

    pub(crate) fn update(&mut self, t: Real, p: Vector3<Real>) -> Vector3<Real> {
        match self {
            Self::LowPass(f) => f.update(t, p),
            Self::Kalman(f) => f.update(t, p),
        }
    }

    pub(crate) fn reset(&mut self) {
        match self {
            Self::LowPass(f) => f.reset(),
            Self::Kalman(f) => f.reset(),
        }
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
    fn kalman_is_exact_on_noise_free_uniform_motion_and_matches_its_noise_figure() {
        let v = Vector3::new(0.3, -0.2, 0.1);
        let mut f = KalmanVelocity::new(0.5, 0.003, 0.1);
        let mut est = Vector3::zeros();
        for k in 0..400 {
            let t = k as Real / 60.0;
            est = f.update(t, v * t);
        }
        assert!((est - v).norm() < 1e-6, "{est:?}");
        // White position noise of the design σ_p: the error matches √P_vv.
        let mut state: u64 = 99;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as Real + 0.5) / (1u64 << 53) as Real
        };
        let (q, sigma, period) = (0.5, 0.003, 1.0 / 60.0);
        let mut f = KalmanVelocity::new(q, sigma, 1.0);
        let (mut sum_sq, mut count) = (0.0, 0);
        for k in 0..20000 {
            let n = (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
            let vel = f.update(k as Real * period, Vector3::new(sigma * n, 0.0, 0.0));
            if k > 500 {
                sum_sq += vel.x * vel.x;
                count += 1;
            }
        }
        let measured = (sum_sq / count as Real).sqrt();
        let predicted = KalmanVelocity::noise_std(q, sigma, period);
        // A static target is the q → 0 limit of the model: the error is at most the figure.
        assert!(
            measured <= 1.05 * predicted && measured > 0.3 * predicted,
            "{measured} vs {predicted}"
        );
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
