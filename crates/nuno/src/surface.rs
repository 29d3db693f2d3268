//! The surface stage of a garment (method.md section 4): PN triangles over the coarse
//! cloth (M7), detail penetration avoidance against the body (M8), wrinkles from the
//! coarse compression (M9–M12) and shading normals (M13). This module only glues
//! `nuno-refine` and `nuno-wrinkle` to the coarse model and the body proximity.

use nuno_coarse::ClothModel;
use nuno_mesh::{Face, MeshFormat, PolyMesh, Vec3};
use nuno_proximity::{
    BodyMotion, BodySurface, BodyView, Contact, HiddenSkin, InsideTest, PartLabels, TRACKED_WALK_STEPS, VertexGrid,
    locate, locate_tracked, or_nearer_around, triangle_normals, union_answer, walk_from,
};
use nuno_refine::{
    BodyProbe, ClearanceStats, Penetration, PenetrationParams, PenetrationStats, PnSurface, ProbeAnswer, ProbeHint,
    Tessellation, TessellationParams,
};
use nuno_wrinkle::{WrinkleParams, WrinkleStats, Wrinkles};

use crate::{FrameStats, SceneError, Stage, timed};

/// Settings of the surface stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceParams {
    /// Tessellation level and quad split.
    pub tessellation: TessellationParams,
    /// Detail penetration avoidance.
    pub penetration: PenetrationParams,
    /// Wrinkle constants.
    pub wrinkle: WrinkleParams,
    /// How much a stretched spring's pull counts in the compression stress that drives
    /// wrinkles, against a compressed spring's push (dimensionless). Default 0.01, the
    /// default compression/stretch modulus ratio: tension and squeeze then count alike
    /// per unit strain. With the plain forces (1.0) the stiff pull of a hanging
    /// garment's vertical tension drowns the horizontal squeeze across it, which is
    /// where real skirts fold: measured on the six real-data runs, the share of
    /// compressed coarse edges whose surface length comes back within 5% of rest rises
    /// from 19–42% (1.0) to 32–62% (0.01), for 15–60% more flicker (measured before
    /// the wrinkle stage's settle rule; docs/surface.md).
    pub stretch_weight: f32,
    /// Measure a point whose nearest skin lies inside another body part against that
    /// part too, and keep the answer further in (the body as the union of its parts,
    /// [`nuno_proximity::HiddenSkin`]; needs [`BodyContext::body_parts`],
    /// [`BodyContext::body_rest`] and [`BodyContext::grid`]). Default true: where skinning pushes the arm and the
    /// torso into each other, the walks (and the exact oracle's closest-point test)
    /// read points inside the arm as outside the torso's hidden skin. Measured on
    /// `crates/nuno/tests/surface_real.rs` (docs/surface.md): the walking blouse's
    /// deepest detail vertex 15.7 → 10.4 mm, its checked vertices deeper than 2 mm
    /// 0.013 → 0.002%, for more folded triangles and a little less length; `false`
    /// saves the probes' look at the skin.
    pub hidden_skin: bool,
}

impl Default for SurfaceParams {
    fn default() -> Self {
        SurfaceParams {
            tessellation: TessellationParams::default(),
            penetration: PenetrationParams::default(),
            wrinkle: WrinkleParams::default(),
            stretch_weight: 0.01,
            hidden_skin: true,
        }
    }
}

/// What the surface stage did in one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceReport {
    /// Detail penetration avoidance (M8).
    pub penetration: PenetrationStats,
    /// Wrinkle heights (M9–M12).
    pub wrinkle: WrinkleStats,
    /// Final heights checked against the body (M8 after the wrinkles).
    pub clearance: ClearanceStats,
    /// Body vertices the probes asked about being inside another body part this frame,
    /// and of those, the ones that were (`nuno_proximity::HiddenSkin`).
    pub hidden_skin: (u32, u32),
}

