//! `otg-servo otg [--samples DT]`: one JSON object per stdin line in, one per stdout line out,
//! in order; for scripting, plotting and cross-checking trajectories.
//!
//! Input keys (arrays have one entry per DOF, 1 to 16 DOFs):
//! `current_position`, `target_position` (required with the position interface),
//! `current_velocity`, `current_acceleration`, `target_velocity`, `target_acceleration`
//! (missing = zeros), `max_velocity`, `max_acceleration`, `max_jerk` (required),
//! `min_velocity`, `min_acceleration`, `enabled` (optional), `synchronization`
//! (`"time"` | `"phase"` | `"time_if_necessary"` | `"none"`), `control_interface`
//! (`"position"` | `"velocity"`), `minimum_duration` [s], and `id` (any JSON value, echoed).
//!
//! Output: `id`, `status` (`"working"`, `"fallback_unsynchronized"`, `"fallback_brake"`, or
//! `"invalid_input"` with an `error` message), `duration` [s], `independent_min_durations`
//! [s per DOF], and with `--samples DT` a `samples` array of `{"t", "p", "v", "a"}` at
//! t = 0, DT, 2·DT, … and at t = duration. A line that does not parse or is invalid gets
//! `{"status": "invalid_input", "error": "..."}` and the tool goes on with the next line.

use std::io::{BufRead, Write};

use anyhow::Context;
use clap::Args as ClapArgs;
use otg_servo::Real;
use otg_servo::otg::{
    ControlInterface, FallbackKind, Otg, OtgInput, OtgStatus, Synchronization, Trajectory,
};
use serde::Deserialize;
use serde_json::{Value, json};

/// Largest DOF count per line.
pub const MAX_DOFS: usize = 16;
/// Largest number of samples per line (`--samples` with a tiny DT on a long trajectory).
const MAX_SAMPLES: usize = 10_000_000;

/// Arguments of `otg-servo otg`.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// Also write the trajectory sampled every DT seconds (and at its end) [s].
    #[arg(long, value_name = "DT", value_parser = positive_seconds)]
    pub samples: Option<Real>,
}

fn positive_seconds(s: &str) -> Result<Real, String> {
    let dt: Real = s
        .parse()
        .map_err(|e| format!("{s:?} is not a number: {e}"))?;
    if dt.is_finite() && dt > 0.0 {
        Ok(dt)
    } else {
        Err(format!("DT must be a finite number > 0, got {dt}"))
    }
}

/// One input line.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct Line {
    current_position: Option<Vec<Real>>,
    current_velocity: Option<Vec<Real>>,
    current_acceleration: Option<Vec<Real>>,
    target_position: Option<Vec<Real>>,
    target_velocity: Option<Vec<Real>>,
    target_acceleration: Option<Vec<Real>>,
    max_velocity: Option<Vec<Real>>,
    max_acceleration: Option<Vec<Real>>,
    max_jerk: Option<Vec<Real>>,
    min_velocity: Option<Vec<Real>>,
    min_acceleration: Option<Vec<Real>>,
    enabled: Option<Vec<bool>>,
    synchronization: Option<String>,
    control_interface: Option<String>,
    minimum_duration: Option<Real>,
    /// Echoed from the raw JSON (so that a rejected line keeps its id too).
    #[allow(dead_code)]
    id: Option<Value>,
}

/// Runs the tool on stdin / stdout until the end of the input.
pub fn run(args: Args) -> anyhow::Result<()> {
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    for (number, line) in stdin.lock().lines().enumerate() {
        let line = line.with_context(|| format!("reading input line {}", number + 1))?;
        if line.trim().is_empty() {
            continue;
        }
        let reply = process(&line, args.samples);
        writeln!(out, "{reply}").context("writing output")?;
        out.flush().context("writing output")?;
    }
    Ok(())
}

/// The reply to one input line.
pub fn process(line: &str, samples: Option<Real>) -> Value {
    let id = serde_json::from_str::<Value>(line)
        .ok()
        .and_then(|v| v.get("id").cloned());
    let reply = serde_json::from_str::<Line>(line)
        .map_err(|e| format!("unparsable line: {e}"))
        .and_then(|parsed| dispatch(&parsed, samples));
    let mut reply = match reply {
        Ok(v) => v,
        Err(error) => json!({ "status": "invalid_input", "error": error }),
    };
    if let Some(id) = id {
        reply["id"] = id;
    }
    reply
}

macro_rules! dispatch_dofs {
    ($n:expr, $line:expr, $samples:expr, $($k:literal)*) => {
        match $n {
            $($k => solve::<$k>($line, $samples),)*
            n => Err(format!("{n} DOFs: 1 to {MAX_DOFS} are supported")),
        }
    };
}

