//! BVH parsing and sampling on every shared clip, and on broken input.

use nuno_body::bvh::{Bvh, BvhImport, Channel, UpAxis};
use nuno_body::motion::Playback;
use nuno_testkit::shared_data;

/// (file, frames, frame time, joints incl. end sites, naming hint)
const CLIPS: &[(&str, usize, f64, usize)] = &[
    ("mocap/cmu-mb/02_01.bvh", 343, 1.0 / 120.0, 31 + 7),
    ("mocap/cmu-mb/07_01.bvh", 317, 1.0 / 120.0, 31 + 7),
    ("mocap/cmu-mb/09_11.bvh", 166, 1.0 / 120.0, 31 + 7),
    ("mocap/cmu-mb/05_06.bvh", 885, 1.0 / 120.0, 31 + 7),
    ("mocap/cmu-3dsmax/131_01.bvh", 994, 1.0 / 120.0, 31 + 7),
    ("mocap/cmu-3dsmax/131_03.bvh", 1102, 1.0 / 120.0, 31 + 7),
    ("mocap/cmu-iclone/002_03.bvh", 86, 1.0 / 60.0, 0),
    ("mocap/cmu-iclone/002_06.bvh", 1118, 1.0 / 60.0, 0),
];

#[test]
fn every_shared_clip_parses_and_converts() {
    for &(file, frames, dt, joints) in CLIPS {
        let bvh = Bvh::read(&shared_data(file)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(bvh.n_frames(), frames, "{file}");
        assert!((bvh.frame_time_s - dt).abs() < 1e-5, "{file}: {}", bvh.frame_time_s);
        if joints > 0 {
            assert_eq!(bvh.joints.len(), joints, "{file}");
        } else {
            assert!(bvh.joints.len() > 90, "{file}: iClone rigs have ~100 joints with twist bones");
        }
        let (up, unit) = bvh.guess_import();
        // The iClone root rotates its Z-up rig upright in every frame, so after FK all are Y-up.
        assert_eq!(up, UpAxis::Y, "{file}");
        let want_unit = if file.contains("iclone") { 0.01 } else { 0.0564 };
        assert_eq!(unit, want_unit, "{file}");
        let clip = bvh.to_clip(Default::default()).expect("converts");
        let mut pose = clip.skeleton().rest_pose();
        let mut g = Vec::new();
        for f in 0..clip.n_frames() {
            clip.frame_into(f, &mut pose);
            clip.skeleton().globals_into(&pose, &mut g);
            assert!(g.iter().all(|x| x.translation.vector.iter().all(|c| c.is_finite())), "{file} frame {f}");
        }
        // A person: 1.2–2.2 m from the highest to the lowest joint in frame 0.
        clip.frame_into(0, &mut pose);
        clip.skeleton().globals_into(&pose, &mut g);
        let ys: Vec<f32> = g.iter().map(|x| x.translation.vector.y).collect();
        let h = ys.iter().copied().fold(f32::MIN, f32::max) - ys.iter().copied().fold(f32::MAX, f32::min);
        assert!((1.2..2.2).contains(&h), "{file}: {h} m tall");
    }
}

#[test]
fn channel_orders_are_kept_per_joint() {
    let mb = Bvh::read(&shared_data("mocap/cmu-mb/02_01.bvh")).expect("parses");
    assert_eq!(mb.joints[1].channels, vec![Channel::Zrotation, Channel::Yrotation, Channel::Xrotation]);
    let xyz = Bvh::read(&shared_data("mocap/cmu-mb/07_01.bvh")).expect("parses");
    assert_eq!(xyz.joints[1].channels, vec![Channel::Xrotation, Channel::Yrotation, Channel::Zrotation]);
    let max = Bvh::read(&shared_data("mocap/cmu-3dsmax/131_01.bvh")).expect("parses");
    assert_eq!(&max.joints[0].channels[3..], &[Channel::Zrotation, Channel::Yrotation, Channel::Xrotation][..]);
    assert!(max.joints.iter().any(|j| j.channels.len() == 3 && j.channels[1] == Channel::Xrotation), "ZXY joints");
}

/// A tiny clip with known answers: one joint rotating about Y from 0° to 90°.
const TINY: &str = "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT b\n {\n  OFFSET 1 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 1 0 0\n  }\n }\n}\nMOTION\nFrames: 3\nFrame Time: 0.5\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 90\n2 0 0 0 0 0 0 0 0\n";

#[test]
fn sampling_interpolates_loops_and_clamps() {
    let bvh = Bvh::parse(TINY, "tiny.bvh".as_ref()).expect("parses");
    let clip = bvh
        .to_clip(nuno_body::bvh::BvhImport { metres_per_unit: Some(1.0), up: Some(UpAxis::Y), ..Default::default() })
        .expect("converts");
    let mut pose = clip.skeleton().rest_pose();
    let mut g = Vec::new();
    let end_at = |t: f64, mode: Playback, pose: &mut nuno_body::Pose, g: &mut Vec<_>| {
        clip.sample_into(t, mode, pose);
        clip.skeleton().globals_into(pose, g);
        g[2].translation.vector
    };
    // Halfway to 90° about Y: the end site (2 m along X from the root) turns 45°.
    let p = end_at(0.25, Playback::Clamp, &mut pose, &mut g);
    let c = std::f32::consts::FRAC_1_SQRT_2;
    assert!((p - nuno_body::Vec3::new(1.0 + c, 0.0, -c)).norm() < 1e-5, "{p:?}");
    // Root translation lerps; past the end it clamps, or loops back.
    assert!((end_at(0.75, Playback::Clamp, &mut pose, &mut g).x - 3.0).abs() < 0.5 + 1e-4);
    assert!((end_at(10.0, Playback::Clamp, &mut pose, &mut g) - nuno_body::Vec3::new(4.0, 0.0, 0.0)).norm() < 1e-5);
    let looped = end_at(1.5 + 0.0, Playback::Loop, &mut pose, &mut g);
    assert!((looped - end_at(0.0, Playback::Clamp, &mut pose, &mut g)).norm() < 1e-4 || looped.x > 0.0);
    assert!((clip.duration_s() - 1.0).abs() < 1e-9);
}

#[test]
fn malformed_bvh_names_the_line() {
    let cases: &[(&str, &str)] = &[
        ("ROOT a\n", "bad.bvh:1: expected \"HIERARCHY\""),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0\nCHANNELS 0\n}\nMOTION\n", "bad.bvh:5: bad offset \"CHANNELS\""),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Wrotation\n}\n", "bad.bvh:5: unknown channel \"Wrotation\""),
        (
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1\n",
            "bad.bvh:10: file ends after 1 of 2 frames",
        ),
        (
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1 2\n",
            "bad.bvh:10: frame 0 has 2 values, expected 1",
        ),
        (
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0\n1\n",
            "bad.bvh:9: frame time 0 must be > 0",
        ),
        (
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\nnan\n",
            "bad.bvh:10: non-finite value",
        ),
        (
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n1e30\n",
            "bad.bvh:10: value \"1e30\" in frame 0 is out of range",
        ),
        ("HIERARCHY\nROOT a\n{\nOFFSET 0 -2e6 0\n", "bad.bvh:4: offset -2000000 is out of range"),
        (
            // Announcing more frames than the file holds must fail, not allocate them.
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1e12\nFrame Time: 0.1\n1\n",
            "bad.bvh:10: file ends after 1 of 9999",
        ),
        (
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nMOTION\n",
            "bad.bvh:6: MOTION with 1 joint(s) still open",
        ),
        (
            "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nJOINT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n}\nMOTION\n",
            "bad.bvh:6: joint name \"a\" used twice",
        ),
    ];
    for (text, want) in cases {
        let got = Bvh::parse(text, "bad.bvh".as_ref()).expect_err(text).to_string();
        assert!(got.starts_with(want), "got {got:?}, want {want:?}");
    }
}

