use std::collections::HashSet;

use nuno_mesh::{Face, NO_FACE, PolyMesh, Topology};

use crate::{CoarseError, Material, State, Vec3};

/// What a spring stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SpringKind {
    /// A mesh edge: resists stretch (stiff) and compression (soft).
    Structural,
    /// A quad diagonal: resists in-plane shear.
    Shear,
    /// Skips over a vertex across an interior edge: resists folding.
    Bend,
}

/// One spring between particles `i` and `j` (eq. 1 of the paper, plus damping).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    /// First particle.
    pub i: u32,
    /// Second particle.
    pub j: u32,
    /// Rest length `L` (m).
    pub rest_length_m: f32,
    /// Stiffness when longer than rest (N/m).
    pub k_stretch: f32,
    /// Stiffness when shorter than rest (N/m).
    pub k_compress: f32,
    /// Damping coefficient when longer than rest (N·s/m).
    pub c_stretch: f32,
    /// Damping coefficient when shorter than rest (N·s/m).
    pub c_compress: f32,
    /// The area this spring stands for (m²), used for its stiffness.
    pub area_m2: f32,
    /// What it stands for.
    pub kind: SpringKind,
}

/// Energy of a cloth state (J).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// ½ Σ m v² over free particles.
    pub kinetic_j: f32,
    /// −Σ m g·x over free particles.
    pub gravity_j: f32,
    /// ½ Σ k (l − L)² over springs.
    pub elastic_j: f32,
}

impl Energy {
    /// Kinetic + gravitational + elastic.
    pub fn total_j(&self) -> f32 {
        self.kinetic_j + self.gravity_j + self.elastic_j
    }
}

/// Particles and springs of one garment: everything about it that does not change
/// during a step.
#[derive(Clone, Debug)]
pub struct ClothModel {
    /// All springs; structural first, then shear, then bend.
    pub springs: Vec<Spring>,
    mass: Vec<f32>,
    inv_mass: Vec<f32>,
    area: Vec<f32>,
    material: Material,
    /// Unit rest direction of each spring (for the frequency estimate).
    rest_directions: Vec<Vec3>,
    /// The frequency estimate, kept up to date by `refresh_constants` and
    /// `set_kinematic` (it solves a 3×3 eigenproblem per particle: not per step).
    omega_max: f32,
}

