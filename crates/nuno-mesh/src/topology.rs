use std::collections::HashMap;

use crate::{MeshError, PolyMesh, Vec3};

/// Marks "no face" in [`Topology::edge_faces`] (the missing side of a boundary edge).
pub const NO_FACE: u32 = u32::MAX;

/// Compressed adjacency lists: for item `i`, the entries `items[offsets[i]..offsets[i+1]]`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Adjacency {
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl Adjacency {
    /// Builds from per-item lists.
    pub fn from_lists(lists: &[Vec<u32>]) -> Self {
        let mut offsets = Vec::with_capacity(lists.len() + 1);
        let mut items = Vec::with_capacity(lists.iter().map(Vec::len).sum());
        offsets.push(0);
        for l in lists {
            items.extend_from_slice(l);
            offsets.push(items.len() as u32);
        }
        Adjacency { offsets, items }
    }

    /// The entries of item `i`.
    pub fn of(&self, i: usize) -> &[u32] {
        &self.items[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Number of items (not entries).
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True when there are no items.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Connectivity derived from a [`PolyMesh`]: edges, faces beside them, neighbours, boundaries.
///
/// Building it checks that the mesh is 2-manifold along edges (at most two faces per
/// edge) and consistently oriented (the two faces of an interior edge traverse it in
/// opposite directions), naming the edge at fault otherwise.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topology {
    /// Unique undirected edges, each `[a, b]` with `a < b`.
    pub edges: Vec<[u32; 2]>,
    /// Per edge, the faces beside it; the second is [`NO_FACE`] on a boundary edge.
    pub edge_faces: Vec<[u32; 2]>,
    /// Per face, the edge index of each of its sides (side `k` joins corners `k` and `k+1`).
    pub face_edges: Vec<[u32; 4]>,
    /// Per vertex, its neighbours along edges, sorted.
    pub vertex_neighbors: Adjacency,
    /// Per vertex, the edge index towards each neighbour (parallel to `vertex_neighbors`).
    pub vertex_edges: Adjacency,
    /// Per vertex, the faces that use it.
    pub vertex_faces: Adjacency,
    /// Boundary loops, each a closed sequence of vertices in the order of the faces'
    /// winding (so the surface lies to the left when walking a loop seen from the front).
    pub boundary_loops: Vec<Vec<u32>>,
}

impl Topology {
    /// Derives the topology of `mesh`. The mesh should already pass [`PolyMesh::validate`].
    pub fn new(mesh: &PolyMesh) -> Result<Topology, MeshError> {
        let nv = mesh.n_vertices();
        let mut edge_of: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.n_faces() * 2);
        let mut edges: Vec<[u32; 2]> = Vec::new();
        let mut edge_faces: Vec<[u32; 2]> = Vec::new();
        // Direction in which the first face traverses each edge (true: a->b with a<b).
        let mut first_dir: Vec<bool> = Vec::new();
        let mut extra_faces: HashMap<u32, Vec<u32>> = HashMap::new();
        let mut face_edges = Vec::with_capacity(mesh.n_faces());
        let mut vertex_faces = vec![Vec::new(); nv];
        for (fi, f) in mesh.faces.iter().enumerate() {
            let fi = fi as u32;
            let mut fe = [u32::MAX; 4];
            for (k, (a, b)) in f.edges().enumerate() {
                let key = (a.min(b), a.max(b));
                let forward = a < b;
                let e = *edge_of.entry(key).or_insert_with(|| {
                    edges.push([key.0, key.1]);
                    edge_faces.push([NO_FACE, NO_FACE]);
                    first_dir.push(forward);
                    edges.len() as u32 - 1
                });
                let ef = &mut edge_faces[e as usize];
                if ef[0] == NO_FACE {
                    ef[0] = fi;
                } else if ef[1] == NO_FACE {
                    if first_dir[e as usize] == forward {
                        return Err(MeshError::InconsistentOrientation {
                            a: key.0,
                            b: key.1,
                            face_a: ef[0],
                            face_b: fi,
                        });
                    }
                    ef[1] = fi;
                } else {
                    extra_faces.entry(e).or_default().push(fi);
                }
                fe[k] = e;
            }
            face_edges.push(fe);
            for &v in f.vertices() {
                vertex_faces[v as usize].push(fi);
            }
        }
        if let Some((&e, extra)) = extra_faces.iter().min_by_key(|(e, _)| **e) {
            let [a, b] = edges[e as usize];
            let mut faces = edge_faces[e as usize].to_vec();
            faces.extend(extra.iter().take(1));
            return Err(MeshError::NonManifoldEdge { a, b, n_faces: 2 + extra.len(), faces });
        }

        let mut nbr: Vec<Vec<(u32, u32)>> = vec![Vec::new(); nv];
        for (e, &[a, b]) in edges.iter().enumerate() {
            nbr[a as usize].push((b, e as u32));
            nbr[b as usize].push((a, e as u32));
        }
        for l in &mut nbr {
            l.sort_unstable();
        }
        let neighbor_lists: Vec<Vec<u32>> = nbr.iter().map(|l| l.iter().map(|x| x.0).collect()).collect();
        let edge_lists: Vec<Vec<u32>> = nbr.iter().map(|l| l.iter().map(|x| x.1).collect()).collect();

        let boundary_loops = boundary_loops(mesh, &edge_faces, &face_edges);
        Ok(Topology {
            edges,
            edge_faces,
            face_edges,
            vertex_neighbors: Adjacency::from_lists(&neighbor_lists),
            vertex_edges: Adjacency::from_lists(&edge_lists),
            vertex_faces: Adjacency::from_lists(&vertex_faces),
            boundary_loops,
        })
    }

    /// The edge joining `a` and `b`, if any.
    pub fn edge_between(&self, a: u32, b: u32) -> Option<u32> {
        let nb = self.vertex_neighbors.of(a as usize);
        nb.binary_search(&b).ok().map(|k| self.vertex_edges.of(a as usize)[k])
    }

    /// True when the edge has a face on one side only.
    pub fn is_boundary_edge(&self, e: usize) -> bool {
        self.edge_faces[e][1] == NO_FACE
    }

    /// Per vertex, whether it lies on a boundary loop.
    pub fn boundary_vertices(&self) -> Vec<bool> {
        let mut on = vec![false; self.vertex_neighbors.len()];
        for l in &self.boundary_loops {
            for &v in l {
                on[v as usize] = true;
            }
        }
        on
    }

    /// Pairs of boundary vertices that face each other across a gap in the surface: the
    /// two edges of a front opening that overlap or nearly meet (a buttoned placket).
    ///
    /// For each boundary vertex, the nearest other boundary vertex within `max_gap_m`
    /// that is far from it *along* the boundary (round its loop farther than four times
    /// their distance, or on another loop); a pair is kept when the choice is mutual,
    /// so each vertex is in at most one pair. Each pair is `[a, b]` with `a < b`, in
    /// ascending order. Neighbours along one edge of the opening are never paired (the
    /// way round between them is about their distance), and a hem's opposite sides are
    /// farther apart than any gap of a closure. Both are on one piece of cloth (one
    /// connected component): two pieces lying close (a T-shirt's hem over the waistband
    /// of the trousers it comes with) are layers, not an opening.
    pub fn closure_pairs(&self, positions: &[Vec3], max_gap_m: f32) -> Vec<[u32; 2]> {
        let (piece, _) = self.components();
        // Per boundary vertex: its loop, and its distance from the loop's start along it.
        let mut on_loop: Vec<(u32, usize, f32)> = Vec::new();
        let mut loop_length = Vec::with_capacity(self.boundary_loops.len());
        for (l, verts) in self.boundary_loops.iter().enumerate() {
            let mut along = 0.0f32;
            for (k, &v) in verts.iter().enumerate() {
                if k > 0 {
                    along += (positions[v as usize] - positions[verts[k - 1] as usize]).norm();
                }
                on_loop.push((v, l, along));
            }
            let closing = match (verts.first(), verts.last()) {
                (Some(&a), Some(&b)) => (positions[a as usize] - positions[b as usize]).norm(),
                _ => 0.0,
            };
            loop_length.push(along + closing);
        }
        let around = |a: &(u32, usize, f32), b: &(u32, usize, f32)| {
            if a.1 != b.1 {
                return f32::INFINITY;
            }
            let d = (a.2 - b.2).abs();
            d.min(loop_length[a.1] - d)
        };
        let nearest: Vec<Option<usize>> = on_loop
            .iter()
            .map(|a| {
                let pa = positions[a.0 as usize];
                on_loop
                    .iter()
                    .enumerate()
                    .filter_map(|(k, b)| {
                        let d = (positions[b.0 as usize] - pa).norm();
                        let same_piece = piece[a.0 as usize] == piece[b.0 as usize];
                        (b.0 != a.0 && same_piece && d <= max_gap_m && around(a, b) > 4.0 * d).then_some((k, d))
                    })
                    .min_by(|x, y| x.1.total_cmp(&y.1))
                    .map(|(k, _)| k)
            })
            .collect();
        let mut pairs: Vec<[u32; 2]> = nearest
            .iter()
            .enumerate()
            .filter_map(|(k, &m)| {
                let m = m?;
                (nearest[m] == Some(k) && on_loop[k].0 < on_loop[m].0).then_some([on_loop[k].0, on_loop[m].0])
            })
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        pairs
    }

    /// Number of connected components (over edges; isolated vertices count as one each).
    pub fn n_components(&self) -> usize {
        self.components().1
    }

    /// Per vertex, its connected component (over edges; numbered 0, 1, … in the order
    /// of their lowest vertex), and the number of components.
    pub fn components(&self) -> (Vec<u32>, usize) {
        let n = self.vertex_neighbors.len();
        let mut component = vec![u32::MAX; n];
        let mut stack = Vec::new();
        let mut count = 0u32;
        for s in 0..n {
            if component[s] != u32::MAX {
                continue;
            }
            component[s] = count;
            stack.push(s as u32);
            while let Some(v) = stack.pop() {
                for &w in self.vertex_neighbors.of(v as usize) {
                    if component[w as usize] == u32::MAX {
                        component[w as usize] = count;
                        stack.push(w);
                    }
                }
            }
            count += 1;
        }
        (component, count as usize)
    }

    /// Euler characteristic V - E + F.
    pub fn euler_characteristic(&self, n_faces: usize) -> i64 {
        self.vertex_neighbors.len() as i64 - self.edges.len() as i64 + n_faces as i64
    }
}

/// Walks boundary half-edges (in face winding order) into closed loops.
fn boundary_loops(mesh: &PolyMesh, edge_faces: &[[u32; 2]], face_edges: &[[u32; 4]]) -> Vec<Vec<u32>> {
    // Outgoing boundary half-edges per vertex; a "bow-tie" vertex can have several.
    let mut next: HashMap<u32, Vec<u32>> = HashMap::new();
    for (fi, f) in mesh.faces.iter().enumerate() {
        for (k, (a, b)) in f.edges().enumerate() {
            if edge_faces[face_edges[fi][k] as usize][1] == NO_FACE {
                next.entry(a).or_default().push(b);
            }
        }
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut loops = Vec::new();
    for s in starts {
        while next.get(&s).is_some_and(|l| !l.is_empty()) {
            let mut lp = vec![s];
            let mut v = s;
            while let Some(w) = next.get_mut(&v).and_then(Vec::pop) {
                if w == s {
                    break;
                }
                lp.push(w);
                v = w;
            }
            loops.push(lp);
        }
    }
    loops
}
