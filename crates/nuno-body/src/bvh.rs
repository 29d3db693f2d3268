//! BVH motion capture: our own parser (the crates on the registry are stale).
//!
//! Reads any channel order per joint (the shared clips mix ZYX, XYZ and a ZXY root),
//! position channels on any joint, `End Site`s, any frame time. Every error names the
//! file and the 1-based line. [`Bvh::to_clip`] converts to a [`Clip`] in metres, Y-up,
//! guessing the up axis and the unit from the first frame when not told.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::motion::Clip;
use crate::{BodyError, Skeleton, Vec3};

/// One channel of a BVH joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// Translation along X.
    Xposition,
    /// Translation along Y.
    Yposition,
    /// Translation along Z.
    Zposition,
    /// Rotation about X (degrees).
    Xrotation,
    /// Rotation about Y (degrees).
    Yrotation,
    /// Rotation about Z (degrees).
    Zrotation,
}

impl Channel {
    fn parse(s: &str) -> Option<Channel> {
        Some(match s.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Xposition,
            "yposition" => Channel::Yposition,
            "zposition" => Channel::Zposition,
            "xrotation" => Channel::Xrotation,
            "yrotation" => Channel::Yrotation,
            "zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }
}

/// One joint of a BVH hierarchy (end sites are joints without channels, named
/// `<parent>__end`).
#[derive(Clone, Debug, PartialEq)]
pub struct BvhJoint {
    /// Name as in the file.
    pub name: String,
    /// Parent joint.
    pub parent: Option<usize>,
    /// Offset from the parent in file units.
    pub offset: Vec3,
    /// Channels in file order.
    pub channels: Vec<Channel>,
    /// Index of this joint's first channel in a frame.
    pub first_channel: usize,
    /// True for an `End Site`.
    pub end_site: bool,
}

/// A parsed BVH file, values as read (file units, degrees, file axes).
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// Joints, parents first.
    pub joints: Vec<BvhJoint>,
    /// Seconds per frame.
    pub frame_time_s: f64,
    /// Channel values, frame after frame.
    pub values: Vec<f32>,
    /// Channels per frame.
    pub n_channels: usize,
    /// Where it was read from.
    pub source: PathBuf,
}

/// The vertical axis of a BVH file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpAxis {
    /// +Y up (CMU, most exporters).
    Y,
    /// +Z up (iClone / Character Creator exports).
    Z,
}

/// How to convert a BVH into a [`Clip`]; `None` fields are guessed from frame 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhImport {
    /// Metres per file unit (CMU 0.0564, iClone 0.01).
    pub metres_per_unit: Option<f32>,
    /// The file's up axis.
    pub up: Option<UpAxis>,
    /// Repair capture glitches faster than this (°/s; [`Clip::repair_glitches`]);
    /// `None` keeps the data as it is. Default [`FASTEST_LIMB_DEG_PER_S`].
    pub repair_glitches_deg_per_s: Option<f32>,
    /// Start the clip's motion after a leading calibration pose
    /// ([`Bvh::calibration_frames`], [`Clip::set_motion_start_frame`]). Default true: a
    /// capture converted from FBX may open with the skeleton's T-pose one frame before
    /// the motion (CMU 07_01 and 09_11), and playing it is a teleport. The frames stay
    /// in the clip (a retargeter may take the T-pose as its reference).
    pub skip_calibration_pose: bool,
}

impl Default for BvhImport {
    fn default() -> Self {
        BvhImport {
            metres_per_unit: None,
            up: None,
            repair_glitches_deg_per_s: Some(FASTEST_LIMB_DEG_PER_S),
            skip_calibration_pose: true,
        }
    }
}

/// A frame is the file's bind pose when every rotation channel is within this of zero
/// (degrees): CMU's converted clips hold 10⁻⁵° there, their motion frames turn the hips
/// and limbs by degrees.
const BIND_POSE_TOLERANCE_DEG: f32 = 0.01;

