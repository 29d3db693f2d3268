//! The nearest-vertex cache (M5) against an exact BVH query per point, on the default
//! 13,380-vertex body moving between two poses (hips and legs turned ~10° per frame):
//! one cache update for ~300 and ~3,000 query points, against rebuilding a parry BVH
//! and querying every point, and against refitting it and querying; and an update with
//! the once-per-frame refresh, with and without its vertex grid. Same run, so the
//! ratios are the figures to read.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{UnitQuaternion, Vector3};
use nuno_body::BodyPoser;
use nuno_proximity::{BodySurface, BodyView, CacheParams, NearestCache, Oracle, Vec3};

fn bench(c: &mut Criterion) {
    let Ok(body) = nuno_body::format::read(&nuno_testkit::testdata("body/female.nbody")) else { panic!("body") };
    let Ok(surface) = BodySurface::new(&body.skin.rest) else { panic!("surface") };
    // Two poses: rest, and the thighs and spine turned.
    let rest = body.skin.rest.positions.clone();
    let mut pose = body.skeleton.rest_pose();
    for (j, name) in body.skeleton.names().iter().enumerate() {
        let angle = match name.as_str() {
            n if n.contains("UpLeg") => 0.18,
            n if n.contains("Spine") => 0.08,
            _ => 0.0,
        };
        if angle != 0.0 {
            pose.local_rotations[j] = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle);
        }
    }
    let mut poser = BodyPoser::default();
    poser.pose(&body, &pose);
    let posed = poser.positions().to_vec();
    let normals = {
        let mut n = Vec::new();
        body.skin.rest.vertex_normals_into(&mut n);
        n
    };
    let mut group = c.benchmark_group("proximity");
    group.sample_size(20);
    for n_points in [300usize, 3000] {
        // Points 1 cm off the body at evenly spread vertices; they ride the posed body.
        let step = rest.len() / n_points;
        let idx: Vec<usize> = (0..n_points).map(|k| k * step).collect();
        let pts = |pos: &[Vec3]| -> Vec<Vec3> { idx.iter().map(|&i| pos[i] + 0.01 * normals[i]).collect() };
        let (pts_a, pts_b) = (pts(&rest), pts(&posed));
        let Ok(mut oracle) = Oracle::new(&surface, &rest) else { panic!("oracle") };
        let mut cache = NearestCache::new(n_points, CacheParams::default());
        let mut epoch = 1;
        cache.update(&surface, &BodyView::still(&rest), &pts_a, &mut oracle, epoch);
        let mut flip = false;
        group.bench_function(format!("cache_update_{n_points}"), |b| {
            b.iter(|| {
                flip = !flip;
                epoch += 1;
                let (pos, p) = if flip { (&posed, &pts_b) } else { (&rest, &pts_a) };
                cache.update(&surface, &BodyView::still(pos), p, &mut oracle, epoch);
                black_box(cache.nearest()[0])
            })
        });
        // The once-per-frame refresh too: with the grid's exact nearest vertex for the
        // points near the body (the default), and with landmark restarts alone.
        for (label, exact_within_m) in [("grid", CacheParams::default().exact_within_m), ("landmarks", 0.0)] {
            let mut cache = NearestCache::new(n_points, CacheParams { exact_within_m, ..Default::default() });
            cache.update(&surface, &BodyView::still(&rest), &pts_a, &mut oracle, epoch);
            group.bench_function(format!("cache_update_refresh_{label}_{n_points}"), |b| {
                b.iter(|| {
                    flip = !flip;
                    epoch += 1;
                    let (pos, p) = if flip { (&posed, &pts_b) } else { (&rest, &pts_a) };
                    let view = BodyView::still(pos);
                    cache.update(&surface, &view, p, &mut oracle, epoch);
                    cache.refresh(&surface, &view, p);
                    black_box(cache.nearest()[0])
                })
            });
        }
        group.bench_function(format!("bvh_rebuild_and_query_{n_points}"), |b| {
            b.iter(|| {
                flip = !flip;
                let (pos, p) = if flip { (&posed, &pts_b) } else { (&rest, &pts_a) };
                let Ok(o) = Oracle::new(&surface, pos) else { panic!("oracle") };
                black_box(p.iter().map(|&q| o.query(q).distance).sum::<f32>())
            })
        });
        group.bench_function(format!("bvh_refit_and_query_{n_points}"), |b| {
            b.iter(|| {
                flip = !flip;
                let (pos, p) = if flip { (&posed, &pts_b) } else { (&rest, &pts_a) };
                oracle.refit(pos);
                black_box(p.iter().map(|&q| oracle.query(q).distance).sum::<f32>())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