/// The body as the surface stage sees it this frame.
#[derive(Clone, Copy, Debug)]
pub struct BodyContext<'a> {
    /// The collision surface.
    pub surface: &'a BodySurface,
    /// The body's vertices this frame.
    pub view: BodyView<'a>,
    /// Per coarse vertex, its cached nearest body vertex.
    pub nearest: &'a [u32],
    /// Per coarse vertex, its cached vertex on another body part near it, `u32::MAX`
    /// where none (`nuno_proximity::NearestCache::other_parts`); empty for none at all.
    pub other_parts: &'a [u32],
    /// Per coarse vertex, its cached hint triangle (`nuno_proximity::NearestCache::hints`:
    /// beyond its vertex's one-ring, or on a fold partner's sheet), `u32::MAX` where
    /// none; empty for none at all.
    pub hints: &'a [u32],
    /// Per coarse vertex, its distance to the body (m, negative inside) or, far from
    /// it, a lower bound: which coarse faces touch the body.
    pub coarse_distance: &'a [f32],
    /// Which side test classifies points.
    pub inside_test: InsideTest,
    /// The farthest a body vertex moved since the last update (m); `f32::INFINITY`
    /// when unknown (every reachable detail vertex is then probed).
    pub body_travel_m: f32,
    /// How the body moved since the last update, part by part; `None` where unknown
    /// (the distance bounds then use `body_travel_m` alone). The surface stage keeps a
    /// distance to the body per detail vertex from one frame to the next and skips
    /// the probes that this motion proves needless: on the walking try-on (pants and
    /// blouse, CMU 02_01), where a hand or a foot moves 4–6 cm a frame, the travel
    /// alone proves almost nothing.
    pub body_motion: Option<&'a BodyMotion>,
    /// A grid of the collision surface's vertices, for the probes' second opinion
    /// (before a push, and on wrinkles over 4 mm found outside); `None` for none. Best
    /// at this frame's positions (the view's): the pipeline rebuilds one per frame for
    /// the surface stage. One from the frame's start (the coarse cache's,
    /// `nuno_proximity::NearestCache::grid`) also serves, its walks starting where a
    /// limb was: with it the walking blouse had 0.019% of its checked detail vertices
    /// deeper than 2 mm (CMU 02_01) and the dancing one 0.068% (05_06), against 0.014%
    /// and 0.037% with this frame's (`crates/nuno/tests/surface_real.rs`).
    pub grid: Option<&'a VertexGrid>,
    /// Per body vertex, a label of the body part it is on (a limb, the torso: vertices
    /// with the same label are on one part); empty where unknown (every patch is then
    /// probed from one seed per point, see
    /// [`nuno_refine::PenetrationParams::probe_corners_across_parts`]).
    pub body_parts: &'a [u16],
    /// Per body vertex, its position at rest; empty where unknown. With
    /// [`BodyContext::body_parts`] it tells skin the pose pressed into another part
    /// from a seam between two parts ([`SurfaceParams::hidden_skin`]).
    pub body_rest: &'a [Vec3],
}

/// How far from a point the second opinion looks for its nearest body vertex, and for
/// the nearest one a body part away, in [`BodyContext::grid`] (m): a few vertex
/// spacings and a frame's travel.
const SECOND_OPINION_REACH_M: f32 = 0.05;

/// Steps of the second opinion's walk from that vertex, on this frame's body: the grid
/// may hold the frame's start.
const SECOND_OPINION_WALK_STEPS: u32 = 8;

/// Per body vertex that seeds a patch (a coarse particle's cached nearest vertex), that
/// particle's entry of `per_particle` into `out` (`u32::MAX` elsewhere); `out` empty
/// where `per_particle` is.
fn by_seed(body: &BodyContext<'_>, per_particle: &[u32], out: &mut Vec<u32>) {
    out.clear();
    if per_particle.is_empty() {
        return;
    }
    out.resize(body.surface.n_vertices(), u32::MAX);
    for (&v, &value) in body.nearest.iter().zip(per_particle) {
        if let Some(slot) = out.get_mut(v as usize) {
            *slot = value;
        }
    }
}

/// This frame's tables of the body that [`WalkProbe`] reads, filled once per frame for
/// the floors and the final check both (sized once; no allocation after the first).
#[derive(Clone, Debug, Default)]
struct ProbeTables {
    /// The body's unit triangle normals.
    normals: Vec<Vec3>,
    /// Per body vertex, the other-part vertex of the particle it seeds.
    other_of_seed: Vec<u32>,
    /// Per body vertex, the hint triangle of the particle it seeds.
    hint_of_seed: Vec<u32>,
    /// Which body vertices lie inside another body part, found as the probes ask.
    hidden: HiddenSkin,
}

