//! Shared by the integration tests of shared MakeHuman garments.

use nuno::GarmentSpec;
use nuno::mesh::LengthUnit;
use nuno::mesh::obj::{ObjReadOptions, read_obj};
use nuno_testkit::shared_data;

/// The shared garment `name` (in `garments/makehuman-on-female/`, decimetres),
/// simulated coarse only (no surface stage).
pub(crate) fn coarse_garment(name: &str) -> GarmentSpec {
    let (mesh, _) = read_obj(
        &shared_data(&format!("garments/makehuman-on-female/{name}")),
        ObjReadOptions { unit: LengthUnit::Decimetre },
    )
    .expect("loads");
    let mut spec = GarmentSpec::new(name, mesh);
    spec.surface = None;
    spec
}