impl ClothModel {
    /// Builds particles and springs from a garment mesh; rest lengths and masses come
    /// from its positions (which must be the garment's rest shape).
    ///
    /// Springs (see [`SpringKind`]):
    /// - one structural spring per edge, standing for half of each quad beside it and a
    ///   third of each triangle (`A`), with `k = E_stretch · A / L²` and
    ///   `k_compress = E_compress · A / L²`;
    /// - two shear springs per quad (its diagonals), each standing for half the quad;
    /// - bending springs across each interior edge `(a, b)` (`a < b`) between faces F₁
    ///   and F₂: the neighbour of `a` in F₁ that is not `b` is joined to the neighbour of
    ///   `a` in F₂ that is not `b` (and the same through `b` next to a boundary). On a quad grid these are the classic skip-one springs
    ///   along grid lines; between triangles they join the two opposite vertices. Each
    ///   stands for the two faces' mean area.
    ///
    /// Mass: area density × face area, split equally among a face's corners, with the
    /// floor of [`Material::min_mass_ratio`]. Spring constants are capped at
    /// [`Material::max_stiffness_ratio`] × their modulus.
    pub fn from_mesh(mesh: &PolyMesh, topo: &Topology, material: &Material) -> Result<ClothModel, CoarseError> {
        material.validate()?;
        mesh.validate()?;
        if mesh.n_faces() == 0 {
            return Err(nuno_mesh::MeshError::Empty("a cloth needs at least one face").into());
        }
        let n = mesh.n_vertices();
        let face_area: Vec<f32> = (0..mesh.n_faces()).map(|f| mesh.face_area(f)).collect();
        let mut mass = vec![0.0f32; n];
        let mut area = vec![0.0f32; n];
        for (f, face) in mesh.faces.iter().enumerate() {
            let share = face_area[f] / face.n_corners() as f32;
            for &v in face.vertices() {
                area[v as usize] += share;
                mass[v as usize] += share * material.area_density_kg_per_m2;
            }
        }
        if let Some(v) = mass.iter().position(|&m| m <= 0.0) {
            return Err(nuno_mesh::MeshError::UnusedVertex { vertex: v }.into());
        }
        // Mass floor, total kept (see Material::min_mass_ratio).
        let total: f32 = mass.iter().sum();
        let floor = material.min_mass_ratio * total / n as f32;
        for m in &mut mass {
            *m = m.max(floor);
        }
        let scale = total / mass.iter().sum::<f32>();
        for m in &mut mass {
            *m *= scale;
        }
        let x = &mesh.positions;
        let mut springs = Vec::new();
        let mut seen: HashSet<(u32, u32)> = HashSet::new();
        let mut push = |i: u32, j: u32, a: f32, kind: SpringKind, springs: &mut Vec<Spring>| {
            let key = (i.min(j), i.max(j));
            if i == j || !seen.insert(key) {
                return;
            }
            let (e_s, e_c) = match kind {
                SpringKind::Structural => (material.stretch_n_per_m, material.compress_n_per_m),
                SpringKind::Shear => (material.shear_n_per_m, material.shear_n_per_m),
                SpringKind::Bend => (material.bend_n_per_m, material.bend_n_per_m),
            };
            let l = (x[j as usize] - x[i as usize]).norm();
            springs.push(Spring {
                i,
                j,
                rest_length_m: l,
                k_stretch: e_s,
                k_compress: e_c,
                c_stretch: 0.0,
                c_compress: 0.0,
                area_m2: a,
                kind,
            });
        };
        for (e, &[a, b]) in topo.edges.iter().enumerate() {
            let a_e: f32 = topo.edge_faces[e]
                .iter()
                .filter(|&&f| f != NO_FACE)
                .map(|&f| face_area[f as usize] * structural_area_fraction(&mesh.faces[f as usize]))
                .sum();
            push(a, b, a_e, SpringKind::Structural, &mut springs);
        }
        for (f, face) in mesh.faces.iter().enumerate() {
            if let Face::Quad([a, b, c, d]) = *face {
                push(a, c, face_area[f] / 2.0, SpringKind::Shear, &mut springs);
                push(b, d, face_area[f] / 2.0, SpringKind::Shear, &mut springs);
            }
        }
        let on_boundary = topo.boundary_vertices();
        for (e, &[a, b]) in topo.edges.iter().enumerate() {
            let [f1, f2] = topo.edge_faces[e];
            if f2 == NO_FACE {
                continue;
            }
            let (face1, face2) = (&mesh.faces[f1 as usize], &mesh.faces[f2 as usize]);
            let a_b = 0.5 * (face_area[f1 as usize] + face_area[f2 as usize]);
            // Through the first end only, except next to a boundary: on a quad grid every
            // interior skip-one spring still comes from one of the two perpendicular edges
            // at its middle vertex, while on an irregular cage both ends doubled the
            // bending springs (6 per particle, most of all springs). Along a boundary the
            // one interior edge at a vertex may have it as its second end.
            let ends: &[(u32, u32)] =
                if on_boundary[a as usize] || on_boundary[b as usize] { &[(a, b), (b, a)] } else { &[(a, b)] };
            for &(end, other) in ends {
                if let (Some(p), Some(q)) = (neighbour_not(face1, end, other), neighbour_not(face2, end, other)) {
                    push(p, q, a_b, SpringKind::Bend, &mut springs);
                }
            }
        }
        let rest_directions = springs
            .iter()
            .map(|s| (x[s.j as usize] - x[s.i as usize]).try_normalize(1e-12).unwrap_or_else(Vec3::x))
            .collect();
        let mut model = ClothModel {
            springs,
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            mass,
            area,
            material: *material,
            rest_directions,
            omega_max: 0.0,
        };
        model.refresh_constants();
        Ok(model)
    }

