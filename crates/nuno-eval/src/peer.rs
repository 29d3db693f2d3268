//! A full simulation of the garment beside nuno's method (design.md's evaluation
//! reference): the same garment on the same body and clip, its own mesh (or that mesh
//! subdivided) simulated whole by a cloth solver nobody here wrote, `rapier-cloth-core`
//! (XPBD: edge-length and dihedral constraints, area masses), with contacts against the
//! body parts nuno's garment collides with. nuno simulates a few hundred particles and
//! builds the visible surface geometrically; the peer simulates every vertex it shows.
//! Both are measured the same way on their visible surfaces, frame by frame: how deep
//! they go into those body parts (the exact oracle), how far their edges stretch past
//! their rest lengths, their area and mean curvature, and the time per frame on one
//! core (`docs/peer.md`).
//!
//! The peer runs as its crate ships it (stretch compliance 0, bending 1e-4, damping
//! 0.1/s, 8 iterations per substep), with nuno's friction and detail margin. Its
//! contacts are planes at the closest body point of every particle within
//! [`CONTACT_REACH_M`] of the skin, found once per substep by the exact oracle (fitted
//! to the substep's body) and kept through the substep's iterations. Its garment
//! vertices near nuno's attached particles are pinned to the body, carried with it.
//! Cloth–cloth contact is off in both.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::Context as _;
use nuno::mesh::Vec3;
use nuno::proximity::{Anchor, BodySurface, BodyView, Oracle, closest_point_on_triangle};
use nuno::refine::{PnSurface, Tessellation, TessellationParams};
use nuno::{GarmentSpec, MotionSource, Scene, SceneParams, Stage};
use rapier_cloth_core as peer;

use crate::{cmu_clip, makehuman_garment};

/// Particles get a contact plane within this distance (m) of the skin, beyond the
/// peer's particle radius: more than a substep's travel of the fastest cloth.
const CONTACT_REACH_M: f32 = 0.01;

/// The peer's particle radius at the body (m): nuno's detail margin
/// (`PenetrationParams::margin_m`), against the peer's default 5 mm.
const CONTACT_RADIUS_M: f32 = 0.002;

/// Friction at the body, as nuno's default (`SimParams::friction`).
const FRICTION: f32 = 0.4;

/// A run whose 99th percentile edge strain passes this (a share) has torn, and ends
/// there: the peer's cloth does not come back from it (the pants in the blend-in: 1%
/// of edges past 100% within a frame, then the whole mesh past 400%).
const TORN_P99_STRAIN: f32 = 1.0;

/// Garment vertices within this distance (m) of an attached cage particle at rest are
/// pinned to the body in the peer's run: the band nuno's attachment holds.
const PIN_REACH_M: f32 = 0.012;

fn to_peer(v: Vec3) -> peer::Vec3 {
    peer::Vec3::new(v.x, v.y, v.z)
}

fn from_peer(v: peer::Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// The body as the peer's contact source: it moves from `before` to `after` over the
/// frame and stands at `now` in the current substep, where the oracle is fitted.
struct BodyContacts<'a> {
    surface: &'a BodySurface,
    oracle: Oracle,
    before: Vec<Vec3>,
    after: Vec<Vec3>,
    now: Vec<Vec3>,
    frame_s: f32,
    /// Pinned particles get no contacts (the peer rejects a pinned particle held
    /// inside).
    pinned: Vec<bool>,
    /// This substep's contacts, kept through its iterations.
    found: Vec<peer::Contact>,
    queries: u64,
    /// Time spent fitting the oracle and finding contacts (s).
    busy_s: f64,
}

impl BodyContacts<'_> {
    /// A new frame: the body moves from where it was to `after`.
    fn next_frame(&mut self, after: &[Vec3]) {
        std::mem::swap(&mut self.before, &mut self.after);
        self.after.clear();
        self.after.extend_from_slice(after);
    }

    /// Moves the body, and the oracle with it, to `blend` of the way through the
    /// frame. (The oracle fitted once a frame, at its end, and the closest points
    /// refined on the blended body around its answer, let the skirt through: 73.5 mm
    /// deep against 0.9 mm, the body moving up to 3 cm a frame in the blend-in.)
    fn set_blend(&mut self, blend: f32) {
        let started = Instant::now();
        self.now.clear();
        self.now.extend(self.before.iter().zip(&self.after).map(|(a, b)| a + blend * (b - a)));
        self.oracle.refit(&self.now);
        self.busy_s += started.elapsed().as_secs_f64();
    }

    /// The contact plane of a particle at `q` within reach of the body, if any.
    fn contact(&mut self, i: usize, q: Vec3, radius: f32) -> Option<peer::Contact> {
        let a = self.oracle.query(q);
        self.queries += 1;
        (a.inside || a.distance <= radius + CONTACT_REACH_M).then(|| self.plane(i, q, &a))
    }

    /// The plane of answer `a` for particle `i` at `q`: its normal from the body to
    /// the particle's side, moving with the body there.
    fn plane(&self, i: usize, q: Vec3, a: &nuno::proximity::OracleAnswer) -> peer::Contact {
        let tri = self.surface.triangles()[a.triangle as usize];
        let [x, y, z] = tri.map(|v| self.now[v as usize]);
        let face = (y - x).cross(&(z - x)).try_normalize(1e-12).unwrap_or(Vec3::y());
        let away = if a.inside { a.closest - q } else { q - a.closest };
        let normal = away.try_normalize(1e-7).unwrap_or(face);
        let bary = closest_point_on_triangle(a.closest, x, y, z).bary;
        let velocity = tri
            .iter()
            .zip(bary)
            .map(|(&v, w)| w * (self.after[v as usize] - self.before[v as usize]) / self.frame_s)
            .sum::<Vec3>();
        peer::Contact {
            key: peer::ContactKey { particle: i as u32, external: 0, feature: a.triangle },
            normal: to_peer(normal),
            point: to_peer(a.closest),
            surface_velocity: to_peer(velocity),
            friction: FRICTION,
        }
    }
}

