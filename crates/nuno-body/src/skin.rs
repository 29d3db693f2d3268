use nalgebra::{Isometry3, Matrix3x4, Matrix4};
use nuno_mesh::PolyMesh;

use crate::{BodyError, Skeleton, Vec3};

/// Influences per vertex kept for skinning (the glTF convention).
pub const MAX_INFLUENCES: usize = 4;

/// A mesh bound to a skeleton: rest positions, faces, and up to four joint weights per
/// vertex (linear blend skinning).
#[derive(Clone, Debug, PartialEq)]
pub struct SkinnedMesh {
    /// The mesh in its bind pose (m).
    pub rest: PolyMesh,
    /// Per vertex, the joints it follows.
    pub joints: Vec<[u16; MAX_INFLUENCES]>,
    /// Per vertex, their weights (summing to 1; unused slots 0).
    pub weights: Vec<[f32; MAX_INFLUENCES]>,
    /// Per joint, the inverse of its global transform in the bind pose.
    pub inverse_bind: Vec<Matrix4<f32>>,
}

impl SkinnedMesh {
    /// Checks sizes, joint indices, weights (finite, non-negative, summing to 1 within
    /// 1e-3) and the mesh itself, naming the first bad element.
    pub fn validate(&self, skeleton: &Skeleton) -> Result<(), BodyError> {
        self.rest.validate()?;
        let n = self.rest.n_vertices();
        if self.joints.len() != n || self.weights.len() != n {
            return Err(BodyError::Skin(format!(
                "{n} vertices but {} joint sets and {} weight sets",
                self.joints.len(),
                self.weights.len()
            )));
        }
        if self.inverse_bind.len() != skeleton.len() {
            return Err(BodyError::Skin(format!(
                "{} inverse bind matrices for {} joints",
                self.inverse_bind.len(),
                skeleton.len()
            )));
        }
        for v in 0..n {
            let (j, w) = (&self.joints[v], &self.weights[v]);
            if let Some(k) = (0..MAX_INFLUENCES).find(|&k| w[k] > 0.0 && j[k] as usize >= skeleton.len()) {
                return Err(BodyError::Skin(format!("vertex {v} follows joint {} of {}", j[k], skeleton.len())));
            }
            if !w.iter().all(|x| x.is_finite() && *x >= 0.0) {
                return Err(BodyError::Skin(format!("vertex {v} has a bad weight {w:?}")));
            }
            let s: f32 = w.iter().sum();
            if (s - 1.0).abs() > 1e-3 {
                return Err(BodyError::Skin(format!("weights of vertex {v} sum to {s}, not 1")));
            }
        }
        Ok(())
    }
}

/// Keeps the `MAX_INFLUENCES` largest of a vertex's weights and renormalises them.
///
/// Returns `None` when no weight is positive.
pub fn top_influences(influences: &mut [(u16, f32)]) -> Option<([u16; MAX_INFLUENCES], [f32; MAX_INFLUENCES])> {
    influences.sort_by(|a, b| b.1.total_cmp(&a.1));
    let kept = &influences[..influences.len().min(MAX_INFLUENCES)];
    let sum: f32 = kept.iter().map(|x| x.1.max(0.0)).sum();
    if !(sum > 0.0) {
        return None;
    }
    let mut j = [0u16; MAX_INFLUENCES];
    let mut w = [0.0f32; MAX_INFLUENCES];
    for (k, &(jj, ww)) in kept.iter().enumerate() {
        j[k] = jj;
        w[k] = ww.max(0.0) / sum;
    }
    Some((j, w))
}

/// Skins a [`SkinnedMesh`] for a pose into reused buffers: positions and area-weighted
/// vertex normals of the posed surface. Allocates nothing after the first call.
#[derive(Clone, Debug, Default)]
pub struct Skinner {
    matrices: Vec<Matrix3x4<f32>>,
    /// Skinned positions (m).
    pub positions: Vec<Vec3>,
    /// Unit normals of the skinned surface.
    pub normals: Vec<Vec3>,
}

impl Skinner {
    /// Skins `mesh` with joint transforms `globals` (from [`Skeleton::globals_into`]):
    /// positions and normals.
    pub fn skin(&mut self, mesh: &SkinnedMesh, globals: &[Isometry3<f32>]) {
        self.skin_positions(mesh, globals);
        nuno_mesh::vertex_normals_into(&self.positions, &mesh.rest.faces, &mut self.normals);
    }

    /// [`Skinner::skin`] without the normals (left as they were): for a pipeline that
    /// reads only positions. The normals cost more than the skinning itself (13,380
    /// vertices: 0.27 against 0.13 ms per frame, measured in the scene's body stage).
    pub fn skin_positions(&mut self, mesh: &SkinnedMesh, globals: &[Isometry3<f32>]) {
        self.matrices.clear();
        for (g, ib) in globals.iter().zip(&mesh.inverse_bind) {
            let m = g.to_homogeneous() * ib;
            self.matrices.push(m.fixed_view::<3, 4>(0, 0).into_owned());
        }
        let n = mesh.rest.n_vertices();
        self.positions.resize(n, Vec3::zeros());
        for v in 0..n {
            let p = mesh.rest.positions[v].push(1.0);
            let (j, w) = (&mesh.joints[v], &mesh.weights[v]);
            let mut acc = Vec3::zeros();
            for k in 0..MAX_INFLUENCES {
                if w[k] > 0.0 {
                    acc += w[k] * (self.matrices[j[k] as usize] * p);
                }
            }
            self.positions[v] = acc;
        }
    }
}
