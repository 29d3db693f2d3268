//! `nuno-eval`: the evaluation harness behind `cargo xtask stability` (and later the
//! speed/accuracy runs). It is a binary so that sweeps run optimised while xtask itself
//! stays a tiny debug build.

mod stability;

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
}

fn main() -> anyhow::Result<()> {
    match Args::parse().command {
        Command::Stability { out, quick } => stability::run(&out, quick),
    }
}
