//! `#[repr(C)]` structs shared by WGSL kernels and their CPU twins.
//!
//! Rules: only `u32`, `i32`, `f32` and arrays of them; padding is explicit and each
//! `_pad` field says which WGSL rule forces it. A test checks every struct against the
//! offsets naga computes from the WGSL.

use bytemuck::{Pod, Zeroable};

/// Uniform parameters of `displace.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DisplaceParams {
    /// Number of detail vertices to process.
    pub n_vertices: u32,
    /// Uniform-buffer structs are rounded up to a 16-byte multiple.
    pub _pad0: u32,
    /// See `_pad0`.
    pub _pad1: u32,
    /// See `_pad0`.
    pub _pad2: u32,
}

/// Uniform parameters of `shade.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ShadeParams {
    /// Number of detail vertices to process.
    pub n_vertices: u32,
    /// Height at which the displaced mesh's normal takes over entirely (m);
    /// `nuno_wrinkle::WrinkleParams::h_normal_m`.
    pub h_normal_m: f32,
    /// Uniform-buffer structs are rounded up to a 16-byte multiple.
    pub _pad0: u32,
    /// See `_pad0`.
    pub _pad1: u32,
}

/// Uniform parameters of `draw.wgsl`: an orthographic view and Lambert lighting.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DrawParams {
    /// World to normalised device coordinates, row by row: `x_ndc = row_x · (p, 1)`,
    /// across the image from −1 (left) to 1 (right).
    pub row_x: [f32; 4],
    /// `y_ndc`: from −1 (bottom) to 1 (top).
    pub row_y: [f32; 4],
    /// The depth, from 0 (nearest) to 1; outside that range a point is clipped.
    pub row_z: [f32; 4],
    /// Unit direction towards the light (`w` unused).
    pub light: [f32; 4],
    /// The surface's colour, 0 to 1 per channel (`a` unused).
    pub colour: [f32; 4],
    /// `x`: the ambient share, `y`: the diffuse share of the lighting (`z`, `w` unused).
    pub shading: [f32; 4],
}

/// Per detail vertex in `pn_eval.wgsl`: (owning patch, grid point); `u32::MAX` as the
/// patch marks an isolated coarse vertex.
pub type GpuOwner = [u32; 2];

/// Control points per patch in `pn_eval.wgsl`: 10 positions, then 6 normal coefficients.
pub const PN_CONTROL_PER_PATCH: usize = 16;

/// `vec4` words of Bernstein weights per grid point in `pn_eval.wgsl` (10 cubic + 6
/// quadratic weights).
pub const PN_BASIS_WORDS: usize = 4;

/// A `vec4<f32>` element of a storage array (a 3-vector plus an unused `w`, because
/// `array<vec3<f32>>` has a 16-byte stride in WGSL anyway).
pub type GpuVec4 = [f32; 4];
