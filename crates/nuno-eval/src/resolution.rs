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
//!
//! `speed-accuracy.svg` charts one against the other: the garment's time per frame
//! (coarse and surface stages, log scale) against the length the wrinkles miss and
//! against the deepest detail vertex, each setting a point, the settings no other beats
//! on both axes joined (the Pareto front), the 60 and 30 frames-per-second budgets
//! drawn.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;
use nuno::refine::TessellationParams;
use nuno::{CageChoice, GarmentSpec, MotionSource, Scene, SceneParams, Stage, SurfaceParams};
use plotters::prelude::*;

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

/// One setting's medians, for the chart.
#[derive(Clone, Debug, PartialEq)]
struct Point {
    garment: String,
    setting: String,
    /// Whether the cage density varies (else the tessellation level).
    cage_sweep: bool,
    /// Whether the chart shows it: the tessellation sweep's default level repeats the
    /// cage sweep's ×1 (one run against the median of several) and is left out.
    charted: bool,
    /// Coarse and surface stages (ms per frame).
    ms: f64,
    /// Compressed coarse-edge samples not within 5% of rest (%).
    length_miss_pct: f64,
    deepest_detail_mm: f64,
}

/// The indices of `points` (time, error: lower is better for both) that no other point
/// beats on both, in order of time: the Pareto front.
fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> =
        (0..points.len()).filter(|&i| points[i].0.is_finite() && points[i].1.is_finite()).collect();
    // By time, ties by error: a point is on the front if it is better than every
    // faster one.
    order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(points[a].1.total_cmp(&points[b].1)));
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in order {
        if points[i].1 < best {
            best = points[i].1;
            front.push(i);
        }
    }
    front
}

