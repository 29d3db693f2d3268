use crate::{BodySurface, BodyView, Oracle, ProximityError, Vec3, VertexGrid};
use nuno_mesh::Adjacency;
use nuno_mesh::geometry::{ClosestPoint, Feature, closest_point_on_triangle};
use std::sync::Arc;

/// A bound on body edge lengths near a point, for skipping far alternates (m): the
/// default body's longest edges near the joints are ~4 cm when skinned.
const ALTERNATE_EDGE_M: f32 = 0.05;

/// Two body surfaces face each other where their normals' dot product is below this:
/// more than 135° apart. Where they do, the cache counts a vertex of another labelled
/// body part as another part however near ([`NearestCache::set_body_parts`]), as a
/// cuff's forearm faces the hip it lies against, and the pipeline puts cloth pinched
/// between them halfway across the gap (`nuno`'s collision hook). Touching parts whose
/// surfaces run on into each other (a thigh into the pelvis, the legs at the crotch) do
/// not face. Without the labels, the hip within 3 cm of the forearm
/// (`OTHER_PART_APART_M`) is no other part, and the cuff between them read 4 mm outside
/// the forearm while 2–3 mm inside the hip. Measured over 21 runs of the blouse on CMU
/// 02_01 (the clip started 0.05 ms apart, coarse): deepest particle median 3.64 →
/// 2.26 mm, worst 14.4 → 4.0 mm, frames deeper than 2 mm 65 → 22 in all; the pants'
/// 21 runs the same to the digit; 110° and 148° (cosines −0.5, −0.85) measured the
/// same within a frame. For the pinch, 120° and 155° did worse (docs/pipeline.md).
pub const FACING_COS: f32 = -0.7;

/// The largest [`CacheParams::other_part_within_m`] (m): a limb's width. The grid
/// query's cost grows with the cube of its reach; a larger setting is taken as this.
const MAX_OTHER_PART_M: f32 = 0.2;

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
    /// per call (of those the grid of `exact_within_m` does not cover: inside, or
    /// farther). Default 4: with one refresh per frame, a walk stuck in a wrong local
    /// minimum (between the legs, under the arm) recovers within 4 frames.
    pub refresh_period: u32,
    /// Points whose nearest vertex is farther than this (m), and that the grid does not
    /// cover, are restarted from the landmarks on *every* refresh. Default 0.02. A
    /// point far from its cached vertex is where a walk is most likely stuck on the
    /// wrong limb (a skirt particle that a stride pushed into the other leg,
    /// measured), and a wrong large distance would also exempt it from collision
    /// checks.
    pub verify_beyond_m: f32,
    /// Points whose nearest vertex is nearer than this (m) get the exact nearest vertex
    /// of the surface on every refresh, from a grid of its vertices rebuilt for it
    /// ([`VertexGrid`]). Default 0.06: the cache's agreement with the exact closest
    /// point is judged within 5 cm of the body, and a vertex is at most a body edge
    /// (~1 cm) farther than the surface. 0 (or anything not above it) turns the grid
    /// off, leaving the landmark restarts alone.
    pub exact_within_m: f32,
    /// Points outside within [`CacheParams::exact_within_m`] also keep a third
    /// hypothesis: the nearest vertex of another body part (more than 3 cm from the
    /// nearest vertex, or, where the body's parts are labelled
    /// ([`NearestCache::set_body_parts`]), on another part facing it) within this
    /// distance (m), found in the same grid on a rotating
    /// share of the refreshes and walked on every track. Default 0.04: what a thigh
    /// sweeps in a frame of a stride (1–2 cm) and the collision margin. Where one part
    /// sweeps over cloth resting on another within a frame (the thighs at the crotch,
    /// the arm against the torso), the walks from the first part cannot reach the
    /// second: measured over seven runs of the blouse on CMU 02_01, frames with a
    /// particle deeper than 2 mm 12 / 14 / 20 → 5 / 7 / 12 (min / median / max). 0 turns
    /// it off.
    pub other_part_within_m: f32,
    /// Fold partners, where the body's rest positions are given
    /// ([`NearestCache::set_rest_positions`]): a vertex near a point that the pose has
    /// brought nearer to the point's nearest vertex than this fraction of their
    /// distance at rest lies on another sheet of skin folded or pressed onto that
    /// vertex's (the hip crease, a buttock over the thigh, a knee pit, an arm against
    /// the torso), whose triangles the nearest vertex's own do not reach. The fold
    /// partner's triangle nearest to the point becomes the point's hint, nearer
    /// answers winning as for the hints beyond the one-ring. Default 0.7; 0 turns it
    /// off. Measured over 21 runs each of the pants on seven clips, frames with a
    /// particle deeper than 2 mm: 888 without, 759 / 736 / 744 at 0.5 / 0.7 / 0.85
    /// (every frame within 1.5 cm), 724 at 0.7 within 1 cm (docs/proximity.md).
    pub fold_ratio: f32,
    /// Points outside within this (m) of their nearest vertex look for a fold partner
    /// on every refresh, the rest with the rotating share that gets hints. Default
    /// 0.01: cloth resting on the skin. 3 cm did worse (843 deep frames against 759,
    /// at a ratio of 0.5).
    pub fold_every_frame_within_m: f32,
}

impl Default for CacheParams {
    fn default() -> Self {
        CacheParams {
            inside_test: InsideTest::PseudoNormal,
            reseed_distance_m: 0.05,
            reseed_jump_m: 0.03,
            max_walk_steps: 256,
            refresh_period: 4,
            verify_beyond_m: 0.02,
            exact_within_m: 0.06,
            other_part_within_m: 0.04,
            fold_ratio: DEFAULT_FOLD_RATIO,
            fold_every_frame_within_m: 0.01,
        }
    }
}

