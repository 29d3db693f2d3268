//! The surface stage (method.md section 4) of a dress-sized garment: the embedded long
//! skirt on a 322-vertex cage (the paper's dress: 322 coarse vertices) tessellated at 6
//! segments per edge, 11,052 detail vertices, on the swaying default body.
//!
//! Benchmarks a whole scene frame with the surface stage and without it (same run: the
//! difference is the surface stage under real motion), and prints the per-stage split
//! like the paper's Table 1 from the same code path (`FrameStats` over 300 frames).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nuno::{CageChoice, FrameStats, GarmentSpec, MotionSource, Scene, SceneParams, Stage};

fn scene(surface: bool) -> Scene {
    let Ok(body) = nuno::assets::default_body() else { panic!("embedded body") };
    let Ok(motion) = nuno::motion::sway(&body) else { panic!("sway") };
    let Ok(skirt) = nuno::assets::default_garment() else { panic!("embedded skirt") };
    let mut spec = GarmentSpec::new("long skirt", skirt);
    spec.cage = CageChoice::Vertices(322);
    if !surface {
        spec.surface = None;
    }
    let params = SceneParams { playback: nuno::body::motion::Playback::Loop, ..Default::default() };
    let Ok(mut s) = Scene::new(body, MotionSource::Direct(motion), vec![spec], params) else { panic!("scene") };
    for _ in 0..90 {
        let _ = s.step(1.0 / 60.0);
    }
    s
}

fn surface_stage(c: &mut Criterion) {
    let mut with = scene(true);
    let mut without = scene(false);
    // The Table 1 split, from the frames users run.
    let mut stats = FrameStats::default();
    let n = 300;
    let (mut probed, mut skipped) = (0usize, 0usize);
    for _ in 0..n {
        let Ok(f) = with.step(1.0 / 60.0) else { panic!("step") };
        for st in Stage::ALL {
            stats.add(st, f.stage_s(st));
        }
        let r = with.garments()[0].surface_report.penetration;
        probed += r.vertices_tested;
        skipped += r.skipped_by_bound;
    }
    let ms = |st: Stage| 1e3 * stats.stage_s(st) / n as f64;
    let Some(ds) = with.garments()[0].detail_surface() else { panic!("surface on") };
    eprintln!(
        "surface stage, {} coarse -> {} detail vertices, {} detail triangles, per frame over {n} frames: PN {:.3} ms, collision {:.3} ms, deformation {:.3} ms, normals {:.3} ms, total {:.3} ms; {:.0} vertices probed, {:.0} skipped by distance bounds",
        with.garments()[0].positions().len(),
        ds.positions().len(),
        ds.indices().len(),
        ms(Stage::Surface),
        ms(Stage::Penetration),
        ms(Stage::Wrinkle),
        ms(Stage::Normals),
        ms(Stage::Surface) + ms(Stage::Penetration) + ms(Stage::Wrinkle) + ms(Stage::Normals),
        probed as f64 / n as f64,
        skipped as f64 / n as f64,
    );
    let mut group = c.benchmark_group("surface");
    group.sample_size(30);
    group.bench_function("scene_frame_with_surface", |b| b.iter(|| black_box(with.step(1.0 / 60.0)).ok()));
    group.bench_function("scene_frame_coarse_only", |b| b.iter(|| black_box(without.step(1.0 / 60.0)).ok()));
    group.finish();
}

criterion_group!(benches, surface_stage);
criterion_main!(benches);
