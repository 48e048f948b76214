//! The supervisor: selection of the OTG target per eqns (5)–(7), workspace limiting per eqn (8)
//! and the velocity adaptation of eqn (9), once per control cycle.

use nalgebra::{UnitQuaternion, Vector3};

use super::adapt::{Adaptation, MotionState, NUMERICAL_INSET, adapt_target, brake_end};
use super::config::{SafeFallback, SafeStatePolicy, SupervisorConfig};
use super::events::{Event, EventLog};
use crate::Real;
use crate::vision::TargetMeasurement;

/// Slack on time comparisons [s], so that a deadline that falls on a cycle by arithmetic is met
/// on that cycle despite rounding of `i · T`.
const TIME_EPS: Real = 1e-9;

/// Why the supervisor is not tracking the vision target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultReason {
    /// No measurement has arrived yet.
    NoMeasurement,
    /// Watchdog τ: no new measurement within `watchdog_timeout` on the control clock.
    Stale,
    /// The measurement is older than `max_latency`, or stamped in the future.
    Latency,
    /// The validity flag ϑ was false.
    Invalid,
    /// A NaN or infinite value (time, position, velocity or orientation).
    NonFinite,
    /// A jump or speed the target cannot do, or a timestamp going backwards.
    Outlier,
}

impl FaultReason {
    /// Stable lower-case name (for logs and the CLI).
    pub fn name(self) -> &'static str {
        match self {
            Self::NoMeasurement => "no_measurement",
            Self::Stale => "stale",
            Self::Latency => "latency",
            Self::Invalid => "invalid",
            Self::NonFinite => "non_finite",
            Self::Outlier => "outlier",
        }
    }
}

/// The supervisor's decision for one cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Tracking the vision target (σ = 1), inside the workspace as measured.
    Tracking,
    /// Tracking, but the target position was outside the workspace and was projected (eqn (8)).
    Clamped,
    /// Vision failed: holding the last valid target during the grace period.
    Holding(FaultReason),
    /// Vision failed: the safe state `M_trgt*` is the target (σ = 0).
    Safe(FaultReason),
}

impl Verdict {
    /// Stable lower-case name: `tracking`, `clamped`, `holding`, `safe`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Tracking => "tracking",
            Self::Clamped => "clamped",
            Self::Holding(_) => "holding",
            Self::Safe(_) => "safe",
        }
    }

    /// The fault behind a holding / safe verdict.
    pub fn reason(self) -> Option<FaultReason> {
        match self {
            Self::Holding(r) | Self::Safe(r) => Some(r),
            _ => None,
        }
    }
}

/// The OTG target of one cycle: `M_trgt = (P, V, 0)` plus the verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetCommand {
    /// Control-clock time of the cycle [s].
    pub time: Real,
    /// Target position, base frame [m] (inside the workspace).
    pub position: Vector3<Real>,
    /// Target velocity, base frame [m/s] (adapted per eqn (9)).
    pub velocity: Vector3<Real>,
    /// Target acceleration, base frame [m/s²] (always zero, as in eqn (5)).
    pub acceleration: Vector3<Real>,
    /// Target orientation when tracking a measurement that has one; `None`: keep the current
    /// orientation reference.
    pub orientation: Option<UnitQuaternion<Real>>,
    /// Tracking, clamped, holding or safe, with the reason.
    pub verdict: Verdict,
    /// What eqn (9) did.
    pub adaptation: Adaptation,
}

#[derive(Clone, Copy, Debug)]
struct Accepted {
    capture_time: Real,
    position: Vector3<Real>,
    velocity: Vector3<Real>,
    orientation: Option<UnitQuaternion<Real>>,
}

#[derive(Clone, Copy, Debug)]
enum Mode {
    Tracking,
    Holding { since: Real, target: Vector3<Real> },
    Safe { target: Vector3<Real> },
}

