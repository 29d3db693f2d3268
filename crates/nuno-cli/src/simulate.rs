//! `nuno simulate`: garments on a body driven by a clip; OBJ or PLY frames and
//! per-stage times.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use nuno::body::bvh::Bvh;
use nuno::mesh::{LengthUnit, PolyMesh, read_mesh};
use nuno::proximity::FollowPolicy;
use nuno::refine::TessellationParams;
use nuno::{
    BlowUpFallback, CageChoice, ForearmContact, GarmentSpec, MotionSource, RestFit, Scene, SceneParams, StageTable,
};

#[derive(clap::Args)]
pub(crate) struct SimulateArgs {
    /// Body: `default`, a .glb/.gltf/.nbody file, or an MPFB folder.
    #[arg(long, default_value = "default")]
    body: String,
    /// Garment OBJ or PLY files, fitted to the body's rest pose (repeat for several).
    #[arg(long = "garment", required = true)]
    garments: Vec<PathBuf>,
    /// Unit of the garment files: m, dm, cm, mm, or auto (from the coordinates: under
    /// 2.5 → m, under 25 → dm (MakeHuman), under 250 → cm, else mm).
    #[arg(long, default_value = "auto")]
    units: String,
    /// BVH clip.
    #[arg(long)]
    clip: PathBuf,
    /// Seconds to simulate after the 1 s blend-in (default: the whole clip).
    #[arg(long)]
    seconds: Option<f64>,
    /// Output folder for the frames.
    #[arg(long, default_value = "out/simulate")]
    out: PathBuf,
    /// Format of the frames: obj (text; keeps the body's UVs and groups) or ply
    /// (binary little-endian: positions, normals, faces; smaller and faster to write).
    #[arg(long, default_value = "obj")]
    format: String,
    /// Write every Nth frame (0: none).
    #[arg(long, default_value_t = 1)]
    every: u32,
    /// Carry particles with the body (M6): none, contact or all.
    #[arg(long, default_value = "none")]
    follow: String,
    /// Which cloth the forearms push: sleeves (cloth on an arm at rest; a top's hem
    /// passes them instead of being hooked) or all.
    #[arg(long, default_value = "sleeves")]
    forearms: String,
    /// The garments' rest shape: as-modelled, out-of-body (particles modelled inside
    /// the body are first placed the collision margin outside it; a T-shirt modelled
    /// into the armpits no longer tears there), or auto (out-of-body for a garment
    /// modelled more than 5 mm inside the body somewhere).
    #[arg(long, default_value = "auto")]
    fit: String,
    /// Which garment meshes to write per frame: coarse (the simulated cage), detail
    /// (the PN surface with wrinkles and shading normals) or both.
    #[arg(long, default_value = "both")]
    write: String,
    /// Coarse particles per garment: auto (the paper's density, 600 per m² of cloth),
    /// own (the garment mesh itself, undecimated) or a count (at least 4). Fewer are
    /// faster and cruder: docs/resolution/speed-accuracy.svg.
    #[arg(long, default_value = "auto")]
    cage: String,
    /// Segments per coarse edge of the detail surface (1 to 32; the paper's 6). The
    /// surface's time grows with the square of it: 4 take about half the time of 6
    /// (docs/pipeline.md).
    #[arg(long, default_value_t = 6)]
    segments: u32,
    /// Simulate the coarse cloth only (no surface stage).
    #[arg(long)]
    coarse_only: bool,
    /// Step the garments in parallel, one thread each (same result; the table's stage
    /// times are then CPU time, its `wall` line the frame's).
    #[arg(long)]
    parallel: bool,
    /// A garment whose step blows up beyond recovery: restart (put it back on the body
    /// in its rest shape and go on, counted in the table's last line) or error (stop
    /// with the error).
    #[arg(long, default_value = "restart")]
    blow_up: String,
}

fn load_garment(path: &Path, units: &str) -> anyhow::Result<PolyMesh> {
    let unit = match units {
        "auto" => {
            let probe = read_mesh(path, LengthUnit::Metre)?;
            let m = probe.positions.iter().flat_map(|p| p.iter().map(|c| c.abs())).fold(0.0f32, f32::max);
            if m < 2.5 {
                LengthUnit::Metre
            } else if m < 25.0 {
                LengthUnit::Decimetre
            } else if m < 250.0 {
                LengthUnit::Centimetre
            } else {
                LengthUnit::Millimetre
            }
        }
        u => LengthUnit::parse(u).with_context(|| format!("--units {u:?}: use m, dm, cm, mm or auto"))?,
    };
    Ok(read_mesh(path, unit)?)
}

/// A garment spec per OBJ or PLY file, named by its file stem, in `units` (see `--units`).
pub(crate) fn garment_specs(paths: &[PathBuf], units: &str) -> anyhow::Result<Vec<GarmentSpec>> {
    paths
        .iter()
        .map(|g| {
            let name = g.file_stem().map_or_else(|| g.display().to_string(), |s| s.to_string_lossy().into_owned());
            let mesh = load_garment(g, units).with_context(|| format!("loading {}", g.display()))?;
            Ok(GarmentSpec::new(name, mesh))
        })
        .collect()
}

