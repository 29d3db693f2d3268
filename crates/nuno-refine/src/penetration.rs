//! Detail penetration avoidance (M8): the height each detail vertex needs along its
//! control direction to be outside the body, found hierarchically.

use nuno_mesh::Vec3;

use crate::tess::local_index;
use crate::{PnSurface, RefineError, Tessellation};

/// What the body says about one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeAnswer {
    /// Distance to the body surface, negative inside (m).
    pub signed_distance: f32,
    /// Outward unit normal of the body at the closest point.
    pub normal: Vec3,
}

/// Where a probe's last answer was found, carried by each detail vertex to its next
/// probe (the values are the [`BodyProbe`]'s to choose; the walk probe of the pipeline
/// keeps the nearest body vertex and the triangle that held the closest point).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProbeHint {
    /// A body vertex to start from.
    pub vertex: u32,
    /// A body triangle to try first; `u32::MAX` for none.
    pub triangle: u32,
}

impl ProbeHint {
    /// No hint yet.
    pub const NONE: ProbeHint = ProbeHint { vertex: u32::MAX, triangle: u32::MAX };

    /// A start at body vertex `vertex`, no triangle known.
    pub fn at(vertex: u32) -> ProbeHint {
        ProbeHint { vertex, triangle: u32::MAX }
    }
}

/// The body as refinement sees it: signed distances near the garment.
///
/// [`Penetration`] keeps a [`ProbeHint`] per detail vertex and hands it to every probe
/// of that vertex, so that successive frames start where the last answer was found;
/// the pipeline implements the trait with walks seeded from the nearest-vertex cache
/// of `nuno-proximity` and `locate_tracked` (the hint's triangle tried first).
pub trait BodyProbe {
    /// A starting hint for detail points on patches around coarse vertex `v`.
    fn seed(&self, coarse_vertex: u32) -> u32;
    /// The body near `p`, starting from `hint` (updated to where the answer was found)
    /// and from `fresh`, this frame's seed of the patch: a hint carried over from last
    /// frame can sit in the wrong basin (the other leg) after the body moved.
    fn probe(&mut self, p: Vec3, hint: &mut ProbeHint, fresh: u32) -> ProbeAnswer;
    /// The farthest any body point moved since the last frame (m). A vertex whose last
    /// distance, less its own motion and this, is still beyond reach is not probed
    /// again. Default infinity: every reachable vertex is probed every frame.
    fn body_travel_m(&self) -> f32 {
        f32::INFINITY
    }
    /// A lower bound on the distance to the body now (m) of a point now at `now` that
    /// was `distance_then` from the body at `then` at the last frame's probes (one
    /// frame ago), or `f32::NEG_INFINITY` for none. Where the body moved part by part
    /// (a limb carrying the cloth with it), this can bound far more than the travel
    /// of [`BodyProbe::body_travel_m`] does, and skips those probes. A bound here must
    /// also hold all along the frame, so that a positive one says the point stayed
    /// outside. Default: none (the travel bound alone).
    fn moved_distance_bound(&self, then: Vec3, now: Vec3, distance_then: f32) -> f32 {
        let _ = (then, now, distance_then);
        f32::NEG_INFINITY
    }
    /// A second opinion on `p`, asked only before a vertex is pushed out of the body
    /// and where a wrinkle over 4 mm high is found outside (both rare): the body near
    /// `p` found without a walk's start, e.g. from the body vertex nearest to it. A walk
    /// ends at a local minimum, and where two sheets of the body lie close (a skinned
    /// ankle folding into itself, the thighs at the crotch) it can end on the far one
    /// and read a point inside that is outside the nearer, or the other way round. The
    /// nearer of the two answers is taken. Default: none.
    fn second_opinion(&mut self, p: Vec3) -> Option<ProbeAnswer> {
        let _ = p;
        None
    }
    /// [`BodyProbe::second_opinion`] on `p`, whose probe found it outside by less than
    /// [`PenetrationParams::pressed_doubt_m`] at `answer` (the hint that probe left),
    /// where the probe judges that answer doubtful: on skin another body part presses
    /// against, where the walks end in the wrong basin most often. `None` elsewhere
    /// (the default: never).
    fn second_opinion_where_pressed(&mut self, p: Vec3, answer: ProbeHint) -> Option<ProbeAnswer> {
        let _ = (p, answer);
        None
    }
    /// Whether seeds `a` and `b` (from [`BodyProbe::seed`]) lie on the same body part,
    /// as far as the probe can tell (a limb, the torso). Where a patch's corners are
    /// seeded on different parts, [`Penetration::run`] probes each of its detail points
    /// from a corner's seed on each part (see
    /// [`PenetrationParams::probe_corners_across_parts`]). Default: true (one part), a
    /// single seed per point.
    fn one_part(&self, a: u32, b: u32) -> bool {
        let _ = (a, b);
        true
    }
}

