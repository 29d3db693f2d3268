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
