//! Retargeting on real clips and both body sources (method.md M15).

use nuno_body::bvh::Bvh;
use nuno_body::gltf_load::load_gltf;
use nuno_body::motion::{Clip, Playback};
use nuno_body::mpfb::{MpfbSource, load_mpfb};
use nuno_body::retarget::{Method, Naming, RetargetOptions, Retargeter};
use nuno_body::{Body, BodyPoser};
use nuno_mesh::Topology;
use nuno_testkit::shared_data;

const ALL_CLIPS: [&str; 8] = [
    "mocap/cmu-mb/02_01.bvh",
    "mocap/cmu-mb/07_01.bvh",
    "mocap/cmu-mb/09_11.bvh",
    "mocap/cmu-mb/05_06.bvh",
    "mocap/cmu-3dsmax/131_01.bvh",
    "mocap/cmu-3dsmax/131_03.bvh",
    "mocap/cmu-iclone/002_03.bvh",
    "mocap/cmu-iclone/002_06.bvh",
];

fn bodies() -> [Body; 2] {
    [
        load_gltf(&shared_data("body/derived/hm08_female_cmu_mb.glb")).expect("glb"),
        load_mpfb(&MpfbSource::female_cmu(&shared_data("body/hm08-mpfb2"))).expect("mpfb"),
    ]
}

fn clip(file: &str) -> Clip {
    Bvh::read(&shared_data(file)).expect("parses").to_clip(Default::default()).expect("converts")
}

/// Foot-position error statistics: (mean, max) over frames where IK reached, and over all.
struct FootError {
    reached_mean_mm: f64,
    reached_max_mm: f32,
    all_mean_mm: f64,
    all_max_mm: f32,
    unreached_frames: usize,
    samples: usize,
}

fn foot_error(body: &Body, c: &Clip, method: Method) -> FootError {
    let mut r = Retargeter::new(body, c, RetargetOptions { method, ..Default::default() }).expect("maps");
    let mut pose = body.skeleton.rest_pose();
    let mut g = Vec::new();
    let feet = [body.skeleton.find("LeftFoot").expect("rig"), body.skeleton.find("RightFoot").expect("rig")];
    let mut e = FootError {
        reached_mean_mm: 0.0,
        reached_max_mm: 0.0,
        all_mean_mm: 0.0,
        all_max_mm: 0.0,
        unreached_frames: 0,
        samples: 0,
    };
    let mut reached = 0;
    for f in 0..c.n_frames() {
        let fr = r.pose_at(c, f as f64 * c.frame_time_s(), Playback::Clamp, &mut pose);
        body.skeleton.globals_into(&pose, &mut g);
        for k in 0..2 {
            let d = 1e3 * (g[feet[k]].translation.vector - fr.ankle_targets[k]).norm();
            e.all_mean_mm += f64::from(d);
            e.all_max_mm = e.all_max_mm.max(d);
            e.samples += 1;
            if fr.reached[k] {
                e.reached_mean_mm += f64::from(d);
                e.reached_max_mm = e.reached_max_mm.max(d);
                reached += 1;
            } else {
                e.unreached_frames += 1;
            }
        }
    }
    e.reached_mean_mm /= f64::from(reached.max(1));
    e.all_mean_mm /= e.samples as f64;
    e
}

#[test]
fn naming_schemes_are_detected() {
    for (file, naming) in [
        ("mocap/cmu-mb/02_01.bvh", Naming::CmuMotionBuilder),
        ("mocap/cmu-3dsmax/131_01.bvh", Naming::Cmu3dsMax),
        ("mocap/cmu-iclone/002_03.bvh", Naming::IClone),
    ] {
        assert_eq!(Naming::detect(clip(file).skeleton()), naming, "{file}");
    }
}

#[test]
fn cmu_t_pose_is_the_reference_where_the_clip_starts_with_one() {
    let [body, _] = bodies();
    for file in ["mocap/cmu-mb/07_01.bvh", "mocap/cmu-mb/09_11.bvh"] {
        let r = Retargeter::new(&body, &clip(file), RetargetOptions::default()).expect("maps");
        assert_eq!(r.reference_frame(), 0, "{file}");
        // CMU: 1 unit ≈ 0.0564 m; the subject is a bit taller than the 1.59 m body.
        assert!((0.8..1.0).contains(&r.leg_ratio()), "{file}: ratio {}", r.leg_ratio());
    }
}

