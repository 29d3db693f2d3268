//! Per-frame body work (sample, retarget, FK, skin, normals) allocates nothing after
//! warm-up, counted with a global allocator.
#![allow(unsafe_code, reason = "a counting global allocator needs `unsafe impl GlobalAlloc`")]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use nuno_body::BodyPoser;
use nuno_body::motion::Playback;
use nuno_body::retarget::{RetargetOptions, Retargeter};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 3..60 {
        r.pose_at(&clip, f64::from(k) / 60.0, Playback::Loop, &mut pose);
        poser.pose(&body, &pose);
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(after - before, 0, "{} allocations in 57 frames", after - before);
}
