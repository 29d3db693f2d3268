//! How much model a scene needs: the coarse cage's density and the tessellation level
//! against accuracy and speed, on real motion (the brief's "model no more than a scene
//! needs"; the paper's density is 600 cage vertices per m², 6 segments per edge).
//!
//! - **Cage density**: the garment decimated to a share of the default vertex count,
//!   each run three times with the clip started 0.25 ms apart (the coarse cloth is
//!   chaotic; medians are reported), the surface stage on at its default level. Coarse
//!   time per frame (proximity, following, integration and collision), substeps, the
//!   deepest particle and the peak strain, and what the surface makes of it.
//! - **Tessellation level**: the default cage with 3, 4, 6 or 8 segments per coarse
//!   edge. The coarse cloth does not read the surface, so every level sees the same
//!   coarse trajectory and the rows differ by the surface alone.
//!
//! Per run: the depth of the detail surface inside the body (exact oracle, every 4th
//! frame) and the share of compressed coarse-edge samples (PN arc 3% or more short)
//! whose wrinkled length is within 5% of rest, the measures of `tests/surface_real.rs`.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;
use nuno::refine::TessellationParams;
use nuno::{CageChoice, GarmentSpec, MotionSource, Scene, SceneParams, Stage, SurfaceParams};

use crate::{cmu_clip, makehuman_garment};

/// The paper's cage density (vertices per m² of cloth), `CageParams::for_area`.
const DEFAULT_DENSITY_PER_M2: f32 = 600.0;

/// What one run measured.
#[derive(Clone, Copy, Debug, Default)]
struct Run {
    coarse_vertices: usize,
    detail_vertices: usize,
    coarse_ms: f64,
    surface_ms: f64,
    substeps: f64,
    deepest_particle_mm: f32,
    peak_strain: f32,
    deepest_detail_mm: f32,
    /// Checked frames with a detail vertex deeper than 2 mm, of those checked.
    frames_detail_deeper_2mm: (usize, usize),
    /// Compressed coarse-edge samples within 5% of rest, of all.
    length_within_5pct: (usize, usize),
    failed: bool,
}

fn run_once(garment: &str, cage: CageChoice, segments: u32, seconds: f64, start_s: f64) -> anyhow::Result<Run> {
    let clip = cmu_clip("02_01")?;
    let mut spec = GarmentSpec::new(garment, makehuman_garment(garment)?);
    spec.cage = cage;
    spec.surface = Some(SurfaceParams {
        tessellation: TessellationParams { segments, ..Default::default() },
        ..Default::default()
    });
    let params = SceneParams { clip_start_s: start_s, ..SceneParams::default() };
    let frames = ((seconds + f64::from(params.blend_in_s)) * 60.0) as usize;
    let body = nuno::assets::default_body()?;
    let mut scene = Scene::new(body, MotionSource::Retargeted(clip, Default::default()), vec![spec], params)?;
    let mut r = Run { coarse_vertices: scene.garments()[0].positions().len(), ..Default::default() };
    let stage_ms = |st: &nuno::FrameStats, stages: &[Stage]| stages.iter().map(|&s| st.stage_s(s)).sum::<f64>() * 1e3;
    let mut done = 0;
    for f in 0..frames {
        // A failed step ends the run; it is counted, not fatal to the sweep.
        let Ok(st) = scene.step(1.0 / 60.0) else {
            r.failed = true;
            break;
        };
        done += 1;
        r.coarse_ms += stage_ms(&st, &[Stage::Proximity, Stage::Follow, Stage::Integrate, Stage::Collide]);
        r.surface_ms += stage_ms(&st, &[Stage::Surface, Stage::Penetration, Stage::Wrinkle, Stage::Normals]);
        r.substeps += f64::from(st.substeps);
        r.peak_strain = r.peak_strain.max(st.max_strain);
        let depth = scene.penetration(0).into_iter().fold(0.0f32, f32::max);
        r.deepest_particle_mm = r.deepest_particle_mm.max(1e3 * depth);
        let ds = scene.garments()[0].detail_surface().context("the surface stage is on")?;
        r.detail_vertices = ds.tessellation().n_detail();
        let (within, compressed) = ds.compressed_edge_lengths(0.03, 0.05);
        r.length_within_5pct.0 += within;
        r.length_within_5pct.1 += compressed;
        if f % 4 == 3 {
            let deepest = scene.detail_penetration(0).into_iter().fold(0.0f32, f32::max);
            r.deepest_detail_mm = r.deepest_detail_mm.max(1e3 * deepest);
            r.frames_detail_deeper_2mm.0 += usize::from(deepest > 0.002);
            r.frames_detail_deeper_2mm.1 += 1;
        }
    }
    let per_frame = 1.0 / f64::from(done.max(1));
    r.coarse_ms *= per_frame;
    r.surface_ms *= per_frame;
    r.substeps *= per_frame;
    Ok(r)
}