impl peer::ContactSource for BodyContacts<'_> {
    fn contacts(
        &mut self,
        _previous: &[peer::Vec3],
        positions: &[peer::Vec3],
        radius: peer::Real,
        stage: peer::ContactStage,
        out: &mut Vec<peer::Contact>,
    ) -> Result<(), peer::ClothError> {
        // The planes found at the substep's start hold through its iterations (the
        // cloth moves millimetres within a substep, the reach is a centimetre).
        let started = Instant::now();
        if stage != peer::ContactStage::Iteration {
            self.found.clear();
            for (i, &p) in positions.iter().enumerate() {
                if !self.pinned[i]
                    && let Some(c) = self.contact(i, from_peer(p), radius)
                {
                    self.found.push(c);
                }
            }
        }
        out.extend_from_slice(&self.found);
        self.busy_s += started.elapsed().as_secs_f64();
        Ok(())
    }
}

/// One measured frame of either method.
#[derive(Clone, Copy, Debug, Default)]
struct Frame {
    ms: f64,
    /// Of `ms`, the time spent on the body: nuno's proximity, collision and detail
    /// penetration stages; the peer's contact source (the oracle's fits and queries).
    contact_ms: f64,
    deepest_mm: f32,
    /// Vertices deeper than 2 mm.
    deep: usize,
    /// Largest edge strain past rest (a share).
    max_strain: f32,
    /// The 99th percentile of edge strain (a share).
    p99_strain: f32,
    /// Edges stretched more than 10% past rest, a share of all.
    over_10pct: f64,
    /// Surface area over the rest area.
    area_ratio: f64,
    /// Mean absolute mean curvature (1/m): `½ Σ |θ_e| ℓ_e` over interior edges (θ the
    /// dihedral angle, ℓ the length), over the area. How folded the surface is, in a
    /// form that converges with resolution.
    mean_curvature: f64,
}

/// A visible surface's fixed topology: its triangles, its edges with their rest
/// lengths, the pairs of triangles across each interior edge, its rest area.
struct Shape {
    triangles: Vec<[u32; 3]>,
    edges: Vec<[u32; 2]>,
    rest: Vec<f32>,
    /// (triangle, triangle, edge end, edge end).
    hinges: Vec<[u32; 4]>,
    rest_area: f64,
}

impl Shape {
    /// The rest area comes from the rest lengths (Heron's formula), so each method is
    /// measured against its own rest.
    fn new(triangles: Vec<[u32; 3]>, edges: Vec<[u32; 2]>, rest: Vec<f32>) -> anyhow::Result<Shape> {
        let key = |a: u32, b: u32| (a.min(b), a.max(b));
        let rest_of: std::collections::HashMap<_, _> =
            edges.iter().zip(&rest).map(|(&[a, b], &r)| (key(a, b), f64::from(r))).collect();
        let mut rest_area = 0.0;
        for &[a, b, c] in &triangles {
            let l = [key(a, b), key(b, c), key(c, a)].map(|k| rest_of.get(&k).copied());
            let [Some(x), Some(y), Some(z)] = l else {
                anyhow::bail!("triangle {a}-{b}-{c}: an edge without a rest length")
            };
            let s = 0.5 * (x + y + z);
            rest_area += (s * (s - x) * (s - y) * (s - z)).max(0.0).sqrt();
        }
        let mut by_edge = std::collections::HashMap::new();
        let mut hinges = Vec::new();
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                match by_edge.remove(&key(a, b)) {
                    Some(other) => hinges.push([other, t as u32, a, b]),
                    None => {
                        by_edge.insert(key(a, b), t as u32);
                    }
                }
            }
        }
        Ok(Shape { triangles, edges, rest, hinges, rest_area })
    }
}

