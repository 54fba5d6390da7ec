//! `fatigue-bench`: the Rust side of the benchmarks in `benches/`.
//!
//! Each subcommand does one timed job and prints one JSON object per run on stdout; the
//! shell scripts run the plain-usd-core peer (`benches/peers/*.py`) in the same session
//! and `benches/lib/report.py` puts both sides, the ratio and the goal side by side.
//!
//! * `bridge`: a point3f[] time-sampled into .usdc through `fatigue-pxr`.
//! * `author`: a whole take through `fatigue_author::pipeline::author`, with the time
//!   split per layer and the peak RSS.

mod author;
mod bridge;
mod measure;
mod synthetic;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "fatigue-bench",
    about = "Timed authoring jobs for benches/*.sh (JSON on stdout)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Write N time samples of an M-point point3f[] into .usdc through the bridge.
    Bridge(bridge::BridgeArgs),
    /// Author a take onto a procedural character through the whole pipeline.
    Author(author::AuthorArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bridge(args) => bridge::run(&args),
        Command::Author(args) => author::run(&args),
    };
    match result {
        Ok(report) => {
            println!("{report}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("fatigue-bench: {message}");
            ExitCode::FAILURE
        }
    }
}
