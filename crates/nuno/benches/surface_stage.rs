//! The surface stage (method.md section 4) of a dress-sized garment: the embedded long
//! skirt on a 322-vertex cage (the paper's dress: 322 coarse vertices) tessellated at 6
//! segments per edge, 11,052 detail vertices, on the swaying default body.
//!
//! Benchmarks a whole scene frame with the surface stage and without it (same run: the
//! difference is the surface stage under real motion), and prints the per-stage split
//! like the paper's Table 1 from the same code path (`FrameStats` over 300 frames).
//!
//! `surface/wrinkle_step_replayed` times the wrinkle step alone (M9–M12 and the fold
//! guard, `nuno_wrinkle::Wrinkles::step`), replayed on 40 recorded frames of the same
//! scene: each iteration starts from a frame's recorded heights, so the figure moves
//! with the step's code only, not with the motion or the collision before it.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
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

/// One recorded frame of the wrinkle step: heights before it, the PN surface, the
/// coarse compression stress and the penetration floors it was given.
struct StepInput {
    before: nuno::wrinkle::Wrinkles,
    pn: nuno::refine::PnSurface,
    stress: Vec<[f32; 6]>,
    floor: Vec<f32>,
}

fn wrinkle_step(c: &mut Criterion) {
    let mut scene = scene(true);
    let mut frames = Vec::new();
    for _ in 0..40 {
        let Some(ds) = scene.garments()[0].detail_surface() else { panic!("surface on") };
        let before = ds.wrinkles().clone();
        let Ok(_) = scene.step(1.0 / 60.0) else { panic!("step") };
        let g = &scene.garments()[0];
        let Some(ds) = g.detail_surface() else { panic!("surface on") };
        let mut stress = Vec::new();
        g.cloth.model().compression_tensors(g.positions(), ds.params().stretch_weight, &mut stress);
        frames.push(StepInput { before, pn: ds.pn().clone(), stress, floor: ds.floors().to_vec() });
    }
    let Some(ds) = scene.garments()[0].detail_surface() else { panic!("surface on") };
    let (tess, params) = (ds.tessellation(), ds.params().wrinkle);
    let mut next = 0;
    c.bench_function("surface/wrinkle_step_replayed", |b| {
        b.iter_batched(
            || {
                next = (next + 1) % frames.len();
                (frames[next].before.clone(), next)
            },
            |(mut w, k)| {
                let f = &frames[k];
                black_box(w.step(tess, &f.pn, &f.stress, &f.floor, 1.0 / 60.0, &params).ok());
                // Returned, so that freeing it is not timed.
                w
            },
            BatchSize::PerIteration,
        )
    });
}

criterion_group!(benches, surface_stage, wrinkle_step);
criterion_main!(benches);
