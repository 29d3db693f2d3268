//! How much the coarse acceptance figures move when the motion moves by less than a
//! frame: each case of `crates/nuno/tests/pipeline.rs` is run several times with the
//! clip started a fraction of a millisecond later, and the spread of the deepest
//! particle, the peak strain and the frame counts is written out.
//!
//! Why: cloth on a moving body is chaotic. A change that moves a single run's peak may
//! only have picked another trajectory; the frame counts and the spread over runs say
//! whether it changed the method.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;

use nuno::{GarmentSpec, MotionSource, Scene, SceneParams};

use crate::{cmu_clip, makehuman_garment};

/// The runs of the pipeline test (`testdata/scenes/acceptance_runs.json`): clip id,
/// garment file, seconds after the blend-in.
fn cases() -> anyhow::Result<Vec<(String, String, f64)>> {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../testdata/scenes/acceptance_runs.json");
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let doc: serde_json::Value = serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let runs = doc["runs"].as_array().with_context(|| format!("{}: no \"runs\" list", path.display()))?;
    runs.iter()
        .map(|r| {
            let field = |k: &str| r[k].as_str().map(str::to_owned);
            match (field("clip"), field("garment"), r["seconds"].as_f64()) {
                (Some(c), Some(g), Some(s)) => Ok((c, g, s)),
                _ => anyhow::bail!("{}: a run needs clip, garment and seconds: {r}", path.display()),
            }
        })
        .collect()
}

/// One run's figures (up to the frame it failed at, if it did).
#[derive(Clone, Copy, Debug)]
struct Run {
    deepest_mm: f32,
    frames_deeper_2mm: usize,
    peak_strain: f32,
    frames_over_10pct: usize,
    /// Simulated seconds at which a step failed (a blow-up recovery could not fix).
    failed_at_s: Option<f64>,
}

fn run_once(clip: &str, garment: &str, seconds: f64, start_s: f64) -> anyhow::Result<Run> {
    let c = cmu_clip(clip)?;
    let mesh = makehuman_garment(garment)?;
    let mut spec = GarmentSpec::new(garment, mesh);
    spec.surface = None;
    let params = SceneParams { clip_start_s: start_s, ..SceneParams::default() };
    let frames = ((seconds + f64::from(params.blend_in_s)) * 60.0) as usize;
    let body = nuno::assets::default_body()?;
    let mut scene = Scene::new(body, MotionSource::Retargeted(c, Default::default()), vec![spec], params)?;
    let mut r =
        Run { deepest_mm: 0.0, frames_deeper_2mm: 0, peak_strain: 0.0, frames_over_10pct: 0, failed_at_s: None };
    for f in 0..frames {
        // A failed step ends the run; it is counted, not fatal to the sweep.
        let Ok(st) = scene.step(1.0 / 60.0) else {
            r.failed_at_s = Some(f as f64 / 60.0);
            break;
        };
        r.peak_strain = r.peak_strain.max(st.max_strain);
        r.frames_over_10pct += usize::from(st.max_strain > 0.10);
        let depth = scene.penetration(0).into_iter().fold(0.0f32, f32::max) * 1e3;
        r.deepest_mm = r.deepest_mm.max(depth);
        r.frames_deeper_2mm += usize::from(depth > 2.0);
    }
    Ok(r)
}

/// `(min, median, max)` of some values.
fn spread(mut v: Vec<f32>) -> (f32, f32, f32) {
    v.sort_by(f32::total_cmp);
    match (v.first(), v.get(v.len() / 2), v.last()) {
        (Some(&lo), Some(&mid), Some(&hi)) => (lo, mid, hi),
        _ => (f32::NAN, f32::NAN, f32::NAN),
    }
}

/// Runs every case `runs` times, the clip started `offset_ms × k` later in run `k`;
/// writes `spread.csv` (one line per run) and `spread.md` (min / median / max) to `out`.
pub(crate) fn run(out: &Path, runs: usize, offset_ms: f64) -> anyhow::Result<()> {
    std::fs::create_dir_all(out)?;
    let mut csv =
        String::from("clip,garment,start_ms,deepest_mm,frames_deeper_2mm,peak_strain,frames_over_10pct,failed_at_s\n");
    let mut md = String::from(
        "| clip | garment | deepest particle (mm) | frames > 2 mm | peak strain (%) | frames > 10% | runs failed |\n|---|---|---|---|---|---|---|\n",
    );
    for (clip, garment, seconds) in cases()? {
        let (clip, garment, seconds) = (clip.as_str(), garment.as_str(), seconds);
        let mut all = Vec::with_capacity(runs);
        for k in 0..runs {
            let start_ms = offset_ms * k as f64;
            let r = run_once(clip, garment, seconds, start_ms * 1e-3)?;
            let failed = r.failed_at_s.map_or(String::new(), |t| format!("{t:.3}"));
            writeln!(
                csv,
                "{clip},{garment},{start_ms},{:.2},{},{:.4},{},{failed}",
                r.deepest_mm, r.frames_deeper_2mm, r.peak_strain, r.frames_over_10pct
            )?;
            all.push(r);
        }
        let cell = |v: Vec<f32>, scale: f32| {
            let (lo, mid, hi) = spread(v);
            format!("{:.1} / {:.1} / {:.1}", scale * lo, scale * mid, scale * hi)
        };
        let line = format!(
            "| {clip} | {} | {} | {} | {} | {} | {} |",
            garment.trim_end_matches("_on_female.obj"),
            cell(all.iter().map(|r| r.deepest_mm).collect(), 1.0),
            cell(all.iter().map(|r| r.frames_deeper_2mm as f32).collect(), 1.0),
            cell(all.iter().map(|r| r.peak_strain).collect(), 100.0),
            cell(all.iter().map(|r| r.frames_over_10pct as f32).collect(), 1.0),
            all.iter().filter(|r| r.failed_at_s.is_some()).count(),
        );
        println!("{line}");
        writeln!(md, "{line}")?;
    }
    writeln!(
        md,
        "\nmin / median / max over {runs} runs, the clip started 0, {offset_ms}, … ms later; a failed run counts up to its last good frame."
    )?;
    std::fs::write(out.join("spread.csv"), csv)?;
    std::fs::write(out.join("spread.md"), md)?;
    Ok(())
}
