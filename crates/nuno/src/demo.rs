//! Embedded scenes that run on a fresh clone, with no data files.

use std::path::{Path, PathBuf};
use std::time::Instant;

use nuno_coarse::scenes::{self, SceneConfig, SceneHook, SceneKind};
use nuno_coarse::{Contact, Material, SimParams, State, StepHook};
use nuno_mesh::{MeshFormat, write_mesh};

use crate::{FrameStats, Stage, StageTable, timed};

/// Errors of the demo runs.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DemoError {
    /// Building or stepping the cloth failed.
    #[error(transparent)]
    Coarse(#[from] nuno_coarse::CoarseError),
    /// Writing a frame failed.
    #[error(transparent)]
    Mesh(#[from] nuno_mesh::MeshError),
    /// [`SphereDemo::particles`] out of its range.
    #[error(
        "demo setting particles = {0}: expected {min} to {max} (a 3 × 3 to a 100 × 100 sheet)",
        min = MIN_DEMO_PARTICLES,
        max = MAX_DEMO_PARTICLES
    )]
    Particles(u32),
}

/// Fewest particles [`SphereDemo`] takes: a 3 × 3 sheet, the smallest grid the scene
/// builds.
pub const MIN_DEMO_PARTICLES: u32 = 9;

/// Most particles [`SphereDemo`] takes: a 100 × 100 sheet. An RK4 frame costs about
/// N^1.5 (the substeps grow as √N): 3,025 particles take some 20 ms per frame on a
/// 2-core machine (docs/benchmarks.md), 10,000 about a tenth of a second; a mistyped
/// count of millions would run for hours.
pub const MAX_DEMO_PARTICLES: u32 = 10_000;

/// Settings of the sphere demo: a sheet dropped onto a sphere.
#[derive(Clone, Debug)]
pub struct SphereDemo {
    /// Particles (about; rounded to a square grid), [`MIN_DEMO_PARTICLES`] to
    /// [`MAX_DEMO_PARTICLES`]. Default 289 (the paper's scale).
    pub particles: u32,
    /// Frames to simulate at 60 fps. Default 180 (3 s).
    pub frames: u32,
    /// Where frames go; `None` writes nothing.
    pub out_dir: Option<PathBuf>,
    /// The frames' file format. Default OBJ.
    pub format: MeshFormat,
    /// Material and simulation settings.
    pub material: Material,
    /// Simulation settings.
    pub params: SimParams,
}

impl Default for SphereDemo {
    fn default() -> Self {
        SphereDemo {
            particles: 289,
            frames: 180,
            out_dir: None,
            format: MeshFormat::Obj,
            material: Material::default(),
            params: SimParams::default(),
        }
    }
}

/// Collision hook that times itself, so integration and collision are reported apart.
struct TimedHook<'a> {
    inner: &'a mut SceneHook,
    collide_s: f64,
    contacts: u32,
}

impl StepHook for TimedHook<'_> {
    fn before_substep(&mut self, t: f64, h: f32, s: &mut State) {
        self.inner.before_substep(t, h, s);
    }
    fn after_substep(&mut self, t: f64, s: &mut State, c: &mut Vec<Contact>) {
        let start = Instant::now();
        self.inner.after_substep(t, s, c);
        self.collide_s += start.elapsed().as_secs_f64();
        self.contacts += c.len() as u32;
    }
}