/// The speed–accuracy chart of `points`: two panels (length missed, deepest detail
/// vertex) against time per frame.
fn chart(path: &Path, points: &[Point]) -> anyhow::Result<()> {
    let points: Vec<&Point> = points.iter().filter(|p| p.charted).collect();
    let (root, body) = crate::titled_svg(
        path,
        (1500, 600),
        "Speed against accuracy on CMU 02_01: each setting's garment time per frame (coarse + surface, one core) against what it misses; filled: cage densities (n = 6), hollow: tessellation levels (the default cage); lines: Pareto fronts; dashed: 60 and 30 fps budgets",
        14,
    )?;
    let panels = body.split_evenly((1, 2));
    let ms_max = points.iter().map(|p| p.ms).fold(40.0f64, f64::max) * 1.2;
    let ms_min = points.iter().map(|p| p.ms).fold(f64::INFINITY, f64::min).min(5.0) * 0.8;
    // Short labels: "×0.5" for a cage density, "n = 3" for a tessellation level.
    let short = |p: &Point| {
        if p.cage_sweep {
            p.setting.replace("cage ", "").replace(", n = 6", "").replace("the garment mesh", "own mesh")
        } else {
            p.setting.replace("cage ×1, ", "")
        }
    };
    /// What a panel plots of a point.
    type Measure = fn(&Point) -> f64;
    let panels_of: [(&str, Measure); 2] = [
        ("compressed-edge samples not within 5% of rest (%)", |p| p.length_miss_pct),
        ("deepest detail vertex inside the body (mm)", |p| p.deepest_detail_mm),
    ];
    let garments: Vec<String> = points.iter().fold(Vec::new(), |mut g, p| {
        if !g.contains(&p.garment) {
            g.push(p.garment.clone());
        }
        g
    });
    let colour = |g: &str| {
        let k = garments.iter().position(|x| x == g).unwrap_or(0);
        [RGBColor(200, 80, 40), RGBColor(40, 90, 200), RGBColor(40, 150, 60)][k % 3]
    };
    for (panel, (label, value)) in panels.iter().zip(panels_of) {
        // Headroom for the legend and the budgets' names.
        let y_max = points.iter().map(|p| value(p)).fold(1.0f64, f64::max) * 1.4;
        let mut chart = crate::time_chart(panel, label, (ms_min, ms_max), y_max)?;
        for g in &garments {
            let mine: Vec<&Point> = points.iter().copied().filter(|p| &p.garment == g).collect();
            let c = colour(g);
            let xy: Vec<(f64, f64)> = mine.iter().map(|p| (p.ms, value(p))).collect();
            let front: Vec<(f64, f64)> = pareto_front(&xy).into_iter().map(|i| xy[i]).collect();
            chart
                .draw_series(LineSeries::new(front, c.stroke_width(2)))?
                .label(g.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(2)));
            for p in &mine {
                let at = (p.ms, value(p));
                let style = if p.cage_sweep { c.filled() } else { c.stroke_width(2) };
                chart.draw_series(std::iter::once(Circle::new(at, 5, style)))?;
                chart.draw_series(std::iter::once(Text::new(
                    short(p),
                    (at.0 * 1.02, at.1 + y_max * 0.012),
                    ("sans-serif", 11).into_font(),
                )))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.9))
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// One table row: the medians of `runs`, from the cage sweep or the tessellation one.
fn row(garment: &str, setting: &str, runs: &[Run], cage_sweep: bool) -> (String, String, Point) {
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
    let point = Point {
        garment: name.to_owned(),
        setting: setting.to_owned(),
        cage_sweep,
        charted: true,
        ms: m(&|r| r.coarse_ms + r.surface_ms),
        length_miss_pct: 100.0 - m(&|r| pct(r.length_within_5pct)),
        deepest_detail_mm: m(&|r| f64::from(r.deepest_detail_mm)),
    };
    (md, csv, point)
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
    let mut points = Vec::new();
    let mut emit = |md_line: String, csv_line: String, point: Point| {
        points.push(point);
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
            let (m, c, p) = row(garment, &label, &all, true);
            emit(m, c, p);
        }
        for segments in [3, 4, 6, 8] {
            let one = run_once(garment, CageChoice::Auto, segments, seconds, 0.0)?;
            let (m, c, mut p) = row(garment, &format!("cage ×1, n = {segments}"), &[one], false);
            p.charted = segments != TessellationParams::default().segments;
            emit(m, c, p);
        }
    }
    writeln!(
        md,
        "\nCMU 02_01, {seconds} s after the 1 s blend-in. Cage rows: median of {runs} runs, the clip started 0.25 ms apart; tessellation rows: one run (the coarse trajectory is the same for every level). Times are per frame on one core (this machine is shared: compare rows of one table)."
    )?;
    std::fs::write(out.join("resolution.csv"), csv)?;
    std::fs::write(out.join("resolution.md"), md)?;
    chart(&out.join("speed-accuracy.svg"), &points)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pareto_front_keeps_what_nothing_beats_on_both() {
        // (ms, error): 1 is beaten by 0 on both, 3 by 2; 4 is slower but better.
        let points = [(2.0, 10.0), (3.0, 12.0), (4.0, 6.0), (5.0, 7.0), (9.0, 1.0), (f64::NAN, 0.0)];
        assert_eq!(pareto_front(&points), vec![0, 2, 4]);
        // A tie in time keeps the better one only.
        assert_eq!(pareto_front(&[(1.0, 5.0), (1.0, 3.0)]), vec![1]);
        assert!(pareto_front(&[]).is_empty());
    }

    #[test]
    fn the_chart_is_written() {
        let dir = std::env::temp_dir().join(format!("nuno-eval-chart-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let point = |garment: &str, setting: &str, ms, miss, deep| Point {
            garment: garment.into(),
            setting: setting.into(),
            cage_sweep: setting.ends_with(", n = 6"),
            charted: true,
            ms,
            length_miss_pct: miss,
            deepest_detail_mm: deep,
        };
        let points = [
            point("pants", "cage ×0.5, n = 6", 9.0, 20.0, 8.7),
            point("pants", "cage ×1, n = 4", 11.0, 15.7, 0.0),
            point("helper-skirt", "the garment mesh, n = 6", 22.0, 9.4, 0.8),
            Point { charted: false, ..point("pants", "cage ×1, n = 7", 12.0, 15.0, 0.0) },
        ];
        let path = dir.join("speed-accuracy.svg");
        chart(&path, &points).expect("charted");
        let svg = std::fs::read_to_string(&path).expect("written");
        assert!(
            svg.contains("<svg") && svg.contains("60 fps") && svg.contains("own mesh") && svg.contains("n = 4"),
            "chart text missing"
        );
        assert!(!svg.contains("n = 7"), "a point not charted is left out");
        std::fs::remove_dir_all(&dir).ok();
    }
}
