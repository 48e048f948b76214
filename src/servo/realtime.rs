//! Real-time mode: the controller, the robot and the vision each in a thread of their own,
//! joined only by wait-free latest-value mailboxes ([`crate::vision::mailbox`]), the way the
//! controller of a real 1 kHz robot is joined to its robot interface.
//!
//! ```text
//!             StatePacket { seq k, q, q̇ }               TorqueCommand { seq k, τ }
//!  robot ─────────────────────────────► control ──────────────────────────────► robot
//!  (paced: tick k at k·T on the wall    (waits for state k, runs the control     (tick k+1 applies
//!   clock, steps the rapier plant,       part, answers before tick k+1)           τ_k, steps, sends
//!   sends state k)                              ▲                                 state k+1)
//!        │ SceneView { ball, sight per camera }  │ TargetMeasurement (newest)
//!        └──────────────────────────────► vision (renders + tracks at 60 Hz on the wall clock)
//! ```
//!
//! # The contract between controller and robot
//!
//! * The **robot** thread owns the clock. Tick `k` happens at `start + k·T` on the wall clock:
//!   it takes the newest torque command, steps the plant by `T` with it, and publishes the
//!   [`StatePacket`] `k` (the joint state at `k·T`). A tick that finds no command answering
//!   state `k − 1` (none fresh, or an older one) counts as a **missed command**: the robot holds
//!   the last torques, as a drive does on a lost packet. A tick that starts more than `T` after
//!   its deadline (the simulated robot itself fell behind) is a **late tick**.
//! * The **control** thread is paced by the robot: it sleeps until state `k` is due, waits
//!   (spinning, with yields) for it, runs the control part ([`ServoController::cycle`]) on it
//!   and publishes [`TorqueCommand`] `k`. Its **lateness** in cycle `k` is the instant τ_k was
//!   ready minus the deadline `start + (k+1)·T` (negative: slack); a cycle with lateness > 0 is
//!   a **control overrun**. Its **response** is τ ready minus the instant the state packet
//!   was sent (wake-up + control part, what the controller itself costs). If it falls behind,
//!   it takes the newest state and counts the states it **skipped**. The control clock handed
//!   to the supervisor is the wall-clock time since the start, so the watchdog sees real time.
//! * The control thread's cycle does not allocate, lock, log or format: the mailboxes are
//!   wait-free triple buffers, the records are pushed into storage reserved at set-up, and the
//!   control part is allocation-free but for clarabel's `solve` (one allocation per call, on
//!   the cycles whose QP needs clarabel). `tests/servo_alloc.rs` counts the heap operations of
//!   every real-time control cycle through a [`CycleHook`].
//!
//! # A real robot interface in place of the simulated robot
//!
//! Only the robot thread changes. A real 1 kHz interface (for the LWR IV: KUKA FRI, joint
//! impedance mode with zero stiffness and damping, see [`crate::plant`]) runs a thread that
//! blocks on the robot's UDP state packet, publishes it as a [`StatePacket`] (the packet's
//! sequence number as `seq`, the measured q and q̇, the send instant), takes the newest
//! [`TorqueCommand`] from the mailbox and writes it into its reply (minus g(q) for FRI),
//! counting a command that does not answer the previous state as missed — the robot's clock
//! paces everything, exactly as the simulated robot's wall clock does here. The control
//! thread, its mailboxes and its records are unchanged. The simulated robot also moves the
//! scene (ball, occluders) and tells the vision thread which cameras an occluder covers; with
//! real cameras the vision thread reads them instead.
//!
//! # Vision
//!
//! The vision thread renders and tracks the synthetic rig on the wall clock (capture times =
//! wall time since the start), with the ball where the robot thread last placed it and what the
//! robot's scene says each camera sees of it (covered by a hand; with
//! [`OcclusionModel::Scene`](super::OcclusionModel::Scene) also partly hidden by the robot or an
//! obstacle). A
//! [`FaultKind::Stall`](super::FaultKind::Stall) blocks this thread for real (it sleeps through
//! the interval), so the supervisor's watchdog must catch it.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use nalgebra::{SVector, Vector3};

