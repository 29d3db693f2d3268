//! Which mesh file format a path names, and reading either into a [`PolyMesh`].

use std::path::Path;

use crate::obj::{ObjReadOptions, read_obj};
use crate::ply::{PlyReadOptions, read_ply};
use crate::{LengthUnit, MeshError, PolyMesh};

/// A mesh file format nuno reads and writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ text ([`crate::obj`]): keeps UV coordinates and face groups.
    #[default]
    Obj,
    /// Binary PLY ([`crate::ply`]): positions, normals and faces only; for frame
    /// sequences (a try-on's frames: 0.38 of the bytes, written 4–5× faster).
    Ply,
}

impl MeshFormat {
    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            MeshFormat::Obj => "obj",
            MeshFormat::Ply => "ply",
        }
    }

    /// Parses `obj` or `ply`.
    pub fn parse(s: &str) -> Option<MeshFormat> {
        match s {
            "obj" => Some(MeshFormat::Obj),
            "ply" => Some(MeshFormat::Ply),
            _ => None,
        }
    }

    /// The format `path`'s extension names (`.obj` or `.ply`, any case).
    pub fn of_path(path: &Path) -> Option<MeshFormat> {
        MeshFormat::parse(&path.extension()?.to_str()?.to_ascii_lowercase())
    }
}

/// Reads an OBJ or PLY file (by its extension) into a mesh, its coordinates in `unit`
/// converted to metres; an unknown extension is [`MeshError::UnknownFormat`].
pub fn read_mesh(path: &Path, unit: LengthUnit) -> Result<PolyMesh, MeshError> {
    match MeshFormat::of_path(path) {
        Some(MeshFormat::Obj) => Ok(read_obj(path, ObjReadOptions { unit })?.0),
        Some(MeshFormat::Ply) => Ok(read_ply(path, PlyReadOptions { unit })?.0),
        None => Err(MeshError::UnknownFormat { path: path.to_owned() }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_come_from_extensions() {
        assert_eq!(MeshFormat::of_path(Path::new("a/b.PLY")), Some(MeshFormat::Ply));
        assert_eq!(MeshFormat::of_path(Path::new("skirt.obj")), Some(MeshFormat::Obj));
        assert_eq!(MeshFormat::of_path(Path::new("skirt.stl")), None);
        let e = read_mesh(Path::new("skirt.stl"), LengthUnit::Metre).expect_err("fails");
        assert!(e.to_string().contains("skirt.stl: unknown mesh format"), "{e}");
    }
}
