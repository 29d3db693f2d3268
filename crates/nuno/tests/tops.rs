//! Tops on the default body: a buttoned front stays closed, and the forearms swinging
//! beside the hips do not hook the hem (the shared MakeHuman blouse, CMU 02_01).

mod common;

use common::coarse_garment as garment;
use nuno::body::bvh::Bvh;
use nuno::scene::closure_overlaps;
use nuno::{ForearmContact, MotionSource, Scene, SceneParams};
use nuno_testkit::shared_data;

fn walk() -> MotionSource {
    let clip = Bvh::read(&shared_data("mocap/cmu-mb/02_01.bvh")).expect("parses").to_clip(Default::default());
    MotionSource::Retargeted(clip.expect("converts"), Default::default())
}

/// The blouse's fronts overlap by 6–8 mm at rest, one 3 mm over the other, and are
/// tied pair by pair. Tied alone, every pair's edges passed each other on the first
/// frame (the collision margin lifts the lower front) and settled side by side at
/// the tied distance: a slit from the neckline to the hem, on the body standing
/// still. The braces keep each edge on its side; the elegant suit's blouse too.
#[test]
fn a_buttoned_front_keeps_its_overlap() {
    for name in ["blouse_longsleeve_on_female.obj", "female_elegantsuit01_on_female.obj"] {
        let body = nuno::assets::default_body().expect("embedded body");
        let mut scene =
            Scene::new(body, MotionSource::Rest, vec![garment(name)], SceneParams::default()).expect("builds");
        let g = &scene.garments()[0];
        assert!(g.closures.len() >= 7, "{name}: {} closure pairs", g.closures.len());
        assert!(g.closure_braces.len() >= g.closures.len(), "{name}: {} braces", g.closure_braces.len());
        let rest = closure_overlaps(&g.cage_topology, &g.closures, &g.cage.mesh.positions);
        let read = rest.iter().flatten().count();
        assert!(read >= g.closures.len(), "{name}: {read} of {} ends have cloth inward", rest.len());
        assert!(rest.iter().flatten().all(|&o| o > 0.0), "{name}: the fronts overlap at rest: {rest:?}");
        for f in 0..60 {
            scene.step(1.0 / 60.0).expect("steps");
            let crossed = scene.garments()[0].crossed_closure_ends();
            assert!(crossed.is_empty(), "{name} frame {f}: closure ends {crossed:?} crossed their partners");
        }
    }
}

/// The hem's mean height above its rest height, the most over the whole clip (m).
fn hem_rise(forearms: ForearmContact) -> f32 {
    let body = nuno::assets::default_body().expect("embedded body");
    let mut spec = garment("blouse_longsleeve_on_female.obj");
    spec.forearms = forearms;
    let mut scene = Scene::new(body, walk(), vec![spec], SceneParams::default()).expect("builds");
    let g = &scene.garments()[0];
    let x0 = g.positions().to_vec();
    let lowest = x0.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let on_boundary = g.cage_topology.boundary_vertices();
    let hem: Vec<usize> = (0..x0.len()).filter(|&v| on_boundary[v] && x0[v].y < lowest + 0.05).collect();
    assert!(hem.len() >= 10, "{} hem particles", hem.len());
    let mean_y = |x: &[nuno::coarse::Vec3]| hem.iter().map(|&v| x[v].y).sum::<f32>() / hem.len() as f32;
    let rest = mean_y(&x0);
    let mut rise = f32::MIN;
    // The 1 s blend-in and the whole clip (2.86 s).
    for _ in 0..231 {
        scene.step(1.0 / 60.0).expect("steps");
        rise = rise.max(mean_y(scene.garments()[0].positions()) - rest);
    }
    rise
}

/// In the walk the forearms swing beside the hips at the blouse's hem. When they
/// pushed every particle, the hem caught on the right forearm rode up with it and
/// stayed there for a second (its mean 12 cm above rest). Now only the sleeves collide
/// with the forearms; the hem stays within a couple of centimetres of its height.
#[test]
fn the_forearms_do_not_hook_a_tops_hem() {
    let sleeves = hem_rise(ForearmContact::Sleeves);
    let all = hem_rise(ForearmContact::AllCloth);
    eprintln!(
        "the blouse's hem rose at most {:.1} mm (forearms push sleeves only), {:.1} mm (all cloth)",
        sleeves * 1e3,
        all * 1e3
    );
    assert!(sleeves < 0.04, "the hem rose {sleeves} m");
    assert!(all > 0.08, "the hook this guards against: the hem rose only {all} m with every particle pushed");
}