use super::controller::{ControlOutput, ServoController};
use super::report::{CycleReport, CycleStats, VisionEvent};
use super::scenario::{DOF, Scenario, ServoError};
use super::sim::{CameraSight, LoopParts, SceneDriver};
use crate::Real;
use crate::model::{Data, FrameId, Model, forward_kinematics, frame_placement};
use crate::osc::JointState;
use crate::plant::{CommandStatus, JointMeasurement, Plant, RapierPlant, StepStatus};
use crate::vision::{MailboxReader, MailboxWriter, TargetMeasurement, mailbox};

/// The robot's state packet of tick `seq`: what a 1 kHz robot interface sends every tick.
/// Plain data, `Copy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StatePacket {
    /// Tick number `k`: the state at `k·T` on the robot's clock.
    pub seq: u64,
    /// The joint state (time on the robot's clock [s], q [rad], q̇ [rad/s], τ applied [N·m]).
    pub joint: JointMeasurement<DOF>,
    /// When the packet was sent: wall-clock time since the start of the run [s].
    pub sent: Real,
}

/// The controller's answer to [`StatePacket`] `seq`. Plain data, `Copy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueCommand {
    /// Sequence number of the state packet it answers.
    pub seq: u64,
    /// Joint torques to hold from the next tick on [N·m].
    pub tau: [Real; DOF],
}

/// What the robot's scene shows the cameras, published every tick for the vision thread.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SceneView {
    /// True ball position, base frame [m].
    ball: Vector3<Real>,
    /// What each camera (left, right) sees of the ball.
    sights: [CameraSight; 2],
}

/// How long a real-time run lasts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealtimeConfig {
    /// Run at least this long on the control clock (wall time since the start) [s].
    pub duration: Real,
    /// Then go on until the controller has received this many measurements captured at or
    /// after the given time [s]: `(time, count)`; `None`: stop after `duration`. Makes a test
    /// wait on what the vision actually delivered rather than on a fixed wall time.
    pub measurements_after: Option<(Real, usize)>,
    /// Wall-clock limit of the run [s]: it stops then whatever the conditions above
    /// ([`RealtimeRun::timed_out`] says so). Also sizes the records reserved at set-up.
    pub timeout: Real,
    /// `SCHED_FIFO` priority (1–99) for the control and robot threads, as a real 1 kHz
    /// controller runs, and 10 less (at least 1) for the vision thread; `None`: normal
    /// scheduling. Needs `CAP_SYS_NICE` (or root); where the
    /// OS refuses, the run goes on at normal priority and [`RealtimeRun::priority`] says why.
    pub priority: Option<i32>,
}

impl RealtimeConfig {
    /// The scenario's duration, no measurement condition, a timeout of twice the duration
    /// plus 5 s.
    pub fn of(scenario: &Scenario) -> Self {
        Self {
            duration: scenario.duration,
            measurements_after: None,
            timeout: 2.0 * scenario.duration + 5.0,
            priority: None,
        }
    }

    fn validate(&self) -> Result<(), ServoError> {
        let bad = |field: &str, value: Real, expected: &'static str| {
            Err(ServoError::Field {
                field: format!("realtime.{field}"),
                value: format!("{value}"),
                expected,
            })
        };
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return bad("duration", self.duration, "a finite duration > 0 [s]");
        }
        if !(self.timeout.is_finite() && self.timeout >= self.duration && self.timeout <= 3600.0) {
            return bad("timeout", self.timeout, "a timeout in [duration, 3600] s");
        }
        if let Some((t, _)) = self.measurements_after
            && !t.is_finite()
        {
            return bad("measurements_after", t, "a finite time [s]");
        }
        if let Some(p) = self.priority
            && !(1..=99).contains(&p)
        {
            return bad("priority", p as Real, "a SCHED_FIFO priority in 1..=99");
        }
        Ok(())
    }
}

/// Puts the calling thread under `SCHED_FIFO` with `priority` (1–99): it then runs whenever it
/// is ready, before every normally scheduled thread (the kernel's real-time throttling still
/// leaves others 5 % by default). Needs `CAP_SYS_NICE` (or root); Linux only.
pub fn set_realtime_priority(priority: i32) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: `param` is a valid sched_param; pthread_self() is the calling thread.
        let rc =
            unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
        if rc == 0 {
            Ok(())
        } else {
            Err(std::io::Error::from_raw_os_error(rc))
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = priority;
        Err(std::io::Error::new(
            std::io::ErrorKind::Unsupported,
            "SCHED_FIFO is only set on Linux",
        ))
    }
}

