//! Bodies and motion: the try-on's character (method.md M14–M15).
//!
//! - [`Skeleton`], [`Pose`], forward kinematics, and linear blend skinning with up to
//!   four influences per vertex ([`SkinnedMesh`], [`Skinner`]): per-frame work reuses
//!   its buffers and allocates nothing after warm-up.
//! - Loaders, each with element-precise errors and never a panic: [`bvh`] (our own
//!   parser; any channel order, end sites, any frame time), [`gltf_load`] (glTF 2.0
//!   skinned meshes), [`mpfb`] (MakeHuman/MPFB base mesh, rig, weights, shape
//!   targets), and [`format`](mod@format), the compact body file nuno ships its default body in.
//! - [`motion::Clip`]: sampled motion in metres, Y-up, with interpolation (slerp) and
//!   looping or clamping, and where its motion starts (after a capture's calibration
//!   T-pose, [`bvh::Bvh::calibration_frames`]).
//! - [`retarget`]: mapping a motion-capture skeleton onto a body rig by joint names,
//!   with the paper's scheme (pelvis and ankles from the source, legs by two-bone IK,
//!   upper body by copied rotations) and plain rotation copying for comparison.
//!
//! **This crate knows nothing of cloth**: it produces posed body surfaces (positions
//! and normals) and joint transforms; what touches them is other crates' business.
//!
//! # Example: a motion-capture clip, sampled at render time
//!
//! ```
//! use nuno_body::bvh::{Bvh, BvhImport, UpAxis};
//! use nuno_body::motion::Playback;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let text = "HIERARCHY
//! ROOT Hips
//! {
//!   OFFSET 0 0 0
//!   CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
//!   JOINT Spine
//!   {
//!     OFFSET 0 10 0
//!     CHANNELS 3 Zrotation Xrotation Yrotation
//!     End Site
//!     {
//!       OFFSET 0 10 0
//!     }
//!   }
//! }
//! MOTION
//! Frames: 2
//! Frame Time: 0.5
//! 0 17 0 0 0 0 0 0 0
//! 2 17 0 0 0 0 0 90 0
//! ";
//! let bvh = Bvh::parse(text, "inline.bvh".as_ref())?;
//! // File units to metres and the up axis are guessed from frame 0 unless given.
//! let import = BvhImport { metres_per_unit: Some(0.05), up: Some(UpAxis::Y), ..Default::default() };
//! let clip = bvh.to_clip(import)?;
//! assert_eq!((clip.n_frames(), clip.duration_s()), (2, 0.5));
//!
//! // Half way through: the hips have moved 5 cm along x, half of the 10 cm.
//! let mut pose = clip.skeleton().rest_pose();
//! clip.sample_into(0.25, Playback::Clamp, &mut pose);
//! assert!((pose.root_translation().x - 0.05).abs() < 1e-6);
//!
//! // Bad input is an error naming the file and line, never a panic.
//! let err = Bvh::parse("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 zero 0\n", "bad.bvh".as_ref()).unwrap_err();
//! assert!(err.to_string().starts_with("bad.bvh:4"), "{err}");
//! # Ok(())
//! # }
//! ```

mod body;
pub mod bvh;
mod error;
pub mod format;
pub mod gltf_load;
pub mod ik;
pub mod motion;
pub mod mpfb;
pub mod retarget;
mod skeleton;
mod skin;

pub use body::{Body, BodyPoser};
pub use error::BodyError;
pub use skeleton::{Pose, Skeleton};
pub use skin::{MAX_INFLUENCES, SkinnedMesh, Skinner, top_influences};

pub use nuno_mesh::Vec3;
