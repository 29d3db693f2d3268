//! The try-on pipeline: a body driven by motion, garments simulated on it.

use std::sync::Arc;

use nalgebra::UnitQuaternion;
use nuno_body::motion::{Clip, Playback};
use nuno_body::retarget::{RetargetOptions, Retargeter};
use nuno_body::{Body, BodyError, BodyPoser, Pose};
use nuno_coarse::{Cloth, ClothModel, CoarseError, Contact, Material, SimParams, State, StepHook, StepReport};
use nuno_mesh::cage::{Cage, CageParams, build_cage};
use nuno_mesh::{MeshError, PolyMesh, Topology, Vec3};
use nuno_proximity::{
    Anchor, BodyMotion, BodySurface, BodyView, CacheParams, FollowPolicy, NearestCache, Oracle, OracleAnswer,
    ProximityError, VertexGrid,
};

use crate::attach::Attachments;
use crate::{BodyContext, FrameStats, GarmentSurface, Stage, SurfaceParams, SurfaceReport, timed};

/// Errors of building or stepping a scene.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The body or its motion.
    #[error(transparent)]
    Body(#[from] BodyError),
    /// A garment's dynamics.
    #[error("garment {garment}: {source}")]
    Coarse {
        /// Which garment.
        garment: String,
        /// What went wrong.
        #[source]
        source: CoarseError,
    },
    /// A garment mesh.
    #[error("garment {garment}: {source}")]
    Mesh {
        /// Which garment.
        garment: String,
        /// What went wrong.
        #[source]
        source: MeshError,
    },
    /// The body as a collision surface.
    #[error(transparent)]
    Proximity(#[from] ProximityError),
    /// A parameter is out of range.
    #[error("{0}")]
    Parameter(String),
    /// A garment lies away from the body at rest (its nearest particle farther than
    /// [`MAX_REST_GAP_M`]): not fitted to the body's rest pose, or read in the wrong
    /// unit.
    #[error(
        "garment {garment}: its nearest particle is {gap_m:.3} m from the body at rest (at most {max:.1} m); fit it to the body's rest pose, or check the file's unit",
        max = MAX_REST_GAP_M
    )]
    OffBody {
        /// Which garment.
        garment: String,
        /// Its nearest particle's distance to the body at rest (m).
        gap_m: f32,
    },
}

/// The farthest a garment's nearest particle may lie from the body at rest (m). A
/// garment is fitted to the body's rest pose, so some part of it (a waistband, a
/// neckline, shoulders) rests on the body; one that lies wholly 10 cm away or more is
/// a mistake, and used to fall away from the body unattached, with no word of it (a
/// MakeHuman pencil skirt shifted 5 m, which `nuno simulate --units auto` then read as
/// centimetres, 0.18 m from the body: "0 attached", 36 substeps a frame of free fall).
pub const MAX_REST_GAP_M: f32 = 0.1;

/// How a garment is coarsened for simulation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum CageChoice {
    /// [`CageParams::for_area`]: the paper's density (600 vertices per m²).
    #[default]
    Auto,
    /// This many vertices.
    Vertices(usize),
    /// Simulate the garment mesh itself, undecimated.
    Original,
}

/// How far below the top of the highest boundary loop [`Attachment::Auto`] still
/// attaches (m): 6 cm takes a waistband whole and a neckline with its front dip (the
/// shared blouse's neckline spans 0.46–0.52 m), and leaves the front opening and the
/// hem that the same loop runs down to.
const ATTACH_BAND_M: f32 = 0.06;

/// How far from the body (m) a loop may lie on average, and a collar's particle at
/// most, at rest for [`Attachment::Auto`] to attach it: 2.5 cm, a loose neckline or
/// waistband; a hem or a cuff hanging free of the body lies farther.
const ATTACH_MAX_GAP_M: f32 = 0.025;

/// How far a piece's cloth must stand above its highest loop (m) for
/// [`Attachment::Auto`] to read it as a turned-down collar and attach it too: 5 mm.
/// The shared blouse's collar folds 22 mm above its free edge (and the elegant suit's
/// blouse's); no other shared garment has cloth above its highest loop.
///
/// Attached by its free edge alone, the collar carried the bodice through its fold:
/// on the body standing still, the cloth below sagged 3–8 mm onto the collar's short
/// cage edges (11–18 mm, a third of the blouse's spacing), compressing them by up to
/// 25%, and the surface stage raised that into a crumpled rim: after 30 frames 101
/// detail vertices of the blouse's top 6 cm stood 3 mm or more, 22 with the fold
/// attached (5 more particles). In the walk (CMU 02_01, seven runs): the deepest
/// particle 3.4 / 4.0 / 26.1 → 2.9 / 3.7 / 3.9 mm, the peak strain 39.6 / 41.8 /
/// 89.7 → 39.4 / 44.2 / 47.7% (min / median / max). Attaching the collar down to as
/// far below its edge as its fold stands above it (19 more particles) crumpled it less
/// (17 vertices) but pulled an attached particle 5.05 mm off its anchor in the walk,
/// past the acceptance bound.
const COLLAR_MIN_RISE_M: f32 = 0.005;

/// What a garment does when a coarse step blows up beyond recovery: even the
/// smallest substep blow-up recovery may take failed
/// ([`nuno_coarse::CoarseError::Unrecoverable`]).
///
/// Measured by `cargo xtask survey` (every shared garment on every shared clip): a
/// garment shredded by a move it cannot follow (the tights in the CMU 05_06 cartwheel,
/// their springs past 1,700%, particles dragged onto the arms) ends that way in a few
/// runs, and the whole scene stopped with it, body and other garments included.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BlowUpFallback {
    /// Put the garment back on the body in its rest shape, each particle where its
    /// rest anchor ([`Garment::rest_anchors`]) places it on the body at the frame's
    /// start and moving with it, strain-limited, and step the frame again from there
    /// (default; should that fail too, the garment is placed at the frame's end and
    /// collided once): a pop of one frame, counted in [`FrameStats::restarts`] and
    /// warned of, instead of the end of the run.
    #[default]
    Restart,
    /// End the frame with the error ([`SceneError::Coarse`]), as before this existed.
    Error,
}

/// The rest shape a garment's cloth starts from and keeps its lengths from.
///
/// Garments are often modelled a few millimetres inside the body (the shared MakeHuman
/// T-shirt has 65 of its 271 cage particles inside, down to 6.8 mm, at the armpits and
/// shoulders; the pants 46, 4.4 mm). The collision pushes them out on the first frame,
/// and the springs there start stretched: the T-shirt's armpits tore (a spring past
/// 50%) on 56–62 frames of CMU 02_01 in each of three runs, none fitted out of the
/// body; the casual suits 35–69 → 0–1 (docs/pipeline.md, Rest fit).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RestFit {
    /// [`RestFit::OutOfBody`] for a garment modelled deeper inside the body than
    /// [`AUTO_FIT_DEPTH_M`] somewhere, else [`RestFit::AsModelled`] (the default).
    /// Measured over every shared clip (`cargo xtask survey`, docs/pipeline/survey.md,
    /// frames with a tear summed over 8 clips, as modelled → fitted): the three shared
    /// garments modelled 6.8 mm deep gain (the T-shirt 803 → 114, the casual suits
    /// 1,268 → 597 and 1,161 → 479), those modelled 4.4–4.8 mm deep do not, or not
    /// all (the blouse 85 → 28, the elegant suit 195 → 379, the pants 538 → 545), and
    /// fitting moves the acceptance runs' tails both ways (docs/pipeline.md).
    #[default]
    Auto,
    /// As modelled: inside particles are pushed out by the collision on the first
    /// frame.
    AsModelled,
    /// Each particle inside the body parts the garment collides with at rest is first
    /// placed the collision margin outside, along the way out of its closest body
    /// point; rest lengths, anchors and the surface's rest come from that shape. The
    /// whole collision region counts, forearms included, even for particles that
    /// pass them ([`ForearmContact::Sleeves`]): which particles pass is read from the
    /// fitted shape.
    OutOfBody,
}

/// How deep inside the body a garment must be modelled somewhere (m) for
/// [`RestFit::Auto`] to fit it out: between the shared garments that gain from the
/// fit (6.8 mm deep) and those that do not (4.4–4.8 mm), above the collision margin
/// (4 mm) that the first frame's push adds to a particle's depth.
pub const AUTO_FIT_DEPTH_M: f32 = 0.005;

impl RestFit {
    /// The fit for a garment whose deepest particle at rest is `deepest_m` inside the
    /// body: [`RestFit::Auto`] decided, the others as they are.
    pub fn resolve(self, deepest_m: f32) -> RestFit {
        match self {
            RestFit::Auto if deepest_m > AUTO_FIT_DEPTH_M => RestFit::OutOfBody,
            RestFit::Auto => RestFit::AsModelled,
            fit => fit,
        }
    }
}

/// The points of `x` that `oracle` finds inside the body, with its answers (a point
/// exactly on the surface is not inside; deeper ones have a direction out).
fn inside_at_rest(x: &[Vec3], oracle: &Oracle) -> Vec<(usize, OracleAnswer)> {
    x.iter().enumerate().map(|(i, &p)| (i, oracle.query(p))).filter(|(_, a)| a.inside && a.distance > 1e-6).collect()
}

/// Places each point of `x` found inside (`inside_at_rest`) `margin` outside, straight
/// out from its closest body point.
fn fit_out_of_body(x: &mut [Vec3], inside: &[(usize, OracleAnswer)], margin: f32) {
    for (i, a) in inside {
        x[*i] = a.closest + (a.closest - x[*i]) * (margin / a.distance);
    }
}