/// A triangle's area (m²) and unit normal (zero where degenerate).
fn area_normal(p: &[Vec3], [a, b, c]: [u32; 3]) -> (f32, Vec3) {
    let n = (p[b as usize] - p[a as usize]).cross(&(p[c as usize] - p[a as usize]));
    let twice = n.norm();
    (0.5 * twice, if twice > 0.0 { n / twice } else { Vec3::zeros() })
}

/// Depth, stretch, area and curvature of a visible surface at `positions` (depth by
/// `oracle`); `scratch` holds per-edge strains and per-triangle normals between calls.
fn measure(oracle: &Oracle, positions: &[Vec3], shape: &Shape, scratch: &mut (Vec<f32>, Vec<Vec3>)) -> Frame {
    let mut f = shape_stats(positions, shape, scratch);
    measure_depth(oracle, positions, &mut f);
    f
}

/// The depth part of [`measure`], into `f`.
fn measure_depth(oracle: &Oracle, positions: &[Vec3], f: &mut Frame) {
    for &p in positions {
        let a = oracle.query(p);
        if a.inside {
            f.deepest_mm = f.deepest_mm.max(1e3 * a.distance);
            f.deep += usize::from(a.distance > 0.002);
        }
    }
}

/// The stretch, area and curvature part of [`measure`].
fn shape_stats(positions: &[Vec3], shape: &Shape, (strains, normals): &mut (Vec<f32>, Vec<Vec3>)) -> Frame {
    let mut f = Frame::default();
    strains.clear();
    strains.extend(
        shape
            .edges
            .iter()
            .zip(&shape.rest)
            .map(|(&[a, b], &r)| (positions[a as usize] - positions[b as usize]).norm() / r - 1.0),
    );
    f.over_10pct = strains.iter().filter(|&&s| s > 0.1).count() as f64 / strains.len().max(1) as f64;
    strains.sort_by(f32::total_cmp);
    f.max_strain = strains.last().copied().unwrap_or(0.0);
    f.p99_strain = strains.get(strains.len() * 99 / 100).copied().unwrap_or(0.0);
    normals.clear();
    let mut area = 0.0;
    for &t in &shape.triangles {
        let (a, n) = area_normal(positions, t);
        area += f64::from(a);
        normals.push(n);
    }
    let mut curvature = 0.0;
    for &[t, u, a, b] in &shape.hinges {
        let cos = normals[t as usize].dot(&normals[u as usize]).clamp(-1.0, 1.0);
        curvature += 0.5 * f64::from(cos.acos() * (positions[a as usize] - positions[b as usize]).norm());
    }
    f.area_ratio = area / shape.rest_area.max(1e-12);
    f.mean_curvature = curvature / area.max(1e-12);
    f
}

/// The garment subdivided by its PN surface at rest, `segments` per edge (1: its own
/// mesh, quads split): its positions and its shape, at rest there.
fn subdivided(mesh: &nuno::mesh::PolyMesh, segments: u32) -> anyhow::Result<(Vec<Vec3>, Shape)> {
    let tess = Tessellation::new(mesh, TessellationParams { segments, ..Default::default() })?;
    let (mut normals, mut pn) = (Vec::new(), PnSurface::default());
    tess.coarse_normals(&mesh.positions, &mut normals);
    tess.evaluate(&mesh.positions, &normals, &mut pn)?;
    let edges = tess.detail_edges().to_vec();
    let p = &pn.positions;
    let rest = edges.iter().map(|&[a, b]| (p[a as usize] - p[b as usize]).norm()).collect();
    let shape = Shape::new(tess.indices().to_vec(), edges, rest)?;
    Ok((pn.positions, shape))
}

/// A run's measured frames, summarised.
#[derive(Clone, Debug, Default)]
struct Summary {
    label: String,
    /// The chart's name for it.
    short: String,
    vertices: usize,
    frames: usize,
    ms: f64,
    contact_ms: f64,
    deepest_mm: f32,
    frames_deeper_2mm: usize,
    vertices_deeper_2mm: f64,
    max_strain: f32,
    /// Frame means of: the 99th percentile edge strain, the share of edges stretched
    /// more than 10%, the area ratio, the mean curvature.
    p99_strain: f64,
    over_10pct: f64,
    area_ratio: f64,
    mean_curvature: f64,
    /// Why the run ended early, if it did.
    failed: Option<String>,
}

