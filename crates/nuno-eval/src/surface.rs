//! Speed against accuracy of detail penetration avoidance (M8): how many detail
//! vertices the hierarchical test probes, what it costs, and how many it misses, for a
//! range of touch settings, against testing every vertex, on real motion.

use std::fmt::Write as _;
use std::path::Path;

use nuno::refine::PenetrationParams;
use nuno::{GarmentSpec, MotionSource, Scene, SceneParams, Stage, SurfaceParams};

use crate::{cmu_clip, makehuman_garment};

/// One setting's measurement.
struct Row {
    garment: &'static str,
    label: String,
    probed_pct: f64,
    penetration_ms: f64,
    missed_per_frame: f64,
    deepest_mm: f32,
}

fn measure(garment: &'static str, params: PenetrationParams, label: String, seconds: f64) -> anyhow::Result<Row> {
    let clip = cmu_clip("02_01")?;
    let mesh = makehuman_garment(garment)?;
    let body = nuno::assets::default_body()?;
    let mut spec = GarmentSpec::new(garment, mesh);
    spec.surface = Some(SurfaceParams { penetration: params, ..Default::default() });
    let scene_params = SceneParams::default();
    let mut scene = Scene::new(body, MotionSource::Retargeted(clip, Default::default()), vec![spec], scene_params)?;
    let frames = ((seconds + f64::from(scene_params.blend_in_s)) * 60.0) as usize;
    let (mut probed, mut total, mut pen_s, mut missed, mut checked, mut deepest) =
        (0usize, 0usize, 0.0, 0usize, 0, 0.0f32);
    for f in 0..frames {
        let st = scene.step(1.0 / 60.0)?;
        pen_s += st.stage_s(Stage::Penetration);
        let r = scene.garments()[0].surface_report.penetration;
        probed += r.vertices_tested;
        total += r.vertices;
        if f % 4 == 3 {
            for d in scene.detail_penetration(0).into_iter().filter(|&d| d > 0.002) {
                missed += 1;
                deepest = deepest.max(1e3 * d);
            }
            checked += 1;
        }
    }
    Ok(Row {
        garment,
        label,
        probed_pct: 100.0 * probed as f64 / total.max(1) as f64,
        penetration_ms: 1e3 * pen_s / frames as f64,
        missed_per_frame: missed as f64 / checked.max(1) as f64,
        deepest_mm: deepest,
    })
}

/// Runs the sweep and writes `surface_penetration.csv` and `.md` into `out`.
pub(crate) fn run(out: &Path, seconds: f64) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    let d = PenetrationParams::default();
    let mut settings: Vec<(String, PenetrationParams)> = Vec::new();
    for (touch, slack) in [(0.005, 0.0), (0.01, 0.0), (0.01, 0.25), (0.01, 0.5), (0.02, 1.0)] {
        settings.push((
            format!("touch {:.0} mm, slack {slack}", touch * 1e3),
            PenetrationParams { touch_m: touch, cell_slack: slack, ..d },
        ));
    }
    settings.push(("every vertex".into(), PenetrationParams { touch_m: 10.0, cell_slack: 0.0, ..d }));
    let mut rows = Vec::new();
    for garment in ["helper-skirt_on_female.obj", "pants_on_female.obj"] {
        for (label, p) in &settings {
            let row = measure(garment, *p, label.clone(), seconds)?;
            eprintln!(
                "{garment:<28} {label:<24} probed {:5.1}%  {:6.2} ms  missed {:6.1}/frame  deepest {:5.1} mm",
                row.probed_pct, row.penetration_ms, row.missed_per_frame, row.deepest_mm
            );
            rows.push(row);
        }
    }
    let mut csv = String::from("garment,setting,probed_pct,penetration_ms,missed_per_frame,deepest_mm\n");
    let mut md = String::from(
        "| garment | setting | probed % | M8 ms/frame | detail vertices > 2 mm inside, per frame | deepest mm |\n|---|---|---|---|---|---|\n",
    );
    for r in &rows {
        let _ = writeln!(
            csv,
            "{},{},{:.2},{:.3},{:.2},{:.2}",
            r.garment, r.label, r.probed_pct, r.penetration_ms, r.missed_per_frame, r.deepest_mm
        );
        let _ = writeln!(
            md,
            "| {} | {} | {:.1} | {:.2} | {:.1} | {:.1} |",
            r.garment, r.label, r.probed_pct, r.penetration_ms, r.missed_per_frame, r.deepest_mm
        );
    }
    std::fs::write(out.join("surface_penetration.csv"), csv)?;
    std::fs::write(out.join("surface_penetration.md"), md)?;
    Ok(())
}