impl CacheParams {
    /// Checks every field's range (a NaN, a negative distance, a reach far beyond a
    /// body's scale).
    pub fn validate(&self) -> Result<(), ProximityError> {
        let within = |name, value: f32, lo: f32, hi: f32, expected| {
            if value.is_finite() && (lo..=hi).contains(&value) {
                Ok(())
            } else {
                Err(ProximityError::Parameter { name, value: f64::from(value), expected })
            }
        };
        within("reseed_distance_m", self.reseed_distance_m, 0.0, 10.0, "in [0, 10] m")?;
        within("reseed_jump_m", self.reseed_jump_m, 0.0, 10.0, "in [0, 10] m")?;
        within("verify_beyond_m", self.verify_beyond_m, 0.0, 10.0, "in [0, 10] m")?;
        within("exact_within_m", self.exact_within_m, 0.0, 1.0, "in [0, 1] m")?;
        within("other_part_within_m", self.other_part_within_m, 0.0, MAX_OTHER_PART_M, "in [0, 0.2] m")?;
        within("fold_ratio", self.fold_ratio, 0.0, 1.0, "in [0, 1]")?;
        within("fold_every_frame_within_m", self.fold_every_frame_within_m, 0.0, 1.0, "in [0, 1] m")?;
        if self.max_walk_steps == 0 {
            return Err(ProximityError::Parameter { name: "max_walk_steps", value: 0.0, expected: "at least 1" });
        }
        Ok(())
    }
}

/// Counters of a [`NearestCache`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Points updated.
    pub queries: u64,
    /// Steps walked over the vertex graph.
    pub walk_steps: u64,
    /// Walks re-seeded: by the oracle on the first update, from the landmarks after a
    /// jump later.
    pub reseeds: u64,
    /// Points whose walk a landmark restart improved (it had been stuck).
    pub landmark_fixes: u64,
    /// Points the grid of [`CacheParams::exact_within_m`] moved to a nearer vertex
    /// than every walk found.
    pub exact_fixes: u64,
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
///
/// Each point tracks two hypotheses: its nearest vertex and an alternate in another
/// basin of the distance field (found by the landmark restarts of
/// [`NearestCache::refresh`]). Both are walked on every update and the closer wins, so
/// a skirt particle between the thighs follows whichever thigh comes nearer: a single
/// downhill walk cannot cross from one basin to the other.
#[derive(Clone, Debug)]
pub struct NearestCache {
    nearest: Vec<u32>,
    alternate: Vec<u32>,
    /// Per point, a vertex on another body part near it (`u32::MAX`: none), walked on
    /// every track as a third hypothesis ([`CacheParams::other_part_within_m`]).
    other: Vec<u32>,
    /// Per body vertex, a label of its body part ([`NearestCache::set_body_parts`]);
    /// empty for none.
    parts: Arc<[u16]>,
    /// Per body vertex, its position at rest ([`NearestCache::set_rest_positions`]);
    /// empty for none.
    rest: Arc<[Vec3]>,
    /// Per point, a triangle beyond its nearest vertex's one-ring that was nearer to
    /// it at the last refresh (`u32::MAX`: none).
    hint: Vec<u32>,
    /// Per point, whether its last [`NearestCache::track`] found it inside.
    inside: Vec<bool>,
    /// Per point, the triangle its last [`NearestCache::track`] answered on
    /// (`u32::MAX`: none yet).
    last_triangle: Vec<u32>,
    last_distance: Vec<f32>,
    seeded: bool,
    params: CacheParams,
    stats: CacheStats,
    phase: u32,
    /// Landmark positions for the blend they were taken at (refilled when it changes).
    landmark_positions: Vec<Vec3>,
    landmark_blend: Option<f32>,
    /// Which points are neighbours (the cloth's edges), for seeding from each other.
    point_neighbors: Adjacency,
    /// The surface's vertices at the last refresh's view.
    grid: VertexGrid,
}

impl NearestCache {
    /// A cache for `n_points` points, not yet seeded.
    pub fn new(n_points: usize, params: CacheParams) -> Self {
        NearestCache {
            nearest: vec![0; n_points],
            alternate: vec![0; n_points],
            other: vec![u32::MAX; n_points],
            parts: Arc::from([]),
            rest: Arc::from([]),
            hint: vec![u32::MAX; n_points],
            last_triangle: vec![u32::MAX; n_points],
            inside: vec![false; n_points],
            last_distance: vec![0.0; n_points],
            seeded: false,
            params,
            stats: CacheStats::default(),
            phase: 0,
            landmark_positions: Vec::new(),
            landmark_blend: None,
            point_neighbors: no_neighbors(n_points),
            grid: VertexGrid::default(),
        }
    }

    /// Declares which points are neighbours (for a garment, its cage's edges:
    /// `Topology::vertex_neighbors`). [`NearestCache::refresh`] then also walks a
    /// suspicious point from its neighbours' nearest vertices: neighbouring cloth lies
    /// on neighbouring body, and a walk from there enters a basin the point's own walk
    /// and the landmarks miss (measured: particles pushed into the crotch fold or the
    /// armpit, whose walks ended 2 cm away on the wrong side of the fold), and any point
    /// a neighbour's vertex is nearer to walks on from there.
    ///
    /// The lists must cover exactly the cache's points and name only them; anything
    /// else is refused (naming the first bad point) and the cache keeps no neighbours.
    pub fn set_point_neighbors(&mut self, neighbors: Adjacency) -> Result<(), ProximityError> {
        let n = self.nearest.len();
        self.point_neighbors = no_neighbors(n);
        if neighbors.len() != n {
            return Err(ProximityError::Surface(format!(
                "point neighbours: lists for {} points, the cache has {n}",
                neighbors.len()
            )));
        }
        if let Some(i) = (0..n).find(|&i| neighbors.of(i).iter().any(|&j| j as usize >= n)) {
            return Err(ProximityError::Surface(format!("point neighbours: point {i} names a point beyond {n}")));
        }
        self.point_neighbors = neighbors;
        Ok(())
    }