fn summarise(label: (String, String), vertices: usize, frames: &[Frame], failed: Option<String>) -> Summary {
    let n = frames.len().max(1);
    let (label, short) = label;
    Summary {
        label,
        short,
        vertices,
        frames: frames.len(),
        ms: frames.iter().map(|f| f.ms).sum::<f64>() / n as f64,
        contact_ms: frames.iter().map(|f| f.contact_ms).sum::<f64>() / n as f64,
        deepest_mm: frames.iter().map(|f| f.deepest_mm).fold(0.0, f32::max),
        frames_deeper_2mm: frames.iter().filter(|f| f.deep > 0).count(),
        vertices_deeper_2mm: frames.iter().map(|f| f.deep as f64).sum::<f64>() / n as f64,
        max_strain: frames.iter().map(|f| f.max_strain).fold(0.0, f32::max),
        p99_strain: frames.iter().map(|f| f64::from(f.p99_strain)).sum::<f64>() / n as f64,
        over_10pct: frames.iter().map(|f| f.over_10pct).sum::<f64>() / n as f64,
        area_ratio: frames.iter().map(|f| f.area_ratio).sum::<f64>() / n as f64,
        mean_curvature: frames.iter().map(|f| f.mean_curvature).sum::<f64>() / n as f64,
        failed,
    }
}

/// Runs nuno and the peer on `garment` over CMU 02_01 for `seconds` after the
/// blend-in, the peer at each of `levels` (segments per garment edge) with each of
/// `substeps` per frame; writes `peer.md`, `peer.csv` and the chart `peer.svg` to `out`.
pub(crate) fn run(out: &Path, garment: &str, seconds: f64, levels: &[u32], substeps: &[u32]) -> anyhow::Result<()> {
    anyhow::ensure!(seconds > 0.0 && seconds.is_finite(), "--seconds {seconds}: must be positive");
    anyhow::ensure!(levels.iter().all(|&l| (1..=8).contains(&l)), "--levels {levels:?}: each in 1..=8");
    anyhow::ensure!(substeps.iter().all(|&s| (1..=256).contains(&s)), "--substeps {substeps:?}: each in 1..=256");
    std::fs::create_dir_all(out)?;
    let frames = Frames::after_blend_in(seconds);
    let mut rows = nuno_run(garment, frames)?.to_vec();
    eprintln!("{rows:?}");
    for &level in levels {
        for &n in substeps {
            rows.push(peer_run(garment, frames, level, n)?);
            eprintln!("{:?}", rows.last());
        }
    }
    let (mut md, csv) = table(&rows);
    writeln!(
        md,
        "\n{garment} on CMU 02_01, {seconds} s after the 1 s blend-in (frames measured after it). Times per frame on one core: the garment's stages (nuno: coarse and surface; the peer: its solver, its contact queries and the oracle's refits), and of that the body (nuno: proximity, collision and detail penetration; the peer: the oracle's refit every substep and its queries); the machine is shared, so compare rows of one table. Depth by the exact oracle of the body parts nuno's garment collides with (the peer's contacts come from the same parts). Strain and area against each method's own rest: the peer's mesh at rest, nuno's detail surface on the PN surface of its cage at rest. Mean curvature: half the sum over interior edges of dihedral angle times length, over the area (frame means)."
    )?;
    std::fs::write(out.join("peer.md"), md)?;
    std::fs::write(out.join("peer.csv"), csv)?;
    chart(&out.join("peer.svg"), garment, &rows)
}

/// One column of the tables: its Markdown and CSV headers, and a run's cells in each.
type Column = (&'static str, &'static str, fn(&Summary) -> (String, String));

/// The columns after the method's name.
const COLUMNS: [Column; 12] = [
    ("visible vertices", "visible_vertices", |r| (r.vertices.to_string(), r.vertices.to_string())),
    ("ms per frame", "ms_per_frame", |r| (format!("{:.1}", r.ms), format!("{:.2}", r.ms))),
    ("of which the body", "body_ms_per_frame", |r| (format!("{:.1}", r.contact_ms), format!("{:.2}", r.contact_ms))),
    ("deepest vertex", "deepest_mm", |r| (format!("{:.1} mm", r.deepest_mm), format!("{:.2}", r.deepest_mm))),
    ("frames with a vertex > 2 mm", "frames_deeper_2mm", |r| {
        (r.frames_deeper_2mm.to_string(), r.frames_deeper_2mm.to_string())
    }),
    ("vertices > 2 mm per frame", "vertices_deeper_2mm_per_frame", |r| {
        (format!("{:.1}", r.vertices_deeper_2mm), format!("{:.2}", r.vertices_deeper_2mm))
    }),
    ("peak edge strain", "peak_edge_strain_pct", |r| pct(r.max_strain.into(), 1)),
    ("99th percentile edge strain", "p99_edge_strain_pct", |r| pct(r.p99_strain, 1)),
    ("edges stretched > 10%", "edges_over_10pct_pct", |r| pct(r.over_10pct, 2)),
    ("area / rest area", "area_ratio", |r| (format!("{:.3}", r.area_ratio), format!("{:.4}", r.area_ratio))),
    ("mean curvature", "mean_curvature_per_m", |r| {
        (format!("{:.1} /m", r.mean_curvature), format!("{:.3}", r.mean_curvature))
    }),
    ("frames", "frames", |r| (r.frames.to_string(), r.frames.to_string())),
];