/// Settings of [`Penetration`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PenetrationParams {
    /// A raised vertex ends at least this far outside (m). Default 0.002: the detail
    /// surface may sit closer than the coarse particles (kept 4 mm out by the scene)
    /// but never inside.
    pub margin_m: f32,
    /// A coarse vertex closer to the body than this "touches" (m). Default 0.005: just
    /// over the scene's coarse collision margin (4 mm), so every particle resting on
    /// the body touches.
    pub touch_m: f32,
    /// Extra touch distance per unit cell size at a hierarchy level (a cell of stride
    /// `s` on a triangle with longest edge `ℓ` adds `cell_slack · ℓ · s / n`), for a
    /// patch that bulges towards the body between corners that do not touch. Default
    /// 0.25. Measured on the skirt and pants in a walk (`nuno-eval surface`,
    /// docs/surface.md): from slack 0 to testing every vertex, the vertices left inside
    /// do not change (they are where the PN normal points into the body, which no
    /// raise along it can fix) while the cost grows 4×; 0.25 keeps a margin for
    /// coarser cages than the shared garments'.
    pub cell_slack: f32,
    /// Newton-like raises per penetrating vertex. Default 3 (one is exact on a flat
    /// body; curvature needs a second).
    pub iterations: u32,
    /// Largest height a raise may give (m). Default 0.03. Heights move vertices along
    /// the PN normal only (the method's limit): where that normal grazes the body (a
    /// skirt panel crossing a thigh edge-on) clearing a few millimetres takes a
    /// centimetre-high spike. Past this the vertex is left where the cap puts it and
    /// counted in [`PenetrationStats::unresolved`].
    pub max_raise_m: f32,
    /// [`Penetration::clear`] asks [`BodyProbe::second_opinion`] on every wrinkle over
    /// 4 mm high that the walks find outside (true, the default), or only before a push
    /// (false). Measured on CMU 02_01 (docs/surface.md): the walking pants' deepest
    /// detail vertex 0.0 mm with it, 2.8 mm without (a wrinkle rising across the gap
    /// between two body parts); the try-on of pants and blouse spends 17.4 ms per frame
    /// in detail collision with it, about 13 ms without (+21% of its frame). A loose
    /// garment far from other body parts can turn it off.
    pub second_opinion_on_tall_wrinkles: bool,
    /// On a patch whose corners the probe seeds on different body parts
    /// ([`BodyProbe::one_part`]: an armpit patch with corners on the arm and on the
    /// torso, a crotch patch on both legs), each detail point is probed from a corner's
    /// seed on every part and the nearest answer kept (true, the default), or only from
    /// the seed of the corner nearest to it in the patch (false). The final check
    /// ([`Penetration::clear`]) then probes such a point found outside from each corner
    /// at any height, not only on wrinkles over 4 mm.
    ///
    /// A walk from one part's seed ends on that part, and a point inside the other part
    /// reads outside: it is not raised, and a wrinkle on it passes the clearance's ball
    /// test. Measured on `crates/nuno/tests/surface_real.rs` (2026-12-18, before the
    /// coarse cache's facing parts; checked detail vertices deeper than 2 mm, false →
    /// true): the blouse in CMU 02_01 0.064 → 0.032% (deepest 18.3 → 11.5 mm); in 05_06
    /// the long skirt 0.090 → 0.056%, the pants 0.153 → 0.100%, the blouse 0.105 →
    /// 0.078%; the walking skirt and pants had none either way. Cost: detail collision
    /// +13% on the embedded skirt (`table1`, median of five: 2.34 → 2.64 ms), +6% on the
    /// walking pants and blouse (16.8 → 17.8 ms a frame). The
    /// final check's part: the walking blouse 0.032 → 0.028% more (the dance within
    /// 0.002 points), at no measurable cost. Every
    /// patch probed from every corner left fewer deep points on the walking blouse (228
    /// samples against 336; 683 without) for 15 times the extra time (`table1`: 7.2 ms).
    pub probe_corners_across_parts: bool,
    /// The final check ([`Penetration::clear`]) skips a vertex whose final point was
    /// found outside at an earlier check and cannot have come nearer than the margin
    /// since: that distance less how far the point and the body have moved (the
    /// allowance for a probe's error on tall wrinkles included, unless the distance was
    /// checked: the nearest of the walks from the patch's corners and, with
    /// [`PenetrationParams::second_opinion_on_tall_wrinkles`], the second opinion). True
    /// (the default), or every vertex the base distance does not clear is probed
    /// (false).
    ///
    /// The motion is the body's travel ([`BodyProbe::body_travel_m`], the fastest body
    /// vertex: legs and forearms move 4–6 cm per frame in a walk, and that bound skips
    /// almost nothing there) or, one frame on, the probe's bound
    /// ([`BodyProbe::moved_distance_bound`]; the pipeline's follows the body bone by
    /// bone). That one is used only for distances found on the body part the patch
    /// rests on, on patches not across two parts: where two parts meet their skins
    /// can overlap, and the side of the nearest point changes without a surface in
    /// between (a wrinkle at the walking blouse's armpit read 18.7 mm outside, the
    /// oracle 18.7 mm inside; skipped the next frame, it was 22 mm deep).
    ///
    /// Measured (2026-12-18, alternating runs, medians of five), the pipeline's bound
    /// against the travel alone: on the walking try-on (pants and blouse, CMU 02_01,
    /// `nuno simulate`) final heights probed 3,790 → 2,394 per garment and frame and
    /// detail collision 24.0 → 21.1 ms a frame (the frame 42.9 → 39.8 ms). With no
    /// bound where two limbs come near (`nuno_proximity::BodyMotion::lower_bound`),
    /// the pipeline's default, most of that goes: the blouse's sides and the pants'
    /// hips are near two limbs, and 3,280 final heights are probed (518 skipped,
    /// against 1,417 without that rule); detail collision 23.6 → 23.6 ms against the
    /// travel alone (the frame 42.7 → 41.2 ms). On `table1`'s swaying skirt 876 → 438
    /// final heights, detail collision 3.52 → 3.17 ms. Before the part-by-part bound:
    /// 999 → 876 final heights there, 4.20 → 3.88 ms, and none skipped in the walk.
    pub final_bounds: bool,
    /// A probe that finds a point outside by less than this (m) and ends on skin
    /// another body part presses against asks
    /// [`BodyProbe::second_opinion_where_pressed`], and the nearer answer is kept: in
    /// [`Penetration::run`] at the base point and at each raise, in
    /// [`Penetration::clear`] at each final point probed. Default 0.02 (a wrinkle's
    /// height and then some); 0 turns it off.
    ///
    /// Where the arm presses on the torso (the armpit) or the thighs on each other,
    /// each part's skin passes through the other's, and a walk can end on a sheet that
    /// reads the point outside while the nearer skin has it inside. Measured on
    /// `crates/nuno/tests/surface_real.rs` (2026-12-18, off → on): the walking blouse's
    /// deepest checked detail vertex 10.4 → 4.1 mm, checked frames deeper than 2 mm 11
    /// → 2 of 90; in the dance the pants' frames 43 → 39 and the long skirt's and the
    /// blouse's shares 0.038 → 0.035% and 0.018 → 0.017%; the walking skirt and pants
    /// unchanged, lengths and folds within 0.1 points. Cost: detail collision +5% on
    /// `table1`'s skirt (3.38 → 3.56 ms, medians of five pairs), none measurable on
    /// the try-on of pants and blouse. Asked also where the skin is not pressed, the
    /// second opinion cleared as much for 2.5× `table1`'s detail collision.
    pub pressed_doubt_m: f32,
    /// How often [`Penetration::clear`] probes a pushed vertex again where the push put
    /// it, and pushes it on along that answer while it is still inside (after the
    /// second opinion, as before the first push). Default 1; 0 pushes once, at most 8.
    ///
    /// A push out of one body part can end inside another where the two overlap (the
    /// arm and the torso at the armpit), as the coarse collision's pushes can (it
    /// pushes again, up to three times). Measured on `crates/nuno/tests/surface_real.rs`
    /// (2026-12-18, 0 → 1): the walking blouse's deepest checked detail vertex 4.1 →
    /// 3.7 mm, frames deeper than 2 mm 2 → 1; the dance's shares 0.035 / 0.035 / 0.017
    /// → 0.033 / 0.031 / 0.016%; folds per frame within 2%. Two checks left the walking blouse as one did. Cost
    /// not measurable: `table1`'s detail collision 3.77 → 3.69 ms (medians of five
    /// pairs, alternately), the try-on of pants and blouse 26.4 / 26.5 → 26.6 / 27.2 ms.
    pub push_checks: u32,
}

