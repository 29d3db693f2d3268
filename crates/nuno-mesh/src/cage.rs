//! Coarse cages: "model no more than a scene needs".
//!
//! The shared garments have ~2,000 vertices; the paper simulates ~300 particles.
//! [`build_cage`] decimates a garment to a target vertex count and returns a
//! quad-dominant coarse mesh whose vertices are a **subset of the garment's own
//! vertices**, at their rest positions: every coarse spring therefore starts at its
//! rest length, and nothing starts strained.
//!
//! # Method
//! 0. A connected piece of the garment holding less cloth than one cage vertex stands
//!    for (a printed label, a decal: its share of the target, by area, under one
//!    vertex) is left out; its vertices ride on the nearest face of the rest
//!    ([`Cage::dropped_components`]).
//! 1. The garment is triangulated (quads along the shorter diagonal).
//! 2. Half-edge collapses `u → v` (u disappears into v, which keeps its position) are
//!    taken cheapest first. The cost is the squared length of the longest edge the
//!    collapse would leave around v (so elements come out even, which keeps the coarse
//!    model's stable step large) plus the quadric error of v for u's and v's planes
//!    (Garland & Heckbert 1997), so shape is kept where the garment bends.
//! 3. A collapse is refused when it would break the mesh or its features: the link
//!    condition (manifoldness), a face flipping or becoming a sliver (minimum angle
//!    below 12°; detail far finer than the cage may pass through the slivers it already
//!    has where the strict rule leaves it uncollapsed, see [`build_cage`]), a boundary
//!    vertex leaving its boundary loop or a loop dropping below
//!    `min_loop_vertices`, or an interior edge bridging two boundary vertices. So hems,
//!    cuffs, necks and waistbands are kept, as loops of original boundary vertices.
//! 4. Symmetry: if the garment is mirror-symmetric in X (every vertex has a mirror
//!    within 1 mm), collapses are made in mirror pairs, so the cage is symmetric too.
//! 5. Triangle pairs are merged into quads, best-shaped first (planar within 30°,
//!    corner angles near 90°), giving a quad-dominant cage like the paper's dress (267
//!    quads, 63 triangles).
//!
//! [`Cage`] keeps the mapping back: per cage vertex the original vertex, per original
//! vertex the cage face it lies on (with weights on that face's corners), and per cage
//! edge the cloth's length along the original garment between its ends.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use crate::geometry::closest_point_on_triangle;
use crate::{Adjacency, Face, MeshError, PolyMesh, Topology, Vec3};

/// Settings of [`build_cage`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CageParams {
    /// How many vertices the cage should have.
    pub target_vertices: usize,
    /// Smallest number of vertices a boundary loop keeps. Default 6: a cuff or a neck
    /// stays a ring, not a triangle.
    pub min_loop_vertices: usize,
    /// Merge triangle pairs into quads. Default true.
    pub quads: bool,
    /// Keep mirror symmetry in X when the garment has it. Default true.
    pub symmetry: bool,
}

impl CageParams {
    /// Target vertex count for a garment of `area_m2`: 600 per m², the paper's density
    /// (its blouse: 362 coarse vertices; ours, 0.60 m², gets 360), so about 300 for a
    /// dress-sized garment; at least 40.
    pub fn for_area(area_m2: f32) -> CageParams {
        let target = ((600.0 * area_m2).round() as usize).max(40);
        CageParams { target_vertices: target, min_loop_vertices: 6, quads: true, symmetry: true }
    }
}

/// A coarse cage over a detailed garment, with the mapping between them.
#[derive(Clone, Debug)]
pub struct Cage {
    /// The coarse mesh (positions are the garment's rest positions of kept vertices).
    pub mesh: PolyMesh,
    /// Per cage vertex, the garment vertex it is.
    pub original_vertex: Vec<u32>,
    /// Per garment vertex, the cage face it lies closest to.
    pub face_of_vertex: Vec<u32>,
    /// Per garment vertex, its weights on that face's corners (a triangle's fourth is 0).
    pub weights_of_vertex: Vec<[f32; 4]>,
    /// Per cage face, the garment vertices mapped to it.
    pub vertices_of_face: Adjacency,
    /// Whether collapses were made in mirror pairs.
    pub symmetric: bool,
    /// Connected components of the garment left out of the cage: each held less cloth
    /// than one cage vertex stands for (a decal, a label). Their vertices are mapped to
    /// the nearest cage face like every other garment vertex.
    pub dropped_components: usize,
    /// Garment vertices on those components.
    pub dropped_vertices: usize,
    /// Whether detail far finer than the cage was collapsed through the slivers it
    /// had (see [`build_cage`]).
    pub fine_detail_collapsed: bool,
}

