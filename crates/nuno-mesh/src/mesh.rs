use crate::{MeshError, Vec2, Vec3};

/// One polygon: a triangle or a quad, vertices counter-clockwise seen from the front.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Face {
    /// Three vertex indices.
    Tri([u32; 3]),
    /// Four vertex indices, in order around the quad.
    Quad([u32; 4]),
}

impl Face {
    /// The vertex indices, in order.
    pub fn vertices(&self) -> &[u32] {
        match self {
            Face::Tri(v) => v,
            Face::Quad(v) => v,
        }
    }

    /// Mutable access to the vertex indices.
    pub fn vertices_mut(&mut self) -> &mut [u32] {
        match self {
            Face::Tri(v) => v,
            Face::Quad(v) => v,
        }
    }

    /// Number of corners (3 or 4).
    pub fn n_corners(&self) -> usize {
        self.vertices().len()
    }

    /// The face's directed edges `(v[k], v[k+1])`, wrapping around.
    pub fn edges(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        let v = self.vertices();
        (0..v.len()).map(move |k| (v[k], v[(k + 1) % v.len()]))
    }

    /// Builds a face from 3 or 4 indices.
    pub fn from_slice(v: &[u32]) -> Option<Face> {
        match *v {
            [a, b, c] => Some(Face::Tri([a, b, c])),
            [a, b, c, d] => Some(Face::Quad([a, b, c, d])),
            _ => None,
        }
    }
}

/// A polygon mesh of triangles and quads, positions in metres.
///
/// Plain data: every field is public and may be edited; call [`PolyMesh::validate`]
/// after editing, and rebuild any [`crate::Topology`] derived from it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolyMesh {
    /// Vertex positions (m).
    pub positions: Vec<Vec3>,
    /// Faces, indexing `positions`.
    pub faces: Vec<Face>,
    /// Texture coordinates; may be empty.
    pub uvs: Vec<Vec2>,
    /// Per face, the same shape as `faces` but indexing `uvs`; empty when `uvs` is.
    pub face_uvs: Vec<Face>,
    /// Names of face groups (OBJ `g`/`o`); index 0 is the group of faces before any `g`.
    pub group_names: Vec<String>,
    /// Per face, an index into `group_names`; empty when there are no groups.
    pub face_groups: Vec<u32>,
}

/// Faces whose area is below this (m²) are degenerate: a 0.03 mm square, far below any
/// garment or body element (the finest here are ~2 cm).
const MIN_FACE_AREA_M2: f32 = 1e-9;

impl PolyMesh {
    /// A mesh from positions and faces, with no UVs or groups.
    pub fn new(positions: Vec<Vec3>, faces: Vec<Face>) -> Self {
        PolyMesh { positions, faces, ..Default::default() }
    }

    /// One mesh of several pieces, in order: each piece's faces renumbered after the
    /// vertices of the pieces before it. Positions and faces only (no UVs or groups):
    /// for scenes built of separate parts (limbs of a test body, two panels, a label
    /// over a sheet).
    pub fn joined(parts: &[PolyMesh]) -> PolyMesh {
        let mut out = PolyMesh::default();
        for part in parts {
            let offset = out.positions.len() as u32;
            out.positions.extend_from_slice(&part.positions);
            out.faces.extend(part.faces.iter().map(|f| {
                let mut f = *f;
                f.vertices_mut().iter_mut().for_each(|v| *v += offset);
                f
            }));
        }
        out
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of faces.
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }

    /// Counts of (triangles, quads).
    pub fn face_counts(&self) -> (usize, usize) {
        let quads = self.faces.iter().filter(|f| matches!(f, Face::Quad(_))).count();
        (self.faces.len() - quads, quads)
    }

