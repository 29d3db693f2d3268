//! Every shared garment on every shared clip, coarse only, as modelled and fitted out
//! of the body (`RestFit`): where the method fails, not only where the acceptance runs
//! look. Per run: frames that end with a spring past 50% (a tear,
//! `FrameStats::overstretched`), blow-up recoveries, restarts (the garment put back on
//! the body after a step recovery could not save, `BlowUpFallback::Restart`), the peak
//! strain, the deepest particle inside the body (by the exact oracle, as
//! `tests/pipeline.rs` measures it) and the frames with one deeper than 2 mm, and the
//! error if a step failed. One run per case: the counts move by tens of percent with the clip
//! started a fraction of a millisecond later (docs/pipeline.md, the spread), so read
//! the totals and the errors, not one cell against another.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context as _;
use nuno::{GarmentSpec, MotionSource, RestFit, Scene, SceneParams};

use crate::{bvh_clip, data, makehuman_garment};

/// Deeper than this (m) inside the body, a particle misses the acceptance bound.
const DEEP_M: f32 = 0.002;

/// One run's figures.
#[derive(Clone, Debug, Default)]
struct Outcome {
    frames: usize,
    torn_frames: usize,
    recoveries: u32,
    restarts: u32,
    peak_strain: f32,
    /// The deepest any particle ended a frame inside the body parts its garment
    /// collides with (m), and the frames where one ended deeper than 2 mm.
    deepest_m: f32,
    frames_deep: usize,
    /// The step's error and the simulated time it came at.
    error: Option<(f64, String)>,
}

/// The entries of `dir` that `keep` accepts, sorted by name.
fn entries(dir: &Path, keep: impl Fn(&Path) -> bool) -> anyhow::Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| keep(p))
        .collect();
    v.sort();
    Ok(v)
}

/// Files ending in `.ext` in `dir`, sorted by name.
fn files(dir: &Path, ext: &str) -> anyhow::Result<Vec<PathBuf>> {
    entries(dir, |p| p.extension().is_some_and(|x| x == ext))
}

