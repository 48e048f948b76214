//! The seeded random families of issue #2. Each case is drawn from its own RNG
//! (`case_rng(family.seed(), index)`), so any reported case can be re-run alone.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::case::{Case, Interface, Sync};

/// One family of random cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Wide random states and limits, 1–7 DOF, every synchronization mode.
    Wide,
    /// Limits up to 1e6.
    High,
    /// At rest at the target up to rounding: differences 1e-17 … 1e-6, tiny v and a.
    NearDegenerate,
    /// Asymmetric limits (min_velocity, min_acceleration given).
    Asymmetric,
    /// Non-zero target velocity and acceleration on every DOF.
    TargetVa,
    /// Velocity control interface.
    Velocity,
    /// Current velocity and/or acceleration outside the limits (brake pre-trajectory).
    Brake,
    /// Phase synchronization, mostly on collinear inputs.
    Phase,
}

impl Family {
    pub const ALL: [Family; 8] = [
        Family::Wide,
        Family::High,
        Family::NearDegenerate,
        Family::Asymmetric,
        Family::TargetVa,
        Family::Velocity,
        Family::Brake,
        Family::Phase,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Family::Wide => "wide",
            Family::High => "high",
            Family::NearDegenerate => "near_degenerate",
            Family::Asymmetric => "asymmetric",
            Family::TargetVa => "target_va",
            Family::Velocity => "velocity",
            Family::Brake => "brake",
            Family::Phase => "phase",
        }
    }

    pub fn seed(self) -> u64 {
        0x07_65_00 + self as u64 * 0x1_0000_0001
    }

    /// Number of DOFs of the next case.
    pub fn dofs(self, rng: &mut ChaCha8Rng) -> usize {
        match self {
            Family::Phase => rng.random_range(2..=7),
            _ => rng.random_range(1..=7),
        }
    }

    /// Draws one case of this family.
    pub fn draw<const N: usize>(self, rng: &mut ChaCha8Rng) -> Case<N> {
        match self {
            Family::Wide => wide(rng),
            Family::High => high(rng),
            Family::NearDegenerate => near_degenerate(rng),
            Family::Asymmetric => asymmetric(rng),
            Family::TargetVa => target_va(rng),
            Family::Velocity => velocity(rng),
            Family::Brake => brake(rng),
            Family::Phase => phase(rng),
        }
    }
}

/// Log-uniform in [lo, hi].
pub fn logu(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (rng.random_range(lo.ln()..=hi.ln())).exp()
}

/// Uniform in [-x, x].
pub fn sym(rng: &mut ChaCha8Rng, x: f64) -> f64 {
    rng.random_range(-1.0..=1.0) * x
}

pub fn limits<const N: usize>(rng: &mut ChaCha8Rng, case: &mut Case<N>) {
    for d in 0..N {
        case.vmax[d] = logu(rng, 0.1, 10.0);
        // Bounded ratios keep durations at a few seconds (the checker samples every 1 ms).
        case.amax[d] = case.vmax[d] * logu(rng, 0.5, 20.0);
        case.jmax[d] = case.amax[d] * logu(rng, 0.5, 50.0);
    }
}

fn any_sync(rng: &mut ChaCha8Rng) -> Sync {
    match rng.random_range(0..10) {
        0 => Sync::Phase,
        1 => Sync::TimeIfNecessary,
        2 => Sync::None,
        _ => Sync::Time,
    }
}

/// A current state inside the (possibly asymmetric) limits, each part non-zero with
/// probability `pv` / `pa`.
fn current_state<const N: usize>(rng: &mut ChaCha8Rng, case: &mut Case<N>, pv: f64, pa: f64) {
    for d in 0..N {
        case.p0[d] = sym(rng, 2.0 * case.vmax[d]);
        if rng.random_bool(pv) {
            case.v0[d] = rng.random_range(case.vmin_of(d)..=case.vmax[d]) * 0.95;
        }
        if rng.random_bool(pa) {
            case.a0[d] = rng.random_range(case.amin_of(d)..=case.amax[d]) * 0.95;
        }
    }
}