impl Cage {
    /// The shortest edge of the cage mesh (m; infinite for a cage without faces).
    pub fn shortest_edge_m(&self) -> f32 {
        let p = &self.mesh.positions;
        self.mesh
            .faces
            .iter()
            .flat_map(|f| {
                let v = f.vertices();
                (0..v.len()).map(move |k| (p[v[k] as usize] - p[v[(k + 1) % v.len()] as usize]).norm())
            })
            .fold(f32::INFINITY, f32::min)
    }

    /// The cloth's length along the original garment between the ends of each cage
    /// edge (m), for `topo = Topology::new(&self.mesh)`: the shortest path over the
    /// garment's edges and quad diagonals. This is the length the cloth has there, the
    /// rest length the surface stage restores (M10); the coarse springs themselves rest
    /// at the straight distance, which is where their ends start.
    pub fn cloth_lengths(&self, garment: &PolyMesh, topo: &Topology) -> Vec<f32> {
        let graph = path_graph(garment);
        topo.edges
            .iter()
            .map(|&[a, b]| {
                let (oa, ob) = (self.original_vertex[a as usize], self.original_vertex[b as usize]);
                let chord = (garment.positions[oa as usize] - garment.positions[ob as usize]).norm();
                shortest_path(&graph, oa, ob, 3.0 * chord + 1e-6).unwrap_or(chord)
            })
            .collect()
    }
}

#[derive(Clone, Copy, Debug)]
struct Candidate {
    cost: f32,
    u: u32,
    v: u32,
    stamp: (u32, u32),
}

impl PartialEq for Candidate {
    fn eq(&self, o: &Self) -> bool {
        self.cost == o.cost
    }
}
impl Eq for Candidate {}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Candidate {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on cost; ties broken by indices for determinism.
        o.cost.total_cmp(&self.cost).then_with(|| (o.u, o.v).cmp(&(self.u, self.v)))
    }
}

/// A symmetric 4×4 quadric as its 10 distinct coefficients.
type Quadric = [f64; 10];

fn plane_quadric(n: Vec3, p: Vec3, w: f64) -> Quadric {
    let (a, b, c) = (f64::from(n.x), f64::from(n.y), f64::from(n.z));
    let d = -(a * f64::from(p.x) + b * f64::from(p.y) + c * f64::from(p.z));
    [a * a * w, a * b * w, a * c * w, a * d * w, b * b * w, b * c * w, b * d * w, c * c * w, c * d * w, d * d * w]
}

fn quadric_error(q: &Quadric, p: Vec3) -> f64 {
    let (x, y, z) = (f64::from(p.x), f64::from(p.y), f64::from(p.z));
    q[0] * x * x
        + 2.0 * q[1] * x * y
        + 2.0 * q[2] * x * z
        + 2.0 * q[3] * x
        + q[4] * y * y
        + 2.0 * q[5] * y * z
        + 2.0 * q[6] * y
        + q[7] * z * z
        + 2.0 * q[8] * z
        + q[9]
}

struct Simplifier<'a> {
    p: &'a [Vec3],
    tris: Vec<[u32; 3]>,
    tri_alive: Vec<bool>,
    vtris: Vec<Vec<u32>>,
    alive: Vec<bool>,
    boundary: Vec<bool>,
    loop_of: Vec<u32>,
    loop_size: Vec<usize>,
    q: Vec<Quadric>,
    stamp: Vec<u32>,
    mirror: Option<Vec<u32>>,
    min_loop: usize,
    n_alive: usize,
    /// Edges shorter than this (m) may collapse through slivers the garment already
    /// has; 0 for none.
    fine_m: f32,
}

/// The smallest corner angle of a triangle (radians).
fn min_angle(t: &[Vec3; 3]) -> f32 {
    (0..3).map(|k| (t[(k + 1) % 3] - t[k]).angle(&(t[(k + 2) % 3] - t[k]))).fold(f32::INFINITY, f32::min)
}

