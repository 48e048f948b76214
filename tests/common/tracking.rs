//! The target streams of the tracking families (`tests/otg_families.rs`) and of the tail
//! example (`examples/10_otg_tail.rs`): a target that moves, jumps, freezes and stops with
//! jitter, retargeted every cycle (or held for a camera frame), drawn from one seeded RNG per
//! episode so that every episode re-runs alone.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::case::Case;
use super::families::{limits, logu, sym};
use super::{CYCLE, case_rng};

/// Seed of the `tracking` family's episodes.
pub const TRACKING_SEED: u64 = 0x74ac_c1e5;
/// Seed of the `tracking_paper` family's episodes.
pub const PAPER_SEED: u64 = 0x9a9e_2012;
/// The supervisor's Cartesian limits B of `examples/scenarios/paper.toml`: v, a, j.
pub const PAPER_LIMITS: (f64, f64, f64) = (1.0, 5.0, 50.0);

/// Which tracking episodes to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tracking {
    /// Random limits, 1, 3, 6 or 7 DOF.
    Random,
    /// The paper scenario's 3-DOF supervisor limits and target behaviour.
    Paper,
}

/// The target of one tracking episode, advanced one cycle at a time.
pub struct TargetStream<const N: usize> {
    setup: Tracking,
    rng: ChaCha8Rng,
    base: [f64; N],
    speed: [f64; N],
    noise: f64,
    /// Cycles between two camera frames (paper setup), 1 = a new target every cycle.
    hold: usize,
    phase_left: usize,
    cycle: usize,
}

impl<const N: usize> TargetStream<N> {
    /// Episode `index`: its limits and start position written into `c`.
    pub fn new(setup: Tracking, index: u64, c: &mut Case<N>) -> Self {
        let seed = match setup {
            Tracking::Random => TRACKING_SEED,
            Tracking::Paper => PAPER_SEED,
        };
        let mut rng = case_rng(seed, index);
        match setup {
            Tracking::Random => limits(&mut rng, c),
            Tracking::Paper => {
                c.vmax = [PAPER_LIMITS.0; N];
                c.amax = [PAPER_LIMITS.1; N];
                c.jmax = [PAPER_LIMITS.2; N];
            }
        }
        for d in 0..N {
            c.p0[d] = sym(&mut rng, 0.5 * Self::range(setup, c.vmax[d]));
        }
        let base = std::array::from_fn(|d| sym(&mut rng, Self::range(setup, c.vmax[d])));
        Self {
            setup,
            rng,
            base,
            speed: [0.0; N],
            noise: 1e-3,
            hold: 1,
            phase_left: 0,
            cycle: 0,
        }
    }

    /// Half-range of the target positions around the origin (the paper's workspace is ~1 m).
    fn range(setup: Tracking, vmax: f64) -> f64 {
        match setup {
            Tracking::Random => 2.0 * vmax,
            Tracking::Paper => 0.5,
        }
    }

    /// The object's position without jitter (the frozen target at the end of an episode).
    pub fn base(&self) -> [f64; N] {
        self.base
    }

    /// Writes this cycle's target (`c.pf`, `c.vf`) and advances one cycle.
    pub fn next(&mut self, c: &mut Case<N>) {
        let rng = &mut self.rng;
        if self.phase_left == 0 {
            self.phase_left = rng.random_range(50..300);
            if self.setup == Tracking::Paper {
                self.hold = if rng.random_bool(0.5) { 1 } else { 17 };
            }
            match rng.random_range(0..4) {
                0 => {
                    // The object jumps (vision outlier or re-detection).
                    self.base =
                        std::array::from_fn(|d| sym(rng, Self::range(self.setup, c.vmax[d])));
                    self.noise = logu(rng, 1e-6, 1e-2);
                }
                1 => {
                    let top = match self.setup {
                        Tracking::Random => 0.5,
                        Tracking::Paper => 0.95,
                    };
                    self.speed = std::array::from_fn(|d| sym(rng, top * c.vmax[d]));
                    self.noise = logu(rng, 1e-6, 1e-2);
                }
                2 => {
                    self.speed = [0.0; N];
                    self.noise = 0.0;
                }
                _ => {
                    // Stopped, with rounding-level jitter.
                    self.speed = [0.0; N];
                    self.noise = logu(rng, 1e-17, 1e-9);
                }
            }
        }
        self.phase_left -= 1;
        for d in 0..N {
            self.base[d] += self.speed[d] * CYCLE;
        }
        if self.cycle.is_multiple_of(self.hold) {
            for d in 0..N {
                c.pf[d] = self.base[d] + sym(rng, self.noise * c.vmax[d]);
                c.vf[d] = match self.setup {
                    Tracking::Random => self.speed[d],
                    // A finite-difference velocity estimate: jittered, kept inside the limits.
                    Tracking::Paper => (self.speed[d] + sym(rng, 10.0 * self.noise * c.vmax[d]))
                        .clamp(-0.95 * c.vmax[d], 0.95 * c.vmax[d]),
                };
            }
        } else {
            // Between two frames the supervisor predicts the last measurement forward.
            for d in 0..N {
                c.pf[d] += c.vf[d] * CYCLE;
            }
        }
        self.cycle += 1;
    }
}
