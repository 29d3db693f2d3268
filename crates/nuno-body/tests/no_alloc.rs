//! Per-frame body work (sample, retarget, FK, skin, normals) allocates nothing after
//! warm-up, counted with a global allocator.

use nuno_body::BodyPoser;
use nuno_body::motion::Playback;
use nuno_body::retarget::{RetargetOptions, Retargeter};
use nuno_testkit::{CountingAllocator, allocations};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn body_frames_allocate_nothing_after_warm_up() {
    let body = nuno_body::format::read(&nuno_testkit::testdata("body/female.nbody")).expect("default body");
    let clip = nuno_body::bvh::Bvh::read(&nuno_testkit::shared_data("mocap/cmu-mb/09_11.bvh"))
        .expect("parses")
        .to_clip(Default::default())
        .expect("converts");
    let mut r = Retargeter::new(&body, &clip, RetargetOptions::default()).expect("maps");
    let mut pose = body.skeleton.rest_pose();
    let mut poser = BodyPoser::default();
    for k in 0..3 {
        r.pose_at(&clip, f64::from(k) * 0.02, Playback::Loop, &mut pose);
        poser.pose(&body, &pose);
    }
    let before = allocations();
    for k in 3..60 {
        r.pose_at(&clip, f64::from(k) / 60.0, Playback::Loop, &mut pose);
        poser.pose(&body, &pose);
    }
    let after = allocations();
    assert_eq!(after - before, 0, "{} allocations in 57 frames", after - before);
}