/// Result of a demo run.
#[derive(Clone, Debug)]
pub struct DemoRun {
    /// Per-stage timings.
    pub table: StageTable,
    /// Final particle positions.
    pub final_positions: Vec<nuno_mesh::Vec3>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl SphereDemo {
    /// Runs the demo; `on_frame(k)` is called after each frame (for progress bars).
    pub fn run(&self, mut on_frame: impl FnMut(u32)) -> Result<DemoRun, DemoError> {
        if !(MIN_DEMO_PARTICLES..=MAX_DEMO_PARTICLES).contains(&self.particles) {
            return Err(DemoError::Particles(self.particles));
        }
        let config = SceneConfig::with_particles(SceneKind::SphereDrape, self.particles);
        let mut scene = scenes::build(&config, &self.material, &self.params)?;
        let mut table = StageTable::default();
        let mut files = Vec::new();
        if let Some(dir) = &self.out_dir {
            let sphere = scene.hook.sphere.map(|s| nuno_mesh::shapes::uv_sphere(s.center, s.radius_m, 32, 16));
            if let Some(sphere) = sphere {
                let path = dir.join(format!("sphere.{}", self.format.extension()));
                write_mesh(&path, &sphere, &sphere.positions, None, self.format)?;
                files.push(path);
            }
        }
        for k in 0..self.frames {
            let mut stats = FrameStats::default();
            let mut hook = TimedHook { inner: &mut scene.hook, collide_s: 0.0, contacts: 0 };
            let report = timed(&mut stats, Stage::Integrate, || scene.cloth.step(1.0 / 60.0, &mut hook))?;
            stats.add(Stage::Integrate, -hook.collide_s);
            stats.add(Stage::Collide, hook.collide_s);
            stats.collisions = hook.contacts;
            stats.substeps = report.substeps;
            stats.recoveries = report.recoveries;
            stats.max_strain = report.max_strain;
            if let Some(dir) = &self.out_dir {
                let path = frame_path(dir, "cloth", k, self.format);
                let (mesh, x) = (&scene.mesh, &scene.cloth.state().x);
                timed(&mut stats, Stage::Export, || write_mesh(&path, mesh, x, None, self.format))?;
                files.push(path);
            }
            table.push(&stats);
            on_frame(k);
        }
        Ok(DemoRun { table, final_positions: scene.cloth.state().x.clone(), files })
    }
}

/// The default scene: the embedded body in the embedded long skirt, swaying to the
/// embedded keyframed motion. Runs on a fresh clone with no data files.
#[derive(Clone, Debug)]
pub struct TryOnDemo {
    /// Frames at 60 fps. Default 300 (5 s: the 1 s blend-in and one sway loop).
    pub frames: u32,
    /// Where frames go (`body_*.obj`, `coarse0_*.obj`, `detail0_*.obj`, or `.ply`);
    /// `None` writes nothing.
    pub out_dir: Option<PathBuf>,
    /// The frames' file format. Default OBJ.
    pub format: MeshFormat,
    /// Scene settings.
    pub params: crate::SceneParams,
}

impl Default for TryOnDemo {
    fn default() -> Self {
        TryOnDemo { frames: 300, out_dir: None, format: MeshFormat::Obj, params: crate::SceneParams::default() }
    }
}

/// Errors of the try-on demo.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TryOnError {
    /// Building or stepping the scene.
    #[error(transparent)]
    Scene(#[from] crate::SceneError),
    /// The embedded assets.
    #[error(transparent)]
    Body(#[from] nuno_body::BodyError),
    /// Writing frames.
    #[error(transparent)]
    Mesh(#[from] nuno_mesh::MeshError),
}

impl TryOnDemo {
    /// Builds the scene.
    pub fn scene(&self) -> Result<crate::Scene, TryOnError> {
        let body = crate::assets::default_body()?;
        let motion = crate::motion::sway(&body)?;
        let skirt = crate::assets::default_garment()?;
        let params = crate::SceneParams { playback: nuno_body::motion::Playback::Loop, ..self.params };
        Ok(crate::Scene::new(
            body,
            crate::MotionSource::Direct(motion),
            vec![crate::GarmentSpec::new("long skirt", skirt)],
            params,
        )?)
    }

    /// Runs the demo; `on_frame(k)` is called after each frame.
    pub fn run(&self, mut on_frame: impl FnMut(u32)) -> Result<(StageTable, Vec<PathBuf>), TryOnError> {
        let mut scene = self.scene()?;
        let mut table = StageTable::default();
        let mut files = Vec::new();
        for k in 0..self.frames {
            let mut stats = scene.step(1.0 / 60.0)?;
            if let Some(dir) = &self.out_dir {
                let written =
                    timed(&mut stats, Stage::Export, || write_scene_frame(&scene, dir, k, true, true, self.format))?;
                files.extend(written);
            }
            table.push(&stats);
            on_frame(k);
        }
        Ok((table, files))
    }
}

/// Writes frame `frame` of `scene` into `dir` as `format` files: the posed body
/// (`body_…`), each garment's coarse cage (`coarseN_…`, if `coarse`) and detail surface
/// with shading normals (`detailN_…`, if `detail` and the garment has one). Returns the
/// paths written.
///
/// Each file is written from the scene's own buffers ([`nuno_mesh::write_mesh`]; OBJ
/// keeps the body's and the cage's UV coordinates and groups). The try-on of pants and
/// blouse (CMU 02_01, every mesh of every frame) writes a frame in 2.6–3.4 ms as PLY
/// and 13.8–15.0 ms as OBJ (two runs each, alternately), in 0.38 of the bytes.
pub fn write_scene_frame(
    scene: &crate::Scene,
    dir: &Path,
    frame: u32,
    coarse: bool,
    detail: bool,
    format: MeshFormat,
) -> Result<Vec<PathBuf>, nuno_mesh::MeshError> {
    let mut files = Vec::new();
    files.push(frame_path(dir, "body", frame, format));
    write_mesh(&files[0], &scene.body().skin.rest, scene.body_positions(), None, format)?;
    for (gi, g) in scene.garments().iter().enumerate() {
        if coarse {
            let p = frame_path(dir, &format!("coarse{gi}"), frame, format);
            write_mesh(&p, &g.cage.mesh, g.positions(), None, format)?;
            files.push(p);
        }
        if let (true, Some(ds)) = (detail, g.detail_surface()) {
            let p = frame_path(dir, &format!("detail{gi}"), frame, format);
            ds.write(&p, format)?;
            files.push(p);
        }
    }
    Ok(files)
}

/// `dir/<stem>_00042.obj` (or `.ply`, after `format`).
pub fn frame_path(dir: &Path, stem: &str, frame: u32, format: MeshFormat) -> PathBuf {
    dir.join(format!("{stem}_{frame:05}.{}", format.extension()))
}
