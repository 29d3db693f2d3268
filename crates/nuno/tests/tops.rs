//! Tops on the default body: a buttoned front stays closed, a turned-down collar hangs
//! by its fold, the forearms swinging beside the hips do not hook the hem (the shared
//! MakeHuman blouse, CMU 02_01), and a T-shirt modelled into the armpits, fitted out
//! of the body at rest, does not tear there.

mod common;

use common::coarse_garment as garment;
use nuno::body::bvh::Bvh;
use nuno::scene::closure_overlaps;
use nuno::{Attachment, ForearmContact, MotionSource, RestFit, Scene, SceneParams, SurfaceParams};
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

/// Detail vertices of the top 6 cm of garment 0 standing 3 mm or more off their PN
/// base, after 30 frames on the body standing still.
fn crumpled_rim(scene: &mut Scene) -> usize {
    for _ in 0..30 {
        scene.step(1.0 / 60.0).expect("steps");
    }
    let s = scene.garments()[0].detail_surface().expect("a detail surface");
    let top = s.positions().iter().map(|p| p.y).fold(f32::NEG_INFINITY, f32::max);
    s.positions().iter().zip(s.heights()).filter(|(p, h)| p.y > top - 0.06 && **h >= 0.003).count()
}

/// The blouse's collar is turned down: the neck's boundary loop runs along its free
/// edge, and its fold stands 22 mm higher. Attached by the edge alone, the collar
/// carried the bodice through the fold, the cloth below sagged onto the collar's short
/// cage edges and the surface stage raised a crumpled rim around the neck (101 detail
/// vertices 3–7 mm high). `Attachment::Auto` attaches the fold too (22 such vertices).
/// Since M12's allowance over the base (`nuno::wrinkle::WrinkleParams::
/// allowance_over_base`) the rest pose's slight squeeze rises into wrinkles more
/// readily everywhere (over the whole blouse, detail vertices 3 mm or more high 316 →
/// 677, the highest 7.0 → 7.7 mm): 75 with the fold attached, 197 by the edge alone.
#[test]
fn a_turned_down_collar_hangs_by_its_fold() {
    let name = "blouse_longsleeve_on_female.obj";
    let blouse = |attachment| {
        let mut spec = garment(name);
        spec.surface = Some(SurfaceParams::default());
        spec.attachment = attachment;
        spec
    };
    let body = nuno::assets::default_body().expect("embedded body");
    let mut scene =
        Scene::new(body.clone(), MotionSource::Rest, vec![blouse(Attachment::Auto)], SceneParams::default())
            .expect("builds");
    let g = &scene.garments()[0];
    let x0 = &g.cage.mesh.positions;
    let on_boundary = g.cage_topology.boundary_vertices();
    let (edge, fold): (Vec<u32>, Vec<u32>) = g.attached().iter().map(|a| a.0).partition(|&v| on_boundary[v as usize]);
    let highest = (0..x0.len()).max_by(|&a, &b| x0[a].y.total_cmp(&x0[b].y)).expect("particles") as u32;
    assert!(fold.contains(&highest), "the collar's fold (particle {highest}) is attached: {fold:?}");
    let edge_top = edge.iter().map(|&v| x0[v as usize].y).fold(f32::NEG_INFINITY, f32::max);
    assert!(fold.iter().all(|&v| x0[v as usize].y > edge_top), "only cloth above the edge: {fold:?}");
    let edge_vertices = edge.iter().map(|&v| g.cage.original_vertex[v as usize]).collect();
    let with_fold = crumpled_rim(&mut scene);

    let mut by_edge =
        Scene::new(body, MotionSource::Rest, vec![blouse(Attachment::Vertices(edge_vertices))], SceneParams::default())
            .expect("builds");
    assert_eq!(by_edge.garments()[0].attached().len(), edge.len());
    let by_edge_only = crumpled_rim(&mut by_edge);
    eprintln!(
        "detail vertices of the top 6 cm 3 mm or more high: {with_fold} (fold attached), {by_edge_only} (edge only)"
    );
    assert!(with_fold < 100, "{with_fold} vertices of the collar's rim crumpled");
    assert!(with_fold * 2 < by_edge_only, "attaching the fold crumples less: {with_fold} against {by_edge_only}");
    assert!(by_edge_only > 150, "the crumple this guards against: only {by_edge_only} vertices with the edge attached");
}