/// Which particles hang on the body (follow their body point exactly).
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Attachment {
    /// In each piece of the cage (connected component), the top band (6 cm) of its
    /// highest boundary loop, if the loop lies on the body at rest (mean distance under
    /// 2.5 cm): the waistband of a skirt or pants, a blouse's neck; a suit's top at
    /// its neck and its trousers or skirt at their waist. Where the piece's cloth
    /// stands above that loop (a turned-down collar: the loop runs along its free
    /// edge, its fold lies higher), that cloth too, where it lies within 2.5 cm of the
    /// body.
    #[default]
    Auto,
    /// None: the garment rests on the body by collision and friction alone.
    None,
    /// These garment (not cage) vertices, or the cage vertices nearest to them.
    Vertices(Vec<u32>),
}

/// Which openings of a garment are closed in simulation (buttoned, zipped).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Closures {
    /// Openings whose two edges lie within [`CLOSURE_GAP_M`] of each other at rest
    /// along at least [`CLOSURE_MIN_SPAN_M`] (a buttoned front): tied pair by pair
    /// ([`Topology::closure_pairs`], [`nuno_coarse::ClothModel::tie`]), and each end
    /// of a pair braced to the cloth behind the other end ([`closure_braces`]) so
    /// that the two edges keep the side they lie on. Shorter ones stay open (the
    /// pencil skirt's back vent, 4 cm, which a stride opens).
    #[default]
    Auto,
    /// No opening is closed.
    None,
}

/// The widest gap between the two edges of an opening that [`Closures::Auto`] closes
/// (m): the shared blouse's placket edges lie 6–12 mm apart, on the garment and on its
/// decimated cage; the pencil skirt's vent opens from 7 mm to 24 mm over 13 cm, so
/// with a wider bound its first 13 cm would read as a closure.
pub const CLOSURE_GAP_M: f32 = 0.015;

/// The shortest opening [`Closures::Auto`] closes (m), measured between the paired
/// vertices farthest apart: the blouse's placket runs 36 cm, the pencil skirt's vent 4.
pub const CLOSURE_MIN_SPAN_M: f32 = 0.10;

/// How far apart two closure pairs may lie and still belong to one opening (m): two
/// edges of a default cage (about 5 cm each; the blouse's pairs lie 4–8 cm apart).
const CLOSURE_CHAIN_M: f32 = 0.10;

/// Which parts of the body a garment collides with.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum CollisionRegion {
    /// The joints nearest the garment at rest, with their parents and children: a
    /// skirt collides with hips and legs but not with the hands that swing against
    /// them. (When a retargeted hand sinks into a hip, a skirt particle between them
    /// cannot be outside both; measured on 02_01, where hands brush the hips.)
    #[default]
    Auto,
    /// The whole body.
    WholeBody,
    /// Body vertices whose strongest joint is one of these.
    Joints(Vec<String>),
}

/// Which of a garment's particles the forearms push.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ForearmContact {
    /// Only particles that lie on an arm at rest (sleeves: their nearest body vertex
    /// weighs most on the upper arm or below). In a walk the forearms swing beside the
    /// hips at the height of a top's hem, and the hem caught on one rode up with it:
    /// the shared blouse's hem rose 12–14 cm on CMU 02_01, every run, and stayed on
    /// the forearm for a second. A long sleeve lies between that forearm and the hem,
    /// and cloth–cloth contact is not modelled; so the forearm passes the hem instead.
    /// The hands still push all cloth (a hand on the belly holds the top against it),
    /// and the surface stage still lifts the visible surface off the forearms.
    #[default]
    Sleeves,
    /// Every particle, as every other body part of the collision region.
    AllCloth,
}

/// One garment to put on the body.
#[derive(Clone, Debug)]
pub struct GarmentSpec {
    /// Display name.
    pub name: String,
    /// The garment at rest on the body's rest pose (metres).
    pub mesh: PolyMesh,
    /// Coarsening.
    pub cage: CageChoice,
    /// Cloth material.
    pub material: Material,
    /// Simulation settings.
    pub sim: SimParams,
    /// Which particles hang on the body.
    pub attachment: Attachment,
    /// Which body parts it collides with.
    pub collision: CollisionRegion,
    /// Which of its particles the forearms of that region push.
    pub forearms: ForearmContact,
    /// Its rest shape: as modelled, fitted out of the body first, or (the default)
    /// fitted where it is modelled deep inside ([`RestFit::Auto`]).
    pub rest_fit: RestFit,
    /// Which openings are closed.
    pub closures: Closures,
    /// The visible surface (PN triangles, detail collision, wrinkles; method.md section
    /// 4). Default on; `None` simulates the coarse cloth only.
    pub surface: Option<SurfaceParams>,
}

impl GarmentSpec {
    /// A garment with default material, settings, coarsening and attachment.
    pub fn new(name: impl Into<String>, mesh: PolyMesh) -> Self {
        GarmentSpec {
            name: name.into(),
            mesh,
            cage: CageChoice::Auto,
            material: Material::default(),
            sim: SimParams::default(),
            attachment: Attachment::Auto,
            collision: CollisionRegion::Auto,
            forearms: ForearmContact::Sleeves,
            rest_fit: RestFit::Auto,
            closures: Closures::Auto,
            surface: Some(SurfaceParams::default()),
        }
    }
}

/// What drives the body.
#[derive(Clone, Debug)]
pub enum MotionSource {
    /// Stand still in the rest pose.
    Rest,
    /// A clip on the body's own skeleton (the embedded demo motion).
    Direct(Clip),
    /// A motion-capture clip, retargeted onto the body.
    Retargeted(Clip, RetargetOptions),
}

/// Scene-wide settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneParams {
    /// Particles are kept at least this far outside the body (m). Default 0.004: a few
    /// millimetres of air, well under the 2 mm-deep acceptance bound once pushed out.
    pub collision_margin_m: f32,
    /// How particles are carried along with the body before each step (M6).
    pub follow: FollowPolicy,
    /// The nearest-vertex cache.
    pub cache: CacheParams,
    /// Seconds over which the body blends from its rest pose (where garments are
    /// fitted) into the clip's first pose; the clip plays from then on. Default 1.0.
    pub blend_in_s: f32,
    /// Where playback starts (s, finite, >= 0), counted from the clip's first frame
    /// of motion ([`Clip::motion_start_s`]: a capture's leading T-pose is not
    /// played). Default 0.
    pub clip_start_s: f64,
    /// Past the clip's end: hold the last frame (default; capture clips do not loop
    /// seamlessly, and a jump back to the start is a teleport) or loop.
    pub playback: Playback,
    /// Step the garments at once once the body is posed: the first on the calling
    /// thread, each other one on a thread of its own (scoped `std` threads, started
    /// every frame). Garments do not touch each other (no cloth–cloth
    /// contact), so the result is the same to the bit as stepping them in turn. The
    /// stage times of [`FrameStats`] are then summed over the threads (CPU time) and
    /// [`FrameStats::wall_s`] is what the frame took. Default false: one thread, and a
    /// frame allocates nothing (starting threads allocates); an application with a job
    /// system of its own keeps it.
    pub parallel_garments: bool,
    /// What a garment does when a coarse step blows up beyond recovery. Default
    /// [`BlowUpFallback::Restart`]: a try-on goes on.
    pub blow_up: BlowUpFallback,
}

impl Default for SceneParams {
    fn default() -> Self {
        SceneParams {
            collision_margin_m: 0.004,
            follow: FollowPolicy::default(),
            cache: CacheParams::default(),
            blend_in_s: 1.0,
            clip_start_s: 0.0,
            playback: Playback::Clamp,
            parallel_garments: false,
            blow_up: BlowUpFallback::default(),
        }
    }
}

/// A simulated garment.
#[derive(Debug)]
pub struct Garment {
    /// Display name.
    pub name: String,
    /// The coarse cage and its mapping to the garment.
    pub cage: Cage,
    /// The cage's topology.
    pub cage_topology: Topology,
    /// The detailed garment at rest.
    pub detail: PolyMesh,
    /// The simulated coarse cloth.
    pub cloth: Cloth,
    /// Attached particles and how they are placed on the body.
    attachments: Attachments,
    /// The body parts it collides with, as a collision surface.
    pub collision_surface: BodySurface,
    /// The cage vertex pairs tied to close its openings ([`Closures`]).
    pub closures: Vec<[u32; 2]>,
    /// The braces that keep each closure's edges on their rest sides
    /// ([`closure_braces`]), tied like the closures.
    pub closure_braces: Vec<[u32; 2]>,
    /// How many cage particles the garment as modelled has inside the body parts it
    /// collides with, and the deepest (m): what [`RestFit::OutOfBody`] fits out.
    pub inside_as_modelled: (usize, f32),
    /// Its rest shape as built: as modelled, or fitted out of the body
    /// ([`RestFit::Auto`] resolved).
    pub rest_fit: RestFit,
    /// Per body vertex, whether it is on a forearm that only some particles collide
    /// with ([`ForearmContact::Sleeves`]); empty where every particle collides with
    /// the whole region.
    forearm_vertex: Vec<bool>,
    /// Per particle, whether it passes the forearms (off the arms at rest); empty as
    /// `forearm_vertex`.
    passes_forearms: Vec<bool>,
    /// The collision region without the forearms, where particles that pass them are
    /// tested when a forearm is their nearest part; `None` as `forearm_vertex`.
    off_forearms: Option<OffForearms>,
    /// Whether the last frame ended with springs overstretched (warned once per tear).
    overstretched: bool,
    /// Joints of those parts.
    pub collision_joints: Vec<String>,
    oracle: Oracle,
    cache: NearestCache,
    anchors: Vec<Anchor>,
    /// Each particle's anchor on the body at rest, as the garment was built: where
    /// [`BlowUpFallback::Restart`] puts it back.
    rest_anchors: Vec<Anchor>,
    /// Distance bound per particle: no closer to the body than this (m).
    distance_bound: Vec<f32>,
    /// Longest edge of the collision region at rest, with 50% for skinning stretch (m).
    longest_edge: f32,
    scratch: Vec<Vec3>,
    /// The visible surface and what its stage reads of the body beyond the cache.
    surface_stage: Option<SurfaceStage>,
    follow_weight: Vec<f32>,
    kinematic: Vec<bool>,
    /// What the surface stage did in the last frame.
    pub surface_report: SurfaceReport,
}