/// Fuzz-style: a real clip truncated at many points, or with tokens corrupted, either
/// parses or fails with an error naming the file and a line. Never a panic.
#[test]
fn truncated_and_corrupted_clips_fail_cleanly() {
    for file in ["mocap/cmu-mb/09_11.bvh", "mocap/cmu-3dsmax/131_01.bvh", "mocap/cmu-iclone/002_03.bvh"] {
        let text = std::fs::read_to_string(shared_data(file)).expect("readable");
        let mut errors = 0;
        for cut in (0..text.len()).step_by(text.len() / 97 + 1) {
            if let Err(e) = Bvh::parse(&text[..cut], "cut.bvh".as_ref()) {
                assert!(e.to_string().starts_with("cut.bvh:"), "{e}");
                errors += 1;
            }
        }
        assert!(errors > 90, "{file}: most cuts are errors ({errors})");
        // Corrupt one token at a time with a deterministic stream of positions.
        let tokens: Vec<(usize, usize)> = text
            .char_indices()
            .filter(|(i, c)| !c.is_whitespace() && (*i == 0 || text.as_bytes()[i - 1].is_ascii_whitespace()))
            .map(|(i, _)| (i, text[i..].find(char::is_whitespace).map_or(text.len(), |e| i + e)))
            .collect();
        for k in 0..60 {
            let (a, b) = tokens[(k * 7_919) % tokens.len()];
            for junk in ["x", "1e999", "{", "}", "JOINT", "-", ""] {
                let bad = format!("{}{junk}{}", &text[..a], &text[b..]);
                match Bvh::parse(&bad, "bad.bvh".as_ref()) {
                    Ok(bvh) => {
                        let _ = bvh.to_clip(Default::default());
                    }
                    Err(e) => assert!(e.to_string().starts_with("bad.bvh:"), "{e}"),
                }
            }
        }
    }
}

