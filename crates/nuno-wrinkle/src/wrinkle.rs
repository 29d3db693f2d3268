//! The per-frame wrinkle update: see the crate docs for the order of the steps.

use nuno_mesh::{Adjacency, Vec3};
use nuno_refine::{Clearance, PnSurface, Tessellation};

use crate::WrinkleError;

/// Wrinkle constants. Units are SI; the paper gives only `k_outplane`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrinkleParams {
    /// `k_outplane` of eqs. 9–10 and 12. Default 1.0, the paper's value. In eqs. 9–10
    /// it turns a force difference into length gained per metre of height (1/N), so
    /// eq. 11's `ΔL_required / ΔL_expected` is a height in metres; in eq. 12 it is a
    /// mobility, m/(N·s): a vertex pushed with 1 N rises 1 m/s. Eq. 12's `Δt` is the
    /// paper's "simulation step"; the wrinkle update is stepped once per frame, so it
    /// is the frame's length here (`Wrinkles::step`'s `dt_s`), not a coarse substep.
    /// The paper's forces are in its own spring units, so 1.0 is its value in name
    /// more than in effect. Measured at 2.0 (2026-12-18, `crates/nuno/tests/
    /// surface_real.rs`, with M12's even split, [`WrinkleParams::pushed_lift_share`]
    /// 0.5): compressed-edge samples within 5% of rest 86.7 / 87.2 / 77.4
    /// → 91.6 / 89.7 / 80.0% in the walk (skirt, pants, blouse), +1.4–1.7 points in the
    /// dance, flicker +2–8%; the default stays the paper's.
    pub k_outplane: f32,
    /// Apply eq. 12's limit (M11). Default true; false reproduces the paper's failure
    /// (eq. 11 alone) for the stability test.
    pub limit_by_force: bool,
    /// Keep coarse vertices at `h = 0`. Default true (see the crate docs).
    pub pin_coarse: bool,
    /// M12's "no stretching": a detail edge may be this much longer than the longer of
    /// its rest length and its PN base length before M12 closes the height gap across
    /// it (fraction; see [`WrinkleParams::allowance_over_base`]). Default 0.05.
    ///
    /// With 0 ("no stretching" to the letter) any height difference across an
    /// unstrained direction is forbidden, and the slowest-rising vertex of a line pins
    /// the whole line: the compressed-strip scene stays flat. Where the cloth is
    /// stretched one way and squeezed the other (a skirt hanging from the hips), the
    /// squeezed edges' wrinkles lean on vertices across the stretched direction, and a
    /// limit of the base length there holds them down. Measured on the six real-data
    /// runs (`crates/nuno/tests/surface_real.rs`, the share of compressed coarse-edge
    /// samples within 5% of rest, walk skirt / pants / blouse): 2% 84.2 / 82.2 /
    /// 71.9%, 3% 85.3 / 84.7 / 74.1%, 5% 86.7 / 87.2 / 77.4%, 8% 87.5 / 89.5 / 80.2%
    /// (2, 3 and 8% with a first version of the interior blend of
    /// [`WrinkleParams::deficit_along_edges`], within 0.2 points of this one at 5%).
    /// 5% takes most of the gain; beyond it a detail edge would stretch as far as the
    /// coarse strain limit (8%) lets the cloth itself. Below it the elbow scene's
    /// stretched outer side rises (1.5 / 1.7 / 1.0 mm at 2 / 3 / 4%, none from 5% up):
    /// not wrinkles of its own (it is pulled, `vf < 0`) but M12's ramp down from the
    /// inner side's 15 mm wrinkles, which lifts the low ends of overlong edges; a
    /// detail edge 2% long may drop by a fifth of its length, 5% by a third.
    pub stretch_allowance: f32,
    /// M12's limit is `stretch_allowance` over the longer of rest and PN base length
    /// (true, the default), or the longer of `stretch_allowance` over rest and the base
    /// length (false, the rule before: no height difference at all across an edge whose
    /// cloth is stretched further than the allowance). With the deficits along edges
    /// ([`WrinkleParams::deficit_along_edges`]) and 2%, the walking skirt's, pants' and
    /// blouse's compressed-edge samples within 5% of rest went 79.2 → 84.2%, 75.3 →
    /// 82.2% and 67.9 → 71.9%.
    pub allowance_over_base: bool,
    /// M12 closes an overlong detail edge from both ends (the paper says not how):
    /// where its lower end is pushed (`vf > 0`) and still misses length
    /// (`ΔL_required > 0`), that end rises by up to this share of the gap (at most by
    /// the length it misses) and the higher end comes down by the rest; elsewhere each
    /// takes half. Default 0.65; 0.5 splits every gap evenly (the rule before).
    ///
    /// Lowering a crest gives back length the wrinkle was rising for. On the walking
    /// pants, of the compressed-edge samples that ended more than 5% short, those
    /// squeezed by 15–25% had 2.7% of their length missing after the height step and
    /// 8.0% after M12 with the even split (the fold guard then took 0.2%); beyond 25%
    /// squeezed, 2.6 → 11.7%. Measured on the six real-data runs
    /// (`crates/nuno/tests/surface_real.rs`; compressed-edge samples within 5% of rest,
    /// walk skirt / pants / blouse, then the dance's; flicker in the dance):
    /// 0.5: 86.7 / 87.2 / 77.4%, 68.0 / 64.9 / 61.4%, 0.87 / 0.67 / 0.71°;
    /// 0.55: 86.9 / 88.1 / 78.4%, 68.1 / 65.4 / 62.5%, 0.88 / 0.69 / 0.74°;
    /// 0.65: 87.2 / 89.3 / 80.2%, 68.0 / 66.0 / 63.9%, 0.91 / 0.73 / 0.81°;
    /// 0.75: 87.4 / 89.5 / 81.2%, 67.2 / 65.7 / 63.6%, 0.94 / 0.79 / 0.95°.
    /// No deepest detail vertex moved by more than 0.9 mm, nor the folds per frame by
    /// more than 0.4. 0.65 takes most of the length 0.75 gains for about half the
    /// flicker it adds; the dance's tallest wrinkle grew 33.8 → 41.8 mm (pants).
    pub pushed_lift_share: f32,
    /// Passes of the edge-length constraint per frame. Default 2: a tent of heights
    /// settles in a few frames. The first pass looks at every detail edge, a later one
    /// only at those next to a height the pass before changed: on `table1`'s
    /// 11,052-vertex skirt about 0.33 and 0.22 ms.
    pub length_passes: u32,
    /// A later M12 pass skips an edge it looked at in the pass before without a
    /// change, whose ends have not changed since (true, the default): it would come
    /// out the same, and the heights are the same to the bit either way
    /// (`tests/trough.rs`). False looks at every edge in every pass.
    pub skip_settled_edges: bool,
    /// After M12's third constraint (h = 0 inside faces whose edges are all
    /// stretched), passes of the second with the flattened vertices held, until one
    /// changes nothing (at most 16), so no wrinkle beside a flattened face ends in a
    /// cliff over it. False, the default, keeps the paper's order to the letter: the
    /// third comes last. Measured on the walking long skirt (CMU 02_01, every 5th of
    /// 120 frames) beside the peer's full simulation of it (`cargo xtask peer`): its
    /// detail edges more than 10% over rest 9.3 → 8.0%, more than 50% over 94 → 60 a
    /// frame; but the wrinkles beside stretched cloth come down ring by ring, and the
    /// compressed-edge samples within 5% of rest (issue 5) fall: the walk's skirt,
    /// pants and blouse 87.2 / 89.3 / 78.9 → 85.3 / 81.8 / 72.0%, the dance's 67.7 /
    /// 65.6 / 63.5 → 62.7 / 57.3 / 54.2% (`tests/surface_real.rs`); the flicker where
    /// the cloth moves rigidly 0.25 → 0.23° on the skirt. `tests/flattened.rs`: a face
    /// pulled open among wrinkles leaves 68 edges over the limit (the longest 112% over
    /// rest) without, none with.
    pub reconcile_flattened: bool,
    /// `h_normal` of eq. 13 (m): heights above it shade with the deformed normal only.
    /// Default 0.004 m, about a wrinkle's amplitude on a 6-segment dress.
    pub h_normal_m: f32,
    /// M10.2, a coarse vertex's `ΔL_required`: the mean over its edges whose *cloth* is
    /// compressed (PN base arc shorter than rest) where it has any (true, the default),
    /// or over all its edges (false, the paper's reading). Where cloth is squeezed one
    /// way and pulled the other — a hanging skirt, squeezed around and pulled down —
    /// the plain mean cancels the squeeze against the pull and no wrinkle rises. Which
    /// edges count is judged on the base surface so that it does not flip as wrinkles
    /// restore an edge's length (judged on the wrinkled surface, the still compressed
    /// strip kept cycling by 1.2 mm per frame).
    pub deficit_from_compressed: bool,
    /// Eq. 11 for a *pushed* vertex (`vf > 0`) with length missing (`ΔL_required > 0`)
    /// whose `ΔL_expected` (eq. 10) has the other sign: rise by eq. 12's step, at most
    /// the missing length (true, the default), or stay (false, the paper's "else 0").
    ///
    /// Eq. 10 reads the sign of a height change from force differences alone: a vertex
    /// lower than a neighbour with less force counts that edge as shortening. Where the
    /// pushing force is nearly even those differences are small and their sum points
    /// either way, so a vertex in the middle of a squeeze may never rise. Counted on
    /// the long skirt in CMU 02_01, over the detail vertices along coarse edges still
    /// over 5% short: 44% had `vf > 0` and length missing but a disagreeing
    /// `ΔL_expected` (the largest group; 41% rose and M12 lowered them). With the last
    /// pose held for three seconds, 45% (skirt) and 56% (pants) of the coarse edges
    /// compressed by 6–25% stayed over 5% short; with this rule 14% and 35%. In the
    /// walk (`crates/nuno/tests/surface_real.rs`) the compressed-edge samples within
    /// 5% of rest went 65% → 75% (skirt) and 61% → 72% (pants), the compressed strip
    /// from 4.3% to 2.3% short. Pulled vertices still follow eq. 11 to the letter,
    /// and M12 still bounds every detail edge.
    pub pushed_rise_despite_sign: bool,
    /// M10.2, a detail vertex's `ΔL_required`: on a coarse edge whose cloth is
    /// compressed (PN base arc shorter than rest), that edge's own `ΔLE` (eq. 8); inside
    /// a coarse triangle, a blend of its three edges' values, edge (i, j) weighted by
    /// the barycentric product `b_i b_j` (its own `ΔLE` where compressed, the plain
    /// interpolation of its ends' means where stretched), so that the blend meets each
    /// edge's value on it (true, the default). False: the per-vertex mean of M10.2
    /// interpolated plainly everywhere (the paper's reading).
    ///
    /// The per-vertex mean lets an edge that is still short sit beside one whose
    /// wrinkles overshoot: the mean at their shared vertex is near zero, and neither
    /// moves. Counted on the long skirt in CMU 02_01 with the last pose held, the
    /// compressed edges still over 5% short had vertex means of −0.1 to 0.9 mm against
    /// their own deficits of 2–3 mm. With this rule the compressed-edge samples within
    /// 5% of rest went 75.6 → 79.2% (skirt), 71.3 → 75.3% (pants), 64.0 → 67.9%
    /// (blouse) in the walk and 54.2 → 61.3%, 48.5 → 54.9%, 47.9 → 53.7% in the dance
    /// (with M12's rule before [`WrinkleParams::allowance_over_base`]).
    pub deficit_along_edges: bool,
    /// The fold guard (ours, after M12): a displaced detail triangle keeps at least this
    /// fraction of its PN base area, measured along the base triangle's normal, or its
    /// heights are lowered towards their floors until it does. `None` turns the guard
    /// off.
    ///
    /// Heights move vertices along the PN normals, and where those converge (the
    /// inside of a bend, a crease of the coarse cloth) a few millimetres fold the
    /// surface over itself: the triangle turns its back (a renderer that culls back
    /// faces shows a hole there) and the surface crosses itself. Measured on CMU 02_01
    /// without the guard (docs/surface.md): 31 triangles per frame folded on the pants,
    /// 108 on the blouse, 4.5 on the long skirt, in patches whose normals spread 20–40°
    /// across one detail triangle, with heights of 5–15 mm. Default `Some(0.1)`: a
    /// tenth keeps a margin from the fold itself, and a sliver that thin still shades
    /// as the surface around it. Triangles whose floors alone leave them thinner (the
    /// body pushes them so), or whose base triangle already faces against its PN
    /// normals (the PN patch folds, not the heights), are left as they are.
    pub min_area_ratio: Option<f32>,
}

