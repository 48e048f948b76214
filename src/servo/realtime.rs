//! Real-time mode: the control loop paced on the wall clock in a dedicated thread, the vision
//! stage in a thread of its own, the two joined by wait-free mailboxes
//! ([`crate::vision::mailbox`]).
//!
//! * control thread: every period T it waits for its deadline `start + k·T` (sleep, then a
//!   short spin), reads the newest measurement from the mailbox and runs the control part
//!   ([`Simulation::control_at`]); the torques are then handed to the plant, which steps
//!   ([`Simulation::actuate`]). The pacing statistics are the **controller's**: the *control
//!   latency* of a cycle is the time from its deadline to its torques being ready, and a cycle
//!   whose torques are not ready by the next deadline is a **control overrun**. The plant step
//!   is the robot's work (a real robot interface does not spend the controller's cycle on
//!   physics); it is timed separately, and cycles whose plant step ends after the next
//!   deadline are counted as **plant overruns** (they delay the next cycle's start, which then
//!   shows up in its control latency). The control clock handed to the supervisor is the
//!   wall-clock time since the start (the OTG still advances T per cycle).
//! * vision thread: renders and tracks the synthetic rig on the wall clock (capture times =
//!   wall time since start), the ball where the control thread last published it. A
//!   [`FaultKind::Stall`](super::FaultKind::Stall) in the schedule blocks this thread for real (it sleeps through the
//!   interval), so the supervisor's watchdog must catch it; covered cameras are injected
//!   directly into the rig (no line-of-sight query: the plant lives in the other thread).
//!
//! The plant (rapier) runs inside the control thread, after the control part, as the stand-in
//! for the robot; it allocates, which a real robot interface would not.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use nalgebra::Vector3;

use super::report::CycleReport;
use super::scenario::{Scenario, ServoError};
use super::sim::Simulation;
use crate::Real;
use crate::vision::{MailboxReader, MailboxWriter, TargetMeasurement, mailbox};

/// The outcome of a real-time run.
#[derive(Debug)]
pub struct RealtimeRun {
    /// Every cycle's report.
    pub reports: Vec<CycleReport>,
    /// Control overruns: cycles whose torques were ready only after the next cycle's deadline.
    pub overruns: usize,
    /// Worst control latency past one period: max over cycles of (deadline → torques ready)
    /// − T, or 0 if every cycle was in time [µs].
    pub max_lateness_us: Real,
    /// Control latency (deadline → torques ready) per cycle [µs]: start jitter + control part.
    pub control_latency_us: Vec<Real>,
    /// Plant overruns: cycles whose plant step ended after the next cycle's deadline.
    pub plant_overruns: usize,
    /// Measurements the vision thread published.
    pub published: usize,
}

/// Links of the simulation to an external vision thread.
pub(super) struct ExternalVision {
    /// Newest measurement from the vision thread.
    pub measurements: MailboxReader<Option<TargetMeasurement>>,
    /// Ball position for the vision thread.
    pub ball: MailboxWriter<Vector3<Real>>,
}

