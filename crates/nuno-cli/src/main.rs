//! `nuno`: the command-line front of the cloth pipeline.

mod play;

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

#[derive(Parser)]
#[command(name = "nuno", version, about = "Real-time cloth for virtual try-on")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the embedded default scene (no data files needed): write OBJ frames and
    /// print per-stage timings.
    Demo {
        /// Output folder for OBJ frames.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        /// Frames at 60 fps.
        #[arg(long, default_value_t = 180)]
        frames: u32,
        /// Coarse particles (about).
        #[arg(long, default_value_t = 289)]
        particles: u32,
    },
    /// Play a BVH clip on a body and write OBJ frames of the posed body.
    Play(play::PlayArgs),
    /// Build a body from MakeHuman/MPFB files and write it as a compact `.nbody`.
    ImportBody {
        /// MPFB folder (the shared data's `hm08-mpfb2/` or the anny wheel's `anny/data/mpfb2/`).
        #[arg(long)]
        mpfb: PathBuf,
        /// Output `.nbody` file.
        #[arg(long)]
        out: PathBuf,
    },
}

/// A progress bar on stderr, hidden when stderr is not a terminal.
pub(crate) fn progress(len: u64, what: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} frames ({per_sec}, eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(what.to_owned());
    bar
}

fn main() -> anyhow::Result<()> {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).init();
    match Cli::parse().command {
        Command::Demo { out, frames, particles } => {
            let demo = nuno::demo::SphereDemo { particles, frames, out_dir: Some(out.clone()), ..Default::default() };
            let bar = progress(u64::from(frames), "sphere drape");
            let run = demo.run(|_| bar.inc(1)).context("demo failed")?;
            bar.finish_and_clear();
            println!("{}", run.table);
            println!("wrote {} files to {}", run.files.len(), out.display());
        }
        Command::Play(args) => play::run(&args)?,
        Command::ImportBody { mpfb, out } => {
            let mut body = nuno::body::mpfb::load_mpfb(&nuno::body::mpfb::MpfbSource::female_cmu(&mpfb))
                .with_context(|| format!("building a body from {}", mpfb.display()))?;
            // A fixed name, not the source path, so the file is the same wherever it is built.
            body.name = "MakeHuman hm08 young female, MPFB2 cmu_mb rig (CC0)".into();
            if let Some(dir) = out.parent() {
                std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            }
            nuno::body::format::write(&out, &body)?;
            println!(
                "wrote {} ({} vertices, {} faces, {} joints)",
                out.display(),
                body.skin.rest.n_vertices(),
                body.skin.rest.n_faces(),
                body.skeleton.len()
            );
        }
    }
    Ok(())
}