impl Default for WrinkleParams {
    fn default() -> Self {
        WrinkleParams {
            k_outplane: 1.0,
            limit_by_force: true,
            pin_coarse: true,
            stretch_allowance: 0.05,
            allowance_over_base: true,
            pushed_lift_share: 0.65,
            length_passes: 2,
            skip_settled_edges: true,
            reconcile_flattened: false,
            h_normal_m: 0.004,
            deficit_from_compressed: true,
            pushed_rise_despite_sign: true,
            deficit_along_edges: true,
            min_area_ratio: Some(0.1),
        }
    }
}

impl WrinkleParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), WrinkleError> {
        let bad = |name, value: f32, expected| Err(WrinkleError::Parameter { name, value: value as f64, expected });
        if !(self.k_outplane.is_finite() && self.k_outplane > 0.0) {
            return bad("k_outplane", self.k_outplane, "a finite value > 0");
        }
        if !(self.stretch_allowance.is_finite() && (0.0..1.0).contains(&self.stretch_allowance)) {
            return bad("stretch_allowance", self.stretch_allowance, "0 <= allowance < 1");
        }
        if !(self.h_normal_m.is_finite() && self.h_normal_m > 0.0) {
            return bad("h_normal_m", self.h_normal_m, "a height > 0 m");
        }
        if let Some(r) = self.min_area_ratio
            && !(r.is_finite() && (0.0..1.0).contains(&r))
        {
            return bad("min_area_ratio", r, "0 <= ratio < 1");
        }
        if !(0.5..=1.0).contains(&self.pushed_lift_share) {
            return bad("pushed_lift_share", self.pushed_lift_share, "0.5 <= share <= 1");
        }
        if self.length_passes > 64 {
            return bad("length_passes", self.length_passes as f32, "at most 64 passes");
        }
        Ok(())
    }
}