    /// Recomputes every spring's stiffness and damping from its area, rest length and
    /// the material. Call after editing rest lengths or areas.
    pub fn refresh_constants(&mut self) {
        let m = self.material;
        for s in &mut self.springs {
            let (e_s, e_c) = match s.kind {
                SpringKind::Structural => (m.stretch_n_per_m, m.compress_n_per_m),
                SpringKind::Shear => (m.shear_n_per_m, m.shear_n_per_m),
                SpringKind::Bend => (m.bend_n_per_m, m.bend_n_per_m),
            };
            let l2 = (s.rest_length_m * s.rest_length_m).max(1e-12);
            let cap = m.max_stiffness_ratio;
            s.k_stretch = (e_s * s.area_m2 / l2).min(cap * e_s);
            s.k_compress = (e_c * s.area_m2 / l2).min(cap * e_c);
            // Reduced mass of the pair; critical damping of a spring is 2·sqrt(k·μ).
            let (mi, mj) = (self.mass[s.i as usize], self.mass[s.j as usize]);
            let mu = mi * mj / (mi + mj);
            s.c_stretch = m.damping_ratio * 2.0 * (s.k_stretch * mu).sqrt();
            s.c_compress = m.damping_ratio * 2.0 * (s.k_compress * mu).sqrt();
        }
        self.omega_max = self.max_angular_frequency_at(&self.rest_directions);
    }

    /// Ties particles in pairs with structural springs: a closure, the two edges of a
    /// buttoned front that the mesh leaves apart. Each tie's rest length is the pair's
    /// distance in `rest` (the rest shape given to [`ClothModel::from_mesh`]); it stands
    /// for the mean of the two particles' areas, so its constant is capped at
    /// [`Material::max_stiffness_ratio`] × the stretch modulus like any short spring,
    /// and the strain limiter holds it like the mesh's edges. Pairs already joined by a
    /// structural spring are skipped; returns how many ties were added.
    pub fn tie(&mut self, rest: &[Vec3], pairs: &[[u32; 2]]) -> Result<usize, CoarseError> {
        let n_particles = self.n_particles();
        if rest.len() != n_particles {
            return Err(CoarseError::WrongLength { what: "the rest shape to tie on", len: rest.len(), n_particles });
        }
        let n_structural = self.n_structural();
        let joined = |a: u32, b: u32, springs: &[Spring]| {
            springs[..n_structural].iter().any(|s| (s.i, s.j) == (a, b) || (s.i, s.j) == (b, a))
        };
        let mut ties = Vec::new();
        for &[a, b] in pairs {
            for v in [a, b] {
                if v as usize >= n_particles {
                    return Err(CoarseError::NoSuchParticle { index: v as usize, n_particles });
                }
            }
            if a == b {
                return Err(CoarseError::BadTie { a, b, reason: "a particle cannot be tied to itself" });
            }
            let d = rest[b as usize] - rest[a as usize];
            let l = d.norm();
            if !l.is_finite() {
                return Err(CoarseError::BadTie { a, b, reason: "a rest position is not finite" });
            }
            if l <= 1e-6 {
                return Err(CoarseError::BadTie { a, b, reason: "they coincide at rest (merge them instead)" });
            }
            if joined(a, b, &self.springs) || ties.iter().any(|(s, _): &(Spring, Vec3)| (s.i, s.j) == (a, b)) {
                continue;
            }
            let spring = Spring {
                i: a,
                j: b,
                rest_length_m: l,
                k_stretch: 0.0,
                k_compress: 0.0,
                c_stretch: 0.0,
                c_compress: 0.0,
                area_m2: 0.5 * (self.area[a as usize] + self.area[b as usize]),
                kind: SpringKind::Structural,
            };
            ties.push((spring, d / l));
        }
        let added = ties.len();
        // Structural springs come first: the ties go at the end of them.
        let at = n_structural;
        self.rest_directions.splice(at..at, ties.iter().map(|t| t.1));
        self.springs.splice(at..at, ties.into_iter().map(|t| t.0));
        self.refresh_constants();
        Ok(added)
    }

