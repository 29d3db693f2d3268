//! One 1/60 s frame of the coarse model at ~300, ~1,000 and ~3,000 particles for each
//! integrator, with as many substeps as `stable_dt` asks for (`Substeps::Auto`, the
//! default), on the pinned swing after a short warm-up.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nuno_coarse::scenes::{self, SceneConfig, SceneKind};
use nuno_coarse::{IntegratorKind, Material, SimParams};

fn coarse_frame(c: &mut Criterion) {
    let mut group = c.benchmark_group("coarse_frame");
    group.sample_size(20);
    for n in [300u32, 1000, 3000] {
        for integrator in IntegratorKind::ALL {
            let config = SceneConfig::with_particles(SceneKind::PinnedSwing, n);
            let params = SimParams::for_integrator(integrator);
            let Ok(mut scene) = scenes::build(&config, &Material::default(), &params) else {
                panic!("scene builds");
            };
            for _ in 0..10 {
                let _ = scene.cloth.step(1.0 / 60.0, &mut scene.hook);
            }
            let (substeps, _) = scene.cloth.plan(1.0 / 60.0);
            let id =
                BenchmarkId::new(integrator.name(), format!("{}p_{substeps}sub", scene.cloth.model().n_particles()));
            group.bench_function(id, |b| b.iter(|| black_box(scene.cloth.step(1.0 / 60.0, &mut scene.hook))));
        }
    }
    group.finish();
}

criterion_group!(benches, coarse_frame);
criterion_main!(benches);
