//! The WGSL kernels of nuno, as `&'static str`, and the `#[repr(C)]` structs they share
//! with Rust.
//!
//! After vello's `vello_shaders`: shaders live in their own small crate with no wgpu
//! dependency, so they can be read, validated and published on their own. Every kernel
//! has a **CPU twin** in [`cpu`] with the same inputs (the same [`layout`] structs and
//! buffer contents); GPU output is tested against the twin, not against stored numbers.
//!
//! Two checks run on the CPU in this crate's tests: every `.wgsl` file under `wgsl/`
//! parses and validates with naga, and every uniform/storage struct in WGSL has the same
//! member offsets and size as its Rust twin (vello keeps these in sync by comment only).

pub mod cpu;
pub mod layout;
pub mod view;

/// One WGSL kernel: its source and entry point.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    /// Short name, the file's stem.
    pub name: &'static str,
    /// WGSL source text.
    pub source: &'static str,
    /// Name of the `@compute` entry point.
    pub entry_point: &'static str,
}

/// Eq. 2: displace smooth-surface positions along control directions by heights.
pub const DISPLACE: Kernel =
    Kernel { name: "displace", source: include_str!("../wgsl/displace.wgsl"), entry_point: "main" };

/// M7: the PN-triangle surface at every detail vertex from per-patch control points.
pub const PN_EVAL: Kernel =
    Kernel { name: "pn_eval", source: include_str!("../wgsl/pn_eval.wgsl"), entry_point: "main" };

/// M13: shading normals, the displaced mesh's normal blended with the PN normal.
pub const SHADE: Kernel = Kernel { name: "shade", source: include_str!("../wgsl/shade.wgsl"), entry_point: "main" };

/// Every kernel of the crate.
pub const ALL: &[Kernel] = &[DISPLACE, PN_EVAL, SHADE];

/// One WGSL render shader: its source and its vertex and fragment entry points.
#[derive(Clone, Copy, Debug)]
pub struct RenderShader {
    /// Short name, the file's stem.
    pub name: &'static str,
    /// WGSL source text.
    pub source: &'static str,
    /// Name of the `@vertex` entry point.
    pub vertex_entry: &'static str,
    /// Name of the `@fragment` entry point.
    pub fragment_entry: &'static str,
}

/// The detail surface drawn: eq. 2's displaced positions placed by an orthographic
/// view, lit per pixel with the interpolated M13 shading normals.
pub const DRAW: RenderShader = RenderShader {
    name: "draw",
    source: include_str!("../wgsl/draw.wgsl"),
    vertex_entry: "vs_main",
    fragment_entry: "fs_main",
};

/// Every render shader of the crate.
pub const RENDER: &[RenderShader] = &[DRAW];

/// The workgroup size every 1-D kernel here declares.
pub const WORKGROUP_SIZE: u32 = 64;