impl Default for PenetrationParams {
    fn default() -> Self {
        PenetrationParams {
            margin_m: 0.002,
            touch_m: 0.005,
            cell_slack: 0.25,
            iterations: 3,
            max_raise_m: 0.03,
            second_opinion_on_tall_wrinkles: true,
            probe_corners_across_parts: true,
            final_bounds: true,
            pressed_doubt_m: 0.02,
            push_checks: 1,
        }
    }
}

impl PenetrationParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), RefineError> {
        let check = |name, v: f32, ok: bool, expected| {
            if v.is_finite() && ok { Ok(()) } else { Err(RefineError::Parameter { name, value: v as f64, expected }) }
        };
        check("margin_m", self.margin_m, (0.0..0.05).contains(&self.margin_m), "0 <= margin < 0.05 m")?;
        check("touch_m", self.touch_m, self.touch_m >= 0.0, "touch distance >= 0 m")?;
        check("cell_slack", self.cell_slack, self.cell_slack >= 0.0, "slack >= 0")?;
        check("iterations", self.iterations as f32, self.iterations >= 1, "at least one iteration")?;
        check("max_raise_m", self.max_raise_m, self.max_raise_m > 0.0, "a height > 0 m")?;
        let doubt = self.pressed_doubt_m;
        check("pressed_doubt_m", doubt, (0.0..=0.1).contains(&doubt), "0 <= pressed doubt <= 0.1 m")?;
        check("push_checks", self.push_checks as f32, self.push_checks <= 8, "at most 8 checks")
    }
}

/// What one [`Penetration::run`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PenetrationStats {
    /// Coarse triangles with a touching corner.
    pub triangles_touching: usize,
    /// Coarse triangles in all.
    pub triangles: usize,
    /// Detail vertices whose body distance was probed.
    pub vertices_tested: usize,
    /// Detail vertices in all.
    pub vertices: usize,
    /// Detail vertices that needed raising.
    pub vertices_raised: usize,
    /// Largest height given (m).
    pub max_floor_m: f32,
    /// Raised vertices still inside (by more than a millimetre) at the height cap.
    pub unresolved: usize,
    /// Vertices not probed because last frame's distance, less the motion since,
    /// proved them out of reach.
    pub skipped_by_bound: usize,
    /// Touching triangles whose corners the probe seeds on different body parts
    /// ([`PenetrationParams::probe_corners_across_parts`]).
    pub triangles_across_parts: usize,
    /// Probes from the other corners' seeds on those triangles.
    pub corner_probes: usize,
}

/// A detail vertex that its final height (wrinkles included) left inside the body, and
/// how [`Penetration::clear`] takes it out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    /// The detail vertex.
    pub vertex: u32,
    /// Its height after clearing (m): lowered towards its floor where that clears it.
    pub height_m: f32,
    /// Added to `P_smoothed + h n_i` where no height along `n_i` clears it (m): along
    /// the body's outward normal, onto the surface plus the margin.
    pub offset: Vec3,
}

/// What one [`Penetration::clear`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ClearanceStats {
    /// Detail vertices whose final position was probed (the rest were proved clear by
    /// their base distance, or are on coarse triangles that do not touch).
    pub probed: usize,
    /// Vertices whose height was lowered.
    pub lowered: usize,
    /// Vertices pushed out along the body normal.
    pub pushed: usize,
    /// Largest push (m).
    pub max_push_m: f32,
    /// Pushes about to be made that [`BodyProbe::second_opinion`] answered nearer (and
    /// so decided, pushed or not).
    pub second_opinions: usize,
    /// Probes of wrinkles over 4 mm high, found outside by every walk, that
    /// [`BodyProbe::second_opinion`] answered nearer (inside another body part, or
    /// nearer outside).
    pub second_opinions_outside: usize,
    /// Vertices not probed because their final point's distance at the last check,
    /// less the motion since, still clears them ([`PenetrationParams::final_bounds`]).
    pub skipped_by_bound: usize,
    /// Pushed vertices found still inside where the push put them, and pushed again
    /// ([`PenetrationParams::push_checks`]).
    pub pushed_again: usize,
}

