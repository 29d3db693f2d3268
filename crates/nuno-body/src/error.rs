use std::path::PathBuf;

/// Errors of bodies, skeletons, motion files and retargeting.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BodyError {
    /// A BVH syntax or content error.
    #[error("{path}:{line}: {message}")]
    Bvh {
        /// The file.
        path: PathBuf,
        /// 1-based line (0 when not about one line).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A glTF file is unreadable or lacks what a skinned body needs.
    #[error("{path}: {message}")]
    Gltf {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the element (mesh, skin, accessor, node).
        message: String,
    },
    /// A MakeHuman/MPFB file is unreadable or inconsistent.
    #[error("{path}: {message}")]
    Mpfb {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the bone, vertex or line.
        message: String,
    },
    /// A compact body file is corrupt.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the byte offset where known.
        message: String,
    },
    /// A skeleton is inconsistent.
    #[error("skeleton: {0}")]
    Skeleton(String),
    /// Skin weights or bindings are inconsistent.
    #[error("skin: {0}")]
    Skin(String),
    /// A clip cannot be mapped onto a rig.
    #[error("retarget: {0}")]
    Retarget(String),
    /// The body mesh is invalid.
    #[error("body mesh: {0}")]
    Mesh(#[from] nuno_mesh::MeshError),
    /// An I/O error.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}
