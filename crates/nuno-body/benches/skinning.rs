//! Per-frame cost of the body: skinning the 13,380-vertex default body (positions and
//! normals), and the whole body stage (sample + retarget + FK + skin).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nuno_body::BodyPoser;
use nuno_body::motion::Playback;
use nuno_body::retarget::{RetargetOptions, Retargeter};

fn body_frame(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let Ok(body) = nuno_body::format::read(&root.join("testdata/body/female.nbody")) else {
        panic!("default body missing: run `cargo xtask assets`");
    };
    let data = std::env::var_os("NUNO_DATA").map_or_else(|| root.join("../shared/data"), std::path::PathBuf::from);
    let Ok(clip) =
        nuno_body::bvh::Bvh::read(&data.join("mocap/cmu-mb/09_11.bvh")).and_then(|b| b.to_clip(Default::default()))
    else {
        panic!("shared clip 09_11 missing under {}", data.display());
    };
    let Ok(mut r) = Retargeter::new(&body, &clip, RetargetOptions::default()) else { panic!("maps") };
    let mut pose = body.skeleton.rest_pose();
    let mut poser = BodyPoser::default();
    r.pose_at(&clip, 0.5, Playback::Loop, &mut pose);
    poser.pose(&body, &pose);
    let mut group = c.benchmark_group("body");
    group.bench_function("skin_13380", |b| {
        b.iter(|| poser.skinner.skin(black_box(&body.skin), black_box(&poser.globals)))
    });
    let mut t = 0.0;
    group.bench_function("sample_retarget_fk_skin", |b| {
        b.iter(|| {
            t += 1.0 / 60.0;
            r.pose_at(&clip, t, Playback::Loop, &mut pose);
            poser.pose(&body, &pose);
        })
    });
    group.finish();
}

criterion_group!(benches, body_frame);
criterion_main!(benches);
