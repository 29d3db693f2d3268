//! CPU twins of the WGSL kernels: same inputs, same outputs, the oracle for GPU tests.

use crate::layout::{DisplaceParams, GpuVec4};

/// Twin of `displace.wgsl`: `out[i] = smooth[i] + heights[i] * directions[i]`, `w = 1`.
///
/// Processes `min(params.n_vertices, len)` vertices, like the kernel's bounds check.
pub fn displace(
    params: &DisplaceParams,
    smooth_positions: &[GpuVec4],
    directions: &[GpuVec4],
    heights: &[f32],
    out_positions: &mut [GpuVec4],
) {
    let n = (params.n_vertices as usize)
        .min(smooth_positions.len())
        .min(directions.len())
        .min(heights.len())
        .min(out_positions.len());
    for i in 0..n {
        let (p, d, h) = (smooth_positions[i], directions[i], heights[i]);
        out_positions[i] = [p[0] + h * d[0], p[1] + h * d[1], p[2] + h * d[2], 1.0];
    }
}