impl ProbeTables {
    fn fill(&mut self, body: &BodyContext<'_>) {
        triangle_normals(body.surface, &body.view, &mut self.normals);
        by_seed(body, body.other_parts, &mut self.other_of_seed);
        by_seed(body, body.hints, &mut self.hint_of_seed);
        self.hidden.begin(body.surface.n_vertices());
    }

    fn probe<'a>(&'a mut self, body: BodyContext<'a>, hidden_skin: bool) -> WalkProbe<'a> {
        WalkProbe {
            body,
            hidden_skin,
            normals: &self.normals,
            other_of_seed: &self.other_of_seed,
            hint_of_seed: &self.hint_of_seed,
            hidden: &mut self.hidden,
        }
    }
}

impl<'a> BodyContext<'a> {
    /// What [`HiddenSkin`] reads of the body besides its surface; `None` without
    /// [`BodyContext::grid`].
    fn part_labels(&self) -> Option<PartLabels<'a>> {
        let grid = self.grid?;
        Some(PartLabels { parts: self.body_parts, rest: self.body_rest, grid })
    }
}

/// Probes the body by short walks from the coarse particles' cached vertices.
struct WalkProbe<'a> {
    body: BodyContext<'a>,
    /// This frame's unit normal per triangle of `body.surface`.
    normals: &'a [Vec3],
    /// Per body vertex that seeds a patch (a coarse particle's nearest), that
    /// particle's vertex on another body part (`u32::MAX`: none).
    other_of_seed: &'a [u32],
    /// Per body vertex that seeds a patch, that particle's hint triangle (`u32::MAX`:
    /// none).
    hint_of_seed: &'a [u32],
    /// Skin inside another body part, this frame.
    hidden: &'a mut HiddenSkin,
    /// Whether to look at it ([`SurfaceParams::hidden_skin`]).
    hidden_skin: bool,
}

impl WalkProbe<'_> {
    /// `c`, or the point against the body part that covers `c`'s skin where that skin
    /// lies inside another part and the part holds the point further in
    /// ([`nuno_proximity::union_answer`]; needs [`BodyContext::body_parts`] and
    /// [`BodyContext::grid`]).
    fn in_union(&mut self, p: Vec3, c: Contact) -> Contact {
        let Some(labels) = self.body.part_labels().filter(|_| self.hidden_skin) else { return c };
        union_answer(self.body.surface, &self.body.view, labels, self.hidden, p, c, self.body.inside_test)
    }
}

