//! The surface stage (method.md section 4) of a dress-sized garment: the embedded long
//! skirt on a 322-vertex cage (the paper's dress: 322 coarse vertices) tessellated at 6
//! segments per edge, 11,052 detail vertices, on the moving default body. Benchmarks
//! one `GarmentSurface::update` (PN triangles + detail penetration + wrinkles + shading
//! normals) on a frame of the running scene, and prints the per-stage split like the
//! paper's Table 1 from the same code path.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nuno::proximity::BodyView;
use nuno::{BodyContext, CageChoice, FrameStats, GarmentSpec, MotionSource, Scene, SceneParams, Stage};

fn scene() -> Scene {
    let Ok(body) = nuno::assets::default_body() else { panic!("embedded body") };
    let Ok(motion) = nuno::motion::sway(&body) else { panic!("sway") };
    let Ok(skirt) = nuno::assets::default_garment() else { panic!("embedded skirt") };
    let mut spec = GarmentSpec::new("long skirt", skirt);
    spec.cage = CageChoice::Vertices(322);
    let params = SceneParams { playback: nuno::body::motion::Playback::Loop, ..Default::default() };
    let Ok(mut s) = Scene::new(body, MotionSource::Direct(motion), vec![spec], params) else { panic!("scene") };
    for _ in 0..90 {
        let _ = s.step(1.0 / 60.0);
    }
    s
}

fn surface_stage(c: &mut Criterion) {
    let s = scene();
    let g = &s.garments()[0];
    let Some(ds) = g.detail_surface() else { panic!("surface on") };
    let mut surface = ds.clone();
    let body_now = s.body_positions().to_vec();
    let inside_test = nuno::proximity::CacheParams::default().inside_test;
    let x = g.positions().to_vec();
    let model = g.cloth.model();
    let ctx = || BodyContext {
        surface: &g.surface,
        view: BodyView::still(&body_now),
        nearest: g.cache().nearest(),
        inside_test,
    };
    // The Table 1 split, from the same code the benchmark runs.
    let mut stats = FrameStats::default();
    let n = 200;
    let mut report = Default::default();
    for _ in 0..n {
        let Ok(r) = surface.update(model, &x, Some(ctx()), 1.0 / 60.0, &mut stats) else { panic!("update") };
        report = r;
    }
    let ms = |st: Stage| 1e3 * stats.stage_s(st) / n as f64;
    eprintln!(
        "surface stage, {} coarse -> {} detail vertices, {} detail triangles: PN {:.3} ms, collision {:.3} ms, deformation {:.3} ms, normals {:.3} ms, total {:.3} ms; {:?}",
        x.len(),
        surface.positions().len(),
        surface.indices().len(),
        ms(Stage::Surface),
        ms(Stage::Penetration),
        ms(Stage::Wrinkle),
        ms(Stage::Normals),
        ms(Stage::Surface) + ms(Stage::Penetration) + ms(Stage::Wrinkle) + ms(Stage::Normals),
        report.penetration
    );
    let mut group = c.benchmark_group("surface");
    group.sample_size(30);
    group.bench_function("update_with_body", |b| {
        b.iter(|| {
            let mut st = FrameStats::default();
            black_box(surface.update(model, &x, Some(ctx()), 1.0 / 60.0, &mut st)).ok();
        })
    });
    group.bench_function("update_without_body", |b| {
        b.iter(|| {
            let mut st = FrameStats::default();
            black_box(surface.update(model, &x, None, 1.0 / 60.0, &mut st)).ok();
        })
    });
    group.finish();
}

criterion_group!(benches, surface_stage);
criterion_main!(benches);