/// Per-detail-vertex height floors that clear the body, with the state carried across
/// frames (probe hints).
#[derive(Clone, Debug)]
pub struct Penetration {
    floor: Vec<f32>,
    /// The raise did not clear the vertex (its `n_i` grazes or faces the body).
    stuck: Vec<bool>,
    /// The coarse vertices' distances of this run (m).
    coarse_distance: Vec<f32>,
    clearances: Vec<Clearance>,
    hints: Vec<ProbeHint>,
    tested: Vec<f32>,
    touch: Vec<bool>,
    /// A lower bound on each vertex's base distance to the body.
    base_bound: DistanceBounds,
    /// A lower bound on the distance of each vertex's final point (its wrinkle, as the
    /// last [`Penetration::clear`] left it) to the body.
    final_bound: DistanceBounds,
    /// The body travel summed over all runs (m).
    travel_total: f64,
    /// Runs so far ([`Penetration::run`] calls).
    runs: u64,
    /// Per coarse triangle, whether the last run found its corners seeded on different
    /// body parts ([`PenetrationParams::probe_corners_across_parts`]).
    across: Vec<bool>,
}

impl Penetration {
    /// State for `tess`.
    pub fn new(tess: &Tessellation) -> Penetration {
        let g = tess.local_ij().len();
        Penetration {
            floor: vec![0.0; tess.n_detail()],
            stuck: vec![false; tess.n_detail()],
            coarse_distance: vec![f32::NEG_INFINITY; tess.n_coarse()],
            clearances: Vec::new(),
            hints: vec![ProbeHint::NONE; tess.n_detail()],
            tested: vec![f32::NAN; tess.n_detail()],
            touch: vec![false; g],
            base_bound: DistanceBounds::new(tess.n_detail()),
            final_bound: DistanceBounds::new(tess.n_detail()),
            travel_total: 0.0,
            runs: 0,
            across: vec![false; tess.triangles().len()],
        }
    }

    /// The height floor per detail vertex from the last run (m, ≥ 0).
    pub fn floor(&self) -> &[f32] {
        &self.floor
    }

    /// Computes the floors for this frame. `coarse_distance` is each coarse vertex's
    /// distance to the body (m, negative inside; from the coarse stage's proximity).
    /// Coarse vertices are probed only when that distance is under the margin: the
    /// coarse stage keeps them out, but not always (skinning folds armpits and crotch).
    pub fn run(
        &mut self,
        tess: &Tessellation,
        surface: &PnSurface,
        coarse_distance: &[f32],
        probe: &mut dyn BodyProbe,
        params: &PenetrationParams,
    ) -> Result<PenetrationStats, RefineError> {
        let _span = tracing::trace_span!("detail_penetration").entered();
        RefineError::check_len("coarse distances", coarse_distance.len(), tess.n_coarse())?;
        RefineError::check_len("PN surface", surface.positions.len(), tess.n_detail())?;
        self.floor.fill(0.0);
        self.stuck.fill(false);
        self.coarse_distance.copy_from_slice(coarse_distance);
        self.tested.fill(f32::NAN);
        let n = tess.segments();
        let mut stats =
            PenetrationStats { triangles: tess.triangles().len(), vertices: tess.n_detail(), ..Default::default() };
        let strides = tess.strides();
        self.travel_total += f64::from(probe.body_travel_m());
        self.runs += 1;
        for (t, tri) in tess.triangles().iter().enumerate() {
            // Every patch's, for the final check too (`Penetration::clear`).
            let seeds = tri.map(|c| probe.seed(c));
            let across = params.probe_corners_across_parts && across_parts(probe, seeds);
            self.across[t] = across;
            let corners = tri.map(|i| surface.positions[i as usize]);
            let longest = (0..3).map(|k| (corners[k] - corners[(k + 1) % 3]).norm()).fold(0.0f32, f32::max);
            let reach = |s: u32| params.touch_m + params.cell_slack * longest * s as f32 / n as f32;
            let corner_touch = tri.map(|i| coarse_distance[i as usize] < reach(n));
            if !corner_touch.iter().any(|&b| b) {
                continue;
            }
            stats.triangles_touching += 1;
            stats.triangles_across_parts += usize::from(across);
            let grid = tess.triangle_grid(t);
            self.touch.fill(false);
            for (k, &(i, j)) in [(0, 0), (n, 0), (0, n)].iter().enumerate() {
                self.touch[local_index(n, i, j)] = corner_touch[k];
                // A coarse particle the coarse stage left inside (or within the margin)
                // is raised like any detail vertex.
                let v = tri[k] as usize;
                if coarse_distance[v] < params.margin_m && self.tested[v].is_nan() {
                    self.test_vertex(surface, v, [seeds[k], NO_SEED, NO_SEED], probe, params, &mut stats);
                }
            }
            for w in strides.windows(2) {
                let (coarse, s) = (w[0], w[1]);
                for (l, &[i, j]) in tess.local_ij().iter().enumerate() {
                    if tess.local_stride(l) != s {
                        continue;
                    }
                    let (i, j) = (u32::from(i), u32::from(j));
                    let (ci, cj) = (i / coarse * coarse, j / coarse * coarse);
                    let near = [(ci, cj), (ci + coarse, cj), (ci, cj + coarse), (ci + coarse, cj + coarse)]
                        .into_iter()
                        .filter(|&(a, b)| a + b <= n)
                        .any(|(a, b)| self.touch[local_index(n, a, b)]);
                    if !near {
                        continue;
                    }
                    let d = grid[l] as usize;
                    // Last frame's distance, less how far the point and the body can
                    // have moved since, is still a lower bound: skip the probe if that
                    // is beyond reach.
                    if self.tested[d].is_nan() {
                        let p = surface.positions[d];
                        let (needed, now) = (reach(s).max(params.margin_m), self.clock());
                        let lower = self.base_bound.lower(d, p, now, needed, probe);
                        if lower.0 > needed {
                            self.tested[d] = lower.0;
                            self.base_bound.carry(d, lower, p, now);
                            stats.skipped_by_bound += 1;
                        }
                    }
                    let dist = if self.tested[d].is_nan() {
                        // This frame's seed: the patch corner nearest in the grid.
                        let corner = if i + j < n / 2 {
                            0
                        } else if i >= j {
                            1
                        } else {
                            2
                        };
                        let starts = if across {
                            [seeds[corner], seeds[(corner + 1) % 3], seeds[(corner + 2) % 3]]
                        } else {
                            [seeds[corner], NO_SEED, NO_SEED]
                        };
                        self.test_vertex(surface, d, starts, probe, params, &mut stats)
                    } else {
                        self.tested[d]
                    };
                    self.touch[l] = dist < reach(s);
                }
            }
        }
        Ok(stats)
    }
}