    /// Gives the body's vertex positions at rest, indexed like the body (a region's
    /// surface keeps the body's indices), for the fold partners of
    /// [`CacheParams::fold_ratio`]; a pipeline builds the table once and shares it.
    /// Empty (the default) turns them off.
    pub fn set_rest_positions(&mut self, rest: Arc<[Vec3]>) {
        self.rest = rest;
    }

    /// Labels each body vertex with its body part (vertices with the same label are on
    /// one part; a limb, the torso), for the third hypothesis: a vertex on another part
    /// whose surface faces the point's nearest counts as another part however near.
    /// Shared: the labels are the body's, one table for every cache on it.
    pub fn set_body_parts(&mut self, parts: Arc<[u16]>) {
        self.parts = parts;
    }

    /// The body part label of each body vertex ([`NearestCache::set_body_parts`]);
    /// empty where none were given.
    pub fn body_parts(&self) -> &[u16] {
        &self.parts
    }

    /// Each body vertex's position at rest ([`NearestCache::set_rest_positions`]);
    /// empty where none were given.
    pub fn rest_positions(&self) -> &[Vec3] {
        &self.rest
    }

    /// The parameters.
    pub fn params(&self) -> &CacheParams {
        &self.params
    }

    /// Counters since creation.
    pub fn stats(&self) -> CacheStats {
        self.stats
    }

    /// Distance from point `i` to its nearest vertex at the last update (m).
    pub fn vertex_distance(&self, i: usize) -> f32 {
        self.last_distance[i]
    }

    /// The grid of body vertices the last [`NearestCache::refresh`] built, at the body
    /// positions it was given (empty when [`CacheParams::exact_within_m`] turns it
    /// off): for finding a point's nearest body vertex without a walk's start.
    pub fn grid(&self) -> &VertexGrid {
        &self.grid
    }

    /// The nearest vertex of every point, as of the last update.
    pub fn nearest(&self) -> &[u32] {
        &self.nearest
    }

    /// Every point's vertex on another body part near it
    /// ([`CacheParams::other_part_within_m`]), `u32::MAX` where none.
    pub fn other_parts(&self) -> &[u32] {
        &self.other
    }

    /// Per point, its hint: a triangle beyond its nearest vertex's one-ring, or a fold
    /// partner's, that was nearer to it at the last refresh ([`NearestCache::refresh`];
    /// `u32::MAX`: none).
    pub fn hints(&self) -> &[u32] {
        &self.hint
    }

    /// Forgets every point's hypotheses (nearest vertex, alternate, other part, hint,
    /// last triangle and side): the next update seeds from the oracle, as the first
    /// did. For points that jumped as a whole (a garment put back on the body).
    pub fn reset(&mut self) {
        self.seeded = false;
        self.other.fill(u32::MAX);
        self.hint.fill(u32::MAX);
        self.last_triangle.fill(u32::MAX);
        self.inside.fill(false);
        self.landmark_blend = None;
    }

    /// Updates the nearest vertex of every point in `points` (same order every call).
    ///
    /// The first call seeds every point with the exact oracle (refitted to
    /// `view.current` at most once per `epoch`); later calls walk downhill from the
    /// previous vertex and re-seed walks that ended far away after a jump from the
    /// landmarks, which needs no refit.
    pub fn update(
        &mut self,
        surface: &BodySurface,
        view: &BodyView<'_>,
        points: &[Vec3],
        oracle: &mut Oracle,
        epoch: u64,
    ) {
        if self.nearest.len() != points.len() {
            // Other points: whatever neighbours were declared no longer apply.
            self.point_neighbors = no_neighbors(points.len());
            self.nearest.resize(points.len(), 0);
            self.alternate.resize(points.len(), 0);
            self.other.resize(points.len(), u32::MAX);
            self.hint.resize(points.len(), u32::MAX);
            self.last_triangle.resize(points.len(), u32::MAX);
            self.inside.resize(points.len(), false);
            self.last_distance.resize(points.len(), 0.0);
            self.seeded = false;
        }
        if !self.seeded {
            oracle.ensure(epoch, view.current);
        }
        self.landmark_blend = None;
        for (i, &p) in points.iter().enumerate() {
            self.stats.queries += 1;
            let start = if self.seeded { self.nearest[i] } else { self.seed(surface, view, oracle, p) };
            if !self.seeded {
                self.alternate[i] = start;
            }
            let (mut v, mut d2) = self.walk_both(surface, view, i, p, start);
            let d = d2.sqrt();
            if self.seeded && d > self.params.reseed_distance_m && d > self.last_distance[i] + self.params.reseed_jump_m
            {
                // A jump: restart from the landmarks (an exact re-seed would refit the
                // oracle, ~5 ms for the 13,380-vertex body).
                self.stats.reseeds += 1;
                if let Some((v2, d2b)) = self.landmark_walk(surface, view, p)
                    && d2b < d2
                {
                    (v, d2) = (v2, d2b);
                }
            }
            self.nearest[i] = v;
            self.last_distance[i] = d2.sqrt();
        }
        self.seeded = true;
    }

    /// A downhill walk from `start`, counted in the stats; (vertex, squared distance).
    fn counted_walk(&mut self, surface: &BodySurface, view: &BodyView<'_>, p: Vec3, start: u32) -> (u32, f32) {
        let (v, d2, steps) = walk(surface, view, p, start, self.params.max_walk_steps);
        self.stats.walk_steps += u64::from(steps);
        (v, d2)
    }

    /// Walks both hypotheses of point `i` (the nearest from `start`); keeps the closer
    /// as the nearest and the other as the alternate. Returns (vertex, squared distance).
    fn walk_both(&mut self, surface: &BodySurface, view: &BodyView<'_>, i: usize, p: Vec3, start: u32) -> (u32, f32) {
        let (a, da) = self.counted_walk(surface, view, p, start);
        if self.alternate[i] == start || self.alternate[i] == a {
            self.alternate[i] = a;
            return (a, da);
        }
        let (b, db) = self.counted_walk(surface, view, p, self.alternate[i]);
        if db < da {
            self.alternate[i] = a;
            (b, db)
        } else {
            self.alternate[i] = b;
            (a, da)
        }
    }