/// A garment's visible surface, with what its stage reads of the body beyond the
/// cache, this frame.
#[derive(Clone, Debug)]
struct SurfaceStage {
    surface: GarmentSurface,
    /// How the collision surface moved this frame, bone by bone: the distance bounds.
    motion: BodyMotion,
    /// A grid of the collision surface's vertices at the frame's end: the probes'
    /// second opinion (the cache's holds the frame's start, and a limb moves
    /// centimetres in between).
    grid: VertexGrid,
}

impl Garment {
    /// Current coarse positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.cloth.state().x
    }

    /// Attached particles and their anchors on the body (where each hangs when the
    /// skin does not stretch the loop past the strain limit; see `crate::attach`).
    pub fn attached(&self) -> &[(u32, Anchor)] {
        &self.attachments.anchored
    }

    /// How many cage particles the rest fit moved out of the body at rest (0 as
    /// modelled).
    pub fn fitted_at_rest(&self) -> usize {
        if self.rest_fit == RestFit::OutOfBody { self.inside_as_modelled.0 } else { 0 }
    }

    /// Each particle's anchor on the body at rest (attached particles: their
    /// attachment's), as the garment was built: where [`BlowUpFallback::Restart`] puts
    /// it back.
    pub fn rest_anchors(&self) -> &[Anchor] {
        &self.rest_anchors
    }

    /// The nearest-vertex cache.
    pub fn cache(&self) -> &NearestCache {
        &self.cache
    }

    /// The visible detail surface (positions, normals, fixed index buffer), if the
    /// garment has one.
    pub fn detail_surface(&self) -> Option<&GarmentSurface> {
        self.surface_stage.as_ref().map(|d| &d.surface)
    }

    /// The closure pair ends ([`closure_overlaps`]' order) that lie on the other side
    /// of their partner than at rest: none while every closure holds.
    pub fn crossed_closure_ends(&self) -> Vec<usize> {
        let rest = closure_overlaps(&self.cage_topology, &self.closures, &self.cage.mesh.positions);
        let now = closure_overlaps(&self.cage_topology, &self.closures, self.positions());
        let crossed = |(n, r): (&Option<f32>, &Option<f32>)| matches!((n, r), (Some(n), Some(r)) if n * r <= 0.0);
        now.iter().zip(&rest).enumerate().filter(|&(_, e)| crossed(e)).map(|(k, _)| k).collect()
    }

    /// Fits the exact oracles ([`Garment::oracles`]) to `body` at `epoch`.
    fn fit_oracles(&mut self, epoch: u64, body: &[Vec3]) {
        self.oracle.ensure(epoch, body);
        if let Some(off) = self.off_forearms.as_mut() {
            off.oracle.ensure(epoch, body);
        }
    }

    /// The exact oracles of the collision region and of the region without the
    /// forearms (the region's again where there is none).
    fn oracles(&self) -> (&Oracle, &Oracle) {
        (&self.oracle, self.off_forearms.as_ref().map_or(&self.oracle, |o| &o.oracle))
    }
}

/// Body, motion and garments, stepped frame by frame.
pub struct Scene {
    body: Body,
    surface: BodySurface,
    oracle: Oracle,
    motion: MotionSource,
    retargeter: Option<Retargeter>,
    params: SceneParams,
    poser: BodyPoser,
    rest_pose: Pose,
    clip_pose: Pose,
    pose: Pose,
    body_prev: Vec<Vec3>,
    body_cur: Vec<Vec3>,
    garments: Vec<Garment>,
    time_s: f64,
    epoch: u64,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("body", &self.body.name)
            .field("garments", &self.garments.len())
            .field("time_s", &self.time_s)
            .finish()
    }
}

impl Scene {
    /// Builds a scene: coarse cages and models for every garment, the collision
    /// surface, the retargeting, the attachments.
    pub fn new(
        body: Body,
        motion: MotionSource,
        garments: Vec<GarmentSpec>,
        params: SceneParams,
    ) -> Result<Scene, SceneError> {
        if !(params.collision_margin_m.is_finite()
            && params.collision_margin_m >= 0.0
            && params.collision_margin_m < 0.05)
        {
            return Err(SceneError::Parameter(format!(
                "collision_margin_m = {} must be in [0, 0.05)",
                params.collision_margin_m
            )));
        }
        if !(params.blend_in_s.is_finite() && params.blend_in_s >= 0.0) {
            return Err(SceneError::Parameter(format!("blend_in_s = {} must be >= 0", params.blend_in_s)));
        }
        if !(params.clip_start_s.is_finite() && params.clip_start_s >= 0.0) {
            return Err(SceneError::Parameter(format!(
                "clip_start_s = {} must be finite and >= 0",
                params.clip_start_s
            )));
        }
        params.cache.validate()?;
        let surface = BodySurface::new(&body.skin.rest)?;
        let rest_positions = body.skin.rest.positions.clone();
        let mut oracle = Oracle::new(&surface, &rest_positions)?;
        let retargeter = match &motion {
            MotionSource::Retargeted(clip, opts) => Some(Retargeter::new(&body, clip, *opts)?),
            MotionSource::Direct(clip) if clip.skeleton().len() != body.skeleton.len() => {
                return Err(SceneError::Parameter(format!(
                    "clip {} has {} joints; the body has {}",
                    clip.name(),
                    clip.skeleton().len(),
                    body.skeleton.len()
                )));
            }
            _ => None,
        };
        let view = BodyView::still(&rest_positions);
        let tables = BodyTables::new(&body);
        let mut built = Vec::new();
        for spec in garments {
            built.push(build_garment(spec, &body, &surface, &view, &mut oracle, &params, &tables)?);
        }
        let rest_pose = body.skeleton.rest_pose();
        Ok(Scene {
            surface,
            oracle,
            motion,
            retargeter,
            params,
            poser: BodyPoser::default(),
            clip_pose: rest_pose.clone(),
            pose: rest_pose.clone(),
            rest_pose,
            body_prev: rest_positions.clone(),
            body_cur: rest_positions,
            body,
            garments: built,
            time_s: 0.0,
            epoch: 0,
        })
    }

    /// The body.
    pub fn body(&self) -> &Body {
        &self.body
    }

    /// The body's posed vertex positions this frame.
    pub fn body_positions(&self) -> &[Vec3] {
        &self.body_cur
    }

    /// The body's posed vertex normals this frame, into `out` (computed on request:
    /// the pipeline itself reads only positions).
    pub fn body_normals_into(&self, out: &mut Vec<Vec3>) {
        nuno_mesh::vertex_normals_into(&self.body_cur, &self.body.skin.rest.faces, out);
    }

    /// The body as a collision surface.
    pub fn surface(&self) -> &BodySurface {
        &self.surface
    }

    /// The exact point-query oracle, fitted to this frame's body (refits if needed).
    pub fn oracle(&mut self) -> &Oracle {
        self.oracle.ensure(self.epoch, &self.body_cur);
        &self.oracle
    }

    /// The garments.
    pub fn garments(&self) -> &[Garment] {
        &self.garments
    }

    /// Scene time (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The exact oracle of garment `g`'s collision region, fitted to this frame's body.
    ///
    /// # Panics
    /// If `g` is not a garment index.
    pub fn region_oracle(&mut self, g: usize) -> &nuno_proximity::Oracle {
        let epoch = self.epoch;
        let gr = &mut self.garments[g];
        gr.oracle.ensure(epoch, &self.body_cur);
        &gr.oracle
    }

    /// How deep each coarse particle of garment `g` is inside the body parts it
    /// collides with (m; 0 outside), by the exact oracle of its collision region.
    ///
    /// A particle that passes the forearms ([`ForearmContact::Sleeves`]) is measured
    /// against the region without them.
    pub fn penetration(&mut self, g: usize) -> Vec<f32> {
        let epoch = self.epoch;
        let Some(gr) = self.garments.get_mut(g) else { return Vec::new() };
        gr.fit_oracles(epoch, &self.body_cur);
        let (region, off) = gr.oracles();
        let passes = &gr.passes_forearms;
        let x = &gr.cloth.state().x;
        x.iter().enumerate().map(|(i, &p)| depth(if passes.get(i) == Some(&true) { off } else { region }, p)).collect()
    }

    /// The same for each detail vertex of garment `g`'s surface this frame (empty
    /// without a surface): the measure of the visible cloth.
    ///
    /// A detail vertex on a coarse triangle whose three particles pass the forearms
    /// ([`ForearmContact::Sleeves`]) is measured against the region without them, as
    /// those particles are; the surface stage still lifts it off a forearm it meets,
    /// up to its raise cap.
    pub fn detail_penetration(&mut self, g: usize) -> Vec<f32> {
        let epoch = self.epoch;
        let Some(gr) = self.garments.get_mut(g) else { return Vec::new() };
        gr.fit_oracles(epoch, &self.body_cur);
        let (region, off) = gr.oracles();
        let Some(ds) = gr.detail_surface() else { return Vec::new() };
        let (tess, passes) = (ds.tessellation(), &gr.passes_forearms);
        let patch_passes = |k: usize| {
            let (t, _) = tess.owner(k);
            !passes.is_empty()
                && tess.triangles().get(t as usize).is_some_and(|tri| tri.iter().all(|&c| passes[c as usize]))
        };
        ds.positions().iter().enumerate().map(|(k, &p)| depth(if patch_passes(k) { off } else { region }, p)).collect()
    }

