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
//!
//! # Example: a smooth surface over a coarse sheet, kept out of a ball
//!
//! The body is whatever answers [`BodyProbe`]; here a ball poking 1 cm up through the
//! middle of a sheet of 8 × 8 coarse quads.
//!
//! ```
//! use nuno_mesh::{Vec3, shapes};
//! use nuno_refine::{BodyProbe, Penetration, PenetrationParams, PnSurface, ProbeAnswer, ProbeHint, Tessellation};
//!
//! struct Ball {
//!     center: Vec3,
//!     radius_m: f32,
//! }
//!
//! impl BodyProbe for Ball {
//!     fn seed(&self, _coarse_vertex: u32) -> u32 {
//!         0 // no mesh to walk, so no hint to give
//!     }
//!     fn probe(&mut self, p: Vec3, _hint: &mut ProbeHint, _fresh: u32) -> ProbeAnswer {
//!         let d = p - self.center;
//!         ProbeAnswer { signed_distance: d.norm() - self.radius_m, normal: d.normalize() }
//!     }
//! }
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let sheet = shapes::grid(8, 8, 0.8, 0.8, 0.0);
//! // 6 segments per coarse edge: 36 detail triangles per coarse triangle.
//! let tess = Tessellation::new(&sheet, Default::default())?;
//! // Built once, never changed: upload it once.
//! let indices: &[[u32; 3]] = tess.indices();
//! assert_eq!(indices.len(), 8 * 8 * 2 * 36);
//!
//! // Each frame: coarse positions and normals in, smooth detail surface out.
//! let (mut normals, mut surface) = (Vec::new(), PnSurface::default());
//! tess.coarse_normals(&sheet.positions, &mut normals);
//! tess.evaluate(&sheet.positions, &normals, &mut surface)?;
//! assert_eq!(surface.positions.len(), tess.n_detail());
//!
//! // M8: the least height along each control direction that clears the ball.
//! let mut ball = Ball { center: Vec3::new(0.0, -0.2, 0.0), radius_m: 0.21 };
//! let coarse_distance: Vec<f32> =
//!     sheet.positions.iter().map(|p| (p - ball.center).norm() - ball.radius_m).collect();
//! let params = PenetrationParams::default();
//! let mut penetration = Penetration::new(&tess);
//! let stats = penetration.run(&tess, &surface, &coarse_distance, &mut ball, &params)?;
//! // Only patches with a corner on the ball were looked into (373 of 2,401 vertices);
//! // 57 were inside or too close, and rose (by up to 12 mm).
//! assert!(stats.vertices_tested < stats.vertices / 4);
//! assert!(stats.vertices_raised > 0 && stats.max_floor_m > 0.01);
//! for (d, &h) in penetration.floor().iter().enumerate() {
//!     let p = surface.positions[d] + h * surface.normals[d];
//!     assert!((p - ball.center).norm() >= ball.radius_m + params.margin_m - 1e-4, "vertex {d}");
//! }
//! # Ok(())
//! # }
//! ```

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