    /// Puts every point back in the right basin of the distance field, once per frame
    /// (call it after [`NearestCache::update`], with the same view).
    ///
    /// Walks descend to local minima of the vertex distance; where two body parts come
    /// close (inner thighs, armpits) a point can track into the wrong basin and stay
    /// there. So:
    ///
    /// - A point outside at its last track and nearer than
    ///   [`CacheParams::exact_within_m`] to its vertex gets the exact nearest vertex of
    ///   the surface from a [`VertexGrid`] of the view's positions, rebuilt here (a
    ///   counting sort of the surface's vertices); the vertex it had becomes its
    ///   alternate, the basin it came from.
    /// - A point inside keeps the basin it is in: the exact nearest vertex of a point
    ///   centimetres inside a leg may be on the other leg, and pushing it out there
    ///   would take it through the body (the dance's torn skirt, deepest particle,
    ///   median of seven runs: 112 mm exact for every point, 101 mm for those outside).
    ///   It and the points farther away are restarted as before the grid: a rotating
    ///   share (1 in `refresh_period`) and those farther than `verify_beyond_m` from the
    ///   two landmarks nearest to them (256 distances and two walks each), a walk that
    ///   ends closer than the cached one kept.
    pub fn refresh(&mut self, surface: &BodySurface, view: &BodyView<'_>, points: &[Vec3]) {
        if !self.seeded || self.nearest.len() != points.len() {
            return;
        }
        // The body moved since the last refresh: landmark positions are stale.
        self.landmark_blend = None;
        let exact_within = self.params.exact_within_m;
        if exact_within > 0.0 {
            self.grid.rebuild(surface.vertices(), view);
        }
        let period = self.params.refresh_period.max(1) as usize;
        let phase = self.phase as usize % period;
        self.phase = self.phase.wrapping_add(1);
        for i in 0..points.len() {
            let p = points[i];
            let current = (self.nearest[i], (view.position(self.nearest[i]) - p).norm_squared());
            if self.last_distance[i] < exact_within && !self.inside[i] {
                // The exact nearest vertex, which no restart can beat; the vertex it
                // replaces, in the basin the point came from, is the runner-up.
                if let Some((v, d2)) = self.grid.nearest_within(p, current.1)
                    && v != current.0
                {
                    self.stats.exact_fixes += 1;
                    self.alternate[i] = current.0;
                    self.nearest[i] = v;
                    self.last_distance[i] = d2.sqrt();
                }
                if self.params.other_part_within_m > 0.0 && i % period == phase {
                    self.other_part(surface, view, i, p);
                }
                continue;
            }
            // Every frame for points at a suspicious distance; beyond 10 cm nothing of the
            // body reaches a particle within a frame, so those wait their turn.
            let suspicious = self.last_distance[i] > self.params.verify_beyond_m && self.last_distance[i] < 0.10;
            let scheduled = i % period == phase || suspicious;
            // A neighbour's vertex nearer to the point than its own proves the point's
            // walk stuck: walk on from there (every frame, it costs a distance each).
            let nearer = self.nearer_neighbor_vertex(view, i, p, current.1);
            if !scheduled && nearer.is_none() {
                continue;
            }
            let [a, b] = if scheduled { self.landmark_walks(surface, view, p) } else { [(u32::MAX, f32::INFINITY); 2] };
            let beside = match nearer {
                _ if suspicious => self.neighbor_walk(surface, view, i, p),
                Some(start) => self.counted_walk(surface, view, p, start),
                None => (u32::MAX, f32::INFINITY),
            };
            let mut found = [a, b, current, beside];
            found.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            let best = found[0];
            if best.0 != current.0 {
                self.stats.landmark_fixes += 1;
            }
            self.nearest[i] = best.0;
            self.last_distance[i] = best.1.sqrt();
            // The runner-up (another basin, if any) becomes the alternate hypothesis.
            self.alternate[i] = found[1..].iter().find(|x| x.0 != best.0 && x.0 != u32::MAX).map_or(best.0, |x| x.0);
        }
        // A rotating share, like the landmark restarts: the faces of a whole second ring
        // for every point every frame cost more than the rest of the refresh (0.38 →
        // 0.85 ms for the 300-particle skirt). A hint is only used where it is nearer,
        // so one a few frames old does no harm.
        // Fold partners: on the same share, and on every refresh for the points resting
        // on the skin.
        let folds = self.params.fold_ratio > 0.0 && !self.rest.is_empty();
        for (i, &p) in points.iter().enumerate() {
            let scheduled = i % period == phase;
            let outside = !self.inside[i];
            let resting = folds && outside && self.last_distance[i] < self.params.fold_every_frame_within_m;
            if !scheduled && !resting {
                continue;
            }
            // Only for points outside at their last track: a point inside is pushed out
            // along the answer it has, and a nearer face found for it sends it out
            // elsewhere. The dance's torn skirt, deepest particle, median of seven runs:
            // 70 mm without hints, 121 mm hinting every point, 83 mm hinting the points
            // outside (the walks are the same either way).
            if !(self.last_distance[i] < HINT_WITHIN_M && outside) {
                self.hint[i] = u32::MAX;
                continue;
            }
            let v = self.nearest[i];
            let mut best = if scheduled {
                beyond_ring(surface, view, p, v)
            } else {
                // Between the shares, the hint it has, while it is still nearer.
                let fan = fan_distance2(surface, view, p, v);
                let h = self.hint[i];
                let kept = surface.triangles().get(h as usize).map(|_| view.closest_point(surface, h, p).dist2);
                match kept {
                    Some(d) if d < fan => (h, d),
                    _ => (u32::MAX, fan),
                }
            };
            if folds && let Some(w) = self.fold_partner(view, p, v, self.last_distance[i]) {
                best = nearest_triangle(surface, view, p, surface.triangles_of(w).iter().copied(), best);
            }
            self.hint[i] = best.0;
        }
    }

