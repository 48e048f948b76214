//! Shared helpers of the OTG test suites: the neutral test-case type, seeded random families,
//! the trajectory checker, and adapters that let the checker run on both our `Otg` and the
//! rsruckig oracle (so that the checker itself is validated against the peer's trajectories).
//!
//! Every suite that uses this module compiles all of it, so unused items are expected.
#![allow(dead_code)]
// Per-DOF loops index several arrays at once; iterators over one of them read worse.
#![allow(clippy::needless_range_loop)]

pub mod case;
pub mod checker;
pub mod families;
pub mod ours;
pub mod tracking;

pub mod ruckig;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Cycle time of every closed-loop test [s].
pub const CYCLE: f64 = 0.001;

/// Number of cases to run: `OTG_SERVO_OTG_<NAME>_CASES` if set, else the default scaled by
/// `OTG_SERVO_OTG_CASES` (the total the defaults add up to, 220 000 by default).
pub fn case_count(name: &str, default: usize) -> usize {
    let key = format!("OTG_SERVO_OTG_{}_CASES", name.to_uppercase());
    if let Some(n) = std::env::var(&key).ok().and_then(|s| s.parse().ok()) {
        return n;
    }
    match std::env::var("OTG_SERVO_OTG_CASES")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
    {
        Some(total) => ((default as f64) * total / DEFAULT_TOTAL as f64).ceil() as usize,
        None => default,
    }
}

/// What the per-family defaults of `tests/otg_families.rs` add up to.
pub const DEFAULT_TOTAL: usize = 220_000;

/// Only this case index, when `OTG_SERVO_OTG_CASE` is set (to re-run one reported failure).
pub fn only_case() -> Option<u64> {
    std::env::var("OTG_SERVO_OTG_CASE")
        .ok()
        .and_then(|s| s.parse().ok())
}

/// The RNG of case `index` of a family: every case is reproducible on its own.
pub fn case_rng(family_seed: u64, index: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(family_seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Calls `$f::<N>(args)` for a runtime DOF count `N` in 1..=7.
#[macro_export]
macro_rules! with_dofs {
    ($n:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        match $n {
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            7 => $f::<7>($($arg),*),
            n => panic!("no dispatch for {n} DOFs"),
        }
    };
}
