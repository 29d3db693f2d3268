//! `nuno play`: a clip on a body, written as OBJ or PLY frames of the posed body.

use std::path::PathBuf;

use anyhow::{Context, bail};
use nuno::body::BodyPoser;
use nuno::body::bvh::Bvh;
use nuno::body::motion::Playback;
use nuno::body::retarget::{Method, RetargetOptions, Retargeter};
use nuno::demo::frame_path;
use nuno::mesh::write_mesh;

#[derive(clap::Args)]
pub(crate) struct PlayArgs {
    /// Body: `default`, a .glb/.gltf/.nbody file, or an MPFB folder.
    #[arg(long, default_value = "default")]
    body: String,
    /// BVH clip.
    #[arg(long)]
    clip: PathBuf,
    /// Output folder for the frames.
    #[arg(long, default_value = "out/play")]
    out: PathBuf,
    /// Format of the frames: obj or ply (binary; see `simulate --format`).
    #[arg(long, default_value = "obj")]
    format: String,
    /// Frames per second to write.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Seconds to play (default: the whole clip).
    #[arg(long)]
    seconds: Option<f64>,
    /// Retargeting: `paper` (IK legs) or `copy` (copy every rotation).
    #[arg(long, default_value = "paper")]
    method: String,
}

pub(crate) fn run(args: &PlayArgs) -> anyhow::Result<()> {
    let body = nuno::assets::load_body(&args.body).with_context(|| format!("loading body {}", args.body))?;
    let clip = Bvh::read(&args.clip)?.to_clip(Default::default())?;
    let method = match args.method.as_str() {
        "paper" => Method::Paper,
        "copy" => Method::CopyRotations,
        m => bail!("--method {m:?}: use `paper` or `copy`"),
    };
    let format = crate::format_arg(&args.format)?;
    if !(args.fps > 0.0 && args.fps.is_finite()) {
        bail!("--fps {} must be > 0", args.fps);
    }
    let mut retarget = Retargeter::new(&body, &clip, RetargetOptions { method, ..Default::default() })?;
    let seconds = crate::seconds_arg(args.seconds, clip.motion_duration_s())?;
    let n = (seconds * args.fps).floor() as u64 + 1;
    let mut pose = body.skeleton.rest_pose();
    let mut poser = BodyPoser::default();
    let bar = crate::progress(n, "play");
    let start = std::time::Instant::now();
    for k in 0..n {
        retarget.pose_at(&clip, clip.motion_start_s() + k as f64 / args.fps, Playback::Clamp, &mut pose);
        poser.pose(&body, &pose);
        let path = frame_path(&args.out, "body", k as u32, format);
        write_mesh(&path, &body.skin.rest, poser.positions(), Some(poser.normals()), format)?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    println!(
        "{}: {} frames of {} ({:?} naming, reference frame {}, leg ratio {:.3}) in {:.1} s → {}",
        body.name,
        n,
        clip.name(),
        retarget.naming(),
        retarget.reference_frame(),
        retarget.leg_ratio(),
        start.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}