    /// The vertex nearest to `p` (within `distance` + [`FOLD_REACH_M`], `distance`
    /// being `p`'s to `v`) that the pose has brought nearer to `v` than
    /// [`CacheParams::fold_ratio`] times their distance at rest: on a sheet of skin
    /// folded or pressed onto `v`'s.
    fn fold_partner(&self, view: &BodyView<'_>, p: Vec3, v: u32, distance: f32) -> Option<u32> {
        let (at, rest_v) = (view.position(v), *self.rest.get(v as usize)?);
        let ratio2 = self.params.fold_ratio * self.params.fold_ratio;
        let rest = &self.rest;
        let reach = distance + FOLD_REACH_M;
        let near = |w: u32, q: Vec3| {
            rest.get(w as usize).is_some_and(|&r| pressed_together((q - at).norm_squared(), r, rest_v, ratio2))
        };
        self.grid.nearest_within_where(p, reach * reach, near).map(|(w, _)| w)
    }

    /// Point `i`'s third hypothesis ([`CacheParams::other_part_within_m`]): the grid's
    /// nearest vertex more than [`crate::OTHER_PART_APART_M`] from the point's nearest vertex,
    /// or, with body parts labelled ([`NearestCache::set_body_parts`]), on another part
    /// and facing the nearest vertex's surface ([`FACING_COS`]), walked downhill
    /// towards the point; its end, unless the walk came back to the nearest vertex (the
    /// same part). One found before is kept until its walk meets
    /// another hypothesis ([`NearestCache::track`]).
    fn other_part(&mut self, surface: &BodySurface, view: &BodyView<'_>, i: usize, p: Vec3) {
        let v = self.nearest[i];
        let reach = self.params.other_part_within_m.min(MAX_OTHER_PART_M);
        let at = view.position(v);
        let found = match self.parts.get(v as usize) {
            // Also a vertex of another labelled part facing this one, however near.
            Some(&part) => {
                let nv = view.vertex_pseudo_normal(surface, v);
                let parts = &self.parts;
                self.grid.nearest_part_away_or(p, reach * reach, at, |w| {
                    parts.get(w as usize).is_some_and(|&pw| pw != part)
                        && view.vertex_pseudo_normal(surface, w).dot(&nv) < FACING_COS
                })
            }
            None => self.grid.nearest_part_away(p, reach * reach, at),
        };
        let Some((w, _)) = found else {
            return;
        };
        let (end, _) = self.counted_walk(surface, view, p, w);
        if end != v {
            self.other[i] = end;
        }
    }

    /// The best end of walks from the nearest vertices of point `i`'s neighbours (those
    /// that differ from its own), as (vertex, squared distance): for a suspicious point,
    /// whose neighbours' vertices may lie in a nearer basin even when they are not
    /// nearer themselves.
    fn neighbor_walk(&mut self, surface: &BodySurface, view: &BodyView<'_>, i: usize, p: Vec3) -> (u32, f32) {
        let mut best = (u32::MAX, f32::INFINITY);
        for k in 0..self.point_neighbors.of(i).len() {
            let start = self.nearest[self.point_neighbors.of(i)[k] as usize];
            if start == self.nearest[i] || start == best.0 {
                continue;
            }
            let (v, d2) = self.counted_walk(surface, view, p, start);
            if d2 < best.1 {
                best = (v, d2);
            }
        }
        best
    }

    /// Of point `i`'s neighbours' nearest vertices, the one nearest to `p` if it is
    /// nearer than `own_d2` (squared distance to the point's own vertex).
    fn nearer_neighbor_vertex(&self, view: &BodyView<'_>, i: usize, p: Vec3, own_d2: f32) -> Option<u32> {
        let mut best = (None, own_d2);
        for &j in self.point_neighbors.of(i) {
            let v = self.nearest[j as usize];
            let d2 = (view.position(v) - p).norm_squared();
            if d2 < best.1 {
                best = (Some(v), d2);
            }
        }
        best.0
    }

    /// Walks from the two landmarks nearest `p`; their ends (vertex, squared distance),
    /// `u32::MAX` and infinity where there is no landmark. A fixed array: this runs for
    /// many points per frame.
    fn landmark_walks(&mut self, surface: &BodySurface, view: &BodyView<'_>, p: Vec3) -> [(u32, f32); 2] {
        if self.landmark_positions.len() != surface.landmarks().len() || self.landmark_blend != Some(view.blend) {
            self.landmark_positions.clear();
            self.landmark_positions.extend(surface.landmarks().iter().map(|&l| view.position(l)));
            self.landmark_blend = Some(view.blend);
        }
        let (mut a, mut b) = ((u32::MAX, f32::INFINITY), (u32::MAX, f32::INFINITY));
        for (&l, q) in surface.landmarks().iter().zip(&self.landmark_positions) {
            let d = (q - p).norm_squared();
            if d < a.1 {
                b = a;
                a = (l, d);
            } else if d < b.1 {
                b = (l, d);
            }
        }
        let mut ends = [(u32::MAX, f32::INFINITY); 2];
        for (k, start) in [a.0, b.0].into_iter().enumerate() {
            if start != u32::MAX {
                ends[k] = self.counted_walk(surface, view, p, start);
            }
        }
        ends
    }

