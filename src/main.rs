//! The `otg-servo` command-line tool: one subcommand per stage's cross-check tool, plus the
//! closed-loop experiment runner. Each subcommand lives in `src/cli/<name>.rs`.

mod cli;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "otg-servo",
    version,
    about = "Visual servo control through an on-line trajectory generator"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the build's features and stages.
    Info,
    /// Robot model cross-check: JSON lines {q, v, a} in, M, nle, gravity, tau, frame, jacobian, jdot_qdot out.
    Dynamics(cli::dynamics::Args),
    /// Run a closed-loop scenario in simulated time: log.csv, summary.json, plots.
    Run(cli::run::Args),
    /// Learn the ball's colour model from a sample image and a mask of its pixels.
    #[cfg(feature = "vision")]
    LearnModel {
        /// sample image (BGR)
        #[arg(long)]
        image: std::path::PathBuf,
        /// mask of the ball's pixels (PNG, non-zero = ball)
        #[arg(long)]
        mask: std::path::PathBuf,
        /// output model file (OpenCV FileStorage .yml/.xml)
        #[arg(long)]
        out: std::path::PathBuf,
    },
    /// Track the ball in stereo image pairs: one JSON line per pair.
    #[cfg(feature = "vision")]
    Track {
        /// stereo calibration (OpenCV FileStorage: image_width, image_height, K1, D1, K2, D2,
        /// T_base_cam1, T_base_cam2)
        #[arg(long)]
        rig: std::path::PathBuf,
        /// colour model from `learn-model`
        #[arg(long)]
        model: std::path::PathBuf,
        /// LEFT RIGHT [LEFT RIGHT ...]
        #[arg(required = true)]
        images: Vec<std::path::PathBuf>,
    },
    /// On-line trajectory generator: one JSON input per stdin line, one JSON reply per line.
    Otg(cli::otg::Args),
    /// Replay a target-measurement stream through the supervisor and the OTG (JSON lines).
    Filter(cli::filter::FilterArgs),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Info => cli::info::run(),
        Command::Dynamics(args) => cli::dynamics::run(&args),
        Command::Run(args) => cli::run::run(&args),
        #[cfg(feature = "vision")]
        Command::LearnModel { image, mask, out } => cli::vision::learn_model(&image, &mask, &out),
        #[cfg(feature = "vision")]
        Command::Track { rig, model, images } => cli::vision::track(&rig, &model, &images),
        Command::Otg(args) => cli::otg::run(args),
        Command::Filter(args) => cli::filter::run(&args),
    }
}