    /// Checks coordinates are finite and within [`crate::MAX_COORDINATE_M`], indices in
    /// range, and no face is degenerate.
    ///
    /// The first problem found is returned, naming the element.
    pub fn validate(&self) -> Result<(), MeshError> {
        for (vertex, p) in self.positions.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(MeshError::NonFiniteVertex { vertex, value: [p.x, p.y, p.z] });
            }
            if p.iter().any(|c| c.abs() > crate::MAX_COORDINATE_M) {
                return Err(MeshError::FarVertex { vertex, value: [p.x, p.y, p.z] });
            }
        }
        let n_vertices = self.positions.len();
        for (face, f) in self.faces.iter().enumerate() {
            let v = f.vertices();
            if let Some(&vertex) = v.iter().find(|&&i| i as usize >= n_vertices) {
                return Err(MeshError::IndexOutOfRange { face, vertex, n_vertices });
            }
            for a in 0..v.len() {
                for b in a + 1..v.len() {
                    if v[a] == v[b] {
                        return Err(MeshError::DegenerateFace { face, reason: "a vertex is repeated" });
                    }
                }
            }
            if self.face_area(face) < MIN_FACE_AREA_M2 {
                return Err(MeshError::DegenerateFace { face, reason: "its area is (near) zero" });
            }
        }
        if !self.face_uvs.is_empty() && self.face_uvs.len() != self.faces.len() {
            return Err(MeshError::Empty("face_uvs must be empty or one per face"));
        }
        Ok(())
    }

    /// Area-weighted normal vector of a face (length = area, m²).
    ///
    /// For a quad this is half the cross product of its diagonals, exact for planar
    /// quads and the standard vector area for non-planar ones.
    pub fn face_vector_area(&self, face: usize) -> Vec3 {
        face_vector_area(&self.positions, &self.faces[face])
    }

    /// Area of a face (m²).
    pub fn face_area(&self, face: usize) -> f32 {
        self.face_vector_area(face).norm()
    }

    /// Area-weighted vertex normals, written into `out` (resized to the vertex count).
    ///
    /// Vertices on no face get a zero normal.
    pub fn vertex_normals_into(&self, out: &mut Vec<Vec3>) {
        vertex_normals_into(&self.positions, &self.faces, out);
    }

    /// Axis-aligned bounds `(min, max)`; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(self.positions.iter().fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p))))
    }

    /// The faces of one named group, as a mesh with only the vertices they use.
    ///
    /// Returns the sub-mesh and, for each of its vertices, the index it had here.
    pub fn group_submesh(&self, name: &str) -> Result<(PolyMesh, Vec<u32>), MeshError> {
        let Some(g) = self.group_names.iter().position(|n| n == name) else {
            return Err(MeshError::NoSuchGroup { name: name.to_owned(), available: self.group_names.clone() });
        };
        let faces: Vec<usize> =
            (0..self.faces.len()).filter(|&f| self.face_groups.get(f).copied() == Some(g as u32)).collect();
        Ok(self.face_subset(&faces))
    }

    /// The given faces as a mesh with only the vertices they use (UVs kept).
    ///
    /// Returns the sub-mesh and, for each of its vertices, the index it had here.
    pub fn face_subset(&self, faces: &[usize]) -> (PolyMesh, Vec<u32>) {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut old_of_new = Vec::new();
        let mut uv_remap = vec![u32::MAX; self.uvs.len()];
        let mut sub = PolyMesh::default();
        for &f in faces {
            let mut face = self.faces[f];
            for v in face.vertices_mut() {
                if remap[*v as usize] == u32::MAX {
                    remap[*v as usize] = old_of_new.len() as u32;
                    old_of_new.push(*v);
                    sub.positions.push(self.positions[*v as usize]);
                }
                *v = remap[*v as usize];
            }
            sub.faces.push(face);
            if let Some(fuv) = self.face_uvs.get(f) {
                let mut fuv = *fuv;
                for t in fuv.vertices_mut() {
                    if uv_remap[*t as usize] == u32::MAX {
                        uv_remap[*t as usize] = sub.uvs.len() as u32;
                        sub.uvs.push(self.uvs[*t as usize]);
                    }
                    *t = uv_remap[*t as usize];
                }
                sub.face_uvs.push(fuv);
            }
        }
        (sub, old_of_new)
    }

    /// Makes the winding of every face agree with its neighbours', flipping as few faces
    /// as possible per connected component (the majority orientation wins).
    ///
    /// Returns how many faces were flipped. Fails on a non-orientable component (a
    /// Möbius strip) or a non-manifold edge, naming it. Real garments need this: the
    /// MakeHuman blouse has a patch of faces wound the other way.
    pub fn orient_consistently(&mut self) -> Result<usize, MeshError> {
        use std::collections::HashMap;
        let mut edge_faces: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
        for (fi, f) in self.faces.iter().enumerate() {
            for (a, b) in f.edges() {
                edge_faces.entry((a.min(b), a.max(b))).or_default().push(fi as u32);
            }
        }
        if let Some(((a, b), fs)) = edge_faces.iter().find(|(_, fs)| fs.len() > 2) {
            return Err(MeshError::NonManifoldEdge { a: *a, b: *b, n_faces: fs.len(), faces: fs.clone() });
        }
        let traverses = |f: &Face, a: u32, b: u32| f.edges().any(|e| e == (a, b));
        // flip[f]: None = not visited; Some(x) = flip relative to the file when x.
        let mut flip: Vec<Option<bool>> = vec![None; self.faces.len()];
        let mut total = 0;
        for seed in 0..self.faces.len() {
            if flip[seed].is_some() {
                continue;
            }
            flip[seed] = Some(false);
            let mut component = vec![seed];
            let mut stack = vec![seed];
            while let Some(f) = stack.pop() {
                let ff = flip[f].unwrap_or(false);
                let face = self.faces[f];
                for (a, b) in face.edges() {
                    // Direction f traverses (a,b) after its flip.
                    let (da, db) = if ff { (b, a) } else { (a, b) };
                    for &g in &edge_faces[&(a.min(b), a.max(b))] {
                        let g = g as usize;
                        if g == f {
                            continue;
                        }
                        // g must traverse (db, da); does it as stored?
                        let want_flip = !traverses(&self.faces[g], db, da);
                        match flip[g] {
                            None => {
                                flip[g] = Some(want_flip);
                                component.push(g);
                                stack.push(g);
                            }
                            Some(x) if x != want_flip => {
                                return Err(MeshError::InconsistentOrientation {
                                    a: a.min(b),
                                    b: a.max(b),
                                    face_a: f as u32,
                                    face_b: g as u32,
                                });
                            }
                            Some(_) => {}
                        }
                    }
                }
            }
            let n_flipped = component.iter().filter(|&&f| flip[f] == Some(true)).count();
            let invert = 2 * n_flipped > component.len();
            for &f in &component {
                if (flip[f] == Some(true)) != invert {
                    self.faces[f].vertices_mut().reverse();
                    if let Some(t) = self.face_uvs.get_mut(f) {
                        t.vertices_mut().reverse();
                    }
                    total += 1;
                }
            }
        }
        Ok(total)
    }

    /// Multiplies every position by `factor` (a unit change).
    pub fn scale(&mut self, factor: f32) {
        for p in &mut self.positions {
            *p *= factor;
        }
    }

    /// Splits every quad into two triangles along its shorter diagonal.
    ///
    /// Returns, per output triangle, the face it came from.
    pub fn triangulated(&self) -> (Vec<[u32; 3]>, Vec<u32>) {
        self.triangulated_along(true)
    }

    /// Splits every quad into two triangles along its shorter diagonal (`shorter`) or
    /// its longer one. A quad's two triangles are consecutive and share the diagonal:
    /// `[a, b, c], [a, c, d]` (diagonal a–c) or `[a, b, d], [b, c, d]` (diagonal b–d).
    ///
    /// Returns, per output triangle, the face it came from.
    pub fn triangulated_along(&self, shorter: bool) -> (Vec<[u32; 3]>, Vec<u32>) {
        let mut tris = Vec::with_capacity(self.faces.len() * 2);
        let mut origin = Vec::with_capacity(self.faces.len() * 2);
        for (fi, f) in self.faces.iter().enumerate() {
            match *f {
                Face::Tri(t) => {
                    tris.push(t);
                    origin.push(fi as u32);
                }
                Face::Quad([a, b, c, d]) => {
                    let p = |i: u32| self.positions[i as usize];
                    let ac_shorter = (p(a) - p(c)).norm_squared() <= (p(b) - p(d)).norm_squared();
                    if ac_shorter == shorter {
                        tris.extend([[a, b, c], [a, c, d]]);
                    } else {
                        tris.extend([[a, b, d], [b, c, d]]);
                    }
                    origin.extend([fi as u32, fi as u32]);
                }
            }
        }
        (tris, origin)
    }
}

/// Vector area of a face over a position slice (length = area, direction = normal).
pub(crate) fn face_vector_area(positions: &[Vec3], face: &Face) -> Vec3 {
    let p = |i: u32| positions[i as usize];
    match *face {
        Face::Tri([a, b, c]) => 0.5 * (p(b) - p(a)).cross(&(p(c) - p(a))),
        Face::Quad([a, b, c, d]) => 0.5 * (p(c) - p(a)).cross(&(p(d) - p(b))),
    }
}

/// Area-weighted unit vertex normals of `faces` over `positions`, into `out` (resized
/// to the vertex count; vertices on no face get a zero normal). Allocation-free once
/// `out` has the right size, so per-frame callers (skinning) reuse one buffer.
pub fn vertex_normals_into(positions: &[Vec3], faces: &[Face], out: &mut Vec<Vec3>) {
    out.clear();
    out.resize(positions.len(), Vec3::zeros());
    for f in faces {
        let n = face_vector_area(positions, f);
        for &v in f.vertices() {
            out[v as usize] += n;
        }
    }
    for n in out.iter_mut() {
        let len = n.norm();
        if len > 0.0 {
            *n /= len;
        }
    }
}