pub(crate) fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let follow = match args.follow.as_str() {
        "none" => FollowPolicy::None,
        "contact" => FollowPolicy::CONTACT,
        "all" => FollowPolicy::All,
        f => bail!("--follow {f:?}: use none, contact or all"),
    };
    let forearms = match args.forearms.as_str() {
        "sleeves" => ForearmContact::Sleeves,
        "all" => ForearmContact::AllCloth,
        f => bail!("--forearms {f:?}: use sleeves or all"),
    };
    let rest_fit = match args.fit.as_str() {
        "auto" => RestFit::Auto,
        "as-modelled" => RestFit::AsModelled,
        "out-of-body" => RestFit::OutOfBody,
        f => bail!("--fit {f:?}: use auto, as-modelled or out-of-body"),
    };
    let blow_up = match args.blow_up.as_str() {
        "restart" => BlowUpFallback::Restart,
        "error" => BlowUpFallback::Error,
        b => bail!("--blow-up {b:?}: use restart or error"),
    };
    let (write_coarse, write_detail) = match args.write.as_str() {
        "coarse" => (true, false),
        "detail" => (false, true),
        "both" => (true, true),
        w => bail!("--write {w:?}: use coarse, detail or both"),
    };
    let format = crate::format_arg(&args.format)?;
    let cage = match args.cage.as_str() {
        "auto" => CageChoice::Auto,
        "own" => CageChoice::Original,
        n => match n.parse::<usize>() {
            Ok(n) if n >= 4 => CageChoice::Vertices(n),
            _ => bail!("--cage {n:?}: use auto, own or a particle count of at least 4"),
        },
    };
    if !(1..=32).contains(&args.segments) {
        bail!("--segments {} must be 1 to 32 segments per coarse edge", args.segments);
    }
    if args.coarse_only && args.write == "detail" {
        bail!("--write detail needs the surface stage; drop --coarse-only");
    }
    let body = nuno::assets::load_body(&args.body).with_context(|| format!("loading body {}", args.body))?;
    let clip = Bvh::read(&args.clip)?.to_clip(Default::default())?;
    let seconds = crate::seconds_arg(args.seconds, clip.motion_duration_s())?;
    let mut specs = garment_specs(&args.garments, &args.units)?;
    for s in &mut specs {
        s.forearms = forearms;
        s.rest_fit = rest_fit;
        s.cage = cage;
        if args.coarse_only {
            s.surface = None;
        } else if let Some(surface) = s.surface.as_mut() {
            surface.tessellation = TessellationParams { segments: args.segments, ..surface.tessellation };
        }
    }
    let params = SceneParams { follow, parallel_garments: args.parallel, blow_up, ..Default::default() };
    let seconds = seconds + f64::from(params.blend_in_s);
    let mut scene = Scene::new(body, MotionSource::Retargeted(clip, Default::default()), specs, params)?;
    for g in scene.garments() {
        let left_out = match g.cage.dropped_components {
            0 => String::new(),
            n => format!(
                "; {n} piece(s) too small for a cage vertex ride on the rest ({} garment vertices)",
                g.cage.dropped_vertices
            ),
        };
        let (inside, deepest_m) = g.inside_as_modelled;
        let left_out = match (inside, g.fitted_at_rest()) {
            (0, _) => left_out,
            (_, 0) => format!(
                "{left_out}; {inside} particles lie inside the body at rest, down to {:.1} mm (--fit out-of-body fits them out)",
                deepest_m * 1e3
            ),
            (_, n) => format!(
                "{left_out}; {n} particles fitted out of the body at rest (the deepest was {:.1} mm in)",
                deepest_m * 1e3
            ),
        };
        eprintln!(
            "{}: {} garment vertices → {} particles ({} attached) → {} detail vertices; collides with {} joints{left_out}",
            g.name,
            g.detail.n_vertices(),
            g.positions().len(),
            g.attached().len(),
            g.detail_surface().map_or(0, |d| d.positions().len()),
            g.collision_joints.len()
        );
    }
    let frames = (seconds * 60.0).round() as u64;
    let bar = crate::progress(frames, "simulate");
    let mut table = StageTable::default();
    for k in 0..frames {
        let mut stats = scene.step(1.0 / 60.0)?;
        if args.every > 0 && k % u64::from(args.every) == 0 {
            let start = std::time::Instant::now();
            nuno::demo::write_scene_frame(&scene, &args.out, k as u32, write_coarse, write_detail, format)?;
            stats.add(nuno::Stage::Export, start.elapsed().as_secs_f64());
        }
        table.push(&stats);
        bar.inc(1);
    }
    bar.finish_and_clear();
    println!("{table}");
    println!("wrote frames to {}", args.out.display());
    Ok(())
}