impl Penetration {
    /// The body travel summed so far and the runs so far: when a distance bound is set
    /// or read.
    fn clock(&self) -> (f64, u64) {
        (self.travel_total, self.runs)
    }

    /// Each detail vertex's base-point distance to the body from the last run (m,
    /// negative inside): probed, or a lower bound carried from an earlier frame; NaN
    /// where the vertex was not looked at (its coarse triangle does not touch).
    pub fn base_distances(&self) -> &[f32] {
        &self.tested
    }

    /// The clearances of the last [`Penetration::clear`].
    pub fn clearances(&self) -> &[Clearance] {
        &self.clearances
    }

    /// Checks the final surface `P_smoothed + h n_i` (heights after the wrinkle step)
    /// where [`Penetration::run`] probed this frame, and takes out what is inside:
    /// first by lowering `h` back towards the floor (eq. 3's penetration term may be
    /// negative: a wrinkle may not rise into the body), then, where no height along
    /// `n_i` clears it, by an offset along the body normal. Call after the wrinkle step;
    /// the result is in [`Penetration::clearances`].
    ///
    /// A vertex whose base distance `D` (probed this frame, or last frame's less the
    /// motion since; where the hierarchy did not reach it, the bound its patch's coarse
    /// corners give) exceeds `h + margin` is clear without a probe: the ball of
    /// radius `D` around its base point holds no body. A probe's `D` can be too long (a
    /// walk ends at a local minimum), so heights over 4 mm need 1 cm more, and there a
    /// probe that finds the point outside is repeated from each corner of its patch,
    /// then asked for [`BodyProbe::second_opinion`] (unless
    /// [`PenetrationParams::second_opinion_on_tall_wrinkles`] is off). On a patch the last
    /// run found across two body parts the corners are tried at any height
    /// ([`PenetrationParams::probe_corners_across_parts`]). A vertex whose final point
    /// an earlier check found outside, and which cannot have come within the margin
    /// since, is not probed again ([`PenetrationParams::final_bounds`]). The rest are
    /// probed.
    ///
    /// The second opinion there is for a wrinkle that rises towards another body part
    /// than its patch rests on: on the pants in CMU 02_01 a wrinkle 9 mm high on a leg
    /// rose across a 1 cm gap and ended 2.8 mm inside the body part facing it, every
    /// walk (all begun on the part it rests on) finding it 3.8 mm outside.
    ///
    /// Measured on the blouse in the walk (CMU 02_01, `crates/nuno/tests/surface_real.rs`):
    /// most detail vertices found inside after the wrinkle step had a base point outside
    /// and an `n_i` facing the body nearest to them (a fold turned towards it); the
    /// wrinkle height carried them in.
    pub fn clear(
        &mut self,
        tess: &Tessellation,
        surface: &PnSurface,
        heights: &[f32],
        probe: &mut dyn BodyProbe,
        params: &PenetrationParams,
    ) -> Result<ClearanceStats, RefineError> {
        let _span = tracing::trace_span!("detail_clearance").entered();
        RefineError::check_len("PN surface", surface.positions.len(), tess.n_detail())?;
        RefineError::check_len("heights", heights.len(), tess.n_detail())?;
        self.clearances.clear();
        let mut stats = ClearanceStats::default();
        let margin = params.margin_m;
        for d in 0..tess.n_detail() {
            let base_distance = self.tested[d];
            let (floor, mut h) = (self.floor[d], heights[d]);
            // Clear by the ball around the base (its distance probed, or bounded by its
            // patch's corners), or already cleared by its raise.
            // A probed distance may be too long (see PROBE_SLACK_M); below SLACK_FROM_M
            // of height that costs less than the bound allows.
            let slack = if h > SLACK_FROM_M { PROBE_SLACK_M } else { 0.0 };
            let clear = if base_distance.is_nan() {
                h <= 0.0 || self.corner_bound(tess, surface, d) - margin >= h
            } else {
                base_distance - margin - slack >= h || (h <= floor && !self.stuck[d])
            };
            if clear {
                self.final_bound.forget(d);
                continue;
            }
            let (p, n) = (surface.positions[d], surface.normals[d]);
            let owner = tess.owner(d).0 as usize;
            let patch = tess.triangles().get(owner).copied();
            let across = self.across.get(owner).copied().unwrap_or(false);
            // The final point's distance from the last check, less the motion since.
            if params.final_bounds {
                // A checked distance needs no slack.
                let slack = if self.final_bound.trust[d].checked { 0.0 } else { slack };
                let now = self.clock();
                let lower = self.final_bound.lower(d, p + h * n, now, margin + slack, probe);
                if lower.0 - slack >= margin {
                    self.final_bound.carry(d, lower, p + h * n, now);
                    stats.skipped_by_bound += 1;
                    continue;
                }
            }
            if self.hints[d] == ProbeHint::NONE {
                // A coarse vertex seeds itself; a finer one from its patch's first corner.
                let corner = match patch {
                    Some(tri) if d >= tess.n_coarse() => tri[0],
                    _ => d as u32,
                };
                self.hints[d] = ProbeHint::at(probe.seed(corner));
            }
            let mut hint = self.hints[d];
            // From its hint; where that finds a wrinkle over SLACK_FROM_M outside, also
            // from each corner of its patch, keeping the nearest answer: a single walk's
            // local minimum is what let these wrinkles through the ball test.
            // On a patch across two body parts, at any height
            // ([`PenetrationParams::probe_corners_across_parts`]).
            let corners = if h > SLACK_FROM_M || across { patch } else { None };
            let mut second_opinions = 0;
            let mut probe_at = |q: Vec3, hint: &mut ProbeHint| {
                let mut best = probe.probe(q, hint, hint.vertex);
                if best.signed_distance < margin {
                    return best;
                }
                let mut tried = [hint.vertex; 3];
                for (k, &c) in corners.iter().flatten().enumerate() {
                    let seed = probe.seed(c);
                    if tried[..k].contains(&seed) || seed == hint.vertex {
                        continue;
                    }
                    tried[k] = seed;
                    // From the seed alone (the hint's walk is done); a walk that ends
                    // where the hint's did may reuse its triangle.
                    let mut h2 = ProbeHint { vertex: seed, triangle: hint.triangle };
                    let a = probe.probe(q, &mut h2, seed);
                    if a.signed_distance.abs() < best.signed_distance.abs() {
                        (best, *hint) = (a, h2);
                    }
                }
                // Every walk above began on the patch's own body part.
                if corners.is_some()
                    && params.second_opinion_on_tall_wrinkles
                    && let Some(other) = probe.second_opinion(q)
                    && other.signed_distance.abs() < best.signed_distance.abs()
                {
                    second_opinions += 1;
                    best = other;
                }
                where_pressed(probe, q, *hint, best, params)
            };
            stats.probed += 1;
            let mut ans = probe_at(p + h * n, &mut hint);
            let h0 = h;
            for _ in 0..params.iterations {
                if ans.signed_distance >= margin || h <= floor {
                    break;
                }
                // Lowering gains −n·normal per metre.
                let gain = -n.dot(&ans.normal);
                if gain < MIN_GAIN {
                    break;
                }
                h = (h - (margin - ans.signed_distance) / gain.max(0.25) - 1e-5).max(floor);
                ans = probe_at(p + h * n, &mut hint);
            }
            stats.second_opinions_outside += second_opinions;
            let decided;
            (ans, decided) = before_push(probe, p + h * n, ans, margin);
            stats.second_opinions += usize::from(decided);
            let mut offset =
                if ans.signed_distance < margin { (margin - ans.signed_distance) * ans.normal } else { Vec3::zeros() };
            for _ in 0..params.push_checks {
                if offset == Vec3::zeros() {
                    break;
                }
                // Where the push put it (a push lands at the margin, to rounding).
                let q = p + h * n + offset;
                let start = hint.vertex;
                let again = probe.probe(q, &mut hint, start);
                let (again, _) = before_push(probe, q, again, margin - PUSHED_TO_MARGIN_M);
                if again.signed_distance >= margin - PUSHED_TO_MARGIN_M {
                    break;
                }
                stats.pushed_again += 1;
                offset += (margin - again.signed_distance) * again.normal;
            }
            self.hints[d] = hint;
            if offset == Vec3::zeros() {
                let seed = patch.map(|tri| probe.seed(tri[0]));
                let mut trust = Trust::found(probe, hint.vertex, seed, across);
                trust.checked = trust.own_part && corners.is_some() && params.second_opinion_on_tall_wrinkles;
                let now = self.clock();
                self.final_bound.set(d, ans.signed_distance, p + h * n, now, trust);
            } else {
                self.final_bound.forget(d);
            }
            if h == h0 && offset == Vec3::zeros() {
                continue;
            }
            stats.lowered += usize::from(h < h0);
            if offset != Vec3::zeros() {
                stats.pushed += 1;
                stats.max_push_m = stats.max_push_m.max(offset.norm());
            }
            self.clearances.push(Clearance { vertex: d as u32, height_m: h, offset });
        }
        Ok(stats)
    }

