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
//! Neither is right where skinning presses two body parts into each other (the arm
//! and the torso at the armpit): a point inside one part can have the other part's
//! hidden skin nearest, facing it, and read outside (the exact oracle too).
//! [`HiddenSkin`] finds such skin per frame and [`union_answer`] measures a point on it
//! against the part that covers it, the body taken as the union of its parts.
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
//!
//! # Example: points against a moving surface, with this crate alone
//!
//! Any closed triangle mesh whose vertices move (a skinned body, here a ball sliding
//! along x through a ring of points) serves; the cache asks the oracle only on its
//! first update.
//!
//! ```
//! use nuno_mesh::{Vec3, shapes};
//! use nuno_proximity::{BodySurface, BodyView, CacheParams, NearestCache, Oracle};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let ball = shapes::uv_sphere(Vec3::zeros(), 0.2, 48, 24);
//! let surface = BodySurface::new(&ball)?;
//! let mut oracle = Oracle::new(&surface, &ball.positions)?;
//! // A ring of points around the ball, some 1 cm outside, some 1 cm inside.
//! let points: Vec<Vec3> = (0..60)
//!     .map(|k| {
//!         let a = k as f32 * std::f32::consts::TAU / 60.0;
//!         let r = if k % 2 == 0 { 0.21 } else { 0.19 };
//!         Vec3::new(r * a.cos(), 0.05, r * a.sin())
//!     })
//!     .collect();
//! let mut cache = NearestCache::new(points.len(), CacheParams::default());
//! for frame in 0..30 {
//!     // This frame's vertex positions: the ball moves 2 mm a frame.
//!     let shift = Vec3::new(0.002 * frame as f32, 0.0, 0.0);
//!     let moved: Vec<Vec3> = ball.positions.iter().map(|p| p + shift).collect();
//!     let view = BodyView::still(&moved);
//!     // Once per frame: walk every point's nearest vertex from last frame's.
//!     cache.update(&surface, &view, &points, &mut oracle, frame);
//!     cache.refresh(&surface, &view, &points);
//!     // Checked here against the exact answer (a BVH refitted to the frame).
//!     oracle.refit(&moved);
//!     for (i, &p) in points.iter().enumerate() {
//!         // Per point (per substep in a simulation): closest point, side, normal.
//!         let c = cache.track(&surface, &view, i, p);
//!         let exact = oracle.query(p);
//!         assert_eq!(c.inside, exact.inside, "frame {frame} point {i}");
//!         // (Distances, not closest points: on a meridian two facets tie.)
//!         assert!((c.signed_distance.abs() - exact.distance).abs() < 1e-5, "frame {frame} point {i}");
//!         // A point inside is pushed out along `c.normal` by `-c.signed_distance`.
//!         assert_eq!(c.signed_distance < 0.0, c.inside);
//!     }
//! }
//! // Seeded once each by the oracle on the first update; after that only walks.
//! assert_eq!(cache.stats().reseeds, points.len() as u64);
//! # Ok(())
//! # }
//! ```

mod anchor;
mod cache;
mod grid;
mod hidden;
mod motion;
mod oracle;
mod surface;

pub use anchor::{Anchor, FollowPolicy};
pub use cache::{
    CacheParams, CacheStats, Contact, FACING_COS, InsideTest, NearestCache, TRACKED_WALK_STEPS, classify_nearer,
    locate, locate_tracked, or_nearer_around, triangle_normals, walk_from,
};
pub use grid::{OTHER_PART_APART_M, VertexGrid};
pub use hidden::{
    HIDDEN_DEPTH_M, HIDDEN_FOLD_RATIO, HIDDEN_REACH_M, HiddenSkin, PartLabels, union_answer, winding_number,
};
pub use motion::{BodyMotion, PART_REACH_M};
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
    /// A setting out of its range.
    #[error("cache parameter {name} = {value} must be {expected}")]
    Parameter {
        /// The field of [`CacheParams`].
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range it must be in.
        expected: &'static str,
    },
}