/// Frames of the whole walk (blend-in and clip) that end with a spring of the T-shirt
/// past 50% strain, and how many particles the fit moved.
fn tshirt_tears(fit: RestFit) -> (usize, usize) {
    let body = nuno::assets::default_body().expect("embedded body");
    let mut spec = garment("tshirt_on_female.obj");
    spec.rest_fit = fit;
    let mut scene = Scene::new(body, walk(), vec![spec], SceneParams::default()).expect("builds");
    let torn = (0..231).filter(|_| scene.step(1.0 / 60.0).expect("steps").overstretched > 0).count();
    (torn, scene.garments()[0].fitted_at_rest())
}

/// The shared T-shirt is modelled into the body at its armpits and shoulders (65 of
/// its 271 cage particles inside, down to 6.8 mm). As modelled, the collision pushes
/// them out and the springs there start stretched: the armpits tear on 57 frames of
/// the walk. Fitted out of the body first, none.
#[test]
fn a_tshirt_fitted_out_of_the_body_does_not_tear_at_the_armpits() {
    let (as_modelled, moved) = tshirt_tears(RestFit::AsModelled);
    assert_eq!(moved, 0);
    let (fitted, moved) = tshirt_tears(RestFit::OutOfBody);
    eprintln!("the T-shirt tore on {as_modelled} frames as modelled, {fitted} fitted ({moved} particles moved)");
    assert!(moved >= 40, "{moved} particles fitted");
    assert!(fitted <= 2, "fitted, it tore on {fitted} frames");
    assert!(as_modelled >= 20, "the tears this guards against: only {as_modelled} frames as modelled");
}

/// The default rest fit ([`RestFit::Auto`]) fits a garment out of the body where it is
/// modelled deeper inside than [`nuno::AUTO_FIT_DEPTH_M`]: the T-shirt (6.8 mm at the
/// armpits) is fitted, the blouse (4.8 mm) is left as modelled, and each built
/// garment says which it got. On the standing body (no step).
#[test]
fn the_default_rest_fit_fits_only_garments_modelled_deep_inside() {
    let body = nuno::assets::default_body().expect("embedded body");
    let specs = vec![garment("tshirt_on_female.obj"), garment("blouse_longsleeve_on_female.obj")];
    assert!(specs.iter().all(|s| s.rest_fit == RestFit::Auto), "the default");
    let mut scene = Scene::new(body, MotionSource::Rest, specs, SceneParams::default()).expect("builds");
    // Fitted, no particle of the T-shirt starts inside the body; the blouse's do.
    let deepest = |scene: &mut Scene, g: usize| scene.penetration(g).into_iter().fold(0.0f32, f32::max);
    let (tshirt_in, blouse_in) = (deepest(&mut scene, 0), deepest(&mut scene, 1));
    assert!(tshirt_in < 1e-4 && blouse_in > 0.004, "deepest at rest: T-shirt {tshirt_in} m, blouse {blouse_in} m");
    let [tshirt, blouse] = scene.garments() else { panic!("two garments") };
    let depth = |g: &nuno::Garment| g.inside_as_modelled.1;
    assert!(depth(tshirt) > nuno::AUTO_FIT_DEPTH_M && depth(blouse) < nuno::AUTO_FIT_DEPTH_M);
    assert_eq!(tshirt.rest_fit, RestFit::OutOfBody);
    assert_eq!(tshirt.fitted_at_rest(), tshirt.inside_as_modelled.0);
    assert_eq!(blouse.rest_fit, RestFit::AsModelled);
    assert_eq!(blouse.fitted_at_rest(), 0);
    assert_eq!(RestFit::Auto.resolve(0.0068), RestFit::OutOfBody);
    assert_eq!(RestFit::Auto.resolve(0.0048), RestFit::AsModelled);
    assert_eq!(RestFit::AsModelled.resolve(0.02), RestFit::AsModelled);
    assert_eq!(RestFit::OutOfBody.resolve(0.0), RestFit::OutOfBody);
}
