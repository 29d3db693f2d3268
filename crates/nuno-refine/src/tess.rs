//! The fixed detail topology over a coarse mesh: triangles, shared edge vertices,
//! interior vertices, index buffer, Bernstein tables, hierarchy.

use nuno_mesh::{Face, PolyMesh, Vec3};

use crate::RefineError;

/// How a coarse quad becomes two PN triangles.
///
/// A quad has no single PN patch with the triangle's properties (an interpolating cubic
/// from corner positions and normals alone); splitting keeps every edge curve a PN edge
/// curve, so quads and triangles share edges watertightly. The diagonal is chosen once,
/// on the rest mesh, because the index buffer must not change while the cloth moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QuadSplit {
    /// Split along the shorter rest diagonal (default): the two triangles are closer to
    /// equilateral, the patch normals vary less across the diagonal, and the surface
    /// deviates less from the smooth shape (measured on a sphere in the tests).
    #[default]
    ShortDiagonal,
    /// Split along the longer rest diagonal; kept for the comparison.
    LongDiagonal,
}

/// How finely to tessellate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TessellationParams {
    /// Segments per coarse edge, `n`. Default 6: 36 sub-triangles per coarse triangle,
    /// the paper's dress (322 coarse vertices -> 10,912 detail vertices).
    pub segments: u32,
    /// Quad diagonal choice.
    pub quad_split: QuadSplit,
}

impl Default for TessellationParams {
    fn default() -> Self {
        TessellationParams { segments: 6, quad_split: QuadSplit::ShortDiagonal }
    }
}

/// Detail topology over a coarse mesh; built once, fixed while positions change.
///
/// Detail vertex numbering: the coarse vertices first (same indices), then `n - 1`
/// vertices per coarse edge (in [`Tessellation::edges`] order, from the edge's first
/// vertex to its second), then the interior vertices of each coarse triangle.
#[derive(Clone, Debug)]
pub struct Tessellation {
    n: u32,
    n_coarse: usize,
    tris: Vec<[u32; 3]>,
    tri_face: Vec<u32>,
    edges: Vec<[u32; 2]>,
    edge_diagonal: Vec<bool>,
    tri_edges: Vec<[u32; 3]>,
    grid: Vec<u32>,
    owner: Vec<u32>,
    owner_local: Vec<u16>,
    indices: Vec<[u32; 3]>,
    adj_offsets: Vec<u32>,
    adj: Vec<u32>,
    detail_edges: Vec<[u32; 2]>,
    local_ij: Vec<[u16; 2]>,
    cubic: Vec<[f32; 10]>,
    quadratic: Vec<[f32; 6]>,
    strides: Vec<u32>,
    local_stride: Vec<u32>,
    face_edges_offsets: Vec<u32>,
    face_edges: Vec<u32>,
    face_interior_offsets: Vec<u32>,
    face_interior: Vec<u32>,
}

/// Grid points of one triangle at level `n`.
fn grid_len(n: u32) -> usize {
    ((n + 1) * (n + 2) / 2) as usize
}