impl BodyProbe for WalkProbe<'_> {
    fn seed(&self, coarse_vertex: u32) -> u32 {
        self.body.nearest.get(coarse_vertex as usize).copied().unwrap_or(0)
    }

    fn probe(&mut self, p: Vec3, hint: &mut ProbeHint, fresh: u32) -> ProbeAnswer {
        let (surface, view, test) = (self.body.surface, &self.body.view, self.body.inside_test);
        // Both starts: a hint carried over can sit in the wrong basin after the body
        // moved; a fold between two body parts needs both ends' triangles.
        let mut c = locate_tracked(surface, view, self.normals, p, [hint.vertex, fresh], hint.triangle, test);
        // Where the patch's particle has another body part near (the arm over the
        // torso), its detail points found outside look there too: both walks start on
        // the part the particle rests on. (Points already found inside are pushed out
        // as they are; looking for them too measured the same, for more walks.)
        if let Some(&o) = self.other_of_seed.get(fresh as usize)
            && o != u32::MAX
            && c.signed_distance > 0.0
        {
            let (end, _) = walk_from(surface, view, p, o, TRACKED_WALK_STEPS);
            c = or_nearer_around(surface, view, p, c, end, test);
        }
        // And where it has a hint, a triangle beyond its vertex's one-ring or on a
        // second sheet of skin folded onto it (`nuno_proximity::CacheParams::fold_ratio`),
        // around that triangle's nearest corner. The walking blouse's checked detail
        // vertices deeper than 2 mm, same coarse run: 0.029 → 0.021%; the dance's
        // 0.056 / 0.062 / 0.075 → 0.055 / 0.059 / 0.071%; no cost measurable in
        // `table1` (docs/surface.md).
        if let Some(&t) = self.hint_of_seed.get(fresh as usize)
            && let Some(&corners) = surface.triangles().get(t as usize)
            && c.signed_distance > 0.0
        {
            let d = |v: u32| (view.position(v) - p).norm_squared();
            let corner = corners.into_iter().fold(corners[0], |a, b| if d(b) < d(a) { b } else { a });
            c = or_nearer_around(surface, view, p, c, corner, test);
        }
        // Where the answer's skin lies inside another body part, that part too: the
        // walking blouse's checked detail vertices deeper than 2 mm went 0.013 →
        // 0.002% (docs/surface.md).
        let c = self.in_union(p, c);
        *hint = ProbeHint { vertex: c.vertex, triangle: c.triangle };
        ProbeAnswer { signed_distance: c.signed_distance, normal: c.normal }
    }

    fn body_travel_m(&self) -> f32 {
        self.body.body_travel_m
    }

    fn moved_distance_bound(&self, then: Vec3, now: Vec3, distance_then: f32) -> f32 {
        self.body.body_motion.map_or(f32::NEG_INFINITY, |m| m.lower_bound(then, now, distance_then))
    }

    fn one_part(&self, a: u32, b: u32) -> bool {
        let parts = self.body.body_parts;
        match (parts.get(a as usize), parts.get(b as usize)) {
            (Some(x), Some(y)) => x == y,
            _ => true,
        }
    }

    fn second_opinion(&mut self, p: Vec3) -> Option<ProbeAnswer> {
        let (surface, view) = (self.body.surface, &self.body.view);
        let reach2 = SECOND_OPINION_REACH_M * SECOND_OPINION_REACH_M;
        let grid = self.body.grid?;
        let (v, _) = grid.nearest_within(p, reach2)?;
        let mut c = locate(surface, view, p, [v, v], SECOND_OPINION_WALK_STEPS, self.body.inside_test);
        // Where two body parts face each other across a gap narrower than their vertex
        // spacing, the nearest vertex can lie on either: the nearest one a body part
        // away is looked at too, and the nearer answer wins. A body part away: 3 cm
        // from `v`, or labelled another part (`BodyContext::body_parts`), however
        // near; where the arm meets the torso their vertices lie closer than 3 cm.
        // With the labels, the walking blouse's checked detail vertices deeper than
        // 2 mm went 0.024 → 0.019% (CMU 02_01) and 0.071 → 0.068% (05_06), the other
        // garments within 0.001 points, for 1.7% more detail collision on the try-on.
        let part_of = |w: u32| self.body.body_parts.get(w as usize).copied();
        if let Some((w, _)) = grid.nearest_part_away_or(p, reach2, view.position(v), |w| part_of(w) != part_of(v)) {
            let (end, _) = walk_from(surface, view, p, w, SECOND_OPINION_WALK_STEPS);
            c = or_nearer_around(surface, view, p, c, end, self.body.inside_test);
        }
        // Not [`WalkProbe::in_union`]: the second opinion is there to overrule a walk
        // that found a point inside on a second sheet of skin, and the union would
        // take that back (the walking blouse: 0.002 → 0.046% of checked detail
        // vertices deeper than 2 mm).
        Some(ProbeAnswer { signed_distance: c.signed_distance, normal: c.normal })
    }

    fn second_opinion_where_pressed(&mut self, p: Vec3, answer: ProbeHint) -> Option<ProbeAnswer> {
        // Doubtful where another part presses on a corner of the answer's triangle
        // (`nuno_proximity::HiddenSkin::pressed`, remembered per body vertex and
        // frame). Asking everywhere instead cleared the walking blouse as well (2
        // samples deeper than 2 mm, 4.1 mm) but cost `table1` 2.5× its detail
        // collision (3.9 → 10 ms); asked here, +5% (3.38 → 3.56 ms, medians of five
        // pairs alternately), and the try-on of pants and blouse no measurable change
        // (26.1 / 26.2 ms a frame both ways).
        let (surface, view, labels) = (self.body.surface, self.body.view, self.body.part_labels()?);
        let corners = surface.triangles().get(answer.triangle as usize).copied().unwrap_or([answer.vertex; 3]);
        if !corners.iter().any(|&v| self.hidden.pressed(surface, &view, labels, v)) {
            return None;
        }
        self.second_opinion(p)
    }
}