fn stem(p: &Path) -> String {
    p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

fn run_once(garment: &Path, clip: &Path, fit: RestFit, seconds: Option<f64>) -> anyhow::Result<Outcome> {
    let c = bvh_clip(clip)?;
    let file = garment.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
    let mesh = makehuman_garment(&file)?;
    let mut spec = GarmentSpec::new(stem(garment), mesh);
    spec.surface = None;
    spec.rest_fit = fit;
    let params = SceneParams::default();
    let clip_s = seconds.unwrap_or(c.motion_duration_s()).min(c.motion_duration_s());
    let frames = ((clip_s + f64::from(params.blend_in_s)) * 60.0).round() as usize;
    let body = nuno::assets::default_body()?;
    let mut scene = Scene::new(body, MotionSource::Retargeted(c, Default::default()), vec![spec], params)?;
    let mut o = Outcome::default();
    for f in 0..frames {
        match scene.step(1.0 / 60.0) {
            Ok(st) => {
                o.frames += 1;
                o.torn_frames += usize::from(st.overstretched > 0);
                o.recoveries += st.recoveries;
                o.restarts += st.restarts;
                o.peak_strain = o.peak_strain.max(st.max_strain);
                let deepest = scene.penetration(0).into_iter().fold(0.0f32, f32::max);
                o.deepest_m = o.deepest_m.max(deepest);
                o.frames_deep += usize::from(deepest > DEEP_M);
            }
            Err(e) => {
                o.error = Some((f as f64 / 60.0, e.to_string()));
                break;
            }
        }
    }
    Ok(o)
}

/// Runs every case on `threads` threads; writes `survey.csv` and `survey.md` to `out`.
pub(crate) fn run(out: &Path, seconds: Option<f64>, threads: usize) -> anyhow::Result<()> {
    let garments = files(&data("garments/makehuman-on-female"), "obj")?;
    let mut clips = Vec::new();
    for dir in entries(&data("mocap"), Path::is_dir)? {
        clips.extend(files(&dir, "bvh")?);
    }
    let fits = [RestFit::AsModelled, RestFit::OutOfBody];
    let cases: Vec<(usize, usize, usize)> = (0..garments.len())
        .flat_map(|g| (0..clips.len()).flat_map(move |c| (0..fits.len()).map(move |f| (g, c, f))))
        .collect();
    anyhow::ensure!(!cases.is_empty(), "no shared garments or clips under {}", data("").display());
    let next = AtomicUsize::new(0);
    let results = Mutex::new((0..cases.len()).map(|_| None).collect::<Vec<Option<anyhow::Result<Outcome>>>>());
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&(g, c, f)) = cases.get(k) else { break };
                    let r = run_once(&garments[g], &clips[c], fits[f], seconds);
                    eprintln!("{} {} {}: {r:?}", stem(&garments[g]), stem(&clips[c]), fit_name(fits[f]));
                    results.lock().expect("no thread panicked holding it")[k] = Some(r);
                }
            });
        }
    });
    let results = results.into_inner().expect("no thread panicked holding it");
    let mut csv = String::from(
        "garment,clip,fit,frames,torn_frames,recoveries,restarts,peak_strain,deepest_mm,frames_deeper_2mm,error_at_s,error\n",
    );
    let mut by_case = Vec::with_capacity(cases.len());
    for (&(g, c, f), r) in cases.iter().zip(results) {
        let o = r
            .context("a case was not run")?
            .with_context(|| format!("{} on {}", stem(&garments[g]), stem(&clips[c])))?;
        let (at, err) = o.error.clone().map_or((String::new(), String::new()), |(t, e)| (format!("{t:.2}"), e));
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{:.3},{:.1},{},{at},\"{}\"",
            stem(&garments[g]),
            stem(&clips[c]),
            fit_name(fits[f]),
            o.frames,
            o.torn_frames,
            o.recoveries,
            o.restarts,
            o.peak_strain,
            1e3 * o.deepest_m,
            o.frames_deep,
            err.replace('"', "'")
        );
        by_case.push(o);
    }
    let cell = |g: usize, c: usize, f: usize| &by_case[(g * clips.len() + c) * fits.len() + f];
    let show = |o: &Outcome| match (&o.error, o.restarts) {
        (Some((t, _)), _) => format!("{} (error at {t:.1} s)", o.torn_frames),
        (None, 0) => o.torn_frames.to_string(),
        (None, 1) => format!("{} (1 restart)", o.torn_frames),
        (None, n) => format!("{} ({n} restarts)", o.torn_frames),
    };
    // One table per measure: a row per garment, a cell per clip (as modelled → fitted)
    // and the totals over the clips.
    let table = |md: &mut String, last: &str, show: &dyn Fn(&Outcome) -> String, count: &dyn Fn(&Outcome) -> usize| {
        md.push_str("| garment |");
        for c in &clips {
            let _ = write!(md, " {} |", stem(c));
        }
        let _ = write!(md, " {last} |\n|---|");
        md.push_str(&"---|".repeat(clips.len() + 1));
        md.push('\n');
        for (g, garment) in garments.iter().enumerate() {
            let _ = write!(md, "| {} |", stem(garment).trim_end_matches("_on_female"));
            for c in 0..clips.len() {
                let _ = write!(md, " {} → {} |", show(cell(g, c, 0)), show(cell(g, c, 1)));
            }
            let total = |f: usize| (0..clips.len()).map(|c| count(cell(g, c, f))).sum::<usize>();
            let _ = writeln!(md, " {} → {} |", total(0), total(1));
        }
    };
    let mut md = String::new();
    table(&mut md, "total", &show, &|o| o.torn_frames);
    let _ = writeln!(
        md,
        "\nFrames that end with a coarse spring past 50% (a tear), as modelled → fitted out of the body \
         (`RestFit`), one run each, {}; a failed run counts up to its error; a restart is a \
         garment put back on the body after a blow-up recovery could not save \
         (`BlowUpFallback::Restart`).",
        seconds.map_or("whole clips".to_owned(), |s| format!("the first {s} s of each clip"))
    );
    md.push_str(
        "\nThe deepest particle inside the body (mm, the exact oracle), and in brackets the frames where one \
         ended deeper than 2 mm (the acceptance bound), as modelled → fitted:\n\n",
    );
    let deep = |o: &Outcome| format!("{:.1} ({})", 1e3 * o.deepest_m, o.frames_deep);
    table(&mut md, "frames > 2 mm", &deep, &|o| o.frames_deep);
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    std::fs::write(out.join("survey.csv"), csv).with_context(|| format!("writing {}", out.display()))?;
    std::fs::write(out.join("survey.md"), &md).with_context(|| format!("writing {}", out.display()))?;
    print!("{md}");
    Ok(())
}

fn fit_name(f: RestFit) -> &'static str {
    match f {
        RestFit::Auto => "auto",
        RestFit::AsModelled => "as-modelled",
        RestFit::OutOfBody => "out-of-body",
    }
}
