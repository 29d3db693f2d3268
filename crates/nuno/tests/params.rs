//! Absurd scene settings are refused with the setting named, before anything is built.

use nuno::proximity::CacheParams;
use nuno::{GarmentSpec, MotionSource, Scene, SceneParams};

fn refused(params: SceneParams) -> String {
    let body = nuno::assets::default_body().expect("embedded body");
    let skirt = nuno::assets::default_garment().expect("embedded skirt");
    match Scene::new(body, MotionSource::Rest, vec![GarmentSpec::new("skirt", skirt)], params) {
        Ok(_) => panic!("{params:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn absurd_scene_parameters_are_refused_by_name() {
    let d = SceneParams::default();
    let cache = |c: CacheParams| SceneParams { cache: c, ..d };
    for (params, name) in [
        (SceneParams { collision_margin_m: 1.0, ..d }, "collision_margin_m"),
        (SceneParams { blend_in_s: f32::NAN, ..d }, "blend_in_s"),
        (SceneParams { clip_start_s: f64::NAN, ..d }, "clip_start_s"),
        (SceneParams { clip_start_s: -1.0, ..d }, "clip_start_s"),
        (cache(CacheParams { other_part_within_m: 5.0, ..d.cache }), "other_part_within_m"),
        (cache(CacheParams { exact_within_m: f32::NAN, ..d.cache }), "exact_within_m"),
        (cache(CacheParams { reseed_distance_m: -1.0, ..d.cache }), "reseed_distance_m"),
        (cache(CacheParams { max_walk_steps: 0, ..d.cache }), "max_walk_steps"),
    ] {
        let message = refused(params);
        assert!(message.contains(name), "{name}: {message}");
    }
    assert!(CacheParams::default().validate().is_ok());
}

/// A garment that lies away from the body at rest (a file in the wrong unit, one not
/// fitted to this body) is refused by name; it used to fall away unattached.
#[test]
fn a_garment_away_from_the_body_is_refused() {
    let body = nuno::assets::default_body().expect("embedded body");
    let mut skirt = nuno::assets::default_garment().expect("embedded skirt");
    // A metre in front of the body.
    for p in &mut skirt.positions {
        p.z += 1.0;
    }
    let spec = GarmentSpec::new("moved skirt", skirt);
    let Err(e) = Scene::new(body, MotionSource::Rest, vec![spec], SceneParams::default()) else {
        panic!("a skirt a metre in front of the body was accepted");
    };
    let message = e.to_string();
    assert!(matches!(e, nuno::SceneError::OffBody { gap_m, .. } if gap_m > nuno::MAX_REST_GAP_M), "{message}");
    assert!(message.contains("garment moved skirt: its nearest particle is"), "{message}");
}

/// Attaching a garment vertex that does not exist is an error; it used to attach the
/// particle nearest to the origin instead.
#[test]
fn an_attachment_vertex_out_of_range_is_refused() {
    let body = nuno::assets::default_body().expect("embedded body");
    let skirt = nuno::assets::default_garment().expect("embedded skirt");
    let n = skirt.n_vertices();
    let mut spec = GarmentSpec::new("skirt", skirt);
    spec.attachment = nuno::Attachment::Vertices(vec![0, n as u32]);
    let Err(e) = Scene::new(body, MotionSource::Rest, vec![spec], SceneParams::default()) else {
        panic!("vertex {n} of {n} accepted");
    };
    assert!(
        e.to_string().contains(&format!("attachment vertex {n} is out of range (the garment has {n} vertices)")),
        "{e}"
    );
}