/// The vision thread's `SCHED_FIFO` priority when the loop's threads run at `p`: 10 below
/// (at least 1).
fn vision_priority(p: i32) -> i32 {
    (p - 10).max(1)
}

/// Called around the work of every control cycle in the control thread (e.g. to count its heap
/// operations). `around` must call `cycle` exactly once.
pub trait CycleHook: Send {
    /// Runs `cycle` (one control cycle's work: mailboxes, control part, record).
    fn around(&mut self, cycle: &mut dyn FnMut());
}

/// The hook that only runs the cycle.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoHook;

impl CycleHook for NoHook {
    fn around(&mut self, cycle: &mut dyn FnMut()) {
        cycle();
    }
}

/// The outcome of a real-time run.
#[derive(Debug)]
pub struct RealtimeRun {
    /// One report per control cycle whose torques the robot then stepped with (the last
    /// control cycle may have none), in order; `cycle` is the state's sequence number.
    pub reports: Vec<CycleReport>,
    /// Per control cycle: τ ready minus its deadline (the robot's next tick) [µs]; ≤ 0: in time.
    pub lateness_us: Vec<Real>,
    /// Per control cycle: τ ready minus the instant the state packet was sent [µs].
    pub response_us: Vec<Real>,
    /// Control overruns: cycles with lateness > 0.
    pub overruns: usize,
    /// Largest lateness of the run [µs] (negative: the smallest slack).
    pub max_lateness_us: Real,
    /// States the controller never saw (it fell behind and took the newest).
    pub skipped_states: u64,
    /// Robot ticks (after the first) whose command did not answer the previous state.
    pub missed_commands: usize,
    /// Robot ticks that started more than one period after their deadline.
    pub late_ticks: usize,
    /// Robot ticks run (plant steps).
    pub ticks: usize,
    /// Measurements the vision thread published.
    pub published: usize,
    /// Fresh measurements the controller received.
    pub received: usize,
    /// The run hit [`RealtimeConfig::timeout`] before its conditions were met.
    pub timed_out: bool,
    /// [`RealtimeConfig::priority`]: `None` not asked for; `Some(Ok(p))` the control and robot
    /// threads ran under `SCHED_FIFO` `p` (the vision thread 10 below); `Some(Err(why))` the OS refused (the run went on at normal priority).
    pub priority: Option<Result<i32, String>>,
}

impl RealtimeRun {
    /// Statistics of the per-cycle lateness [µs].
    pub fn lateness(&self) -> CycleStats {
        CycleStats::of(&self.lateness_us)
    }

    /// Statistics of the per-cycle response [µs].
    pub fn response(&self) -> CycleStats {
        CycleStats::of(&self.response_us)
    }
}

/// One line of the pacing figures (set-up / report time, not the control cycle).
impl std::fmt::Display for RealtimeRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (late, resp) = (self.lateness(), self.response());
        write!(
            f,
            "real time: {} control cycles for {} robot ticks; {} control overruns; lateness µs \
             (τ ready − next tick) mean {:.1} / p99 {:.1} / p99.9 {:.1} / max {:.1}; response µs \
             (state sent → τ ready) mean {:.1} / p99 {:.1} / p99.9 {:.1} / max {:.1}; {} missed \
             commands, {} late robot ticks, {} skipped states; measurements {} published, {} \
             received{}{}",
            self.lateness_us.len(),
            self.ticks,
            self.overruns,
            late.mean,
            late.p99,
            late.p999,
            late.max,
            resp.mean,
            resp.p99,
            resp.p999,
            resp.max,
            self.missed_commands,
            self.late_ticks,
            self.skipped_states,
            self.published,
            self.received,
            if self.timed_out { " (timed out)" } else { "" },
            match &self.priority {
                None => String::new(),
                Some(Ok(p)) => format!("; SCHED_FIFO {p}"),
                Some(Err(e)) => format!("; SCHED_FIFO refused ({e}), normal priority"),
            }
        )
    }
}

/// What the control thread records per cycle (reserved at set-up; `Copy`).
#[derive(Clone, Copy, Debug)]
struct ControlRecord {
    seq: u64,
    time: Real,
    vision: VisionEvent,
    measurement: Option<Vector3<Real>>,
    control: ControlOutput,
    q: [Real; DOF],
    v: [Real; DOF],
    vision_us: Real,
    lateness_us: Real,
    response_us: Real,
}

