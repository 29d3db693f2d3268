//! Surface refinement (method.md M7, M8): the visible cloth surface built geometrically
//! over the coarse simulated mesh.
//!
//! # PN triangles (M7)
//! [`Tessellation`] splits every coarse quad into two triangles (along its shorter rest
//! diagonal, see [`QuadSplit`]) and every coarse triangle into `n²` sub-triangles (`n`
//! segments per edge, default 6 as in the paper). Vertices on a coarse edge are shared
//! by the two patches beside it, so the detail mesh is **watertight**; its index buffer
//! and the barycentric/Bernstein tables are built once. Each frame
//! [`Tessellation::evaluate`] turns coarse positions and normals into the cubic
//! PN-triangle surface (Vlachos et al. 2001) and its quadratic normal field: the base
//! points `P_smoothed` and control directions `n_i` of eq. 2. Each detail vertex is
//! evaluated once, from one owning patch; PN edge curves depend only on the edge's two
//! end points and normals, so both neighbours agree on them anyway. [`pn_quad_control`]
//! builds the bicubic PN-quad alternative, kept for the side-by-side comparison that
//! decided the split (docs/surface.md).
//!
//! # Detail penetration avoidance (M8)
//! [`Penetration::run`] computes, per detail vertex, the smallest height `h_floor ≥ 0`
//! along `n_i` that puts it outside the body. It skips coarse triangles none of whose
//! corners touch the body and, inside touching ones, descends the tessellation
//! hierarchy (strides `n`, `n/p`, …, 1), testing a finer vertex only where a coarser
//! cell corner touches. The body is reached through the [`BodyProbe`] trait.
//!
//! **This crate knows nothing of springs, skeletons or wrinkles**: it maps coarse
//! positions and normals to a detail surface and asks a probe about the body.

mod penetration;
mod pn;
mod tess;

pub use penetration::{
    BodyProbe, Clearance, ClearanceStats, Penetration, PenetrationParams, PenetrationStats, ProbeAnswer, ProbeHint,
};
pub use pn::{PnSurface, pn_patch_point, pn_quad_control, pn_quad_point};
pub use tess::{QuadSplit, Tessellation, TessellationParams};

pub use nuno_mesh::Vec3;

/// Errors of the refinement stage.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RefineError {
    /// A parameter is outside its range.
    #[error("parameter {name} = {value}: expected {expected}")]
    Parameter {
        /// Which parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it should be.
        expected: &'static str,
    },
    /// The coarse mesh cannot be tessellated.
    #[error(transparent)]
    Mesh(#[from] nuno_mesh::MeshError),
    /// Input buffers do not match the tessellation.
    #[error("{what}: {got} entries, the tessellation needs {expected}")]
    Length {
        /// Which buffer.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The length needed.
        expected: usize,
    },
    /// A coarse input value is not finite.
    #[error("{what}[{index}] is not finite")]
    NotFinite {
        /// Which buffer.
        what: &'static str,
        /// The first bad element.
        index: usize,
    },
}

impl RefineError {
    /// `Ok` when buffer `what` has the `expected` length, else [`RefineError::Length`].
    pub fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), RefineError> {
        if got == expected { Ok(()) } else { Err(RefineError::Length { what, got, expected }) }
    }
}
