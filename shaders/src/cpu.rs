//! CPU twins of the WGSL kernels: same inputs, same outputs, the oracle for GPU tests.

use crate::layout::{DisplaceParams, GpuOwner, GpuVec4, PN_BASIS_WORDS, PN_CONTROL_PER_PATCH, ShadeParams};

/// Twin of `displace.wgsl`: per vertex `i`, with the smooth surface interleaved
/// (`smooth[2i]` the position, `smooth[2i + 1]` the direction `n`),
/// `out[2i] = (p + h·n, h)` and `out[2i + 1] = (n, 0)`.
///
/// Processes `min(params.n_vertices, len)` vertices, like the kernel's bounds check.
pub fn displace(params: &DisplaceParams, smooth: &[GpuVec4], heights: &[f32], out: &mut [GpuVec4]) {
    let n = (params.n_vertices as usize).min(smooth.len() / 2).min(heights.len()).min(out.len() / 2);
    for i in 0..n {
        let (p, d, h) = (smooth[2 * i], smooth[2 * i + 1], heights[i]);
        out[2 * i] = [p[0] + h * d[0], p[1] + h * d[1], p[2] + h * d[2], h];
        out[2 * i + 1] = [d[0], d[1], d[2], 0.0];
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

/// Twin of `shade.wgsl`: per detail vertex `i`, `m = Σ (b − a) × (c − a)` over its fan's
/// triangles (`fans`: `n + 1` offsets, then three corners per fan triangle), the
/// displaced normal `m / |m|` (the PN normal where `m` vanishes) blended with the PN
/// normal by `α = min(h / h_normal, 1)` and normalised (the PN normal where the blend
/// vanishes), `w = 0`. `surface` holds two words per vertex: position with the height
/// in `w`, then the PN normal.
///
/// Processes `params.n_vertices` vertices, at most what `surface`, `fans` and `out`
/// hold; a corner beyond the surface counts as the origin, where the kernel would read
/// out of bounds (WGSL clamps; nothing here builds such a fan).
pub fn shade(params: &ShadeParams, surface: &[GpuVec4], fans: &[u32], out: &mut [GpuVec4]) {
    let n = (params.n_vertices as usize).min(surface.len() / 2).min(out.len()).min(fans.len().saturating_sub(1));
    let corners = params.n_vertices as usize + 1;
    let position = |v: u32| surface.get(2 * v as usize).map_or([0.0; 3], |p| [p[0], p[1], p[2]]);
    let sub = |a: [f32; 3], b: [f32; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross =
        |a: [f32; 3], b: [f32; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let unit = |v: [f32; 3], fallback: [f32; 3]| {
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if len > 1e-20 { [v[0] / len, v[1] / len, v[2] / len] } else { fallback }
    };
    for i in 0..n {
        let h = surface[2 * i][3];
        let pn = [surface[2 * i + 1][0], surface[2 * i + 1][1], surface[2 * i + 1][2]];
        let mut m = [0.0f32; 3];
        for k in fans[i] as usize..fans[i + 1] as usize {
            let at = |c: usize| fans.get(corners + 3 * k + c).map_or([0.0; 3], |&v| position(v));
            let (a, b, c) = (at(0), at(1), at(2));
            let t = cross(sub(b, a), sub(c, a));
            m = [m[0] + t[0], m[1] + t[1], m[2] + t[2]];
        }
        let deform = unit(m, pn);
        let alpha = (h / params.h_normal_m).min(1.0);
        let blend = [0, 1, 2].map(|a| alpha * deform[a] + (1.0 - alpha) * pn[a]);
        let nrm = unit(blend, pn);
        out[i] = [nrm[0], nrm[1], nrm[2], 0.0];
    }
}
