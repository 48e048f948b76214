//! Helpers shared by the `target_*` integration tests.
#![allow(dead_code)]

use nalgebra::Vector3;
use otg_servo::Real;
use otg_servo::target::{MotionState, SupervisorConfig};
use otg_servo::vision::{MeasurementQuality, TargetMeasurement};
use rsruckig::prelude::*;

/// Control cycle of the tests [s].
pub const T: Real = 0.001;
/// Camera period (60 Hz) [s].
pub const T_VISION: Real = 1.0 / 60.0;

/// The example configuration with `safe_state` replaced by the given TOML table body.
pub fn config_with_safe_state(safe_state: &str) -> SupervisorConfig {
    let base = include_str!("../../examples/supervisor.toml");
    let cut = base
        .find("[supervisor.safe_state]")
        .expect("example has a safe_state table");
    let rest = &base[cut..];
    let end = rest
        .find("[supervisor.initial_state]")
        .expect("initial_state table");
    let text = format!(
        "{}[supervisor.safe_state]\n{}\n{}",
        &base[..cut],
        safe_state,
        &rest[end..]
    );
    SupervisorConfig::from_toml_str(&text).expect("valid test configuration")
}

/// A valid measurement.
pub fn meas(t: Real, p: [Real; 3], v: [Real; 3]) -> TargetMeasurement {
    TargetMeasurement {
        capture_time: t,
        position: Vector3::from(p),
        velocity: Vector3::from(v),
        orientation: None,
        valid: true,
        quality: MeasurementQuality::default(),
    }
}

/// A scripted vision stream: measurements with the control time at which each is handed over.
#[derive(Default, Clone)]
pub struct Stream {
    pub items: Vec<(Real, TargetMeasurement)>,
}

impl Stream {
    /// Frames at 60 Hz on `[from, to)`, handed over `latency` after capture; `f(k, t)` gives
    /// frame `k`'s measurement (None: frame missing).
    pub fn frames(
        mut self,
        from: Real,
        to: Real,
        latency: Real,
        f: impl Fn(usize, Real) -> Option<TargetMeasurement>,
    ) -> Self {
        let mut k = 0;
        loop {
            let t = from + k as Real * T_VISION;
            if t >= to {
                break;
            }
            if let Some(m) = f(k, t) {
                self.items.push((t + latency, m));
            }
            k += 1;
        }
        self.items.sort_by(|a, b| a.0.total_cmp(&b.0));
        self
    }

    /// The newest measurement handed over at or before `now`.
    pub fn latest(&self, now: Real) -> Option<&TargetMeasurement> {
        let n = self.items.partition_point(|(t, _)| *t <= now + 1e-12);
        if n == 0 {
            None
        } else {
            Some(&self.items[n - 1].1)
        }
    }
}

/// A time-optimal OTG (rsruckig, axes unsynchronised) driven one cycle at a time.
pub struct StandInOtg {
    pub otg: Ruckig<3, ThrowErrorHandler>,
    pub input: InputParameter<3>,
    pub output: OutputParameter<3>,
    /// Cycles in which the peer failed and the previous trajectory was sampled instead.
    pub failures: u64,
    /// Whether the last cycle computed a new trajectory.
    pub new_calculation: bool,
}

impl StandInOtg {
    pub fn new(config: &SupervisorConfig, state: &MotionState) -> Self {
        let mut input = InputParameter::new(None);
        input.synchronization = Synchronization::None;
        for k in 0..3 {
            let l = &config.limits.axes[k];
            input.max_velocity[k] = l.max_velocity;
            input.max_acceleration[k] = l.max_acceleration;
            input.max_jerk[k] = l.max_jerk;
            input.current_position[k] = state.position[k];
            input.current_velocity[k] = state.velocity[k];
            input.current_acceleration[k] = state.acceleration[k];
        }
        Self {
            otg: Ruckig::new(None, T),
            input,
            output: OutputParameter::new(None),
            failures: 0,
            new_calculation: false,
        }
    }

