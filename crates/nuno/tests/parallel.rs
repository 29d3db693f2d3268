//! Garments stepped in parallel (`SceneParams::parallel_garments`) give the sequential
//! result to the bit: the pants and the blouse on the female body in CMU 02_01.

use nuno::body::bvh::Bvh;
use nuno::mesh::LengthUnit;
use nuno::mesh::obj::{ObjReadOptions, read_obj};
use nuno::{GarmentSpec, MotionSource, Scene, SceneParams};
use nuno_testkit::shared_data;

fn scene(parallel: bool) -> Scene {
    let body = nuno::assets::default_body().expect("embedded body");
    let clip = Bvh::read(&shared_data("mocap/cmu-mb/02_01.bvh")).expect("parses").to_clip(Default::default());
    let garments = ["pants_on_female.obj", "blouse_longsleeve_on_female.obj"].map(|name| {
        let path = shared_data(&format!("garments/makehuman-on-female/{name}"));
        let (mesh, _) = read_obj(&path, ObjReadOptions { unit: LengthUnit::Decimetre }).expect("loads");
        GarmentSpec::new(name, mesh)
    });
    let params = SceneParams { parallel_garments: parallel, ..Default::default() };
    Scene::new(body, MotionSource::Retargeted(clip.expect("converts"), Default::default()), garments.into(), params)
        .expect("builds")
}

#[test]
fn parallel_garments_step_to_the_sequential_result() {
    let (mut one, mut two) = (scene(false), scene(true));
    for frame in 0..90 {
        let (a, b) = (one.step(1.0 / 60.0).expect("steps"), two.step(1.0 / 60.0).expect("steps"));
        assert_eq!((a.substeps, a.collisions, a.max_strain), (b.substeps, b.collisions, b.max_strain), "frame {frame}");
        assert!(a.wall_s > 0.0 && b.wall_s > 0.0);
        for (g, h) in one.garments().iter().zip(two.garments()) {
            assert_eq!(g.positions(), h.positions(), "{} frame {frame}", g.name);
            let (dg, dh) = (g.detail_surface().expect("surface"), h.detail_surface().expect("surface"));
            assert_eq!(dg.positions(), dh.positions(), "{} detail, frame {frame}", g.name);
            assert_eq!(dg.normals(), dh.normals(), "{} detail normals, frame {frame}", g.name);
        }
    }
}
