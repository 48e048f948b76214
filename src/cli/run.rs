//! `otg-servo run [SCENARIO] [--out DIR]`: the closed-loop experiment in simulated time, with a
//! progress bar, `DIR/log.csv`, `DIR/summary.json`, plots as PNG and a summary table.

use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use otg_servo::servo::realtime::{self, RealtimeConfig};
use otg_servo::servo::{CycleReport, Scenario, Simulation, Summary, VisionEvent};
use plotters::prelude::*;

/// Arguments of `otg-servo run`.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML).
    #[arg(default_value = "examples/scenarios/paper.toml")]
    pub scenario: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Run for this long instead of the scenario's duration [s].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Skip the plots.
    #[arg(long)]
    pub no_plots: bool,
    /// Run in real time instead of simulated time: controller, simulated robot and vision in
    /// threads of their own, paced on the wall clock (`servo::realtime`); prints the pacing
    /// figures and writes them to `DIR/realtime.json`.
    #[arg(long)]
    pub realtime: bool,
    /// With `--realtime`: run the control and robot threads under `SCHED_FIFO` with this
    /// priority (1–99; needs root or CAP_SYS_NICE, else the run says so and goes on).
    #[arg(long, requires = "realtime")]
    pub rt_priority: Option<i32>,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let mut scenario = Scenario::load(&args.scenario)?;
    if let Some(d) = args.duration {
        anyhow::ensure!(d.is_finite() && d > 0.0, "--duration {d}: expected > 0");
        scenario.duration = d;
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let reports = if args.realtime {
        run_realtime(&scenario, &args.out, args.rt_priority)?
    } else {
        let mut sim = Simulation::new(&scenario)?;
        let bar = ProgressBar::new(sim.cycles() as u64);
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} cycles ({eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message(format!("scenario {}", scenario.name));
        let reports = sim.run(|r| {
            if r.cycle % 100 == 0 {
                bar.set_position(r.cycle);
            }
        })?;
        bar.finish();
        reports
    };
    let summary = Summary::new(&scenario, &reports);
    write_log(&args.out.join("log.csv"), &reports)?;
    std::fs::write(
        args.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?,
    )?;
    if !args.no_plots {
        plots(&args.out, &scenario, &reports, &summary)?;
    }
    print_table(&summary, &args.out);
    Ok(())
}

/// The real-time run of `scenario`: its reports; the pacing figures printed and written to
/// `out/realtime.json`.
fn run_realtime(
    scenario: &Scenario,
    out: &Path,
    priority: Option<i32>,
) -> anyhow::Result<Vec<CycleReport>> {
    eprintln!(
        "scenario {}: {} s in real time (controller, robot and vision threads)...",
        scenario.name, scenario.duration
    );
    let config = RealtimeConfig {
        priority,
        ..RealtimeConfig::of(scenario)
    };
    let run = realtime::run(scenario, &config)?;
    let (late, resp) = (run.lateness(), run.response());
    let stats = |s: &otg_servo::servo::CycleStats| serde_json::json!({"mean": s.mean, "p99": s.p99, "p999": s.p999, "max": s.max});
    let json = serde_json::json!({
        "control_cycles": run.lateness_us.len(),
        "robot_ticks": run.ticks,
        "control_overruns": run.overruns,
        "lateness_us": stats(&late),
        "response_us": stats(&resp),
        "missed_commands": run.missed_commands,
        "late_robot_ticks": run.late_ticks,
        "skipped_states": run.skipped_states,
        "measurements_published": run.published,
        "measurements_received": run.received,
        "timed_out": run.timed_out,
        "sched_fifo": match &run.priority {
            None => serde_json::Value::Null,
            Some(Ok(p)) => serde_json::json!(p),
            Some(Err(e)) => serde_json::json!(format!("refused: {e}")),
        },
    });
    std::fs::write(
        out.join("realtime.json"),
        serde_json::to_string_pretty(&json)?,
    )?;
    println!("{run}");
    Ok(run.reports)
}

fn write_log(path: &Path, reports: &[CycleReport]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_path(path).with_context(|| format!("{}", path.display()))?;
    let mut header: Vec<String> = vec!["t".into()];
    for p in ["ball", "target", "otg_p", "otg_v", "otg_a", "tool"] {
        for a in ["x", "y", "z"] {
            header.push(format!("{p}_{a}"));
        }
    }
    // Orientations as rotation vectors [rad], base frame: the target, the OTG reference (and its
    // angular velocity [rad/s] and acceleration [rad/s²]), the tool; then the angle between tool
    // and reference [rad].
    for p in ["rot_target", "otg_rot", "otg_w", "otg_dw", "tool_rot"] {
        for a in ["x", "y", "z"] {
            header.push(format!("{p}_{a}"));
        }
    }
    header.push("rot_error".into());
    for p in ["q", "qd", "tau"] {
        for j in 1..=7 {
            header.push(format!("{p}{j}"));
        }
    }
    for h in [
        "verdict",
        "reason",
        "vision",
        "otg_status",
        "osc_status",
        "vision_us",
        "supervisor_us",
        "otg_us",
        "osc_us",
        "model_us",
        "qp_us",
        "control_us",
        "plant_us",
    ] {
        header.push(h.into());
    }
    w.write_record(&header)?;
    let mut row: Vec<String> = Vec::with_capacity(header.len());
    for r in reports {
        row.clear();
        let c = &r.control;
        row.push(format!("{:.3}", r.time));
        for v in [
            r.ball,
            c.command.position,
            c.reference.pose.translation.vector,
            c.reference.linear_velocity,
            c.reference.linear_acceleration,
            r.tool_position,
            c.orientation_target.scaled_axis(),
            c.reference.pose.rotation.scaled_axis(),
            c.reference.angular_velocity,
            c.reference.angular_acceleration,
            r.tool_orientation.scaled_axis(),
        ] {
            for k in 0..3 {
                row.push(format!("{:.9}", v[k]));
            }
        }
        row.push(format!("{:.9}", r.orientation_error()));
        for x in r.q.iter().chain(r.v.iter()).chain(c.tau.iter()) {
            row.push(format!("{x:.9}"));
        }
        row.push(c.command.verdict.name().into());
        row.push(
            c.command
                .verdict
                .reason()
                .map_or("", |x| x.name())
                .to_owned(),
        );
        row.push(
            match r.vision {
                VisionEvent::None => "",
                VisionEvent::Valid => "valid",
                VisionEvent::Invalid => "invalid",
            }
            .into(),
        );
        row.push(format!("{:?}", c.otg_status));
        row.push(format!("{:?}", c.osc_status));
        for x in [
            r.vision_us,
            c.times.supervisor_us,
            c.times.otg_us,
            c.times.osc_us,
            c.times.model_us,
            c.times.qp_us,
            c.times.control_us,
            r.plant_us,
        ] {
            row.push(format!("{x:.2}"));
        }
        w.write_record(&row)?;
    }
    w.flush()?;
    Ok(())
}

fn print_table(s: &Summary, out: &Path) {
    println!();
    println!(
        "scenario {} — {} cycles, {:.3} s",
        s.scenario, s.cycles, s.duration_s
    );
    println!("{:<34} {:>12}", "figure", "value");
    let rows: [(&str, String); 15] = [
        (
            "tracking RMS / max [mm]",
            format!("{:.3} / {:.3}", s.tracking_rms_mm, s.tracking_max_mm),
        ),
        (
            "orientation RMS / max [mrad]",
            format!(
                "{:.3} / {:.3}",
                s.orientation_rms_mrad, s.orientation_max_mrad
            ),
        ),
        ("tool vs ball RMS [mm]", format!("{:.2}", s.ball_rms_mm)),
        (
            "max jerk ratio |ΔA|/(J T)",
            format!("{:.4}", s.max_jerk_ratio),
        ),
        ("max torque ratio", format!("{:.3}", s.max_torque_ratio)),
        (
            "min joint margin [rad]",
            format!("{:.3}", s.min_joint_margin_rad),
        ),
        (
            "min obstacle distance [m]",
            s.min_obstacle_distance_m
                .map_or("-".into(), |d| format!("{d:.3}")),
        ),
        ("workspace violations", s.workspace_violations.to_string()),
        ("OTG failures", s.otg_failures.to_string()),
        ("QP fallbacks", s.qp_fallbacks.to_string()),
        (
            "vision valid / invalid",
            format!("{} / {}", s.vision_valid, s.vision_invalid),
        ),
        ("safety events", s.safety_events.len().to_string()),
        (
            "control µs mean / p99 / p99.9 / max",
            format!(
                "{:.1} / {:.1} / {:.1} / {:.1}",
                s.cycle_us.mean, s.cycle_us.p99, s.cycle_us.p999, s.cycle_us.max
            ),
        ),
        (
            "budget used (mean / 1 ms)",
            format!("{:.1} %", s.cycle_us.mean / 10.0),
        ),
        ("output", out.display().to_string()),
    ];
    for (k, v) in rows {
        println!("{k:<34} {v:>12}");
    }
    for e in &s.safety_events {
        println!(
            "  safety: {:.3} s {} ({}) → safe reached {} (OTG predicted {:.3} s), tracking again {}",
            e.t_s,
            e.verdict,
            e.reason,
            e.safe_reached_s
                .map_or("never".into(), |t| format!("{t:.3} s")),
            e.predicted_s,
            e.recovered_s
                .map_or("never".into(), |t| format!("{t:.3} s")),
        );
    }
}

type Series<'a> = (&'a str, RGBColor, Vec<(f64, f64)>);