/// A valid target of `dof`: |a| inside the limits, and v inside the limits both at the target
/// and once the target acceleration is brought to zero (rsruckig's validity rule).
pub fn valid_target_va(
    rng: &mut ChaCha8Rng,
    vmin: f64,
    vmax: f64,
    amin: f64,
    amax: f64,
    jmax: f64,
    with_a: bool,
) -> (f64, f64) {
    let mut af = if with_a {
        rng.random_range(amin..=amax) * 0.9
    } else {
        0.0
    };
    // The velocity both when ramping the target acceleration in and out stays inside.
    let mut shift = af * af / (2.0 * jmax);
    let (lo, hi) = (0.9 * vmin, 0.9 * vmax);
    if lo + shift > hi - shift {
        af = 0.0;
        shift = 0.0;
    }
    let vf = rng.random_range((lo + shift)..=(hi - shift));
    (vf, af)
}

fn target<const N: usize>(rng: &mut ChaCha8Rng, case: &mut Case<N>, pv: f64, pa: f64) {
    for d in 0..N {
        case.pf[d] = sym(rng, 2.0 * case.vmax[d]);
        let with_v = rng.random_bool(pv);
        let with_a = rng.random_bool(pa);
        if with_v || with_a {
            let (vmin, amin) = (case.vmin_of(d), case.amin_of(d));
            let (vf, af) = valid_target_va(
                rng,
                vmin,
                case.vmax[d],
                amin,
                case.amax[d],
                case.jmax[d],
                with_a,
            );
            case.vf[d] = vf;
            case.af[d] = af;
        }
    }
}

fn wide<const N: usize>(rng: &mut ChaCha8Rng) -> Case<N> {
    let mut c = Case::<N> {
        sync: any_sync(rng),
        ..Case::default()
    };
    limits(rng, &mut c);
    current_state(rng, &mut c, 0.6, 0.5);
    target(rng, &mut c, 0.4, 0.3);
    if rng.random_bool(0.05) {
        c.minimum_duration = Some(rng.random_range(0.0..3.0));
    }
    c
}

fn high<const N: usize>(rng: &mut ChaCha8Rng) -> Case<N> {
    let mut c = Case::<N> {
        sync: any_sync(rng),
        ..Case::default()
    };
    for d in 0..N {
        // Bounded ratios keep every phase under ~2 s, so the 1 ms sampling stays cheap.
        c.jmax[d] = 10f64.powf(rng.random_range(3.0..=6.0));
        c.amax[d] = 10f64.powf(rng.random_range(2.0..=6.0)).min(2.0 * c.jmax[d]);
        let lo = (0.5 * c.amax[d] * c.amax[d] / c.jmax[d]).min(2.0 * c.amax[d]);
        c.vmax[d] = 10f64
            .powf(rng.random_range(1.0..=6.0))
            .clamp(lo, 2.0 * c.amax[d]);
    }
    current_state(rng, &mut c, 0.6, 0.5);
    target(rng, &mut c, 0.4, 0.3);
    c
}

/// ±10^U(-17, -6), or exactly 0 with probability `p0`.
fn tiny(rng: &mut ChaCha8Rng, p0: f64) -> f64 {
    if rng.random_bool(p0) {
        return 0.0;
    }
    let m = 10f64.powf(rng.random_range(-17.0..=-6.0));
    if rng.random_bool(0.5) { m } else { -m }
}

fn near_degenerate<const N: usize>(rng: &mut ChaCha8Rng) -> Case<N> {
    let mut c = Case::<N>::default();
    if rng.random_bool(0.2) {
        c.sync = any_sync(rng);
    }
    limits(rng, &mut c);
    for d in 0..N {
        c.pf[d] = sym(rng, 2.0 * c.vmax[d]);
        c.p0[d] = match rng.random_range(0..10) {
            0 => c.pf[d],
            // A few ulp away.
            1 => f64::from_bits(c.pf[d].to_bits().wrapping_add(rng.random_range(1..4))),
            _ => c.pf[d] + tiny(rng, 0.0),
        };
        c.v0[d] = tiny(rng, 0.4);
        c.a0[d] = tiny(rng, 0.4);
        if rng.random_bool(0.2) {
            c.vf[d] = tiny(rng, 0.5);
        }
    }
    c
}