/// What one [`Wrinkles::step`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WrinkleStats {
    /// Largest height after the step (m).
    pub max_height_m: f32,
    /// Mean height over all detail vertices (m).
    pub mean_height_m: f32,
    /// Detail vertices with `h > 0`.
    pub raised: usize,
    /// Largest `|Δh_deformation|` of the step, before the constraints (m).
    pub max_step_m: f32,
    /// Vertices where eq. 12 was the smaller (the force limit acted).
    pub force_limited: usize,
    /// Largest `vf` (N).
    pub max_vf: f32,
    /// Smallest `vf` (N).
    pub min_vf: f32,
    /// Coarse edges with `ΔLE_required > 0` (surface shorter than the cloth).
    pub compressed_edges: usize,
    /// Coarse faces flattened by M12 (all edges stretched).
    pub flattened_faces: usize,
    /// Detail triangles whose heights the fold guard lowered
    /// ([`WrinkleParams::min_area_ratio`]; a triangle lowered in two passes counts twice).
    pub unfolded: usize,
    /// Detail edges M12's length passes looked at, over all passes (a later pass skips
    /// an edge that cannot come out differently: see [`WrinkleParams::length_passes`]).
    pub length_checks: usize,
    /// Detail vertices whose PN normal vanished (the coarse faces around them collapsed
    /// to no area), held at their floor.
    pub without_normal: usize,
    /// Detail triangles thinner than the guard's ratio even with every corner at its
    /// floor (the body's floors fold them: nothing heights can mend), left as they are.
    pub folded_at_floor: usize,
}

/// Heights, carried across frames, and the displaced surface.
#[derive(Clone, Debug)]
pub struct Wrinkles {
    h: Vec<f32>,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    deform_normals: Vec<Vec3>,
    stress: Vec<[f32; 6]>,
    vf: Vec<f32>,
    dl_required: Vec<f32>,
    edge_deficit: Vec<f32>,
    vertex_deficit: Vec<f32>,
    /// Per coarse vertex: summed deficit of its edges whose cloth is compressed (base
    /// arc shorter than rest), and their number.
    vertex_squeeze: Vec<(f32, u32)>,
    vertex_edges: Vec<u32>,
    rest_edge: Vec<f32>,
    rest_detail: Vec<f32>,
    chain: Vec<u32>,
    edge_faces: Vec<u8>,
    edge_flat: Vec<u8>,
    base_stretched: Vec<bool>,
    /// Per detail vertex: when M12's edge passes last changed its height, counted in
    /// edge visits from 1 (0: not this frame).
    changed_at: Vec<u32>,
    /// Vertices M12's third constraint flattened this frame: held by the passes that
    /// follow it ([`WrinkleParams::reconcile_flattened`]).
    held: Vec<bool>,
    guard: FoldGuard,
    /// The interior grid lines of every triangle, fixed with the tessellation.
    lines: GridLines,
    /// Per detail edge: its squared length on this frame's PN base surface (m²).
    base_len2: Vec<f32>,
}

/// The lines of constant `i`, `j` and `i + j` through each triangle's interior grid
/// points, between two edge vertices (M9.1 interpolates along them), as detail indices,
/// line after line.
#[derive(Clone, Debug)]
struct GridLines {
    nodes: Vec<u32>,
    /// Where each line starts in `nodes`, and one past the last line's end.
    starts: Vec<u32>,
}

impl GridLines {
    fn new(tess: &Tessellation) -> GridLines {
        let n = tess.segments();
        let (mut nodes, mut starts) = (Vec::new(), vec![0u32]);
        for t in 0..tess.triangles().len() {
            for fixed in 1..n.saturating_sub(1) {
                let m = n - fixed;
                for family in 0..3 {
                    nodes.extend((0..=m).map(|q| match family {
                        0 => tess.grid_vertex(t, q, fixed),
                        1 => tess.grid_vertex(t, fixed, q),
                        _ => tess.grid_vertex(t, m - q, q),
                    }));
                    starts.push(nodes.len() as u32);
                }
            }
        }
        GridLines { nodes, starts }
    }
}

/// Most passes of M12's second constraint around the vertices its third flattened
/// ([`WrinkleParams::reconcile_flattened`]), each looking only at edges next to a
/// height the pass before changed; they stop at the first that changes nothing. A
/// wrinkle beside a face pulled open comes down about a ring of detail vertices per
/// pass: in `tests/flattened.rs`, edges over the limit after 2 / 4 / 8 / 16 passes
/// 28 / 6 / 4 / 0 (68 without them).
const RECONCILE_PASSES: u32 = 16;

/// The largest height step eq. 11 may propose in one frame (m): 1 m, far beyond any
/// wrinkle, only so that the unlimited variant (the paper's failure) stays finite.
const MAX_LENGTH_STEP_M: f32 = 1.0;

/// `dᵀ S d` for a symmetric tensor stored as (xx, yy, zz, xy, xz, yz).
pub fn quadratic_form(s: &[f32; 6], d: Vec3) -> f32 {
    s[0] * d.x * d.x
        + s[1] * d.y * d.y
        + s[2] * d.z * d.z
        + 2.0 * (s[3] * d.x * d.y + s[4] * d.x * d.z + s[5] * d.y * d.z)
}

fn axpy(out: &mut [f32; 6], a: f32, s: &[f32; 6]) {
    for k in 0..6 {
        out[k] += a * s[k];
    }
}

/// Transmission rate at the node between two segments of a line, each given as its
/// vector and length (eq. 4), clamped to [0, 1].
fn transmission((u, lu): (Vec3, f32), (v, lv): (Vec3, f32)) -> f32 {
    let l = lu * lv;
    if l > 0.0 { (u.dot(&v) / l).clamp(0.0, 1.0) } else { 1.0 }
}

