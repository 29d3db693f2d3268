//! A scene frame (body, proximity, coarse substeps, collision, the surface stage)
//! allocates nothing after warm-up, counted with a global allocator.

use nuno::{CageChoice, GarmentSpec, MotionSource, Scene, SceneParams};
use nuno_testkit::{CountingAllocator, allocations};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn scene_frames_allocate_nothing_after_warm_up() {
    let body = nuno::assets::default_body().expect("embedded body");
    let motion = nuno::motion::sway(&body).expect("sway");
    let mut spec = GarmentSpec::new("long skirt", nuno::assets::default_garment().expect("skirt"));
    spec.cage = CageChoice::Vertices(200);
    let params = SceneParams { playback: nuno::body::motion::Playback::Loop, ..Default::default() };
    let mut scene = Scene::new(body, MotionSource::Direct(motion), vec![spec], params).expect("scene");
    for _ in 0..30 {
        scene.step(1.0 / 60.0).expect("step");
    }
    let before = allocations();
    for _ in 0..30 {
        scene.step(1.0 / 60.0).expect("step");
    }
    let n = allocations() - before;
    assert_eq!(n, 0, "{n} allocations in 30 frames");
    // The body's normals are not part of a frame; asked for, they are the posed
    // surface's: unit, and outward on the whole.
    let mut normals = Vec::new();
    scene.body_normals_into(&mut normals);
    let p = scene.body_positions();
    assert_eq!(normals.len(), p.len());
    assert!(normals.iter().all(|n| (n.norm() - 1.0).abs() < 1e-3));
    let c = p.iter().sum::<nuno::mesh::Vec3>() / p.len() as f32;
    assert!(p.iter().zip(&normals).map(|(x, n)| n.dot(&(x - c))).sum::<f32>() > 0.0);
}