fn dispatch(line: &Line, samples: Option<Real>) -> Result<Value, String> {
    let n = line
        .max_velocity
        .as_ref()
        .map(Vec::len)
        .ok_or("missing key max_velocity")?;
    dispatch_dofs!(n, line, samples, 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
}

/// `key` as N values: `default` when missing (or an error when there is none), an error when
/// the length differs.
fn array<const N: usize, T: Copy>(
    key: &str,
    values: &Option<Vec<T>>,
    default: Option<T>,
) -> Result<[T; N], String> {
    match (values, default) {
        (Some(v), _) => <[T; N]>::try_from(v.as_slice())
            .map_err(|_| format!("{key} has {} entries, max_velocity has {N}", v.len())),
        (None, Some(d)) => Ok([d; N]),
        (None, None) => Err(format!("missing key {key}")),
    }
}

fn input<const N: usize>(line: &Line) -> Result<OtgInput<N>, String> {
    let control_interface = match line.control_interface.as_deref() {
        None | Some("position") => ControlInterface::Position,
        Some("velocity") => ControlInterface::Velocity,
        Some(other) => {
            return Err(format!(
                "control_interface {other:?}: expected \"position\" or \"velocity\""
            ));
        }
    };
    let synchronization = match line.synchronization.as_deref() {
        None | Some("time") => Synchronization::Time,
        Some("phase") => Synchronization::Phase,
        Some("time_if_necessary") => Synchronization::TimeIfNecessary,
        Some("none") => Synchronization::None,
        Some(other) => {
            return Err(format!(
                "synchronization {other:?}: expected \"time\", \"phase\", \
                 \"time_if_necessary\" or \"none\""
            ));
        }
    };
    // Positions are required where they matter.
    let position_default = match control_interface {
        ControlInterface::Position => None,
        ControlInterface::Velocity => Some(0.0),
    };
    Ok(OtgInput {
        current_position: array("current_position", &line.current_position, position_default)?,
        current_velocity: array("current_velocity", &line.current_velocity, Some(0.0))?,
        current_acceleration: array(
            "current_acceleration",
            &line.current_acceleration,
            Some(0.0),
        )?,
        target_position: array("target_position", &line.target_position, position_default)?,
        target_velocity: array("target_velocity", &line.target_velocity, Some(0.0))?,
        target_acceleration: array("target_acceleration", &line.target_acceleration, Some(0.0))?,
        max_velocity: array("max_velocity", &line.max_velocity, None)?,
        max_acceleration: array("max_acceleration", &line.max_acceleration, None)?,
        max_jerk: array("max_jerk", &line.max_jerk, None)?,
        min_velocity: match &line.min_velocity {
            Some(_) => Some(array("min_velocity", &line.min_velocity, None)?),
            None => None,
        },
        min_acceleration: match &line.min_acceleration {
            Some(_) => Some(array("min_acceleration", &line.min_acceleration, None)?),
            None => None,
        },
        enabled: array("enabled", &line.enabled, Some(true))?,
        synchronization,
        control_interface,
        minimum_duration: line.minimum_duration,
    })
}

fn solve<const N: usize>(line: &Line, samples: Option<Real>) -> Result<Value, String> {
    let input = input::<N>(line)?;
    let mut otg = Otg::<N>::new(0.001);
    let mut trajectory = Trajectory::<N>::default();
    let status = match otg.calculate(&input, &mut trajectory) {
        OtgStatus::Working | OtgStatus::Finished => "working",
        OtgStatus::Fallback(FallbackKind::Unsynchronized) => "fallback_unsynchronized",
        OtgStatus::Fallback(FallbackKind::Brake) => "fallback_brake",
        OtgStatus::InvalidInput(e) => return Err(e.to_string()),
    };
    let duration = trajectory.duration();
    let mut reply = json!({
        "status": status,
        "duration": duration,
        "independent_min_durations": &trajectory.independent_min_durations()[..],
    });
    if let Some(dt) = samples {
        let count = (duration / dt).floor();
        if count >= MAX_SAMPLES as Real {
            return Err(format!(
                "--samples {dt} gives more than {MAX_SAMPLES} samples for duration {duration}"
            ));
        }
        let count = count as usize;
        let mut list = Vec::with_capacity(count + 2);
        let mut push = |t: Real| {
            let (p, v, a) = trajectory.at_time(t);
            list.push(json!({ "t": t, "p": &p[..], "v": &v[..], "a": &a[..] }));
        };
        for k in 0..=count {
            let t = k as Real * dt;
            if t < duration || k == 0 {
                push(t);
            }
        }
        if duration > 0.0 {
            push(duration);
        }
        reply["samples"] = Value::Array(list);
    }
    Ok(reply)
}