    /// A lower bound on detail vertex `d`'s base distance from its patch's corners
    /// (the PN patch passes through them): `max_k (D_k − |P_d − P_k|)`.
    fn corner_bound(&self, tess: &Tessellation, surface: &PnSurface, d: usize) -> f32 {
        let (t, _) = tess.owner(d);
        let Some(tri) = tess.triangles().get(t as usize) else { return f32::NEG_INFINITY };
        tri.iter()
            .map(|&k| self.coarse_distance[k as usize] - (surface.positions[d] - surface.positions[k as usize]).norm())
            .fold(f32::NEG_INFINITY, f32::max)
    }

    /// Probes detail vertex `d` (from its carried hint and this frame's seeds: the first
    /// with the hint, the others, [`NO_SEED`] for none, alone, the nearest answer kept),
    /// records its floor and base distance, counts it; returns the base distance.
    fn test_vertex(
        &mut self,
        surface: &PnSurface,
        d: usize,
        seeds: [u32; 3],
        probe: &mut dyn BodyProbe,
        params: &PenetrationParams,
        stats: &mut PenetrationStats,
    ) -> f32 {
        if self.hints[d] == ProbeHint::NONE {
            self.hints[d] = ProbeHint::at(seeds[0]);
        }
        let (dist, h, ok) = raise(surface, d, probe, &mut self.hints[d], seeds, params, &mut stats.corner_probes);
        stats.vertices_tested += 1;
        stats.unresolved += usize::from(!ok);
        self.stuck[d] = !ok;
        if h > 0.0 {
            stats.vertices_raised += 1;
            stats.max_floor_m = stats.max_floor_m.max(h);
        }
        self.floor[d] = h;
        self.tested[d] = dist;
        // Probed from one seed: the patch is not across two parts.
        let across = seeds[1] != NO_SEED || seeds[2] != NO_SEED;
        let trust = Trust::found(probe, self.hints[d].vertex, Some(seeds[0]), across);
        self.base_bound.set(d, dist, surface.positions[d], self.clock(), trust);
        dist
    }
}

