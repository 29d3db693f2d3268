//! `nuno gpu-check`: the geometric part of the surface stage (PN evaluation, eq. 2,
//! shading normals) run on the GPU beside the CPU pipeline, frame by frame, and
//! compared with the CPU's detail surface; every few frames the GPU's surface is also
//! drawn on the GPU (`draw.wgsl`) and compared pixel by pixel with the CPU's surface
//! drawn by the CPU (the shader's twin).

use std::path::PathBuf;

use anyhow::{Context, bail};
use nuno::Scene;
use nuno::body::bvh::Bvh;
use nuno::mesh::Vec3;
use nuno::{MotionSource, SceneParams, Stage};
use nuno_gpu::{DrawKernel, GpuContext, GpuSurface};
use nuno_shaders::cpu::{DrawMesh, Image};
use nuno_shaders::view::View;

#[derive(clap::Args)]
pub(crate) struct GpuCheckArgs {
    /// Frames at 60 fps, at least 1 (the first 60 are the blend-in).
    #[arg(long, default_value_t = 120)]
    frames: u32,
    /// Garment OBJ (repeat for several); without it, the embedded try-on scene (the
    /// default body in the long skirt, swaying).
    #[arg(long = "garment")]
    garments: Vec<PathBuf>,
    /// BVH clip for `--garment` (retargeted onto the default body).
    #[arg(long)]
    clip: Option<PathBuf>,
    /// Largest position difference allowed (m).
    #[arg(long, default_value_t = 1e-5)]
    position_tolerance: f32,
    /// Largest difference allowed in a shading normal's components.
    #[arg(long, default_value_t = 1e-4)]
    normal_tolerance: f32,
    /// Draw and compare every Nth frame (0: never), 320 pixels high.
    #[arg(long, default_value_t = 10)]
    draw_every: u32,
    /// Largest share of the drawn pixels (those more than 0.05 px inside their
    /// triangle) allowed to differ by more than 2/255: pushed vertices, which the GPU's
    /// eq. 2 does not push, move a few triangles.
    #[arg(long, default_value_t = 0.02)]
    pixel_tolerance: f64,
}

/// How high the compared drawings are (px).
const DRAW_HEIGHT_PX: u32 = 320;

/// How far inside its triangle a pixel's centre must lie (px) to be compared: the
/// rasteriser's fill rule decides centres on an edge.
const DRAW_INSIDE_PX: f32 = 0.05;

/// One garment's comparison over the run.
#[derive(Default)]
struct Compared {
    name: String,
    vertices: usize,
    frames: u32,
    /// Largest |GPU − CPU| of a position component (m), and of a normal component.
    position: f32,
    normal: f32,
    /// Vertex-frames left out of each comparison: pushed out along the body normal
    /// (`GarmentSurface::clearances`), which eq. 2 on the GPU does not do, and for the
    /// normals those and their neighbours.
    skipped_positions: usize,
    skipped_normals: usize,
    gpu_s: f64,
    /// Drawn pixels compared, and those differing by more than 2/255.
    pixels: (usize, usize),
}