/// The median of some values (the upper one of an even count).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// One table row: the medians of `runs`.
fn row(garment: &str, setting: &str, runs: &[Run]) -> (String, String) {
    let m = |f: &dyn Fn(&Run) -> f64| median(runs.iter().map(f).collect());
    let pct = |(a, b): (usize, usize)| 100.0 * a as f64 / b.max(1) as f64;
    let failed = runs.iter().filter(|r| r.failed).count();
    let name = garment.trim_end_matches("_on_female.obj");
    let cells = [
        format!("{:.0}", m(&|r| r.coarse_vertices as f64)),
        format!("{:.0}", m(&|r| r.detail_vertices as f64)),
        format!("{:.2}", m(&|r| r.coarse_ms)),
        format!("{:.1}", m(&|r| r.substeps)),
        format!("{:.2}", m(&|r| r.surface_ms)),
        format!("{:.1}", m(&|r| f64::from(r.deepest_particle_mm))),
        format!("{:.1}", m(&|r| 100.0 * f64::from(r.peak_strain))),
        format!("{:.1}", m(&|r| f64::from(r.deepest_detail_mm))),
        format!("{:.0}", m(&|r| pct(r.frames_detail_deeper_2mm))),
        format!("{:.1}", m(&|r| pct(r.length_within_5pct))),
    ];
    let md = format!("| {name} | {setting} | {} | {failed} |", cells.join(" | "));
    // The setting holds a comma: quoted.
    let csv = format!("{name},\"{setting}\",{},{failed}", cells.join(","));
    (md, csv)
}

/// Runs both sweeps for the long skirt and the pants on CMU 02_01 and writes
/// `resolution.csv` and `resolution.md` to `out`.
pub(crate) fn run(out: &Path, seconds: f64, runs: usize) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    let header = "garment,setting,coarse_vertices,detail_vertices,coarse_ms,substeps,surface_ms,deepest_particle_mm,peak_strain_pct,deepest_detail_mm,checked_frames_detail_deeper_2mm_pct,length_within_5pct,runs_failed";
    let mut csv = format!("{header}\n");
    let mut md = String::from(
        "| garment | setting | cage vertices | detail vertices | coarse ms/frame | substeps | surface ms/frame | deepest particle mm | peak strain % | deepest detail vertex mm | checked frames with detail > 2 mm, % | compressed-edge samples within 5%, % | runs failed |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut emit = |md_line: String, csv_line: String| {
        println!("{md_line}");
        md.push_str(&md_line);
        md.push('\n');
        csv.push_str(&csv_line);
        csv.push('\n');
    };
    for garment in ["helper-skirt_on_female.obj", "pants_on_female.obj"] {
        let mesh = makehuman_garment(garment)?;
        let area: f32 = (0..mesh.n_faces()).map(|f| mesh.face_area(f)).sum();
        // Shares of the default count, up to the garment's own mesh (which no cage
        // can exceed), then the garment itself.
        let mut cages = Vec::new();
        for share in [0.5f32, 0.75, 1.0, 1.5, 2.0] {
            let target = (DEFAULT_DENSITY_PER_M2 * area * share).round() as usize;
            if target < mesh.n_vertices() {
                cages.push((format!("cage ×{share}, n = 6"), CageChoice::Vertices(target)));
            }
        }
        cages.push(("the garment mesh, n = 6".to_owned(), CageChoice::Original));
        for (label, cage) in cages {
            let all = (0..runs)
                .map(|k| run_once(garment, cage, 6, seconds, 0.25e-3 * k as f64))
                .collect::<anyhow::Result<Vec<_>>>()?;
            let (m, c) = row(garment, &label, &all);
            emit(m, c);
        }
        for segments in [3, 4, 6, 8] {
            let one = run_once(garment, CageChoice::Auto, segments, seconds, 0.0)?;
            let (m, c) = row(garment, &format!("cage ×1, n = {segments}"), &[one]);
            emit(m, c);
        }
    }
    writeln!(
        md,
        "\nCMU 02_01, {seconds} s after the 1 s blend-in. Cage rows: median of {runs} runs, the clip started 0.25 ms apart; tessellation rows: one run (the coarse trajectory is the same for every level). Times are per frame on one core (this machine is shared: compare rows of one table)."
    )?;
    std::fs::write(out.join("resolution.csv"), csv)?;
    std::fs::write(out.join("resolution.md"), md)?;
    Ok(())
}
