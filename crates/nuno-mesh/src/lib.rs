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
//! element (vertex, face or edge index), the OBJ reader names the file and line, and
//! the PLY reader ([`ply`], the binary format for frame sequences) the file and the
//! header line or element.
//!
//! **This crate knows nothing of time, bodies or cloth**: it is geometry and topology
//! only, so every other nuno crate can depend on it and on nothing sideways.
//!
//! # Example: a garment in, a coarse cage out
//!
//! Garments come at a few thousand vertices; the method simulates a few hundred.
//! [`cage::build_cage`] decimates to a target count, keeping boundary loops (hems,
//! cuffs, waist) and the mapping back to every garment vertex.
//!
//! ```
//! use nuno_mesh::cage::{CageParams, build_cage};
//! use nuno_mesh::obj::{ObjReadOptions, parse_obj};
//! use nuno_mesh::{LengthUnit, shapes};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // A tube of 48 × 24 quads (a sleeve, 1,200 vertices), decimated to about 120.
//! let sleeve = shapes::tube(48, 24, 0.06, 0.5);
//! let area: f32 = (0..sleeve.n_faces()).map(|f| sleeve.face_area(f)).sum();
//! let cage = build_cage(&sleeve, &CageParams { target_vertices: 120, ..CageParams::for_area(area) })?;
//! let n = cage.mesh.n_vertices() as f32;
//! assert!((n - 120.0).abs() <= 12.0, "{n} vertices");
//! // Every garment vertex knows the cage face it rides on (for carrying detail along).
//! assert_eq!(cage.face_of_vertex.len(), sleeve.n_vertices());
//!
//! // OBJ in, with units converted at the boundary (MakeHuman's files are decimetres);
//! // a bad file is an error naming the file and line, never a panic.
//! let opts = ObjReadOptions { unit: LengthUnit::Decimetre };
//! let (quad, _) = parse_obj("v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 2 3 4\n", "quad.obj".as_ref(), opts)?;
//! assert_eq!(quad.positions[1].x, 0.1);
//! let err = parse_obj("v 0 0 0\nf 1 2 3\n", "broken.obj".as_ref(), opts).unwrap_err();
//! assert!(err.to_string().contains("broken.obj:2"), "{err}");
//! # Ok(())
//! # }
//! ```

pub mod cage;
mod error;
mod format;
pub mod geometry;
mod mesh;
pub mod obj;
pub mod ply;
pub mod shapes;
mod topology;
mod units;

pub use error::MeshError;
pub use format::{MeshFormat, read_mesh, write_mesh};
pub use mesh::{Face, PolyMesh, vertex_normals_into};
pub use topology::{Adjacency, NO_FACE, Topology};
pub use units::LengthUnit;

/// The farthest a mesh vertex may lie from the origin along any axis (m): 10 km. A
/// body or garment beyond it is a wrong unit or a corrupt file (a coordinate of 1e30
/// read as valid blew the cloth up with no word about the file), and in f32 a vertex
/// there is already a millimetre coarse.
pub const MAX_COORDINATE_M: f32 = 1.0e4;

/// A file's vertex coordinates `c`, in a unit of `scale` metres, as a reader takes them:
/// finite and within [`MAX_COORDINATE_M`]; otherwise what is wrong, for the reader's
/// error (which names the line or the vertex).
pub(crate) fn check_file_vertex(c: [f32; 3], scale: f32) -> Result<(), String> {
    if !c.iter().all(|x| x.is_finite()) {
        return Err(format!("non-finite vertex coordinate {c:?}"));
    }
    if c.iter().any(|x| (x * scale).abs() > MAX_COORDINATE_M) {
        return Err(format!("vertex coordinate {c:?} lies over {} km from the origin", MAX_COORDINATE_M / 1000.0));
    }
    Ok(())
}

/// The 3-vector used throughout nuno (metres for positions).
pub type Vec3 = nalgebra::Vector3<f32>;
/// The 2-vector used for texture coordinates.
pub type Vec2 = nalgebra::Vector2<f32>;