    /// Advances the scene by one frame of `dt_s` seconds.
    pub fn step(&mut self, dt_s: f32) -> Result<FrameStats, SceneError> {
        if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= 0.1) {
            return Err(SceneError::Parameter(format!("frame step {dt_s} s must be in (0, 0.1]")));
        }
        let started = std::time::Instant::now();
        let mut stats = FrameStats::default();
        self.time_s += f64::from(dt_s);
        self.epoch += 1;
        timed(&mut stats, Stage::Body, || self.pose_body());
        let params = self.params;
        let (body_prev, body_cur) = (&self.body_prev, &self.body_cur);
        // The largest distance a body vertex moves this frame bounds how fast the body
        // can approach a particle inside it.
        let body_travel =
            body_prev.iter().zip(body_cur.iter()).map(|(a, b)| (b - a).norm_squared()).fold(0.0f32, f32::max).sqrt();
        let frame = FrameInputs {
            params: &params,
            body_prev,
            body_cur,
            body_travel,
            epoch: self.epoch,
            time_s: self.time_s,
            dt_s,
        };
        if params.parallel_garments && self.garments.len() > 1 {
            // The first garment on this thread, the others on one thread each: the
            // caller would only wait otherwise, and a start is saved per frame.
            let (first, rest) = self.garments.split_at_mut(1);
            let (mine, theirs): (Result<FrameStats, SceneError>, Vec<Result<FrameStats, SceneError>>) =
                std::thread::scope(|s| {
                    let frame = &frame;
                    let running: Vec<_> = rest.iter_mut().map(|g| s.spawn(move || step_garment(g, frame))).collect();
                    let mine = step_garment(&mut first[0], frame);
                    let theirs = running
                        .into_iter()
                        .map(|h| h.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
                        .collect();
                    (mine, theirs)
                });
            for r in std::iter::once(mine).chain(theirs) {
                stats.merge(&r?);
            }
        } else {
            for g in &mut self.garments {
                stats.merge(&step_garment(g, &frame)?);
            }
        }
        stats.wall_s = started.elapsed().as_secs_f64();
        Ok(stats)
    }

