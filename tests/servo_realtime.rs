#![cfg(feature = "vision")]
//! Real-time mode (real threads, wall-clock pacing): a stalled vision thread triggers the
//! watchdog, and tracking resumes when it comes back.

mod servo_support;

use otg_servo::servo::{CycleStats, FaultKind, FaultSpec, realtime};
use otg_servo::target::{FaultReason, Verdict};

#[test]
fn a_stalled_vision_thread_triggers_the_watchdog() {
    let mut sc = servo_support::scenario("smoke");
    sc.faults = vec![FaultSpec {
        kind: FaultKind::Stall,
        start: 0.6,
        end: 0.8,
    }];
    sc.duration = 1.2;
    let run = realtime::run(&sc, sc.cycles()).expect("real-time run");
    let latency = CycleStats::of(&run.control_latency_us);
    println!(
        "real time: {} cycles, {} control overruns (worst {:.0} µs past T), {} plant overruns, \
         control latency µs mean {:.1} p99 {:.1} p99.9 {:.1} max {:.1}, {} measurements",
        run.reports.len(),
        run.overruns,
        run.max_lateness_us,
        run.plant_overruns,
        latency.mean,
        latency.p99,
        latency.p999,
        latency.max,
        run.published
    );
    assert_eq!(run.control_latency_us.len(), run.reports.len());
    assert!(run.overruns <= run.reports.len());
    assert_eq!(
        run.overruns,
        run.control_latency_us.iter().filter(|l| **l > 1e3).count()
    );
    for r in run
        .reports
        .iter()
        .filter(|r| r.vision != otg_servo::servo::VisionEvent::None)
        .take(3)
    {
        println!(
            "at {:.4} s: {:?} measurement {:?}",
            r.time, r.vision, r.measurement
        );
    }
    let mut last = None;
    for r in &run.reports {
        let v = r.control.command.verdict;
        if last != Some(v) {
            println!("{:.3} s: {v:?}", r.time);
            last = Some(v);
        }
    }
    assert_eq!(run.reports.len(), 1200);
    assert!(run.published > 30, "{} measurements", run.published);
    // Tracking before the stall.
    let tracking_before = run
        .reports
        .iter()
        .any(|r| r.time < 0.6 && matches!(r.control.command.verdict, Verdict::Tracking));
    assert!(tracking_before, "never tracked before the stall");
    // The watchdog fires: stale, not before the stall, and within the watchdog timeout after
    // the last frame that was delivered, plus the worst control latency of the run (wall-clock
    // control time: a late cycle delays the check by its lateness, no more).
    let stale = run
        .reports
        .iter()
        .find(|r| r.control.command.verdict == Verdict::Safe(FaultReason::Stale))
        .expect("the watchdog fired");
    assert!(stale.time >= 0.6, "stale at {} s", stale.time);
    let last_arrival_before = run
        .reports
        .iter()
        .filter(|r| r.time < stale.time && r.vision != otg_servo::servo::VisionEvent::None)
        .map(|r| r.time)
        .fold(0.0, f64::max);
    assert!(
        stale.time - last_arrival_before
            <= sc.supervisor.watchdog_timeout + latency.max * 1e-6 + 2e-3,
        "stale at {} s, last measurement at {} s",
        stale.time,
        last_arrival_before
    );
    // The vision thread comes back and tracking resumes.
    let resumed = run
        .reports
        .iter()
        .any(|r| r.time > 0.8 && matches!(r.control.command.verdict, Verdict::Tracking));
    assert!(resumed, "tracking did not resume after the stall");
}