    /// Number of structural springs: they come first in [`ClothModel::springs`].
    pub fn n_structural(&self) -> usize {
        self.springs.iter().take_while(|s| s.kind == SpringKind::Structural).count()
    }

    /// Number of particles.
    pub fn n_particles(&self) -> usize {
        self.mass.len()
    }

    /// Particle masses (kg).
    pub fn mass(&self) -> &[f32] {
        &self.mass
    }

    /// Inverse masses (1/kg); zero for kinematic particles.
    pub fn inv_mass(&self) -> &[f32] {
        &self.inv_mass
    }

    /// Area each particle stands for (m²), used by air drag.
    pub fn particle_area(&self) -> &[f32] {
        &self.area
    }

    /// The material the model was built with.
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// Makes particle `i` kinematic (moved only by the caller) or free again.
    pub fn set_kinematic(&mut self, i: usize, kinematic: bool) -> Result<(), CoarseError> {
        let n_particles = self.n_particles();
        let m = *self.mass.get(i).ok_or(CoarseError::NoSuchParticle { index: i, n_particles })?;
        self.inv_mass[i] = if kinematic { 0.0 } else { 1.0 / m };
        self.omega_max = self.max_angular_frequency_at(&self.rest_directions);
        Ok(())
    }

    /// True when particle `i` is kinematic.
    pub fn is_kinematic(&self, i: usize) -> bool {
        self.inv_mass[i] == 0.0
    }

    /// Estimate of the highest angular frequency of the spring network (rad/s), from the
    /// rest shape: `ω² = max_i 2·λ_max(Σ_j k_ij d̂_ij d̂_ijᵀ) / m_i` over free particles,
    /// with each spring's larger (stretch) stiffness and `d̂` its rest direction.
    ///
    /// Exact for a uniform chain (`ω = 2√(k/m)`); on a quad grid it measures the springs
    /// along the stiffest direction only, where a plain Gershgorin bound (`2Σk/m`)
    /// counts springs in all directions and overestimates ω by ~√2. The stability sweep
    /// (`docs/stability.md`) measures how close it is; [`crate::stable_dt`] turns it
    /// into a step.
    pub fn max_angular_frequency(&self) -> f32 {
        self.omega_max
    }

    fn max_angular_frequency_at(&self, dirs: &[Vec3]) -> f32 {
        let mut stiff = vec![nalgebra::Matrix3::<f32>::zeros(); self.n_particles()];
        for (s, d) in self.springs.iter().zip(dirs) {
            let k = s.k_stretch.max(s.k_compress);
            let block = k * d * d.transpose();
            stiff[s.i as usize] += block;
            stiff[s.j as usize] += block;
        }
        stiff
            .iter()
            .zip(&self.inv_mass)
            .filter(|(_, im)| **im > 0.0)
            .map(|(k, im)| 2.0 * k.symmetric_eigenvalues().max() * im)
            .fold(0.0f32, f32::max)
            .sqrt()
    }

    /// Kinetic, gravitational and elastic energy of a state.
    pub fn energy(&self, state: &State, gravity: Vec3) -> Energy {
        let mut e = Energy::default();
        for ((x, v), (&m, &im)) in state.x.iter().zip(&state.v).zip(self.mass.iter().zip(&self.inv_mass)) {
            if im > 0.0 {
                e.kinetic_j += 0.5 * m * v.norm_squared();
                e.gravity_j -= m * gravity.dot(x);
            }
        }
        for s in &self.springs {
            let l = (state.x[s.j as usize] - state.x[s.i as usize]).norm();
            let dl = l - s.rest_length_m;
            let k = if dl > 0.0 { s.k_stretch } else { s.k_compress };
            e.elastic_j += 0.5 * k * dl * dl;
        }
        e
    }