    fn pose_body(&mut self) {
        std::mem::swap(&mut self.body_prev, &mut self.body_cur);
        // The body blends from rest into the clip's first frame of motion, then the
        // clip plays.
        let motion_start = match &self.motion {
            MotionSource::Direct(clip) | MotionSource::Retargeted(clip, _) => clip.motion_start_s(),
            MotionSource::Rest => 0.0,
        };
        let t_clip =
            motion_start + self.params.clip_start_s + (self.time_s - f64::from(self.params.blend_in_s)).max(0.0);
        match (&self.motion, self.retargeter.as_mut()) {
            (MotionSource::Retargeted(clip, _), Some(r)) => {
                r.pose_at(clip, t_clip, self.params.playback, &mut self.clip_pose);
            }
            (MotionSource::Direct(clip), _) => clip.sample_into(t_clip, self.params.playback, &mut self.clip_pose),
            _ => self.clip_pose.clone_from(&self.rest_pose),
        }
        let w = if self.params.blend_in_s > 0.0 {
            (self.time_s as f32 / self.params.blend_in_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        // Smoothstep, so the blend starts and ends without a jolt.
        let w = w * w * (3.0 - 2.0 * w);
        self.pose.local_rotations.clear();
        self.pose.local_translations.clear();
        for j in 0..self.rest_pose.local_rotations.len() {
            let (a, b) = (
                self.rest_pose.local_rotations[j],
                self.clip_pose.local_rotations.get(j).copied().unwrap_or(UnitQuaternion::identity()),
            );
            self.pose.local_rotations.push(a.try_slerp(&b, w, 1e-6).unwrap_or(b));
            let ta = self.rest_pose.local_translations[j];
            let tb = self.clip_pose.local_translations.get(j).copied().unwrap_or(ta);
            self.pose.local_translations.push(ta.lerp(&tb, w));
        }
        self.poser.pose_positions(&self.body, &self.pose);
        self.body_cur.copy_from_slice(self.poser.positions());
    }
}

/// The collision region of a garment without its forearms, for the particles that
/// pass them ([`ForearmContact::Sleeves`]): its own nearest-vertex cache (the same
/// walks, grid and re-seeds as the region's) and exact oracle (their depth).
#[derive(Debug)]
struct OffForearms {
    surface: BodySurface,
    cache: NearestCache,
    oracle: Oracle,
}

/// A nearest-vertex cache of the cage's particles at `x0` on `surface`, walks seeded
/// along the cage's edges.
fn cache_at_rest(
    surface: &BodySurface,
    view: &BodyView<'_>,
    x0: &[Vec3],
    oracle: &mut Oracle,
    cage_topology: &Topology,
    params: &SceneParams,
) -> Result<NearestCache, ProximityError> {
    let mut cache = NearestCache::new(x0.len(), params.cache);
    cache.set_point_neighbors(cage_topology.vertex_neighbors.clone())?;
    cache.update(surface, view, x0, oracle, 0);
    Ok(cache)
}

/// Per joint of `skeleton`: whether it is on an arm (the upper arms, `LeftArm` and
/// `RightArm`, and everything below them) and whether it is a forearm (from
/// `LeftForeArm` / `RightForeArm` down to the hand, which is not). Rigs name these
/// joints as the retargeter's target does; a rig without them has no arms here.
fn arm_joints(skeleton: &nuno_body::Skeleton) -> (Vec<bool>, Vec<bool>) {
    let below = |root: &str, stop: Option<&str>| {
        let mut on = vec![false; skeleton.len()];
        let stop = stop.and_then(|n| skeleton.find(n));
        let mut stack: Vec<usize> = skeleton.find(root).into_iter().collect();
        while let Some(j) = stack.pop() {
            if Some(j) != stop {
                on[j] = true;
                stack.extend(skeleton.children(j));
            }
        }
        on
    };
    let or = |a: Vec<bool>, b: Vec<bool>| a.iter().zip(&b).map(|(&x, &y)| x || y).collect::<Vec<bool>>();
    let arm = or(below("LeftArm", None), below("RightArm", None));
    let forearm = or(below("LeftForeArm", Some("LeftHand")), below("RightForeArm", Some("RightHand")));
    (arm, forearm)
}

/// The joint that moves body vertex `v` most (its largest skinning weight).
fn strongest_joint(body: &Body, v: usize) -> usize {
    let (j, w) = (body.skin.joints[v], body.skin.weights[v]);
    (0..4).max_by(|&a, &b| w[a].total_cmp(&w[b])).map_or(0, |k| j[k] as usize)
}

/// What the garments' caches share of the body, built once per scene: each vertex's
/// body part ([`NearestCache::set_body_parts`]) and its position at rest
/// ([`NearestCache::set_rest_positions`]).
struct BodyTables {
    parts: Arc<[u16]>,
    rest: Arc<[Vec3]>,
    /// Per body vertex, the joint that moves it most: the bones of the surface
    /// stage's `BodyMotion`.
    bones: Vec<u16>,
}

impl BodyTables {
    fn new(body: &Body) -> BodyTables {
        let strongest: Vec<usize> = (0..body.skin.rest.n_vertices()).map(|v| strongest_joint(body, v)).collect();
        let part = body_parts_of_joints(&body.skeleton);
        BodyTables {
            parts: strongest.iter().map(|&j| part[j]).collect(),
            rest: Arc::from(body.skin.rest.positions.as_slice()),
            // (A rig of more than 65,535 joints shares the last label.)
            bones: strongest.iter().map(|&j| u16::try_from(j).unwrap_or(u16::MAX)).collect(),
        }
    }

    /// Gives `cache` the tables (shared, not copied).
    fn share_with(&self, cache: &mut NearestCache) {
        cache.set_body_parts(Arc::clone(&self.parts));
        cache.set_rest_positions(Arc::clone(&self.rest));
    }
}

/// Per joint of `skeleton`, a label of the body part it moves: the joint itself or its
/// nearest ancestor whose parent branches (has more than one child); a root counts with
/// the child that has the most joints below it (the spine), as the pelvis does not
/// fold against the back. On the CMU-named rigs: each leg (from its hip joint), the
/// torso (the root, `LowerBack` and the spine), each arm (from its shoulder), the neck
/// with the head, each thumb and finger chain. The cache counts a facing vertex of
/// another part as another part however near (`NearestCache::set_body_parts`), and the
/// surface stage probes patches whose corners rest on two parts from each part
/// ([`nuno_refine::BodyProbe::one_part`]).
fn body_parts_of_joints(skeleton: &nuno_body::Skeleton) -> Vec<u16> {
    let parents = skeleton.parents();
    let mut part: Vec<u16> = (0..skeleton.len())
        .map(|j| {
            let mut a = j;
            while let Some(p) = parents[a]
                && skeleton.children(p).count() == 1
            {
                a = p;
            }
            // (A rig of more than 65,535 joints shares the last label.)
            u16::try_from(a).unwrap_or(u16::MAX)
        })
        .collect();
    // Joints below each joint; parents come before their children.
    let mut below = vec![0usize; skeleton.len()];
    for j in (0..skeleton.len()).rev() {
        if let Some(p) = parents[j] {
            below[p] += below[j] + 1;
        }
    }
    for root in (0..skeleton.len()).filter(|&j| parents[j].is_none()) {
        if let Some(c) = skeleton.children(root).max_by_key(|&c| below[c]) {
            part[root] = part[c];
        }
    }
    part
}

/// Braces for closure `pairs` on a cage: each end of a pair tied to the cage
/// neighbours of the other end that are not themselves closure ends (the cloth behind
/// that edge, off its line: inward, or along the hem at a corner), pairs `[a, b]` with
/// `a < b`, in order, without repeats.
///
/// A tie holds the distance between two edges, not their order: the shared blouse's
/// fronts overlap by 6–8 mm at rest, one 3 mm over the other, and on the first frame
/// (the collision margin lifting the lower one) the tied edges passed each other and
/// settled as far apart side by side, opening a 7–11 mm slit from the neckline to the
/// hem. Tied also to the cloth behind the other edge, an end keeps its rest side of
/// it: the triangle of the pair and the brace has its three sides held.
pub fn closure_braces(topo: &Topology, pairs: &[[u32; 2]]) -> Vec<[u32; 2]> {
    let mut paired = vec![false; topo.vertex_neighbors.len()];
    for &v in pairs.iter().flatten() {
        if let Some(p) = paired.get_mut(v as usize) {
            *p = true;
        }
    }
    let mut braces = Vec::new();
    for &[a, b] in pairs {
        for (end, other) in [(a, b), (b, a)] {
            for &n in topo.vertex_neighbors.of(other as usize) {
                let brace = [end.min(n), end.max(n)];
                if !paired[n as usize] && !braces.contains(&brace) {
                    braces.push(brace);
                }
            }
        }
    }
    braces
}

/// For each end of each closure pair (`[a, b]`: a, then b), how far its partner lies
/// over the end's own cloth at positions `x` (m): along the direction from the end
/// to the mean of its interior cage neighbours, positive where two fronts overlap,
/// negative where the partner lies beyond the end's edge. `None` for an end with no
/// interior neighbour (a hem corner at the foot of a placket). A closure that holds
/// keeps every sign it has at rest ([`closure_braces`]). The braces take any
/// neighbour off the closed edge, a hem corner's too; a side needs the inward
/// direction, which a corner's neighbours along the hem do not give.
pub fn closure_overlaps(topo: &Topology, pairs: &[[u32; 2]], x: &[Vec3]) -> Vec<Option<f32>> {
    let on_boundary = topo.boundary_vertices();
    let mut out = Vec::with_capacity(2 * pairs.len());
    for &[a, b] in pairs {
        for (end, partner) in [(a, b), (b, a)] {
            let (sum, k) = topo
                .vertex_neighbors
                .of(end as usize)
                .iter()
                .filter(|&&n| !on_boundary[n as usize])
                .fold((Vec3::zeros(), 0), |(s, k), &n| (s + x[n as usize], k + 1));
            let inward = (sum / k.max(1) as f32 - x[end as usize]).try_normalize(1e-9);
            out.push(inward.filter(|_| k > 0).map(|u| (x[partner as usize] - x[end as usize]).dot(&u)));
        }
    }
    out
}

/// The closure pairs of a cage (gap ≤ [`CLOSURE_GAP_M`]) grouped into openings (pairs
/// within [`CLOSURE_CHAIN_M`] of each other chain into one), and of those the openings
/// at least [`CLOSURE_MIN_SPAN_M`] long.
fn long_closures(topo: &Topology, x: &[Vec3]) -> Vec<[u32; 2]> {
    let pairs = topo.closure_pairs(x, CLOSURE_GAP_M);
    let at = |k: usize| x[pairs[k][0] as usize];
    // Union-find over the pairs (a few dozen at most).
    let mut root: Vec<usize> = (0..pairs.len()).collect();
    fn find(root: &mut [usize], k: usize) -> usize {
        let mut r = k;
        while root[r] != r {
            r = root[r];
        }
        root[k] = r;
        r
    }
    for a in 0..pairs.len() {
        for b in a + 1..pairs.len() {
            if (at(a) - at(b)).norm() < CLOSURE_CHAIN_M {
                let (ra, rb) = (find(&mut root, a), find(&mut root, b));
                root[ra] = rb;
            }
        }
    }
    // Each opening's span: the farthest two of its pairs.
    let group: Vec<usize> = (0..pairs.len()).map(|k| find(&mut root, k)).collect();
    let mut span = vec![0.0f32; pairs.len()];
    for a in 0..pairs.len() {
        for b in a + 1..pairs.len() {
            if group[a] == group[b] {
                span[group[a]] = span[group[a]].max((at(a) - at(b)).norm());
            }
        }
    }
    (0..pairs.len()).filter(|&k| span[group[k]] >= CLOSURE_MIN_SPAN_M).map(|k| pairs[k]).collect()
}

fn build_garment(
    spec: GarmentSpec,
    body: &Body,
    whole: &BodySurface,
    view: &BodyView<'_>,
    whole_oracle: &mut Oracle,
    params: &SceneParams,
    tables: &BodyTables,
) -> Result<Garment, SceneError> {
    let name = spec.name.clone();
    let mesh_err = |source| SceneError::Mesh { garment: name.clone(), source };
    let coarse_err = |source| SceneError::Coarse { garment: name.clone(), source };
    let mut detail = spec.mesh;
    detail.validate().map_err(mesh_err)?;
    detail.orient_consistently().map_err(mesh_err)?;
    let area: f32 = (0..detail.n_faces()).map(|f| detail.face_area(f)).sum();
    let mut cage = match spec.cage {
        CageChoice::Auto => build_cage(&detail, &CageParams::for_area(area)).map_err(mesh_err)?,
        CageChoice::Vertices(n) => {
            build_cage(&detail, &CageParams { target_vertices: n, ..CageParams::for_area(area) }).map_err(mesh_err)?
        }
        CageChoice::Original => {
            build_cage(&detail, &CageParams { target_vertices: detail.n_vertices(), ..CageParams::for_area(area) })
                .map_err(mesh_err)?
        }
    };
    let cage_topology = Topology::new(&cage.mesh).map_err(mesh_err)?;

    // The body parts this garment collides with.
    let strongest = |v: usize| strongest_joint(body, v);
    let names = body.skeleton.names();
    let joints: Vec<usize> = match &spec.collision {
        CollisionRegion::WholeBody => (0..body.skeleton.len()).collect(),
        CollisionRegion::Joints(list) => {
            let mut out = Vec::new();
            for n in list {
                out.push(body.skeleton.find(n).ok_or_else(|| {
                    SceneError::Parameter(format!("garment {name}: collision joint {n:?} is not in the rig {names:?}"))
                })?);
            }
            out
        }
        CollisionRegion::Auto => {
            let mut probe = NearestCache::new(detail.n_vertices(), params.cache);
            probe.update(whole, view, &detail.positions, whole_oracle, 0);
            let mut set = vec![false; body.skeleton.len()];
            for &v in probe.nearest() {
                set[strongest(v as usize)] = true;
            }
            let core = set.clone();
            for (j, &on) in core.iter().enumerate() {
                if on {
                    if let Some(p) = body.skeleton.parents()[j] {
                        set[p] = true;
                    }
                    for c in body.skeleton.children(j) {
                        set[c] = true;
                    }
                }
            }
            (0..set.len()).filter(|&j| set[j]).collect()
        }
    };
    let keep: Vec<bool> = (0..body.skin.rest.n_vertices()).map(|v| joints.contains(&strongest(v))).collect();
    let surface = whole.region(&keep, &body.skin.rest.positions)?;
    let mut oracle = Oracle::new(&surface, view.current)?;
    let collision_joints = joints.iter().map(|&j| names[j].clone()).collect();

    // The cage's rest shape, fitted out of the body if asked (or if `Auto` finds it
    // deep enough inside): the rest lengths, the anchors and the surface's rest are
    // all read from it below.
    let inside = inside_at_rest(&cage.mesh.positions, &oracle);
    let inside_as_modelled = (inside.len(), inside.iter().map(|(_, a)| a.distance).fold(0.0f32, f32::max));
    let rest_fit = spec.rest_fit.resolve(inside_as_modelled.1);
    if rest_fit == RestFit::OutOfBody {
        fit_out_of_body(&mut cage.mesh.positions, &inside, params.collision_margin_m);
    }
    let mut model = ClothModel::from_mesh(&cage.mesh, &cage_topology, &spec.material).map_err(coarse_err)?;
    let x0 = cage.mesh.positions.clone();
    let n = x0.len();
    let closures = match spec.closures {
        Closures::Auto => long_closures(&cage_topology, &x0),
        Closures::None => Vec::new(),
    };
    model.tie(&x0, &closures).map_err(coarse_err)?;
    let braces = closure_braces(&cage_topology, &closures);
    model.tie(&x0, &braces).map_err(coarse_err)?;

    // Anchors at rest (for following) and attachments.
    let mut cache = cache_at_rest(&surface, view, &x0, &mut oracle, &cage_topology, params)?;
    tables.share_with(&mut cache);
    let at_rest: Vec<nuno_proximity::Contact> = (0..n).map(|i| cache.query(&surface, view, i, x0[i])).collect();
    let anchors: Vec<Anchor> =
        at_rest.iter().zip(&x0).map(|(c, &x)| Anchor::record(&surface, view, c.triangle, c.bary, x)).collect();
    // Which particles pass the forearms (ForearmContact::Sleeves): those off the arms
    // at rest, where the region has forearms and cloth on them and off them.
    let (arm, forearm) = arm_joints(&body.skeleton);
    let mut forearm_vertex: Vec<bool> = (0..body.skin.rest.n_vertices()).map(|v| forearm[strongest(v)]).collect();
    let mut passes_forearms: Vec<bool> = at_rest.iter().map(|c| !arm[strongest(c.vertex as usize)]).collect();
    let region_has_forearms = surface.vertices().iter().any(|&v| forearm_vertex[v as usize]);
    let off_forearms =
        if spec.forearms == ForearmContact::Sleeves && region_has_forearms && passes_forearms.iter().any(|&p| p) {
            let rest_keep: Vec<bool> = keep.iter().zip(&forearm_vertex).map(|(&k, &f)| k && !f).collect();
            let surface = whole.region(&rest_keep, &body.skin.rest.positions)?;
            let mut oracle = Oracle::new(&surface, view.current)?;
            let mut cache = cache_at_rest(&surface, view, &x0, &mut oracle, &cage_topology, params)?;
            tables.share_with(&mut cache);
            Some(OffForearms { surface, cache, oracle })
        } else {
            forearm_vertex = Vec::new();
            passes_forearms = Vec::new();
            None
        };
    let gap_m = anchors.iter().map(Anchor::distance).fold(f32::INFINITY, f32::min);
    if !(gap_m <= MAX_REST_GAP_M) {
        return Err(SceneError::OffBody { garment: name.clone(), gap_m });
    }
    let attach: Vec<u32> = match &spec.attachment {
        Attachment::None => Vec::new(),
        Attachment::Vertices(vs) => {
            if let Some(&v) = vs.iter().find(|&&v| v as usize >= detail.n_vertices()) {
                return Err(SceneError::Parameter(format!(
                    "garment {name}: attachment vertex {v} is out of range (the garment has {} vertices)",
                    detail.n_vertices()
                )));
            }
            let mut out: Vec<u32> = vs
                .iter()
                .map(|&v| {
                    let p = detail.positions[v as usize];
                    (0..n as u32)
                        .min_by(|&a, &b| (x0[a as usize] - p).norm().total_cmp(&(x0[b as usize] - p).norm()))
                        .unwrap_or(0)
                })
                .collect();
            out.sort_unstable();
            out.dedup();
            out
        }
        Attachment::Auto => {
            let mean =
                |l: &Vec<u32>, f: &dyn Fn(u32) -> f32| l.iter().map(|&v| f(v)).sum::<f32>() / l.len().max(1) as f32;
            // Per piece of the garment (a suit's top and its trousers), its highest loop.
            let (piece, n_pieces) = cage_topology.components();
            let mut highest: Vec<Option<&Vec<u32>>> = vec![None; n_pieces];
            for l in &cage_topology.boundary_loops {
                let Some(&first) = l.first() else { continue };
                let slot = &mut highest[piece[first as usize] as usize];
                if slot.is_none_or(|h| mean(l, &|v| x0[v as usize].y) > mean(h, &|v| x0[v as usize].y)) {
                    *slot = Some(l);
                }
            }
            let (x0, anchors, piece) = (&x0, &anchors, &piece);
            let on_body = |v: u32| anchors[v as usize].distance() < ATTACH_MAX_GAP_M;
            highest
                .into_iter()
                .flatten()
                .filter(|l| mean(l, &|v| anchors[v as usize].distance()) < ATTACH_MAX_GAP_M)
                .flat_map(|l| {
                    // Only its top band: an open front (a blouse's, a cardigan's) runs
                    // the neckline's loop down to the hem, and gluing that to the body
                    // held the front edges shut and pinned the hem to the hips.
                    let top = l.iter().map(|&v| x0[v as usize].y).fold(f32::NEG_INFINITY, f32::max);
                    let band = l.iter().copied().filter(move |&v| x0[v as usize].y >= top - ATTACH_BAND_M);
                    // And the cloth of its piece that stands above the loop: a
                    // turned-down collar, whose free edge the loop runs along and whose
                    // fold lies above it (see `COLLAR_MIN_RISE_M`).
                    let p = l.first().map(|&v| piece[v as usize]);
                    let above = move |v: u32| Some(piece[v as usize]) == p && x0[v as usize].y > top;
                    let rise = (0..n as u32).filter(|&v| above(v)).map(|v| x0[v as usize].y - top).fold(0.0, f32::max);
                    let fold = (0..n as u32).filter(move |&v| rise >= COLLAR_MIN_RISE_M && above(v) && on_body(v));
                    band.chain(fold)
                })
                .collect()
        }
    };
    for &v in &attach {
        model.set_kinematic(v as usize, true).map_err(coarse_err)?;
    }
    // Attached particles are never collided, so they hang at least the margin outside
    // their body point (a waistband modelled slightly inside the belly is lifted out).
    let mut x0 = x0;
    let attached: Vec<(u32, Anchor)> = attach
        .iter()
        .map(|&v| {
            let mut a = anchors[v as usize];
            a.offset[2] = a.offset[2].max(params.collision_margin_m);
            x0[v as usize] = a.place(&surface, view);
            (v, a)
        })
        .collect();
    let mut rest_anchors = anchors.clone();
    for &(v, a) in &attached {
        rest_anchors[v as usize] = a;
    }
    let attachments = Attachments::new(attached, &model, spec.sim.strain_limit.map(|l| l.max_strain));
    let cloth = Cloth::new(model, State::at_rest(x0), spec.sim).map_err(coarse_err)?;
    let longest_edge = 1.5 * surface.longest_edge(view.current);
    let surface_stage = match spec.surface {
        Some(sp) => Some(SurfaceStage {
            surface: GarmentSurface::new(&cage.mesh, sp)?,
            // The distance bounds follow the body bone by bone, and give none where
            // two limbs meet.
            motion: BodyMotion::new(&surface, &tables.bones, &tables.parts),
            grid: VertexGrid::default(),
        }),
        None => None,
    };
    Ok(Garment {
        name: spec.name,
        cage,
        cage_topology,
        detail,
        cloth,
        attachments,
        collision_surface: surface,
        closures,
        closure_braces: braces,
        inside_as_modelled,
        rest_fit,
        forearm_vertex,
        passes_forearms,
        off_forearms,
        overstretched: false,
        collision_joints,
        oracle,
        cache,
        anchors,
        rest_anchors,
        distance_bound: vec![0.0; n],
        longest_edge,
        scratch: Vec::with_capacity(n),
        surface_stage,
        follow_weight: Vec::with_capacity(n),
        kinematic: Vec::with_capacity(n),
        surface_report: SurfaceReport::default(),
    })
}

/// Each particle's distance to the body into `out` (m): classified (signed) within
/// about 2 cm of it, beyond that a cheap lower bound (nearest-vertex distance less the
/// longest edge).
fn distance_bounds(
    cache: &NearestCache,
    surface: &BodySurface,
    view: &BodyView<'_>,
    x: &[Vec3],
    longest_edge: f32,
    out: &mut [f32],
) {
    for (i, b) in out.iter_mut().enumerate() {
        let rough = cache.vertex_distance(i) - longest_edge;
        *b = if rough > 0.02 { rough } else { cache.query(surface, view, i, x[i]).signed_distance };
    }
}

/// What every garment's step reads of the frame.
struct FrameInputs<'a> {
    params: &'a SceneParams,
    /// The body's vertices at the frame's start and end.
    body_prev: &'a [Vec3],
    body_cur: &'a [Vec3],
    /// The farthest a body vertex moved this frame (m).
    body_travel: f32,
    epoch: u64,
    time_s: f64,
    dt_s: f32,
}

/// One garment's frame once the body is posed: proximity, the coarse substeps with
/// collision and following, and the surface stage; its own stage times.
fn step_garment(g: &mut Garment, frame: &FrameInputs<'_>) -> Result<FrameStats, SceneError> {
    let FrameInputs { params, body_prev, body_cur, body_travel, dt_s, .. } = *frame;
    // The frame's end, blended from its start (what the substeps end at).
    let view = BodyView { current: body_cur, previous: body_prev, blend: 1.0 };
    let mut stats = FrameStats::default();
    let reseeds_before = g.cache.stats().reseeds;
    // The frame's start from one buffer: the same positions as blend 0, to the bit, at
    // half the loads.
    timed(&mut stats, Stage::Proximity, || update_proximity(g, &BodyView::still(body_prev), frame.epoch));
    g.follow_weight.clear();
    g.follow_weight.extend(g.anchors.iter().map(|a| params.follow.weight(a.distance())));
    g.kinematic.clear();
    g.kinematic.extend((0..g.cloth.model().n_particles()).map(|i| g.cloth.model().is_kinematic(i)));
    let start = std::time::Instant::now();
    let stepped = coarse_step(g, frame, &mut stats);
    let report = match stepped {
        Ok(report) => report,
        Err(source @ CoarseError::Unrecoverable { .. }) if params.blow_up == BlowUpFallback::Restart => {
            tracing::warn!(
                garment = %g.name,
                time_s = frame.time_s,
                %source,
                "blow-up recovery failed; the garment is put back on the body in its rest shape"
            );
            stats.restarts += 1;
            let restarted = |g: &mut Garment, at_start| {
                restart(g, frame, at_start).map_err(|source| SceneError::Coarse { garment: g.name.clone(), source })
            };
            // Put back at the frame's start and stepped through the frame like any
            // other state (collided, so the limiter's pull into the body is undone);
            // if that fails too, placed at the frame's end and collided once.
            restarted(g, true)?;
            match coarse_step(g, frame, &mut stats) {
                Ok(report) => report,
                Err(_) => {
                    restarted(g, false)?;
                    collide_at_end(g, frame, &mut stats);
                    let x = &g.cloth.state().x;
                    StepReport { max_strain: g.cloth.model().strain_stats(x).0, ..Default::default() }
                }
            }
        }
        Err(source) => return Err(SceneError::Coarse { garment: g.name.clone(), source }),
    };
    let total = start.elapsed().as_secs_f64();
    stats.add(Stage::Integrate, total - stats.stage_s(Stage::Collide) - stats.stage_s(Stage::Follow));
    stats.substeps += report.substeps;
    stats.recoveries += report.recoveries;
    stats.max_strain = stats.max_strain.max(report.max_strain);
    stats.overstretched += report.overstretched;
    if report.overstretched > 0 && !g.overstretched {
        tracing::warn!(
            garment = %g.name,
            time_s = frame.time_s,
            springs = report.overstretched,
            max_strain = report.max_strain,
            "the body is tearing the garment apart (springs stretched past 50%)"
        );
    }
    g.overstretched = report.overstretched > 0;
    stats.reseeds += (g.cache.stats().reseeds - reseeds_before) as u32;
    if params.follow != FollowPolicy::None {
        timed(&mut stats, Stage::Record, || record(g, &view));
    }
    if let Some(stage) = g.surface_stage.as_mut() {
        // Where the particles ended the frame, for which faces touch the body.
        timed(&mut stats, Stage::Penetration, || {
            let x = &g.cloth.state().x;
            distance_bounds(&g.cache, &g.collision_surface, &view, x, g.longest_edge, &mut g.distance_bound);
            stage.motion.update(body_prev, body_cur);
            stage.grid.rebuild(g.collision_surface.vertices(), &BodyView::still(body_cur));
        });
        let body = BodyContext {
            coarse_distance: &g.distance_bound,
            surface: &g.collision_surface,
            // The end of the frame, read from one buffer.
            view: BodyView::still(body_cur),
            nearest: g.cache.nearest(),
            other_parts: g.cache.other_parts(),
            hints: g.cache.hints(),
            inside_test: params.cache.inside_test,
            body_travel_m: body_travel,
            body_motion: Some(&stage.motion),
            grid: Some(&stage.grid),
            body_parts: g.cache.body_parts(),
            body_rest: g.cache.rest_positions(),
        };
        g.surface_report = stage.surface.update(g.cloth.model(), &g.cloth.state().x, Some(body), dt_s, &mut stats)?;
    }
    Ok(stats)
}

/// Garment `g`'s caches brought to its particles on the body as `view` shows it (the
/// walks, the refresh, and seeds from the oracles where a cache is unseeded), then its
/// distance bounds.
///
/// A cache seeds from an oracle fitted to `view`, which is not the frame's end (the
/// pose `Scene::penetration` measures on, by epoch); so the oracles forget which
/// epoch they were fitted for, and the next measure refits them. Nothing has fitted
/// them for this frame's epoch before the proximity stage, so this costs no refit.
fn update_proximity(g: &mut Garment, view: &BodyView<'_>, epoch: u64) {
    let (surface, x) = (&g.collision_surface, &g.cloth.state().x);
    g.cache.update(surface, view, x, &mut g.oracle, epoch);
    g.cache.refresh(surface, view, x);
    g.oracle.forget_fit();
    if let Some(off) = g.off_forearms.as_mut() {
        off.cache.update(&off.surface, view, x, &mut off.oracle, epoch);
        off.cache.refresh(&off.surface, view, x);
        off.oracle.forget_fit();
    }
    distance_bounds(&g.cache, surface, view, x, g.longest_edge, &mut g.distance_bound);
}

/// Garment `g`'s coarse step through the frame, with the body hook (collision,
/// following, attachments).
fn coarse_step(g: &mut Garment, frame: &FrameInputs<'_>, stats: &mut FrameStats) -> Result<StepReport, CoarseError> {
    with_hook(g, frame, stats, |cloth, hook| cloth.step(frame.dt_s, hook))
}

/// Runs `f` on garment `g`'s cloth and its body hook for this frame (the body at the
/// frame's start); the hook's times and counters go into `stats`.
fn with_hook<R>(
    g: &mut Garment,
    frame: &FrameInputs<'_>,
    stats: &mut FrameStats,
    f: impl FnOnce(&mut Cloth, &mut BodyHook<'_>) -> R,
) -> R {
    let mut hook = BodyHook {
        before: &mut g.scratch,
        surface: &g.collision_surface,
        view: BodyView { current: frame.body_cur, previous: frame.body_prev, blend: 0.0 },
        anchors: &g.anchors,
        follow_weight: &g.follow_weight,
        frame_start_s: g.cloth.time_s(),
        body_travel: frame.body_travel,
        follow_s: 0.0,
        cache: &mut g.cache,
        attachments: &mut g.attachments,
        kinematic: &g.kinematic,
        bound: &mut g.distance_bound,
        margin: frame.params.collision_margin_m,
        dt_frame: frame.dt_s,
        collide_s: 0.0,
        contacts: 0,
        repushes: 0,
        pinches: 0,
        body_step: 0.0,
        forearm_vertex: &g.forearm_vertex,
        passes_forearms: &g.passes_forearms,
        off_forearms: g.off_forearms.as_mut().map(|o| (&o.surface, &mut o.cache)),
    };
    let r = f(&mut g.cloth, &mut hook);
    stats.add(Stage::Collide, hook.collide_s);
    stats.add(Stage::Follow, hook.follow_s);
    stats.collisions += hook.contacts;
    stats.repushes += hook.repushes;
    stats.pinches += hook.pinches;
    r
}

/// One collision pass on garment `g` against the body at the frame's end, outside any
/// step: for a state placed there, not stepped ([`restart`] with `at_start` false).
fn collide_at_end(g: &mut Garment, frame: &FrameInputs<'_>, stats: &mut FrameStats) {
    with_hook(g, frame, stats, |cloth, hook| {
        hook.view.blend = 1.0;
        let t = cloth.time_s();
        let state = cloth.state_mut();
        hook.before.clone_from(&state.x);
        let mut contacts = Vec::new();
        hook.after_substep(t, state, &mut contacts);
    });
}

/// [`BlowUpFallback::Restart`]: garment `g`, whose step blew up beyond recovery, is
/// put back on the body in its rest shape: each particle where its rest anchor places
/// it at the frame's start (`at_start`, to be stepped through the frame) or end (not
/// stepped: the clock moves on), moving as the body there moves over the frame. What
/// it remembered of the shredded state goes: the cache seeds anew from the oracle, and
/// the surface's heights and probe hints start over.
fn restart(g: &mut Garment, frame: &FrameInputs<'_>, at_start: bool) -> Result<(), CoarseError> {
    let (start, end) = (BodyView::still(frame.body_prev), BodyView::still(frame.body_cur));
    let (at, dt) = if at_start { (start, 0.0) } else { (end, frame.dt_s) };
    let surface = &g.collision_surface;
    let (mut x, mut v) = (Vec::with_capacity(g.rest_anchors.len()), Vec::with_capacity(g.rest_anchors.len()));
    for a in &g.rest_anchors {
        let (from, to) = (a.place(surface, &start), a.place(surface, &end));
        x.push(if at_start { from } else { to });
        v.push((to - from) / frame.dt_s);
    }
    g.cloth.restart(State { x, v }, dt)?;
    // Seeded on the body where the particles are placed.
    g.cache.reset();
    if let Some(off) = g.off_forearms.as_mut() {
        off.cache.reset();
    }
    update_proximity(g, &at, frame.epoch);
    g.anchors.clone_from(&g.rest_anchors);
    if let Some(stage) = g.surface_stage.as_mut() {
        stage.surface.reset();
    }
    g.overstretched = false;
    Ok(())
}

/// Records every particle's anchor on this frame's body, for the next frame.
fn record(g: &mut Garment, view: &BodyView<'_>) {
    let x = &g.cloth.state().x;
    for (i, a) in g.anchors.iter_mut().enumerate() {
        let c = g.cache.query(&g.collision_surface, view, i, x[i]);
        *a = Anchor::record(&g.collision_surface, view, c.triangle, c.bary, x[i]);
        g.distance_bound[i] = c.signed_distance;
    }
}

/// Keeps particles out of the body inside the substeps (M4, M5) and holds attached
/// particles on their body points.
///
/// The body moves through the frame: substep k sees it blended from last frame's pose
/// to this frame's by the substep's end time, so a limb advances a substep's worth
/// (~1–2 cm for a fast limb) at a time and pushes cloth ahead of it instead of arriving
/// inside it. Particles are carried along by their anchors (M6) the same way. Each
/// particle keeps a lower bound on its distance to the body, lowered by how far it and
/// the body moved, and is queried only when the bound comes within a few millimetres:
/// far cloth costs nothing.
struct BodyHook<'a> {
    before: &'a mut Vec<Vec3>,
    surface: &'a BodySurface,
    /// The body as this substep sees it (the blend moves through the frame).
    view: BodyView<'a>,
    anchors: &'a [Anchor],
    follow_weight: &'a [f32],
    frame_start_s: f64,
    body_travel: f32,
    follow_s: f64,
    cache: &'a mut NearestCache,
    attachments: &'a mut Attachments,
    kinematic: &'a [bool],
    bound: &'a mut [f32],
    margin: f32,
    dt_frame: f32,
    collide_s: f64,
    contacts: u32,
    repushes: u32,
    /// Particles placed between two facing surfaces ([`BodyHook::pinch`]).
    pinches: u32,
    body_step: f32,
    /// [`Garment::forearm_vertex`], [`Garment::passes_forearms`] and the surface and
    /// cache of [`Garment::off_forearms`].
    forearm_vertex: &'a [bool],
    passes_forearms: &'a [bool],
    off_forearms: Option<(&'a BodySurface, &'a mut NearestCache)>,
}

impl StepHook for BodyHook<'_> {
    fn before_substep(&mut self, t: f64, h: f32, state: &mut State) {
        let start = std::time::Instant::now();
        let s0 = self.view.blend;
        let s1 = (((t + f64::from(h)) - self.frame_start_s) / f64::from(self.dt_frame)).clamp(0.0, 1.0) as f32;
        let (v0, v1) = (BodyView { blend: s0, ..self.view }, BodyView { blend: s1, ..self.view });
        // M6, spread over the frame: carry particles by their anchor's motion in this
        // substep, weighted by the follow policy.
        for (i, (a, &w)) in self.anchors.iter().zip(self.follow_weight).enumerate() {
            if w > 0.0 {
                state.x[i] += w * (a.place(self.surface, &v1) - a.place(self.surface, &v0));
            }
        }
        self.view = v1;
        self.before.clone_from(&state.x);
        self.attachments.place(self.surface, &self.view);
        for ((i, _), &p) in self.attachments.anchored.iter().zip(self.attachments.placed()) {
            state.x[*i as usize] = p;
            state.v[*i as usize] = Vec3::zeros();
        }
        self.body_step = self.body_travel * (s1 - s0);
        self.follow_s += start.elapsed().as_secs_f64();
    }

