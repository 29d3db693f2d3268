//! Generated scenes with no files behind them: the canonical test beds of the coarse
//! model, used by its tests, the stability sweep, the benches and the demo.
//!
//! - [`SceneKind::PinnedSwing`]: a square sheet, horizontal at rest, pinned at two
//!   adjacent corners, swinging down under gravity like a pendulum (no contact).
//! - [`SceneKind::SphereDrape`]: a square sheet dropped from above onto a sphere
//!   standing on the floor; it drapes and settles (contact and friction).

use nuno_mesh::{PolyMesh, Topology, Vec3, shapes};

use crate::obstacle::{Plane, Sphere};
use crate::{Cloth, ClothModel, CoarseError, Contact, Material, SimParams, State, StepHook};

/// Which canonical scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SceneKind {
    /// Sheet pinned at two corners, swinging.
    PinnedSwing,
    /// Sheet dropped onto a sphere.
    SphereDrape,
}

impl SceneKind {
    /// Both scenes.
    pub const ALL: [SceneKind; 2] = [SceneKind::PinnedSwing, SceneKind::SphereDrape];

    /// `pinned-swing` or `sphere-drape`.
    pub fn name(self) -> &'static str {
        match self {
            SceneKind::PinnedSwing => "pinned-swing",
            SceneKind::SphereDrape => "sphere-drape",
        }
    }

    /// Parses a [`SceneKind::name`].
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// A scene's size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneConfig {
    /// Which scene.
    pub kind: SceneKind,
    /// Quads along each side; `(n + 1)²` particles (16 → 289, 31 → 1,024, 54 → 3,025).
    pub quads_per_side: u32,
    /// Side of the square sheet (m). Default 1.0.
    pub size_m: f32,
}

impl SceneConfig {
    /// A scene of about `n_particles` particles (rounded to a square grid), 1 m sheet.
    pub fn with_particles(kind: SceneKind, n_particles: u32) -> Self {
        let side = ((n_particles as f32).sqrt().round() as u32).max(3);
        SceneConfig { kind, quads_per_side: side - 1, size_m: 1.0 }
    }
}

/// Drives a canonical scene: holds pinned particles, collides with sphere and floor.
#[derive(Clone, Debug)]
pub struct SceneHook {
    /// Pinned particles and where they are held.
    pub pinned: Vec<(u32, Vec3)>,
    /// The sphere, if the scene has one.
    pub sphere: Option<Sphere>,
    /// The floor, if the scene has one.
    pub floor: Option<Plane>,
    /// Distance kept from the sphere (m), so particles rest just outside it.
    pub margin_m: f32,
}

impl StepHook for SceneHook {
    fn before_substep(&mut self, _t: f64, _h: f32, state: &mut State) {
        for &(i, p) in &self.pinned {
            state.x[i as usize] = p;
            state.v[i as usize] = Vec3::zeros();
        }
    }

    fn after_substep(&mut self, _t: f64, state: &mut State, contacts: &mut Vec<Contact>) {
        if let Some(s) = &self.sphere {
            s.collide(&mut state.x, &mut state.v, self.margin_m, contacts);
        }
        if let Some(f) = &self.floor {
            f.collide(&mut state.x, &mut state.v, contacts);
        }
    }
}

/// A built scene: the sheet mesh, the cloth on it and its hook.
#[derive(Debug)]
pub struct Scene {
    /// The sheet at rest.
    pub mesh: PolyMesh,
    /// The simulated cloth.
    pub cloth: Cloth,
    /// Pins and obstacles.
    pub hook: SceneHook,
}

/// Builds a canonical scene with the given material and parameters.
pub fn build(config: &SceneConfig, material: &Material, params: &SimParams) -> Result<Scene, CoarseError> {
    let n = config.quads_per_side.max(2);
    let s = config.size_m;
    let (height, sphere, floor) = match config.kind {
        SceneKind::PinnedSwing => (1.5, None, None),
        SceneKind::SphereDrape => (
            0.9,
            Some(Sphere { center: Vec3::new(0.0, 0.35, 0.0), radius_m: 0.35, velocity: Vec3::zeros() }),
            Some(Plane { normal: Vec3::y(), offset_m: 0.0 }),
        ),
    };
    let mesh = shapes::grid(n, n, s, s, height);
    let topo = Topology::new(&mesh)?;
    let mut model = ClothModel::from_mesh(&mesh, &topo, material)?;
    let mut pinned = Vec::new();
    if config.kind == SceneKind::PinnedSwing {
        // Corners (0, 0) and (n, 0): one edge of the sheet, along X.
        for i in [0, n] {
            pinned.push((i, mesh.positions[i as usize]));
            model.set_kinematic(i as usize, true)?;
        }
    }
    let cloth = Cloth::new(model, State::at_rest(mesh.positions.clone()), *params)?;
    Ok(Scene { mesh, cloth, hook: SceneHook { pinned, sphere, floor, margin_m: 0.005 } })
}
