//! CPU twins of the WGSL kernels: same inputs, same outputs, the oracle for GPU tests.

use crate::layout::{DisplaceParams, GpuOwner, GpuVec4, PN_BASIS_WORDS, PN_CONTROL_PER_PATCH};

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

/// Twin of `pn_eval.wgsl`: per detail vertex `i` with owner `(t, l)`, the cubic PN point
/// `Σ_k basis[l][k] · control[t][k]` (k < 10) and the normalised quadratic normal
/// `Σ_k basis[l][10 + k] · control[t][10 + k]` (falling back to the patch's first corner
/// normal when it vanishes), written interleaved: `out[2i]` the position (`w = 1`),
/// `out[2i + 1]` the normal (`w = 0`). Isolated vertices (`t == u32::MAX`) are left
/// alone. Processes `owner.len()` vertices (the kernel's `arrayLength`), at most
/// `out.len() / 2`.
pub fn pn_eval(control: &[GpuVec4], owner: &[GpuOwner], basis: &[GpuVec4], out: &mut [GpuVec4]) {
    let n = owner.len().min(out.len() / 2);
    let weight = |l: usize, k: usize| basis[l * PN_BASIS_WORDS + k / 4][k % 4];
    for i in 0..n {
        let [t, l] = owner[i];
        if t == u32::MAX {
            continue;
        }
        let (base, l) = (t as usize * PN_CONTROL_PER_PATCH, l as usize);
        let mut p = [0.0f32; 3];
        for k in 0..10 {
            let (w, c) = (weight(l, k), control[base + k]);
            (0..3).for_each(|a| p[a] += w * c[a]);
        }
        let mut m = [0.0f32; 3];
        for k in 0..6 {
            let (w, c) = (weight(l, 10 + k), control[base + 10 + k]);
            (0..3).for_each(|a| m[a] += w * c[a]);
        }
        let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
        let c0 = control[base + 10];
        let nrm = if len > 1e-10 { [m[0] / len, m[1] / len, m[2] / len] } else { [c0[0], c0[1], c0[2]] };
        out[2 * i] = [p[0], p[1], p[2], 1.0];
        out[2 * i + 1] = [nrm[0], nrm[1], nrm[2], 0.0];
    }
}