/// Interpolates the end tensors `sa`, `sb` of a line onto its interior nodes, with
/// transmission products from each end (M9.1), into `out[1..m]`.
fn along_line(nodes: &[u32], p: &[Vec3], sa: [f32; 6], sb: [f32; 6], out: &mut [[f32; 6]; 34]) {
    let m = nodes.len() - 1;
    // Each segment serves the transmission at both its ends: its vector and length are
    // taken once (the same values `transmission` would take twice).
    let mut seg = [(Vec3::zeros(), 0.0f32); 33];
    for k in 0..m {
        let d = p[nodes[k + 1] as usize] - p[nodes[k] as usize];
        seg[k] = (d, d.norm());
    }
    let mut c = [1.0f32; 34];
    for k in 1..m {
        c[k] = transmission(seg[k - 1], seg[k]);
    }
    // Backward products T_b[k] = Π_{q=k}^{m-1} c_q, built from the far end.
    let mut tb = [1.0f32; 34];
    for k in (1..m).rev() {
        tb[k] = tb[k + 1] * c[k];
    }
    let mut ta = 1.0f32;
    for k in 1..m {
        ta *= c[k];
        let t = k as f32 / m as f32;
        let mut s = [0.0f32; 6];
        axpy(&mut s, (1.0 - t) * ta, &sa);
        axpy(&mut s, t * tb[k], &sb);
        out[k] = s;
    }
}

impl Wrinkles {
    /// Flat heights over `tess`, with rest lengths measured on `rest`, the PN surface of
    /// the coarse rest shape: `L_rest,e` of eq. 8 is the rest arc length along coarse
    /// edge `e`, and each detail edge's rest length bounds its stretch (M12).
    pub fn new(tess: &Tessellation, rest: &PnSurface) -> Result<Wrinkles, WrinkleError> {
        WrinkleError::check_len("rest PN surface", rest.positions.len(), tess.n_detail())?;
        let p = &rest.positions;
        let mut chain = Vec::new();
        let rest_edge = (0..tess.edges().len())
            .map(|e| {
                tess.edge_chain(e, &mut chain);
                chain.windows(2).map(|w| (p[w[1] as usize] - p[w[0] as usize]).norm()).sum()
            })
            .collect();
        let rest_detail = tess.detail_edges().iter().map(|&[a, b]| (p[a as usize] - p[b as usize]).norm()).collect();
        let mut vertex_edges = vec![0u32; tess.n_coarse()];
        for &[a, b] in tess.edges() {
            vertex_edges[a as usize] += 1;
            vertex_edges[b as usize] += 1;
        }
        let mut edge_faces = vec![0u8; tess.edges().len()];
        for f in 0..tess.n_faces() {
            for &e in tess.face_edges(f) {
                edge_faces[e as usize] = edge_faces[e as usize].saturating_add(1);
            }
        }
        let nd = tess.n_detail();
        Ok(Wrinkles {
            edge_flat: vec![0; edge_faces.len()],
            base_stretched: vec![false; edge_faces.len()],
            changed_at: vec![0; tess.n_detail()],
            held: vec![false; tess.n_detail()],
            guard: FoldGuard::new(tess),
            lines: GridLines::new(tess),
            base_len2: vec![0.0; tess.detail_edges().len()],
            edge_faces,
            h: vec![0.0; nd],
            positions: rest.positions.clone(),
            normals: rest.normals.clone(),
            deform_normals: vec![Vec3::zeros(); nd],
            stress: vec![[0.0; 6]; nd],
            vf: vec![0.0; nd],
            dl_required: vec![0.0; nd],
            edge_deficit: vec![0.0; tess.edges().len()],
            vertex_deficit: vec![0.0; tess.n_coarse()],
            vertex_squeeze: vec![(0.0, 0); tess.n_coarse()],
            vertex_edges,
            rest_edge,
            rest_detail,
            chain,
        })
    }

    /// Replaces `L_rest,e` (per coarse edge of the tessellation, m), e.g. with the cloth
    /// lengths of the original garment along cage edges.
    pub fn set_edge_rest_lengths(&mut self, lengths: &[f32]) -> Result<(), WrinkleError> {
        WrinkleError::check_len("edge rest lengths", lengths.len(), self.rest_edge.len())?;
        check_finite("edge rest lengths", lengths.iter().copied())?;
        self.rest_edge.copy_from_slice(lengths);
        Ok(())
    }

    /// `L_rest,e` per coarse edge (m).
    pub fn edge_rest_lengths(&self) -> &[f32] {
        &self.rest_edge
    }

    /// Rest length per detail edge (m, in the order of `Tessellation::detail_edges`):
    /// what M12's edge limit allows, plus [`WrinkleParams::stretch_allowance`].
    pub fn detail_rest_lengths(&self) -> &[f32] {
        &self.rest_detail
    }

    /// Heights `h_i` (m).
    pub fn heights(&self) -> &[f32] {
        &self.h
    }

    /// Displaced detail positions `P_i` (m).
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Shading normals (M13).
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// Vertical forces `vf_i` of the last step (N).
    pub fn vertical_forces(&self) -> &[f32] {
        &self.vf
    }

    /// `ΔLE_required,e` per coarse edge of the last step (m; > 0: the surface is shorter
    /// than the cloth).
    pub fn edge_deficits(&self) -> &[f32] {
        &self.edge_deficit
    }

    /// Sets every height to zero (a teleport, a garment change).
    pub fn reset(&mut self) {
        self.h.fill(0.0);
    }

    /// One frame of length `dt_s`: `coarse_stress` is the compression stress per coarse
    /// vertex (N/m, see the crate docs), `floor` the penetration floor per detail vertex
    /// (m, from `nuno_refine::Penetration`; empty for no body).
    pub fn step(
        &mut self,
        tess: &Tessellation,
        surface: &PnSurface,
        coarse_stress: &[[f32; 6]],
        floor: &[f32],
        dt_s: f32,
        params: &WrinkleParams,
    ) -> Result<WrinkleStats, WrinkleError> {
        params.validate()?;
        if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= 1.0) {
            return Err(WrinkleError::Parameter { name: "dt_s", value: dt_s as f64, expected: "0 < dt <= 1 s" });
        }
        let nd = tess.n_detail();
        WrinkleError::check_len("PN surface", surface.positions.len(), nd)?;
        WrinkleError::check_len("coarse stress", coarse_stress.len(), tess.n_coarse())?;
        if !floor.is_empty() {
            WrinkleError::check_len("penetration floor", floor.len(), nd)?;
        }
        check_finite("coarse stress", coarse_stress.iter().flat_map(|s| s.iter().copied()))?;
        let _span = tracing::trace_span!("wrinkle").entered();
        let ps = &surface.positions;
        let pn = &surface.normals;
        let mut stats = WrinkleStats { min_vf: f32::INFINITY, max_vf: f32::NEG_INFINITY, ..Default::default() };