/// Faster than any limb turns (°/s): a pirouette turns the hips at ~1,000°/s and a
/// kick swings the leg at ~1,500°/s, while a solver flip of 90–180° within 1/120 s is
/// 10,000–20,000°/s. The glitch repair's default bound
/// ([`BvhImport::repair_glitches_deg_per_s`]), and how fast leaving the bind pose
/// marks it a calibration pose ([`Bvh::calibration_frames`]).
pub const FASTEST_LIMB_DEG_PER_S: f32 = 2500.0;

struct Tokens<'a> {
    lines: Vec<(usize, Vec<&'a str>)>,
    pos: usize,
    tok: usize,
    path: &'a Path,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str, path: &'a Path) -> Self {
        let lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.split_whitespace().collect::<Vec<_>>()))
            .filter(|(_, t)| !t.is_empty())
            .collect();
        Tokens { lines, pos: 0, tok: 0, path }
    }

    fn line(&self) -> usize {
        self.lines.get(self.pos).map_or_else(|| self.lines.last().map_or(1, |l| l.0), |l| l.0)
    }

    fn err(&self, message: impl Into<String>) -> BodyError {
        BodyError::Bvh { path: self.path.to_owned(), line: self.line(), message: message.into() }
    }

    fn next(&mut self) -> Result<&'a str, BodyError> {
        loop {
            let Some((_, toks)) = self.lines.get(self.pos) else {
                return Err(self.err("unexpected end of file"));
            };
            if let Some(t) = toks.get(self.tok) {
                self.tok += 1;
                return Ok(t);
            }
            self.pos += 1;
            self.tok = 0;
        }
    }

    /// The rest of the current line, joined (joint names may contain spaces).
    fn rest_of_line(&mut self) -> String {
        let s = self.lines.get(self.pos).map(|(_, t)| t[self.tok.min(t.len())..].join(" ")).unwrap_or_default();
        self.pos += 1;
        self.tok = 0;
        s
    }

    fn expect(&mut self, want: &str) -> Result<(), BodyError> {
        let t = self.next()?;
        if t.eq_ignore_ascii_case(want) { Ok(()) } else { Err(self.err(format!("expected {want:?}, found {t:?}"))) }
    }

    fn number(&mut self, what: &str) -> Result<f32, BodyError> {
        let t = self.next()?;
        let v: f32 = t.parse().map_err(|_| self.err(format!("bad {what} {t:?}")))?;
        if !v.is_finite() {
            return Err(self.err(format!("non-finite {what} {t:?}")));
        }
        Ok(v)
    }

    /// An offset: a number within [`MAX_ABS_VALUE`].
    fn offset(&mut self) -> Result<f32, BodyError> {
        let v = self.number("offset")?;
        if let Some(range) = out_of_range(v) {
            return Err(self.err(format!("offset {v} is out of range ({range})")));
        }
        Ok(v)
    }
}

/// The largest channel value or offset a clip may hold, in its own units. Motion
/// capture stays far below it (a kilometre in millimetres; thousands of turns in
/// degrees); beyond it a value is corruption, and in f32 skinning it would leave no
/// precision for the motion itself (a root at 1e30 blew the cloth up with no word
/// about the clip).
const MAX_ABS_VALUE: f32 = 1.0e6;

/// The allowed range, spelled for an error, where `v` lies outside [`MAX_ABS_VALUE`].
fn out_of_range(v: f32) -> Option<String> {
    (v.abs() > MAX_ABS_VALUE).then(|| format!("|value| <= {MAX_ABS_VALUE:e}"))
}

impl Bvh {
    /// Reads a BVH file.
    pub fn read(path: &Path) -> Result<Bvh, BodyError> {
        let text = std::fs::read_to_string(path).map_err(|source| BodyError::Io { path: path.to_owned(), source })?;
        Bvh::parse(&text, path)
    }

