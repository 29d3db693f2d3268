use nuno_mesh::{Adjacency, Face, PolyMesh, Topology};

use crate::{ProximityError, Vec3};

/// The body as a collision surface: fixed topology, built once from the rest mesh.
///
/// Quads are split into two triangles along the diagonal that is shorter at rest;
/// every query works on those triangles.
#[derive(Clone, Debug)]
pub struct BodySurface {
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
        let landmarks = farthest_points(&mesh.positions, N_LANDMARKS);
        Ok(BodySurface {
            neighbors: topo.vertex_neighbors,
            triangles,
            vertex_triangles: Adjacency::from_lists(&vt),
            landmarks,
        })
    }

    /// Landmark vertices, spread evenly over the rest body.
    pub fn landmarks(&self) -> &[u32] {
        &self.landmarks
    }

    /// Number of body vertices.
    pub fn n_vertices(&self) -> usize {
        self.vertex_triangles.len()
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

/// `k` vertices spread by farthest-point sampling (starting from vertex 0).
fn farthest_points(positions: &[Vec3], k: usize) -> Vec<u32> {
    let n = positions.len();
    if n == 0 {
        return Vec::new();
    }
    let mut chosen = vec![0u32];
    let mut dist: Vec<f32> = positions.iter().map(|p| (p - positions[0]).norm_squared()).collect();
    while chosen.len() < k.min(n) {
        let (far, _) = dist.iter().enumerate().fold((0, -1.0f32), |b, (i, &d)| if d > b.1 { (i, d) } else { b });
        chosen.push(far as u32);
        for (d, p) in dist.iter_mut().zip(positions) {
            *d = d.min((p - positions[far]).norm_squared());
        }
    }
    chosen
}