        // M9.1: compression stress onto the detail vertices.
        self.stress[..tess.n_coarse()].copy_from_slice(coarse_stress);
        let mut acc = [[0.0f32; 6]; 34];
        for e in 0..tess.edges().len() {
            tess.edge_chain(e, &mut self.chain);
            let m = self.chain.len() - 1;
            let (sa, sb) = (self.stress[self.chain[0] as usize], self.stress[self.chain[m] as usize]);
            along_line(&self.chain, ps, sa, sb, &mut acc);
            for k in 1..m {
                self.stress[self.chain[k] as usize] = acc[k];
            }
        }
        let interior_start = tess.n_coarse() + tess.edges().len() * (tess.segments() as usize - 1);
        for s in &mut self.stress[interior_start..] {
            *s = [0.0; 6];
        }
        // Interior vertices: the mean over the three grid lines through them.
        for w in self.lines.starts.windows(2) {
            let nodes = &self.lines.nodes[w[0] as usize..w[1] as usize];
            let m = nodes.len() - 1;
            let (sa, sb) = (self.stress[nodes[0] as usize], self.stress[nodes[m] as usize]);
            along_line(nodes, ps, sa, sb, &mut acc);
            for k in 1..m {
                axpy(&mut self.stress[nodes[k] as usize], 1.0 / 3.0, &acc[k]);
            }
        }

        // M9.2: vertical force per detail vertex (eqs. 6–7), summed edge by edge: each
        // edge's length serves both ends (the form is even in the direction).
        self.vf.fill(0.0);
        for (&[a, b], base2) in tess.detail_edges().iter().zip(&mut self.base_len2) {
            let (a, b) = (a as usize, b as usize);
            let r = ps[a] - ps[b];
            *base2 = r.norm_squared();
            let len = base2.sqrt();
            if len > 0.0 {
                // ef_j · d̂ = ℓ d̂ᵀ σ_j d̂ = (r ᵀ σ_j r) / ℓ.
                self.vf[a] += quadratic_form(&self.stress[b], r) / len;
                self.vf[b] += quadratic_form(&self.stress[a], r) / len;
            }
        }
        for &vf in &self.vf {
            stats.min_vf = stats.min_vf.min(vf);
            stats.max_vf = stats.max_vf.max(vf);
        }

        // M10.1: length deficit per coarse edge on last frame's displaced surface.
        let base = Base { ps, pn, floor };
        let displaced = |d: usize, h: &[f32]| base.displaced(d, h);
        self.vertex_deficit.fill(0.0);
        self.vertex_squeeze.fill((0.0, 0));
        for e in 0..tess.edges().len() {
            tess.edge_chain(e, &mut self.chain);
            let len: f32 = self
                .chain
                .windows(2)
                .map(|w| (displaced(w[1] as usize, &self.h) - displaced(w[0] as usize, &self.h)).norm())
                .sum();
            let deficit = self.rest_edge[e] - len;
            self.edge_deficit[e] = deficit;
            let base: f32 = self.chain.windows(2).map(|w| (ps[w[1] as usize] - ps[w[0] as usize]).norm()).sum();
            self.base_stretched[e] = base > self.rest_edge[e];
            if deficit > 0.0 {
                stats.compressed_edges += 1;
            }
            let [a, b] = tess.edges()[e];
            for v in [a as usize, b as usize] {
                self.vertex_deficit[v] += deficit;
                // Which edges count is decided on the base surface (the cloth), not on
                // the wrinkled one, so an edge does not switch sides as heights change.
                if !self.base_stretched[e] {
                    self.vertex_squeeze[v].0 += deficit;
                    self.vertex_squeeze[v].1 += 1;
                }
            }
        }
        for (v, d) in self.vertex_deficit.iter_mut().enumerate() {
            let (squeeze, n) = self.vertex_squeeze[v];
            *d = if params.deficit_from_compressed && n > 0 {
                squeeze / n as f32
            } else {
                *d / self.vertex_edges[v].max(1) as f32
            };
        }
        // M10.2: onto the detail vertices, along the edges or plainly (barycentric).
        for d in 0..nd {
            let (t, l) = tess.owner(d);
            if t == u32::MAX {
                self.dl_required[d] = self.vertex_deficit.get(d).copied().unwrap_or(0.0);
                continue;
            }
            let b = tess.barycentric(l as usize);
            let tri = tess.triangles()[t as usize];
            // The corners' means, interpolated over corners `k` (all three: plainly).
            let plain = |k: &[usize]| k.iter().map(|&k| b[k] * self.vertex_deficit[tri[k] as usize]).sum::<f32>();
            self.dl_required[d] = if !params.deficit_along_edges || d < tess.n_coarse() {
                plain(&[0, 1, 2])
            } else if let Some(e) = tess.edge_of(d) {
                if self.base_stretched[e] { plain(&[0, 1, 2]) } else { self.edge_deficit[e] }
            } else {
                let (mut sum, mut weight) = (0.0f32, 0.0f32);
                for (k, e) in tess.triangle_edges(t as usize).into_iter().enumerate() {
                    let (i, j) = (k, (k + 1) % 3);
                    let w = b[i] * b[j];
                    let value = if self.base_stretched[e as usize] {
                        plain(&[i, j]) / (b[i] + b[j])
                    } else {
                        self.edge_deficit[e as usize]
                    };
                    sum += w * value;
                    weight += w;
                }
                sum / weight
            };
        }

        // M10.3–M11: the height change, then eq. 3 with the penetration floor.
        let k = params.k_outplane;
        for i in 0..nd {
            if params.pin_coarse && i < tess.n_coarse() {
                // Pinned to the particle, unless the particle itself is inside the body.
                self.h[i] = if floor.is_empty() { 0.0 } else { floor[i] };
                continue;
            }
            let (vf_i, h_i) = (self.vf[i], self.h[i]);
            let mut expected = 0.0;
            for &j in tess.neighbors(i) {
                let (vf_j, h_j) = (self.vf[j as usize], self.h[j as usize]);
                let dv = (vf_i - vf_j).abs() * k;
                expected += if (vf_i - vf_j) * (h_i - h_j) >= 0.0 { dv } else { -dv };
            }
            let required = self.dl_required[i];
            // Eq. 11 when required and expected agree in sign; eq. 10 counts a tie as a
            // gain, so zero expected change with length missing is an unbounded step
            // (capped at MAX_LENGTH_STEP_M so that eq. 11 alone stays finite).
            let agree = if required > 0.0 { expected >= 0.0 } else { required < 0.0 && expected < 0.0 };
            let by_length = if agree {
                (required / expected).abs().min(MAX_LENGTH_STEP_M)
            } else if params.pushed_rise_despite_sign && vf_i > 0.0 && required > 0.0 {
                // Left to eq. 12's step and the missing length below.
                MAX_LENGTH_STEP_M
            } else {
                0.0
            };
            let by_force = (k * vf_i * dt_s).abs();
            let magnitude = if params.limit_by_force {
                if by_force < by_length {
                    stats.force_limited += 1;
                }
                by_length.min(by_force)
            } else {
                by_length
            };
            // Pushed vertices rise at most by the length still missing around them, and
            // settle back by what is in excess: without this the still compressed strip
            // overshot its rest length by 12% and kept moving 2 mm per frame, because
            // eq. 11's rate (ΔL_expected) is near zero where vf is uniform.
            let step = if vf_i > 0.0 {
                if required > 0.0 { magnitude.min(required) } else { -by_force.min(-required) }
            } else {
                magnitude.copysign(vf_i)
            };
            stats.max_step_m = stats.max_step_m.max(magnitude);
            self.h[i] = h_i + step;
        }