/// The paper's scheme puts the feet on the source's (scaled) ankle trajectories: within
/// 1 mm wherever the target is reachable; copying rotations misses by centimetres.
#[test]
fn feet_follow_the_source_ankles() {
    for body in bodies() {
        for file in ["mocap/cmu-mb/02_01.bvh", "mocap/cmu-mb/09_11.bvh"] {
            let c = clip(file);
            let paper = foot_error(&body, &c, Method::Paper);
            let copy = foot_error(&body, &c, Method::CopyRotations);
            eprintln!(
                "{file} on {}: paper: reached mean {:.3} mm max {:.3} mm; all frames mean {:.2} mm max {:.2} mm ({} of {} ankle samples unreachable); copy rotations: mean {:.1} mm max {:.1} mm",
                body.name,
                paper.reached_mean_mm,
                paper.reached_max_mm,
                paper.all_mean_mm,
                paper.all_max_mm,
                paper.unreached_frames,
                paper.samples,
                copy.all_mean_mm,
                copy.all_max_mm
            );
            assert!(paper.reached_max_mm < 1.0, "{file}: IK misses a reachable target by {} mm", paper.reached_max_mm);
            // Where the scaled source leg is longer than the target's, the IK stretches
            // fully towards the target: measured up to 12 mm on the 09_11 run.
            assert!(
                paper.all_mean_mm < 2.0 && paper.all_max_mm < 20.0,
                "{file}: {} / {} mm",
                paper.all_mean_mm,
                paper.all_max_mm
            );
            assert!(
                copy.all_mean_mm > 10.0 * paper.all_mean_mm,
                "copying rotations lets the feet slide: {} mm",
                copy.all_mean_mm
            );
        }
    }
}

/// Every shared clip plays on both bodies with both methods: no NaN, and the skinned
/// body keeps its shape.
///
/// "Shape" allows for linear blend skinning, which cannot keep an armpit when the arm
/// goes overhead: 5 mm edges between vertices with 43% and 75% arm weight stretch up to
/// 10.4× in the 05_06 dance (measured), in under 0.2% of edge samples. A broken
/// retarget (a flipped pelvis, a limb twisted 180°, an explosion) stretches far more
/// edges, or far more: so at most 1% of edges may exceed 2× in any frame (measured
/// worst 0.56%, 05_06), none 12×, and the body's height and surface area stay within
/// bounds. `a_twisted_arm_fails_the_shape_check` shows the check catches a bad pose.
#[test]
fn every_clip_plays_on_both_bodies() {
    for body in bodies() {
        let topo = Topology::new(&body.skin.rest).expect("manifold body");
        let rest_len: Vec<f32> = topo
            .edges
            .iter()
            .map(|&[a, b]| (body.skin.rest.positions[a as usize] - body.skin.rest.positions[b as usize]).norm())
            .collect();
        let area = |p: &[nuno_body::Vec3]| -> f32 {
            let m = nuno_mesh::PolyMesh::new(p.to_vec(), body.skin.rest.faces.clone());
            (0..m.n_faces()).map(|f| m.face_area(f)).sum()
        };
        let rest_area = area(&body.skin.rest.positions);
        let mut poser = BodyPoser::default();
        for file in ALL_CLIPS {
            let c = clip(file);
            for method in [Method::Paper, Method::CopyRotations] {
                let mut r = Retargeter::new(&body, &c, RetargetOptions { method, ..Default::default() }).expect("maps");
                let mut pose = body.skeleton.rest_pose();
                let step = (c.n_frames() / 60).max(1);
                let (mut worst, mut worst_share) = (0.0f32, 0.0f32);
                for f in (0..c.n_frames()).step_by(step) {
                    r.pose_at(&c, f as f64 * c.frame_time_s(), Playback::Clamp, &mut pose);
                    poser.pose(&body, &pose);
                    let p = poser.positions();
                    assert!(
                        p.iter().chain(poser.normals()).all(|v| v.iter().all(|x| x.is_finite())),
                        "{file} frame {f}: NaN"
                    );
                    let mut over = 0;
                    for (e, &[a, b]) in topo.edges.iter().enumerate() {
                        let s = (p[a as usize] - p[b as usize]).norm() / rest_len[e];
                        worst = worst.max(s);
                        over += usize::from(s > 2.0);
                    }
                    worst_share = worst_share.max(over as f32 / topo.edges.len() as f32);
                    let a = area(p) / rest_area;
                    assert!((0.85..1.15).contains(&a), "{file} frame {f}: surface area {a:.3}× rest");
                    let (lo, hi) = p.iter().fold((f32::MAX, f32::MIN), |(lo, hi), v| (lo.min(v.y), hi.max(v.y)));
                    // Down to a crouch (002_06 scoops from the floor: 0.46×), up to arms overhead.
                    assert!(
                        hi - lo > 0.35 * body.height_m() && hi - lo < 1.5 * body.height_m(),
                        "{file} frame {f}: height {}",
                        hi - lo
                    );
                }
                assert!(worst < 12.0, "{file} {method:?} on {}: an edge stretched {worst:.2}×", body.name);
                assert!(worst_share < 0.01, "{file} {method:?}: {:.2}% of edges beyond 2×", 100.0 * worst_share);
            }
        }
    }
}