    fn after_substep(&mut self, _t: f64, state: &mut State, contacts: &mut Vec<Contact>) {
        let start = std::time::Instant::now();
        for i in 0..state.x.len() {
            // The real travel (following, integration and strain limiting all move
            // particles), plus how far the body can have come towards it.
            let travel = (state.x[i] - self.before[i]).norm() + self.body_step;
            if let Some(c) = self.collide(i, travel, state) {
                contacts.push(c);
            }
        }
        self.contacts += contacts.len() as u32;
        self.collide_s += start.elapsed().as_secs_f64();
    }

    fn after_limit(&mut self, _t: f64, state: &mut State, before: &[Vec3], moved: &[u32], contacts: &mut Vec<Contact>) {
        let start = std::time::Instant::now();
        // `after_substep` pushed contacts in ascending particle order.
        let sorted = contacts.len();
        for &i in moved {
            let i = i as usize;
            let Some(c) = self.collide(i, (state.x[i] - before[i]).norm(), state) else {
                continue;
            };
            match contacts[..sorted].binary_search_by_key(&c.particle, |c| c.particle) {
                Ok(k) => contacts[k] = c,
                Err(_) => {
                    contacts.push(c);
                    self.contacts += 1;
                }
            }
        }
        self.collide_s += start.elapsed().as_secs_f64();
    }
}

