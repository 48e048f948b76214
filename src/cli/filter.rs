//! `otg-servo filter`: replay a recorded or synthetic target stream through the supervisor and
//! the OTG offline, and print what the robot's reference would have done.
//!
//! Input (`--input FILE`, default stdin): JSON lines `{"t": s, "position": [x, y, z],
//! "velocity": [vx, vy, vz], "valid": bool}` with `t` increasing (capture time on the control
//! clock [s], base frame [m], [m/s]). Numbers may also be `null` or the strings `"NaN"`, `"inf"`,
//! `"-inf"` (JSON has no NaN); `velocity` and `valid` default to zero and true. Lines that do not
//! parse are counted and reported on stderr; the supervisor sees them as missing frames.
//!
//! Output (`--output FILE`, default stdout): one JSON line per 1 ms control cycle from the first
//! `t` to the last `t` + 2 s: `{"t", "p": [3], "v": [3], "a": [3], "verdict", "reason"}` where
//! `verdict` is `tracking`, `clamped`, `holding` or `safe` and `reason` the fault (or null).

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use nalgebra::Vector3;
use otg_servo::Real;
use otg_servo::otg::cartesian::position_input;
use otg_servo::otg::{Otg, OtgOutput, OtgStatus};
use otg_servo::target::{MotionState, Supervisor, SupervisorConfig};
use otg_servo::vision::{MeasurementQuality, TargetMeasurement};
use serde::{Deserialize, Serialize};

/// Arguments of `otg-servo filter`.
#[derive(Args, Debug)]
pub struct FilterArgs {
    /// Scenario file with a `[supervisor]` table (limits B, workspace, watchdog, safe state,
    /// initial state).
    #[arg(long)]
    pub config: PathBuf,
    /// Measurements as JSON lines (default: stdin).
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Where to write the per-cycle JSON lines (default: stdout).
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Extra time simulated after the last measurement [s].
    #[arg(long, default_value_t = 2.0)]
    pub tail: Real,
}

/// A number that may be written as null or as "NaN" / "inf" / "-inf".
#[derive(Deserialize)]
#[serde(untagged)]
enum Num {
    Number(Real),
    Text(String),
    Null(()),
}

impl Num {
    fn value(&self) -> Real {
        match self {
            Num::Number(x) => *x,
            Num::Text(s) => match s.trim().to_ascii_lowercase().as_str() {
                "inf" | "+inf" | "infinity" => Real::INFINITY,
                "-inf" | "-infinity" => Real::NEG_INFINITY,
                _ => Real::NAN,
            },
            Num::Null(()) => Real::NAN,
        }
    }
}

#[derive(Deserialize)]
struct Line {
    t: Num,
    position: [Num; 3],
    velocity: Option<[Num; 3]>,
    valid: Option<bool>,
}

#[derive(Serialize)]
struct OutLine {
    t: Real,
    p: [Real; 3],
    v: [Real; 3],
    a: [Real; 3],
    verdict: &'static str,
    reason: Option<&'static str>,
}

fn parse(line: &Line) -> TargetMeasurement {
    let v = |n: &[Num; 3]| Vector3::new(n[0].value(), n[1].value(), n[2].value());
    TargetMeasurement {
        capture_time: line.t.value(),
        position: v(&line.position),
        velocity: line.velocity.as_ref().map(v).unwrap_or_else(Vector3::zeros),
        orientation: None,
        valid: line.valid.unwrap_or(true),
        quality: MeasurementQuality::default(),
    }
}