    /// The better end of the two landmark walks.
    fn landmark_walk(&mut self, surface: &BodySurface, view: &BodyView<'_>, p: Vec3) -> Option<(u32, f32)> {
        self.landmark_walks(surface, view, p).into_iter().filter(|e| e.0 != u32::MAX).min_by(|a, b| a.1.total_cmp(&b.1))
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

    /// Walks point `i` (now at `p`) from its cached vertex and classifies it: the cheap
    /// per-substep update, without re-seeding. Call [`NearestCache::update`] once per
    /// frame for the re-seeding.
    ///
    /// Each point remembers the triangle of its last answer: where that triangle is
    /// nearer to `p` than an *outside* answer of the walks, the triangles around its
    /// nearest corner are classified too and the nearer answer kept (that corner then
    /// becomes the point's third hypothesis if it has none).
    pub fn track(&mut self, surface: &BodySurface, view: &BodyView<'_>, i: usize, p: Vec3) -> Contact {
        let (v, d2) = self.walk_both(surface, view, i, p, self.nearest[i]);
        self.stats.queries += 1;
        self.nearest[i] = v;
        self.last_distance[i] = d2.sqrt();
        // The third hypothesis follows its part; it ends where it meets the others.
        let o = self.other[i];
        if o != u32::MAX {
            let (end, _) = self.counted_walk(surface, view, p, o);
            self.other[i] = if end == v || end == self.alternate[i] { u32::MAX } else { end };
        }
        let mut c = self.query(surface, view, i, p);
        let last = self.last_triangle[i];
        if !c.inside
            && let Some(&corners) = surface.triangles().get(last as usize)
            && !corners.contains(&c.vertex)
        {
            // The walks can lose the part the point was on: as the point moves, the
            // basin of that part's vertex merges into another part's, and the nearest
            // vertex of a point a few millimetres inside one part can be on another
            // (the crotch, where three parts meet). The triangle of the last answer
            // moved with the body; nearer than this answer, it proves the walks
            // wrong, and the triangles around its nearest corner are classified too
            // (the nearer answer wins). With 24 strain-limiter passes, the pants on
            // CMU 02_01 had a crotch particle 9.5 mm inside in every run without this,
            // none with it (docs/pipeline.md).
            let q = view.closest_point(surface, last, p);
            if q.dist2 < c.signed_distance * c.signed_distance {
                let k = (0..3).fold(0, |k, m| if q.bary[m] > q.bary[k] { m } else { k });
                let b = corners[k];
                let found = or_nearer_around(surface, view, p, c, b, self.params.inside_test);
                if found.vertex != c.vertex && self.other[i] == u32::MAX {
                    self.other[i] = found.vertex;
                }
                c = found;
            }
        }
        self.last_triangle[i] = c.triangle;
        self.inside[i] = c.inside;
        c
    }

    /// The contact information of point `i` at position `p` against `view`: of the
    /// surfaces around its nearest vertex and around its alternate, the one whose
    /// closest point is nearer (the exact answer's rule: the side of the closest
    /// feature).
    ///
    /// The nearest *vertex* need not carry the nearest *triangle*: where skinning folds
    /// two body parts into each other (the armpit) a point 2 cm inside the arm can be
    /// nearer to a torso vertex than to any arm vertex. Measured on the blouse in the
    /// walk (CMU 02_01): of the particle-frames the exact oracle found deeper than
    /// 2 mm, the nearest vertex's surface called 203 of 222 outside; the alternate's
    /// closest point was the oracle's in most of them. (Taking "inside" from either
    /// surface instead, the union of the parts, called 10.5% of the outside points of
    /// `tests/oracle_agreement.rs` inside.)
    pub fn query(&self, surface: &BodySurface, view: &BodyView<'_>, i: usize, p: Vec3) -> Contact {
        let hint = self.hint.get(i).copied().unwrap_or(u32::MAX);
        let c = nearer_of(surface, view, p, self.nearest[i], self.alternate[i], hint, self.params.inside_test);
        match self.other.get(i) {
            Some(&b) if b != u32::MAX => or_nearer_around(surface, view, p, c, b, self.params.inside_test),
            _ => c,
        }
    }
}

/// Classifies `p` on the triangles around body vertex `a` and, unless it is too far to
/// hold a nearer point, around `b`; returns the answer whose closest point is nearer
/// (the side of the closest feature, as the exact answer decides it). See
/// [`NearestCache::query`] for why one vertex's triangles are not always enough.
pub fn classify_nearer(
    surface: &BodySurface,
    view: &BodyView<'_>,
    p: Vec3,
    a: u32,
    b: u32,
    test: InsideTest,
) -> Contact {
    nearer_of(surface, view, p, a, b, u32::MAX, test)
}

/// [`classify_nearer`], with `hint` (a triangle, or `u32::MAX`) also considered for
/// the nearest point around `a`.
fn nearer_of(
    surface: &BodySurface,
    view: &BodyView<'_>,
    p: Vec3,
    a: u32,
    b: u32,
    hint: u32,
    test: InsideTest,
) -> Contact {
    let c = classify(surface, view, p, a, hint, test);
    or_nearer_around(surface, view, p, c, b, test)
}

/// Points nearer the body than this (m) get a [`beyond_ring`] hint at each refresh:
/// the cache agreement is measured within 5 cm.
const HINT_WITHIN_M: f32 = 0.05;

/// How much farther than its nearest vertex a point looks for a fold partner (m): a
/// body edge and then some.
const FOLD_REACH_M: f32 = 0.02;

/// Of `triangles`, the one nearest to `p` with its squared distance, if nearer than
/// `best` (a triangle, or `u32::MAX`, and its squared distance); else `best`.
fn nearest_triangle(
    surface: &BodySurface,
    view: &BodyView<'_>,
    p: Vec3,
    triangles: impl IntoIterator<Item = u32>,
    mut best: (u32, f32),
) -> (u32, f32) {
    for t in triangles {
        let d = view.closest_point(surface, t, p).dist2;
        if d < best.1 {
            best = (t, d);
        }
    }
    best
}

/// The squared distance from `p` to the nearest triangle around `v`.
fn fan_distance2(surface: &BodySurface, view: &BodyView<'_>, p: Vec3, v: u32) -> f32 {
    nearest_triangle(surface, view, p, surface.triangles_of(v).iter().copied(), (u32::MAX, f32::INFINITY)).1
}

/// The triangle nearest to `p` among those around `v`'s neighbours but not around `v`,
/// with its squared distance, if it is nearer than every triangle around `v`; else
/// `u32::MAX` and the distance of those.
///
/// A walk ends at a vertex nearer than its neighbours, but the nearest *face* need not
/// touch it. On the pants in the walk (CMU 02_01), of the cached closest points more
/// than 5 mm from the exact one (ties aside), the faces around the vertex's neighbours
/// held the exact one (within 5 mm, or as near within 1 mm) for 57 of 87 (two rings
/// out: 70); the blouse's misses are mostly on another body part (6 of 67). With the
/// hint the pants' agreement went 99.85 → 99.93%.
fn beyond_ring(surface: &BodySurface, view: &BodyView<'_>, p: Vec3, v: u32) -> (u32, f32) {
    let own = surface.triangles_of(v);
    let mut best = (u32::MAX, fan_distance2(surface, view, p, v));
    for &w in surface.neighbors(v) {
        let beyond = surface.triangles_of(w).iter().copied().filter(|t| !own.contains(t));
        best = nearest_triangle(surface, view, p, beyond, best);
    }
    best
}

/// Neighbour lists for `n` points, all empty.
fn no_neighbors(n: usize) -> Adjacency {
    Adjacency::from_lists(&vec![Vec::new(); n])
}

/// The body vertex a downhill walk from `start` ends at for point `p` (at most
/// `max_steps` steps), and its squared distance to `p`.
pub fn walk_from(surface: &BodySurface, view: &BodyView<'_>, p: Vec3, start: u32, max_steps: u32) -> (u32, f32) {
    let start = start.min(surface.n_vertices().saturating_sub(1) as u32);
    let (v, d2, _) = walk(surface, view, p, start, max_steps);
    (v, d2)
}

/// One point's contact found without a cache: downhill walks (at most `max_steps`
/// steps each) from two start vertices, say a hint carried from last frame and a fresh
/// seed, then [`classify_nearer`] on the two ends, the nearer one first. For points
/// without a cache; [`locate_tracked`] for those that remember their last triangle
/// (the detail vertices of the refined surface).
pub fn locate(
    surface: &BodySurface,
    view: &BodyView<'_>,
    p: Vec3,
    starts: [u32; 2],
    max_steps: u32,
    test: InsideTest,
) -> Contact {
    let (v, other) = walk_ends(surface, view, p, starts, max_steps);
    classify_nearer(surface, view, p, v, other, test)
}

/// The ends of downhill walks from both `starts`, the nearer to `p` first.
fn walk_ends(surface: &BodySurface, view: &BodyView<'_>, p: Vec3, starts: [u32; 2], max_steps: u32) -> (u32, u32) {
    let (v, d2) = walk_from(surface, view, p, starts[0], max_steps);
    if starts[1] == starts[0] {
        return (v, v);
    }
    let (w, dw2) = walk_from(surface, view, p, starts[1], max_steps);
    if dw2 < d2 { (w, v) } else { (v, w) }
}

/// Most steps of each walk of [`locate_tracked`]: about a coarse garment edge over the
/// body's vertex graph.
pub const TRACKED_WALK_STEPS: u32 = 32;

/// The unit normal of every triangle of `surface` at `view` (zero for a degenerate
/// one), into `out`: the per-frame table [`locate_tracked`] reads.
pub fn triangle_normals(surface: &BodySurface, view: &BodyView<'_>, out: &mut Vec<Vec3>) {
    out.clear();
    out.extend((0..surface.triangles().len() as u32).map(|t| view.triangle_normal(surface, t)));
}

/// [`locate`] for a point whose last contact was on triangle `last` (its
/// [`Contact::triangle`] the frame before; `u32::MAX`: none), with `normals` this
/// frame's [`triangle_normals`].
///
/// Where the walks end at a corner `v` of `last` and the point lies over `last`'s
/// interior (or over an edge `last` shares with another triangle of `v`, or over that
/// one's interior), in front of it, that is the answer — unless a triangle around `v`
/// whose plane the point is behind holds a nearer point (those few are tested; a
/// crease, where the point could be inside the nearer one). That costs one or two
/// closest-point tests and a dot product per triangle of the fan instead of a
/// closest-point test per triangle. Anything else — a point inside, over a vertex, a
/// walk that moved to another vertex, a nearer triangle behind — is classified in
/// full, and a nearer alternate end is checked as in [`classify_nearer`]. The side
/// is then the full answer's (measured, never otherwise); the distance can be
/// longer where the fan is not convex and another of its triangles is nearer
/// (measured on points riding with the body in three CMU clips,
/// `tests/oracle_agreement.rs`: 0.4–0.7% by over 0.1 mm, 0.01–0.04% by over 1 mm; a
/// fan-convexity test instead would take the shortcut for a quarter of the fans, the
/// skinned body being bumpy at a tenth of a millimetre). The paper's
/// side test needs every face, so [`InsideTest::BehindAllFaces`] always classifies in
/// full, as does an empty or short `normals`.
///
/// Each walk takes at most [`TRACKED_WALK_STEPS`] steps: the starts are last frame's
/// answer and a seed nearby.
pub fn locate_tracked(
    surface: &BodySurface,
    view: &BodyView<'_>,
    normals: &[Vec3],
    p: Vec3,
    starts: [u32; 2],
    last: u32,
    test: InsideTest,
) -> Contact {
    let (v, other) = walk_ends(surface, view, p, starts, TRACKED_WALK_STEPS);
    if test == InsideTest::PseudoNormal
        && normals.len() == surface.triangles().len()
        && let Some(c) = outside_over(surface, view, normals, p, v, last)
    {
        return or_nearer_around(surface, view, p, c, other, test);
    }
    classify_nearer(surface, view, p, v, other, test)
}

/// `c`, or the answer on the triangles around body vertex `b` where that one's closest
/// point is nearer, the rule of [`classify_nearer`] (`b` too far to hold a nearer
/// point, or `u32::MAX`: `c`).
pub fn or_nearer_around(
    surface: &BodySurface,
    view: &BodyView<'_>,
    p: Vec3,
    c: Contact,
    b: u32,
    test: InsideTest,
) -> Contact {
    if b == c.vertex || b as usize >= surface.n_vertices() {
        return c;
    }
    // The triangles around `b` lie within an edge of it: farther than that beyond
    // the answer, they cannot hold a nearer point.
    let reach = c.signed_distance.abs() + ALTERNATE_EDGE_M;
    if (view.position(b) - p).norm_squared() > reach * reach {
        return c;
    }
    let other = classify(surface, view, p, b, u32::MAX, test);
    if other.signed_distance.abs() < c.signed_distance.abs() { other } else { c }
}

/// `p`'s contact on triangle `t` (see [`locate_tracked`]) if `t` is one of vertex `v`'s,
/// `p` lies over its interior or over an edge it shares with another of `v`'s
/// triangles, in front of it, and no triangle around `v` whose plane `p` is behind
/// holds a nearer point; `None` otherwise.
fn outside_over(
    surface: &BodySurface,
    view: &BodyView<'_>,
    normals: &[Vec3],
    p: Vec3,
    v: u32,
    t: u32,
) -> Option<Contact> {
    if !surface.triangles().get(t as usize)?.contains(&v) {
        return None;
    }
    let from_v = p - view.position(v);
    let in_front = |f: u32| from_v.dot(&normals[f as usize]) > 0.0;
    let on = |t: u32| view.closest_point(surface, t, p);
    let cp = on(t);
    let (t, cp, normal, own) = match cp.feature {
        Feature::Face => (t, cp, normals[t as usize], [t, t]),
        Feature::Edge(k) => {
            let o = surface.across_edge(t, k)?;
            if !surface.triangles()[o as usize].contains(&v) {
                return None;
            }
            let co = on(o);
            match co.feature {
                Feature::Face => (o, co, normals[o as usize], [o, o]),
                // Over the shared edge from both sides: the edge's pseudo-normal.
                Feature::Edge(j) if surface.across_edge(o, j) == Some(t) => {
                    (t, cp, (normals[t as usize] + normals[o as usize]).try_normalize(1e-12)?, [t, o])
                }
                _ => return None,
            }
        }
        Feature::Vertex(_) => return None,
    };
    // Outside: in front of the plane(s) holding the closest point (all planes around
    // `v` pass through it). A triangle of the fan could hold a nearer point with `p`
    // behind it only if `p` is behind its plane: those few are tested, and any nearer
    // one sends the point to the full classification.
    if normal == Vec3::zeros() || !own.iter().all(|&f| in_front(f)) {
        return None;
    }
    for &f in surface.triangles_of(v) {
        if !own.contains(&f) && !in_front(f) && on(f).dist2 < cp.dist2 {
            return None;
        }
    }
    Some(Contact {
        vertex: v,
        closest: cp.point,
        triangle: t,
        bary: cp.bary,
        normal,
        signed_distance: cp.dist2.sqrt(),
        inside: false,
    })
}

/// [`CacheParams::fold_ratio`]'s default, which [`crate::HIDDEN_FOLD_RATIO`] shares.
pub(crate) const DEFAULT_FOLD_RATIO: f32 = 0.7;

/// Whether the pose has brought two body vertices together: their squared distance
/// now `now2` is under `ratio2` times their squared distance at rest (fold partners,
/// hidden skin).
pub(crate) fn pressed_together(now2: f32, rest_a: Vec3, rest_b: Vec3, ratio2: f32) -> bool {
    now2 < ratio2 * (rest_a - rest_b).norm_squared()
}

/// Walks downhill over the vertex graph from `start`; returns (vertex, squared
/// distance, steps).
fn walk(surface: &BodySurface, view: &BodyView<'_>, p: Vec3, start: u32, max_steps: u32) -> (u32, f32, u32) {
    walk_where(surface, view, p, start, max_steps, |_| true)
}

/// [`walk`] over the vertices `keep` accepts only.
pub(crate) fn walk_where(
    surface: &BodySurface,
    view: &BodyView<'_>,
    p: Vec3,
    start: u32,
    max_steps: u32,
    keep: impl Fn(u32) -> bool,
) -> (u32, f32, u32) {
    let mut v = start;
    let mut d2 = (view.position(v) - p).norm_squared();
    let mut steps = 0;
    while steps < max_steps {
        let mut best = v;
        for &n in surface.neighbors(v) {
            let dn = (view.position(n) - p).norm_squared();
            if dn < d2 && keep(n) {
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

/// Closest point, normal and side of `p` around vertex `v` (and on triangle `hint`,
/// if it is one and nearer: see [`beyond_ring`]).
pub(crate) fn classify(
    surface: &BodySurface,
    view: &BodyView<'_>,
    p: Vec3,
    v: u32,
    hint: u32,
    test: InsideTest,
) -> Contact {
    let mut best: Option<(u32, ClosestPoint)> = None;
    let mut behind_all = true;
    let xv = view.position(v);
    for &t in surface.triangles_of(v) {
        let [a, b, c] = view.triangle(surface, t);
        let cp = closest_point_on_triangle(p, a, b, c);
        if best.is_none_or(|(_, b)| cp.dist2 < b.dist2) {
            best = Some((t, cp));
        }
        if test == InsideTest::BehindAllFaces && (p - xv).dot(&(b - a).cross(&(c - a))) >= 0.0 {
            behind_all = false;
        }
    }
    if (hint as usize) < surface.triangles().len() {
        let cp = view.closest_point(surface, hint, p);
        if best.is_none_or(|(_, b)| cp.dist2 < b.dist2) {
            best = Some((hint, cp));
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