/// A share as a percentage: `digits` decimals in Markdown, one more in CSV.
fn pct(share: f64, digits: usize) -> (String, String) {
    (format!("{:.*}%", digits, 100.0 * share), format!("{:.*}", digits + 1, 100.0 * share))
}

/// The runs as a Markdown table and a CSV file (names and failures quoted). A run that
/// measured no frame has dashes for figures, and says why.
fn table(rows: &[Summary]) -> (String, String) {
    let mut md = format!("| method | {} | ended early |\n|---|", COLUMNS.map(|c| c.0).join(" | "));
    md.push_str(&"---|".repeat(COLUMNS.len() + 1));
    md.push('\n');
    let mut csv = format!("method,{},failed\n", COLUMNS.map(|c| c.1).join(","));
    for r in rows {
        let cells = COLUMNS.map(|c| (c.2)(r));
        let shown = |k: usize, cell: &str| {
            if r.frames == 0 && k != 0 && k + 1 != COLUMNS.len() { "–".to_string() } else { cell.to_string() }
        };
        let md_cells: Vec<String> = cells.iter().enumerate().map(|(k, c)| shown(k, &c.0)).collect();
        let why = r.failed.as_deref().unwrap_or("");
        md.push_str(&format!("| {} | {} | {why} |\n", r.label, md_cells.join(" | ")));
        let quoted = |t: &str| format!("\"{}\"", t.replace('"', "\"\""));
        let csv_cells: Vec<&str> = cells.iter().map(|c| c.1.as_str()).collect();
        csv.push_str(&format!("{},{},{}\n", quoted(&r.label), csv_cells.join(","), quoted(why)));
    }
    (md, csv)
}

/// Time per frame against the share of stretched edges and against the mean curvature,
/// a point per run that finished (nuno filled, the peer hollow).
fn chart(path: &Path, garment: &str, rows: &[Summary]) -> anyhow::Result<()> {
    use plotters::prelude::*;
    let rows: Vec<&Summary> = rows.iter().filter(|r| r.frames > 0).collect();
    let title = format!(
        "{garment} on CMU 02_01: nuno (filled) beside a full simulation by rapier-cloth-core XPBD (hollow; ×segments per garment edge, substeps per frame); time per frame on one core (log); dashed: 60 and 30 fps budgets"
    );
    let (root, body) = crate::titled_svg(path, (1500, 600), &title, 14)?;
    let ms_max = rows.iter().map(|r| r.ms).fold(40.0f64, f64::max) * 1.5;
    let ms_min = rows.iter().map(|r| r.ms).fold(f64::INFINITY, f64::min).min(5.0) * 0.8;
    type Measure = fn(&Summary) -> f64;
    let panels: [(&str, Measure); 2] = [
        ("visible edges stretched more than 10% past rest (%, frame mean)", |r| 100.0 * r.over_10pct),
        ("mean curvature of the visible surface (1/m, frame mean)", |r| r.mean_curvature),
    ];
    for (panel, (label, value)) in body.split_evenly((1, 2)).iter().zip(panels) {
        let y_max = rows.iter().map(|r| value(r)).fold(1.0f64, f64::max) * 1.3;
        let mut chart = crate::time_chart(panel, label, (ms_min, ms_max), y_max)?;
        for r in &rows {
            let at = (r.ms, value(r));
            let (c, ours) = if r.short.starts_with("nuno") {
                (RGBColor(200, 80, 40), true)
            } else {
                (RGBColor(40, 90, 200), false)
            };
            let style = if ours { c.filled() } else { c.stroke_width(2) };
            chart.draw_series(std::iter::once(Circle::new(at, 5, style)))?;
            chart.draw_series(std::iter::once(Text::new(
                r.short.clone(),
                (at.0 * 1.03, at.1 + y_max * 0.012),
                ("sans-serif", 11).into_font(),
            )))?;
        }
    }
    root.present()?;
    Ok(())
}

/// How many 1/60 s frames a run steps, and from which one on it measures them.
#[derive(Clone, Copy, Debug)]
struct Frames {
    total: usize,
    measured_from: usize,
}

impl Frames {
    /// `seconds` of the clip after the scene's blend-in, measured.
    fn after_blend_in(seconds: f64) -> Frames {
        let blend = (f64::from(SceneParams::default().blend_in_s) * 60.0).round() as usize;
        Frames { total: blend + (seconds * 60.0).round() as usize, measured_from: blend }
    }
}