/// Mirror in X of each vertex (within 1 mm), or `None` if the mesh is not symmetric.
fn mirror_map(positions: &[Vec3]) -> Option<Vec<u32>> {
    let cell = 0.002f32;
    let key = |p: &Vec3| ((p.x / cell).round() as i64, (p.y / cell).round() as i64, (p.z / cell).round() as i64);
    let mut grid: HashMap<(i64, i64, i64), Vec<u32>> = HashMap::new();
    for (i, p) in positions.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i as u32);
    }
    let mut m = vec![u32::MAX; positions.len()];
    for (i, p) in positions.iter().enumerate() {
        let q = Vec3::new(-p.x, p.y, p.z);
        let (kx, ky, kz) = key(&q);
        let mut best = (u32::MAX, 1e-3f32);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    for &j in grid.get(&(kx + dx, ky + dy, kz + dz)).into_iter().flatten() {
                        let d = (positions[j as usize] - q).norm();
                        if d < best.1 {
                            best = (j, d);
                        }
                    }
                }
            }
        }
        if best.0 == u32::MAX {
            return None;
        }
        m[i] = best.0;
    }
    // The map must be an involution.
    m.iter().enumerate().all(|(i, &j)| m[j as usize] == i as u32).then_some(m)
}

impl Simplifier<'_> {
    fn neighbors(&self, u: u32) -> Vec<u32> {
        let mut n: Vec<u32> = Vec::with_capacity(8);
        for &t in &self.vtris[u as usize] {
            if self.tri_alive[t as usize] {
                for &w in &self.tris[t as usize] {
                    if w != u && !n.contains(&w) {
                        n.push(w);
                    }
                }
            }
        }
        n
    }

    fn faces_with(&self, u: u32, v: u32) -> Vec<u32> {
        self.vtris[u as usize]
            .iter()
            .copied()
            .filter(|&t| self.tri_alive[t as usize] && self.tris[t as usize].contains(&v))
            .collect()
    }

    /// The longest edge the collapse would leave around v (squared), plus the quadric
    /// error of v: short stars go first, so elements come out even.
    fn cost(&self, u: u32, v: u32) -> f32 {
        let pv = self.p[v as usize];
        let mut longest = (self.p[u as usize] - pv).norm_squared();
        for w in self.neighbors(u) {
            if w != v {
                longest = longest.max((self.p[w as usize] - pv).norm_squared());
            }
        }
        let mut q = self.q[u as usize];
        for (a, b) in q.iter_mut().zip(&self.q[v as usize]) {
            *a += *b;
        }
        longest + quadric_error(&q, pv).max(0.0) as f32
    }

    /// Whether collapsing u into v keeps the mesh manifold, unflipped and its features.
    fn valid(&self, u: u32, v: u32) -> bool {
        if !self.alive[u as usize] || !self.alive[v as usize] {
            return false;
        }
        let shared = self.faces_with(u, v);
        if shared.is_empty() {
            return false;
        }
        let edge_is_boundary = shared.len() == 1;
        let (bu, bv) = (self.boundary[u as usize], self.boundary[v as usize]);
        if bu {
            // A boundary vertex only moves along its own boundary, and loops stay rings.
            if !edge_is_boundary || self.loop_of[u as usize] != self.loop_of[v as usize] {
                return false;
            }
            if self.loop_size[self.loop_of[u as usize] as usize] <= self.min_loop {
                return false;
            }
        } else if bv && edge_is_boundary {
            return false;
        }
        if !bu && bv && !edge_is_boundary {
            // Interior into boundary is fine; an interior edge between two boundary
            // vertices would pinch the cloth, caught below by the link condition.
        }
        if bu && bv && !edge_is_boundary {
            return false;
        }
        // Link condition: the common neighbours are exactly the shared faces' third corners.
        let nu = self.neighbors(u);
        let nv = self.neighbors(v);
        let common = nu.iter().filter(|w| nv.contains(w)).count();
        if common != shared.len() {
            return false;
        }
        // No flipped or sliver faces after the move. Detail far finer than the cage
        // (an edge under `fine_m`) may collapse through slivers it already has, as
        // long as none gets thinner (see [`build_cage`]).
        let fine = (self.p[u as usize] - self.p[v as usize]).norm() < self.fine_m;
        for &t in &self.vtris[u as usize] {
            if !self.tri_alive[t as usize] || shared.contains(&t) {
                continue;
            }
            let tri = self.tris[t as usize];
            let old = tri.map(|w| self.p[w as usize]);
            let new = tri.map(|w| self.p[if w == u { v } else { w } as usize]);
            let n_old = (old[1] - old[0]).cross(&(old[2] - old[0]));
            let n_new = (new[1] - new[0]).cross(&(new[2] - new[0]));
            if n_new.norm() < 1e-12 || n_old.dot(&n_new) <= 0.2 * n_old.norm() * n_new.norm() {
                return false;
            }
            let new_min = min_angle(&new);
            if new_min < SLIVER_DEG.to_radians() && (!fine || new_min < min_angle(&old)) {
                return false;
            }
        }
        true
    }

    fn collapse(&mut self, u: u32, v: u32) {
        let faces: Vec<u32> = self.vtris[u as usize].clone();
        for t in faces {
            if !self.tri_alive[t as usize] {
                continue;
            }
            if self.tris[t as usize].contains(&v) {
                self.tri_alive[t as usize] = false;
            } else {
                for w in &mut self.tris[t as usize] {
                    if *w == u {
                        *w = v;
                    }
                }
                self.vtris[v as usize].push(t);
            }
        }
        self.vtris[u as usize].clear();
        self.alive[u as usize] = false;
        self.n_alive -= 1;
        if self.boundary[u as usize] {
            self.loop_size[self.loop_of[u as usize] as usize] -= 1;
        }
        let qu = self.q[u as usize];
        for (a, b) in self.q[v as usize].iter_mut().zip(&qu) {
            *a += *b;
        }
        self.vtris[v as usize].retain(|&t| self.tri_alive[t as usize]);
        self.stamp[u as usize] += 1;
        self.stamp[v as usize] += 1;
        for w in self.neighbors(v) {
            self.stamp[w as usize] += 1;
        }
    }

    fn push_around(&self, v: u32, heap: &mut BinaryHeap<Candidate>) {
        let mut around = self.neighbors(v);
        around.push(v);
        for &a in &around {
            for b in self.neighbors(a) {
                let stamp = (self.stamp[a as usize], self.stamp[b as usize]);
                heap.push(Candidate { cost: self.cost(a, b), u: a, v: b, stamp });
            }
        }
    }
}

