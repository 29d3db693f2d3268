//! `nuno-eval`: the evaluation harness behind `cargo xtask stability` (and later the
//! speed/accuracy runs). It is a binary so that sweeps run optimised while xtask itself
//! stays a tiny debug build.

mod stability;
mod surface;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(about = "nuno evaluation harness")]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Sweep integrator × dt × stretch stiffness × particle count; write CSV + SVG.
    Stability {
        /// Output folder (CSV and SVG go here).
        #[arg(long, default_value = "docs/stability")]
        out: PathBuf,
        /// A smaller sweep for a quick look (fewer stiffnesses and steps).
        #[arg(long)]
        quick: bool,
    },
    /// Detail penetration avoidance: probed vertices, cost and misses per touch
    /// setting on real motion (needs the shared data).
    Surface {
        /// Output folder.
        #[arg(long, default_value = "docs/surface")]
        out: PathBuf,
        /// Seconds of the clip after the blend-in.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
    },
}

fn main() -> anyhow::Result<()> {
    match Args::parse().command {
        Command::Stability { out, quick } => stability::run(&out, quick),
        Command::Surface { out, seconds } => surface::run(&out, seconds),
    }
}
