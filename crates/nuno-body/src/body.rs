use nalgebra::{Isometry3, UnitQuaternion};

use crate::{BodyError, Pose, Skeleton, SkinnedMesh, Skinner, Vec3};

/// A skinned character: skeleton, bound mesh, and the rest end of each bone where the
/// source knows it (MakeHuman bone tails; glTF has none), for retargeting leaf bones.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Display name (source file or folder).
    pub name: String,
    /// The rig.
    pub skeleton: Skeleton,
    /// The mesh bound to it.
    pub skin: SkinnedMesh,
    /// Per joint, the rest position of its bone's far end (m), when known.
    pub rest_tails: Vec<Option<Vec3>>,
}

impl Body {
    /// Checks the skin against the skeleton and that the bind pose is the rest pose.
    pub fn validate(&self) -> Result<(), BodyError> {
        self.skin.validate(&self.skeleton)?;
        if self.rest_tails.len() != self.skeleton.len() {
            return Err(BodyError::Skeleton(format!(
                "{} bone tails for {} joints",
                self.rest_tails.len(),
                self.skeleton.len()
            )));
        }
        for (j, (g, ib)) in self.skeleton.rest_global().iter().zip(&self.skin.inverse_bind).enumerate() {
            let d = (g.to_homogeneous() * ib - nalgebra::Matrix4::identity()).abs().max();
            if !(d < 1e-3) {
                return Err(BodyError::Skin(format!(
                    "joint {j} ({}): rest pose differs from the bind pose by {d:.2e}",
                    self.skeleton.names()[j]
                )));
            }
        }
        Ok(())
    }

    /// Height of the rest mesh along Y (m).
    pub fn height_m(&self) -> f32 {
        self.skin.rest.bounds().map_or(0.0, |(lo, hi)| hi.y - lo.y)
    }

    /// Lowest rest-mesh Y (the soles), in metres.
    pub fn floor_y(&self) -> f32 {
        self.skin.rest.bounds().map_or(0.0, |(lo, _)| lo.y)
    }
}

/// Poses and skins a [`Body`] into reused buffers.
#[derive(Clone, Debug, Default)]
pub struct BodyPoser {
    /// Global joint transforms of the last pose.
    pub globals: Vec<Isometry3<f32>>,
    /// Skinned positions and normals of the last pose.
    pub skinner: Skinner,
}

impl BodyPoser {
    /// Forward kinematics and skinning for `pose`.
    pub fn pose(&mut self, body: &Body, pose: &Pose) {
        body.skeleton.globals_into(pose, &mut self.globals);
        self.skinner.skin(&body.skin, &self.globals);
    }

    /// [`BodyPoser::pose`] without the normals ([`Skinner::skin_positions`]).
    pub fn pose_positions(&mut self, body: &Body, pose: &Pose) {
        body.skeleton.globals_into(pose, &mut self.globals);
        self.skinner.skin_positions(&body.skin, &self.globals);
    }

    /// Skinned positions (m).
    pub fn positions(&self) -> &[Vec3] {
        &self.skinner.positions
    }

    /// Unit normals of the skinned surface.
    pub fn normals(&self) -> &[Vec3] {
        &self.skinner.normals
    }

    /// Global rotation of every joint of the last pose, into `out`.
    pub fn global_rotations_into(&self, out: &mut Vec<UnitQuaternion<f32>>) {
        out.clear();
        out.extend(self.globals.iter().map(|g| g.rotation));
    }
}
