use crate::{BodySurface, BodyView, Oracle, Vec3};
use nuno_mesh::geometry::{ClosestPoint, Feature, closest_point_on_triangle};

/// How a point's side of the body is decided.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InsideTest {
    /// The paper's (M5): inside when behind every triangle around the nearest vertex.
    BehindAllFaces,
    /// Inside when behind the angle-weighted pseudo-normal of the feature (face, edge or
    /// vertex) holding the closest point on the triangles around the nearest vertex.
    /// Measured better than the paper's test in concave regions; the default.
    #[default]
    PseudoNormal,
}

/// Settings of a [`NearestCache`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CacheParams {
    /// Side test. Default [`InsideTest::PseudoNormal`].
    pub inside_test: InsideTest,
    /// A walk ending farther than this from its point (m) may be re-seeded. Default
    /// 0.05: farther than a coarse garment edge from the body nothing collides, so a
    /// wrong local minimum there costs nothing.
    pub reseed_distance_m: f32,
    /// …and is re-seeded only if its distance grew by more than this since the last
    /// update (m): a jump (teleport, first frame), not a point hanging far away. Default
    /// 0.03.
    pub reseed_jump_m: f32,
    /// Most steps of one walk. Default 256 (a walk across a limb is ~30).
    pub max_walk_steps: u32,
    /// [`NearestCache::refresh`] restarts one point in this many from the landmarks
    /// per call. Default 4: with one refresh per frame, a walk stuck in a wrong local
    /// minimum (between the legs, under the arm) recovers within 4 frames.
    pub refresh_period: u32,
}

impl Default for CacheParams {
    fn default() -> Self {
        CacheParams {
            inside_test: InsideTest::PseudoNormal,
            reseed_distance_m: 0.05,
            reseed_jump_m: 0.03,
            max_walk_steps: 256,
            refresh_period: 4,
        }
    }
}

/// Counters of a [`NearestCache`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Points updated.
    pub queries: u64,
    /// Steps walked over the vertex graph.
    pub walk_steps: u64,
    /// Walks re-seeded by the oracle.
    pub reseeds: u64,
    /// Points whose walk a landmark restart improved (it had been stuck).
    pub landmark_fixes: u64,
}

/// What the cache knows about one point after an update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The nearest body vertex.
    pub vertex: u32,
    /// Closest point on the triangles around it.
    pub closest: Vec3,
    /// Which triangle, and where on it.
    pub triangle: u32,
    /// Barycentric coordinates of `closest` on `triangle`.
    pub bary: [f32; 3],
    /// Outward unit normal for pushing the point out (the feature's pseudo-normal, or
    /// the closest triangle's normal for the paper's test).
    pub normal: Vec3,
    /// Distance to `closest`, negative inside (m).
    pub signed_distance: f32,
    /// The side test's verdict.
    pub inside: bool,
}

/// Per query point, the nearest body vertex, kept by local walks (M5).
#[derive(Clone, Debug)]
pub struct NearestCache {
    nearest: Vec<u32>,
    last_distance: Vec<f32>,
    seeded: bool,
    params: CacheParams,
    stats: CacheStats,
    phase: u32,
}

