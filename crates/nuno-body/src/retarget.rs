//! Mapping motion capture onto the body rig (method.md M15).
//!
//! The user's skeleton differs from the character's, so copying joint angles moves the
//! character unnaturally. The paper maps the **pelvis** position/orientation and both
//! **ankles'** positions/orientations onto the character and solves the legs by
//! inverse kinematics; the upper body copies joint rotations. [`Method::Paper`] does
//! that; [`Method::CopyRotations`] copies every rotation, for comparison.
//!
//! # How rotations are copied across different rest poses
//! CMU clips start in a T-pose, the MakeHuman rig rests in an A-pose, and the iClone
//! exports' zero pose is not a pose at all (every bone along +Y). So no rest pose is
//! trusted. Instead:
//! 1. A **reference frame** of the clip is chosen: the most T-pose-like one (arms
//!    horizontal, legs vertical). For the CMU clips that is frame 0.
//! 2. The rig is posed to match the source in that frame: the pelvis by a full frame
//!    (spine up and hip-to-hip across), the arm and leg bones by the smallest rotation
//!    onto the source's bone **direction**; every other bone keeps its rest orientation
//!    relative to its parent (rigs place clavicles and spine joints differently, so
//!    matching those would distort the pose). That gives the target's reference pose.
//! 3. Per mapped bone, the constant offset `C = Q_source,ref⁻¹ · Q_target,ref` is kept;
//!    at any time the target's global rotation is `Q_source(t) · C`. Unmapped target
//!    bones keep their reference rotation relative to their parent. Unmapped source
//!    bones (twist bones) are composed into their children's globals, so nothing is lost.
//!
//! # Scale and placement
//! Root motion and ankle trajectories are the source's **displacements from the
//! reference frame**, scaled by the leg-length ratio (target / source), added to the
//! target's rest positions; the source's unit therefore cancels. With `yaw_align` (the
//! default) the whole clip is turned about the vertical so that the character faces
//! its rest direction (+Z) in the reference frame.

use nalgebra::UnitQuaternion;

use crate::ik::{align_frames, solve_two_bone};

use crate::motion::{Clip, Playback};
use crate::{Body, BodyError, Pose, Vec3};

/// A joint-naming scheme of motion-capture skeletons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Naming {
    /// cgspeed's MotionBuilder-friendly CMU conversion (2010): `Hips`, `LeftUpLeg`, …
    CmuMotionBuilder,
    /// The 3dsMax-friendly CMU conversion: `LeftHip`, `LeftKnee`, `Chest`, …
    Cmu3dsMax,
    /// iClone / Character Creator: `CC_Base_*`, with twist bones.
    IClone,
}

