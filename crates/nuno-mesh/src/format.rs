//! Which mesh file format a path names, and reading either into a [`PolyMesh`].

use std::path::Path;

use crate::obj::{ObjReadOptions, ObjWriteOptions, read_obj, write_obj_file};
use crate::ply::{PlyFaces, PlyReadOptions, PlyWriteOptions, read_ply, write_ply_file};
use crate::{LengthUnit, MeshError, PolyMesh, Vec3};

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

/// Writes `mesh`'s faces at `positions` (one per vertex, metres), with `normals` if
/// given, as a `format` file in metres, creating parent folders: one frame of a moving
/// mesh, without copying it. OBJ keeps the mesh's UVs and groups.
pub fn write_mesh(
    path: &Path,
    mesh: &PolyMesh,
    positions: &[Vec3],
    normals: Option<&[Vec3]>,
    format: MeshFormat,
) -> Result<(), MeshError> {
    if positions.len() != mesh.positions.len() {
        let message = format!("{} positions for a mesh of {} vertices", positions.len(), mesh.positions.len());
        let source = std::io::Error::new(std::io::ErrorKind::InvalidInput, message);
        return Err(MeshError::Io { path: path.to_owned(), source });
    }
    match format {
        MeshFormat::Obj => {
            let opts = ObjWriteOptions { normals, positions: Some(positions), ..Default::default() };
            write_obj_file(path, mesh, opts)
        }
        MeshFormat::Ply => write_ply_file(
            path,
            positions,
            PlyFaces::Mesh(&mesh.faces),
            PlyWriteOptions { normals, ..Default::default() },
        ),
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

    #[test]
    fn a_frame_is_written_at_its_own_positions_in_either_format() {
        let mesh = crate::shapes::grid(2, 2, 0.2, 0.2, 0.0);
        let moved: Vec<Vec3> = mesh.positions.iter().map(|p| p + Vec3::new(0.0, 0.5, 0.0)).collect();
        let dir = std::env::temp_dir().join(format!("nuno-mesh-write-{}", std::process::id()));
        for format in [MeshFormat::Obj, MeshFormat::Ply] {
            let path = dir.join(format!("frame.{}", format.extension()));
            write_mesh(&path, &mesh, &moved, None, format).expect("writes");
            let back = read_mesh(&path, LengthUnit::Metre).expect("reads");
            assert_eq!((back.positions, back.faces), (moved.clone(), mesh.faces.clone()), "{format:?}");
            let e = write_mesh(&path, &mesh, &moved[1..], None, format).expect_err("one position short");
            assert!(e.to_string().contains("8 positions for a mesh of 9 vertices"), "{e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