/// nuno's default pipeline on the garment: its detail surface measured per frame, and
/// in the same run its PN surface before wrinkles and pushes (`h = 0`: the coarse
/// stages and PN only, timed so).
fn nuno_run(garment: &str, frames: Frames) -> anyhow::Result<[Summary; 2]> {
    let body = nuno::assets::default_body()?;
    let spec = GarmentSpec::new(garment, makehuman_garment(garment)?);
    let params = SceneParams::default();
    let mut scene =
        Scene::new(body, MotionSource::Retargeted(cmu_clip("02_01")?, Default::default()), vec![spec], params)?;
    let coarse = [Stage::Proximity, Stage::Follow, Stage::Integrate, Stage::Collide];
    let surface = [Stage::Surface, Stage::Penetration, Stage::Wrinkle, Stage::Normals];
    let (shape, vertices) = {
        let ds = scene.garments()[0].detail_surface().context("the surface stage is on")?;
        let tess = ds.tessellation();
        let rest = ds.wrinkles().detail_rest_lengths().to_vec();
        (Shape::new(tess.indices().to_vec(), tess.detail_edges().to_vec(), rest)?, ds.positions().len())
    };
    let labels = [
        ("nuno (defaults: the paper's cage density, 6 segments)".to_owned(), "nuno".to_owned()),
        ("nuno's PN surface, before wrinkles and pushes (h = 0), the same run".to_owned(), "nuno, h = 0".to_owned()),
    ];
    let mut scratch = Default::default();
    let (mut measured, mut flat) = (Vec::new(), Vec::new());
    let (mut shown, mut base) = (Vec::new(), Vec::new());
    let ms = |st: &nuno::FrameStats, stages: &[Stage]| stages.iter().map(|&s| st.stage_s(s)).sum::<f64>() * 1e3;
    let mut failed = None;
    for f in 0..frames.total {
        let st = match scene.step(1.0 / 60.0) {
            Ok(st) => st,
            Err(e) => {
                failed = Some(format!("frame {f}: {e}"));
                break;
            }
        };
        if f < frames.measured_from {
            continue;
        }
        let ds = scene.garments()[0].detail_surface().context("surface")?;
        // Copied, as the oracle borrows the scene: into buffers kept across frames.
        shown.clear();
        shown.extend_from_slice(ds.positions());
        base.clear();
        base.extend_from_slice(&ds.pn().positions);
        let oracle = scene.region_oracle(0);
        let mut m = measure(oracle, &shown, &shape, &mut scratch);
        m.ms = ms(&st, &coarse) + ms(&st, &surface);
        m.contact_ms = ms(&st, &[Stage::Proximity, Stage::Collide, Stage::Penetration]);
        measured.push(m);
        let mut m = measure(oracle, &base, &shape, &mut scratch);
        m.ms = ms(&st, &coarse) + ms(&st, &[Stage::Surface]);
        m.contact_ms = ms(&st, &[Stage::Proximity, Stage::Collide]);
        flat.push(m);
    }
    let [ours, pn] = labels;
    Ok([summarise(ours, vertices, &measured, failed.clone()), summarise(pn, vertices, &flat, failed)])
}

