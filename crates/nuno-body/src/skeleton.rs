use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::{BodyError, Vec3};

/// A joint hierarchy with a rest pose.
///
/// Joints are stored parents-first (every parent index is smaller than its child's),
/// so forward kinematics is one pass. Each joint's rest transform is relative to its
/// parent (metres).
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    rest_local: Vec<Isometry3<f32>>,
    rest_global: Vec<Isometry3<f32>>,
}

impl Skeleton {
    /// Builds a skeleton; fails if a parent comes after its child, a name repeats, or
    /// a transform is not finite.
    pub fn new(
        names: Vec<String>,
        parents: Vec<Option<usize>>,
        rest_local: Vec<Isometry3<f32>>,
    ) -> Result<Skeleton, BodyError> {
        if names.len() != parents.len() || names.len() != rest_local.len() {
            return Err(BodyError::Skeleton(format!(
                "{} names, {} parents, {} rest transforms",
                names.len(),
                parents.len(),
                rest_local.len()
            )));
        }
        for (j, p) in parents.iter().enumerate() {
            if let Some(p) = *p
                && p >= j
            {
                return Err(BodyError::Skeleton(format!(
                    "joint {} ({}) has parent {p}, which does not come before it",
                    j, names[j]
                )));
            }
        }
        for (j, n) in names.iter().enumerate() {
            if names[..j].contains(n) {
                return Err(BodyError::Skeleton(format!("joint name {n:?} is used twice")));
            }
            let t = &rest_local[j];
            if !(t.translation.vector.iter().all(|c| c.is_finite()) && t.rotation.coords.iter().all(|c| c.is_finite()))
            {
                return Err(BodyError::Skeleton(format!("joint {n:?} has a non-finite rest transform")));
            }
        }
        let mut rest_global = Vec::with_capacity(names.len());
        for j in 0..names.len() {
            let g = match parents[j] {
                Some(p) => rest_global[p] * rest_local[j],
                None => rest_local[j],
            };
            rest_global.push(g);
        }
        Ok(Skeleton { names, parents, rest_local, rest_global })
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True when there are no joints.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Joint names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Parent of each joint.
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// Rest transforms relative to the parent.
    pub fn rest_local(&self) -> &[Isometry3<f32>] {
        &self.rest_local
    }

    /// Rest transforms in the body's frame.
    pub fn rest_global(&self) -> &[Isometry3<f32>] {
        &self.rest_global
    }

    /// Index of a joint by name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Children of joint `j`.
    pub fn children(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        self.parents.iter().enumerate().filter(move |(_, p)| **p == Some(j)).map(|(c, _)| c)
    }

    /// Rest position of joint `j` in the body's frame (m).
    pub fn rest_position(&self, j: usize) -> Vec3 {
        self.rest_global[j].translation.vector
    }

    /// The rest pose.
    pub fn rest_pose(&self) -> Pose {
        Pose {
            local_rotations: self.rest_local.iter().map(|t| t.rotation).collect(),
            local_translations: self.rest_local.iter().map(|t| t.translation.vector).collect(),
        }
    }

    /// Forward kinematics: global transform of every joint for `pose`, into `out`.
    ///
    /// Joints missing from the pose (a shorter pose) take their rest transform.
    pub fn globals_into(&self, pose: &Pose, out: &mut Vec<Isometry3<f32>>) {
        out.clear();
        for j in 0..self.len() {
            let rot = pose.local_rotations.get(j).copied().unwrap_or(self.rest_local[j].rotation);
            let tr = pose.local_translations.get(j).copied().unwrap_or(self.rest_local[j].translation.vector);
            let local = Isometry3::from_parts(Translation3::from(tr), rot);
            out.push(match self.parents[j] {
                Some(p) => out[p] * local,
                None => local,
            });
        }
    }

    /// Local rotations that realise the given global rotations (inverse of FK for
    /// rotations): `local_j = global_parent⁻¹ · global_j`.
    pub fn locals_from_globals(&self, global_rotations: &[UnitQuaternion<f32>], out: &mut Vec<UnitQuaternion<f32>>) {
        out.clear();
        for j in 0..self.len() {
            let g = global_rotations[j];
            out.push(match self.parents[j] {
                Some(p) => global_rotations[p].inverse() * g,
                None => g,
            });
        }
    }
}

/// Joint transforms relative to the parent (not to rest).
///
/// Translations are per joint because BVH allows position channels on any joint; for
/// most joints they stay at the rest offset, and the root's is its position.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Per joint, its rotation in its parent's frame.
    pub local_rotations: Vec<UnitQuaternion<f32>>,
    /// Per joint, its position in its parent's frame (m).
    pub local_translations: Vec<Vec3>,
}

impl Pose {
    /// The root's position (m).
    pub fn root_translation(&self) -> Vec3 {
        self.local_translations.first().copied().unwrap_or_else(Vec3::zeros)
    }
}
