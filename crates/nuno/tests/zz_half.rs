use nuno::body::bvh::Bvh;
use nuno::mesh::LengthUnit;
use nuno::mesh::obj::{ObjReadOptions, read_obj};
use nuno::proximity::BodyView;
use nuno::{GarmentSpec, MotionSource, Scene, SceneParams};
use nuno_testkit::shared_data;

#[test]
fn zz_half() {
    let body = nuno::assets::default_body().expect("embedded body");
    let c = Bvh::read(&shared_data("mocap/cmu-mb/02_01.bvh")).unwrap().to_clip(Default::default()).unwrap();
    let (g, _) = read_obj(
        &shared_data("garments/makehuman-on-female/pants_on_female.obj"),
        ObjReadOptions { unit: LengthUnit::Decimetre },
    )
    .unwrap();
    let mut spec = GarmentSpec::new("pants", g);
    spec.surface = None;
    let mut scene =
        Scene::new(body, MotionSource::Retargeted(c, Default::default()), vec![spec], SceneParams::default()).unwrap();
    for f in 0..180 {
        scene.step(1.0 / 60.0).unwrap();
        let pen = scene.penetration(0);
        let (i, d) = pen.iter().enumerate().fold((0, 0.0f32), |a, (i, &d)| if d > a.1 { (i, d) } else { a });
        if d > 0.002 {
            let body_pos = scene.body_positions().to_vec();
            let g = &scene.garments()[0];
            let x = g.cloth.state().x[i];
            let view = BodyView::still(&body_pos);
            let q = g.cache().query(&g.collision_surface, &view, i, x);
            let a = scene.region_oracle(0).query(x);
            println!(
                "frame {f}: particle {i} {:.1} mm deep; cache: vertex {} signed {:.1} mm inside {} tri {} | oracle dist {:.1} mm tri {}; |dc| {:.1} mm; x {:?}",
                d * 1e3,
                q.vertex,
                q.signed_distance * 1e3,
                q.inside,
                q.triangle,
                a.distance * 1e3,
                a.triangle,
                (q.closest - a.closest).norm() * 1e3,
                [x.x, x.y, x.z]
            );
        }
    }
}
