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
//!   looping or clamping.
//! - [`retarget`]: mapping a motion-capture skeleton onto a body rig by joint names,
//!   with the paper's scheme (pelvis and ankles from the source, legs by two-bone IK,
//!   upper body by copied rotations) and plain rotation copying for comparison.
//!
//! **This crate knows nothing of cloth**: it produces posed body surfaces (positions
//! and normals) and joint transforms; what touches them is other crates' business.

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
