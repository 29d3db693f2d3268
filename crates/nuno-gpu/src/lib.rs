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

mod context;
mod dispatch;
mod displace;
mod pn_eval;
mod shade;
mod surface;

pub use context::{GpuContext, GpuError, require_gpu};
pub use displace::DisplaceKernel;
pub use pn_eval::{PnEvalInputs, PnEvalKernel};
pub use shade::{ShadeInputs, ShadeKernel};
pub use surface::GpuSurface;
