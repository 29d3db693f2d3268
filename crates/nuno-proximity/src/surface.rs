use nuno_mesh::geometry::{ClosestPoint, closest_point_on_triangle};
use nuno_mesh::{Adjacency, Face, PolyMesh, Topology};

use crate::{ProximityError, Vec3};

/// The body (or a region of it) as a collision surface: fixed topology, built once
/// from the rest mesh.
///
/// Quads are split into two triangles along the diagonal that is shorter at rest;
/// every query works on those triangles. All vertex indices are the *body's*, so a
/// region ([`BodySurface::region`]) reads the same [`BodyView`] as the whole body.
#[derive(Clone, Debug)]
pub struct BodySurface {
    n_body_vertices: usize,
    /// Body vertices of this surface (all of them for the whole body).
    vertices: Vec<u32>,
    /// Per body vertex, its neighbours in this surface (empty outside it).
    neighbors: Adjacency,
    triangles: Vec<[u32; 3]>,
    vertex_triangles: Adjacency,
    landmarks: Vec<u32>,
}

/// Landmark vertices kept for global restarts of walks (farthest-point sampling at
/// rest): 256 on a body is one per ~8 cm.
const N_LANDMARKS: usize = 256;

impl BodySurface {
    /// Builds the surface from the body mesh (validated, 2-manifold, consistently
    /// oriented, outward normals).
    pub fn new(mesh: &PolyMesh) -> Result<BodySurface, ProximityError> {
        mesh.validate()?;
        let topo = Topology::new(mesh)?;
        if mesh.faces.is_empty() {
            return Err(ProximityError::Surface("the body has no faces".into()));
        }
        let (triangles, _) = mesh.triangulated();
        let mut vt = vec![Vec::new(); mesh.n_vertices()];
        for (t, tri) in triangles.iter().enumerate() {
            for &v in tri {
                vt[v as usize].push(t as u32);
            }
        }
        if let Some(v) = vt.iter().position(Vec::is_empty) {
            return Err(ProximityError::Surface(format!("body vertex {v} belongs to no face")));
        }
        debug_assert!(mesh.faces.iter().all(|f| matches!(f, Face::Tri(_) | Face::Quad(_))));
        let all: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
        let landmarks = farthest_points(&mesh.positions, &all, N_LANDMARKS);
        Ok(BodySurface {
            n_body_vertices: mesh.n_vertices(),
            vertices: all,
            neighbors: topo.vertex_neighbors,
            triangles,
            vertex_triangles: Adjacency::from_lists(&vt),
            landmarks,
        })
    }

    /// The part of this surface made of the triangles whose three corners are all in
    /// `keep` (per body vertex), with `rest` the body's rest positions (for landmarks).
    ///
    /// A region is an open surface: the pseudo-normal side test stays right away from
    /// its rim, which is why regions should cover a garment with margin.
    pub fn region(&self, keep: &[bool], rest: &[Vec3]) -> Result<BodySurface, ProximityError> {
        if keep.len() != self.n_body_vertices || rest.len() != self.n_body_vertices {
            return Err(ProximityError::Surface(format!(
                "region mask of {} and {} rest positions for {} body vertices",
                keep.len(),
                rest.len(),
                self.n_body_vertices
            )));
        }
        let triangles: Vec<[u32; 3]> =
            self.triangles.iter().copied().filter(|t| t.iter().all(|&v| keep[v as usize])).collect();
        if triangles.is_empty() {
            return Err(ProximityError::Surface("the region holds no triangle".into()));
        }
        let mut vt = vec![Vec::new(); self.n_body_vertices];
        let mut nb: Vec<Vec<u32>> = vec![Vec::new(); self.n_body_vertices];
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                vt[a as usize].push(t as u32);
                for (x, y) in [(a, b), (b, a)] {
                    if !nb[x as usize].contains(&y) {
                        nb[x as usize].push(y);
                    }
                }
            }
        }
        let vertices: Vec<u32> = (0..self.n_body_vertices as u32).filter(|&v| !vt[v as usize].is_empty()).collect();
        let landmarks = farthest_points(rest, &vertices, N_LANDMARKS);
        Ok(BodySurface {
            n_body_vertices: self.n_body_vertices,
            vertices,
            neighbors: Adjacency::from_lists(&nb),
            triangles,
            vertex_triangles: Adjacency::from_lists(&vt),
            landmarks,
        })
    }

    /// The body vertices this surface is made of.
    pub fn vertices(&self) -> &[u32] {
        &self.vertices
    }

    /// The longest edge of the surface at `positions` (m): a point within the one-ring
    /// of a vertex is at most this far from it, so `vertex distance − longest edge` is a
    /// lower bound on the distance to the surface.
    pub fn longest_edge(&self, positions: &[Vec3]) -> f32 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| positions[v as usize]);
                (a - b).norm_squared().max((b - c).norm_squared()).max((c - a).norm_squared())
            })
            .fold(0.0f32, f32::max)
            .sqrt()
    }

    /// Landmark vertices, spread evenly over the rest body.
    pub fn landmarks(&self) -> &[u32] {
        &self.landmarks
    }

    /// Number of vertices of the body this surface belongs to.
    pub fn n_vertices(&self) -> usize {
        self.n_body_vertices
    }

    /// The triangles (quads split).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Neighbours of a vertex along edges.
    pub fn neighbors(&self, v: u32) -> &[u32] {
        self.neighbors.of(v as usize)
    }

    /// Triangles around a vertex.
    pub fn triangles_of(&self, v: u32) -> &[u32] {
        self.vertex_triangles.of(v as usize)
    }

    /// The triangle beside triangle `t` across its edge `k` (corners `k`, `k+1`), if any.
    pub fn across_edge(&self, t: u32, k: u8) -> Option<u32> {
        let tri = self.triangles[t as usize];
        let (a, b) = (tri[k as usize], tri[(k as usize + 1) % 3]);
        self.triangles_of(a).iter().copied().find(|&o| o != t && self.triangles[o as usize].contains(&b))
    }
}