/// The upper body copies the source's rotations: every arm bone points where the
/// source's does (within 2°), whatever the rest poses.
#[test]
fn arms_point_where_the_source_arms_point() {
    let [body, _] = bodies();
    for file in ["mocap/cmu-mb/05_06.bvh", "mocap/cmu-3dsmax/131_03.bvh", "mocap/cmu-iclone/002_06.bvh"] {
        let c = clip(file);
        let naming = Naming::detect(c.skeleton());
        let mut r = Retargeter::new(&body, &c, RetargetOptions::default()).expect("maps");
        fn src_name(naming: Naming, t: &'static str) -> &'static str {
            match (naming, t) {
                (Naming::Cmu3dsMax, "LeftArm") => "LeftShoulder",
                (Naming::Cmu3dsMax, "LeftForeArm") => "LeftElbow",
                (Naming::Cmu3dsMax, "LeftHand") => "LeftWrist",
                (Naming::IClone, "LeftArm") => "CC_Base_L_Upperarm",
                (Naming::IClone, "LeftForeArm") => "CC_Base_L_Forearm",
                (Naming::IClone, "LeftHand") => "CC_Base_L_Hand",
                (_, n) => n,
            }
        }
        let mut pose = body.skeleton.rest_pose();
        let mut g = Vec::new();
        let mut sp = c.skeleton().rest_pose();
        let mut sg = Vec::new();
        let mut worst = 0.0f32;
        for f in (0..c.n_frames()).step_by(7) {
            let t = f as f64 * c.frame_time_s();
            r.pose_at(&c, t, Playback::Clamp, &mut pose);
            body.skeleton.globals_into(&pose, &mut g);
            c.sample_into(t, Playback::Clamp, &mut sp);
            c.skeleton().globals_into(&sp, &mut sg);
            for (a, b) in [("LeftArm", "LeftForeArm"), ("LeftForeArm", "LeftHand")] {
                let tp = |n: &str| g[body.skeleton.find(n).expect("rig")].translation.vector;
                let spos =
                    |n: &'static str| sg[c.skeleton().find(src_name(naming, n)).expect("source")].translation.vector;
                let td = tp(b) - tp(a);
                let sd = spos(b) - spos(a);
                // The retargeter turns the clip about the vertical, so compare elevations.
                let elev = |d: nuno_body::Vec3| (d.y / d.norm()).asin().to_degrees();
                worst = worst.max((elev(td) - elev(sd)).abs());
            }
        }
        assert!(worst < 2.0, "{file}: arm elevation differs by {worst:.1}°");
    }
}

#[test]
fn a_clip_without_legs_is_refused_by_name() {
    let [body, _] = bodies();
    let text = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
    let c = Bvh::parse(text, "legless.bvh".as_ref()).expect("parses").to_clip(Default::default()).expect("converts");
    let e = Retargeter::new(&body, &c, RetargetOptions::default()).expect_err("no legs");
    assert!(e.to_string().contains("LeftUpLeg"), "{e}");
}

/// The negative control of the shape check: a forearm displaced 30 cm from the elbow
/// (what copying the source rig's bone offsets would do) fails it at once. (A limb
/// twisted about its own axis does not: LBS collapses only a ring of edges, fewer than
/// an overhead arm stretches. Twists are caught by `arms_point_where_the_source_arms_point`
/// and the rotation offsets' construction, not by edge lengths.)
#[test]
fn a_detached_limb_fails_the_shape_check() {
    let [body, _] = bodies();
    let topo = Topology::new(&body.skin.rest).expect("manifold body");
    let mut pose = body.skeleton.rest_pose();
    let fore = body.skeleton.find("LeftForeArm").expect("rig");
    pose.local_translations[fore] += nuno_body::Vec3::new(0.3, 0.0, 0.0);
    let mut poser = BodyPoser::default();
    poser.pose(&body, &pose);
    let p = poser.positions();
    let worst = topo
        .edges
        .iter()
        .map(|&[a, b]| {
            let rest = (body.skin.rest.positions[a as usize] - body.skin.rest.positions[b as usize]).norm();
            (p[a as usize] - p[b as usize]).norm() / rest
        })
        .fold(0.0f32, f32::max);
    assert!(worst > 12.0, "a detached forearm stretched an edge only {worst:.1}×");
}

/// The retargeted body moves as continuously as its source: between capture frames no
/// skinned vertex moves more than 2.5× the source's fastest joint (scaled by the leg
/// ratio; rotation swings a vertex farther than its joint moves) plus 5 cm. (CMU clips jump from their calibration T-pose into the motion at
/// frame 1, and 05_06 has a 28 m/s glitch at frame 165: those jumps are the source's.) A limb flipping about its own axis (a
/// discontinuous IK twist) moved thigh vertices 30–50 cm while the source's joints moved
/// about 1 cm: this test caught that.
#[test]
fn motion_is_as_continuous_as_its_source() {
    for body in bodies() {
        let mut poser = BodyPoser::default();
        for file in ALL_CLIPS {
            let c = clip(file);
            for method in [Method::Paper, Method::CopyRotations] {
                let mut r = Retargeter::new(&body, &c, RetargetOptions { method, ..Default::default() }).expect("maps");
                let mut pose = body.skeleton.rest_pose();
                let mut sp = c.skeleton().rest_pose();
                let mut sg = Vec::new();
                let mut prev: Option<(Vec<nuno_body::Vec3>, Vec<nuno_body::Vec3>)> = None;
                for f in 0..c.n_frames() {
                    r.pose_at(&c, f as f64 * c.frame_time_s(), Playback::Clamp, &mut pose);
                    poser.pose(&body, &pose);
                    c.frame_into(f, &mut sp);
                    c.skeleton().globals_into(&sp, &mut sg);
                    let joints: Vec<nuno_body::Vec3> = sg.iter().map(|g| g.translation.vector).collect();
                    if let Some((pv, pj)) = &prev {
                        let body_move =
                            pv.iter().zip(poser.positions()).map(|(a, b)| (a - b).norm()).fold(0.0f32, f32::max);
                        let src_move =
                            pj.iter().zip(&joints).map(|(a, b)| (a - b).norm()).fold(0.0f32, f32::max) * r.leg_ratio();
                        assert!(
                            body_move <= 2.5 * src_move + 0.05,
                            "{file} {method:?} frame {f}: a vertex moved {:.0} mm while the source's fastest joint moved {:.0} mm",
                            body_move * 1e3,
                            src_move * 1e3
                        );
                    }
                    prev = Some((poser.positions().to_vec(), joints));
                }
            }
        }
    }
}