/// The peer at `segments` per garment edge, `substeps` per frame.
fn peer_run(garment: &str, frames: Frames, segments: u32, substeps: u32) -> anyhow::Result<Summary> {
    let mesh = makehuman_garment(garment)?;
    let body = nuno::assets::default_body()?;
    // The scene poses the body; its garment says where nuno attaches it.
    let spec = GarmentSpec { surface: None, ..GarmentSpec::new(garment, mesh.clone()) };
    let params = SceneParams::default();
    let mut scene =
        Scene::new(body, MotionSource::Retargeted(cmu_clip("02_01")?, Default::default()), vec![spec], params)?;
    let (positions, shape) = subdivided(&mesh, segments)?;
    let mut scratch = Default::default();
    let label = (
        format!("rapier-cloth-core XPBD, the garment at {segments} segment(s) per edge, {substeps} substeps"),
        format!("peer ×{segments}, {substeps}"),
    );
    // Pins: vertices near an attached cage particle, anchored on the rest body.
    let surface = scene.garments()[0].collision_surface.clone();
    let rest_body = scene.body_positions().to_vec();
    let cage = scene.garments()[0].positions();
    let attached: Vec<Vec3> = scene.garments()[0].attached().iter().map(|&(i, _)| cage[i as usize]).collect();
    let rest_oracle = Oracle::new(&surface, &rest_body)?;
    let view = BodyView::still(&rest_body);
    let pins: Vec<(u32, Anchor)> = positions
        .iter()
        .enumerate()
        .filter(|(_, p)| attached.iter().any(|a| (*a - **p).norm() < PIN_REACH_M))
        .map(|(i, &p)| {
            let a = rest_oracle.query(p);
            let [x, y, z] = surface.triangles()[a.triangle as usize].map(|v| rest_body[v as usize]);
            let bary = closest_point_on_triangle(p, x, y, z).bary;
            (i as u32, Anchor::record(&surface, &view, a.triangle, bary, p))
        })
        .collect();
    anyhow::ensure!(!pins.is_empty(), "{garment}: no garment vertex near an attached particle to pin");
    let mut pinned = vec![false; positions.len()];
    for &(i, _) in &pins {
        pinned[i as usize] = true;
    }
    let cloth_mesh = peer::ClothMesh::new(positions.iter().map(|&p| to_peer(p)).collect(), shape.triangles.clone())
        .map_err(|e| anyhow::anyhow!("{garment} at {segments} segments as the peer's mesh: {e:?}"))?;
    let material = peer::ClothMaterial { friction: FRICTION, contact_radius: CONTACT_RADIUS_M, ..Default::default() };
    let mut cloth =
        peer::Cloth::new(cloth_mesh, material).map_err(|e| anyhow::anyhow!("the peer's cloth of {garment}: {e:?}"))?;
    let mut solver = peer::Solver::new();
    let settings = peer::SolverSettings::default();
    let h = 1.0 / (60.0 * substeps as f32);
    let gravity = peer::Vec3::new(0.0, -9.81, 0.0);
    let mut source = BodyContacts {
        surface: &surface,
        // Refitted to the body of each substep.
        oracle: rest_oracle,
        before: rest_body.clone(),
        after: rest_body.clone(),
        now: Vec::new(),
        frame_s: 1.0 / 60.0,
        pinned,
        found: Vec::new(),
        queries: 0,
        busy_s: 0.0,
    };
    let (mut measured, mut now) = (Vec::new(), Vec::new());
    for f in 0..frames.total {
        scene.step(1.0 / 60.0)?;
        let (started, busy_before) = (Instant::now(), source.busy_s);
        source.next_frame(scene.body_positions());
        for k in 1..=substeps {
            source.set_blend(k as f32 / substeps as f32);
            let view = BodyView::still(&source.now);
            for (i, a) in &pins {
                cloth.pin(*i, to_peer(a.place(&surface, &view))).map_err(|e| anyhow::anyhow!("pin {i}: {e:?}"))?;
            }
            if let Err(e) = solver.step_with_contacts(&mut cloth, h, gravity, &settings, &[], &mut source) {
                let why = format!("frame {f}, substep {k}: {e:?}");
                return Ok(summarise(label, positions.len(), &measured, Some(why)));
            }
        }
        let ms = started.elapsed().as_secs_f64() * 1e3;
        now.clear();
        now.extend(cloth.positions().iter().map(|&p| from_peer(p)));
        // The peer reports no failure of its own when contacts tear the cloth apart.
        let mut m = shape_stats(&now, &shape, &mut scratch);
        if !(m.p99_strain <= TORN_P99_STRAIN) {
            let why = format!("torn apart in frame {f}: 1% of its edges past {:.0}% strain", 100.0 * m.p99_strain);
            return Ok(summarise(label, positions.len(), &measured, Some(why)));
        }
        if f < frames.measured_from {
            continue;
        }
        measure_depth(scene.region_oracle(0), &now, &mut m);
        m.ms = ms;
        m.contact_ms = (source.busy_s - busy_before) * 1e3;
        measured.push(m);
    }
    eprintln!(
        "peer, {segments} segment(s), {substeps} substeps: {} contact queries a frame",
        source.queries / frames.total.max(1) as u64
    );
    Ok(summarise(label, positions.len(), &measured, None))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles hinged on the x axis, the second folded down by `fold` radians.
    fn hinge(fold: f32, stretch_b: f32) -> (Shape, Vec<Vec3>) {
        let rest = [Vec3::zeros(), Vec3::x(), Vec3::new(0.5, 1.0, 0.0), Vec3::new(0.5, -1.0, 0.0)];
        let triangles = vec![[0, 1, 2], [1, 0, 3]];
        let edges = vec![[0, 1], [1, 2], [2, 0], [0, 3], [3, 1]];
        let lengths = edges.iter().map(|&[a, b]: &[u32; 2]| (rest[a as usize] - rest[b as usize]).norm()).collect();
        let shape = Shape::new(triangles, edges, lengths).expect("every edge has a rest length");
        let (s, c) = fold.sin_cos();
        let mut now = rest.to_vec();
        now[3] = Vec3::new(0.5, -c, -s);
        now[1].x *= 1.0 + stretch_b;
        (shape, now)
    }

    #[test]
    fn a_flat_sheet_at_rest_has_no_curvature_stretch_or_extra_area() {
        let (shape, now) = hinge(0.0, 0.0);
        assert_eq!(shape.hinges.len(), 1, "one interior edge");
        assert!((shape.rest_area - 1.0).abs() < 1e-6, "{}", shape.rest_area);
        let f = shape_stats(&now, &shape, &mut Default::default());
        assert!(f.mean_curvature.abs() < 1e-6 && f.max_strain.abs() < 1e-6, "{f:?}");
        assert!((f.area_ratio - 1.0).abs() < 1e-6, "{f:?}");
    }

    #[test]
    fn a_fold_and_a_stretch_are_measured() {
        // Folded by 90°: ½ · π/2 · 1 m of hinge over 1 m² of the same area.
        let (shape, now) = hinge(std::f32::consts::FRAC_PI_2, 0.0);
        let f = shape_stats(&now, &shape, &mut Default::default());
        assert!((f.mean_curvature - std::f64::consts::FRAC_PI_4).abs() < 1e-5, "{f:?}");
        assert!((f.area_ratio - 1.0).abs() < 1e-5, "{f:?}");
        // The hinge stretched by 20%: that edge's strain, the area up by a fifth.
        let (shape, now) = hinge(0.0, 0.2);
        let f = shape_stats(&now, &shape, &mut Default::default());
        assert!((f.max_strain - 0.2).abs() < 1e-5, "{f:?}");
        assert!((f.area_ratio - 1.2).abs() < 1e-5, "{f:?}");
        assert!((f.over_10pct - 0.2).abs() < 1e-9, "one edge of five: {f:?}");
    }

    #[test]
    fn a_triangle_without_rest_lengths_is_refused() {
        let err = Shape::new(vec![[0, 1, 2]], vec![[0, 1]], vec![1.0]);
        assert!(err.is_err_and(|e| e.to_string().contains("triangle 0-1-2")));
    }

    #[test]
    fn the_chart_is_written_without_the_runs_that_failed() {
        let dir = std::env::temp_dir().join(format!("nuno-eval-peer-chart-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let row = |short: &str, ms, frames| Summary {
            label: short.into(),
            short: short.into(),
            frames,
            ms,
            over_10pct: 0.05,
            mean_curvature: 20.0,
            ..Default::default()
        };
        let path = dir.join("peer.svg");
        chart(&path, "skirt", &[row("nuno", 18.0, 120), row("peer ×1, 16", 160.0, 120), row("peer ×9, 9", 1.0, 0)])
            .expect("chart");
        let svg = std::fs::read_to_string(&path).expect("written");
        assert!(svg.contains("nuno") && svg.contains("peer ×1, 16") && !svg.contains("peer ×9"), "{}", svg.len());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_torn_run_shows_dashes_and_why_and_the_csv_quotes_names() {
        let ok = Summary { label: "nuno".into(), frames: 120, ms: 18.9, vertices: 17352, ..Default::default() };
        let torn = Summary {
            label: "peer, ×1, 16".into(),
            vertices: 886,
            failed: Some("torn apart in frame 48".into()),
            ..Default::default()
        };
        let (md, csv) = table(&[ok, torn]);
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 4, "{md}");
        let cells = |l: &str| l.split('|').count();
        assert!(lines.iter().all(|l| cells(l) == cells(lines[0])), "every row as wide as the header:\n{md}");
        assert!(lines[2].contains("| 18.9 |") && lines[2].ends_with("|  |"), "{}", lines[2]);
        assert!(
            lines[3].contains("| 886 | – |") && lines[3].contains("| 0 | torn apart in frame 48 |"),
            "{}",
            lines[3]
        );
        let rows: Vec<&str> = csv.lines().collect();
        assert!(
            rows[2].starts_with("\"peer, ×1, 16\",886,") && rows[2].ends_with(",\"torn apart in frame 48\""),
            "{csv}"
        );
    }

    /// Both methods on the long skirt and CMU 02_01 for a few frames of the blend-in:
    /// each runs, stays out of the body and unstretched, and is timed.
    #[test]
    fn both_methods_run_on_real_data() {
        let garment = "helper-skirt_on_female.obj";
        let frames = Frames { total: 4, measured_from: 1 };
        let [ours, pn] = nuno_run(garment, frames).expect("nuno runs");
        let theirs = peer_run(garment, frames, 1, 4).expect("the peer runs");
        assert!(pn.frames == 3 && pn.ms > 0.0 && pn.ms < ours.ms, "the PN surface, timed without the wrinkles: {pn:?}");
        for r in [&ours, &theirs] {
            assert!(r.failed.is_none() && r.frames == 3, "{r:?}");
            assert!(r.ms > 0.0 && r.deepest_mm < 2.0, "{r:?}");
            // Nothing has moved far yet: near the rest lengths and area.
            assert!(r.p99_strain < 0.1 && (r.area_ratio - 1.0).abs() < 0.1, "{r:?}");
            assert!(r.mean_curvature.is_finite() && r.mean_curvature > 0.0, "{r:?}");
        }
        assert_eq!(theirs.vertices, 720, "the garment's own mesh: {theirs:?}");
    }
}