/// What the robot thread records per tick.
#[derive(Clone, Copy, Debug)]
struct RobotRecord {
    ball: Vector3<Real>,
    ball_velocity: Vector3<Real>,
    /// The step into this tick's state: command status, step status, contacts, µs.
    step: Option<(CommandStatus, StepStatus, usize, Real)>,
}

/// What the control thread hands back.
struct ControlLoop {
    records: Vec<ControlRecord>,
    skipped: u64,
    received: usize,
    timed_out: bool,
}

/// What the robot thread hands back.
struct RobotLoop {
    records: Vec<RobotRecord>,
    missed: usize,
    late: usize,
}

/// Runs `scenario` in real time per `config`.
///
/// # Errors
/// Set-up errors of any stage, a bad `config`, or a failed thread.
pub fn run(scenario: &Scenario, config: &RealtimeConfig) -> Result<RealtimeRun, ServoError> {
    run_with(scenario, config, NoHook).map(|(run, _)| run)
}

/// As [`run`], with `hook` called around every control cycle's work in the control thread;
/// the hook is handed back.
///
/// # Errors
/// As [`run`].
pub fn run_with<H: CycleHook>(
    scenario: &Scenario,
    config: &RealtimeConfig,
    mut hook: H,
) -> Result<(RealtimeRun, H), ServoError> {
    config.validate()?;
    let LoopParts {
        mut controller,
        mut plant,
        mut scene,
        model,
        tool,
        q0,
    } = LoopParts::new(scenario)?;
    // The ball's script must cover the whole run, not only the scenario's duration.
    scene.human = super::human::BallMotion::new(&scenario.ball, config.timeout + 1.0);
    let period = scenario.supervisor.cycle_time;
    let capacity = (config.timeout / period).ceil() as usize + 2;
    let (state_tx, state_rx) = mailbox::<Option<StatePacket>>(None);
    let (command_tx, command_rx) = mailbox::<Option<TorqueCommand>>(None);
    let (scene_tx, scene_rx) = mailbox::<SceneView>(SceneView {
        ball: Vector3::from(scenario.ball.center),
        sights: [CameraSight::Clear; 2],
    });
    let (meas_tx, meas_rx) = mailbox::<Option<TargetMeasurement>>(None);
    let stop = AtomicBool::new(false);
    let published = AtomicUsize::new(0);
    #[cfg(feature = "vision")]
    let vision = super::sim::build_vision(scenario)?;
    #[cfg(not(feature = "vision"))]
    let vision = ();
    let epoch = Instant::now();
    let (control, robot, vision_ok) = std::thread::scope(|s| {
        let (stop, published) = (&stop, &published);
        let robot = std::thread::Builder::new()
            .name("otg-servo-robot".into())
            .spawn_scoped(s, {
                let plant = &mut plant;
                let scene = &scene;
                move || {
                    let priority = config.priority.map(set_realtime_priority);
                    let out = robot_loop(
                        plant, scene, period, capacity, epoch, stop, state_tx, command_rx, scene_tx,
                    );
                    (out, priority)
                }
            });
        let vision = std::thread::Builder::new()
            .name("otg-servo-vision".into())
            .spawn_scoped(s, {
                let faults = &scenario.faults;
                move || {
                    // Below the loop's threads, above every normally scheduled one (a camera
                    // thread that the build next door starves looks like a stalled camera).
                    let priority = config
                        .priority
                        .map(|p| set_realtime_priority(vision_priority(p)));
                    vision_loop(vision, faults, epoch, stop, published, meas_tx, scene_rx);
                    priority
                }
            });
        let control = std::thread::Builder::new()
            .name("otg-servo-control".into())
            .spawn_scoped(s, {
                let controller = &mut controller;
                let hook = &mut hook;
                move || {
                    let links = ControlLinks {
                        state: state_rx,
                        command: command_tx,
                        measurements: meas_rx,
                    };
                    let priority = config.priority.map(set_realtime_priority);
                    let out = control_loop(
                        controller, hook, links, config, period, capacity, epoch, q0, stop,
                    );
                    (out, priority)
                }
            });
        // Whatever happens to the control thread, the others must stop.
        let control = match control {
            Ok(h) => h.join().map_err(|_| "control thread panicked"),
            Err(_) => Err("control thread could not be spawned"),
        };
        stop.store(true, Ordering::Release);
        let robot = match robot {
            Ok(h) => h.join().map_err(|_| "robot thread panicked"),
            Err(_) => Err("robot thread could not be spawned"),
        };
        let vision_ok = match vision {
            Ok(h) => h.join().map_err(|_| "vision thread panicked"),
            Err(_) => Err("vision thread could not be spawned"),
        };
        (control, robot, vision_ok)
    });
    let fail = |what: &str| ServoError::Field {
        field: "realtime".into(),
        value: what.into(),
        expected: "threads that can be spawned and do not panic",
    };
    let (control, control_priority) = control.map_err(fail)?;
    let (robot, robot_priority) = robot.map_err(fail)?;
    let vision_priority = vision_ok.map_err(fail)?;
    let published = published.load(Ordering::Acquire);
    let mut run = merge(&model, tool, control, robot, published);
    run.priority = config.priority.map(|p| {
        match control_priority
            .into_iter()
            .chain(robot_priority)
            .chain(vision_priority)
            .find_map(Result::err)
        {
            Some(e) => Err(e.to_string()),
            None => Ok(p),
        }
    });
    Ok((run, hook))
}