pub(crate) fn run(args: &GpuCheckArgs) -> anyhow::Result<()> {
    // With no frame nothing is compared, and the check would pass whatever the GPU does.
    if args.frames == 0 {
        bail!("--frames 0: nothing to compare; give at least one frame");
    }
    for (name, t) in [("--position-tolerance", args.position_tolerance), ("--normal-tolerance", args.normal_tolerance)]
    {
        if !(t.is_finite() && t >= 0.0) {
            bail!("{name} {t}: must be a finite, non-negative difference");
        }
    }
    if !(0.0..=1.0).contains(&args.pixel_tolerance) {
        bail!("--pixel-tolerance {}: must be a share from 0 to 1", args.pixel_tolerance);
    }
    let ctx = GpuContext::new().context("gpu-check needs a GPU adapter (a software one will do)")?;
    let drawer = DrawKernel::new(&ctx)?;
    let mut scene = build_scene(args)?;
    let mut gpus = Vec::new();
    let mut compared = Vec::new();
    for g in scene.garments() {
        let Some(ds) = g.detail_surface() else { continue };
        let h_normal = ds.params().wrinkle.h_normal_m;
        gpus.push(Some(GpuSurface::new(&ctx, ds.tessellation(), h_normal)?));
        compared.push(Compared { name: g.name.clone(), vertices: ds.positions().len(), ..Default::default() });
    }
    if gpus.is_empty() {
        bail!("no garment has a surface stage to compare");
    }
    let (mut surface, mut normals) = (Vec::new(), Vec::new());
    let (mut pushed, mut near_pushed) = (Vec::new(), Vec::new());
    let mut cpu_s = 0.0;
    let bar = crate::progress(u64::from(args.frames), "gpu-check");
    for frame in 0..args.frames {
        let stats = scene.step(1.0 / 60.0)?;
        cpu_s += stats.stage_s(Stage::Surface) + stats.stage_s(Stage::Normals);
        for (g, (gpu, c)) in scene.garments().iter().zip(gpus.iter_mut().zip(&mut compared)) {
            let (Some(ds), Some(gpu)) = (g.detail_surface(), gpu.as_mut()) else { continue };
            let start = std::time::Instant::now();
            gpu.run(&ctx, ds.pn(), ds.heights(), &mut surface, &mut normals)?;
            c.gpu_s += start.elapsed().as_secs_f64();
            let n = ds.positions().len();
            // Pushed vertices, and for the normals those and their neighbours (a
            // vertex's fan is its neighbours): marked from the few pushed ones.
            let tess = ds.tessellation();
            pushed.clear();
            pushed.resize(n, false);
            near_pushed.clear();
            near_pushed.resize(n, false);
            for cl in ds.clearances().iter().filter(|cl| cl.offset != Vec3::zeros()) {
                let v = cl.vertex as usize;
                pushed[v] = true;
                near_pushed[v] = true;
                tess.neighbors(v).iter().for_each(|&j| near_pushed[j as usize] = true);
            }
            for d in 0..n {
                if pushed[d] {
                    c.skipped_positions += 1;
                } else {
                    c.position = c.position.max(max_diff(surface[2 * d], ds.positions()[d]));
                }
                if near_pushed[d] {
                    c.skipped_normals += 1;
                } else {
                    c.normal = c.normal.max(max_diff(normals[d], ds.normals()[d]));
                }
            }
            c.frames += 1;
            if args.draw_every > 0 && frame % args.draw_every == 0 {
                let (gpu_px, cpu_px) = draw_both(&ctx, &drawer, ds, &surface, &normals)?;
                c.pixels.0 += gpu_px;
                c.pixels.1 += cpu_px;
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    println!("GPU: {}", ctx.describe());
    println!("surface stage on the GPU (PN evaluation, eq. 2, shading normals) against the CPU pipeline's:");
    let mut failed = false;
    for c in &compared {
        let frames = f64::from(c.frames.max(1));
        let differ = c.pixels.1 as f64 / c.pixels.0.max(1) as f64;
        println!(
            "  {}: drawn on the GPU against the CPU every {} frames: {} of {} pixels differ by more than 2/255 ({:.2}%)",
            c.name,
            args.draw_every,
            c.pixels.1,
            c.pixels.0,
            100.0 * differ
        );
        failed |= differ > args.pixel_tolerance;
        println!(
            "  {}: {} detail vertices, {} frames; positions within {:.1e} m, normals within {:.1e}; left out per frame: {:.1} pushed vertices (positions), {:.1} with a pushed neighbour (normals); GPU {:.3} ms/frame (upload, three kernels, read-back)",
            c.name,
            c.vertices,
            c.frames,
            c.position,
            c.normal,
            c.skipped_positions as f64 / frames,
            c.skipped_normals as f64 / frames,
            1e3 * c.gpu_s / frames
        );
        failed |= !(c.position <= args.position_tolerance && c.normal <= args.normal_tolerance);
    }
    println!(
        "CPU: {:.3} ms/frame for the PN and normals stages of all garments (their share of `table1`'s surface and normals rows)",
        1e3 * cpu_s / f64::from(args.frames.max(1))
    );
    if failed {
        bail!(
            "GPU and CPU surfaces differ beyond {} m / {} (normals) / {} of the drawn pixels",
            args.position_tolerance,
            args.normal_tolerance,
            args.pixel_tolerance
        );
    }
    println!(
        "GPU matches CPU within {} m and {} (normals), drawn within {} of the pixels",
        args.position_tolerance, args.normal_tolerance, args.pixel_tolerance
    );
    Ok(())
}

/// The GPU's surface (`surface`: two words per vertex, the displaced position first;
/// `normals`) drawn on the GPU, and the CPU pipeline's drawn by the twin, in the same
/// front view of the CPU's surface: the pixels compared and those differing by more
/// than 2/255.
fn draw_both(
    ctx: &GpuContext,
    drawer: &DrawKernel,
    ds: &nuno::GarmentSurface,
    surface: &[[f32; 4]],
    normals: &[[f32; 4]],
) -> anyhow::Result<(usize, usize)> {
    let view = View::fit(ds.positions().iter().map(|p| [p.x, p.y, p.z]), 0.0, DRAW_HEIGHT_PX);
    let params = view.params([0.85, 0.72, 0.62]);
    let gpu_positions: Vec<[f32; 4]> = surface.iter().step_by(2).copied().collect();
    let v4 = |p: &Vec3| [p.x, p.y, p.z, 0.0];
    let cpu_positions: Vec<[f32; 4]> = ds.positions().iter().map(v4).collect();
    let cpu_normals: Vec<[f32; 4]> = ds.normals().iter().map(v4).collect();
    let triangles = ds.indices();
    let background = [245, 245, 245, 255];
    let on_gpu = DrawMesh { params, positions: &gpu_positions, normals, triangles };
    let gpu = drawer.run(ctx, &[on_gpu], view.width, view.height, background)?;
    let mut cpu = Image::new(view.width, view.height, background);
    nuno_shaders::cpu::draw(
        &[DrawMesh { params, positions: &cpu_positions, normals: &cpu_normals, triangles }],
        &mut cpu,
    );
    let (mut compared, mut differ) = (0, 0);
    for (k, g) in gpu.iter().enumerate() {
        if cpu.inside_px[k] > DRAW_INSIDE_PX {
            compared += 1;
            differ += usize::from(g.iter().zip(&cpu.rgba[k]).any(|(a, b)| a.abs_diff(*b) > 2));
        }
    }
    Ok((compared, differ))
}

/// The largest component difference between a GPU word and a CPU vector.
fn max_diff(g: [f32; 4], c: Vec3) -> f32 {
    (g[0] - c.x).abs().max((g[1] - c.y).abs()).max((g[2] - c.z).abs())
}

fn build_scene(args: &GpuCheckArgs) -> anyhow::Result<Scene> {
    if args.garments.is_empty() {
        if args.clip.is_some() {
            bail!("--clip needs --garment");
        }
        return Ok(nuno::demo::TryOnDemo::default().scene()?);
    }
    let Some(clip) = &args.clip else { bail!("--garment needs --clip") };
    let body = nuno::assets::default_body()?;
    let clip = Bvh::read(clip)?.to_clip(Default::default())?;
    let specs = crate::simulate::garment_specs(&args.garments, "auto")?;
    Ok(Scene::new(body, MotionSource::Retargeted(clip, Default::default()), specs, SceneParams::default())?)
}