    /// Parses BVH text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Bvh, BodyError> {
        let mut t = Tokens::new(text, path);
        t.expect("HIERARCHY")?;
        let mut joints: Vec<BvhJoint> = Vec::new();
        let mut n_channels = 0usize;
        // Stack of open joints; `None` marks an open End Site.
        let mut stack: Vec<Option<usize>> = Vec::new();
        loop {
            let tok = t.next()?;
            match tok.to_ascii_uppercase().as_str() {
                "ROOT" | "JOINT" => {
                    if tok.eq_ignore_ascii_case("JOINT") && stack.is_empty() {
                        return Err(t.err("JOINT outside any ROOT"));
                    }
                    if stack.last().is_some_and(Option::is_none) {
                        return Err(t.err("JOINT inside an End Site"));
                    }
                    let name_line = t.line();
                    let name = t.rest_of_line();
                    let at = |message: String| BodyError::Bvh { path: path.to_owned(), line: name_line, message };
                    if name.is_empty() {
                        return Err(at("joint without a name".into()));
                    }
                    if joints.iter().any(|j| j.name == name) {
                        return Err(at(format!("joint name {name:?} used twice")));
                    }
                    t.expect("{")?;
                    let parent = stack.last().copied().flatten();
                    t.expect("OFFSET")?;
                    let offset = Vec3::new(t.offset()?, t.offset()?, t.offset()?);
                    t.expect("CHANNELS")?;
                    let n = t.number("channel count")?;
                    if !((0.0..=6.0).contains(&n) && n.fract() == 0.0) {
                        return Err(t.err(format!("channel count {n} is not 0..=6")));
                    }
                    let mut channels = Vec::with_capacity(n as usize);
                    for _ in 0..n as usize {
                        let c = t.next()?;
                        channels.push(Channel::parse(c).ok_or_else(|| t.err(format!("unknown channel {c:?}")))?);
                    }
                    let first_channel = n_channels;
                    n_channels += channels.len();
                    joints.push(BvhJoint { name, parent, offset, channels, first_channel, end_site: false });
                    stack.push(Some(joints.len() - 1));
                }
                "END" => {
                    t.expect("Site")?;
                    let Some(&Some(parent)) = stack.last() else {
                        return Err(t.err("End Site outside a joint"));
                    };
                    t.expect("{")?;
                    t.expect("OFFSET")?;
                    let offset = Vec3::new(t.offset()?, t.offset()?, t.offset()?);
                    let name = format!("{}__end", joints[parent].name);
                    joints.push(BvhJoint {
                        name,
                        parent: Some(parent),
                        offset,
                        channels: Vec::new(),
                        first_channel: n_channels,
                        end_site: true,
                    });
                    stack.push(None);
                }
                "}" => {
                    if stack.pop().is_none() {
                        return Err(t.err("unbalanced '}'"));
                    }
                }
                "MOTION" => {
                    if !stack.is_empty() {
                        return Err(t.err(format!("MOTION with {} joint(s) still open", stack.len())));
                    }
                    break;
                }
                other => return Err(t.err(format!("unexpected {other:?} in HIERARCHY"))),
            }
        }
        if joints.is_empty() {
            return Err(t.err("no joints before MOTION"));
        }
        t.expect("Frames:")?;
        let n_frames = t.number("frame count")?;
        if !(n_frames >= 1.0 && n_frames.fract() == 0.0) {
            return Err(t.err(format!("frame count {n_frames} must be a positive integer")));
        }
        t.expect("Frame")?;
        t.expect("Time:")?;
        let frame_time_s = f64::from(t.number("frame time")?);
        if !(frame_time_s > 0.0) {
            return Err(t.err(format!("frame time {frame_time_s} must be > 0")));
        }
        t.pos += 1;
        t.tok = 0;
        let n_frames = n_frames as usize;
        // Reserved for the frames the file can hold (a line each), not for the count it
        // announces: "Frames: 1e12" aborted on a 4 TB allocation.
        let lines_left = t.lines.len().saturating_sub(t.pos);
        let mut values = Vec::with_capacity(n_frames.min(lines_left).saturating_mul(n_channels));
        for frame in 0..n_frames {
            let Some((line, toks)) = t.lines.get(t.pos) else {
                return Err(BodyError::Bvh {
                    path: path.to_owned(),
                    line: t.line(),
                    message: format!("file ends after {frame} of {n_frames} frames"),
                });
            };
            let at = |message: String| BodyError::Bvh { path: path.to_owned(), line: *line, message };
            if toks.len() != n_channels {
                return Err(at(format!("frame {frame} has {} values, expected {n_channels}", toks.len())));
            }
            for tok in toks {
                let v: f32 = tok.parse().map_err(|_| at(format!("bad value {tok:?} in frame {frame}")))?;
                if !v.is_finite() {
                    return Err(at(format!("non-finite value {tok:?} in frame {frame}")));
                }
                if let Some(range) = out_of_range(v) {
                    return Err(at(format!("value {tok:?} in frame {frame} is out of range ({range})")));
                }
                values.push(v);
            }
            t.pos += 1;
        }
        if let Some((line, _)) = t.lines.get(t.pos) {
            return Err(BodyError::Bvh {
                path: path.to_owned(),
                line: *line,
                message: format!("more data after the {n_frames} frames the header announced"),
            });
        }
        Ok(Bvh { joints, frame_time_s, values, n_channels, source: path.to_owned() })
    }

    /// Number of frames.
    pub fn n_frames(&self) -> usize {
        self.values.len().checked_div(self.n_channels).unwrap_or(1)
    }

    /// Local rotation and translation of joint `j` in frame `f`, file units and axes.
    pub fn local(&self, f: usize, j: usize) -> (UnitQuaternion<f32>, Vec3) {
        let joint = &self.joints[j];
        let row = &self.values[f * self.n_channels..];
        let mut rot = UnitQuaternion::identity();
        let mut tr = joint.offset;
        for (k, c) in joint.channels.iter().enumerate() {
            let v = row[joint.first_channel + k];
            let axis = |a| UnitQuaternion::from_axis_angle(&a, v.to_radians());
            match c {
                Channel::Xposition => tr.x += v,
                Channel::Yposition => tr.y += v,
                Channel::Zposition => tr.z += v,
                Channel::Xrotation => rot *= axis(Vector3::x_axis()),
                Channel::Yrotation => rot *= axis(Vector3::y_axis()),
                Channel::Zrotation => rot *= axis(Vector3::z_axis()),
            }
        }
        (rot, tr)
    }

    /// How many leading frames are a calibration pose, not motion: frames that hold
    /// the skeleton's bind pose (every rotation channel within 0.01° of zero), left for
    /// the first motion frame by a jump no limb makes (some joint turning faster than
    /// [`FASTEST_LIMB_DEG_PER_S`], the glitch repair's bound). CMU 07_01 and 09_11 open with one such
    /// frame, their T-pose (the next frame turns a joint by 79° and 112° within
    /// 1/120 s). 0 when frame 0 is motion, when the bind pose is left smoothly (a
    /// clip that starts from it), or when no frame leaves it.
    pub fn calibration_frames(&self) -> usize {
        let is_rotation = |c: &Channel| matches!(c, Channel::Xrotation | Channel::Yrotation | Channel::Zrotation);
        let bind = |f: usize| {
            let row = self.values.get(f * self.n_channels..(f + 1) * self.n_channels).unwrap_or(&[]);
            self.joints.iter().all(|j| {
                j.channels.iter().enumerate().all(|(k, c)| {
                    !is_rotation(c) || row.get(j.first_channel + k).is_some_and(|v| v.abs() <= BIND_POSE_TOLERANCE_DEG)
                })
            })
        };
        let n = self.n_frames();
        let k = (0..n).take_while(|&f| bind(f)).count();
        if k == 0 || k == n {
            return 0;
        }
        let jump =
            (0..self.joints.len()).map(|j| self.local(k - 1, j).0.angle_to(&self.local(k, j).0)).fold(0.0, f32::max);
        if f64::from(jump.to_degrees()) > f64::from(FASTEST_LIMB_DEG_PER_S) * self.frame_time_s { k } else { 0 }
    }

    /// Global joint positions of frame `f` in file units and axes.
    pub fn positions(&self, f: usize) -> Vec<Vec3> {
        let mut g: Vec<Isometry3<f32>> = Vec::with_capacity(self.joints.len());
        for (j, joint) in self.joints.iter().enumerate() {
            let (r, t) = self.local(f, j);
            let local = Isometry3::from_parts(Translation3::from(t), r);
            g.push(joint.parent.map_or(local, |p| g[p] * local));
        }
        g.iter().map(|x| x.translation.vector).collect()
    }

    /// Guesses the up axis and unit from frame 0: up is the axis of the longest extent
    /// of the joints, and the unit makes that extent nearest a 1.7 m person.
    pub fn guess_import(&self) -> (UpAxis, f32) {
        let p = self.positions(0);
        let (mut lo, mut hi) = (p[0], p[0]);
        for q in &p {
            lo = lo.inf(q);
            hi = hi.sup(q);
        }
        let ext = hi - lo;
        let (up, height) = if ext.z > ext.y { (UpAxis::Z, ext.z) } else { (UpAxis::Y, ext.y) };
        // Metre, decimetre, CMU's unit, inch, centimetre, millimetre.
        const UNITS: [f32; 6] = [1.0, 0.1, 0.0564, 0.0254, 0.01, 0.001];
        let unit = UNITS
            .into_iter()
            .min_by(|a, b| ((height * a).ln() - 1.7f32.ln()).abs().total_cmp(&((height * b).ln() - 1.7f32.ln()).abs()))
            .unwrap_or(1.0);
        (up, unit)
    }

    /// Converts to a [`Clip`] in metres, Y-up.
    pub fn to_clip(&self, import: BvhImport) -> Result<Clip, BodyError> {
        let (guess_up, guess_unit) = self.guess_import();
        let up = import.up.unwrap_or(guess_up);
        let scale = import.metres_per_unit.unwrap_or(guess_unit);
        if !(scale.is_finite() && scale > 0.0) {
            return Err(BodyError::Bvh {
                path: self.source.clone(),
                line: 0,
                message: format!("metres per unit {scale} must be > 0"),
            });
        }
        // A rotation taking file axes to Y-up: Z-up files turn -90° about X.
        let axes = match up {
            UpAxis::Y => UnitQuaternion::identity(),
            UpAxis::Z => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f32::consts::FRAC_PI_2),
        };
        let names = self.joints.iter().map(|j| j.name.clone()).collect();
        let parents = self.joints.iter().map(|j| j.parent).collect();
        let rest = self
            .joints
            .iter()
            .map(|j| Isometry3::from_parts(Translation3::from(axes * (j.offset * scale)), UnitQuaternion::identity()))
            .collect();
        let skeleton = Skeleton::new(names, parents, rest)?;
        let n = self.n_frames();
        let nj = self.joints.len();
        let mut rotations = Vec::with_capacity(n * nj);
        let mut translations = Vec::with_capacity(n * nj);
        for f in 0..n {
            for j in 0..nj {
                let (r, t) = self.local(f, j);
                rotations.push(axes * r * axes.inverse());
                translations.push(axes * (t * scale));
            }
        }
        let mut clip =
            Clip::new(skeleton, self.frame_time_s, rotations, translations, self.source.display().to_string())?;
        if import.skip_calibration_pose {
            clip.set_motion_start_frame(self.calibration_frames());
        }
        if let Some(rate) = import.repair_glitches_deg_per_s {
            let n = clip.repair_glitches(rate);
            if n > 0 {
                tracing::info!(clip = %self.source.display(), joint_frames = n, "repaired capture glitches");
            }
        }
        Ok(clip)
    }
}
