use std::sync::Arc;

/// Errors from the GPU side.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GpuError {
    /// No adapter could be found (no GPU, no software Vulkan/GL, or all hidden).
    #[error(
        "no adapter ({0}); install a driver, or Mesa's lavapipe: apt-get install -y mesa-vulkan-drivers libvulkan1"
    )]
    NoAdapter(String),
    /// The adapter refused the device request.
    #[error("device request failed: {0}")]
    Device(String),
    /// wgpu reported a validation error (a bug in nuno, or an unsupported adapter).
    #[error("GPU validation error in {stage}: {message}")]
    Validation {
        /// What was being done.
        stage: &'static str,
        /// wgpu's message.
        message: String,
    },
    /// Reading results back failed.
    #[error("reading back GPU results failed: {0}")]
    Readback(String),
    /// Input slices do not match.
    #[error("input lengths differ: {0}")]
    Mismatch(String),
}

/// A wgpu device and queue, created headless.
#[derive(Debug, Clone)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter says about itself (name, backend, driver).
    pub adapter_info: wgpu::AdapterInfo,
}

impl GpuContext {
    /// Creates a device on the best adapter wgpu finds, without a window.
    pub fn new() -> Result<GpuContext, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let adapter_info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("nuno"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        // Errors outside an error scope must not abort the process: log them instead.
        device.on_uncaptured_error(Arc::new(|e: wgpu::Error| tracing::error!("uncaptured wgpu error: {e}")));
        Ok(GpuContext { device, queue, adapter_info })
    }

    /// A one-line description of the adapter, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu)`.
    pub fn describe(&self) -> String {
        let i = &self.adapter_info;
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }
}

/// For GPU tests: a context, or `None` after printing `skipped: no adapter (reason)`.
///
/// # Panics
/// When no adapter exists and `NUNO_REQUIRE_GPU=1` is set (CI sets it after installing
/// lavapipe), so a missing adapter there fails the test instead of skipping it.
pub fn require_gpu(test: &str) -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(ctx) => {
            eprintln!("{test}: running on {}", ctx.describe());
            Some(ctx)
        }
        Err(e) => {
            assert!(std::env::var("NUNO_REQUIRE_GPU").as_deref() != Ok("1"), "{test}: NUNO_REQUIRE_GPU=1 but {e}");
            eprintln!("{test}: skipped: {e}");
            None
        }
    }
}
