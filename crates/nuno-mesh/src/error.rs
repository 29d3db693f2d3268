use std::path::PathBuf;

/// Everything that can be wrong with a mesh or a mesh file.
///
/// Each variant names the element at fault, so a user can find it in a modelling tool.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate {value:?}; fix or remove the vertex")]
    NonFiniteVertex {
        /// Index of the vertex.
        vertex: usize,
        /// Its coordinates as read.
        value: [f32; 3],
    },
    /// A vertex lies farther from the origin than [`crate::MAX_COORDINATE_M`].
    #[error(
        "vertex {vertex} at {value:?} m lies over {km} km from the origin; check the file's unit, or fix the vertex",
        km = crate::MAX_COORDINATE_M / 1000.0
    )]
    FarVertex {
        /// Index of the vertex.
        vertex: usize,
        /// Its coordinates (m).
        value: [f32; 3],
    },
    /// A vertex belongs to no face (a cloth has no mass there).
    #[error("vertex {vertex} belongs to no face; remove it")]
    UnusedVertex {
        /// Index of the vertex.
        vertex: usize,
    },
    /// A face refers to a vertex that does not exist.
    #[error("face {face} refers to vertex {vertex}, but the mesh has only {n_vertices} vertices")]
    IndexOutOfRange {
        /// Index of the face.
        face: usize,
        /// The bad vertex index.
        vertex: u32,
        /// How many vertices there are.
        n_vertices: usize,
    },
    /// A face repeats a vertex or has (near) zero area.
    #[error("face {face} is degenerate ({reason}); remove it or weld its vertices")]
    DegenerateFace {
        /// Index of the face.
        face: usize,
        /// What is degenerate about it.
        reason: &'static str,
    },
    /// More than two faces share an edge.
    #[error("edge ({a}, {b}) is shared by {n_faces} faces (faces {faces:?}); a cloth mesh must be 2-manifold")]
    NonManifoldEdge {
        /// First vertex of the edge.
        a: u32,
        /// Second vertex of the edge.
        b: u32,
        /// How many faces share it.
        n_faces: usize,
        /// Up to three of those faces.
        faces: Vec<u32>,
    },
    /// Two faces beside an edge traverse it in the same direction.
    #[error(
        "faces {face_a} and {face_b} both traverse edge ({a}, {b}) in the same direction; flip one so normals agree"
    )]
    InconsistentOrientation {
        /// First vertex of the edge.
        a: u32,
        /// Second vertex of the edge.
        b: u32,
        /// One face.
        face_a: u32,
        /// The other face.
        face_b: u32,
    },
    /// A mesh has no faces (or no vertices) where some are needed.
    #[error("the mesh is empty: {0}")]
    Empty(&'static str),
    /// A named group does not exist.
    #[error("no face group named {name:?}; groups are {available:?}")]
    NoSuchGroup {
        /// The requested group.
        name: String,
        /// The groups that exist.
        available: Vec<String>,
    },
    /// A syntax or content error in an OBJ file.
    #[error("{path}:{line}: {message}")]
    Obj {
        /// The file (or the name given to in-memory text).
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A syntax or content error in a PLY file.
    #[error("{path}: {element}: {message}")]
    Ply {
        /// The file (or the name given to in-memory bytes).
        path: PathBuf,
        /// Where: `header line 3`, `vertex 12`, `face 7`, `element face`.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// A mesh file whose extension names no format nuno reads or writes.
    #[error("{path}: unknown mesh format; use a .obj or .ply file")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// An I/O error reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}