        // M12 in order (never below the penetration floor).
        let floor_of = |d: usize| base.floor_of(d);
        for (d, h) in self.h.iter_mut().enumerate() {
            *h = h.max(0.0).max(floor_of(d));
            self.positions[d] = ps[d] + *h * pn[d];
        }
        // An edge looked at in the last pass without a change, whose ends have not
        // changed since, would come out the same again: later passes skip it. On
        // `table1`'s skirt the first pass corrects 0–4,000 of the 32,940 detail edges
        // a frame, and the second skips 22,000–32,940 (the heights come out the same
        // to the bit; that scene's wrinkle step, replayed, 2.10 → 2.00 ms).
        self.changed_at.fill(0);
        self.held.fill(false);
        self.length_passes(tess, &base, params, 0..params.length_passes, &mut stats);
        // "Stretched" is judged on the PN base surface: the cloth itself is longer than
        // rest along every edge. On the wrinkled surface (ΔLE of eq. 8 to the letter)
        // a face whose wrinkles have just restored its length reads as stretched, is
        // flattened, regrows, and flickers: the still compressed strip cycled by 19 mm
        // per frame. A stretched edge between flattened faces (or a flattened face and
        // the garment's border) is flattened with them; otherwise its vertices keep
        // what the faces lost, and eq. 11 may never bring them down.
        self.edge_flat.fill(0);
        for f in 0..tess.n_faces() {
            if tess.face_edges(f).iter().all(|&e| self.base_stretched[e as usize]) {
                stats.flattened_faces += 1;
                for &d in tess.face_interior(f) {
                    let d = d as usize;
                    self.h[d] = floor_of(d);
                    self.positions[d] = displaced(d, &self.h);
                    self.held[d] = true;
                }
                for &e in tess.face_edges(f) {
                    self.edge_flat[e as usize] += 1;
                }
            }
        }
        for e in 0..tess.edges().len() {
            if self.edge_flat[e] > 0 && self.edge_flat[e] == self.edge_faces[e] {
                tess.edge_chain(e, &mut self.chain);
                let m = self.chain.len() - 1;
                for &d in &self.chain[1..m] {
                    let d = d as usize;
                    self.h[d] = floor_of(d);
                    self.positions[d] = displaced(d, &self.h);
                    self.held[d] = true;
                }
            }
        }
        if params.reconcile_flattened && stats.flattened_faces > 0 {
            // The flattened vertices are held where the third constraint put them, and
            // the second is met again around them: their neighbours come down to fit,
            // instead of standing as cliffs over the flat faces.
            let first = params.length_passes.max(1);
            let just_changed = first.wrapping_mul(tess.detail_edges().len() as u32);
            for (c, &held) in self.changed_at.iter_mut().zip(&self.held) {
                if held {
                    *c = just_changed;
                }
            }
            for pass in first..first + RECONCILE_PASSES {
                if self.length_passes(tess, &base, params, pass..pass + 1, &mut stats) == 0 {
                    break;
                }
            }
        }

