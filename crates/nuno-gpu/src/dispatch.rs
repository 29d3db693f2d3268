//! One compute dispatch with a uniform, read-only inputs and read-back outputs: the
//! plumbing every kernel's one-shot `run` shares.

use wgpu::util::DeviceExt;

use crate::{GpuContext, GpuError};

/// Builds `kernel`'s pipeline on `ctx`, validation errors reported as `stage`.
pub(crate) fn pipeline(
    ctx: &GpuContext,
    kernel: &nuno_shaders::Kernel,
    stage: &'static str,
) -> Result<wgpu::ComputePipeline, GpuError> {
    let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(kernel.name),
        source: wgpu::ShaderSource::Wgsl(kernel.source.into()),
    });
    let pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(kernel.name),
        layout: None,
        module: &module,
        entry_point: Some(kernel.entry_point),
        compilation_options: Default::default(),
        cache: None,
    });
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Validation { stage, message: e.to_string() });
    }
    Ok(pipeline)
}

/// Binds `uniform` (if any) at binding 0, then `inputs`, then one read-write buffer of
/// each size in `outputs`, in binding order; dispatches `n` invocations; returns the
/// outputs' bytes.
pub(crate) fn run(
    ctx: &GpuContext,
    pipeline: &wgpu::ComputePipeline,
    stage: &'static str,
    uniform: Option<&[u8]>,
    inputs: &[&[u8]],
    outputs: &[u64],
    n: u32,
) -> Result<Vec<Vec<u8>>, GpuError> {
    let dev = &ctx.device;
    let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
    let uniform = uniform.map(|contents| {
        dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents,
            usage: wgpu::BufferUsages::UNIFORM,
        })
    });
    let ins: Vec<wgpu::Buffer> = inputs
        .iter()
        .map(|data| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("input"),
                contents: data,
                usage: wgpu::BufferUsages::STORAGE,
            })
        })
        .collect();
    let buffer = |size, usage| {
        dev.create_buffer(&wgpu::BufferDescriptor { label: Some("output"), size, usage, mapped_at_creation: false })
    };
    let outs: Vec<wgpu::Buffer> =
        outputs.iter().map(|&s| buffer(s, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC)).collect();
    let backs: Vec<wgpu::Buffer> =
        outputs.iter().map(|&s| buffer(s, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST)).collect();
    let layout = pipeline.get_bind_group_layout(0);
    let entries: Vec<wgpu::BindGroupEntry<'_>> = uniform
        .iter()
        .chain(&ins)
        .chain(&outs)
        .enumerate()
        .map(|(k, b)| wgpu::BindGroupEntry { binding: k as u32, resource: b.as_entire_binding() })
        .collect();
    let bind =
        dev.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(stage), layout: &layout, entries: &entries });
    let mut encoder = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(stage) });
    {
        let mut pass =
            encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(stage), timestamp_writes: None });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(n.div_ceil(nuno_shaders::WORKGROUP_SIZE), 1, 1);
    }
    for ((o, b), &size) in outs.iter().zip(&backs).zip(outputs) {
        encoder.copy_buffer_to_buffer(o, 0, b, 0, size);
    }
    ctx.queue.submit([encoder.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Validation { stage, message: e.to_string() });
    }
    backs.iter().map(|b| read_back(ctx, b, <[u8]>::to_vec)).collect()
}

/// Maps `buffer` (`MAP_READ`, its copy submitted), waits for it, and hands its bytes
/// to `take` while mapped.
pub(crate) fn read_back<T>(
    ctx: &GpuContext,
    buffer: &wgpu::Buffer,
    take: impl FnOnce(&[u8]) -> T,
) -> Result<T, GpuError> {
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Readback(e.to_string()))?;
    rx.recv().map_err(|e| GpuError::Readback(e.to_string()))?.map_err(|e| GpuError::Readback(e.to_string()))?;
    let view = slice.get_mapped_range().map_err(|e| GpuError::Readback(e.to_string()))?;
    let taken = take(&view);
    drop(view);
    buffer.unmap();
    Ok(taken)
}
