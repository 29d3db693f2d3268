use nuno_refine::{Tessellation, Vec3};
use nuno_shaders::layout::{GpuVec4, ShadeParams};

use crate::{GpuContext, GpuError, dispatch};

/// The buffers of `shade.wgsl`: the fan list is fixed with the tessellation; the
/// surface (displaced positions with their heights, PN normals) changes every frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShadeInputs {
    /// Two per detail vertex: displaced position with the height in `w`, then the PN
    /// normal.
    pub surface: Vec<GpuVec4>,
    /// `n + 1` offsets (in triangles), then each vertex's incident triangles' corners,
    /// three each, in index-buffer order (so a vertex sums its triangles in the order
    /// `nuno_wrinkle::Wrinkles::shade` scatters them).
    pub fans: Vec<u32>,
}

impl ShadeInputs {
    /// The fan list of `tess`'s fixed index buffer; [`ShadeInputs::update`] fills the
    /// surface.
    pub fn new(tess: &Tessellation) -> ShadeInputs {
        ShadeInputs { surface: vec![[0.0; 4]; 2 * tess.n_detail()], fans: fan_list(tess) }
    }

    /// Number of detail vertices.
    pub fn n_vertices(&self) -> usize {
        self.surface.len() / 2
    }

    /// This frame's surface: displaced `positions`, their `heights` and the PN
    /// `normals`, one per detail vertex each (allocation-free after the first).
    pub fn update(&mut self, positions: &[Vec3], heights: &[f32], normals: &[Vec3]) -> Result<(), GpuError> {
        let n = self.n_vertices();
        if positions.len() != n || heights.len() != n || normals.len() != n {
            return Err(GpuError::Mismatch(format!(
                "shade: {n} detail vertices, {} positions, {} heights, {} normals",
                positions.len(),
                heights.len(),
                normals.len()
            )));
        }
        self.surface.clear();
        for ((p, &h), m) in positions.iter().zip(heights).zip(normals) {
            self.surface.push([p.x, p.y, p.z, h]);
            self.surface.push([m.x, m.y, m.z, 0.0]);
        }
        Ok(())
    }
}

/// `shade.wgsl`'s fan list of `tess`'s fixed index buffer: `n + 1` offsets (in
/// triangles), then each detail vertex's incident triangles' corners, in index-buffer
/// order.
pub(crate) fn fan_list(tess: &Tessellation) -> Vec<u32> {
    let n = tess.n_detail();
    let mut count = vec![0u32; n + 1];
    for tri in tess.indices() {
        for &v in tri {
            count[v as usize + 1] += 1;
        }
    }
    for v in 0..n {
        count[v + 1] += count[v];
    }
    let mut fans = count.clone();
    fans.resize(n + 1 + 3 * count[n] as usize, 0);
    let mut next = count;
    for tri in tess.indices() {
        for &v in tri {
            let k = next[v as usize] as usize;
            next[v as usize] += 1;
            fans[n + 1 + 3 * k..n + 1 + 3 * k + 3].copy_from_slice(tri);
        }
    }
    fans
}

/// `h_normal_m` (the height at which the displaced mesh's normal takes over, m) must be
/// a positive length; `stage` names the caller in the error.
pub(crate) fn check_h_normal(stage: &str, h_normal_m: f32) -> Result<(), GpuError> {
    if h_normal_m.is_finite() && h_normal_m > 0.0 {
        Ok(())
    } else {
        Err(GpuError::Mismatch(format!("{stage}: h_normal_m = {h_normal_m} must be a positive length")))
    }
}

/// M13 on the GPU: shading normals (`shade.wgsl`); CPU twin:
/// [`nuno_shaders::cpu::shade`].
#[derive(Debug)]
pub struct ShadeKernel {
    pipeline: wgpu::ComputePipeline,
}

impl ShadeKernel {
    /// Compiles the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<ShadeKernel, GpuError> {
        Ok(ShadeKernel { pipeline: dispatch::pipeline(ctx, &nuno_shaders::SHADE, "shade pipeline")? })
    }

    /// Runs the kernel once over `inputs` and reads the normals back (`w = 0`).
    ///
    /// A convenience for tests and tools; the per-frame pipeline keeps its buffers.
    pub fn run(&self, ctx: &GpuContext, inputs: &ShadeInputs, h_normal_m: f32) -> Result<Vec<GpuVec4>, GpuError> {
        check_h_normal("shade", h_normal_m)?;
        let n = inputs.n_vertices();
        if n == 0 {
            return Ok(Vec::new());
        }
        let params = ShadeParams { n_vertices: n as u32, h_normal_m, ..Default::default() };
        let out = dispatch::run(
            ctx,
            &self.pipeline,
            "shade dispatch",
            Some(bytemuck::bytes_of(&params)),
            &[bytemuck::cast_slice(&inputs.surface), bytemuck::cast_slice(&inputs.fans)],
            &[(n * std::mem::size_of::<GpuVec4>()) as u64],
            n as u32,
        )?;
        Ok(bytemuck::pod_collect_to_vec(&out[0]))
    }
}