/// The joint pairs (target rig name, source name) of each scheme. The target is the
/// CMU-named MakeHuman rig (`rig.cmu_mb`).
fn pairs(naming: Naming) -> &'static [(&'static str, &'static str)] {
    match naming {
        Naming::CmuMotionBuilder => &[
            ("Hips", "Hips"),
            ("LHipJoint", "LHipJoint"),
            ("LeftUpLeg", "LeftUpLeg"),
            ("LeftLeg", "LeftLeg"),
            ("LeftFoot", "LeftFoot"),
            ("LeftToeBase", "LeftToeBase"),
            ("RHipJoint", "RHipJoint"),
            ("RightUpLeg", "RightUpLeg"),
            ("RightLeg", "RightLeg"),
            ("RightFoot", "RightFoot"),
            ("RightToeBase", "RightToeBase"),
            ("LowerBack", "LowerBack"),
            ("Spine", "Spine"),
            ("Spine1", "Spine1"),
            ("Neck", "Neck"),
            ("Neck1", "Neck1"),
            ("Head", "Head"),
            ("LeftShoulder", "LeftShoulder"),
            ("LeftArm", "LeftArm"),
            ("LeftForeArm", "LeftForeArm"),
            ("LeftHand", "LeftHand"),
            ("LeftFingerBase", "LeftFingerBase"),
            ("LeftHandFinger1", "LeftHandIndex1"),
            ("LThumb", "LThumb"),
            ("RightShoulder", "RightShoulder"),
            ("RightArm", "RightArm"),
            ("RightForeArm", "RightForeArm"),
            ("RightHand", "RightHand"),
            ("RightFingerBase", "RightFingerBase"),
            ("RightHandFinger1", "RightHandIndex1"),
            ("RThumb", "RThumb"),
        ],
        Naming::Cmu3dsMax => &[
            ("Hips", "Hips"),
            ("LHipJoint", "LHipJoint"),
            ("LeftUpLeg", "LeftHip"),
            ("LeftLeg", "LeftKnee"),
            ("LeftFoot", "LeftAnkle"),
            ("LeftToeBase", "LeftToe"),
            ("RHipJoint", "RHipJoint"),
            ("RightUpLeg", "RightHip"),
            ("RightLeg", "RightKnee"),
            ("RightFoot", "RightAnkle"),
            ("RightToeBase", "RightToe"),
            ("LowerBack", "lowerback"),
            ("Spine", "Chest"),
            ("Spine1", "Chest2"),
            ("Neck", "lowerneck"),
            ("Neck1", "Neck"),
            ("Head", "Head"),
            ("LeftShoulder", "LeftCollar"),
            ("LeftArm", "LeftShoulder"),
            ("LeftForeArm", "LeftElbow"),
            ("LeftHand", "LeftWrist"),
            ("LeftFingerBase", "lhand"),
            ("LeftHandFinger1", "LFingers"),
            ("LThumb", "LThumb"),
            ("RightShoulder", "RightCollar"),
            ("RightArm", "RightShoulder"),
            ("RightForeArm", "RightElbow"),
            ("RightHand", "RightWrist"),
            ("RightFingerBase", "rhand"),
            ("RightHandFinger1", "RFingers"),
            ("RThumb", "RThumb"),
        ],
        Naming::IClone => &[
            ("Hips", "CC_Base_Hip"),
            ("LeftUpLeg", "CC_Base_L_Thigh"),
            ("LeftLeg", "CC_Base_L_Calf"),
            ("LeftFoot", "CC_Base_L_Foot"),
            ("LeftToeBase", "CC_Base_L_ToeBase"),
            ("RightUpLeg", "CC_Base_R_Thigh"),
            ("RightLeg", "CC_Base_R_Calf"),
            ("RightFoot", "CC_Base_R_Foot"),
            ("RightToeBase", "CC_Base_R_ToeBase"),
            ("LowerBack", "CC_Base_Waist"),
            ("Spine", "CC_Base_Spine01"),
            ("Spine1", "CC_Base_Spine02"),
            ("Neck", "CC_Base_NeckTwist01"),
            ("Neck1", "CC_Base_NeckTwist02"),
            ("Head", "CC_Base_Head"),
            ("LeftShoulder", "CC_Base_L_Clavicle"),
            ("LeftArm", "CC_Base_L_Upperarm"),
            ("LeftForeArm", "CC_Base_L_Forearm"),
            ("LeftHand", "CC_Base_L_Hand"),
            ("LeftFingerBase", "CC_Base_L_Mid1"),
            ("LeftHandFinger1", "CC_Base_L_Mid2"),
            ("LThumb", "CC_Base_L_Thumb1"),
            ("RightShoulder", "CC_Base_R_Clavicle"),
            ("RightArm", "CC_Base_R_Upperarm"),
            ("RightForeArm", "CC_Base_R_Forearm"),
            ("RightHand", "CC_Base_R_Hand"),
            ("RightFingerBase", "CC_Base_R_Mid1"),
            ("RightHandFinger1", "CC_Base_R_Mid2"),
            ("RThumb", "CC_Base_R_Thumb1"),
        ],
    }
}

/// Finger and thumb joints of the target rig. CMU captures do not measure fingers (the
/// markers sit on the back of the hand) and the rigs' hand conventions differ, so by
/// default these keep their reference pose relative to the hand
/// ([`RetargetOptions::fingers`]).
const FINGERS: [&str; 6] =
    ["LeftFingerBase", "LeftHandFinger1", "LThumb", "RightFingerBase", "RightHandFinger1", "RThumb"];

