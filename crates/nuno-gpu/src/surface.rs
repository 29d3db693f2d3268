use nuno_refine::{PnSurface, Tessellation};
use nuno_shaders::layout::{DisplaceParams, GpuVec4, ShadeParams};
use wgpu::util::DeviceExt;

use crate::{GpuContext, GpuError, PnEvalInputs, dispatch, shade};

/// The geometric part of the surface stage on the device, frame after frame: the PN
/// surface (M7, `pn_eval.wgsl`), eq. 2's displacement by this frame's heights
/// (`displace.wgsl`) and the shading normals (M13, `shade.wgsl`), chained in one
/// submission with the buffers kept between frames.
///
/// The heights come from the CPU (`nuno_wrinkle::Wrinkles`, after the penetration
/// floors); probing and the wrinkle passes are not ported. Per frame the control points
/// (16 words per coarse triangle) and the heights go up, and the displaced surface and
/// the normals come back. Isolated coarse vertices (in no triangle) are left at the
/// origin, as `pn_eval.wgsl` leaves them.
#[derive(Debug)]
pub struct GpuSurface {
    n: usize,
    pn_inputs: PnEvalInputs,
    pipelines: [wgpu::ComputePipeline; 3],
    binds: [wgpu::BindGroup; 3],
    control: wgpu::Buffer,
    heights: wgpu::Buffer,
    surface: wgpu::Buffer,
    normals: wgpu::Buffer,
    read_surface: wgpu::Buffer,
    read_normals: wgpu::Buffer,
}

