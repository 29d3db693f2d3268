//! One 1/60 s frame of a dress-sized garment (~300 coarse particles) on the moving
//! default body, including collision and proximity: the embedded long skirt cut to a
//! 300-vertex cage, the embedded sway. The garment's own cost is the difference between
//! `body_and_skirt` and `body_only` (same run, same body work).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nuno::{CageChoice, GarmentSpec, MotionSource, Scene, SceneParams};

fn scene(with_skirt: bool, integrator: nuno::coarse::IntegratorKind) -> Scene {
    let Ok(body) = nuno::assets::default_body() else { panic!("embedded body") };
    let Ok(motion) = nuno::motion::sway(&body) else { panic!("sway") };
    let Ok(skirt) = nuno::assets::default_garment() else { panic!("embedded skirt") };
    let mut spec = GarmentSpec::new("long skirt", skirt);
    spec.cage = CageChoice::Vertices(300);
    spec.sim.integrator = integrator;
    spec.surface = None;
    let garments = if with_skirt { vec![spec] } else { Vec::new() };
    let params = SceneParams { playback: nuno::body::motion::Playback::Loop, ..Default::default() };
    let Ok(mut s) = Scene::new(body, MotionSource::Direct(motion), garments, params) else { panic!("scene") };
    for _ in 0..90 {
        let _ = s.step(1.0 / 60.0);
    }
    s
}

fn garment_frame(c: &mut Criterion) {
    let mut group = c.benchmark_group("pipeline");
    group.sample_size(30);
    use nuno::coarse::IntegratorKind;
    for integrator in [IntegratorKind::Rk4, IntegratorKind::SymplecticEuler] {
        let mut with = scene(true, integrator);
        eprintln!(
            "skirt ({}): {} particles, {} substeps per frame",
            integrator.name(),
            with.garments()[0].positions().len(),
            with.garments()[0].cloth.plan(1.0 / 60.0).0
        );
        group.bench_function(format!("body_and_skirt_{}", integrator.name()), |b| {
            b.iter(|| black_box(with.step(1.0 / 60.0)))
        });
    }
    let mut without = scene(false, IntegratorKind::Rk4);
    group.bench_function("body_only", |b| b.iter(|| black_box(without.step(1.0 / 60.0))));
    group.finish();
}

criterion_group!(benches, garment_frame);
criterion_main!(benches);