/// Distance at the base point and the height along `n_i` that clears the body (or, where
/// no height along it does, the height that came closest), and whether it clears.
///
/// Where `n_i` faces into the body (a fold turned towards it) a raise only goes deeper;
/// no height is given then, and [`Penetration::clear`] pushes the vertex out instead.
fn raise(
    surface: &PnSurface,
    d: usize,
    probe: &mut dyn BodyProbe,
    hint: &mut ProbeHint,
    seeds: [u32; 3],
    params: &PenetrationParams,
    corner_probes: &mut usize,
) -> (f32, f32, bool) {
    let (p, n) = (surface.positions[d], surface.normals[d]);
    let fresh = seeds[0];
    let mut first = probe.probe(p, hint, fresh);
    // The other corners' seeds (a patch across two body parts), alone, one per part
    // other than the answer's; the hint follows the nearest answer, so the raises below
    // start there.
    let mut tried = [hint.vertex, NO_SEED];
    for &seed in &seeds[1..] {
        if seed == NO_SEED || tried.iter().any(|&t| t != NO_SEED && (t == seed || probe.one_part(t, seed))) {
            continue;
        }
        tried[1] = seed;
        *corner_probes += 1;
        let mut other = ProbeHint::at(seed);
        let a = probe.probe(p, &mut other, seed);
        if a.signed_distance.abs() < first.signed_distance.abs() {
            (first, *hint) = (a, other);
        }
    }
    first = where_pressed(probe, p, *hint, first, params);
    let (mut best_h, mut best) = (0.0f32, first.signed_distance);
    let mut ans = first;
    let mut h = 0.0f32;
    for _ in 0..params.iterations {
        if ans.signed_distance >= params.margin_m {
            break;
        }
        // Moving along n gains n·normal per metre of height; a grazing direction is
        // capped so one raise stays bounded, a facing one is not raised at all.
        let gain = n.dot(&ans.normal);
        if gain < MIN_GAIN {
            break;
        }
        h = (h + (params.margin_m - ans.signed_distance) / gain.max(0.25) + 1e-5).min(params.max_raise_m);
        ans = probe.probe(p + h * n, hint, fresh);
        ans = where_pressed(probe, p + h * n, *hint, ans, params);
        if ans.signed_distance > best {
            (best_h, best) = (h, ans.signed_distance);
        } else {
            // Deeper than before: this normal leads further in (a second body part).
            break;
        }
        if h >= params.max_raise_m {
            break;
        }
    }
    (first.signed_distance, best_h, best > -1e-3)
}

/// `ans` (a probe's answer for `p`), or, where it is nearer than `within` and about to
/// push `p` out, [`BodyProbe::second_opinion`]'s answer where that is nearer; and
/// whether the second opinion decided.
fn before_push(probe: &mut dyn BodyProbe, p: Vec3, ans: ProbeAnswer, within: f32) -> (ProbeAnswer, bool) {
    if ans.signed_distance < within
        && let Some(other) = probe.second_opinion(p)
        && other.signed_distance.abs() < ans.signed_distance.abs()
    {
        return (other, true);
    }
    (ans, false)
}

/// How far short of the margin a pushed point may read and count as pushed out (m):
/// rounding, and a probe's answer a tenth of a millimetre off on a curved body.
const PUSHED_TO_MARGIN_M: f32 = 1e-4;

/// `ans` (a probe's answer for `p`, which left `hint`), or the second opinion where
/// the probe finds that answer doubtful and the second is nearer
/// ([`PenetrationParams::pressed_doubt_m`]).
fn where_pressed(
    probe: &mut dyn BodyProbe,
    p: Vec3,
    hint: ProbeHint,
    ans: ProbeAnswer,
    params: &PenetrationParams,
) -> ProbeAnswer {
    if !(ans.signed_distance >= params.margin_m && ans.signed_distance < params.pressed_doubt_m) {
        return ans;
    }
    match probe.second_opinion_where_pressed(p, hint) {
        Some(other) if other.signed_distance.abs() < ans.signed_distance.abs() => other,
        _ => ans,
    }
}

/// Per detail vertex, a distance to the body probed at some point, where that point
/// was, the body travel summed up to then and the run it was set in: the distance less
/// how far the point and the body have moved since bounds the distance now from below
/// (the distance to a body is 1-Lipschitz in the point, and no body point moved
/// farther than the travel). One run on, the probe's bound for a body that moved part
/// by part ([`BodyProbe::moved_distance_bound`]) is used where it is the larger.
#[derive(Clone, Debug)]
struct DistanceBounds {
    distance: Vec<f32>,
    at: Vec<Vec3>,
    travel: Vec<f64>,
    run: Vec<u64>,
    trust: Vec<Trust>,
}