/// Selects the OTG target each cycle: vision target while valid and fresh, otherwise the safe
/// state, always inside the workspace with the velocity of eqn (9).
///
/// See the [module docs](super) for the rules.
#[derive(Clone, Debug)]
pub struct Supervisor {
    config: SupervisorConfig,
    events: EventLog,
    mode: Mode,
    fault: FaultReason,
    verdict: Verdict,
    last_capture_bits: Option<u64>,
    last_arrival: Option<Real>,
    accepted: Option<Accepted>,
    good_count: u32,
    good_since: Real,
    rejected: u64,
}

impl Supervisor {
    /// A supervisor in the safe state (no measurement yet), with its event log preallocated.
    pub fn new(config: SupervisorConfig) -> Self {
        let events = EventLog::with_capacity(config.event_capacity);
        let mut s = Self {
            events,
            mode: Mode::Safe {
                target: config.initial_state.position,
            },
            fault: FaultReason::NoMeasurement,
            verdict: Verdict::Safe(FaultReason::NoMeasurement),
            last_capture_bits: None,
            last_arrival: None,
            accepted: None,
            good_count: 0,
            good_since: 0.0,
            rejected: 0,
            config,
        };
        let initial = s.config.initial_state;
        s.mode = Mode::Safe {
            target: s.safe_target(&initial, s.fallback()),
        };
        s
    }

    /// The configuration.
    pub fn config(&self) -> &SupervisorConfig {
        &self.config
    }

    /// The event log (read and drain it outside the real-time path).
    pub fn events_mut(&mut self) -> &mut EventLog {
        &mut self.events
    }

    /// The verdict of the last cycle.
    pub fn verdict(&self) -> Verdict {
        self.verdict
    }