        // A vertex whose PN normal vanished (every coarse face around it has collapsed
        // to no area) has no direction to rise along: eq. 11 keeps raising it, as no
        // height changes a length, and nothing bounds it. Held at its floor, it cannot
        // come back metres high when the cloth opens again (measured on the strip
        // collapsed to a line for 4 s: heights of 6.6 m, a detail vertex 4.4 m away one
        // frame after it reopened).
        // (`positions` has followed every height since M12 began.)
        for d in 0..nd {
            if !(pn[d].norm_squared() >= 0.25) {
                self.h[d] = floor_of(d);
                self.positions[d] = displaced(d, &self.h);
                stats.without_normal += 1;
            }
        }
        if let Some(ratio) = params.min_area_ratio {
            let pinned = |d: usize| params.pin_coarse && d < tess.n_coarse();
            let floors = |d: usize| if pinned(d) { None } else { Some(floor_of(d)) };
            let surface = Displaced { ps, pn, h: &mut self.h, positions: &mut self.positions };
            (stats.unfolded, stats.folded_at_floor) = self.guard.run(tess, surface, ratio, floors);
        }
        let mut sum_h = 0.0f64;
        for &h in &self.h {
            stats.max_height_m = stats.max_height_m.max(h);
            if h > 0.0 {
                stats.raised += 1;
            }
            sum_h += f64::from(h);
        }
        stats.mean_height_m = (sum_h / nd.max(1) as f64) as f32;
        Ok(stats)
    }

    /// M12's second constraint, over `passes` (numbered on from earlier calls in the
    /// frame, for the skip of settled edges): no detail edge longer than its limit
    /// ([`WrinkleParams::stretch_allowance`]). Pinned coarse vertices and held ones
    /// ([`Wrinkles::held`]) do not move; no vertex goes below its floor. `positions`
    /// follows every height it changes. Returns the edges it corrected.
    fn length_passes(
        &mut self,
        tess: &Tessellation,
        base: &Base<'_>,
        params: &WrinkleParams,
        passes: std::ops::Range<u32>,
        stats: &mut WrinkleStats,
    ) -> usize {
        let Base { ps, pn, .. } = *base;
        let mut corrected = 0;
        // Visits are counted in `u32`; a tessellation too large for that is looked at
        // in full in every pass.
        let n_edges = tess.detail_edges().len() as u32;
        let counted = u64::from(n_edges) * u64::from(passes.end) < u64::from(u32::MAX) && params.skip_settled_edges;
        for pass in passes {
            for (e, &[a, b]) in tess.detail_edges().iter().enumerate() {
                let (a, b) = (a as usize, b as usize);
                let visit = pass.wrapping_mul(n_edges).wrapping_add(e as u32 + 1);
                if counted && pass > 0 && self.changed_at[a].max(self.changed_at[b]) < visit - n_edges {
                    continue;
                }
                stats.length_checks += 1;
                if self.h[a] == self.h[b] && self.h[a] == 0.0 {
                    // Both on the base surface: the limit is at least the base length.
                    continue;
                }
                // Squared lengths: most edges fit (three in four on the long skirt), and
                // those need no square root. `positions` holds the displaced surface
                // while the passes change heights.
                let (pa, pb) = (self.positions[a], self.positions[b]);
                let base2 = self.base_len2[e];
                let (rest, over) = (self.rest_detail[e], 1.0 + params.stretch_allowance);
                let limit2 = if params.allowance_over_base {
                    (rest * rest).max(base2) * (over * over)
                } else {
                    let allowed = rest * over;
                    (allowed * allowed).max(base2)
                };
                if (pa - pb).norm_squared() <= limit2 * ((1.0 + 1e-5) * (1.0 + 1e-5)) {
                    continue;
                }
                let limit = limit2.sqrt();
                // Close the height gap until the edge fits: the higher end comes down and
                // the lower goes up by half each, or the lower by more where it is pushed
                // and still misses length (`WrinkleParams::pushed_lift_share`); a pinned
                // or floored end does not move, the other takes it all. Lowering only
                // the higher end would freeze valleys: eq. 10 never lifts a vertex that
                // is below a neighbour with less force, and the compressed-strip scene
                // stayed 15% short.
                let (hi, lo) = if self.h[a] >= self.h[b] { (a, b) } else { (b, a) };
                let other = self.positions[lo];
                let r = ps[hi] - other;
                let an = r.dot(&pn[hi]);
                let disc = an * an - r.norm_squared() + limit * limit;
                let fit = if disc >= 0.0 { -an + disc.sqrt() } else { self.h[lo] };
                let excess = (self.h[hi] - fit.max(self.h[lo])).max(0.0);
                let hi_fixed = self.held[hi] || params.pin_coarse && hi < tess.n_coarse();
                let lo_fixed = self.held[lo] || params.pin_coarse && lo < tess.n_coarse();
                let (down, up) = match (hi_fixed, lo_fixed) {
                    (true, true) => (0.0, 0.0),
                    (true, false) => (0.0, excess),
                    (false, true) => (excess, 0.0),
                    (false, false) => {
                        // A pushed lower end that still misses length rises by more.
                        let wants = if self.vf[lo] > 0.0 { self.dl_required[lo].max(0.0) } else { 0.0 };
                        let up = (0.5 * excess).max((params.pushed_lift_share * excess).min(wants));
                        (excess - up, up)
                    }
                };
                let new_hi = (self.h[hi] - down).max(base.floor_of(hi));
                // What the floor keeps the higher end from, the lower takes, unless held.
                let up = if self.held[lo] { up } else { up + (down - (self.h[hi] - new_hi)) };
                self.h[hi] = new_hi;
                self.h[lo] += up;
                self.positions[hi] = base.displaced(hi, &self.h);
                self.positions[lo] = base.displaced(lo, &self.h);
                self.changed_at[hi] = visit;
                self.changed_at[lo] = visit;
                corrected += 1;
            }
        }
        corrected
    }

    /// Applies the detail penetration clearances of this frame
    /// ([`nuno_refine::Penetration::clear`]): each vertex gets its lowered height (carried
    /// into the next frame, eq. 3) and its offset (this frame only). Call after
    /// [`Wrinkles::step`], before [`Wrinkles::shade`].
    pub fn apply_clearances(&mut self, surface: &PnSurface, clearances: &[Clearance]) -> Result<(), WrinkleError> {
        WrinkleError::check_len("PN surface", surface.positions.len(), self.h.len())?;
        check_finite("clearances", clearances.iter().flat_map(|c| [c.height_m, c.offset.x, c.offset.y, c.offset.z]))?;
        for c in clearances {
            let d = c.vertex as usize;
            if d >= self.h.len() {
                return Err(WrinkleError::Parameter {
                    name: "clearance vertex",
                    value: d as f64,
                    expected: "a detail vertex index",
                });
            }
            self.h[d] = c.height_m.max(0.0);
            self.positions[d] = surface.positions[d] + self.h[d] * surface.normals[d] + c.offset;
        }
        Ok(())
    }

    /// Shading normals for the current heights (M13, eqs. 13–14): the area-weighted
    /// normal of the displaced mesh blended with the PN normal by
    /// `α = min(h / h_normal, 1)`. Call after [`Wrinkles::step`].
    pub fn shade(&mut self, tess: &Tessellation, surface: &PnSurface, params: &WrinkleParams) {
        let _span = tracing::trace_span!("shading_normals").entered();
        let pn = &surface.normals;
        self.deform_normals.fill(Vec3::zeros());
        for tri in tess.indices() {
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            let m = (b - a).cross(&(c - a));
            for &i in tri {
                self.deform_normals[i as usize] += m;
            }
        }
        for d in 0..self.h.len() {
            let alpha = (self.h[d] / params.h_normal_m).min(1.0);
            let deform = self.deform_normals[d].try_normalize(1e-20).unwrap_or(pn[d]);
            self.normals[d] = (alpha * deform + (1.0 - alpha) * pn[d]).try_normalize(1e-20).unwrap_or(pn[d]);
        }
    }
}

/// The fold guard ([`WrinkleParams::min_area_ratio`]): the detail triangles each
/// vertex belongs to, and scratch for the triangles to look at again.
#[derive(Clone, Debug)]
struct FoldGuard {
    /// The detail triangles of each detail vertex.
    vertex_tris: Adjacency,
    /// Triangles to check in this pass, and the pass that last queued each.
    queue: Vec<u32>,
    next: Vec<u32>,
    queued_in: Vec<u32>,
}

/// Passes of the fold guard per frame. Lowering a triangle's corners can fold a
/// neighbour that shares one; the later passes look only at those neighbours. Measured
/// on the strip squeezed inside a trough 2 cm in radius (`tests/wrinkle_scenes.rs`):
/// 90 folded triangles without the guard, 4 after one pass, none after two (before
/// M12's allowance over the base, `WrinkleParams::allowance_over_base`). Since: 28
/// without the guard, and after 240 frames with 1 / 2 / 3 / 4 passes 9 / 2 / 3 / 0
/// (heights carry over frames, so fewer passes per frame need not leave fewer folds);
/// 8 leaves a margin, and a pass costs only the neighbours of what the last one
/// lowered.
const FOLD_PASSES: u32 = 8;

impl FoldGuard {
    fn new(tess: &Tessellation) -> FoldGuard {
        let mut lists = vec![Vec::new(); tess.n_detail()];
        for (t, tri) in tess.indices().iter().enumerate() {
            for &d in tri {
                lists[d as usize].push(t as u32);
            }
        }
        // Sized once: a pass queues each triangle at most once.
        let n = tess.indices().len();
        FoldGuard {
            vertex_tris: Adjacency::from_lists(&lists),
            queue: Vec::with_capacity(n),
            next: Vec::with_capacity(n),
            queued_in: vec![0; n],
        }
    }

