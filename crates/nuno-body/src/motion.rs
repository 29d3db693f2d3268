//! Clips: sampled joint motion on a skeleton, in metres, Y-up.

use nalgebra::UnitQuaternion;

use crate::{BodyError, Pose, Skeleton, Vec3};

/// What sampling does past the ends of a clip.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Playback {
    /// Hold the first/last frame.
    #[default]
    Clamp,
    /// Wrap around (the last frame blends into the first over one frame).
    Loop,
}

/// Joint motion sampled at a fixed rate: per frame, a local rotation and translation
/// for every joint of its skeleton.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    skeleton: Skeleton,
    frame_time_s: f64,
    rotations: Vec<UnitQuaternion<f32>>,
    translations: Vec<Vec3>,
    name: String,
    /// The first frame of motion: frames before it hold a calibration pose
    /// ([`Clip::motion_start_frame`]).
    motion_start: usize,
}

impl Clip {
    /// A clip from per-frame, per-joint locals (frame-major).
    pub fn new(
        skeleton: Skeleton,
        frame_time_s: f64,
        rotations: Vec<UnitQuaternion<f32>>,
        translations: Vec<Vec3>,
        name: String,
    ) -> Result<Clip, BodyError> {
        let nj = skeleton.len();
        if nj == 0
            || rotations.is_empty()
            || !rotations.len().is_multiple_of(nj)
            || translations.len() != rotations.len()
        {
            return Err(BodyError::Skeleton(format!(
                "clip {name}: {} rotations and {} translations for {nj} joints",
                rotations.len(),
                translations.len()
            )));
        }
        if !(frame_time_s.is_finite() && frame_time_s > 0.0) {
            return Err(BodyError::Skeleton(format!("clip {name}: frame time {frame_time_s} must be > 0")));
        }
        Ok(Clip { skeleton, frame_time_s, rotations, translations, name, motion_start: 0 })
    }

    /// Marks the frames before `frame` as a calibration pose, not motion: a capture
    /// converted from FBX opens with the skeleton's bind pose (a T-pose) one frame before
    /// the motion itself (CMU 07_01 and 09_11: played from frame 0, the body's hands jump
    /// 0.6–0.75 m in one 60 Hz frame). Players start at [`Clip::motion_start_s`],
    /// [`Clip::repair_glitches`] does not count the jump as a glitch, and
    /// [`Playback::Loop`] wraps over the motion frames only. `frame` is clamped to the
    /// last frame.
    pub fn set_motion_start_frame(&mut self, frame: usize) {
        self.motion_start = frame.min(self.n_frames() - 1);
    }

    /// The first frame of motion (0 unless [`Clip::set_motion_start_frame`] said
    /// otherwise; [`crate::bvh::Bvh::to_clip`] sets it past a leading calibration pose).
    pub fn motion_start_frame(&self) -> usize {
        self.motion_start
    }

    /// The clip time of the first frame of motion (s): where playback should start.
    pub fn motion_start_s(&self) -> f64 {
        self.motion_start as f64 * self.frame_time_s
    }

    /// Time from the first frame of motion to the last frame (s).
    pub fn motion_duration_s(&self) -> f64 {
        self.duration_s() - self.motion_start_s()
    }

    /// The clip's skeleton (its rest pose is the file's zero pose).
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Name (usually the source file).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of frames.
    pub fn n_frames(&self) -> usize {
        self.rotations.len() / self.skeleton.len()
    }

    /// Seconds per frame.
    pub fn frame_time_s(&self) -> f64 {
        self.frame_time_s
    }

    /// Time from the first to the last frame (s).
    pub fn duration_s(&self) -> f64 {
        (self.n_frames().saturating_sub(1)) as f64 * self.frame_time_s
    }

    /// Repairs capture glitches: a joint whose rotation turns more than
    /// `max_deg_per_s` between two frames (solver flips; CMU 05_06 has its right knee
    /// jump 24–29 cm within 1/120 s, again and again, during the spins) keeps its last
    /// sane rotation instead, and turns towards the data at that rate if the data stays
    /// there. Roots' translations are left alone. Frames before the motion start
    /// ([`Clip::motion_start_frame`]) are neither repaired nor compared with: the step
    /// from a calibration pose into the motion is not a glitch, and ramping through it
    /// would bend the motion's first frames towards the calibration pose. Returns the
    /// joint-frames changed.
    pub fn repair_glitches(&mut self, max_deg_per_s: f32) -> usize {
        let nj = self.skeleton.len();
        let step = (max_deg_per_s * self.frame_time_s as f32).to_radians();
        let mut changed = 0;
        for j in 0..nj {
            for f in self.motion_start + 1..self.n_frames() {
                let prev = self.rotations[(f - 1) * nj + j];
                let cur = self.rotations[f * nj + j];
                let angle = prev.angle_to(&cur);
                if angle > step {
                    self.rotations[f * nj + j] = prev.try_slerp(&cur, step / angle, 1e-6).unwrap_or(prev);
                    changed += 1;
                }
            }
        }
        changed
    }

    /// The pose of frame `f` (clamped to the last frame), into `out`.
    pub fn frame_into(&self, f: usize, out: &mut Pose) {
        let nj = self.skeleton.len();
        let f = f.min(self.n_frames() - 1);
        out.local_rotations.clear();
        out.local_rotations.extend_from_slice(&self.rotations[f * nj..(f + 1) * nj]);
        out.local_translations.clear();
        out.local_translations.extend_from_slice(&self.translations[f * nj..(f + 1) * nj]);
    }

    /// The pose at time `t_s`, interpolated between frames (slerp for rotations, lerp
    /// for translations), into `out`. Allocates nothing once `out` is sized.
    pub fn sample_into(&self, t_s: f64, playback: Playback, out: &mut Pose) {
        let n = self.n_frames();
        let nj = self.skeleton.len();
        let (a, b, w) = if n == 1 || !t_s.is_finite() {
            (0, 0, 0.0)
        } else {
            let x = t_s / self.frame_time_s;
            match playback {
                Playback::Clamp => {
                    let x = x.clamp(0.0, (n - 1) as f64);
                    let a = (x.floor() as usize).min(n - 2);
                    (a, a + 1, (x - a as f64) as f32)
                }
                Playback::Loop => {
                    // Over the motion frames: a calibration pose before them is never
                    // played.
                    let (first, m) = (self.motion_start, n - self.motion_start);
                    let x = (x - first as f64).rem_euclid(m as f64);
                    let a = (x.floor() as usize).min(m - 1);
                    (first + a, first + (a + 1) % m, (x - a as f64) as f32)
                }
            }
        };
        out.local_rotations.resize(nj, UnitQuaternion::identity());
        out.local_translations.resize(nj, Vec3::zeros());
        for j in 0..nj {
            let (ra, rb) = (self.rotations[a * nj + j], self.rotations[b * nj + j]);
            out.local_rotations[j] = ra.try_slerp(&rb, w, 1e-6).unwrap_or(ra);
            out.local_translations[j] = self.translations[a * nj + j].lerp(&self.translations[b * nj + j], w);
        }
    }
}