/// Limb joints whose direction is matched to the source in the reference pose: where
/// the rest poses differ (A-pose arms against T-pose arms). Every other bone keeps its
/// rest orientation relative to its parent there: matching a clavicle or a spine
/// segment to a rig whose joints sit elsewhere shrugs the shoulders (by 35° for the CMU
/// clavicle on the MakeHuman rig, measured).
const DIRECTION_MATCHED: [&str; 8] =
    ["LeftArm", "LeftForeArm", "RightArm", "RightForeArm", "LeftUpLeg", "LeftLeg", "RightUpLeg", "RightLeg"];

/// Target joints every mapping must provide (pelvis, legs, neck for the up axis).
const REQUIRED: [&str; 8] = ["Hips", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot", "Neck"];

impl Naming {
    /// All schemes.
    pub const ALL: [Naming; 3] = [Naming::CmuMotionBuilder, Naming::Cmu3dsMax, Naming::IClone];

    /// The scheme whose source names match most joints of `source` (by name).
    pub fn detect(source: &crate::Skeleton) -> Naming {
        Naming::ALL
            .into_iter()
            .max_by_key(|n| pairs(*n).iter().filter(|(_, s)| source.find(s).is_some()).count())
            .unwrap_or(Naming::CmuMotionBuilder)
    }
}

/// How the legs are driven.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// The paper's: pelvis and ankles from the source, legs by two-bone IK with the
    /// source's knee direction, everything else by copied rotations.
    #[default]
    Paper,
    /// Every mapped rotation copied, root motion scaled; legs not solved.
    CopyRotations,
}

/// Options of a [`Retargeter`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RetargetOptions {
    /// Leg handling.
    pub method: Method,
    /// Naming of the source; `None` detects it.
    pub naming: Option<Naming>,
    /// Turn the clip so the character faces its rest direction at the reference frame.
    pub yaw_align: bool,
    /// The reference frame; `None` picks the most T-pose-like one.
    pub reference_frame: Option<usize>,
    /// Copy finger and thumb rotations too. Default off: copied CMU thumbs tear the
    /// skinned hand (an edge between thumb and palm stretched 5.6× on 02_01).
    pub fingers: bool,
}

impl Default for RetargetOptions {
    fn default() -> Self {
        RetargetOptions { method: Method::Paper, naming: None, yaw_align: true, reference_frame: None, fingers: false }
    }
}

#[derive(Clone, Copy, Debug)]
struct Leg {
    t: [usize; 3],
    s: [usize; 3],
    upper: f32,
    lower: f32,
    rest_thigh: Vec3,
    rest_shin: Vec3,
    source_ankle_ref: Vec3,
    target_ankle_ref: Vec3,
}

/// What one retargeted frame did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RetargetFrame {
    /// Where each ankle (left, right) was sent (m, body frame).
    pub ankle_targets: [Vec3; 2],
    /// Whether the IK reached each (always true for `CopyRotations`, which has no IK).
    pub reached: [bool; 2],
}

/// Maps a clip's skeleton onto a body's rig; see the module docs.
#[derive(Clone, Debug)]
pub struct Retargeter {
    method: Method,
    naming: Naming,
    reference_frame: usize,
    map: Vec<Option<usize>>,
    offset: Vec<UnitQuaternion<f32>>,
    yaw: UnitQuaternion<f32>,
    ratio: f32,
    hips: (usize, usize),
    source_hips_ref: Vec3,
    target_hips_rest: Vec3,
    legs: [Leg; 2],
    target_parents: Vec<Option<usize>>,
    target_rest_rot: Vec<UnitQuaternion<f32>>,
    target_rest_local_t: Vec<Vec3>,
    // Reused buffers.
    source_pose: Pose,
    source_globals: Vec<nalgebra::Isometry3<f32>>,
    rot: Vec<UnitQuaternion<f32>>,
    pos: Vec<Vec3>,
}

fn idx(sk: &crate::Skeleton, name: &str, what: &str) -> Result<usize, BodyError> {
    sk.find(name).ok_or_else(|| BodyError::Retarget(format!("{what} has no joint {name:?}")))
}

fn mean(points: impl Iterator<Item = Vec3>) -> Option<Vec3> {
    let (s, n) = points.fold((Vec3::zeros(), 0), |(s, n), p| (s + p, n + 1));
    (n > 0).then(|| s / n as f32)
}

