//! The exact reference: parry3d's oriented triangle mesh. Used to re-seed the cache
//! and, in tests and benches, to measure it. parry's (glam) types stay in this file.

use parry3d::math::Vector;
use parry3d::query::PointQueryWithLocation;
use parry3d::shape::{TriMesh, TriMeshFlags};

use crate::{BodySurface, ProximityError, Vec3};

fn to_parry(v: &Vec3) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

fn from_parry(v: Vector) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// What the oracle says about a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OracleAnswer {
    /// The closest point on the body surface.
    pub closest: Vec3,
    /// Whether the point is inside the body.
    pub inside: bool,
    /// The triangle the closest point lies on.
    pub triangle: u32,
    /// Distance to the closest point (m, unsigned).
    pub distance: f32,
}

/// parry3d `TriMesh` with `TriMeshFlags::ORIENTED` (pseudo-normals), so `is_inside` is
/// right for a closed, outward-facing body.
pub struct Oracle {
    mesh: TriMesh,
    epoch: Option<u64>,
}

impl std::fmt::Debug for Oracle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Oracle").field("triangles", &self.mesh.indices().len()).field("epoch", &self.epoch).finish()
    }
}

impl Oracle {
    /// Builds the oracle over `surface` at `positions` (this builds a BVH: ~ms).
    pub fn new(surface: &BodySurface, positions: &[Vec3]) -> Result<Oracle, ProximityError> {
        let vertices = positions.iter().map(to_parry).collect();
        let mesh = TriMesh::with_flags(vertices, surface.triangles().to_vec(), TriMeshFlags::ORIENTED)
            .map_err(|e| ProximityError::Surface(format!("parry rejected the body mesh: {e:?}")))?;
        Ok(Oracle { mesh, epoch: None })
    }

    /// Moves the vertices to `positions` and refits the BVH (keeps its structure).
    pub fn refit(&mut self, positions: &[Vec3]) {
        self.mesh.update_vertices(|v| {
            for (dst, src) in v.iter_mut().zip(positions) {
                *dst = to_parry(src);
            }
        });
    }

    /// Refits to `positions` unless already done for `epoch` (a counter the caller
    /// bumps whenever the body moves); returns whether it refitted.
    pub fn ensure(&mut self, epoch: u64, positions: &[Vec3]) -> bool {
        if self.epoch == Some(epoch) {
            return false;
        }
        self.refit(positions);
        self.epoch = Some(epoch);
        true
    }

    /// Forgets which `epoch` it was fitted for: the next [`Oracle::ensure`] refits. For
    /// a caller that fitted it to another pose in between (through
    /// `NearestCache::update` seeding at a frame's start).
    pub fn forget_fit(&mut self) {
        self.epoch = None;
    }

    /// Closest point, side and triangle for `p`.
    pub fn query(&self, p: Vec3) -> OracleAnswer {
        let (proj, (triangle, _)) = self.mesh.project_local_point_and_get_location(to_parry(&p), false);
        let closest = from_parry(proj.point);
        OracleAnswer { closest, inside: proj.is_inside, triangle, distance: (p - closest).norm() }
    }
}
