use nuno_shaders::cpu::DrawMesh;
use wgpu::util::DeviceExt;

use crate::{GpuContext, GpuError, dispatch};

/// The colour target's format: 8 bits a channel, as the CPU twin's image.
const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The depth buffer's format.
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Largest image side [`DrawKernel::run`] draws (px): the downlevel limit on a 2-D
/// texture.
pub const MAX_DRAW_PX: u32 = 2048;

/// `draw.wgsl`'s render pipeline: meshes drawn into an offscreen image and read back,
/// checked against `nuno_shaders::cpu::draw`.
#[derive(Debug)]
pub struct DrawKernel {
    pipeline: wgpu::RenderPipeline,
}

impl DrawKernel {
    /// Builds the pipeline.
    pub fn new(ctx: &GpuContext) -> Result<DrawKernel, GpuError> {
        let shader = &nuno_shaders::DRAW;
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(shader.name),
            source: wgpu::ShaderSource::Wgsl(shader.source.into()),
        });
        // Two vertex buffers, one `vec4` each: the position, the shading normal.
        let attributes = [
            [wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 0, shader_location: 0 }],
            [wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 0, shader_location: 1 }],
        ];
        let buffers = attributes.each_ref().map(|a| {
            Some(wgpu::VertexBufferLayout { array_stride: 16, step_mode: wgpu::VertexStepMode::Vertex, attributes: a })
        });
        let pipeline = ctx.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(shader.name),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(shader.vertex_entry),
                compilation_options: Default::default(),
                buffers: &buffers,
            },
            // Both sides: cloth has no inside.
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(shader.fragment_entry),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOUR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation { stage: "draw pipeline", message: e.to_string() });
        }
        Ok(DrawKernel { pipeline })
    }

    /// Draws `meshes` in turn into a `width` × `height` image cleared to `background`
    /// (depth 1) and returns its RGBA8 pixels, row after row from the top: the same
    /// image as `nuno_shaders::cpu::draw` up to the rasteriser's fill rule on edges
    /// and rounding. Mismatched inputs (normals not one per position, a corner out of
    /// range) and sizes outside 1 to [`MAX_DRAW_PX`] are errors.
    pub fn run(
        &self,
        ctx: &GpuContext,
        meshes: &[DrawMesh<'_>],
        width: u32,
        height: u32,
        background: [u8; 4],
    ) -> Result<Vec<[u8; 4]>, GpuError> {
        if !(1..=MAX_DRAW_PX).contains(&width) || !(1..=MAX_DRAW_PX).contains(&height) {
            return Err(GpuError::Mismatch(format!("draw: a {width} × {height} image (1 to {MAX_DRAW_PX} a side)")));
        }
        for (k, m) in meshes.iter().enumerate() {
            let n = m.positions.len();
            if m.normals.len() != n {
                return Err(GpuError::Mismatch(format!(
                    "draw: mesh {k} has {n} positions and {} normals",
                    m.normals.len()
                )));
            }
            if let Some(t) = m.triangles.iter().position(|t| t.iter().any(|&v| v as usize >= n)) {
                return Err(GpuError::Mismatch(format!("draw: mesh {k}'s triangle {t} names a vertex past its {n}")));
            }
        }
        let dev = &ctx.device;
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        let texture = |format, usage| {
            dev.create_texture(&wgpu::TextureDescriptor {
                label: Some("draw target"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let colour = texture(COLOUR_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC);
        let depth = texture(DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT);
        let (colour_view, depth_view) =
            (colour.create_view(&Default::default()), depth.create_view(&Default::default()));
        let init = |contents: &[u8], usage| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("draw"), contents, usage })
        };
        // Per mesh: its uniform's bind group, its two vertex buffers and its indices
        // (empty meshes are skipped: a zero-sized buffer cannot be bound).
        let layout = self.pipeline.get_bind_group_layout(0);
        let resources: Vec<_> = meshes
            .iter()
            .filter(|m| !m.triangles.is_empty())
            .map(|m| {
                let uniform = init(bytemuck::bytes_of(&m.params), wgpu::BufferUsages::UNIFORM);
                let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("draw"),
                    layout: &layout,
                    entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }],
                });
                let positions = init(bytemuck::cast_slice(m.positions), wgpu::BufferUsages::VERTEX);
                let normals = init(bytemuck::cast_slice(m.normals), wgpu::BufferUsages::VERTEX);
                let indices = init(bytemuck::cast_slice(m.triangles), wgpu::BufferUsages::INDEX);
                (bind, positions, normals, indices, 3 * m.triangles.len() as u32)
            })
            .collect();
        let mut encoder = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("draw") });
        {
            let [r, g, b, a] = background.map(|c| f64::from(c) / 255.0);
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("draw"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &colour_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            for (bind, positions, normals, indices, n) in &resources {
                pass.set_bind_group(0, bind, &[]);
                pass.set_vertex_buffer(0, positions.slice(..));
                pass.set_vertex_buffer(1, normals.slice(..));
                pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..*n, 0, 0..1);
            }
        }
        // Rows are copied out at a multiple of 256 bytes.
        let row = 4 * width;
        let padded = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let back = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("draw read-back"),
            size: u64::from(padded) * u64::from(height),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &colour,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &back,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(height),
                },
            },
            size,
        );
        ctx.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation { stage: "draw", message: e.to_string() });
        }
        dispatch::read_back(ctx, &back, |bytes| {
            bytes
                .chunks(padded as usize)
                .flat_map(|r| r[..row as usize].chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]))
                .collect()
        })
    }
}