/// Runs `cycles` cycles of `scenario` in real time (wall-clock paced).
///
/// # Errors
/// Set-up errors of any stage, or a failed thread.
pub fn run(scenario: &Scenario, cycles: usize) -> Result<RealtimeRun, ServoError> {
    let (meas_tx, meas_rx) = mailbox::<Option<TargetMeasurement>>(None);
    let (ball_tx, ball_rx) = mailbox::<Vector3<Real>>(Vector3::from(scenario.ball.center));
    let stop = Arc::new(AtomicBool::new(false));
    let mut sim = Simulation::new(scenario)?;
    sim.set_external_vision(ExternalVision {
        measurements: meas_rx,
        ball: ball_tx,
    });
    let epoch = Instant::now();
    let vision = vision_thread(scenario, meas_tx, ball_rx, Arc::clone(&stop), epoch)?;
    let period = scenario.supervisor.cycle_time;
    let control = std::thread::Builder::new()
        .name("otg-servo-control".into())
        .spawn(move || -> Result<Loop, ServoError> {
            let mut out = Loop {
                reports: Vec::with_capacity(cycles),
                latency: Vec::with_capacity(cycles),
                overruns: 0,
                plant_overruns: 0,
                worst: 0.0,
            };
            let start = epoch;
            let period_us = period * 1e6;
            for k in 0..cycles {
                let deadline = start + Duration::from_secs_f64(k as Real * period);
                let now = Instant::now();
                if deadline > now {
                    let wait = deadline - now;
                    if wait > Duration::from_micros(300) {
                        std::thread::sleep(wait - Duration::from_micros(200));
                    }
                    while Instant::now() < deadline {
                        std::hint::spin_loop();
                    }
                }
                let clock = start.elapsed().as_secs_f64();
                let Some(pending) = sim.control_at(clock)? else {
                    break;
                };
                let ready = Instant::now();
                let latency = ready.saturating_duration_since(deadline).as_secs_f64() * 1e6;
                out.latency.push(latency);
                if latency > period_us {
                    out.overruns += 1;
                    out.worst = out.worst.max(latency - period_us);
                }
                // The robot's half: the plant applies τ for one period.
                out.reports.push(sim.actuate(pending));
                let next = deadline + Duration::from_secs_f64(period);
                if Instant::now() > next {
                    out.plant_overruns += 1;
                }
            }
            Ok(out)
        })
        .map_err(|e| thread_error("control", &e))?;
    let result = control.join();
    stop.store(true, Ordering::Release);
    let published = vision.join().unwrap_or(0);
    let out = match result {
        Ok(r) => r?,
        Err(_) => {
            return Err(ServoError::Field {
                field: "realtime".into(),
                value: "control thread".into(),
                expected: "a control thread that does not panic",
            });
        }
    };
    Ok(RealtimeRun {
        reports: out.reports,
        overruns: out.overruns,
        max_lateness_us: out.worst,
        control_latency_us: out.latency,
        plant_overruns: out.plant_overruns,
        published,
    })
}

/// What the control thread hands back.
struct Loop {
    reports: Vec<CycleReport>,
    latency: Vec<Real>,
    overruns: usize,
    plant_overruns: usize,
    worst: Real,
}

fn thread_error(which: &str, e: &std::io::Error) -> ServoError {
    ServoError::Field {
        field: "realtime".into(),
        value: format!("{which} thread: {e}"),
        expected: "a thread that can be spawned",
    }
}

#[cfg(feature = "vision")]
fn vision_thread(
    scenario: &Scenario,
    mut out: MailboxWriter<Option<TargetMeasurement>>,
    mut ball: MailboxReader<Vector3<Real>>,
    stop: Arc<AtomicBool>,
    epoch: Instant,
) -> Result<std::thread::JoinHandle<usize>, ServoError> {
    use super::scenario::FaultKind;
    use crate::vision::{Camera, Fault};
    let mut vision = super::sim::build_vision(scenario)?;
    let faults = scenario.faults.clone();
    std::thread::Builder::new()
        .name("otg-servo-vision".into())
        .spawn(move || {
            let start = epoch;
            let mut published = 0;
            while !stop.load(Ordering::Acquire) {
                let now = start.elapsed().as_secs_f64();
                if let Some(f) = faults
                    .iter()
                    .find(|f| f.kind == FaultKind::Stall && f.active(now))
                {
                    // A real stall: the thread is blocked until the fault ends.
                    std::thread::sleep(Duration::from_secs_f64((f.end - now).max(0.0)));
                    continue;
                }
                if vision.rig().next_capture_time() <= now {
                    for cam in [Camera::Left, Camera::Right] {
                        if faults
                            .iter()
                            .any(|f| f.kind == FaultKind::CoverCamera(cam) && f.active(now))
                        {
                            vision
                                .rig_mut()
                                .inject(Fault::CoveredCamera { camera: cam });
                        }
                    }
                }
                let b = ball.latest();
                match vision.step(now, nalgebra::Point3::from(b)) {
                    Ok(Some(m)) => {
                        out.publish(Some(m));
                        published += 1;
                    }
                    Ok(None) => {}
                    Err(_) => break,
                }
                std::thread::sleep(Duration::from_micros(500));
            }
            published
        })
        .map_err(|e| thread_error("vision", &e))
}

#[cfg(not(feature = "vision"))]
fn vision_thread(
    _scenario: &Scenario,
    _out: MailboxWriter<Option<TargetMeasurement>>,
    _ball: MailboxReader<Vector3<Real>>,
    _stop: Arc<AtomicBool>,
    _epoch: Instant,
) -> Result<std::thread::JoinHandle<usize>, ServoError> {
    std::thread::Builder::new()
        .spawn(|| 0)
        .map_err(|e| thread_error("vision", &e))
}
