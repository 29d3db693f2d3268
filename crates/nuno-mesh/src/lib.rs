//! Polygon meshes for nuno: the one data type every stage shares.
//!
//! The paper's garments are mostly quads (its dress: 267 quads and 63 triangles), and
//! the coarse dynamics put shear springs on quad diagonals, so a mesh here keeps quads
//! as quads instead of triangulating on load. A [`PolyMesh`] is plain data (positions,
//! faces, optional UVs and groups); a [`Topology`] is derived from it once (edges, the
//! faces beside each edge, vertex neighbours, boundary loops) and is what the other
//! crates walk.
//!
//! Everything inside nuno is **metres, Y-up**. Units are converted at the edge, when a
//! file is read or written ([`LengthUnit`]); MakeHuman's OBJ files are decimetres.
//!
//! Bad input never panics: [`PolyMesh::validate`] and [`Topology::new`] name the bad
//! element (vertex, face or edge index), and the OBJ reader names the file and line.
//!
//! **This crate knows nothing of time, bodies or cloth**: it is geometry and topology
//! only, so every other nuno crate can depend on it and on nothing sideways.

pub mod cage;
mod error;
pub mod geometry;
mod mesh;
pub mod obj;
pub mod shapes;
mod topology;
mod units;

pub use error::MeshError;
pub use mesh::{Face, PolyMesh, vertex_normals_into};
pub use topology::{Adjacency, NO_FACE, Topology};
pub use units::LengthUnit;

/// The 3-vector used throughout nuno (metres for positions).
pub type Vec3 = nalgebra::Vector3<f32>;
/// The 2-vector used for texture coordinates.
pub type Vec2 = nalgebra::Vector2<f32>;