impl GpuSurface {
    /// The kernels and buffers for `tess`, blending normals fully at `h_normal_m`
    /// (`nuno_wrinkle::WrinkleParams::h_normal_m`).
    pub fn new(ctx: &GpuContext, tess: &Tessellation, h_normal_m: f32) -> Result<GpuSurface, GpuError> {
        shade::check_h_normal("surface", h_normal_m)?;
        let n = tess.n_detail();
        if n == 0 || tess.triangles().is_empty() {
            return Err(GpuError::Mismatch("surface: the tessellation has no detail triangles".into()));
        }
        let pn_inputs = PnEvalInputs::new(tess, &PnSurface::default());
        let fans = shade::fan_list(tess);
        let dev = &ctx.device;
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let init = |label, contents: &[u8], usage| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let empty = |label, size: usize, usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage,
                mapped_at_creation: false,
            })
        };
        let word = std::mem::size_of::<GpuVec4>();
        let storage = wgpu::BufferUsages::STORAGE;
        let upload = storage | wgpu::BufferUsages::COPY_DST;
        let download = storage | wgpu::BufferUsages::COPY_SRC;
        let read = wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST;
        let control =
            empty("control", tess.triangles().len() * nuno_shaders::layout::PN_CONTROL_PER_PATCH * word, upload);
        let owner = init("owner", bytemuck::cast_slice(&pn_inputs.owner), storage);
        let basis = init("basis", bytemuck::cast_slice(&pn_inputs.basis), storage);
        let smooth = empty("smooth surface", 2 * n * word, storage);
        let heights = empty("heights", n * std::mem::size_of::<f32>(), upload);
        let surface = empty("displaced surface", 2 * n * word, download);
        let fans = init("fans", bytemuck::cast_slice(&fans), storage);
        let normals = empty("normals", n * word, download);
        let displace_params = DisplaceParams { n_vertices: n as u32, ..Default::default() };
        let shade_params = ShadeParams { n_vertices: n as u32, h_normal_m, ..Default::default() };
        let displace_uniform =
            init("displace params", bytemuck::bytes_of(&displace_params), wgpu::BufferUsages::UNIFORM);
        let shade_uniform = init("shade params", bytemuck::bytes_of(&shade_params), wgpu::BufferUsages::UNIFORM);
        let read_surface = empty("read surface", 2 * n * word, read);
        let read_normals = empty("read normals", n * word, read);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation { stage: "surface buffers", message: e.to_string() });
        }
        let pipelines = [
            dispatch::pipeline(ctx, &nuno_shaders::PN_EVAL, "surface: pn_eval pipeline")?,
            dispatch::pipeline(ctx, &nuno_shaders::DISPLACE, "surface: displace pipeline")?,
            dispatch::pipeline(ctx, &nuno_shaders::SHADE, "surface: shade pipeline")?,
        ];
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let bind = |k: usize, buffers: &[&wgpu::Buffer]| {
            let entries: Vec<wgpu::BindGroupEntry<'_>> = buffers
                .iter()
                .enumerate()
                .map(|(b, buf)| wgpu::BindGroupEntry { binding: b as u32, resource: buf.as_entire_binding() })
                .collect();
            dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("surface"),
                layout: &pipelines[k].get_bind_group_layout(0),
                entries: &entries,
            })
        };
        let binds = [
            bind(0, &[&control, &owner, &basis, &smooth]),
            bind(1, &[&displace_uniform, &smooth, &heights, &surface]),
            bind(2, &[&shade_uniform, &surface, &fans, &normals]),
        ];
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation { stage: "surface bind groups", message: e.to_string() });
        }
        Ok(GpuSurface {
            n,
            pn_inputs,
            pipelines,
            binds,
            control,
            heights,
            surface,
            normals,
            read_surface,
            read_normals,
        })
    }

    /// Number of detail vertices.
    pub fn n_vertices(&self) -> usize {
        self.n
    }

    /// One frame: uploads `pn`'s control points and `heights` (one per detail vertex),
    /// runs the three kernels, and reads back the displaced surface (two words per
    /// vertex: the position with its height in `w`, then the PN normal) and the shading
    /// normals (`w = 0`) into `surface` and `normals`.
    pub fn run(
        &mut self,
        ctx: &GpuContext,
        pn: &PnSurface,
        heights: &[f32],
        surface: &mut Vec<GpuVec4>,
        normals: &mut Vec<GpuVec4>,
    ) -> Result<(), GpuError> {
        if heights.len() != self.n {
            return Err(GpuError::Mismatch(format!(
                "surface: {} heights for {} detail vertices",
                heights.len(),
                self.n
            )));
        }
        self.pn_inputs.update_control(pn);
        let expected = self.control.size() as usize / std::mem::size_of::<GpuVec4>();
        if self.pn_inputs.control.len() != expected {
            return Err(GpuError::Mismatch(format!(
                "surface: {} control words, the tessellation has {expected}",
                self.pn_inputs.control.len()
            )));
        }
        let dev = &ctx.device;
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        ctx.queue.write_buffer(&self.control, 0, bytemuck::cast_slice(&self.pn_inputs.control));
        ctx.queue.write_buffer(&self.heights, 0, bytemuck::cast_slice(heights));
        let mut encoder = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("surface") });
        {
            let mut pass = encoder
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("surface"), timestamp_writes: None });
            for (p, b) in self.pipelines.iter().zip(&self.binds) {
                pass.set_pipeline(p);
                pass.set_bind_group(0, b, &[]);
                pass.dispatch_workgroups((self.n as u32).div_ceil(nuno_shaders::WORKGROUP_SIZE), 1, 1);
            }
        }
        encoder.copy_buffer_to_buffer(&self.surface, 0, &self.read_surface, 0, self.surface.size());
        encoder.copy_buffer_to_buffer(&self.normals, 0, &self.read_normals, 0, self.normals.size());
        ctx.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation { stage: "surface dispatch", message: e.to_string() });
        }
        for (buffer, out) in [(&self.read_surface, surface), (&self.read_normals, normals)] {
            // Copied straight out of the mapping into the caller's buffer: no allocation
            // once it has grown.
            dispatch::read_back(ctx, buffer, |bytes| {
                out.clear();
                match bytemuck::try_cast_slice(bytes) {
                    Ok(words) => out.extend_from_slice(words),
                    // A mapping not aligned for `f32` (wgpu promises 8 bytes): copy.
                    Err(_) => out.extend(bytemuck::pod_collect_to_vec::<u8, GpuVec4>(bytes)),
                }
            })?;
        }
        Ok(())
    }
}
