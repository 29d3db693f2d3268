use nuno_refine::{PnSurface, Tessellation};
use nuno_shaders::layout::{GpuOwner, GpuVec4, PN_BASIS_WORDS, PN_CONTROL_PER_PATCH};

use crate::{GpuContext, GpuError, dispatch};

/// The buffers of `pn_eval.wgsl`: owners and the Bernstein table are fixed with the
/// tessellation; the control points change every frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PnEvalInputs {
    /// 16 per coarse triangle: 10 cubic control points, 6 normal coefficients.
    pub control: Vec<GpuVec4>,
    /// Per detail vertex: (owning triangle, local grid point).
    pub owner: Vec<GpuOwner>,
    /// 4 words per local grid point: 10 cubic then 6 quadratic weights.
    pub basis: Vec<GpuVec4>,
}

impl PnEvalInputs {
    /// The inputs for `tess`, with this frame's control points from `pn`.
    pub fn new(tess: &Tessellation, pn: &PnSurface) -> PnEvalInputs {
        let owner = (0..tess.n_detail())
            .map(|d| {
                let (t, l) = tess.owner(d);
                [t, u32::from(l)]
            })
            .collect();
        let mut basis = Vec::with_capacity(tess.local_ij().len() * PN_BASIS_WORDS);
        for l in 0..tess.local_ij().len() {
            let mut w = [0.0f32; 16];
            w[..10].copy_from_slice(tess.cubic(l));
            w[10..].copy_from_slice(tess.quadratic(l));
            basis.extend(w.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]));
        }
        let mut inputs = PnEvalInputs { control: Vec::new(), owner, basis };
        inputs.update_control(pn);
        inputs
    }

    /// Copies this frame's control points from `pn` (allocation-free after the first).
    pub fn update_control(&mut self, pn: &PnSurface) {
        self.control.clear();
        for (c, n) in pn.control().iter().zip(pn.normal_control()) {
            self.control.extend(c.iter().chain(n).map(|v| [v.x, v.y, v.z, 0.0]));
        }
        debug_assert_eq!(self.control.len(), pn.control().len() * PN_CONTROL_PER_PATCH);
    }
}

/// M7 on the GPU: the PN surface at every detail vertex (`pn_eval.wgsl`); CPU twin:
/// [`nuno_shaders::cpu::pn_eval`].
#[derive(Debug)]
pub struct PnEvalKernel {
    pipeline: wgpu::ComputePipeline,
}

impl PnEvalKernel {
    /// Compiles the kernel on `ctx`.
    pub fn new(ctx: &GpuContext) -> Result<PnEvalKernel, GpuError> {
        Ok(PnEvalKernel { pipeline: dispatch::pipeline(ctx, &nuno_shaders::PN_EVAL, "pn_eval pipeline")? })
    }

    /// Runs the kernel once and reads back the surface, interleaved: `[2i]` the position
    /// of detail vertex `i` (`w = 1`), `[2i + 1]` its unit normal (`w = 0`).
    pub fn run(&self, ctx: &GpuContext, inputs: &PnEvalInputs) -> Result<Vec<GpuVec4>, GpuError> {
        let n = inputs.owner.len();
        let patches = inputs.control.len() / PN_CONTROL_PER_PATCH;
        let grid = inputs.basis.len() / PN_BASIS_WORDS;
        if let Some([t, l]) =
            inputs.owner.iter().find(|[t, l]| (*t != u32::MAX && *t as usize >= patches) || *l as usize >= grid)
        {
            return Err(GpuError::Mismatch(format!("owner ({t}, {l}) outside {patches} patches × {grid} grid points")));
        }
        if n == 0 || patches == 0 {
            return Ok(vec![[0.0; 4]; 2 * n]);
        }
        let size = (2 * n * std::mem::size_of::<GpuVec4>()) as u64;
        let out = dispatch::run(
            ctx,
            &self.pipeline,
            "pn_eval dispatch",
            None,
            &[
                bytemuck::cast_slice(&inputs.control),
                bytemuck::cast_slice(&inputs.owner),
                bytemuck::cast_slice(&inputs.basis),
            ],
            &[size],
            n as u32,
        )?;
        Ok(bytemuck::pod_collect_to_vec(&out[0]))
    }
}