/// How deep `p` is inside the oracle's surface (m; 0 outside).
fn depth(oracle: &Oracle, p: Vec3) -> f32 {
    let a = oracle.query(p);
    if a.inside { a.distance } else { 0.0 }
}

/// Most pushes out of the body per particle and collision pass. A push along the
/// closest triangle's normal can end inside a neighbouring triangle of a crease (the
/// armpit) or inside a second body part; the particle is then tracked again and pushed
/// from there, or, where the two surfaces face each other, put between them
/// ([`pinch_height`]). Seven runs of the blouse on CMU 02_01 (`nuno-eval spread`,
/// before the pinch), frames with a particle deeper than 2 mm, median: 36 with one
/// push, 25 with two, 14 with three, 17 with five (a hem pinched between hand and hip
/// swaps sides each time); peak strain median 52.6 / 57.0 / 40.0 / 54.7%.
const MAX_PUSHES: u32 = 3;

impl BodyHook<'_> {
    /// The body near particle `i` at `p`, as the cache tracks it; for a particle that
    /// passes the forearms ([`ForearmContact::Sleeves`]) and finds one nearest, the
    /// rest of the region instead (a forearm over the torso would otherwise hide the
    /// torso under it: measured, a hip particle 10 mm inside while the forearm was its
    /// nearest part).
    fn track(&mut self, i: usize, p: Vec3) -> nuno_proximity::Contact {
        let c = self.cache.track(self.surface, &self.view, i, p);
        match self.off_forearms.as_mut() {
            Some((surface, cache)) if self.passes_forearms[i] && self.forearm_vertex[c.vertex as usize] => {
                cache.track(surface, &self.view, i, p)
            }
            _ => c,
        }
    }

    /// Collision of free particle `i`, which moved by `travel` (m, with the body's
    /// approach) since it was last tracked: tracked unless its distance bound keeps it
    /// clear, pushed out to the margin if inside it; its contact if within 1.5 margins.
    fn collide(&mut self, i: usize, travel: f32, state: &mut State) -> Option<Contact> {
        if self.kinematic[i] {
            return None;
        }
        self.bound[i] -= travel;
        if self.bound[i] > 2.0 * self.margin + 0.002 {
            return None;
        }
        let mut c = self.track(i, state.x[i]);
        self.bound[i] = c.signed_distance;
        if c.signed_distance >= 1.5 * self.margin {
            return None;
        }
        let mut surface_velocity = self.view.velocity(c.vertex, self.dt_frame);
        if c.signed_distance >= self.margin {
            return Some(Contact { particle: i as u32, normal: c.normal, surface_velocity });
        }
        self.bound[i] = self.margin;
        let mut pushes = 1;
        loop {
            let target = c.closest + self.margin * c.normal;
            let (x, v) = (&mut state.x[i], &mut state.v[i]);
            let contact = nuno_coarse::obstacle::resolve_contact(i as u32, x, v, target, c.normal, surface_velocity);
            let short = pushes == 1 && c.signed_distance >= 0.0 && self.margin - c.signed_distance <= SHORT_PUSH_M;
            if pushes == MAX_PUSHES || short {
                return Some(contact);
            }
            let pushed_from = (c, surface_velocity);
            c = self.track(i, state.x[i]);
            if c.signed_distance >= 0.0 {
                return Some(contact);
            }
            surface_velocity = self.view.velocity(c.vertex, self.dt_frame);
            if let Some(contact) = self.pinch(i, pushed_from, (&c, surface_velocity), state) {
                return Some(contact);
            }
            pushes += 1;
            self.repushes += 1;
        }
    }

    /// Particle `i`, pushed out of surface `a` by the margin, landed inside `b`: where
    /// the two face each other with a gap between them ([`pinch_height`]), puts it
    /// halfway, with its velocity into either removed, and returns its contact; `None`
    /// where they do not, or where the body at that place is deeper than 1 mm (then
    /// the pushes go on).
    fn pinch(
        &mut self,
        i: usize,
        a: (nuno_proximity::Contact, Vec3),
        b: (&nuno_proximity::Contact, Vec3),
        state: &mut State,
    ) -> Option<Contact> {
        let ((a, va), (b, vb)) = (a, b);
        let t = pinch_height([a.closest, a.normal], [b.closest, b.normal], self.margin)?;
        let target = a.closest + t * a.normal;
        if self.track(i, target).signed_distance < -PINCH_SLACK_M {
            return None;
        }
        self.bound[i] = t;
        let contact =
            nuno_coarse::obstacle::resolve_contact(i as u32, &mut state.x[i], &mut state.v[i], target, a.normal, va);
        let v = &mut state.v[i];
        let into_b = (*v - vb).dot(&b.normal);
        if into_b < 0.0 {
            *v -= into_b * b.normal;
        }
        self.pinches += 1;
        Some(contact)
    }
}