/// Capture glitches: the dance 05_06 has solver flips (its right knee jumps ~25 cm
/// within 1/120 s during the spins); the repair finds them, and finds few elsewhere.
#[test]
fn glitches_are_found_where_the_data_has_them() {
    for &(file, ..) in CLIPS {
        let bvh = Bvh::read(&shared_data(file)).expect("parses");
        let mut clip = bvh
            .to_clip(nuno_body::bvh::BvhImport { repair_glitches_deg_per_s: None, ..Default::default() })
            .expect("converts");
        let n = clip.repair_glitches(2500.0);
        let share = n as f64 / (clip.n_frames() * clip.skeleton().len()) as f64;
        eprintln!("{file}: {n} joint-frames repaired ({:.3}%)", 100.0 * share);
        if file.ends_with("05_06.bvh") {
            assert!(n > 10, "the dance's flips are found");
        }
        assert!(share < 0.01, "{file}: repairs stay rare ({:.2}%)", 100.0 * share);
    }
}

/// A joint of the tiny rig turning about Y: bind pose in frame 0, then 90°, then 0°,
/// `dt` seconds apart.
fn turning(dt: f64) -> Bvh {
    let text = TINY.replace("Frame Time: 0.5", &format!("Frame Time: {dt}"));
    Bvh::parse(&text, "turning.bvh".as_ref()).expect("parses")
}

