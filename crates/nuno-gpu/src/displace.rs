use nuno_shaders::layout::{DisplaceParams, GpuVec4};

use crate::{GpuContext, GpuError, dispatch};

/// Eq. 2 on the GPU: `P = P_smooth + h·n` per detail vertex (`displace.wgsl`); CPU
/// twin: [`nuno_shaders::cpu::displace`].
///
/// The smooth surface comes interleaved as `pn_eval.wgsl` writes it (position, then
/// direction, per vertex), and the result is interleaved as `shade.wgsl` reads it (the
/// displaced position with its height in `w`, then the direction).
#[derive(Debug)]
pub struct DisplaceKernel {
    pipeline: wgpu::ComputePipeline,
}

impl DisplaceKernel {
    /// Compiles the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<DisplaceKernel, GpuError> {
        Ok(DisplaceKernel { pipeline: dispatch::pipeline(ctx, &nuno_shaders::DISPLACE, "displace pipeline")? })
    }

    /// Runs the kernel once over the inputs and reads the result back.
    ///
    /// A convenience for tests and tools; [`crate::GpuSurface`] chains it on the device.
    pub fn run(&self, ctx: &GpuContext, smooth: &[GpuVec4], heights: &[f32]) -> Result<Vec<GpuVec4>, GpuError> {
        let n = heights.len();
        if smooth.len() != 2 * n {
            return Err(GpuError::Mismatch(format!(
                "displace: {} smooth-surface words for {n} heights (two per vertex)",
                smooth.len()
            )));
        }
        if n == 0 {
            return Ok(Vec::new());
        }
        let params = DisplaceParams { n_vertices: n as u32, ..Default::default() };
        let out = dispatch::run(
            ctx,
            &self.pipeline,
            "displace dispatch",
            Some(bytemuck::bytes_of(&params)),
            &[bytemuck::cast_slice(smooth), bytemuck::cast_slice(heights)],
            &[std::mem::size_of_val(smooth) as u64],
            n as u32,
        )?;
        Ok(bytemuck::pod_collect_to_vec(&out[0]))
    }
}