impl Retargeter {
    /// Prepares the mapping of `clip` onto `body`.
    pub fn new(body: &Body, clip: &Clip, options: RetargetOptions) -> Result<Retargeter, BodyError> {
        let src = clip.skeleton();
        let tgt = &body.skeleton;
        let naming = options.naming.unwrap_or_else(|| Naming::detect(src));
        let mut map = vec![None; tgt.len()];
        for (t, s) in pairs(naming) {
            if !options.fingers && FINGERS.contains(t) {
                continue;
            }
            if let (Some(ti), Some(si)) = (tgt.find(t), src.find(s)) {
                map[ti] = Some(si);
            }
        }
        let missing: Vec<&str> =
            REQUIRED.iter().copied().filter(|n| tgt.find(n).and_then(|t| map[t]).is_none()).collect();
        if !missing.is_empty() {
            return Err(BodyError::Retarget(format!(
                "clip {} ({naming:?} naming) lacks joints for {missing:?}",
                clip.name()
            )));
        }
        let m = |name: &str| -> Result<(usize, usize), BodyError> {
            let t = idx(tgt, name, "the body")?;
            let s = map[t].ok_or_else(|| BodyError::Retarget(format!("no source joint for {name}")))?;
            Ok((t, s))
        };

        // Source positions/rotations per frame (body frame, metres).
        let mut pose = src.rest_pose();
        let mut g = Vec::new();
        let mut frame_globals = |f: usize, g: &mut Vec<nalgebra::Isometry3<f32>>| {
            clip.frame_into(f, &mut pose);
            src.globals_into(&pose, g);
        };
        let dir = |g: &[nalgebra::Isometry3<f32>], a: usize, b: usize| {
            (g[b].translation.vector - g[a].translation.vector).try_normalize(1e-9).unwrap_or_else(Vec3::zeros)
        };
        let limbs: Vec<(usize, usize, bool)> = [
            ("LeftArm", "LeftForeArm", true),
            ("LeftForeArm", "LeftHand", true),
            ("RightArm", "RightForeArm", true),
            ("RightForeArm", "RightHand", true),
            ("LeftUpLeg", "LeftLeg", false),
            ("LeftLeg", "LeftFoot", false),
            ("RightUpLeg", "RightLeg", false),
            ("RightLeg", "RightFoot", false),
        ]
        .iter()
        .filter_map(|(a, b, arm)| Some((m(a).ok()?.1, m(b).ok()?.1, *arm)))
        .collect();
        let reference_frame = match options.reference_frame {
            Some(f) if f < clip.n_frames() => f,
            Some(f) => {
                return Err(BodyError::Retarget(format!("reference frame {f} of {} frames", clip.n_frames())));
            }
            None => {
                // Lower is more T-pose-like: arms level, legs hanging straight down.
                let mut best = (f32::INFINITY, 0);
                let step = (clip.n_frames() / 400).max(1);
                for f in (0..clip.n_frames()).step_by(step) {
                    frame_globals(f, &mut g);
                    let s: f32 = limbs
                        .iter()
                        .map(|&(a, b, arm)| if arm { dir(&g, a, b).y.abs() } else { 1.0 + dir(&g, a, b).y })
                        .sum();
                    if s < best.0 {
                        best = (s, f);
                    }
                }
                best.1
            }
        };
        frame_globals(reference_frame, &mut g);

        let (hips_t, hips_s) = m("Hips")?;
        let (lul_t, lul_s) = m("LeftUpLeg")?;
        let (rul_t, rul_s) = m("RightUpLeg")?;
        let (neck_t, neck_s) = m("Neck")?;
        let sp = |j: usize| g[j].translation.vector;
        // Yaw: the source's facing (across × up) in the reference frame onto +Z.
        let yaw = if options.yaw_align {
            let across = sp(lul_s) - sp(rul_s);
            let facing = across.cross(&Vec3::y());
            let flat = Vec3::new(facing.x, 0.0, facing.z);
            UnitQuaternion::rotation_between(&flat, &Vec3::z()).unwrap_or_else(UnitQuaternion::identity)
        } else {
            UnitQuaternion::identity()
        };
        let ps: Vec<Vec3> = g.iter().map(|x| yaw * x.translation.vector).collect();
        let qs: Vec<UnitQuaternion<f32>> = g.iter().map(|x| yaw * x.rotation).collect();

        // The target's reference pose, top-down.
        let pt: Vec<Vec3> = (0..tgt.len()).map(|j| tgt.rest_position(j)).collect();
        let qt_rest: Vec<UnitQuaternion<f32>> = tgt.rest_global().iter().map(|x| x.rotation).collect();
        let mut qt_ref = qt_rest.clone();
        for j in 0..tgt.len() {
            if j == hips_t {
                let r = align_frames(
                    pt[neck_t] - pt[hips_t],
                    pt[lul_t] - pt[rul_t],
                    ps[neck_s] - ps[hips_s],
                    ps[lul_s] - ps[rul_s],
                );
                qt_ref[j] = r * qt_rest[j];
                continue;
            }
            let delta = match tgt.parents()[j] {
                Some(p) => qt_ref[p] * qt_rest[p].inverse(),
                None => UnitQuaternion::identity(),
            };
            qt_ref[j] = delta * qt_rest[j];
            let Some(sj) = map[j] else { continue };
            if !DIRECTION_MATCHED.contains(&tgt.names()[j].as_str()) {
                continue;
            }
            let kids: Vec<usize> = tgt.children(j).filter(|&c| map[c].is_some()).collect();
            let (Some(ct), Some(cs)) =
                (mean(kids.iter().map(|&c| pt[c])), mean(kids.iter().filter_map(|&c| map[c]).map(|c| ps[c])))
            else {
                continue;
            };
            let cur = delta * (ct - pt[j]);
            let want = cs - ps[sj];
            if cur.norm() > 1e-6
                && want.norm() > 1e-6
                && let Some(q) = UnitQuaternion::rotation_between(&cur, &want)
            {
                qt_ref[j] = q * qt_ref[j];
            }
        }
        // Joint positions of the target's reference pose (root where it rests).
        let mut pt_ref: Vec<Vec3> = Vec::with_capacity(tgt.len());
        for j in 0..tgt.len() {
            pt_ref.push(match tgt.parents()[j] {
                Some(p) => pt_ref[p] + qt_ref[p] * tgt.rest_local()[j].translation.vector,
                None => pt[j],
            });
        }
        let offset: Vec<UnitQuaternion<f32>> = (0..tgt.len())
            .map(|j| match (map[j], tgt.parents()[j]) {
                (Some(s), _) => qs[s].inverse() * qt_ref[j],
                (None, Some(p)) => qt_ref[p].inverse() * qt_ref[j],
                (None, None) => qt_ref[j],
            })
            .collect();

        let leg = |side: &str| -> Result<Leg, BodyError> {
            let (h, hs) = m(&format!("{side}UpLeg"))?;
            let (k, ks) = m(&format!("{side}Leg"))?;
            let (a, as_) = m(&format!("{side}Foot"))?;
            Ok(Leg {
                t: [h, k, a],
                s: [hs, ks, as_],
                upper: (pt[k] - pt[h]).norm(),
                lower: (pt[a] - pt[k]).norm(),
                rest_thigh: pt[k] - pt[h],
                rest_shin: pt[a] - pt[k],
                source_ankle_ref: ps[as_],
                target_ankle_ref: pt_ref[a],
            })
        };
        let legs = [leg("Left")?, leg("Right")?];
        let source_leg: f32 =
            legs.iter().map(|l| (ps[l.s[1]] - ps[l.s[0]]).norm() + (ps[l.s[2]] - ps[l.s[1]]).norm()).sum();
        let target_leg: f32 = legs.iter().map(|l| l.upper + l.lower).sum();
        if !(source_leg > 1e-6) {
            return Err(BodyError::Retarget(format!("clip {}: the source legs have no length", clip.name())));
        }
        Ok(Retargeter {
            method: options.method,
            naming,
            reference_frame,
            map,
            offset,
            yaw,
            ratio: target_leg / source_leg,
            hips: (hips_t, hips_s),
            source_hips_ref: ps[hips_s],
            target_hips_rest: pt[hips_t],
            legs,
            target_parents: tgt.parents().to_vec(),
            target_rest_rot: qt_rest,
            target_rest_local_t: tgt.rest_local().iter().map(|x| x.translation.vector).collect(),
            source_pose: src.rest_pose(),
            source_globals: Vec::new(),
            rot: Vec::new(),
            pos: Vec::new(),
        })
    }

