//! CPU twins of the WGSL kernels: same inputs, same outputs, the oracle for GPU tests.

use crate::layout::{DisplaceParams, DrawParams, GpuOwner, GpuVec4, PN_BASIS_WORDS, PN_CONTROL_PER_PATCH, ShadeParams};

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

/// One mesh for `draw.wgsl` and its twin [`draw`]: its view and colour, and per vertex
/// its position and shading normal (`w` unused), drawn as `triangles`.
#[derive(Clone, Copy, Debug)]
pub struct DrawMesh<'a> {
    /// The view, the light and the colour.
    pub params: DrawParams,
    /// Per vertex: the position (`w` unused; eq. 2's output carries the height there).
    pub positions: &'a [GpuVec4],
    /// Per vertex: the shading normal (`w` unused).
    pub normals: &'a [GpuVec4],
    /// Corner indices.
    pub triangles: &'a [[u32; 3]],
}

/// An image as [`draw`] leaves it: RGBA8 rows from the top, the depth per pixel (1 where
/// nothing was drawn), and per pixel how far inside its triangle the drawn point lies
/// (px; where it is under a pixel, a rasteriser's fill rule may give the pixel to the
/// neighbouring triangle instead: GPU tests compare the pixels farther in).
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// RGBA8, row after row from the top.
    pub rgba: Vec<[u8; 4]>,
    /// Depth per pixel, 0 nearest.
    pub depth: Vec<f32>,
    /// Distance of the drawn point inside its triangle (px); `-1` where nothing was
    /// drawn.
    pub inside_px: Vec<f32>,
}

impl Image {
    /// A `width` × `height` image of `background`.
    pub fn new(width: u32, height: u32, background: [u8; 4]) -> Image {
        let n = width as usize * height as usize;
        Image { width, height, rgba: vec![background; n], depth: vec![1.0; n], inside_px: vec![-1.0; n] }
    }
}

/// The lit colour of `draw.wgsl`'s fragment stage for an interpolated normal `n`:
/// `colour · (ambient + diffuse · |n̂ · light|)` clamped to [0, 1] (ambient + diffuse
/// where `n` vanishes), as RGBA8 (rounded, opaque).
pub fn draw_fragment(params: &DrawParams, n: [f32; 3]) -> [u8; 4] {
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let [ambient, diffuse] = [params.shading[0], params.shading[1]];
    let shade = if len > 1e-12 {
        let l = params.light;
        ambient + diffuse * ((n[0] * l[0] + n[1] * l[1] + n[2] * l[2]) / len).abs()
    } else {
        ambient + diffuse
    };
    let c = |k: usize| ((params.colour[k] * shade).clamp(0.0, 1.0) * 255.0).round() as u8;
    [c(0), c(1), c(2), 255]
}

/// Twin of `draw.wgsl`: each mesh's triangles rasterised into `image` at pixel centres
/// (orthographic: `(x, y, z)_ndc = rows · (p, 1)`, the image's x from −1 to 1 across,
/// y from 1 at the top row to −1 at the bottom), the nearer depth winning (depths
/// outside [0, 1] clipped), each pixel lit by [`draw_fragment`] with the normals
/// interpolated barycentrically. A pixel centre on an edge counts as inside (a GPU
/// gives it to one of the two triangles by its fill rule; see [`Image::inside_px`]).
/// Triangles with a corner out of range, or of no area on screen, are skipped.
pub fn draw(meshes: &[DrawMesh<'_>], image: &mut Image) {
    let (w, h) = (image.width as f32, image.height as f32);
    for mesh in meshes {
        let p = &mesh.params;
        let to_px = |q: GpuVec4| {
            let dot = |r: [f32; 4]| r[0] * q[0] + r[1] * q[1] + r[2] * q[2] + r[3];
            [(dot(p.row_x) + 1.0) * 0.5 * w, (1.0 - dot(p.row_y)) * 0.5 * h, dot(p.row_z)]
        };
        for tri in mesh.triangles {
            let corner = |of: &[GpuVec4], k: usize| of.get(tri[k] as usize).copied();
            let (Some(c0), Some(c1), Some(c2)) =
                (corner(mesh.positions, 0), corner(mesh.positions, 1), corner(mesh.positions, 2))
            else {
                continue;
            };
            let (Some(n0), Some(n1), Some(n2)) =
                (corner(mesh.normals, 0), corner(mesh.normals, 1), corner(mesh.normals, 2))
            else {
                continue;
            };
            let (corners, normals) = ([c0, c1, c2], [n0, n1, n2]);
            let q = [to_px(corners[0]), to_px(corners[1]), to_px(corners[2])];
            let area = (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]);
            if !(area.abs() > 1e-12) {
                continue;
            }
            // Each edge's length on screen, for the distance inside it.
            let edge = |a: usize, b: usize| ((q[b][0] - q[a][0]).powi(2) + (q[b][1] - q[a][1]).powi(2)).sqrt();
            let lengths = [edge(1, 2), edge(2, 0), edge(0, 1)];
            let lo = |k: usize| q.iter().map(|c| c[k]).fold(f32::INFINITY, f32::min);
            let hi = |k: usize| q.iter().map(|c| c[k]).fold(f32::NEG_INFINITY, f32::max);
            let (x0, x1) = ((lo(0) - 0.5).floor().max(0.0) as i64, (hi(0) - 0.5).ceil().min(w - 1.0) as i64);
            let (y0, y1) = ((lo(1) - 0.5).floor().max(0.0) as i64, (hi(1) - 0.5).ceil().min(h - 1.0) as i64);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let (fx, fy) = (x as f32 + 0.5, y as f32 + 0.5);
                    let b0 = ((q[1][0] - fx) * (q[2][1] - fy) - (q[2][0] - fx) * (q[1][1] - fy)) / area;
                    let b1 = ((q[2][0] - fx) * (q[0][1] - fy) - (q[0][0] - fx) * (q[2][1] - fy)) / area;
                    let b2 = 1.0 - b0 - b1;
                    if b0 < 0.0 || b1 < 0.0 || b2 < 0.0 {
                        continue;
                    }
                    let z = b0 * q[0][2] + b1 * q[1][2] + b2 * q[2][2];
                    let k = y as usize * image.width as usize + x as usize;
                    if !(0.0..=1.0).contains(&z) || z >= image.depth[k] {
                        continue;
                    }
                    // Barycentric b_i over its opposite edge: the distance to that edge
                    // is b_i · 2·area / |edge|.
                    let inside = [b0, b1, b2]
                        .iter()
                        .zip(lengths)
                        .map(|(b, l)| b * area.abs() / l.max(1e-12))
                        .fold(f32::INFINITY, f32::min);
                    let n = [0, 1, 2].map(|a| b0 * normals[0][a] + b1 * normals[1][a] + b2 * normals[2][a]);
                    image.depth[k] = z;
                    image.inside_px[k] = inside;
                    image.rgba[k] = draw_fragment(p, n);
                }
            }
        }
    }
}