/// The visible surface of one garment, rebuilt every frame from its coarse cloth.
#[derive(Clone, Debug)]
pub struct GarmentSurface {
    tess: Tessellation,
    pn: PnSurface,
    penetration: Penetration,
    wrinkles: Wrinkles,
    params: SurfaceParams,
    coarse_normals: Vec<Vec3>,
    /// What the probes read of this frame's body.
    probe_tables: ProbeTables,
    stress: Vec<[f32; 6]>,
    last: SurfaceReport,
    /// The detail surface's faces (fixed) over its rest positions: each frame is
    /// written with them at the frame's positions ([`GarmentSurface::write`]).
    faces: PolyMesh,
}

impl GarmentSurface {
    /// The surface over a coarse mesh at rest (its positions give the rest lengths).
    pub fn new(coarse_rest: &PolyMesh, params: SurfaceParams) -> Result<GarmentSurface, SceneError> {
        params.penetration.validate().map_err(refine_err)?;
        if !(params.stretch_weight.is_finite() && (0.0..=1.0).contains(&params.stretch_weight)) {
            return Err(SceneError::Parameter(format!(
                "surface: stretch_weight = {} must be in [0, 1]",
                params.stretch_weight
            )));
        }
        params.wrinkle.validate().map_err(refine_err)?;
        let tess = Tessellation::new(coarse_rest, params.tessellation).map_err(refine_err)?;
        let mut coarse_normals = Vec::new();
        tess.coarse_normals(&coarse_rest.positions, &mut coarse_normals);
        let mut pn = PnSurface::default();
        tess.evaluate(&coarse_rest.positions, &coarse_normals, &mut pn).map_err(refine_err)?;
        let wrinkles = Wrinkles::new(&tess, &pn).map_err(refine_err)?;
        let faces = PolyMesh::new(pn.positions.clone(), tess.indices().iter().map(|&t| Face::Tri(t)).collect());
        Ok(GarmentSurface {
            faces,
            penetration: Penetration::new(&tess),
            wrinkles,
            params,
            coarse_normals,
            probe_tables: ProbeTables::default(),
            stress: Vec::new(),
            last: SurfaceReport::default(),
            pn,
            tess,
        })
    }

    /// Rebuilds the surface for coarse state `x` of `model`, against `body` if given,
    /// for a frame of `dt_s`; stage times go into `stats`.
    pub fn update(
        &mut self,
        model: &ClothModel,
        x: &[Vec3],
        body: Option<BodyContext<'_>>,
        dt_s: f32,
        stats: &mut FrameStats,
    ) -> Result<SurfaceReport, SceneError> {
        timed(stats, Stage::Surface, || {
            self.tess.coarse_normals(x, &mut self.coarse_normals);
            model.compression_tensors(x, self.params.stretch_weight, &mut self.stress);
            self.tess.evaluate(x, &self.coarse_normals, &mut self.pn)
        })
        .map_err(refine_err)?;
        let mut report = SurfaceReport::default();
        if let Some(body) = body {
            report.penetration = timed(stats, Stage::Penetration, || {
                self.probe_tables.fill(&body);
                let mut probe = self.probe_tables.probe(body, self.params.hidden_skin);
                self.penetration.run(&self.tess, &self.pn, body.coarse_distance, &mut probe, &self.params.penetration)
            })
            .map_err(refine_err)?;
        }
        let floor = if body.is_some() { self.penetration.floor() } else { &[] };
        report.wrinkle = timed(stats, Stage::Wrinkle, || {
            self.wrinkles.step(&self.tess, &self.pn, &self.stress, floor, dt_s, &self.params.wrinkle)
        })
        .map_err(refine_err)?;
        if let Some(body) = body {
            report.clearance = timed(stats, Stage::Penetration, || {
                let mut probe = self.probe_tables.probe(body, self.params.hidden_skin);
                let (tess, pn) = (&self.tess, &self.pn);
                let c =
                    self.penetration.clear(tess, pn, self.wrinkles.heights(), &mut probe, &self.params.penetration)?;
                self.wrinkles.apply_clearances(pn, self.penetration.clearances())?;
                Ok(c)
            })
            .map_err(refine_err)?;
        }
        if body.is_some() {
            report.hidden_skin = self.probe_tables.hidden.counts();
        }
        timed(stats, Stage::Normals, || self.wrinkles.shade(&self.tess, &self.pn, &self.params.wrinkle));
        self.last = report;
        Ok(report)
    }

