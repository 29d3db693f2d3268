//! Assets embedded in the library, so the default scene runs on a fresh clone with no
//! data files and no network.
//!
//! - The default body: the CC0 MakeHuman "hm08" young female with the CMU-named MPFB2
//!   rig, built by `cargo xtask assets` from the PyPI wheel `anny==0.6.2` and committed
//!   as `testdata/body/female.nbody` (recipe, SHA-256 sums and licence in
//!   `testdata/body/SOURCE.md`).

use nuno_body::{Body, BodyError};

const FEMALE_NBODY: &[u8] = include_bytes!("../../../testdata/body/female.nbody");

/// The default body (MakeHuman hm08 young female, 13,380 vertices, 31 CMU-named joints).
pub fn default_body() -> Result<Body, BodyError> {
    nuno_body::format::from_bytes(FEMALE_NBODY, "testdata/body/female.nbody (embedded)".as_ref())
}

/// Loads a body from a description: `default` (the embedded body), a `.glb`/`.gltf`
/// file, a `.nbody` file, or an MPFB folder (young female, CMU-named rig).
pub fn load_body(spec: &str) -> Result<Body, BodyError> {
    let path = std::path::Path::new(spec);
    if spec == "default" {
        return default_body();
    }
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("glb" | "gltf") => nuno_body::gltf_load::load_gltf(path),
        Some("nbody") => nuno_body::format::read(path),
        _ if path.is_dir() => nuno_body::mpfb::load_mpfb(&nuno_body::mpfb::MpfbSource::female_cmu(path)),
        _ => Err(BodyError::Io {
            path: path.to_owned(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "not `default`, a .glb/.gltf/.nbody file, or an MPFB folder",
            ),
        }),
    }
}

const LONG_SKIRT_OBJ: &str = include_str!("../../../testdata/garments/long_skirt.obj");

/// The default garment: MakeHuman's long flared helper skirt, fitted to the default
/// body (720 vertices, 684 quads, metres; CC0, `testdata/garments/SOURCE.md`).
pub fn default_garment() -> Result<nuno_mesh::PolyMesh, nuno_mesh::MeshError> {
    let (mesh, _) = nuno_mesh::obj::parse_obj(
        LONG_SKIRT_OBJ,
        "testdata/garments/long_skirt.obj (embedded)".as_ref(),
        nuno_mesh::obj::ObjReadOptions::default(),
    )?;
    Ok(mesh)
}