    /// Number of measurements rejected by the gates so far.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    fn fallback(&self) -> SafeFallback {
        match self.config.safe_state {
            SafeStatePolicy::SafePose(p) => SafeFallback::SafePose(p),
            SafeStatePolicy::Stop => SafeFallback::Stop,
            SafeStatePolicy::HoldLast { then, .. } => then,
        }
    }

    fn safe_target(&self, state: &MotionState, fallback: SafeFallback) -> Vector3<Real> {
        match fallback {
            SafeFallback::SafePose(p) => p,
            SafeFallback::Stop => {
                let b = brake_end(state, &self.config.limits);
                self.config
                    .workspace
                    .project_inset(&b, self.config.margin.max(NUMERICAL_INSET))
                    .unwrap_or(state.position)
            }
        }
    }

    /// Gates of a new measurement: `None` when it is good.
    fn gate(&self, now: Real, m: &TargetMeasurement) -> Option<FaultReason> {
        let finite = m.capture_time.is_finite()
            && m.position.iter().all(|c| c.is_finite())
            && m.velocity.iter().all(|c| c.is_finite())
            && m.orientation
                .is_none_or(|q| q.coords.iter().all(|c| c.is_finite()));
        if !m.valid {
            return Some(FaultReason::Invalid);
        }
        if !finite {
            return Some(FaultReason::NonFinite);
        }
        let age = now - m.capture_time;
        if age > self.config.max_latency || age < -self.config.cycle_time {
            return Some(FaultReason::Latency);
        }
        if m.velocity.norm() > self.config.max_target_speed {
            return Some(FaultReason::Outlier);
        }
        if let Some(a) = &self.accepted {
            let dt = m.capture_time - a.capture_time;
            if dt <= 0.0 {
                return Some(FaultReason::Outlier);
            }
            let predicted = a.position + a.velocity * dt;
            let allowed = self.config.jump_tolerance + self.config.max_target_speed * dt;
            if (m.position - predicted).norm() > allowed {
                return Some(FaultReason::Outlier);
            }
        }
        None
    }

    /// One control cycle: select, limit and adapt the OTG target.
    ///
    /// `now` is the control-clock time [s] (increasing by the cycle time), `latest` the newest
    /// measurement the vision thread has handed over (the same one may be passed again on
    /// later cycles: a measurement is new when its capture time changes), `state` the OTG's
    /// current state (its previous output, eqn (4)'s `M_{i−1}`).
    ///
    /// Hot path: does not allocate, lock, log or format; switches are recorded in the
    /// preallocated event log.
    pub fn update(
        &mut self,
        now: Real,
        latest: Option<&TargetMeasurement>,
        state: &MotionState,
    ) -> TargetCommand {
        // 1. A new measurement? Gate it.
        let mut new_fault = None;
        if let Some(m) = latest {
            let bits = m.capture_time.to_bits();
            if self.last_capture_bits != Some(bits) {
                self.last_capture_bits = Some(bits);
                self.last_arrival = Some(now);
                match self.gate(now, m) {
                    None => {
                        self.accepted = Some(Accepted {
                            capture_time: m.capture_time,
                            position: m.position,
                            velocity: m.velocity,
                            orientation: m.orientation,
                        });
                        if self.good_count == 0 {
                            self.good_since = now;
                        }
                        self.good_count = self.good_count.saturating_add(1);
                    }
                    Some(r) => {
                        self.rejected += 1;
                        self.good_count = 0;
                        new_fault = Some(r);
                    }
                }
            }
        }
        // 2. The watchdog τ, on the control clock.
        let fault = match (new_fault, self.last_arrival) {
            // A broken control clock cannot run the watchdog: fail safe.
            _ if !now.is_finite() => {
                self.good_count = 0;
                Some(FaultReason::Stale)
            }
            (Some(r), _) => Some(r),
            (None, None) => Some(FaultReason::NoMeasurement),
            (None, Some(t)) if now - t > self.config.watchdog_timeout + TIME_EPS => {
                self.good_count = 0;
                Some(FaultReason::Stale)
            }
            _ => None,
        };
        // 3. Mode switches (eqns (6), (7)) with hysteresis on the way back.
        if let Some(r) = fault {
            self.fault = r;
            if let Mode::Tracking = self.mode {
                self.mode = match (self.config.safe_state, &self.accepted) {
                    (SafeStatePolicy::HoldLast { .. }, Some(a)) => Mode::Holding {
                        since: now,
                        target: a.position,
                    },
                    _ => Mode::Safe {
                        target: self.safe_target(state, self.fallback()),
                    },
                };
            }
        }
        if let (Mode::Holding { since, .. }, SafeStatePolicy::HoldLast { grace_period, then }) =
            (self.mode, self.config.safe_state)
            && now - since > grace_period + TIME_EPS
        {
            self.mode = Mode::Safe {
                target: self.safe_target(state, then),
            };
        }
        if fault.is_none()
            && !matches!(self.mode, Mode::Tracking)
            && self.good_count >= self.config.recovery_samples
            && now - self.good_since >= self.config.recovery_time - TIME_EPS
        {
            self.mode = Mode::Tracking;
        }
        // 4. The target of this cycle (eqn (6)), then eqns (8) and (9).
        let (p_des, v_des, orientation) = match (self.mode, &self.accepted) {
            (Mode::Tracking, Some(a)) => {
                // Predict the measured target to this cycle (latency <= max_latency).
                let age = (now - a.capture_time).max(0.0);
                (a.position + a.velocity * age, a.velocity, a.orientation)
            }
            (Mode::Holding { target, .. }, _) | (Mode::Safe { target }, _) => {
                (target, Vector3::zeros(), None)
            }
            (Mode::Tracking, None) => (state.position, Vector3::zeros(), None),
        };
        let ws = &self.config.workspace;
        let p_lim = ws
            .project_inset(&p_des, self.config.margin.max(NUMERICAL_INSET))
            .unwrap_or(state.position);
        let clamped = (p_lim - p_des).norm() > 1e-12;
        let adapted = adapt_target(&p_lim, &v_des, state, ws, &self.config.limits);
        let verdict = match self.mode {
            Mode::Tracking if clamped => Verdict::Clamped,
            Mode::Tracking => Verdict::Tracking,
            Mode::Holding { .. } => Verdict::Holding(self.fault),
            Mode::Safe { .. } => Verdict::Safe(self.fault),
        };
        if verdict != self.verdict {
            self.events.push(Event {
                time: now,
                from: self.verdict,
                to: verdict,
            });
            self.verdict = verdict;
        }
        TargetCommand {
            time: now,
            position: adapted.position,
            velocity: adapted.velocity,
            acceleration: Vector3::zeros(),
            orientation,
            verdict,
            adaptation: adapted.adaptation,
        }
    }
}