    /// The naming scheme in use.
    pub fn naming(&self) -> Naming {
        self.naming
    }

    /// The reference frame in use.
    pub fn reference_frame(&self) -> usize {
        self.reference_frame
    }

    /// Target leg length / source leg length.
    pub fn leg_ratio(&self) -> f32 {
        self.ratio
    }

    /// The body pose at clip time `t_s`, into `out`.
    pub fn pose_at(&mut self, clip: &Clip, t_s: f64, playback: Playback, out: &mut Pose) -> RetargetFrame {
        clip.sample_into(t_s, playback, &mut self.source_pose);
        clip.skeleton().globals_into(&self.source_pose, &mut self.source_globals);
        let yaw = self.yaw;
        let sq = |s: usize, g: &[nalgebra::Isometry3<f32>]| yaw * g[s].rotation;
        let spos = |s: usize, g: &[nalgebra::Isometry3<f32>]| yaw * g[s].translation.vector;
        let n = self.map.len();
        self.rot.clear();
        for j in 0..n {
            let q = match (self.map[j], self.target_parents[j]) {
                (Some(s), _) => sq(s, &self.source_globals) * self.offset[j],
                (None, Some(p)) => self.rot[p] * self.offset[j],
                (None, None) => self.offset[j],
            };
            self.rot.push(q);
        }
        let (hips_t, hips_s) = self.hips;
        let root = self.target_hips_rest + self.ratio * (spos(hips_s, &self.source_globals) - self.source_hips_ref);
        let mut frame = RetargetFrame { reached: [true; 2], ..Default::default() };
        for (k, leg) in self.legs.iter().enumerate() {
            frame.ankle_targets[k] =
                leg.target_ankle_ref + self.ratio * (spos(leg.s[2], &self.source_globals) - leg.source_ankle_ref);
        }
        if self.method == Method::Paper {
            self.positions(root, hips_t);
            for (k, leg) in self.legs.iter().enumerate() {
                let [h, kn, _] = leg.t;
                let g = &self.source_globals;
                let pole = spos(leg.s[1], g) - spos(leg.s[0], g);
                let target = frame.ankle_targets[k];
                let hip = self.pos[h];
                let sol = solve_two_bone(hip, leg.upper, leg.lower, target, pole);
                frame.reached[k] = sol.reached;
                // Correct the copied thigh and shin by the smallest rotations onto the
                // solved directions: the copied rotations carry the twist, which stays
                // continuous. (Rebuilding the frame from the knee's side vector flips
                // the thigh 180° about its axis whenever the leg straightens.)
                let bone_dir = |rot: UnitQuaternion<f32>, rest_rot: UnitQuaternion<f32>, rest: Vec3| {
                    rot * (rest_rot.inverse() * rest)
                };
                let thigh_now = bone_dir(self.rot[h], self.target_rest_rot[h], leg.rest_thigh);
                let r1 = UnitQuaternion::rotation_between(&thigh_now, &(sol.middle - hip))
                    .unwrap_or_else(UnitQuaternion::identity);
                let shin_now = r1 * bone_dir(self.rot[kn], self.target_rest_rot[kn], leg.rest_shin);
                let r2 = UnitQuaternion::rotation_between(&shin_now, &(sol.end - sol.middle))
                    .unwrap_or_else(UnitQuaternion::identity);
                self.rot[h] = r1 * self.rot[h];
                self.rot[kn] = r2 * r1 * self.rot[kn];
            }
        }
        out.local_rotations.clear();
        out.local_translations.clear();
        for j in 0..n {
            out.local_rotations.push(match self.target_parents[j] {
                Some(p) => self.rot[p].inverse() * self.rot[j],
                None => self.rot[j],
            });
            out.local_translations.push(if j == hips_t && self.target_parents[j].is_none() {
                root
            } else {
                self.target_rest_local_t[j]
            });
        }
        frame
    }

    /// Joint positions from the current global rotations and the root position.
    fn positions(&mut self, root: Vec3, root_joint: usize) {
        self.pos.clear();
        for j in 0..self.map.len() {
            let p = match self.target_parents[j] {
                Some(p) => self.pos[p] + self.rot[p] * self.target_rest_local_t[j],
                None if j == root_joint => root,
                None => self.target_rest_local_t[j],
            };
            self.pos.push(p);
        }
    }
}