/// Runs the subcommand.
pub fn run(args: &FilterArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.config)
        .with_context(|| format!("reading {}", args.config.display()))?;
    let config = SupervisorConfig::from_toml_str(&text)
        .with_context(|| format!("in {}", args.config.display()))?;
    if !(args.tail.is_finite() && args.tail >= 0.0) {
        anyhow::bail!("--tail must be a finite value >= 0, got {}", args.tail);
    }
    let reader: Box<dyn BufRead> = match &args.input {
        Some(p) => Box::new(BufReader::new(
            File::open(p).with_context(|| format!("opening {}", p.display()))?,
        )),
        None => Box::new(BufReader::new(std::io::stdin())),
    };
    let mut frames = Vec::new();
    let mut bad_lines = 0usize;
    for (no, line) in reader.lines().enumerate() {
        let line = line.context("reading the input")?;
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<Line>(&line) {
            Ok(l) => frames.push(parse(&l)),
            Err(e) => {
                bad_lines += 1;
                if bad_lines <= 10 {
                    eprintln!("line {}: skipped ({e})", no + 1);
                }
            }
        }
    }
    if bad_lines > 0 {
        eprintln!("{bad_lines} input line(s) skipped");
    }
    let times: Vec<Real> = frames
        .iter()
        .map(|f| f.capture_time)
        .filter(|t| t.is_finite())
        .collect();
    let (Some(first), Some(last)) = (
        times.iter().copied().reduce(Real::min),
        times.iter().copied().reduce(Real::max),
    ) else {
        anyhow::bail!("no measurement with a finite time \"t\" in the input");
    };
    let cycle = config.cycle_time;
    let n = ((last + args.tail - first) / cycle).floor() as usize + 1;

    let state0 = config.initial_state;
    let mut input = position_input(&config.limits, &state0);
    let mut otg = Otg::<3>::new(cycle);
    let mut output = OtgOutput::<3>::default();
    let mut supervisor = Supervisor::new(config);
    let mut state: MotionState = state0;

    let sink: Box<dyn Write> = match &args.output {
        Some(p) => Box::new(File::create(p).with_context(|| format!("creating {}", p.display()))?),
        None => Box::new(std::io::stdout().lock()),
    };
    let mut out = BufWriter::new(sink);
    // Frames are handed over in file order as soon as their capture time has come.
    let mut next = 0usize;
    let mut latest: Option<TargetMeasurement> = None;
    let mut invalid_otg = 0usize;
    for i in 0..n {
        let now = first + i as Real * cycle;
        while next < frames.len() {
            let t = frames[next].capture_time;
            // A frame with a non-finite time is handed over at once (the supervisor rejects it).
            if t.is_finite() && t > now + 1e-12 {
                break;
            }
            latest = Some(frames[next]);
            next += 1;
        }
        let cmd = supervisor.update(now, latest.as_ref(), &state);
        for k in 0..3 {
            input.target_position[k] = cmd.position[k];
            input.target_velocity[k] = cmd.velocity[k];
            input.target_acceleration[k] = 0.0;
        }
        match otg.update(&input, &mut output) {
            OtgStatus::InvalidInput(_) => invalid_otg += 1,
            _ => output.pass_to_input(&mut input),
        }
        state = MotionState {
            position: Vector3::from(input.current_position),
            velocity: Vector3::from(input.current_velocity),
            acceleration: Vector3::from(input.current_acceleration),
        };
        serde_json::to_writer(
            &mut out,
            &OutLine {
                t: now,
                p: input.current_position,
                v: input.current_velocity,
                a: input.current_acceleration,
                verdict: cmd.verdict.name(),
                reason: cmd.verdict.reason().map(|r| r.name()),
            },
        )?;
        out.write_all(b"\n")?;
        while let Some(e) = supervisor.events_mut().pop() {
            eprintln!(
                "t {:.3} s: {} → {}{}",
                e.time,
                e.from.name(),
                e.to.name(),
                e.to.reason()
                    .map(|r| format!(" ({})", r.name()))
                    .unwrap_or_default()
            );
        }
    }
    out.flush()?;
    if invalid_otg > 0 {
        anyhow::bail!("the OTG rejected {invalid_otg} cycle input(s); output is incomplete");
    }
    Ok(())
}
