//! The coarse model on real garment meshes: every shared garment builds, and the pencil
//! skirt and pants hang from their waistbands under RK4 at the automatic step without a
//! blow-up, within the strain bound.

use nuno_coarse::{Cloth, ClothModel, Material, NoHook, SimParams, State};
use nuno_mesh::obj::{ObjReadOptions, read_obj};
use nuno_mesh::{LengthUnit, PolyMesh, Topology};
use nuno_testkit::shared_data;

fn garment(name: &str) -> (PolyMesh, Topology) {
    let path = shared_data(&format!("garments/makehuman-on-female/{name}"));
    let (mut mesh, _) = read_obj(&path, ObjReadOptions { unit: LengthUnit::Decimetre }).expect("loads");
    mesh.orient_consistently().expect("orientable");
    let topo = Topology::new(&mesh).expect("manifold");
    (mesh, topo)
}

#[test]
fn every_garment_builds_a_model() {
    for name in [
        "blouse_longsleeve_on_female.obj",
        "skirt_pencil_on_female.obj",
        "tshirt_on_female.obj",
        "pants_on_female.obj",
        "helper-skirt_on_female.obj",
    ] {
        let (mesh, topo) = garment(name);
        let m = ClothModel::from_mesh(&mesh, &topo, &Material::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.n_particles(), mesh.n_vertices());
        assert!(m.springs.len() > 3 * mesh.n_vertices(), "{name}: {} springs", m.springs.len());
        let total: f32 = m.mass().iter().sum();
        assert!((0.005..1.0).contains(&total), "{name}: {total} kg");
        assert!(m.max_angular_frequency().is_finite());
    }
}

#[test]
fn waistband_held_garments_hang_stably() {
    for name in ["skirt_pencil_on_female.obj", "pants_on_female.obj"] {
        let (mesh, topo) = garment(name);
        let mut model = ClothModel::from_mesh(&mesh, &topo, &Material::default()).expect("builds");
        // Hold the highest boundary loop (the waistband).
        let top = topo
            .boundary_loops
            .iter()
            .max_by(|a, b| {
                let h = |l: &Vec<u32>| l.iter().map(|&v| mesh.positions[v as usize].y).sum::<f32>() / l.len() as f32;
                h(a).total_cmp(&h(b))
            })
            .expect("garments have boundaries");
        for &v in top {
            model.set_kinematic(v as usize, true).expect("exists");
        }
        let mut cloth = Cloth::new(model, State::at_rest(mesh.positions.clone()), SimParams::default()).expect("valid");
        for _ in 0..60 {
            let r = cloth.step(1.0 / 60.0, &mut NoHook).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(r.max_strain <= 0.10, "{name}: strain {}", r.max_strain);
        }
        assert_eq!(cloth.stats().blowups_detected, 0, "{name}");
        let drop = mesh.positions.iter().zip(&cloth.state().x).map(|(a, b)| a.y - b.y).fold(0.0f32, f32::max);
        assert!(drop > 0.01, "{name}: the garment sags under gravity ({drop} m)");
    }
}