/// How far a distance of [`DistanceBounds`] is trusted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Trust {
    /// The probe found it on the body part the vertex's patch rests on, on a patch
    /// not across two parts: only then may the probe's bound for a body moving part by
    /// part carry it ([`BodyProbe::moved_distance_bound`]). The bound keeps the side
    /// of a point only on a skin that does not fold through itself, and where two
    /// parts meet skinning folds it (the armpit): there a wrinkle read 18.7 mm outside
    /// that the oracle found 18.7 mm inside, and it was 22 mm deep the next frame,
    /// skipped. (That patch was across two parts; the rule for an answer on another
    /// part is a precaution, and changed neither the depth nor the cost measurably.)
    own_part: bool,
    /// It is a checked one: the nearest of the walks from the patch's corners and
    /// [`BodyProbe::second_opinion`], not a single walk's, which can end at a local
    /// minimum too far ([`PROBE_SLACK_M`]).
    checked: bool,
}

impl Trust {
    /// The trust in a distance a probe found ending at body vertex `found`, for a
    /// vertex whose patch is seeded at `seed` (`None`: no patch) and lies across two
    /// body parts or not; not yet checked.
    fn found(probe: &dyn BodyProbe, found: u32, seed: Option<u32>, across: bool) -> Trust {
        Trust { own_part: !across && seed.is_none_or(|s| probe.one_part(found, s)), checked: false }
    }
}

impl DistanceBounds {
    /// No bound for any of `n` vertices.
    fn new(n: usize) -> DistanceBounds {
        DistanceBounds {
            distance: vec![f32::NEG_INFINITY; n],
            at: vec![Vec3::zeros(); n],
            travel: vec![0.0; n],
            run: vec![0; n],
            trust: vec![Trust::default(); n],
        }
    }

    /// Vertex `d`'s bound for a point now at `p`, with `travel_total` travelled, in run
    /// `run`, and whether the probe's bound for a body moving part by part gave it
    /// (then it is set again for the next run, see [`DistanceBounds::carry`]). The
    /// probe is asked only where the vertex's distance exceeds `needed` (m), the
    /// bound that would skip a probe: a point does not get farther from a body moving
    /// with it.
    fn lower(
        &self,
        d: usize,
        p: Vec3,
        (travel_total, run): (f64, u64),
        needed: f32,
        probe: &dyn BodyProbe,
    ) -> (f32, bool) {
        let body = (travel_total - self.travel[d]) as f32;
        let moved = (p - self.at[d]).norm() + body;
        let by_travel = self.distance[d] - moved;
        if self.trust[d].own_part && self.run[d] + 1 == run && self.distance[d] > needed && !(by_travel >= needed) {
            // (The travel bound is NaN after an unknown, infinite travel.)
            let by_parts = probe.moved_distance_bound(self.at[d], p, self.distance[d]);
            if !(by_parts <= by_travel) {
                return (by_parts, true);
            }
        }
        (by_travel, false)
    }

    /// After a bound of [`DistanceBounds::lower`] skipped a probe: where the probe's
    /// bound gave it, that bound becomes the vertex's distance (a lower bound now, as
    /// good as a probed one for the bounds of the next run); the travel bound keeps
    /// its distance, the travel adding up.
    fn carry(&mut self, d: usize, (lower, by_parts): (f32, bool), p: Vec3, now: (f64, u64)) {
        if by_parts {
            self.set(d, lower, p, now, self.trust[d]);
        }
    }

    fn set(&mut self, d: usize, distance: f32, p: Vec3, (travel_total, run): (f64, u64), trust: Trust) {
        (self.distance[d], self.at[d], self.travel[d], self.run[d]) = (distance, p, travel_total, run);
        self.trust[d] = trust;
    }

    fn forget(&mut self, d: usize) {
        self.distance[d] = f32::NEG_INFINITY;
    }
}

/// Whether a coarse triangle's corner `seeds` ([`BodyProbe::seed`]) lie on different
/// body parts ([`BodyProbe::one_part`]).
fn across_parts(probe: &dyn BodyProbe, seeds: [u32; 3]) -> bool {
    !(probe.one_part(seeds[0], seeds[1]) && probe.one_part(seeds[0], seeds[2]))
}

/// No seed (in [`Penetration::run`]'s per-vertex seed lists).
const NO_SEED: u32 = u32::MAX;

/// How much farther than the truth a probe's distance may be (m): a walk ends at a
/// local minimum, so its answer bounds the distance from above, and the ball test of
/// [`Penetration::clear`] needs it from below. Measured on the pants in the walk
/// (CMU 02_01): wrinkles 5–8 mm high stood on base points the probe put 9–18 mm out
/// and the exact oracle 1–4 mm, and ended 2–3.4 mm inside; with 1 cm of slack those
/// are probed and cleared.
const PROBE_SLACK_M: f32 = 0.01;

/// Heights below this (m) are checked without [`PROBE_SLACK_M`] and without the corner
/// seeds: a wrinkle that low standing on a base point the probe misjudged ends at most
/// this deep. 3 mm cleared the pants in the walk to 0.8 mm, 4 mm to 0.9 mm, 5 mm left
/// 2.1 mm; pants and blouse together cost 30.9 / 27.8 / 26.3 ms of detail collision
/// per frame (`nuno simulate`, 02_01).
const SLACK_FROM_M: f32 = 0.004;

/// Below this `n_i · body normal` a move along `n_i` is not worth taking (dimensionless).
const MIN_GAIN: f32 = 0.1;
