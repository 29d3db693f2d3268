//! Body proximity (method.md M5, M6): for every coarse particle, the body vertex nearest
//! to it, kept up to date cheaply as the body moves, and what follows from it.
//!
//! # The cache (M5)
//! [`NearestCache`] keeps one body vertex per query point. Each update starts from the
//! previous one and walks downhill over the body's vertex graph (after Igarashi et al.)
//! on the *current* skinned body: no bounding-volume hierarchy is rebuilt per frame. A
//! walk that ends far from its point after a jump (the first frame, a teleport, a
//! looped clip) is re-seeded by an exact query ([`Oracle`], parry3d), and counted.
//! Once per frame a hashed grid of the body's vertices ([`VertexGrid`], a counting
//! sort) gives the points near the body their exact nearest vertex, where a walk is
//! stuck on the wrong body part; the substeps in between only walk.
//!
//! # Inside or outside
//! The paper's test ([`InsideTest::BehindAllFaces`]): a point is inside when it lies
//! behind every face incident to its nearest vertex. It can misclassify where the
//! surface is concave (armpits, crotch, between the legs). [`InsideTest::PseudoNormal`]
//! finds the closest point on the faces around the nearest vertex and tests the side
//! with the angle-weighted pseudo-normal of the feature it lies on (Bærentzen & Aanæs
//! 2005), exact when that closest point is the true one. The tests measure both against
//! the oracle on real poses.
//!
//! # Following the body (M6)
//! [`Anchor`] records a point relative to a body triangle (barycentric coordinates of
//! its closest point plus the offset in the triangle's frame) and re-places it on the
//! next pose; [`FollowPolicy`] says how much each particle follows.
//!
//! The body is seen through a [`BodyView`]: this frame's and last frame's vertex
//! positions and a blend between them, so substeps see the body move continuously.
//!
//! **This crate knows nothing of cloth or skeletons**: it answers geometric questions
//! about points and a deforming triangle surface with fixed topology. parry3d types
//! stay inside it (converted at the boundary in `oracle.rs`).

mod anchor;
mod cache;
mod grid;
mod oracle;
mod surface;

pub use anchor::{Anchor, FollowPolicy};
pub use cache::{
    CacheParams, CacheStats, Contact, InsideTest, NearestCache, TRACKED_WALK_STEPS, classify_nearer, locate,
    locate_tracked, triangle_normals, walk_from,
};
pub use grid::VertexGrid;
pub use nuno_mesh::geometry::{ClosestPoint, Feature, closest_point_on_triangle};
pub use oracle::{Oracle, OracleAnswer};
pub use surface::{BodySurface, BodyView};

pub use nuno_mesh::Vec3;

/// Errors of the proximity stage.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProximityError {
    /// The body mesh cannot serve as a collision surface.
    #[error("body surface: {0}")]
    Surface(String),
    /// The body mesh topology is invalid.
    #[error(transparent)]
    Mesh(#[from] nuno_mesh::MeshError),
}