/// Smallest corner angle a collapse may leave (degrees): below it a face is a sliver.
const SLIVER_DEG: f32 = 12.0;

/// Detail is "far finer than the cage" under this fraction of the cage's vertex
/// spacing (`sqrt(area / target vertices)`, about 4 cm on the shared garments).
const FINE_FRACTION: f32 = 0.125;

/// Decimates `garment` into a coarse cage (see the module docs).
///
/// The garment must be valid, 2-manifold and consistently oriented.
///
/// A garment with modelled detail far finer than the cage (belt loops, seam strips:
/// slivers from the start) can leave the strict sliver rule with nothing to collapse
/// there: the casual suit 02's shorts kept 96 cage edges under 5 mm, down to 0.7 mm,
/// and faces under 1 mm². When the strict cage has an edge under an eighth of the
/// spacing, the cage is built again letting such short edges collapse through the
/// slivers the garment already has (none may get thinner), and the one with the
/// longer shortest edge is kept (the suit's: 8.3 mm, faces of 58 mm² and more).
/// Garments without such detail keep the strict cage. Relaxed on every garment, the
/// rule moved the blouse's cage, and its particles went 15.2 mm deep in CMU 02_01
/// instead of 4.2 mm (relaxed for every edge, not only short ones: 3.2 mm, but the
/// pants 1.6 mm deep instead of 0.0 and the blouse's detail surface 19.7 mm instead
/// of 15.5).
pub fn build_cage(garment: &PolyMesh, params: &CageParams) -> Result<Cage, MeshError> {
    let strict = build_with(garment, params, 0.0)?;
    let area: f32 = (0..garment.n_faces()).map(|f| garment.face_area(f)).sum();
    let fine_m = FINE_FRACTION * (area / params.target_vertices as f32).sqrt();
    let shortest = strict.shortest_edge_m();
    if shortest >= fine_m {
        return Ok(strict);
    }
    match build_with(garment, params, fine_m) {
        Ok(relaxed) if relaxed.shortest_edge_m() > shortest => Ok(Cage { fine_detail_collapsed: true, ..relaxed }),
        _ => Ok(strict),
    }
}