impl NearestCache {
    /// A cache for `n_points` points, not yet seeded.
    pub fn new(n_points: usize, params: CacheParams) -> Self {
        NearestCache {
            nearest: vec![0; n_points],
            last_distance: vec![0.0; n_points],
            seeded: false,
            params,
            stats: CacheStats::default(),
            phase: 0,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &CacheParams {
        &self.params
    }

    /// Counters since creation.
    pub fn stats(&self) -> CacheStats {
        self.stats
    }

    /// The nearest vertex of every point, as of the last update.
    pub fn nearest(&self) -> &[u32] {
        &self.nearest
    }

    /// Forgets every point's nearest vertex: the next update seeds from the oracle.
    pub fn reset(&mut self) {
        self.seeded = false;
    }

    /// Updates the nearest vertex of every point in `points` (same order every call).
    ///
    /// The first call seeds every point with the oracle; later calls walk downhill
    /// from the previous vertex and re-seed only walks that ended far away after a
    /// jump. `oracle` is refitted to `view.current` at most once per `epoch`.
    pub fn update(
        &mut self,
        surface: &BodySurface,
        view: &BodyView<'_>,
        points: &[Vec3],
        oracle: &mut Oracle,
        epoch: u64,
    ) {
        if self.nearest.len() != points.len() {
            self.nearest.resize(points.len(), 0);
            self.last_distance.resize(points.len(), 0.0);
            self.seeded = false;
        }
        if !self.seeded {
            oracle.ensure(epoch, view.current);
        }
        for (i, &p) in points.iter().enumerate() {
            self.stats.queries += 1;
            let start = if self.seeded { self.nearest[i] } else { self.seed(surface, view, oracle, p) };
            let (mut v, mut d2, steps) = walk(surface, view, p, start, self.params.max_walk_steps);
            self.stats.walk_steps += u64::from(steps);
            let d = d2.sqrt();
            if self.seeded && d > self.params.reseed_distance_m && d > self.last_distance[i] + self.params.reseed_jump_m
            {
                oracle.ensure(epoch, view.current);
                let seed = self.seed(surface, view, oracle, p);
                let (v2, d2b, steps2) = walk(surface, view, p, seed, self.params.max_walk_steps);
                self.stats.walk_steps += u64::from(steps2);
                if d2b < d2 {
                    (v, d2) = (v2, d2b);
                }
            }
            self.nearest[i] = v;
            self.last_distance[i] = d2.sqrt();
        }
        self.seeded = true;
    }

    /// Restarts a rotating share (1 in `refresh_period`) of the points from the two
    /// landmarks nearest to them and keeps a walk that ends closer than the cached one.
    ///
    /// Walks descend to local minima of the vertex distance; where two body parts come
    /// close (inner thighs, armpits) a point can track into the wrong basin and stay
    /// there. This recovers it without an exact query: 256 distances and two walks per
    /// restarted point. Call it once per frame, after [`NearestCache::update`].
    pub fn refresh(&mut self, surface: &BodySurface, view: &BodyView<'_>, points: &[Vec3]) {
        if !self.seeded || self.nearest.len() != points.len() {
            return;
        }
        let period = self.params.refresh_period.max(1) as usize;
        let phase = self.phase as usize % period;
        self.phase = self.phase.wrapping_add(1);
        for i in (phase..points.len()).step_by(period) {
            let p = points[i];
            let (mut a, mut b) = ((u32::MAX, f32::INFINITY), (u32::MAX, f32::INFINITY));
            for &l in surface.landmarks() {
                let d = (view.position(l) - p).norm_squared();
                if d < a.1 {
                    b = a;
                    a = (l, d);
                } else if d < b.1 {
                    b = (l, d);
                }
            }
            let mut best = (self.nearest[i], (view.position(self.nearest[i]) - p).norm_squared());
            for start in [a.0, b.0] {
                if start == u32::MAX {
                    continue;
                }
                let (v, d2, steps) = walk(surface, view, p, start, self.params.max_walk_steps);
                self.stats.walk_steps += u64::from(steps);
                if d2 < best.1 {
                    best = (v, d2);
                }
            }
            if best.0 != self.nearest[i] {
                self.stats.landmark_fixes += 1;
                self.nearest[i] = best.0;
                self.last_distance[i] = best.1.sqrt();
            }
        }
    }

    /// The corner of the oracle's closest triangle nearest the oracle's closest point
    /// (on the frame's current positions, which the oracle is fitted to).
    fn seed(&mut self, surface: &BodySurface, view: &BodyView<'_>, oracle: &Oracle, p: Vec3) -> u32 {
        self.stats.reseeds += 1;
        let a = oracle.query(p);
        let tri = surface.triangles()[a.triangle as usize];
        let d = |v: u32| (view.current[v as usize] - a.closest).norm_squared();
        let mut best = tri[0];
        for &v in &tri[1..] {
            if d(v) < d(best) {
                best = v;
            }
        }
        best
    }

    /// The contact information of point `i` at position `p` against `view`.
    pub fn query(&self, surface: &BodySurface, view: &BodyView<'_>, i: usize, p: Vec3) -> Contact {
        classify(surface, view, p, self.nearest[i], self.params.inside_test)
    }
}

/// Walks downhill over the vertex graph from `start`; returns (vertex, squared
/// distance, steps).
fn walk(surface: &BodySurface, view: &BodyView<'_>, p: Vec3, start: u32, max_steps: u32) -> (u32, f32, u32) {
    let mut v = start;
    let mut d2 = (view.position(v) - p).norm_squared();
    let mut steps = 0;
    while steps < max_steps {
        let mut best = v;
        for &n in surface.neighbors(v) {
            let dn = (view.position(n) - p).norm_squared();
            if dn < d2 {
                d2 = dn;
                best = n;
            }
        }
        if best == v {
            break;
        }
        v = best;
        steps += 1;
    }
    (v, d2, steps)
}

/// Closest point, normal and side of `p` around vertex `v`.
pub(crate) fn classify(surface: &BodySurface, view: &BodyView<'_>, p: Vec3, v: u32, test: InsideTest) -> Contact {
    let mut best: Option<(u32, ClosestPoint)> = None;
    let mut behind_all = true;
    let xv = view.position(v);
    for &t in surface.triangles_of(v) {
        let [a, b, c] = view.triangle(surface, t);
        let cp = closest_point_on_triangle(p, a, b, c);
        if best.is_none_or(|(_, b)| cp.dist2 < b.dist2) {
            best = Some((t, cp));
        }
        let n = view.triangle_normal(surface, t);
        if (p - xv).dot(&n) >= 0.0 {
            behind_all = false;
        }
    }
    let Some((t, cp)) = best else {
        return Contact {
            vertex: v,
            closest: xv,
            triangle: 0,
            bary: [1.0, 0.0, 0.0],
            normal: Vec3::y(),
            signed_distance: (p - xv).norm(),
            inside: false,
        };
    };
    let tri = surface.triangles()[t as usize];
    let pseudo = match cp.feature {
        Feature::Face => view.triangle_normal(surface, t),
        Feature::Edge(k) => {
            let n0 = view.triangle_normal(surface, t);
            match surface.across_edge(t, k) {
                Some(o) => (n0 + view.triangle_normal(surface, o)).try_normalize(1e-12).unwrap_or(n0),
                None => n0,
            }
        }
        Feature::Vertex(k) => view.vertex_pseudo_normal(surface, tri[k as usize]),
    };
    let inside = match test {
        InsideTest::BehindAllFaces => behind_all,
        InsideTest::PseudoNormal => (p - cp.point).dot(&pseudo) < 0.0,
    };
    let normal = match test {
        InsideTest::BehindAllFaces => view.triangle_normal(surface, t),
        InsideTest::PseudoNormal => pseudo,
    };
    let dist = cp.dist2.sqrt();
    Contact {
        vertex: v,
        closest: cp.point,
        triangle: t,
        bary: cp.bary,
        normal,
        signed_distance: if inside { -dist } else { dist },
        inside,
    }
}