impl Tessellation {
    /// Builds the tessellation of `mesh` (its positions are the rest shape used to pick
    /// quad diagonals).
    pub fn new(mesh: &PolyMesh, params: TessellationParams) -> Result<Tessellation, RefineError> {
        let n = params.segments;
        if !(1..=32).contains(&n) {
            return Err(RefineError::Parameter {
                name: "segments",
                value: n as f64,
                expected: "1 to 32 segments per coarse edge",
            });
        }
        mesh.validate()?;
        let (tris, tri_face) = mesh.triangulated_along(params.quad_split == QuadSplit::ShortDiagonal);
        // A quad's two triangles are consecutive; the corners they share are its diagonal.
        let diagonals: Vec<[u32; 2]> = tris
            .windows(2)
            .zip(tri_face.windows(2))
            .filter(|(_, f)| f[0] == f[1])
            .map(|(t, _)| {
                let mut shared = t[0].iter().filter(|v| t[1].contains(v));
                let (x, y) = (shared.next().copied().unwrap_or(0), shared.next().copied().unwrap_or(0));
                ordered(x, y)
            })
            .collect();

        // Unique edges of the triangulation.
        let mut edge_of = std::collections::HashMap::new();
        let mut edges = Vec::new();
        let mut tri_edges = Vec::with_capacity(tris.len());
        for t in &tris {
            let mut te = [0u32; 3];
            for k in 0..3 {
                let key = ordered(t[k], t[(k + 1) % 3]);
                let e = *edge_of.entry(key).or_insert_with(|| {
                    edges.push(key);
                    (edges.len() - 1) as u32
                });
                te[k] = e;
            }
            tri_edges.push(te);
        }
        let mut edge_diagonal = vec![false; edges.len()];
        for d in &diagonals {
            edge_diagonal[edge_of[d] as usize] = true;
        }

        let n_coarse = mesh.n_vertices();
        let per_edge = (n - 1) as usize;
        let per_tri = ((n.max(2) - 1) * (n.max(2) - 2) / 2) as usize;
        let n_detail = n_coarse + edges.len() * per_edge + tris.len() * per_tri;
        let g = grid_len(n);

        // Local grid tables.
        let mut local_ij = Vec::with_capacity(g);
        for j in 0..=n {
            for i in 0..=(n - j) {
                local_ij.push([i as u16, j as u16]);
            }
        }
        let nf = n as f32;
        let mut cubic = Vec::with_capacity(g);
        let mut quadratic = Vec::with_capacity(g);
        for &[i, j] in &local_ij {
            let u = i as f32 / nf;
            let v = j as f32 / nf;
            let w = (1.0 - u - v).max(0.0);
            cubic.push([
                w * w * w,
                u * u * u,
                v * v * v,
                3.0 * w * w * u,
                3.0 * w * u * u,
                3.0 * w * w * v,
                3.0 * u * u * v,
                3.0 * w * v * v,
                3.0 * u * v * v,
                6.0 * w * u * v,
            ]);
            quadratic.push([w * w, u * u, v * v, w * u, u * v, w * v]);
        }
        let strides = strides(n);
        let local_stride = local_ij
            .iter()
            .map(|&[i, j]| *strides.iter().find(|&&s| u32::from(i) % s == 0 && u32::from(j) % s == 0).unwrap_or(&1))
            .collect();

        // Grid -> detail index, owners.
        let edge_point = |e: u32, from: u32, pos: u32| -> u32 {
            let base = (n_coarse + e as usize * per_edge) as u32;
            if edges[e as usize][0] == from { base + pos - 1 } else { base + (n - pos) - 1 }
        };
        let mut grid = Vec::with_capacity(tris.len() * g);
        let mut owner = vec![u32::MAX; n_detail];
        let mut owner_local = vec![0u16; n_detail];
        let mut next_interior = (n_coarse + edges.len() * per_edge) as u32;
        for (ti, t) in tris.iter().enumerate() {
            let te = tri_edges[ti];
            for (l, &[i, j]) in local_ij.iter().enumerate() {
                let (i, j) = (u32::from(i), u32::from(j));
                let d = match (i, j) {
                    (0, 0) => t[0],
                    _ if i == n && j == 0 => t[1],
                    _ if i == 0 && j == n => t[2],
                    (_, 0) => edge_point(te[0], t[0], i),
                    _ if i + j == n => edge_point(te[1], t[1], j),
                    (0, _) => edge_point(te[2], t[2], n - j),
                    _ => {
                        next_interior += 1;
                        next_interior - 1
                    }
                };
                grid.push(d);
                if owner[d as usize] == u32::MAX {
                    owner[d as usize] = ti as u32;
                    owner_local[d as usize] = l as u16;
                }
            }
        }
        debug_assert_eq!(next_interior as usize, n_detail);
        // Coarse vertices on no face own nothing: give them no patch (they never
        // happen after validation of a garment, but an isolated vertex is legal).
        let local = |i: u32, j: u32| local_index(n, i, j);

        let mut indices = Vec::with_capacity(tris.len() * (n * n) as usize);
        for ti in 0..tris.len() {
            let gr = &grid[ti * g..(ti + 1) * g];
            for j in 0..n {
                for i in 0..(n - j) {
                    indices.push([gr[local(i, j)], gr[local(i + 1, j)], gr[local(i, j + 1)]]);
                    if i + j + 1 < n {
                        indices.push([gr[local(i + 1, j)], gr[local(i + 1, j + 1)], gr[local(i, j + 1)]]);
                    }
                }
            }
        }

        // Detail vertex adjacency and unique edges.
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); n_detail];
        let mut detail_edges = Vec::new();
        for tri in &indices {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if !lists[a as usize].contains(&b) {
                    lists[a as usize].push(b);
                    lists[b as usize].push(a);
                    detail_edges.push(ordered(a, b));
                }
            }
        }
        let mut adj_offsets = Vec::with_capacity(n_detail + 1);
        let mut adj = Vec::new();
        adj_offsets.push(0);
        for l in &lists {
            adj.extend_from_slice(l);
            adj_offsets.push(adj.len() as u32);
        }

        // Per polygon face: its boundary edges (diagonals excluded) and the detail
        // vertices strictly inside it.
        let mut face_edges_offsets = vec![0u32];
        let mut face_edges = Vec::new();
        let mut face_interior_offsets = vec![0u32];
        let mut face_interior = Vec::new();
        let mut ti = 0;
        for f in &mesh.faces {
            for (a, b) in f.edges() {
                face_edges.push(edge_of[&ordered(a, b)]);
            }
            face_edges_offsets.push(face_edges.len() as u32);
            let k = if matches!(f, Face::Quad(_)) { 2 } else { 1 };
            for t in ti..ti + k {
                let base = n_coarse + edges.len() * per_edge + t * per_tri;
                face_interior.extend((base..base + per_tri).map(|d| d as u32));
                for &e in &tri_edges[t] {
                    if edge_diagonal[e as usize] && t == ti {
                        let eb = n_coarse + e as usize * per_edge;
                        face_interior.extend((eb..eb + per_edge).map(|d| d as u32));
                    }
                }
            }
            face_interior_offsets.push(face_interior.len() as u32);
            ti += k;
        }

        Ok(Tessellation {
            n,
            n_coarse,
            tris,
            tri_face,
            edges,
            edge_diagonal,
            tri_edges,
            grid,
            owner,
            owner_local,
            indices,
            adj_offsets,
            adj,
            detail_edges,
            local_ij,
            cubic,
            quadratic,
            strides,
            local_stride,
            face_edges_offsets,
            face_edges,
            face_interior_offsets,
            face_interior,
        })
    }

    /// Segments per coarse edge.
    pub fn segments(&self) -> u32 {
        self.n
    }

    /// Coarse vertex count.
    pub fn n_coarse(&self) -> usize {
        self.n_coarse
    }

    /// Detail vertex count.
    pub fn n_detail(&self) -> usize {
        self.owner.len()
    }

    /// The coarse triangles (quads split).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.tris
    }

    /// The coarse polygon face each coarse triangle came from.
    pub fn triangle_face(&self) -> &[u32] {
        &self.tri_face
    }

    /// Unique coarse edges of the triangulation (first index < second).
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// Whether a coarse edge is a quad's split diagonal (not an edge of the cloth mesh).
    pub fn is_diagonal(&self, e: usize) -> bool {
        self.edge_diagonal[e]
    }

    /// The coarse edges of triangle `t`: (v0 v1, v1 v2, v2 v0).
    pub fn triangle_edges(&self, t: usize) -> [u32; 3] {
        self.tri_edges[t]
    }

    /// The detail vertices along coarse edge `e`, from its first vertex to its second
    /// (`n + 1` of them, end points included), written into `out`.
    pub fn edge_chain(&self, e: usize, out: &mut Vec<u32>) {
        let [a, b] = self.edges[e];
        out.clear();
        out.push(a);
        let base = (self.n_coarse + e * (self.n as usize - 1)) as u32;
        out.extend(base..base + self.n - 1);
        out.push(b);
    }

    /// The coarse edge whose interior holds detail vertex `d` (one of the `n - 1`
    /// between its ends in [`Tessellation::edge_chain`]); `None` for a coarse vertex or
    /// a vertex inside a triangle.
    pub fn edge_of(&self, d: usize) -> Option<usize> {
        let per_edge = self.n as usize - 1;
        let k = d.checked_sub(self.n_coarse)?;
        (per_edge > 0 && k < self.edges.len() * per_edge).then(|| k / per_edge)
    }

    /// The detail vertex at grid point `(i, j)` of triangle `t` (barycentric
    /// `(1 - (i+j)/n, i/n, j/n)` on its corners).
    pub fn grid_vertex(&self, t: usize, i: u32, j: u32) -> u32 {
        self.grid[t * grid_len(self.n) + local_index(self.n, i, j)]
    }

    /// Detail indices of triangle `t` in local grid order.
    pub fn triangle_grid(&self, t: usize) -> &[u32] {
        let g = grid_len(self.n);
        &self.grid[t * g..(t + 1) * g]
    }

    /// Local grid coordinates `(i, j)` in grid order.
    pub fn local_ij(&self) -> &[[u16; 2]] {
        &self.local_ij
    }

    /// The fixed detail index buffer (counter-clockwise like the coarse faces).
    pub fn indices(&self) -> &[[u32; 3]] {
        &self.indices
    }

    /// Unique detail edges (first index < second).
    pub fn detail_edges(&self) -> &[[u32; 2]] {
        &self.detail_edges
    }

    /// Detail vertices adjacent to detail vertex `d`.
    pub fn neighbors(&self, d: usize) -> &[u32] {
        &self.adj[self.adj_offsets[d] as usize..self.adj_offsets[d + 1] as usize]
    }

    /// The owning coarse triangle and local grid index of detail vertex `d`; isolated
    /// coarse vertices have owner `u32::MAX`.
    pub fn owner(&self, d: usize) -> (u32, u16) {
        (self.owner[d], self.owner_local[d])
    }

    /// Barycentric coordinates (on the owner's corners) of local grid point `l`.
    pub fn barycentric(&self, l: usize) -> [f32; 3] {
        let [i, j] = self.local_ij[l];
        let (u, v) = (f32::from(i) / self.n as f32, f32::from(j) / self.n as f32);
        [1.0 - u - v, u, v]
    }

    /// Cubic Bernstein weights of local grid point `l`, in the order of
    /// [`crate::pn_patch_point`]'s control points.
    pub fn cubic(&self, l: usize) -> &[f32; 10] {
        &self.cubic[l]
    }

    /// Quadratic weights of local grid point `l` for the PN normal field.
    pub fn quadratic(&self, l: usize) -> &[f32; 6] {
        &self.quadratic[l]
    }

    /// Hierarchy strides, coarsest first (`n`, then `n` divided by its smallest prime
    /// factor, …, 1).
    pub fn strides(&self) -> &[u32] {
        &self.strides
    }

    /// The coarsest stride at which local grid point `l` is a grid vertex.
    pub fn local_stride(&self, l: usize) -> u32 {
        self.local_stride[l]
    }

    /// Number of coarse polygon faces.
    pub fn n_faces(&self) -> usize {
        self.face_edges_offsets.len() - 1
    }

    /// The coarse edges bounding polygon face `f` (diagonals excluded).
    pub fn face_edges(&self, f: usize) -> &[u32] {
        &self.face_edges[self.face_edges_offsets[f] as usize..self.face_edges_offsets[f + 1] as usize]
    }

    /// Detail vertices strictly inside polygon face `f` (not on its boundary edges).
    pub fn face_interior(&self, f: usize) -> &[u32] {
        &self.face_interior[self.face_interior_offsets[f] as usize..self.face_interior_offsets[f + 1] as usize]
    }

    /// Area-weighted coarse vertex normals over the coarse triangles, into `out`.
    pub fn coarse_normals(&self, x: &[Vec3], out: &mut Vec<Vec3>) {
        out.clear();
        out.resize(self.n_coarse, Vec3::zeros());
        for t in &self.tris {
            let [a, b, c] = t.map(|i| x[i as usize]);
            let nrm = (b - a).cross(&(c - a));
            for &i in t {
                out[i as usize] += nrm;
            }
        }
        for nrm in out.iter_mut() {
            *nrm = nrm.try_normalize(1e-20).unwrap_or_else(Vec3::zeros);
        }
    }
}

/// Index of grid point `(i, j)` in a triangle's local grid order (rows of constant `j`,
/// `i` from 0 to `n − j`).
pub(crate) fn local_index(n: u32, i: u32, j: u32) -> usize {
    (j * (n + 1) - j * j.saturating_sub(1) / 2 + i) as usize
}

fn ordered(a: u32, b: u32) -> [u32; 2] {
    if a < b { [a, b] } else { [b, a] }
}

fn strides(n: u32) -> Vec<u32> {
    let mut out = vec![n];
    let mut s = n;
    while s > 1 {
        let p = (2..=s).find(|&p| s.is_multiple_of(p)).unwrap_or(s);
        s /= p;
        out.push(s);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strides_descend_by_prime_factors() {
        assert_eq!(strides(6), vec![6, 3, 1]);
        assert_eq!(strides(8), vec![8, 4, 2, 1]);
        assert_eq!(strides(5), vec![5, 1]);
        assert_eq!(strides(1), vec![1]);
    }
}