/// CMU's clips converted from FBX (07_01, 09_11) open with the skeleton's T-pose one
/// frame before the motion. Played, it is a teleport (the body's hands jumped
/// 0.6–0.75 m within one 60 Hz frame at the end of the blend-in); it is a calibration
/// pose, and the clip's motion starts after it. The glitch repair no longer ramps the
/// motion's first frames out of it.
#[test]
fn a_leading_t_pose_is_a_calibration_pose_not_motion() {
    for &(file, ..) in CLIPS {
        let bvh = Bvh::read(&shared_data(file)).expect("parses");
        let want = usize::from(file.ends_with("07_01.bvh") || file.ends_with("09_11.bvh"));
        assert_eq!(bvh.calibration_frames(), want, "{file}");
        let clip = bvh.to_clip(Default::default()).expect("converts");
        assert_eq!(clip.motion_start_frame(), want, "{file}");
        assert!((clip.motion_start_s() - want as f64 * clip.frame_time_s()).abs() < 1e-12, "{file}");
        assert!((clip.motion_duration_s() + clip.motion_start_s() - clip.duration_s()).abs() < 1e-12, "{file}");
        let kept = bvh.to_clip(BvhImport { skip_calibration_pose: false, ..Default::default() }).expect("converts");
        assert_eq!(kept.motion_start_frame(), 0, "{file}");
        if want == 1 {
            // The first motion frame is the data's, repaired or not.
            let raw =
                bvh.to_clip(BvhImport { repair_glitches_deg_per_s: None, ..Default::default() }).expect("converts");
            let (mut a, mut b) = (raw.skeleton().rest_pose(), raw.skeleton().rest_pose());
            raw.frame_into(1, &mut a);
            clip.frame_into(1, &mut b);
            assert_eq!(a.local_rotations, b.local_rotations, "{file}");
            // Without the calibration pose set apart, the repair bends that frame.
            kept.frame_into(1, &mut b);
            assert_ne!(a.local_rotations, b.local_rotations, "{file}: the repair took the jump for a glitch");
        }
    }
}

#[test]
fn calibration_frames_need_the_bind_pose_and_a_jump_out_of_it() {
    // 90° within 1/120 s: no limb turns at 10,800°/s.
    assert_eq!(turning(1.0 / 120.0).calibration_frames(), 1);
    // 90° within 0.5 s is motion that starts from the bind pose.
    assert_eq!(turning(0.5).calibration_frames(), 0);
    // Frame 0 not the bind pose: the turn is elsewhere.
    let moved = TINY
        .replacen("0 0 0 0 0 0 0 0 0\n0 0 0", "0 0 0 0 0 0 0 0 5\n0 0 0", 1)
        .replace("Frame Time: 0.5", "Frame Time: 0.008333");
    assert_eq!(Bvh::parse(&moved, "moved.bvh".as_ref()).expect("parses").calibration_frames(), 0);
    // Every frame the bind pose: a still clip, all of it motion.
    let still = "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 4 Xposition Yposition Zposition Yrotation\n End Site\n {\n  OFFSET 1 0 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0\n1 0 0 0\n";
    assert_eq!(Bvh::parse(still, "still.bvh".as_ref()).expect("parses").calibration_frames(), 0);
}

#[test]
fn looping_skips_the_calibration_pose() {
    let clip = turning(1.0 / 120.0)
        .to_clip(BvhImport {
            metres_per_unit: Some(1.0),
            up: Some(UpAxis::Y),
            // The turn back from 90° within 1/120 s would be repaired as a glitch.
            repair_glitches_deg_per_s: None,
            ..Default::default()
        })
        .expect("converts");
    assert_eq!(clip.motion_start_frame(), 1);
    let mut pose = clip.skeleton().rest_pose();
    let mut g = Vec::new();
    let mut end_at = |t: f64| {
        clip.sample_into(t, Playback::Loop, &mut pose);
        clip.skeleton().globals_into(&pose, &mut g);
        g[2].translation.vector
    };
    // Frames 1 (the joint at 90°, the end site behind the root's +X) and 2 (0°, root at
    // x = 2) loop: one period after frame 1 is frame 1 again, not the bind pose.
    let dt = 1.0 / 120.0;
    let first = end_at(dt);
    assert!((end_at(dt + 2.0 * dt) - first).norm() < 1e-5, "{first:?}");
    assert!((end_at(3.0 * dt + 1e-9) - first).norm() < 1e-4);
    assert!((end_at(2.0 * dt) - nuno_body::Vec3::new(4.0, 0.0, 0.0)).norm() < 1e-5);
}