/// [`build_cage`] with edges under `fine_m` allowed through existing slivers.
fn build_with(garment: &PolyMesh, params: &CageParams, fine_m: f32) -> Result<Cage, MeshError> {
    garment.validate()?;
    let topo = Topology::new(garment)?;
    let (tris, _) = garment.triangulated();
    let n = garment.n_vertices();
    if params.target_vertices < 4 {
        return Err(MeshError::Empty("a cage needs at least 4 vertices"));
    }
    let mut vtris = vec![Vec::new(); n];
    for (t, tri) in tris.iter().enumerate() {
        for &v in tri {
            vtris[v as usize].push(t as u32);
        }
    }
    let p = &garment.positions;
    let mut q = vec![[0.0f64; 10]; n];
    for tri in &tris {
        let [a, b, c] = tri.map(|v| p[v as usize]);
        let nrm = (b - a).cross(&(c - a));
        if let Some(nn) = nrm.try_normalize(1e-12) {
            let pq = plane_quadric(nn, a, 1.0);
            for &v in tri {
                for (x, y) in q[v as usize].iter_mut().zip(&pq) {
                    *x += *y;
                }
            }
        }
    }
    // Boundary edges get a perpendicular constraint plane so hems keep their shape.
    let mut boundary = vec![false; n];
    let mut loop_of = vec![u32::MAX; n];
    let mut loop_size = Vec::new();
    for (l, lp) in topo.boundary_loops.iter().enumerate() {
        loop_size.push(lp.len());
        for k in 0..lp.len() {
            let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
            boundary[a as usize] = true;
            loop_of[a as usize] = l as u32;
            let e = p[b as usize] - p[a as usize];
            let face_n = topo
                .edge_between(a, b)
                .map(|e| topo.edge_faces[e as usize][0])
                .map_or(Vec3::y(), |f| garment.face_vector_area(f as usize));
            if let Some(side) = e.cross(&face_n).try_normalize(1e-12) {
                let pq = plane_quadric(side, p[a as usize], 100.0);
                for v in [a, b] {
                    for (x, y) in q[v as usize].iter_mut().zip(&pq) {
                        *x += *y;
                    }
                }
            }
        }
    }
    let mirror = if params.symmetry { mirror_map(p) } else { None };
    let (dropped, dropped_components) = small_components(garment, &topo, params.target_vertices);
    let mut s = Simplifier {
        p,
        tri_alive: vec![true; tris.len()],
        tris,
        vtris,
        alive: vec![true; n],
        boundary,
        loop_of,
        loop_size,
        q,
        stamp: vec![0; n],
        mirror,
        min_loop: params.min_loop_vertices.max(3),
        n_alive: n,
        fine_m,
    };
    // Components too small for the cage are left out; their vertices ride on the
    // nearest face of the rest (mapped below like every garment vertex).
    for v in (0..n).filter(|&v| dropped[v]) {
        s.alive[v] = false;
        s.n_alive -= 1;
        for &t in &s.vtris[v] {
            s.tri_alive[t as usize] = false;
        }
    }
    if s.n_alive < 4 {
        return Err(MeshError::Empty("a cage needs at least 4 vertices"));
    }
    let mut heap = BinaryHeap::new();
    for &[a, b] in &topo.edges {
        heap.push(Candidate { cost: s.cost(a, b), u: a, v: b, stamp: (0, 0) });
        heap.push(Candidate { cost: s.cost(b, a), u: b, v: a, stamp: (0, 0) });
    }
    while s.n_alive > params.target_vertices {
        let Some(c) = heap.pop() else { break };
        if c.stamp != (s.stamp[c.u as usize], s.stamp[c.v as usize]) || !s.valid(c.u, c.v) {
            continue;
        }
        match s.mirror.as_ref().map(|m| (m[c.u as usize], m[c.v as usize])) {
            None => {
                s.collapse(c.u, c.v);
                s.push_around(c.v, &mut heap);
            }
            Some((mu, mv)) => {
                let on_plane_u = mu == c.u;
                if on_plane_u != (mv == c.v) || mu == c.v {
                    continue;
                }
                if on_plane_u {
                    s.collapse(c.u, c.v);
                    s.push_around(c.v, &mut heap);
                } else {
                    s.collapse(c.u, c.v);
                    if s.valid(mu, mv) {
                        s.collapse(mu, mv);
                        s.push_around(mv, &mut heap);
                    }
                    s.push_around(c.v, &mut heap);
                }
            }
        }
    }

    // Renumber kept vertices, merge triangle pairs into quads.
    let mut new_of = vec![u32::MAX; n];
    let mut original_vertex = Vec::new();
    for v in 0..n {
        if s.alive[v] {
            new_of[v] = original_vertex.len() as u32;
            original_vertex.push(v as u32);
        }
    }
    let live: Vec<[u32; 3]> =
        s.tris.iter().zip(&s.tri_alive).filter(|(_, a)| **a).map(|(t, _)| t.map(|v| new_of[v as usize])).collect();
    let positions: Vec<Vec3> = original_vertex.iter().map(|&v| p[v as usize]).collect();
    let faces =
        if params.quads { merge_quads(&positions, &live) } else { live.iter().map(|&t| Face::Tri(t)).collect() };
    let mesh = PolyMesh::new(positions, faces);
    mesh.validate()?;
    let cage_topo = Topology::new(&mesh)?;
    let kept_loops = topo.boundary_loops.iter().filter(|l| l.first().is_some_and(|&v| !dropped[v as usize])).count();
    if cage_topo.boundary_loops.len() != kept_loops {
        return Err(MeshError::Empty("decimation changed the number of boundary loops"));
    }

    // Map every garment vertex to its closest cage face.
    let mut face_of_vertex = Vec::with_capacity(n);
    let mut weights_of_vertex = Vec::with_capacity(n);
    let mut lists = vec![Vec::new(); mesh.n_faces()];
    for (i, &x) in p.iter().enumerate() {
        let mut best = (0u32, f32::INFINITY, [0.0f32; 4]);
        for (f, face) in mesh.faces.iter().enumerate() {
            let v = face.vertices();
            let corners: &[[usize; 3]] = if v.len() == 4 { &[[0, 1, 2], [0, 2, 3]] } else { &[[0, 1, 2]] };
            for c in corners {
                let pts = c.map(|k| mesh.positions[v[k] as usize]);
                let cp = closest_point_on_triangle(x, pts[0], pts[1], pts[2]);
                if cp.dist2 < best.1 {
                    let mut w = [0.0f32; 4];
                    for (k, &corner) in c.iter().enumerate() {
                        w[corner] += cp.bary[k];
                    }
                    best = (f as u32, cp.dist2, w);
                }
            }
        }
        face_of_vertex.push(best.0);
        weights_of_vertex.push(best.2);
        lists[best.0 as usize].push(i as u32);
    }
    Ok(Cage {
        mesh,
        original_vertex,
        face_of_vertex,
        weights_of_vertex,
        vertices_of_face: Adjacency::from_lists(&lists),
        symmetric: s.mirror.is_some(),
        dropped_components,
        dropped_vertices: dropped.iter().filter(|&&d| d).count(),
        fine_detail_collapsed: false,
    })
}

