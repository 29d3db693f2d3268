//! The body on real clips (no garment): the blend-in hands over to the clip's motion
//! without a jump.
//!
//! CMU 07_01 and 09_11 open with the skeleton's T-pose one frame before the motion.
//! Blending into that frame and then playing on moved the body's hands 0.6 m (07_01)
//! and 0.75 m (09_11) within the first 60 Hz frame after the blend-in, and the pencil
//! skirt in the run went 5.5 mm into the body there. The scene starts the clip at its
//! first frame of motion (`Clip::motion_start_s`).

use nuno::body::bvh::Bvh;
use nuno::mesh::Vec3;
use nuno::{MotionSource, Scene, SceneParams};
use nuno_testkit::shared_data;

/// Per 1/60 s frame, the farthest any body vertex moved (m), over the blend-in and
/// `seconds` of the clip.
fn body_travel(clip: &str, seconds: f64) -> Vec<f32> {
    let body = nuno::assets::default_body().expect("embedded body");
    let clip = Bvh::read(&shared_data(clip)).expect("parses").to_clip(Default::default()).expect("converts");
    let params = SceneParams::default();
    let mut scene =
        Scene::new(body, MotionSource::Retargeted(clip, Default::default()), vec![], params).expect("builds");
    let frames = ((seconds + f64::from(params.blend_in_s)) * 60.0) as usize;
    let mut last: Vec<Vec3> = scene.body_positions().to_vec();
    (0..frames)
        .map(|_| {
            scene.step(1.0 / 60.0).expect("steps");
            let now = scene.body_positions();
            let travel = now.iter().zip(&last).map(|(a, b)| (a - b).norm()).fold(0.0f32, f32::max);
            last.copy_from_slice(now);
            travel
        })
        .collect()
}

/// The step from the blend-in into the clip is no faster than the clip's own motion:
/// the first frames after the blend-in move the body no farther than the clip's
/// fastest frame after them.
#[test]
fn the_blend_in_hands_over_to_the_motion_without_a_jump() {
    let blend_frames = (SceneParams::default().blend_in_s * 60.0) as usize;
    for clip in ["mocap/cmu-mb/02_01.bvh", "mocap/cmu-mb/07_01.bvh", "mocap/cmu-mb/09_11.bvh"] {
        let travel = body_travel(clip, 1.0);
        let handover = travel[blend_frames..blend_frames + 3].iter().copied().fold(0.0f32, f32::max);
        let motion = travel[blend_frames + 3..].iter().copied().fold(0.0f32, f32::max);
        eprintln!(
            "{clip}: {:.0} mm in the hand-over, at most {:.0} mm per frame after it",
            handover * 1e3,
            motion * 1e3
        );
        assert!(handover <= motion, "{clip}: the body jumps {:.0} mm into the clip", handover * 1e3);
        assert!(motion < 0.25, "{clip}: {:.0} mm in a frame of the clip", motion * 1e3);
    }
}