    /// Lowers heights where a displaced triangle keeps less than `ratio` of its base
    /// area along the base normal, towards their floors (`floor_of` gives `None` for a
    /// vertex that does not move), by the largest common fraction that restores it. The
    /// first pass looks at every triangle, the next ones at the neighbours of those
    /// lowered. Returns (triangles lowered, triangles of the last pass too thin even at
    /// their floors, which are left as they are).
    fn run(
        &mut self,
        tess: &Tessellation,
        mut surface: Displaced<'_>,
        ratio: f32,
        floor_of: impl Fn(usize) -> Option<f32>,
    ) -> (usize, usize) {
        let tris = tess.indices();
        let (mut unfolded, mut at_floor) = (0, 0);
        self.queued_in.fill(0);
        self.queue.clear();
        self.queue.extend(0..tris.len() as u32);
        for pass in 1..=FOLD_PASSES {
            self.next.clear();
            at_floor = 0;
            for &t in &self.queue {
                let corners = tris[t as usize].map(|d| d as usize);
                // On its base surface (every height 0) a triangle keeps its whole area,
                // so it is upright: skipped without its two cross products (`table1`'s
                // deformation stage 2.29 → 2.21 ms, median of five alternating runs).
                if corners.iter().all(|&d| surface.h[d] == 0.0) {
                    continue;
                }
                match surface.unfold(corners, ratio, &floor_of) {
                    Unfold::Upright => continue,
                    Unfold::AtFloors => {
                        at_floor += 1;
                        continue;
                    }
                    Unfold::Lowered => unfolded += 1,
                }
                // Its neighbours through each corner, once per pass, in index order.
                for d in corners {
                    for &n in self.vertex_tris.of(d) {
                        if n != t && self.queued_in[n as usize] != pass {
                            self.queued_in[n as usize] = pass;
                            self.next.push(n);
                        }
                    }
                }
            }
            if self.next.is_empty() {
                break;
            }
            self.next.sort_unstable();
            std::mem::swap(&mut self.queue, &mut self.next);
        }
        (unfolded, at_floor)
    }
}

/// The surface the heights displace: `P_smoothed`, its normals `n_i` and the
/// penetration floors (empty: none).
#[derive(Clone, Copy)]
struct Base<'a> {
    ps: &'a [Vec3],
    pn: &'a [Vec3],
    floor: &'a [f32],
}

impl Base<'_> {
    /// Detail vertex `d`'s penetration floor (m; 0 without floors).
    fn floor_of(&self, d: usize) -> f32 {
        if self.floor.is_empty() { 0.0 } else { self.floor[d] }
    }

    /// Detail vertex `d` displaced by its height in `h`: `P_smoothed + h n_i`.
    fn displaced(&self, d: usize, h: &[f32]) -> Vec3 {
        self.ps[d] + h[d] * self.pn[d]
    }
}

/// The displaced surface the fold guard edits: PN positions and normals, heights, and
/// the displaced positions `ps + h pn` kept in step with the heights.
struct Displaced<'a> {
    ps: &'a [Vec3],
    pn: &'a [Vec3],
    h: &'a mut [f32],
    positions: &'a mut [Vec3],
}

/// What the fold guard did to one triangle.
enum Unfold {
    /// Thick enough (or folded on its base already): untouched.
    Upright,
    /// Lowered until thick enough.
    Lowered,
    /// Too thin even with its corners at their floors: untouched.
    AtFloors,
}

impl Displaced<'_> {
    fn unfold(&mut self, [a, b, c]: [usize; 3], ratio: f32, floor_of: &impl Fn(usize) -> Option<f32>) -> Unfold {
        let (ps, pn, p) = (self.ps, self.pn, &self.positions);
        let Some(base) = facing_base(ps, pn, [a, b, c]) else { return Unfold::Upright };
        let target = ratio * base.norm_squared();
        if area_along(p, [a, b, c], base) >= target || !(target > 0.0) {
            return Unfold::Upright;
        }
        let high = [a, b, c].map(|d| self.h[d]);
        let low = [a, b, c].map(|d| floor_of(d).map_or(self.h[d], |f| f.min(self.h[d])));
        let thick = |hs: [f32; 3]| {
            let [pa, pb, pc] = [(a, hs[0]), (b, hs[1]), (c, hs[2])].map(|(d, h)| ps[d] + h * pn[d]);
            area_along(&[pa, pb, pc], [0, 1, 2], base) >= target
        };
        if high == low || !thick(low) {
            return Unfold::AtFloors;
        }
        // Heights on the way down: h(s) = f + s (h − f), from s = 1 (as they are) to 0
        // (at the floors, thick enough). The area is quadratic in s, so it crosses the
        // target once between; bisection to a thousandth of the heights' span.
        let mix = |s: f32| [0, 1, 2].map(|k| low[k] + s * (high[k] - low[k]));
        let (mut lo, mut hi) = (0.0f32, 1.0f32);
        for _ in 0..10 {
            let mid = 0.5 * (lo + hi);
            if thick(mix(mid)) { lo = mid } else { hi = mid }
        }
        for (d, h) in [a, b, c].into_iter().zip(mix(lo)) {
            self.h[d] = h;
            self.positions[d] = ps[d] + h * pn[d];
        }
        Unfold::Lowered
    }
}

/// Detail triangles of `positions` folded over their PN base: displaced area along the
/// base triangle's normal negative, where that base faces its PN normals. A quality
/// measure of the displaced surface (a folded triangle turns its back, and the surface
/// crosses itself there); see [`WrinkleParams::min_area_ratio`].
pub fn folded_triangles(tess: &Tessellation, surface: &PnSurface, positions: &[Vec3]) -> usize {
    let (ps, pn) = (&surface.positions, &surface.normals);
    tess.indices()
        .iter()
        .filter(|tri| {
            let tri = tri.map(|d| d as usize);
            facing_base(ps, pn, tri).is_some_and(|base| area_along(positions, tri, base) < 0.0)
        })
        .count()
}

/// The base (PN) triangle's area normal `(b − a) × (c − a)`, where it faces the sum of
/// its PN normals; `None` where the PN patch itself folds there.
fn facing_base(ps: &[Vec3], pn: &[Vec3], [a, b, c]: [usize; 3]) -> Option<Vec3> {
    let base = (ps[b] - ps[a]).cross(&(ps[c] - ps[a]));
    (base.dot(&(pn[a] + pn[b] + pn[c])) > 0.0).then_some(base)
}

/// Twice the area of triangle `[a, b, c]` of `p`, along `normal` (times its length).
fn area_along(p: &[Vec3], [a, b, c]: [usize; 3], normal: Vec3) -> f32 {
    (p[b] - p[a]).cross(&(p[c] - p[a])).dot(&normal)
}

fn check_finite(what: &'static str, values: impl Iterator<Item = f32>) -> Result<(), WrinkleError> {
    for (i, v) in values.enumerate() {
        if !v.is_finite() {
            return Err(WrinkleError::NotFinite { what, index: i });
        }
    }
    Ok(())
}
