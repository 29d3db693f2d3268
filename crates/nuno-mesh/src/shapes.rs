//! Generated meshes for scenes that need no files: cloth grids, strips, tubes, spheres.

use crate::{Face, PolyMesh, Vec2, Vec3};

/// A rectangular quad grid of `nx` × `nz` quads in the XZ plane at height `y`, centred
/// on the origin, `size_x` × `size_z` metres, with UVs in `[0, 1]²`. Faces point up (+Y).
///
/// Vertex `(i, k)` (0 ≤ i ≤ nx along X, 0 ≤ k ≤ nz along Z) has index `k * (nx + 1) + i`.
pub fn grid(nx: u32, nz: u32, size_x: f32, size_z: f32, y: f32) -> PolyMesh {
    let nx = nx.max(1);
    let nz = nz.max(1);
    let mut m = PolyMesh::default();
    for k in 0..=nz {
        for i in 0..=nx {
            let u = i as f32 / nx as f32;
            let w = k as f32 / nz as f32;
            m.positions.push(Vec3::new((u - 0.5) * size_x, y, (w - 0.5) * size_z));
            m.uvs.push(Vec2::new(u, w));
        }
    }
    let idx = |i: u32, k: u32| k * (nx + 1) + i;
    for k in 0..nz {
        for i in 0..nx {
            // Counter-clockwise seen from +Y: (i,k) -> (i,k+1) -> (i+1,k+1) -> (i+1,k).
            let f = Face::Quad([idx(i, k), idx(i, k + 1), idx(i + 1, k + 1), idx(i + 1, k)]);
            m.faces.push(f);
            m.face_uvs.push(f);
        }
    }
    m
}

/// An open cylinder (tube) along +X: `n_around` quads around, `n_along` along, radius
/// `radius`, length `length`, starting at x = 0. Faces point outward.
pub fn tube(n_around: u32, n_along: u32, radius: f32, length: f32) -> PolyMesh {
    let n_around = n_around.max(3);
    let n_along = n_along.max(1);
    let mut m = PolyMesh::default();
    for k in 0..=n_along {
        let x = length * k as f32 / n_along as f32;
        for j in 0..n_around {
            let a = std::f32::consts::TAU * j as f32 / n_around as f32;
            m.positions.push(Vec3::new(x, radius * a.cos(), radius * a.sin()));
        }
    }
    let idx = |j: u32, k: u32| k * n_around + (j % n_around);
    for k in 0..n_along {
        for j in 0..n_around {
            m.faces.push(Face::Quad([idx(j, k), idx(j + 1, k), idx(j + 1, k + 1), idx(j, k + 1)]));
        }
    }
    m
}

/// A UV sphere of radius `radius` centred at `center`, `n_lon` segments around and
/// `n_lat` from pole to pole; triangles at the poles, quads elsewhere, facing outward.
pub fn uv_sphere(center: Vec3, radius: f32, n_lon: u32, n_lat: u32) -> PolyMesh {
    let n_lon = n_lon.max(3);
    let n_lat = n_lat.max(2);
    let mut m = PolyMesh::default();
    m.positions.push(center + Vec3::new(0.0, radius, 0.0));
    for r in 1..n_lat {
        let theta = std::f32::consts::PI * r as f32 / n_lat as f32;
        for j in 0..n_lon {
            let phi = std::f32::consts::TAU * j as f32 / n_lon as f32;
            let d = Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
            m.positions.push(center + radius * d);
        }
    }
    m.positions.push(center - Vec3::new(0.0, radius, 0.0));
    let south = m.positions.len() as u32 - 1;
    let ring = |r: u32, j: u32| 1 + (r - 1) * n_lon + (j % n_lon);
    for j in 0..n_lon {
        m.faces.push(Face::Tri([0, ring(1, j + 1), ring(1, j)]));
    }
    for r in 1..n_lat - 1 {
        for j in 0..n_lon {
            m.faces.push(Face::Quad([ring(r, j), ring(r, j + 1), ring(r + 1, j + 1), ring(r + 1, j)]));
        }
    }
    for j in 0..n_lon {
        m.faces.push(Face::Tri([south, ring(n_lat - 1, j), ring(n_lat - 1, j + 1)]));
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Topology;

    #[test]
    fn grid_faces_up_and_is_a_disc() {
        let g = grid(4, 3, 2.0, 1.5, 0.5);
        assert_eq!(g.n_vertices(), 20);
        g.validate().expect("valid");
        for f in 0..g.n_faces() {
            assert!(g.face_vector_area(f).y > 0.0);
        }
        let t = Topology::new(&g).expect("manifold");
        assert_eq!((t.boundary_loops.len(), t.euler_characteristic(g.n_faces())), (1, 1));
    }

    #[test]
    fn tube_and_sphere_face_outward() {
        let t = tube(8, 4, 0.1, 1.0);
        t.validate().expect("valid");
        let topo = Topology::new(&t).expect("manifold");
        assert_eq!(topo.boundary_loops.len(), 2);
        for f in 0..t.n_faces() {
            let c: Vec3 = t.faces[f].vertices().iter().map(|&v| t.positions[v as usize]).sum::<Vec3>() / 4.0;
            let radial = Vec3::new(0.0, c.y, c.z);
            assert!(t.face_vector_area(f).dot(&radial) > 0.0);
        }
        let s = uv_sphere(Vec3::new(0.0, 1.0, 0.0), 0.5, 12, 8);
        s.validate().expect("valid");
        let topo = Topology::new(&s).expect("manifold");
        assert_eq!(topo.euler_characteristic(s.n_faces()), 2);
        for f in 0..s.n_faces() {
            let c: Vec3 = s.faces[f].vertices().iter().map(|&v| s.positions[v as usize]).sum::<Vec3>()
                / s.faces[f].n_corners() as f32;
            assert!(s.face_vector_area(f).dot(&(c - Vec3::new(0.0, 1.0, 0.0))) > 0.0);
        }
    }
}
