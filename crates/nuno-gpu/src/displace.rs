use nuno_shaders::layout::{DisplaceParams, GpuVec4};
use wgpu::util::DeviceExt;

use crate::{GpuContext, GpuError};

/// Eq. 2 on the GPU: `P = P_smooth + h·n` per detail vertex (`displace.wgsl`); CPU
/// twin: [`nuno_shaders::cpu::displace`].
#[derive(Debug)]
pub struct DisplaceKernel {
    pipeline: wgpu::ComputePipeline,
}

impl DisplaceKernel {
    /// Compiles the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<DisplaceKernel, GpuError> {
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(nuno_shaders::DISPLACE.name),
            source: wgpu::ShaderSource::Wgsl(nuno_shaders::DISPLACE.source.into()),
        });
        let pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("displace"),
            layout: None,
            module: &module,
            entry_point: Some(nuno_shaders::DISPLACE.entry_point),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation { stage: "displace pipeline", message: e.to_string() });
        }
        Ok(DisplaceKernel { pipeline })
    }

    /// Runs the kernel once over the inputs and reads the result back.
    ///
    /// A convenience for tests and tools; the per-frame pipeline keeps its buffers.
    pub fn run(
        &self,
        ctx: &GpuContext,
        smooth_positions: &[GpuVec4],
        directions: &[GpuVec4],
        heights: &[f32],
    ) -> Result<Vec<GpuVec4>, GpuError> {
        let n = smooth_positions.len();
        if directions.len() != n || heights.len() != n {
            return Err(GpuError::Mismatch(format!(
                "{n} positions, {} directions, {} heights",
                directions.len(),
                heights.len()
            )));
        }
        if n == 0 {
            return Ok(Vec::new());
        }
        let dev = &ctx.device;
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let params = DisplaceParams { n_vertices: n as u32, ..Default::default() };
        let storage = |label, data: &[u8]| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: data,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let uniform = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("displace params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let smooth = storage("smooth positions", bytemuck::cast_slice(smooth_positions));
        let dirs = storage("directions", bytemuck::cast_slice(directions));
        let h = storage("heights", bytemuck::cast_slice(heights));
        let size = std::mem::size_of_val(smooth_positions) as u64;
        let out = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("displaced"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("displaced readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = self.pipeline.get_bind_group_layout(0);
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("displace bindings"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: smooth.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: dirs.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: h.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: out.as_entire_binding() },
            ],
        });
        let mut encoder = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("displace") });
        {
            let mut pass = encoder
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("displace"), timestamp_writes: None });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups((n as u32).div_ceil(nuno_shaders::WORKGROUP_SIZE), 1, 1);
        }
        encoder.copy_buffer_to_buffer(&out, 0, &readback, 0, size);
        ctx.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation { stage: "displace dispatch", message: e.to_string() });
        }
        let slice = readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        dev.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Readback(e.to_string()))?;
        rx.recv().map_err(|e| GpuError::Readback(e.to_string()))?.map_err(|e| GpuError::Readback(e.to_string()))?;
        let view = slice.get_mapped_range().map_err(|e| GpuError::Readback(e.to_string()))?;
        let result = bytemuck::cast_slice::<u8, GpuVec4>(&view).to_vec();
        drop(view);
        readback.unmap();
        Ok(result)
    }
}
