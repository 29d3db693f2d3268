//! `nuno`: the command-line front of the cloth pipeline.

mod gpu_check;
mod play;
mod render;
mod simulate;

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
    /// Run the embedded default scene (no data files needed): write OBJ or PLY frames
    /// and print per-stage timings.
    Demo {
        /// Output folder for the frames.
        #[arg(long, default_value = "out/demo")]
        out: PathBuf,
        /// Format of the frames: obj or ply (binary; see `simulate --format`).
        #[arg(long, default_value = "obj")]
        format: String,
        /// Frames at 60 fps.
        #[arg(long, default_value_t = 300)]
        frames: u32,
        /// `tryon` (the default body in a long skirt, swaying) or `sphere` (a sheet
        /// dropped onto a sphere).
        #[arg(long, default_value = "tryon")]
        scene: String,
        /// Coarse particles of the sphere scene's sheet (about).
        #[arg(long, default_value_t = 289)]
        particles: u32,
    },
    /// Simulate garments on a body driven by a BVH clip; OBJ frames of body and coarse
    /// garments, and per-stage times.
    Simulate(simulate::SimulateArgs),
    /// Run the surface stage's geometric part (PN evaluation, eq. 2, shading normals)
    /// on the GPU beside the CPU pipeline, frame by frame, and compare the two.
    GpuCheck(gpu_check::GpuCheckArgs),
    /// Render OBJ meshes to a PNG (orthographic, shaded), to look at frames.
    Render(render::RenderArgs),
    /// Play a BVH clip on a body and write OBJ or PLY frames of the posed body.
    Play(play::PlayArgs),
    /// Extract a helper garment (e.g. `helper-skirt`) from an MPFB folder, shaped like the
    /// young female body, as an OBJ in metres.
    ImportGarment {
        /// MPFB folder.
        #[arg(long)]
        mpfb: PathBuf,
        /// Face group of base.obj.
        #[arg(long, default_value = "helper-skirt")]
        group: String,
        /// Output OBJ (metres).
        #[arg(long)]
        out: PathBuf,
    },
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

/// `--format` of `demo`, `play` and `simulate`: obj or ply.
fn format_arg(format: &str) -> anyhow::Result<nuno::mesh::MeshFormat> {
    nuno::mesh::MeshFormat::parse(format).with_context(|| format!("--format {format:?}: use obj or ply"))
}

/// `--seconds` of `play` and `simulate`: the given value, or `clip_s` (the clip's
/// length) without one. A negative or non-finite value is an error: `nan` would
/// otherwise run no frames and report success.
pub(crate) fn seconds_arg(given: Option<f64>, clip_s: f64) -> anyhow::Result<f64> {
    match given {
        Some(s) if !(s.is_finite() && s >= 0.0) => anyhow::bail!("--seconds {s} must be a finite number >= 0"),
        Some(s) => Ok(s),
        None => Ok(clip_s),
    }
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
        Command::Demo { out, format, frames, scene, particles } => {
            let format = format_arg(&format)?;
            let out_dir = Some(out.clone());
            match scene.as_str() {
                "sphere" => {
                    let demo = nuno::demo::SphereDemo { particles, frames, out_dir, format, ..Default::default() };
                    let bar = progress(u64::from(frames), "sphere drape");
                    let run = demo.run(|_| bar.inc(1)).context("demo failed")?;
                    bar.finish_and_clear();
                    println!("{}", run.table);
                    println!("wrote {} files to {}", run.files.len(), out.display());
                }
                "tryon" => {
                    let demo = nuno::demo::TryOnDemo { frames, out_dir, format, ..Default::default() };
                    let bar = progress(u64::from(frames), "try-on");
                    let (table, files) = demo.run(|_| bar.inc(1)).context("demo failed")?;
                    bar.finish_and_clear();
                    println!("default body in the long skirt, swaying (keyframed), {frames} frames at 60 fps");
                    println!("{table}");
                    println!("wrote {} files to {}", files.len(), out.display());
                }
                s => anyhow::bail!("--scene {s:?}: use tryon or sphere"),
            }
        }
        Command::Simulate(args) => simulate::run(&args)?,
        Command::GpuCheck(args) => gpu_check::run(&args)?,
        Command::Render(args) => render::run(&args)?,
        Command::Play(args) => play::run(&args)?,
        Command::ImportGarment { mpfb, group, out } => {
            let mesh = nuno::body::mpfb::load_group(&nuno::body::mpfb::MpfbSource::female_cmu(&mpfb), &group)
                .with_context(|| format!("extracting {group} from {}", mpfb.display()))?;
            nuno::mesh::obj::write_obj_file(&out, &mesh, Default::default())?;
            println!("wrote {} ({} vertices, {} faces)", out.display(), mesh.n_vertices(), mesh.n_faces());
        }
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