    /// The in-plane *compression stress* per particle for a state, into `out` (N/m):
    /// `σ = Σ c_s û û^T / A` over the structural and shear springs at the particle,
    /// with `c_s` the spring's elastic force (N), positive when it is shorter than rest
    /// (pushing) and negative when longer (pulling), `û` its unit direction and `A` the
    /// particle's area. Stored as (xx, yy, zz, xy, xz, yz). Dividing by the area makes
    /// it intensive: a hem particle with half the springs and half the area reads the
    /// same stress as its inner neighbour under the same strain. Surface refinement reads
    /// it to decide where the cloth is squeezed (method.md M9): `ℓ dᵀ σ d` is the push
    /// along direction `d` through a cut of width `ℓ`. `stretch_weight` scales the
    /// pulling part (1 = the plain spring forces; see `nuno::SurfaceParams`).
    pub fn compression_tensors(&self, x: &[Vec3], stretch_weight: f32, out: &mut Vec<[f32; 6]>) {
        out.clear();
        out.resize(self.n_particles(), [0.0; 6]);
        for s in self.springs.iter().filter(|s| s.kind != SpringKind::Bend) {
            let d = x[s.j as usize] - x[s.i as usize];
            let len = d.norm();
            if !(len > 0.0) {
                continue;
            }
            let u = d / len;
            let c = if len < s.rest_length_m {
                s.k_compress * (s.rest_length_m - len)
            } else {
                -s.k_stretch * (len - s.rest_length_m) * stretch_weight
            };
            let t = [c * u.x * u.x, c * u.y * u.y, c * u.z * u.z, c * u.x * u.y, c * u.x * u.z, c * u.y * u.z];
            for p in [s.i, s.j] {
                for (o, v) in out[p as usize].iter_mut().zip(t) {
                    *o += v;
                }
            }
        }
        for (o, &a) in out.iter_mut().zip(self.particle_area()) {
            let inv = if a > 0.0 { 1.0 / a } else { 0.0 };
            o.iter_mut().for_each(|v| *v *= inv);
        }
    }

    /// How many structural springs are stretched beyond `strain` (dimensionless) in a
    /// state.
    pub fn springs_over(&self, x: &[Vec3], strain: f32) -> u32 {
        let ratio = 1.0 + strain;
        self.springs
            .iter()
            .take_while(|s| s.kind == SpringKind::Structural)
            .filter(|s| (x[s.j as usize] - x[s.i as usize]).norm() > ratio * s.rest_length_m)
            .count() as u32
    }

    /// Largest stretch `(l − L) / L` over structural springs, and the mean absolute
    /// strain, for a state.
    pub fn strain_stats(&self, x: &[Vec3]) -> (f32, f32) {
        let (mut max, mut sum, mut n) = (f32::NEG_INFINITY, 0.0f32, 0usize);
        for s in self.springs.iter().filter(|s| s.kind == SpringKind::Structural) {
            let strain = (x[s.j as usize] - x[s.i as usize]).norm() / s.rest_length_m - 1.0;
            max = max.max(strain);
            sum += strain.abs();
            n += 1;
        }
        (max, if n > 0 { sum / n as f32 } else { 0.0 })
    }
}

/// The fraction of a face's area one of its edges stands for: half of a quad (its two
/// edges in each direction carry the whole width), a third of a triangle.
fn structural_area_fraction(face: &Face) -> f32 {
    match face {
        Face::Quad(_) => 0.5,
        Face::Tri(_) => 1.0 / 3.0,
    }
}

/// The corner of `face` next to `end` that is not `other` (the far end of the face's
/// other edge at `end`). For a triangle this is its third vertex.
fn neighbour_not(face: &Face, end: u32, other: u32) -> Option<u32> {
    let v = face.vertices();
    let n = v.len();
    let k = v.iter().position(|&x| x == end)?;
    let (prev, next) = (v[(k + n - 1) % n], v[(k + 1) % n]);
    if prev == other {
        Some(next)
    } else if next == other {
        Some(prev)
    } else {
        None
    }
}