/// Where the body is: this frame's vertex positions, last frame's, and how far between
/// them (0 = last frame, 1 = this frame). Substeps use intermediate blends so the body
/// moves continuously through a frame.
#[derive(Clone, Copy, Debug)]
pub struct BodyView<'a> {
    /// Vertex positions at the end of the frame (m).
    pub current: &'a [Vec3],
    /// Vertex positions at the start of the frame (m).
    pub previous: &'a [Vec3],
    /// Blend from `previous` (0) to `current` (1).
    pub blend: f32,
}

impl<'a> BodyView<'a> {
    /// A still body.
    pub fn still(positions: &'a [Vec3]) -> Self {
        BodyView { current: positions, previous: positions, blend: 1.0 }
    }

    /// Position of vertex `v`.
    #[inline]
    pub fn position(&self, v: u32) -> Vec3 {
        if std::ptr::eq(self.current, self.previous) {
            // A still view (`BodyView::still`): the blend is the position itself.
            return self.current[v as usize];
        }
        let (c, p) = (self.current[v as usize], self.previous[v as usize]);
        p + self.blend * (c - p)
    }

    /// Velocity of vertex `v` over a frame of `dt_s` seconds (m/s).
    #[inline]
    pub fn velocity(&self, v: u32, dt_s: f32) -> Vec3 {
        (self.current[v as usize] - self.previous[v as usize]) / dt_s.max(1e-9)
    }

    /// Corner positions of triangle `t`.
    #[inline]
    pub fn triangle(&self, surface: &BodySurface, t: u32) -> [Vec3; 3] {
        let [a, b, c] = surface.triangles[t as usize];
        [self.position(a), self.position(b), self.position(c)]
    }

    /// The closest point of triangle `t` to `p`.
    #[inline]
    pub fn closest_point(&self, surface: &BodySurface, t: u32, p: Vec3) -> ClosestPoint {
        let [a, b, c] = self.triangle(surface, t);
        closest_point_on_triangle(p, a, b, c)
    }

    /// Unit normal of triangle `t` (zero for a degenerate one).
    #[inline]
    pub fn triangle_normal(&self, surface: &BodySurface, t: u32) -> Vec3 {
        let [a, b, c] = self.triangle(surface, t);
        (b - a).cross(&(c - a)).try_normalize(1e-12).unwrap_or_else(Vec3::zeros)
    }

    /// Angle-weighted pseudo-normal at vertex `v` (Bærentzen & Aanæs 2005).
    pub fn vertex_pseudo_normal(&self, surface: &BodySurface, v: u32) -> Vec3 {
        let mut n = Vec3::zeros();
        for &t in surface.triangles_of(v) {
            let tri = surface.triangles[t as usize];
            let k = tri.iter().position(|&x| x == v).unwrap_or(0);
            let p = self.position(v);
            let e1 = self.position(tri[(k + 1) % 3]) - p;
            let e2 = self.position(tri[(k + 2) % 3]) - p;
            let angle = e1.angle(&e2);
            if angle.is_finite() {
                n += angle * self.triangle_normal(surface, t);
            }
        }
        n.try_normalize(1e-12).unwrap_or_else(Vec3::zeros)
    }
}

/// `k` of `candidates` spread by farthest-point sampling (starting from the first).
fn farthest_points(positions: &[Vec3], candidates: &[u32], k: usize) -> Vec<u32> {
    let Some(&first) = candidates.first() else { return Vec::new() };
    let pos = |v: u32| positions[v as usize];
    let mut chosen = vec![first];
    let mut dist: Vec<f32> = candidates.iter().map(|&v| (pos(v) - pos(first)).norm_squared()).collect();
    while chosen.len() < k.min(candidates.len()) {
        let (far, _) = dist.iter().enumerate().fold((0, -1.0f32), |b, (i, &d)| if d > b.1 { (i, d) } else { b });
        let fv = candidates[far];
        chosen.push(fv);
        for (d, &v) in dist.iter_mut().zip(candidates) {
            *d = d.min((pos(v) - pos(fv)).norm_squared());
        }
    }
    chosen
}