/// Which garment vertices lie on a component too small for a cage of
/// `target_vertices` (and how many such components there are): one whose share of the
/// target, in proportion to its area, is under one vertex. A decal, a label or a
/// button cannot be a cloth of its own at the cage's density: the casual suit 02's
/// 3 cm chest print (245 vertices, five boundary loops) kept 43 cage vertices 0.6–4 mm
/// apart, as a separate flap whose millimetre springs read as torn every few frames.
/// Never every component: the largest is always kept.
fn small_components(garment: &PolyMesh, topo: &Topology, target_vertices: usize) -> (Vec<bool>, usize) {
    let (component, n_components) = topo.components();
    let mut area = vec![0.0f64; n_components];
    for (f, face) in garment.faces.iter().enumerate() {
        area[component[face.vertices()[0] as usize] as usize] += f64::from(garment.face_area(f));
    }
    let total: f64 = area.iter().sum();
    let largest = (0..area.len()).max_by(|&a, &b| area[a].total_cmp(&area[b])).unwrap_or(0);
    let small: Vec<bool> = (0..area.len())
        .map(|c| c != largest && total > 0.0 && area[c] / total * (target_vertices as f64) < 1.0)
        .collect();
    let dropped = component.iter().map(|&c| small[c as usize]).collect();
    (dropped, small.iter().filter(|&&x| x).count())
}