fn asymmetric<const N: usize>(rng: &mut ChaCha8Rng) -> Case<N> {
    let mut c = Case::<N> {
        sync: any_sync(rng),
        ..Case::default()
    };
    limits(rng, &mut c);
    let vmin: [f64; N] = std::array::from_fn(|d| -c.vmax[d] * logu(rng, 0.3, 3.0));
    let amin: [f64; N] = std::array::from_fn(|d| -c.amax[d] * logu(rng, 0.3, 3.0));
    c.vmin = Some(vmin);
    c.amin = Some(amin);
    current_state(rng, &mut c, 0.6, 0.5);
    target(rng, &mut c, 0.4, 0.3);
    c
}

fn target_va<const N: usize>(rng: &mut ChaCha8Rng) -> Case<N> {
    let mut c = Case::<N> {
        sync: any_sync(rng),
        ..Case::default()
    };
    limits(rng, &mut c);
    if rng.random_bool(0.3) {
        let vmin: [f64; N] = std::array::from_fn(|d| -c.vmax[d] * logu(rng, 0.3, 3.0));
        let amin: [f64; N] = std::array::from_fn(|d| -c.amax[d] * logu(rng, 0.3, 3.0));
        c.vmin = Some(vmin);
        c.amin = Some(amin);
    }
    current_state(rng, &mut c, 0.6, 0.5);
    target(rng, &mut c, 1.0, 1.0);
    c
}

fn velocity<const N: usize>(rng: &mut ChaCha8Rng) -> Case<N> {
    let mut c = Case::<N> {
        sync: any_sync(rng),
        interface: Interface::Velocity,
        ..Case::default()
    };
    limits(rng, &mut c);
    current_state(rng, &mut c, 0.9, 0.6);
    target(rng, &mut c, 0.8, 0.3);
    c
}

fn brake<const N: usize>(rng: &mut ChaCha8Rng) -> Case<N> {
    let mut c = Case::<N> {
        sync: any_sync(rng),
        ..Case::default()
    };
    limits(rng, &mut c);
    current_state(rng, &mut c, 0.6, 0.5);
    target(rng, &mut c, 0.3, 0.2);
    let forced = rng.random_range(0..N);
    for d in 0..N {
        if d != forced && rng.random_bool(0.5) {
            continue;
        }
        let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        match rng.random_range(0..3) {
            0 => c.v0[d] = sign * c.vmax[d] * rng.random_range(1.01..=2.0),
            1 => c.a0[d] = sign * c.amax[d] * rng.random_range(1.01..=2.0),
            _ => {
                c.v0[d] = sign * c.vmax[d] * rng.random_range(1.01..=2.0);
                c.a0[d] = sign * c.amax[d] * rng.random_range(1.01..=2.0);
            }
        }
    }
    c
}

fn phase<const N: usize>(rng: &mut ChaCha8Rng) -> Case<N> {
    let mut c = Case::<N> {
        sync: Sync::Phase,
        ..Case::default()
    };
    limits(rng, &mut c);
    if rng.random_bool(0.3) {
        current_state(rng, &mut c, 0.6, 0.5);
        target(rng, &mut c, 0.3, 0.0);
        return c;
    }
    let dir: [f64; N] = std::array::from_fn(|_| sym(rng, 1.0));
    let vscale = (0..N)
        .map(|d| c.vmax[d] / dir[d].abs())
        .fold(f64::INFINITY, f64::min);
    let ascale = (0..N)
        .map(|d| c.amax[d] / dir[d].abs())
        .fold(f64::INFINITY, f64::min);
    let length = rng.random_range(0.1..=2.0) * vscale;
    let alpha = if rng.random_bool(0.6) {
        sym(rng, 0.8 * vscale)
    } else {
        0.0
    };
    let beta = if rng.random_bool(0.4) {
        sym(rng, 0.8 * ascale)
    } else {
        0.0
    };
    let gamma = if rng.random_bool(0.3) {
        sym(rng, 0.5 * vscale)
    } else {
        0.0
    };
    for d in 0..N {
        c.p0[d] = sym(rng, 2.0 * c.vmax[d]);
        c.pf[d] = c.p0[d] + length * dir[d];
        c.v0[d] = alpha * dir[d];
        c.a0[d] = beta * dir[d];
        c.vf[d] = gamma * dir[d];
    }
    c
}
