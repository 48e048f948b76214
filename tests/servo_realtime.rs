#![cfg(feature = "vision")]
//! Real-time mode (real threads, wall-clock pacing; controller, robot and vision each in a
//! thread of their own): a stalled vision thread triggers the watchdog, and tracking resumes
//! when it comes back.
//!
//! Robust under load without weakening the assertions: the run does not end at a fixed wall
//! time but once the controller has received enough measurements captured after the stall
//! (with a generous timeout), and the watchdog is checked against the measurements that
//! actually arrived, not against the nominal frame rate.

mod servo_support;

use otg_servo::servo::realtime::{self, RealtimeConfig};
use otg_servo::servo::{CycleReport, FaultKind, FaultSpec, VisionEvent};
use otg_servo::target::{FaultReason, Verdict};

const STALL: (f64, f64) = (0.6, 0.8);

fn stale(r: &CycleReport) -> bool {
    r.control.command.verdict == Verdict::Safe(FaultReason::Stale)
}

#[test]
fn a_stalled_vision_thread_triggers_the_watchdog() {
    let mut sc = servo_support::scenario("smoke");
    sc.faults = vec![FaultSpec {
        kind: FaultKind::Stall,
        start: STALL.0,
        end: STALL.1,
    }];
    sc.duration = 1.2;
    let config = RealtimeConfig {
        duration: sc.duration,
        measurements_after: Some((STALL.1, 20)),
        timeout: 30.0,
        // As a real controller runs; where the OS refuses, the run says so and goes on.
        priority: Some(50),
    };
    let run = realtime::run(&sc, &config).expect("real-time run");
    println!("{run}");
    match &run.priority {
        Some(Ok(p)) => assert_eq!(*p, 50),
        Some(Err(why)) => assert!(!why.is_empty()),
        None => panic!("the priority asked for is not reported"),
    }
    let mut last = None;
    for r in &run.reports {
        let v = r.control.command.verdict;
        if last != Some(v) {
            println!("{:.3} s: {v:?}", r.time);
            last = Some(v);
        }
    }
    // The run ended on its conditions, not on the timeout.
    assert!(!run.timed_out, "no 20 measurements after the stall in 30 s");
    // It ran past the stall, and to its duration but for up to two cycle gaps (a late
    // cycle may be the last one before the duration check ends the run, and the very last
    // control cycle has no report when the robot stopped before stepping with its torques).
    let times: Vec<f64> = run.reports.iter().map(|r| r.time).collect();
    let last_time = *times.last().expect("reports");
    let widest = times.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    assert!(
        last_time > STALL.1 && last_time + 2.0 * widest + 2e-3 >= sc.duration,
        "ended at {last_time} s (widest gap {widest} s)"
    );
    // Bookkeeping of the pacing is consistent.
    let n = run.lateness_us.len();
    assert_eq!(run.response_us.len(), n);
    assert!(run.reports.len() + 1 >= n && run.reports.len() <= n);
    assert_eq!(
        run.overruns,
        run.lateness_us.iter().filter(|l| **l > 0.0).count()
    );
    assert!(run.response_us.iter().all(|r| *r >= 0.0));
    let mut gaps = 0;
    for w in run.reports.windows(2) {
        assert!(w[1].cycle > w[0].cycle && w[1].time >= w[0].time);
        gaps += w[1].cycle - w[0].cycle - 1;
    }
    assert!(gaps <= run.skipped_states);
    assert!(run.ticks as u64 > run.reports.last().expect("reports").cycle);
    assert!(run.missed_commands <= run.ticks);
    assert!(run.received <= run.published && run.received >= 20);
    // Tracking before the stall.
    assert!(
        run.reports
            .iter()
            .any(|r| r.time < STALL.0 && r.control.command.verdict == Verdict::Tracking),
        "never tracked before the stall"
    );
    // The watchdog, checked on the arrivals that actually happened (the supervisor's clock
    // is the control clock, and a measurement arrives in the cycle that reports it): every
    // switch to `Stale` comes more than the watchdog timeout after the last arrival, and the
    // cycle before it was still within the timeout (it fires in the first cycle it may).
    let timeout = sc.supervisor.watchdog_timeout;
    let mut switches = Vec::new();
    let mut last_arrival = None;
    for (i, r) in run.reports.iter().enumerate() {
        if stale(r) && !(i > 0 && stale(&run.reports[i - 1])) {
            let arrival = last_arrival.expect("a measurement before the watchdog fired");
            let gap = r.time - arrival;
            assert!(
                gap > timeout - 1e-6,
                "stale at {} s only {gap} s after a measurement",
                r.time
            );
            let prev = &run.reports[i - 1];
            assert!(
                prev.time - arrival <= timeout + 1e-6,
                "stale only at {} s; the cycle at {} s already saw a {} s gap",
                r.time,
                prev.time,
                prev.time - arrival
            );
            switches.push(r.time);
        }
        // Every cycle that sees a gap beyond the timeout is stale.
        if let Some(arrival) = last_arrival
            && r.vision == VisionEvent::None
            && r.time - arrival > timeout + 1e-6
        {
            assert!(
                stale(r),
                "{} s after the last measurement at {} s: {:?}",
                r.time - arrival,
                r.time,
                r.control.command.verdict
            );
        }
        if r.vision != VisionEvent::None {
            last_arrival = Some(r.time);
        }
    }
    // The stall itself (the vision thread sleeps 0.2 s, 4× the timeout): the loop is stale
    // after its start and before the first measurement after it (having switched then, or
    // already stale from a gap just before it).
    let back = run
        .reports
        .iter()
        .find(|r| r.time >= STALL.1 && r.vision != VisionEvent::None)
        .expect("measurements after the stall")
        .time;
    assert!(
        run.reports
            .iter()
            .any(|r| r.time >= STALL.0 && r.time < back && stale(r)),
        "never stale between {} s and {back} s (switches at {switches:?})",
        STALL.0
    );
    assert!(!switches.is_empty());
    // The vision thread comes back and tracking resumes.
    assert!(
        run.reports
            .iter()
            .any(|r| r.time > STALL.1 && r.control.command.verdict == Verdict::Tracking),
        "tracking did not resume after the stall"
    );
}

#[test]
fn the_cli_runs_a_scenario_in_real_time() {
    let out = std::env::temp_dir().join(format!("otg_servo_rt_cli_{}", std::process::id()));
    let scenario = format!(
        "{}/examples/scenarios/smoke.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_otg-servo"))
        .args([
            "run",
            &scenario,
            "--realtime",
            "--no-plots",
            "--duration",
            "0.5",
        ])
        .arg("--out")
        .arg(&out)
        .status()
        .expect("otg-servo runs");
    assert!(status.success());
    let text = std::fs::read_to_string(out.join("realtime.json")).expect("realtime.json");
    let json: serde_json::Value = serde_json::from_str(&text).expect("json");
    let cycles = json["control_cycles"].as_u64().expect("control_cycles");
    let ticks = json["robot_ticks"].as_u64().expect("robot_ticks");
    assert!(
        cycles > 0 && cycles <= ticks + 1,
        "{cycles} cycles, {ticks} ticks"
    );
    assert!(
        json["lateness_us"]["max"]
            .as_f64()
            .expect("lateness")
            .is_finite()
    );
    assert_eq!(json["timed_out"], serde_json::Value::Bool(false));
    let summary = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
    let summary: serde_json::Value = serde_json::from_str(&summary).expect("json");
    assert_eq!(summary["workspace_violations"].as_u64(), Some(0));
    let _ = std::fs::remove_dir_all(&out);
}
