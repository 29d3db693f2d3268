//! `nuno-eval`: the evaluation harness behind `cargo xtask stability` (and later the
//! speed/accuracy runs). It is a binary so that sweeps run optimised while xtask itself
//! stays a tiny debug build.

mod peer;
mod resolution;
mod spread;
mod stability;
mod surface;
mod survey;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(about = "nuno evaluation harness")]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Sweep integrator × dt × stretch stiffness × particle count; write CSV + SVG.
    Stability {
        /// Output folder (CSV and SVG go here).
        #[arg(long, default_value = "docs/stability")]
        out: PathBuf,
        /// A smaller sweep for a quick look (fewer stiffnesses and steps).
        #[arg(long)]
        quick: bool,
    },
    /// Detail penetration avoidance: probed vertices, cost and misses per touch
    /// setting on real motion (needs the shared data).
    Surface {
        /// Output folder.
        #[arg(long, default_value = "docs/surface")]
        out: PathBuf,
        /// Seconds of the clip after the blend-in.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
    },
    /// The coarse acceptance runs repeated with the clip started a fraction of a
    /// millisecond later each time: how far chaos alone moves their figures (needs the
    /// shared data).
    Spread {
        /// Output folder (`spread.csv`, `spread.md`).
        #[arg(long, default_value = "docs/pipeline")]
        out: PathBuf,
        /// Runs per case.
        #[arg(long, default_value_t = 7)]
        runs: usize,
        /// How much later each run starts the clip than the one before (ms).
        #[arg(long, default_value_t = 0.25)]
        offset_ms: f64,
    },
    /// How much model a scene needs: cage density and tessellation level against
    /// accuracy and speed, for the long skirt and the pants on CMU 02_01 (needs the
    /// shared data).
    Resolution {
        /// Output folder (`resolution.csv`, `resolution.md`).
        #[arg(long, default_value = "docs/resolution")]
        out: PathBuf,
        /// Seconds of the clip after the blend-in.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// Runs per cage density (medians are reported).
        #[arg(long, default_value_t = 3)]
        runs: usize,
    },
    /// nuno beside a full simulation of the garment by a peer solver
    /// (rapier-cloth-core's XPBD) on CMU 02_01: depth, stretch, area, curvature and time
    /// per frame, the peer at several resolutions (needs the shared data).
    Peer {
        /// Output folder (`peer.csv`, `peer.md`, `peer.svg`).
        #[arg(long, default_value = "docs/peer")]
        out: PathBuf,
        /// The shared garment (a file of `garments/makehuman-on-female/`).
        #[arg(long, default_value = "helper-skirt_on_female.obj")]
        garment: String,
        /// Seconds of the clip after the blend-in.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// The peer's resolutions: segments per garment edge (1: the garment's own mesh).
        #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
        levels: Vec<u32>,
        /// The peer's substeps per 1/60 s frame, one run each (doubled, to see it
        /// converge).
        #[arg(long, value_delimiter = ',', default_value = "16,32")]
        substeps: Vec<u32>,
    },
    /// Every shared garment on every shared clip, coarse only, as modelled and fitted
    /// out of the body: frames with a tear, recoveries, restarts, depth, errors (needs
    /// the shared data).
    Survey {
        /// Output folder (`survey.csv`, `survey.md`).
        #[arg(long, default_value = "docs/pipeline")]
        out: PathBuf,
        /// Seconds of each clip after the blend-in (default: the whole clip).
        #[arg(long)]
        seconds: Option<f64>,
        /// Threads running cases at once.
        #[arg(long, default_value_t = 2)]
        threads: usize,
    },
}

/// A file of the shared real data: under `$NUNO_DATA`, else `../shared/data` beside the
/// checkout.
fn data(rel: &str) -> PathBuf {
    std::env::var_os("NUNO_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"))
        .join(rel)
}

/// A CMU clip of the shared data by its id (`02_01`), converted with the default import.
fn cmu_clip(id: &str) -> anyhow::Result<nuno::body::motion::Clip> {
    bvh_clip(&data(&format!("mocap/cmu-mb/{id}.bvh")))
}