    /// Forgets what carries over from frame to frame (wrinkle heights, eq. 3; the
    /// probes' hints and distance bounds): for a garment put back on the body in its
    /// rest shape ([`crate::BlowUpFallback::Restart`]), whose last surface is no guide.
    pub fn reset(&mut self) {
        self.wrinkles.reset();
        self.penetration = Penetration::new(&self.tess);
        self.last = SurfaceReport::default();
    }

    /// The detail topology (fixed index buffer, edges, hierarchy).
    pub fn tessellation(&self) -> &Tessellation {
        &self.tess
    }

    /// The fixed detail index buffer.
    pub fn indices(&self) -> &[[u32; 3]] {
        self.tess.indices()
    }

    /// Detail vertex positions this frame (m): PN surface plus wrinkle heights.
    pub fn positions(&self) -> &[Vec3] {
        self.wrinkles.positions()
    }

    /// Shading normals this frame (M13).
    pub fn normals(&self) -> &[Vec3] {
        self.wrinkles.normals()
    }

    /// The PN base surface this frame (`P_smoothed` and `n_i`).
    pub fn pn(&self) -> &PnSurface {
        &self.pn
    }

    /// Wrinkle heights (m).
    pub fn heights(&self) -> &[f32] {
        self.wrinkles.heights()
    }

    /// The wrinkle state (forces, deficits of the last step).
    pub fn wrinkles(&self) -> &Wrinkles {
        &self.wrinkles
    }

    /// The penetration floors of the last frame (m).
    pub fn floors(&self) -> &[f32] {
        self.penetration.floor()
    }

    /// The final-height clearances of the last frame (M8 after the wrinkles): where a
    /// height was lowered or a vertex pushed out along the body normal. The pushes are
    /// in [`GarmentSurface::positions`] but not in `P_smoothed + h n_i`.
    pub fn clearances(&self) -> &[nuno_refine::Clearance] {
        self.penetration.clearances()
    }

    /// Each detail vertex's base distance to the body from the last frame (m; NaN
    /// where not looked at), see [`Penetration::base_distances`].
    pub fn base_distances(&self) -> &[f32] {
        self.penetration.base_distances()
    }

    /// What the last update did.
    pub fn last_report(&self) -> SurfaceReport {
        self.last
    }

    /// The settings.
    pub fn params(&self) -> &SurfaceParams {
        &self.params
    }

    /// The length check of issue 5 on this frame's surface: of the coarse edges (quad
    /// diagonals aside) whose PN arc, the surface before wrinkles, is at least
    /// `compressed` shorter than the cloth's rest length (a share: 0.03), how many the
    /// wrinkled surface brings back to within `tolerance` of it (0.05); returns
    /// (within, compressed). Wrinkles exist to give back the length compression took
    /// (M10), and this says how well they did. Allocates a little; for evaluation.
    pub fn compressed_edge_lengths(&self, compressed: f32, tolerance: f32) -> (usize, usize) {
        let (rest, base, pos) = (self.wrinkles.edge_rest_lengths(), &self.pn.positions, self.positions());
        let arc = |chain: &[u32], p: &[Vec3]| -> f32 {
            chain.windows(2).map(|w| (p[w[1] as usize] - p[w[0] as usize]).norm()).sum()
        };
        let mut chain = Vec::new();
        let (mut within, mut total) = (0, 0);
        for e in (0..self.tess.edges().len()).filter(|&e| !self.tess.is_diagonal(e)) {
            self.tess.edge_chain(e, &mut chain);
            if arc(&chain, base) > (1.0 - compressed) * rest[e] {
                continue;
            }
            total += 1;
            within += usize::from((arc(&chain, pos) - rest[e]).abs() <= tolerance * rest[e]);
        }
        (within, total)
    }

    /// This frame's detail surface as a triangle mesh (allocates; for export).
    pub fn detail_mesh(&self) -> PolyMesh {
        PolyMesh { positions: self.positions().to_vec(), ..self.faces.clone() }
    }

    /// Writes this frame's detail surface, with its shading normals, as OBJ or as
    /// binary PLY, from the surface's own buffers (no mesh copy).
    pub fn write(&self, path: &std::path::Path, format: MeshFormat) -> Result<(), nuno_mesh::MeshError> {
        nuno_mesh::write_mesh(path, &self.faces, self.positions(), Some(self.normals()), format)
    }
}

