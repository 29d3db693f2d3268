//! nuno: real-time cloth animation for virtual try-on.
//!
//! This is the facade and the pipeline: it re-exports the stage crates and glues them
//! into a per-frame loop. The method (see `docs/method.md` in the repository) has two
//! stages per frame: coarse dynamics with few particles, then a geometric surface
//! built over them. Each stage is its own crate with its own invariants
//! (`ARCHITECTURE.md`); this crate owns the buffers and the order:
//!
//! ```text
//! body → proximity → coarse (substeps, collision) → refine → wrinkle → (gpu)
//! ```
//!
//! Every stage runs inside a `tracing` span named `nuno_stage` (field `stage`) and is
//! timed into a [`FrameStats`], so the per-stage table (like the paper's Table 1) comes
//! from the code users run. [`demo`] holds the embedded scenes that need no data files.
//!
//! # Quick start
//!
//! A garment on a moving body, stepped at 60 frames a second; each frame hands back
//! the wrinkled detail surface (positions, shading normals and a fixed index buffer,
//! ready for a vertex buffer) and the per-stage times. This one runs on the embedded
//! body, skirt and swaying motion, so it needs no files:
//!
//! ```
//! use nuno::{GarmentSpec, MotionSource, Scene, SceneParams, Stage};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let body = nuno::assets::default_body()?;
//! let sway = nuno::motion::sway(&body)?;
//! let skirt = nuno::assets::default_garment()?;
//! let mut scene = Scene::new(
//!     body,
//!     MotionSource::Direct(sway),
//!     vec![GarmentSpec::new("skirt", skirt)],
//!     SceneParams::default(),
//! )?;
//! // The index buffer is built once and never changes: upload it once.
//! let indices: Vec<[u32; 3]> = scene.garments()[0].detail_surface().expect("a surface").indices().to_vec();
//! for _ in 0..3 {
//!     let stats = scene.step(1.0 / 60.0)?;
//!     let surface = scene.garments()[0].detail_surface().expect("a surface");
//!     let (positions, normals) = (surface.positions(), surface.normals());
//!     assert_eq!(positions.len(), normals.len());
//!     assert!(indices.iter().flatten().all(|&i| (i as usize) < positions.len()));
//!     assert!(positions.iter().all(|p| p.iter().all(|c| c.is_finite())));
//!     // Seconds spent in each stage of this frame (like the paper's Table 1).
//!     assert!(stats.stage_s(Stage::Wrinkle) > 0.0);
//! }
//! # Ok(())
//! # }
//! ```
//!
//! Real data goes in the same way: a body from a glTF file or an MPFB folder, a BVH
//! clip retargeted onto it, garments from OBJ files fitted to the body's rest pose.
//! Several garments (say a blouse and pants) each get their own coarse model.
//!
//! ```no_run
//! use nuno::body::bvh::Bvh;
//! use nuno::mesh::LengthUnit;
//! use nuno::mesh::obj::{ObjReadOptions, read_obj};
//! use nuno::{GarmentSpec, MotionSource, Scene, SceneParams};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let body = nuno::assets::load_body("body.glb")?; // or "default", or an MPFB folder
//! let clip = Bvh::read("02_01.bvh".as_ref())?.to_clip(Default::default())?;
//! // MakeHuman garments are in decimetres (`LengthUnit` converts at the boundary).
//! let unit = ObjReadOptions { unit: LengthUnit::Decimetre };
//! let (pants, _) = read_obj("pants.obj".as_ref(), unit)?;
//! let (blouse, _) = read_obj("blouse.obj".as_ref(), unit)?;
//! let garments = vec![GarmentSpec::new("pants", pants), GarmentSpec::new("blouse", blouse)];
//! let mut scene = Scene::new(body, MotionSource::Retargeted(clip, Default::default()), garments, SceneParams::default())?;
//! let mut table = nuno::StageTable::default();
//! for _ in 0..600 {
//!     table.push(&scene.step(1.0 / 60.0)?);
//! }
//! println!("{table}"); // mean and max milliseconds per stage
//! # Ok(())
//! # }
//! ```

pub mod assets;
mod attach;
pub mod demo;
pub mod motion;
pub mod scene;
mod stats;
pub mod surface;

pub use scene::{
    AUTO_FIT_DEPTH_M, Attachment, BlowUpFallback, CageChoice, Closures, CollisionRegion, ForearmContact, Garment,
    GarmentSpec, MAX_REST_GAP_M, MotionSource, RestFit, Scene, SceneError, SceneParams,
};
pub use stats::{FrameStats, Stage, StageTable, timed};
pub use surface::{BodyContext, GarmentSurface, SurfaceParams, SurfaceReport};

pub use nuno_body as body;
pub use nuno_coarse as coarse;
pub use nuno_mesh as mesh;
pub use nuno_proximity as proximity;
pub use nuno_refine as refine;
pub use nuno_wrinkle as wrinkle;
