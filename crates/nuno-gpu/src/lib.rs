//! The GPU side of nuno: wgpu device handling and the compute kernels of
//! `nuno-shaders`, each run against its CPU twin in tests.
//!
//! The paper proposes moving the surface deformation to the GPU as future work; this
//! crate is where that lives. It is the **only** crate that depends on wgpu: the CPU
//! pipeline never needs a GPU, and a missing adapter is an ordinary error
//! ([`GpuError::NoAdapter`], with the reason) that callers and tests report, never a
//! panic.
//!
//! Headless: [`GpuContext::new`] asks for an adapter without a surface, honouring
//! wgpu's `WGPU_BACKEND` / `WGPU_ADAPTER_NAME` environment variables, so it runs on
//! Mesa's software Vulkan (lavapipe) in CI.
//!
//! # Example: the detail surface on the device
//!
//! The CPU builds the tessellation and the PN control points and decides the heights
//! (the wrinkle step); [`GpuSurface`] evaluates the surface, displaces it (eq. 2) and
//! blends the shading normals (M13) on the device, every frame. [`DrawKernel`] draws
//! a surface: `draw.wgsl`'s fragment stage lights each pixel with the interpolated
//! shading normal, against the CPU twin `nuno_shaders::cpu::draw`.
//!
//! ```
//! use nuno_gpu::{GpuContext, GpuSurface};
//! use nuno_mesh::shapes;
//! use nuno_refine::{PnSurface, Tessellation};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let ctx = match GpuContext::new() {
//!     Ok(ctx) => ctx,
//!     // No adapter is an ordinary error, with the reason.
//!     Err(e) if std::env::var("NUNO_REQUIRE_GPU").as_deref() != Ok("1") => {
//!         eprintln!("skipped: {e}");
//!         return Ok(());
//!     }
//!     Err(e) => return Err(e.into()),
//! };
//! let sheet = shapes::grid(8, 8, 0.8, 0.8, 0.0);
//! let tess = Tessellation::new(&sheet, Default::default())?;
//! let (mut normals, mut pn) = (Vec::new(), PnSurface::default());
//! tess.coarse_normals(&sheet.positions, &mut normals);
//! tess.evaluate(&sheet.positions, &normals, &mut pn)?;
//! // Heights from the wrinkle step (here a ripple along x, 5 mm high).
//! let heights: Vec<f32> = pn.positions.iter().map(|p| 0.005 * (30.0 * p.x).sin().max(0.0)).collect();
//!
//! let mut gpu = GpuSurface::new(&ctx, &tess, 0.004)?;
//! let (mut surface, mut shading) = (Vec::new(), Vec::new());
//! gpu.run(&ctx, &pn, &heights, &mut surface, &mut shading)?;
//! // Two words per vertex: the displaced position (height in w), then the PN normal.
//! for (d, &h) in heights.iter().enumerate() {
//!     let cpu = pn.positions[d] + h * pn.normals[d];
//!     let [x, y, z, w] = surface[2 * d];
//!     assert!((cpu - nuno_mesh::Vec3::new(x, y, z)).norm() < 1e-5 && w == h);
//! }
//! assert_eq!(shading.len(), tess.n_detail());
//! # Ok(())
//! # }
//! ```

mod context;
mod dispatch;
mod displace;
mod draw;
mod pn_eval;
mod shade;
mod surface;

pub use context::{GpuContext, GpuError, require_gpu};
pub use displace::DisplaceKernel;
pub use draw::{DrawKernel, MAX_DRAW_PX};
pub use pn_eval::{PnEvalInputs, PnEvalKernel};
pub use shade::{ShadeInputs, ShadeKernel};
pub use surface::GpuSurface;