/// Greedy pairing of triangles into quads, best-shaped first.
fn merge_quads(p: &[Vec3], tris: &[[u32; 3]]) -> Vec<Face> {
    let mut edge_tris: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edge_tris.entry((a.min(b), a.max(b))).or_default().push(t);
        }
    }
    let mut cands: Vec<(f32, usize, usize, [u32; 4])> = Vec::new();
    for ts in edge_tris.values() {
        let &[t1, t2] = ts.as_slice() else { continue };
        let (x, y) = (tris[t1], tris[t2]);
        // Quad from x = (a, b, c) and y across edge (b, c) with far corner d: (a, b, d, c).
        let Some(k) = (0..3).find(|&k| !y.contains(&x[k])) else { continue };
        let a = x[k];
        let (b, c) = (x[(k + 1) % 3], x[(k + 2) % 3]);
        let Some(&d) = y.iter().find(|&&w| w != b && w != c) else { continue };
        let quad = [a, b, d, c];
        let pts = quad.map(|v| p[v as usize]);
        let n1 = (pts[1] - pts[0]).cross(&(pts[3] - pts[0]));
        let n2 = (pts[3] - pts[2]).cross(&(pts[1] - pts[2]));
        if n1.angle(&n2) > 30f32.to_radians() {
            continue;
        }
        let mut score = 0.0;
        let mut convex = true;
        for i in 0..4 {
            let e1 = pts[(i + 1) % 4] - pts[i];
            let e2 = pts[(i + 3) % 4] - pts[i];
            let ang = e1.angle(&e2);
            score += (ang - std::f32::consts::FRAC_PI_2).abs();
            if ang > 170f32.to_radians() {
                convex = false;
            }
        }
        // Decimation makes near-equilateral triangles, whose pairs have 60°/120° corners
        // (2.1 rad from square in all): fine for springs. Beyond ~3 rad they are darts.
        if convex && score < 3.0 {
            cands.push((score, t1, t2, quad));
        }
    }
    cands.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    let mut used = vec![false; tris.len()];
    let mut faces = Vec::new();
    for (_, t1, t2, quad) in cands {
        if !used[t1] && !used[t2] {
            used[t1] = true;
            used[t2] = true;
            faces.push(Face::Quad(quad));
        }
    }
    for (t, tri) in tris.iter().enumerate() {
        if !used[t] {
            faces.push(Face::Tri(*tri));
        }
    }
    faces
}

/// Garment vertex graph with edge and quad-diagonal links, weighted by length.
fn path_graph(m: &PolyMesh) -> Vec<Vec<(u32, f32)>> {
    let mut g = vec![Vec::new(); m.n_vertices()];
    let mut link = |a: u32, b: u32| {
        let d = (m.positions[a as usize] - m.positions[b as usize]).norm();
        g[a as usize].push((b, d));
        g[b as usize].push((a, d));
    };
    for f in &m.faces {
        for (a, b) in f.edges() {
            link(a, b);
        }
        if let Face::Quad([a, b, c, d]) = *f {
            link(a, c);
            link(b, d);
        }
    }
    g
}

/// Dijkstra from `a` to `b`, giving up beyond `limit`.
fn shortest_path(g: &[Vec<(u32, f32)>], a: u32, b: u32, limit: f32) -> Option<f32> {
    #[derive(PartialEq)]
    struct S(f32, u32);
    impl Eq for S {}
    impl PartialOrd for S {
        fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for S {
        fn cmp(&self, o: &Self) -> Ordering {
            o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
        }
    }
    let mut dist: HashMap<u32, f32> = HashMap::new();
    let mut heap = BinaryHeap::new();
    dist.insert(a, 0.0);
    heap.push(S(0.0, a));
    while let Some(S(d, v)) = heap.pop() {
        if v == b {
            return Some(d);
        }
        if d > limit || d > dist.get(&v).copied().unwrap_or(f32::INFINITY) {
            continue;
        }
        for &(w, l) in &g[v as usize] {
            let nd = d + l;
            if nd < dist.get(&w).copied().unwrap_or(f32::INFINITY) {
                dist.insert(w, nd);
                heap.push(S(nd, w));
            }
        }
    }
    None
}