    pub fn step(&mut self, p: &Vector3<Real>, v: &Vector3<Real>) -> MotionState {
        for k in 0..3 {
            self.input.target_position[k] = p[k];
            self.input.target_velocity[k] = v[k];
            self.input.target_acceleration[k] = 0.0;
        }
        match self.otg.update(&self.input, &mut self.output) {
            Ok(RuckigResult::Working) | Ok(RuckigResult::Finished) => {
                self.new_calculation = self.output.new_calculation;
            }
            _ => {
                // Peer failure: keep following the previous (inside) trajectory.
                self.failures += 1;
                self.new_calculation = false;
                self.output.time += T;
                let mut section = Some(0);
                let o = &mut self.output;
                o.trajectory.at_time(
                    o.time,
                    &mut Some(&mut o.new_position),
                    &mut Some(&mut o.new_velocity),
                    &mut Some(&mut o.new_acceleration),
                    &mut Some(&mut o.new_jerk),
                    &mut section,
                );
                // Force a fresh calculation next cycle.
                self.otg.reset();
            }
        }
        self.output.pass_to_input(&mut self.input);
        MotionState {
            position: Vector3::from_fn(|k, _| self.output.new_position[k]),
            velocity: Vector3::from_fn(|k, _| self.output.new_velocity[k]),
            acceleration: Vector3::from_fn(|k, _| self.output.new_acceleration[k]),
        }
    }
}

/// What the end-to-end suites need from an OTG (the peer stand-in or the project's `Otg<3>`).
pub trait TestOtg {
    /// One cycle towards `(p, v, 0)`; returns the new state.
    fn step(&mut self, p: &Vector3<Real>, v: &Vector3<Real>) -> MotionState;
    /// Whether the last cycle computed a new trajectory.
    fn recalculated(&self) -> bool;
    /// Position extrema `(min, max)` of the current trajectory, per axis.
    fn extrema(&mut self) -> [(Real, Real); 3];
    /// Duration of the current trajectory [s].
    fn duration(&self) -> Real;
    /// Cycles in which the OTG failed or fell back.
    fn failures(&self) -> u64;
}

impl TestOtg for StandInOtg {
    fn step(&mut self, p: &Vector3<Real>, v: &Vector3<Real>) -> MotionState {
        StandInOtg::step(self, p, v)
    }
    fn recalculated(&self) -> bool {
        self.new_calculation
    }
    fn extrema(&mut self) -> [(Real, Real); 3] {
        let e = self.output.trajectory.get_position_extrema();
        [
            (e[0].min, e[0].max),
            (e[1].min, e[1].max),
            (e[2].min, e[2].max),
        ]
    }
    fn duration(&self) -> Real {
        self.output.trajectory.get_duration()
    }
    fn failures(&self) -> u64 {
        self.failures
    }
}

/// The project's OTG (`otg_servo::otg::Otg<3>`), position axes unsynchronised.
pub struct ProjectOtg {
    pub otg: otg_servo::otg::Otg<3>,
    pub input: otg_servo::otg::OtgInput<3>,
    pub output: otg_servo::otg::OtgOutput<3>,
    pub fallbacks: u64,
}

impl ProjectOtg {
    pub fn new(config: &SupervisorConfig, state: &MotionState) -> Self {
        let input = otg_servo::otg::cartesian::position_input(&config.limits, state);
        Self {
            otg: otg_servo::otg::Otg::new(T),
            input,
            output: Default::default(),
            fallbacks: 0,
        }
    }
}

impl TestOtg for ProjectOtg {
    fn step(&mut self, p: &Vector3<Real>, v: &Vector3<Real>) -> MotionState {
        for k in 0..3 {
            self.input.target_position[k] = p[k];
            self.input.target_velocity[k] = v[k];
            self.input.target_acceleration[k] = 0.0;
        }
        match self.otg.update(&self.input, &mut self.output) {
            otg_servo::otg::OtgStatus::Working | otg_servo::otg::OtgStatus::Finished => {}
            otg_servo::otg::OtgStatus::Fallback(_) => self.fallbacks += 1,
            otg_servo::otg::OtgStatus::InvalidInput(e) => panic!("OTG rejected the input: {e}"),
        }
        self.output.pass_to_input(&mut self.input);
        MotionState {
            position: Vector3::from(self.input.current_position),
            velocity: Vector3::from(self.input.current_velocity),
            acceleration: Vector3::from(self.input.current_acceleration),
        }
    }
    fn recalculated(&self) -> bool {
        self.output.new_calculation
    }
    fn extrema(&mut self) -> [(Real, Real); 3] {
        self.output
            .trajectory
            .position_extrema()
            .map(|e| (e.min, e.max))
    }
    fn duration(&self) -> Real {
        self.output.duration()
    }
    fn failures(&self) -> u64 {
        self.fallbacks
    }
}