/// Where a particle pinched between two facing body surfaces goes: the height above
/// surface `a` (its closest point and outward normal, m) along `a`'s normal at which
/// it is as far from `a` as from `b`, each taken as the plane through its closest
/// point: half the gap between them.
///
/// `None` unless the normals face each other (dot below [`nuno_proximity::FACING_COS`]: more than 135° apart) and the gap
/// is narrower than two margins (only then does no push by a margin clear both), and
/// where the surfaces overlap (skinning sinks one body part into the other): a
/// particle placed inside both stays caught there, and the cloth around it tore
/// (the blouse in CMU 05_06, frames with a spring past 50% over five runs, median 19
/// → 77; the pushes go on instead).
fn pinch_height(a: [Vec3; 2], b: [Vec3; 2], margin: f32) -> Option<f32> {
    let ([pa, na], [pb, nb]) = (a, b);
    let facing = na.dot(&nb);
    if !(facing < nuno_proximity::FACING_COS) {
        return None;
    }
    // Along a's normal, b's signed distance falls by −facing per metre while a's grows
    // by one: equal at t.
    let t = (pa - pb).dot(&nb) / (1.0 - facing);
    (t.is_finite() && (0.0..margin).contains(&t)).then_some(t)
}

/// A particle outside the body but within the margin, pushed out to it by at most
/// this (m), is not tracked again: the push takes it at most this far into a part it
/// was outside of. Tracking every push again cost the blouse on CMU 02_01 48% more
/// collision time (17% more frame) and gained nothing in depth or strain over 21 runs
/// (docs/pipeline.md, Pinched cloth); skipping the pushes up to this long, cloth
/// resting at the margin, took the cost back to the build before. A longer push (a
/// particle just arrived) is tracked again, as an inside particle's always is.
const SHORT_PUSH_M: f32 = 0.0005;

/// How deep inside the body a pinched particle's place may be found (m) before the
/// pushes go on instead: the planes are a guess, and a forearm is a few centimetres
/// round.
const PINCH_SLACK_M: f32 = 0.001;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn body_parts_are_limbs_and_the_torso() {
        let body = crate::assets::default_body().expect("embedded body");
        let skeleton = &body.skeleton;
        let part = body_parts_of_joints(skeleton);
        let of = |name: &str| part[skeleton.find(name).unwrap_or_else(|| panic!("{name}"))];
        for limb in [
            ["LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"],
            ["LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot"],
            ["Hips", "LowerBack", "Spine", "Spine1"],
            ["RightShoulder", "RightArm", "RightForeArm", "RightHand"],
        ] {
            assert!(limb.iter().all(|&j| of(j) == of(limb[0])), "{limb:?} is one part");
        }
        let distinct = [of("LeftArm"), of("RightArm"), of("LeftUpLeg"), of("RightUpLeg"), of("Spine"), of("Head")];
        for (i, a) in distinct.iter().enumerate() {
            assert!(!distinct[i + 1..].contains(a), "parts {distinct:?}");
        }
    }

    #[test]
    fn a_pinched_particle_goes_halfway_between_facing_surfaces() {
        let margin = 0.004;
        let up = Vec3::y();
        // Two facing planes 2 mm apart (a cuff between hand and hip): 1 mm from each.
        let t = pinch_height([Vec3::zeros(), up], [Vec3::new(0.01, 0.002, 0.0), -up], margin).expect("a pinch");
        assert!((t - 0.001).abs() < 1e-6, "{t}");
        // Interpenetrating by 3 mm: no place outside both; the pushes go on.
        assert_eq!(pinch_height([Vec3::zeros(), up], [Vec3::new(0.0, -0.003, 0.02), -up], margin), None);
        // Touching: on both.
        assert_eq!(pinch_height([Vec3::zeros(), up], [Vec3::new(0.0, 0.0, 0.02), -up], margin), Some(0.0));
        // Tilted by 30° (still facing): the place is as far from each plane.
        let nb = -Vec3::new(0.5, 0.75f32.sqrt(), 0.0);
        let pb = Vec3::new(0.0, 0.002, 0.0);
        let t = pinch_height([Vec3::zeros(), up], [pb, nb], margin).expect("a pinch");
        let x = t * up;
        assert!((x.dot(&up) - (x - pb).dot(&nb)).abs() < 1e-6, "{t}");
        // Two margins apart or more: a push by the margin clears both.
        assert_eq!(pinch_height([Vec3::zeros(), up], [Vec3::new(0.0, 0.008, 0.0), -up], margin), None);
        // Not facing (a crease of 90°: the pushes slide the particle out of it).
        assert_eq!(pinch_height([Vec3::zeros(), up], [Vec3::new(0.002, 0.0, 0.0), -Vec3::x()], margin), None);
        // A degenerate normal does not place anything.
        assert_eq!(pinch_height([Vec3::zeros(), up], [Vec3::zeros(), Vec3::repeat(f32::NAN)], margin), None);
    }
}
