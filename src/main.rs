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
    /// On-line trajectory generator: one JSON input per stdin line, one JSON reply per line.
    Otg(cli::otg::Args),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Info => cli::info::run(),
        Command::Otg(args) => cli::otg::run(args),
    }
}