/// A BVH clip, converted with the default import.
fn bvh_clip(path: &std::path::Path) -> anyhow::Result<nuno::body::motion::Clip> {
    Ok(nuno::body::bvh::Bvh::read(path)?.to_clip(Default::default())?)
}

/// A shared MakeHuman garment fitted to the female body, by file name (decimetres).
fn makehuman_garment(file: &str) -> anyhow::Result<nuno::mesh::PolyMesh> {
    let path = data(&format!("garments/makehuman-on-female/{file}"));
    let opts = nuno::mesh::obj::ObjReadOptions { unit: nuno::mesh::LengthUnit::Decimetre };
    Ok(nuno::mesh::obj::read_obj(&path, opts)?.0)
}

/// A drawing area of an SVG chart.
type Page<'a> = plotters::drawing::DrawingArea<plotters::prelude::SVGBackend<'a>, plotters::coord::Shift>;
/// A page of the charts: a white SVG of `size` pixels at `path` with `title` (in a
/// `font` px sans-serif) across its top 40 px; returns the page, to present when drawn,
/// and the area under the title.
fn titled_svg<'a>(
    path: &'a std::path::Path,
    size: (u32, u32),
    title: &str,
    font: u32,
) -> anyhow::Result<(Page<'a>, Page<'a>)> {
    use plotters::prelude::*;
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(40);
    head.draw_text(title, &TextStyle::from(("sans-serif", font).into_font()), (10, 12))?;
    Ok((root, body))
}

/// A chart of time per frame (log) against a measure, on an SVG page.
type TimeChart<'a, 'b> = plotters::chart::ChartContext<
    'a,
    plotters::prelude::SVGBackend<'b>,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::combinators::LogCoord<f64>,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// A time chart on `panel`: `label` over it and up its side, ms per frame (log) from
/// `ms.0` to `ms.1` along, 0 to `y_max` up, the 60 and 30 fps frame budgets dashed and
/// named.
fn time_chart<'a, 'b>(
    panel: &'a Page<'b>,
    label: &str,
    ms: (f64, f64),
    y_max: f64,
) -> anyhow::Result<TimeChart<'a, 'b>> {
    use plotters::prelude::*;
    let (ms_min, ms_max) = ms;
    let mut chart = ChartBuilder::on(panel)
        .caption(label, ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d((ms_min..ms_max).log_scale(), 0f64..y_max)?;
    chart
        .configure_mesh()
        .x_desc("ms per frame (log)")
        .y_desc(label)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .max_light_lines(3)
        .draw()?;
    for (budget, name) in [(1000.0 / 60.0, "60 fps"), (1000.0 / 30.0, "30 fps")] {
        if budget < ms_max {
            chart.draw_series(DashedLineSeries::new(
                [(budget, 0.0), (budget, y_max)],
                6,
                4,
                RGBColor(120, 120, 120).stroke_width(1),
            ))?;
            chart.draw_series(std::iter::once(Text::new(
                name,
                (budget * 1.02, y_max * 0.97),
                ("sans-serif", 13).into_font(),
            )))?;
        }
    }
    Ok(chart)
}

fn main() -> anyhow::Result<()> {
    let command = Args::parse().command;
    // Zero runs would write tables of NaN medians that look like results.
    if let Command::Spread { runs: 0, .. } | Command::Resolution { runs: 0, .. } = command {
        anyhow::bail!("--runs 0: give at least one run");
    }
    match command {
        Command::Stability { out, quick } => stability::run(&out, quick),
        Command::Surface { out, seconds } => surface::run(&out, seconds),
        Command::Spread { out, runs, offset_ms } => spread::run(&out, runs, offset_ms),
        Command::Resolution { out, seconds, runs } => resolution::run(&out, seconds, runs),
        Command::Survey { out, seconds, threads } => survey::run(&out, seconds, threads),
        Command::Peer { out, garment, seconds, levels, substeps } => {
            peer::run(&out, &garment, seconds, &levels, &substeps)
        }
    }
}
