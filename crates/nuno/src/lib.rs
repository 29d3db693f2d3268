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

pub mod assets;
mod attach;
pub mod demo;
pub mod motion;
pub mod scene;
mod stats;
pub mod surface;

pub use scene::{
    Attachment, CageChoice, Closures, CollisionRegion, Garment, GarmentSpec, MotionSource, Scene, SceneError,
    SceneParams,
};
pub use stats::{FrameStats, Stage, StageTable, timed};
pub use surface::{BodyContext, GarmentSurface, SurfaceParams, SurfaceReport};

pub use nuno_body as body;
pub use nuno_coarse as coarse;
pub use nuno_mesh as mesh;
pub use nuno_proximity as proximity;
pub use nuno_refine as refine;
pub use nuno_wrinkle as wrinkle;