/// Refinement and wrinkle errors (one type, `nuno_refine::RefineError`) as scene errors.
fn refine_err(e: nuno_refine::RefineError) -> SceneError {
    SceneError::Parameter(format!("surface: {e}"))
}

#[cfg(test)]
mod tests {
    use nuno_mesh::shapes::uv_sphere;
    use nuno_proximity::Oracle;

    use super::*;

    /// The body as a probe sees it with no garment: no cached vertices, parts or
    /// hints, every reachable point probed.
    fn bare_body<'a>(surface: &'a BodySurface, view: BodyView<'a>, grid: Option<&'a VertexGrid>) -> BodyContext<'a> {
        BodyContext {
            surface,
            view,
            nearest: &[],
            other_parts: &[],
            hints: &[],
            coarse_distance: &[],
            inside_test: InsideTest::PseudoNormal,
            body_travel_m: f32::INFINITY,
            body_motion: None,
            grid,
            body_parts: &[],
            body_rest: &[],
        }
    }

    /// A probe of `body` with no other-part table, `hints` per seed, looking at hidden
    /// skin where `hidden_skin` says.
    fn walk_probe<'a>(
        body: BodyContext<'a>,
        normals: &'a [Vec3],
        hints: &'a [u32],
        hidden: &'a mut HiddenSkin,
        hidden_skin: bool,
    ) -> WalkProbe<'a> {
        WalkProbe { body, normals, other_of_seed: &[], hint_of_seed: hints, hidden, hidden_skin }
    }

    #[test]
    fn a_detail_point_is_probed_on_its_particle_s_hint() {
        // A coarse ball B folded over a fine ball A (a second sheet of skin): the
        // point 4 mm off A is inside B, whose facet is nearer than A. The patch's
        // particle is seeded on A's vertex nearest the point; its hint is B's facet.
        let a = uv_sphere(Vec3::zeros(), 0.08, 96, 48);
        let na = a.positions.len();
        let body = PolyMesh::joined(&[a, uv_sphere(Vec3::zeros(), 0.0905, 12, 6)]);
        let surface = BodySurface::new(&body).expect("two closed balls");
        let view = BodyView::still(&body.positions);
        let p = 0.084 * Vec3::new(1.0, 0.2, 0.1).normalize();
        let truth = Oracle::new(&surface, &body.positions).expect("oracle").query(p);
        assert!(truth.inside && truth.distance < 0.004, "inside B: {truth:?}");
        let d = |v: usize| (body.positions[v] - p).norm_squared();
        let seed = (0..na).min_by(|&x, &y| d(x).total_cmp(&d(y))).expect("A's vertices") as u32;
        let mut normals = Vec::new();
        triangle_normals(&surface, &view, &mut normals);
        let body_context = bare_body(&surface, view, None);
        let mut hint_of_seed = vec![u32::MAX; body.positions.len()];
        hint_of_seed[seed as usize] = truth.triangle;
        for hinted in [false, true] {
            let hints = if hinted { &hint_of_seed[..] } else { &[] };
            let mut hidden = HiddenSkin::default();
            let mut probe = walk_probe(body_context, &normals, hints, &mut hidden, true);
            let answer = probe.probe(p, &mut ProbeHint::at(seed), seed);
            assert_eq!(answer.signed_distance < 0.0, hinted, "hinted {hinted}: {answer:?}");
            if hinted {
                assert!((answer.signed_distance + truth.distance).abs() < 1e-4, "{answer:?} vs {truth:?}");
            }
        }
    }

    #[test]
    fn the_second_opinion_looks_a_body_part_away() {
        // Two body parts: A, coarse (edges ~5 cm), and B, dense, facing it. The point
        // is 1 cm inside one of A's faces and 1.5 cm outside B (radius 5 cm, centred
        // 6.5 cm out along the face's normal), so its nearest body vertex is B's and a
        // walk from there stays on B: as a wrinkle that rose across the gap between
        // two body parts.
        let a = uv_sphere(Vec3::zeros(), 0.1, 12, 6);
        // A's face on the +x side: the point lies 1 cm behind its middle.
        let face = a.faces.iter().map(|f| f.vertices().iter().map(|&v| a.positions[v as usize]).collect::<Vec<_>>());
        let (mid, out) = face
            .map(|c| {
                let mid = c.iter().sum::<Vec3>() / c.len() as f32;
                (mid, (c[1] - c[0]).cross(&(c[2] - c[0])).normalize())
            })
            .max_by(|x, y| x.0.x.total_cmp(&y.0.x))
            .expect("faces");
        let out = out * out.dot(&mid).signum();
        let p = mid - 0.01 * out;
        let b = uv_sphere(p + 0.065 * out, 0.05, 48, 24);
        let na = a.positions.len();
        let body = PolyMesh::joined(&[a, b]);
        let surface = BodySurface::new(&body).expect("two closed parts");
        let view = BodyView::still(&body.positions);
        let truth = Oracle::new(&surface, &body.positions).expect("oracle").query(p);
        assert!(truth.inside && (truth.distance - 0.01).abs() < 1e-3, "{truth:?}");
        let mut grid = VertexGrid::default();
        grid.rebuild(surface.vertices(), &view);
        let (v, d2) = grid.nearest_within(p, 1.0).expect("a vertex");
        assert!(v as usize >= na && d2.sqrt() < SECOND_OPINION_REACH_M, "the nearest vertex is B's: {v}");
        let mut normals = Vec::new();
        triangle_normals(&surface, &view, &mut normals);
        let body = bare_body(&surface, view, Some(&grid));
        let mut hidden = HiddenSkin::default();
        let mut probe = walk_probe(body, &normals, &[], &mut hidden, true);
        let answer = probe.second_opinion(p).expect("the grid holds the body");
        assert!((answer.signed_distance + 0.01).abs() < 1e-3, "1 cm inside A: {answer:?}");
        assert!(answer.normal.dot(&out) > 0.99, "A's face normal: {answer:?}");
    }

    #[test]
    fn a_point_by_skin_inside_another_part_is_inside() {
        // Balls A and B (radius 10 cm, 18 cm apart) overlap by 2 cm, labelled as two
        // body parts: A's skin nearest B lies inside B. The point, 5 mm off that skin
        // and 2.5 cm inside B, is probed from A's vertex there, as a patch resting on
        // A's hidden skin would be: outside on A, inside the body.
        let (a, b) = (uv_sphere(Vec3::zeros(), 0.1, 64, 32), uv_sphere(Vec3::new(0.18, 0.0, 0.0), 0.1, 64, 32));
        let na = a.positions.len() as u32;
        let body = PolyMesh::joined(&[a, b]);
        let surface = BodySurface::new(&body).expect("two closed balls");
        let view = BodyView::still(&body.positions);
        let parts: Vec<u16> = (0..body.positions.len() as u32).map(|v| u16::from(v >= na)).collect();
        // At rest B stood 10 cm further off.
        let shift = |v: u32| if v >= na { Vec3::new(0.1, 0.0, 0.0) } else { Vec3::zeros() };
        let rest: Vec<Vec3> = (0..body.positions.len() as u32).map(|v| body.positions[v as usize] + shift(v)).collect();
        let mut grid = VertexGrid::default();
        grid.rebuild(surface.vertices(), &view);
        let mut normals = Vec::new();
        triangle_normals(&surface, &view, &mut normals);
        let seed = (0..na).max_by(|&u, &v| body.positions[u as usize].x.total_cmp(&body.positions[v as usize].x));
        let seed = seed.expect("A's vertices");
        let p = Vec3::new(0.105, 0.0, 0.0);
        for hidden_skin in [false, true] {
            let body = BodyContext { body_parts: &parts, body_rest: &rest, ..bare_body(&surface, view, Some(&grid)) };
            let mut hidden = HiddenSkin::default();
            hidden.begin(surface.n_vertices());
            let mut probe = walk_probe(body, &normals, &[], &mut hidden, hidden_skin);
            let answer = probe.probe(p, &mut ProbeHint::at(seed), seed);
            if hidden_skin {
                assert!((answer.signed_distance + 0.025).abs() < 1e-3, "2.5 cm inside B: {answer:?}");
            } else {
                assert!((answer.signed_distance - 0.005).abs() < 1e-3, "5 mm outside A: {answer:?}");
            }
        }
    }
}