/// The control thread's ends of the mailboxes.
struct ControlLinks {
    state: MailboxReader<Option<StatePacket>>,
    command: MailboxWriter<Option<TorqueCommand>>,
    measurements: MailboxReader<Option<TargetMeasurement>>,
}

/// Sleeps until shortly before `deadline`, then spins to it.
fn wait_until(deadline: Instant) {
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
}

fn at(epoch: Instant, period: Real, k: u64) -> Instant {
    epoch + Duration::from_secs_f64(k as Real * period)
}

#[allow(clippy::too_many_arguments)]
fn control_loop<H: CycleHook>(
    controller: &mut ServoController,
    hook: &mut H,
    mut links: ControlLinks,
    config: &RealtimeConfig,
    period: Real,
    capacity: usize,
    epoch: Instant,
    q0: [Real; DOF],
    stop: &AtomicBool,
) -> ControlLoop {
    let mut out = ControlLoop {
        records: Vec::with_capacity(capacity),
        skipped: 0,
        received: 0,
        timed_out: false,
    };
    let timeout = epoch + Duration::from_secs_f64(config.timeout);
    let mut joint = JointState::at_rest(&q0);
    let mut latest: Option<TargetMeasurement> = None;
    let mut received_after = 0usize;
    let mut k = 0u64;
    let mut last_answered: Option<u64> = None;
    while out.records.len() < capacity && !stop.load(Ordering::Acquire) {
        // Done?
        let clock = epoch.elapsed().as_secs_f64();
        let enough = match config.measurements_after {
            Some((_, n)) => received_after >= n,
            None => true,
        };
        if clock >= config.duration && enough {
            break;
        }
        // Wait for state k (the robot cannot send it before its tick).
        wait_until(at(epoch, period, k));
        let packet = loop {
            if let Some(Some(p)) = links.state.take_fresh()
                && p.seq >= k
            {
                break Some(p);
            }
            if Instant::now() >= timeout {
                break None;
            }
            // Leave the core to the robot and vision threads while waiting (2 cores here).
            std::thread::yield_now();
        };
        let Some(packet) = packet else {
            out.timed_out = true;
            break;
        };
        // The OTG moves by every robot period since the last answered state (the skipped
        // ones too), so the reference keeps the robot's clock.
        let periods = last_answered.map_or(1, |l: u64| packet.seq - l);
        last_answered = Some(packet.seq);
        out.skipped += packet.seq - k;
        k = packet.seq;
        let deadline = at(epoch, period, k + 1);
        hook.around(&mut || {
            let clock = epoch.elapsed().as_secs_f64();
            let tv = Instant::now();
            let mut event = VisionEvent::None;
            if let Some(Some(m)) = links.measurements.take_fresh() {
                event = if m.valid {
                    VisionEvent::Valid
                } else {
                    VisionEvent::Invalid
                };
                out.received += 1;
                if let Some((after, _)) = config.measurements_after
                    && m.capture_time >= after
                {
                    received_after += 1;
                }
                latest = Some(m);
            }
            let vision_us = tv.elapsed().as_secs_f64() * 1e6;
            joint.q.copy_from(&packet.joint.q);
            joint.v.copy_from(&packet.joint.v);
            let control = controller.cycle_periods(
                clock,
                latest.as_ref(),
                &joint,
                u32::try_from(periods).unwrap_or(u32::MAX),
            );
            links.command.publish(Some(TorqueCommand {
                seq: k,
                tau: control.tau,
            }));
            let ready = Instant::now();
            let lateness_us = if ready >= deadline {
                (ready - deadline).as_secs_f64() * 1e6
            } else {
                -((deadline - ready).as_secs_f64() * 1e6)
            };
            let response_us =
                (ready.saturating_duration_since(epoch).as_secs_f64() - packet.sent) * 1e6;
            let mut q = [0.0; DOF];
            let mut v = [0.0; DOF];
            q.copy_from_slice(joint.q.as_slice());
            v.copy_from_slice(joint.v.as_slice());
            out.records.push(ControlRecord {
                seq: k,
                time: clock,
                vision: event,
                measurement: latest.map(|m| m.position),
                control,
                q,
                v,
                vision_us,
                lateness_us,
                response_us,
            });
        });
        k += 1;
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn robot_loop(
    plant: &mut RapierPlant<DOF>,
    scene: &SceneDriver,
    period: Real,
    capacity: usize,
    epoch: Instant,
    stop: &AtomicBool,
    mut state: MailboxWriter<Option<StatePacket>>,
    mut commands: MailboxReader<Option<TorqueCommand>>,
    mut view: MailboxWriter<SceneView>,
) -> RobotLoop {
    let mut out = RobotLoop {
        records: Vec::with_capacity(capacity + 1),
        missed: 0,
        late: 0,
    };
    let mut publish =
        |plant: &mut RapierPlant<DOF>,
         out: &mut RobotLoop,
         k: u64,
         step: Option<(CommandStatus, StepStatus, usize, Real)>| {
            let t = k as Real * period;
            scene.place_occluders(plant, t);
            let (ball, ball_velocity) = scene.human.state(t);
            view.publish(SceneView {
                ball,
                sights: scene.sights(plant, &ball),
            });
            state.publish(Some(StatePacket {
                seq: k,
                joint: plant.measurement(),
                sent: epoch.elapsed().as_secs_f64(),
            }));
            out.records.push(RobotRecord {
                ball,
                ball_velocity,
                step,
            });
        };
    publish(plant, &mut out, 0, None);
    let mut last_status = CommandStatus::Applied;
    let mut k = 0u64;
    while !stop.load(Ordering::Acquire) {
        k += 1;
        let deadline = at(epoch, period, k);
        wait_until(deadline);
        if stop.load(Ordering::Acquire) {
            break;
        }
        let start = Instant::now();
        if start.saturating_duration_since(deadline).as_secs_f64() > period {
            out.late += 1;
        }
        match commands.take_fresh() {
            Some(Some(c)) => {
                if c.seq + 1 != k {
                    out.missed += 1;
                }
                last_status = plant.command(&SVector::from(c.tau));
            }
            _ => out.missed += 1,
        }
        // The ball during this step is where it was at the state the command answered.
        if let Some(r) = out.records.last() {
            let b = r.ball;
            plant.set_ball_pose(&nalgebra::Isometry3::translation(b.x, b.y, b.z));
        }
        let step_status = plant.step();
        let contacts = plant.obstacle_contacts();
        let plant_us = start.elapsed().as_secs_f64() * 1e6;
        publish(
            plant,
            &mut out,
            k,
            Some((last_status, step_status, contacts, plant_us)),
        );
    }
    out
}

#[cfg(feature = "vision")]
fn vision_loop(
    mut vision: crate::vision::SimulatedVision,
    faults: &[super::scenario::FaultSpec],
    epoch: Instant,
    stop: &AtomicBool,
    published: &AtomicUsize,
    mut out: MailboxWriter<Option<TargetMeasurement>>,
    mut scene: MailboxReader<SceneView>,
) {
    use super::scenario::FaultKind;
    while !stop.load(Ordering::Acquire) {
        let now = epoch.elapsed().as_secs_f64();
        if let Some(f) = faults
            .iter()
            .find(|f| f.kind == FaultKind::Stall && f.active(now))
        {
            // A real stall: the thread is blocked until the fault ends.
            std::thread::sleep(Duration::from_secs_f64((f.end - now).max(0.0)));
            continue;
        }
        let view = scene.latest();
        if vision.rig().next_capture_time() <= now {
            super::sim::inject_sights(vision.rig_mut(), &view.sights);
        }
        match vision.step(now, nalgebra::Point3::from(view.ball)) {
            Ok(Some(m)) => {
                out.publish(Some(m));
                published.fetch_add(1, Ordering::AcqRel);
            }
            Ok(None) => {}
            Err(_) => break,
        }
        std::thread::sleep(Duration::from_micros(500));
    }
}

#[cfg(not(feature = "vision"))]
fn vision_loop(
    _vision: (),
    _faults: &[super::scenario::FaultSpec],
    _epoch: Instant,
    _stop: &AtomicBool,
    _published: &AtomicUsize,
    _out: MailboxWriter<Option<TargetMeasurement>>,
    _scene: MailboxReader<SceneView>,
) {
}

/// The control records joined with the robot records into cycle reports (after the run;
/// allocates).
fn merge(
    model: &Model,
    tool: FrameId,
    control: ControlLoop,
    robot: RobotLoop,
    published: usize,
) -> RealtimeRun {
    let mut data = Data::new(model);
    let mut reports = Vec::with_capacity(control.records.len());
    for c in &control.records {
        let k = c.seq as usize;
        let (Some(now), Some(next)) = (robot.records.get(k), robot.records.get(k + 1)) else {
            continue;
        };
        let Some((command_status, step_status, obstacle_contacts, plant_us)) = next.step else {
            continue;
        };
        let (tool_position, tool_orientation) =
            match forward_kinematics(model, &mut data, c.q.as_slice()) {
                Ok(()) => {
                    let x = frame_placement(model, &data, tool);
                    (
                        x.translation,
                        nalgebra::UnitQuaternion::from_rotation_matrix(
                            &nalgebra::Rotation3::from_matrix_unchecked(x.rotation),
                        ),
                    )
                }
                Err(_) => (
                    Vector3::repeat(Real::NAN),
                    nalgebra::UnitQuaternion::identity(),
                ),
            };
        reports.push(CycleReport {
            cycle: c.seq,
            time: c.time,
            ball: now.ball,
            ball_velocity: now.ball_velocity,
            vision: c.vision,
            measurement: c.measurement,
            control: c.control,
            tool_position,
            tool_orientation,
            q: c.q,
            v: c.v,
            command_status,
            step_status,
            obstacle_contacts,
            vision_us: c.vision_us,
            plant_us,
        });
    }
    let lateness_us: Vec<Real> = control.records.iter().map(|c| c.lateness_us).collect();
    let response_us = control.records.iter().map(|c| c.response_us).collect();
    RealtimeRun {
        reports,
        overruns: lateness_us.iter().filter(|l| **l > 0.0).count(),
        max_lateness_us: lateness_us
            .iter()
            .copied()
            .fold(Real::NEG_INFINITY, Real::max),
        lateness_us,
        response_us,
        skipped_states: control.skipped,
        missed_commands: robot.missed,
        late_ticks: robot.late,
        ticks: robot.records.len().saturating_sub(1),
        published,
        received: control.received,
        timed_out: control.timed_out,
        priority: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_priority_outside_sched_fifo_range_is_rejected_by_name() {
        let mut config = RealtimeConfig {
            duration: 1.0,
            measurements_after: None,
            timeout: 2.0,
            priority: Some(0),
        };
        match config.validate() {
            Err(ServoError::Field { field, .. }) => assert_eq!(field, "realtime.priority"),
            other => panic!("expected a field error, got {other:?}"),
        }
        config.priority = Some(100);
        assert!(config.validate().is_err());
        config.priority = Some(99);
        assert!(config.validate().is_ok());
    }

    #[test]
    fn the_os_refuses_an_invalid_sched_fifo_priority() {
        // 1–99 is Linux's SCHED_FIFO range; 1000 is refused whatever the privileges.
        assert!(set_realtime_priority(1000).is_err());
    }
}