/// One PNG with `panels` stacked vertically, each a list of series.
fn chart(path: &Path, title: &str, panels: &[(&str, Vec<Series<'_>>)]) -> anyhow::Result<()> {
    let height = 260 * panels.len() as u32 + 40;
    let root = BitMapBackend::new(path, (1200, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 24))?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, (ylabel, series)) in areas.iter().zip(panels) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (_, _, pts) in series {
            for &(x, y) in pts {
                if y.is_finite() {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
        }
        if x0 >= x1 {
            x1 = x0 + 1.0;
        }
        let pad = ((y1 - y0) * 0.05).max(1e-9);
        let mut ch = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))?;
        // Enough decimals for the tick spacing (plotters puts about 10 labels on an axis), so
        // that a panel of tiny values does not print "0.0" on every tick.
        let spacing = ((y1 - y0) + 2.0 * pad) / 10.0;
        let decimals = if spacing.is_finite() && spacing > 0.0 {
            ((-spacing.log10()).ceil().max(0.0) as usize + 1).min(9)
        } else {
            1
        };
        let label = |v: &f64| format!("{v:.decimals$}");
        ch.configure_mesh()
            .x_desc("t [s]")
            .y_desc(*ylabel)
            .y_label_formatter(&label)
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for (name, color, pts) in series {
            let c = *color;
            ch.draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(1)))?
                .label(*name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c));
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn plots(
    out: &Path,
    scenario: &Scenario,
    reports: &[CycleReport],
    summary: &Summary,
) -> anyhow::Result<()> {
    let pick = |range: (f64, f64), f: &dyn Fn(&CycleReport) -> f64| -> Vec<(f64, f64)> {
        reports
            .iter()
            .filter(|r| r.time >= range.0 && r.time <= range.1)
            .map(|r| (r.time, f(r)))
            .collect()
    };
    let all = (0.0, f64::MAX);
    // Fig. 4: position and velocity of target vs OTG output over the whole run.
    let mut panels = Vec::new();
    for (k, axis) in AXES.iter().enumerate() {
        panels.push((
            *axis,
            vec![
                (
                    "ball (true) [m]",
                    RGBColor(180, 180, 180),
                    pick(all, &|r| r.ball[k]),
                ),
                (
                    "target P_trgt [m]",
                    RED,
                    pick(all, &|r| r.control.command.position[k]),
                ),
                (
                    "OTG P_i [m]",
                    BLUE,
                    pick(all, &|r| r.control.reference.pose.translation.vector[k]),
                ),
            ],
        ));
    }
    for (k, axis) in AXES.iter().enumerate() {
        panels.push((
            *axis,
            vec![
                (
                    "target V_trgt [m/s]",
                    RED,
                    pick(all, &|r| r.control.command.velocity[k]),
                ),
                (
                    "OTG V_i [m/s]",
                    BLUE,
                    pick(all, &|r| r.control.reference.linear_velocity[k]),
                ),
            ],
        ));
    }
    chart(
        &out.join("fig4_tracking.png"),
        "Fig. 4: target vs OTG output, position [m] and velocity [m/s]",
        &panels,
    )?;
    // Fig. 5: a 0.5 s zoom with acceleration, on a window with a lot of motion.
    let mid = busiest_window(reports, 0.5);
    let win = (mid, mid + 0.5);
    let k = 0;
    chart(
        &out.join("fig5_zoom.png"),
        &format!("Fig. 5: {:.2}–{:.2} s, x axis", win.0, win.1),
        &[
            (
                "position [m]",
                vec![
                    ("target", RED, pick(win, &|r| r.control.command.position[k])),
                    (
                        "OTG",
                        BLUE,
                        pick(win, &|r| r.control.reference.pose.translation.vector[k]),
                    ),
                    ("tool", GREEN, pick(win, &|r| r.tool_position[k])),
                ],
            ),
            (
                "velocity [m/s]",
                vec![
                    ("target", RED, pick(win, &|r| r.control.command.velocity[k])),
                    (
                        "OTG",
                        BLUE,
                        pick(win, &|r| r.control.reference.linear_velocity[k]),
                    ),
                ],
            ),
            (
                "acceleration [m/s²]",
                vec![(
                    "OTG",
                    BLUE,
                    pick(win, &|r| r.control.reference.linear_acceleration[k]),
                )],
            ),
        ],
    )?;
    // Fig. 6: the switch to the safe state and back.
    if let Some(e) = summary.safety_events.first() {
        let end = e.recovered_s.unwrap_or(e.t_s + 1.5) + 0.5;
        let win = (e.t_s - 0.3, end);
        let mut panels = Vec::new();
        for (k, axis) in AXES.iter().enumerate() {
            panels.push((
                *axis,
                vec![
                    (
                        "ball (true)",
                        RGBColor(180, 180, 180),
                        pick(win, &|r| r.ball[k]),
                    ),
                    ("target", RED, pick(win, &|r| r.control.command.position[k])),
                    (
                        "OTG",
                        BLUE,
                        pick(win, &|r| r.control.reference.pose.translation.vector[k]),
                    ),
                ],
            ));
        }
        // Orientation: angle from the start orientation (the safe state may tilt the tool).
        if let Some(first) = reports.first() {
            let r0 = first.tool_orientation;
            panels.push((
                "orientation: angle from start [mrad]",
                vec![
                    (
                        "target",
                        RED,
                        pick(win, &|r| r.control.orientation_target.angle_to(&r0) * 1e3),
                    ),
                    (
                        "OTG",
                        BLUE,
                        pick(win, &|r| {
                            r.control.reference.pose.rotation.angle_to(&r0) * 1e3
                        }),
                    ),
                    (
                        "tool",
                        GREEN,
                        pick(win, &|r| r.tool_orientation.angle_to(&r0) * 1e3),
                    ),
                ],
            ));
        }
        panels.push((
            "verdict (1 = tracking)",
            vec![(
                "tracking",
                BLACK,
                pick(win, &|r| {
                    f64::from(u8::from(matches!(
                        r.control.command.verdict,
                        otg_servo::target::Verdict::Tracking | otg_servo::target::Verdict::Clamped
                    )))
                }),
            )],
        ));
        chart(
            &out.join("fig6_safe_state.png"),
            &format!(
                "Fig. 6: switch to the safe state at {:.3} s, safe position reached {}, tracking again {}",
                e.t_s,
                e.safe_reached_s
                    .map_or("never".into(), |t| format!("{t:.3} s")),
                e.recovered_s
                    .map_or("never".into(), |t| format!("{t:.3} s"))
            ),
            &panels,
        )?;
    }
    chart(
        &out.join("tracking_error.png"),
        "Tracking error [mm]",
        &[
            (
                "tool − OTG [mm]",
                vec![(
                    "|tool − OTG|",
                    BLUE,
                    pick(all, &|r| r.tracking_error() * 1e3),
                )],
            ),
            (
                "tool − ball [mm]",
                vec![(
                    "|tool − ball|",
                    RED,
                    pick(all, &|r| (r.tool_position - r.ball).norm() * 1e3),
                )],
            ),
            (
                "tool − OTG orientation [mrad]",
                vec![(
                    "angle(tool, OTG)",
                    BLUE,
                    pick(all, &|r| r.orientation_error() * 1e3),
                )],
            ),
        ],
    )?;
    let tau_max = scenario.torque_limits();
    let colors = [
        RED,
        BLUE,
        GREEN,
        MAGENTA,
        CYAN,
        BLACK,
        RGBColor(255, 140, 0),
    ];
    let names = ["τ1", "τ2", "τ3", "τ4", "τ5", "τ6", "τ7"];
    let series: Vec<Series<'_>> = (0..7)
        .map(|j| {
            let m = tau_max[j];
            (names[j], colors[j], pick(all, &|r| r.control.tau[j] / m))
        })
        .collect();
    chart(
        &out.join("torques.png"),
        "Joint torques / torque limits (±1 = limit)",
        &[("τ / τ_max", series)],
    )?;
    chart(
        &out.join("cycle_times.png"),
        "Control part per cycle [µs] (budget 1000 µs)",
        &[(
            "µs",
            vec![
                (
                    "supervisor + OTG",
                    BLUE,
                    pick(all, &|r| {
                        r.control.times.supervisor_us + r.control.times.otg_us
                    }),
                ),
                (
                    "controller (model + QP)",
                    RED,
                    pick(all, &|r| r.control.times.osc_us),
                ),
            ],
        )],
    )?;
    Ok(())
}

/// Start of the `width`-second window with the largest OTG path length.
fn busiest_window(reports: &[CycleReport], width: f64) -> f64 {
    let mut best = (0.0, 0.0);
    let mut t = 0.0;
    let end = reports.last().map_or(0.0, |r| r.time);
    while t + width <= end {
        let len: f64 = reports
            .iter()
            .filter(|r| r.time >= t && r.time < t + width)
            .map(|r| r.control.reference.linear_velocity.norm() * 1e-3)
            .sum();
        if len > best.1 {
            best = (t, len);
        }
        t += 0.25;
    }
    best.0
}
