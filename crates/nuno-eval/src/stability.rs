//! The stability sweep: integrator × step × stretch stiffness on two scenes, and
//! integrator × step × particle count on the swing; CSV + SVG charts of the measured
//! boundary beside the theoretical one.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context;
use nuno_coarse::scenes::{SceneConfig, SceneKind};
use nuno_coarse::stability::{Outcome, Probe, Trace};
use nuno_coarse::{IntegratorKind, Material};
use plotters::prelude::*;

/// Steps as multiples of RK4's theoretical step for the probe's stiffness.
const MULTIPLIERS: [f32; 13] = [0.25, 0.35, 0.5, 0.7, 1.0, 1.2, 1.4, 1.7, 2.0, 2.8, 4.0, 8.0, 16.0];
const QUICK_MULTIPLIERS: [f32; 7] = [0.5, 0.7, 1.0, 1.4, 2.0, 4.0, 8.0];
const STIFFNESSES: [f32; 7] = [30.0, 100.0, 300.0, 1000.0, 3000.0, 10_000.0, 30_000.0];
const QUICK_STIFFNESSES: [f32; 3] = [100.0, 1000.0, 10_000.0];
const PARTICLES: [u32; 4] = [100, 300, 1000, 3000];
const MAP_PARTICLES: u32 = 169;
const MAX_DT: f32 = 1.0 / 60.0;
/// Frame-sized steps every line also runs: what a real-time caller would like to take.
const FRAME_DTS: [f32; 4] = [1.0 / 480.0, 1.0 / 240.0, 1.0 / 120.0, 1.0 / 60.0];

/// One measured run.
struct Row {
    scene: SceneKind,
    integrator: IntegratorKind,
    particles: usize,
    stretch: f32,
    dt: f32,
    theory_dt: f32,
    rk4_theory_dt: f32,
    outcome: Outcome,
    trace: Trace,
    reference: std::sync::Arc<(Trace, f64)>,
}

/// Runs `jobs` on all cores, keeping their order.
fn parallel<T: Send + Sync, R: Send>(jobs: Vec<T>, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<R>>> = Mutex::new((0..jobs.len()).map(|_| None).collect());
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    let r = f(job);
                    if let Ok(mut o) = out.lock() {
                        o[i] = Some(r);
                    }
                }
            });
        }
    });
    out.into_inner().unwrap_or_default().into_iter().flatten().collect()
}

pub(crate) fn run(out: &Path, quick: bool) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let multipliers: &[f32] = if quick { &QUICK_MULTIPLIERS } else { &MULTIPLIERS };
    let stiffnesses: &[f32] = if quick { &QUICK_STIFFNESSES } else { &STIFFNESSES };
    let particles: &[u32] = if quick { &PARTICLES[..2] } else { &PARTICLES };
    let started = std::time::Instant::now();

    // Probes without a step: (scene config, material, duration).
    let mut bases = Vec::new();
    for &scene in &SceneKind::ALL {
        for &e in stiffnesses {
            bases.push((SceneConfig::with_particles(scene, MAP_PARTICLES), e, 2.0f32));
        }
    }
    for &n in particles {
        bases.push((SceneConfig::with_particles(SceneKind::PinnedSwing, n), Material::default().stretch_n_per_m, 1.0));
    }
    let probe_of = |(scene, e, duration): &(SceneConfig, f32, f32)| Probe {
        scene: *scene,
        material: Material { stretch_n_per_m: *e, ..Material::default() },
        integrator: IntegratorKind::Rk4,
        dt_s: 1e-3,
        duration_s: *duration,
        strain_limit: None,
    };
    eprintln!("stability: {} references…", bases.len());
    let references: Vec<std::sync::Arc<(Trace, f64)>> = parallel(bases.clone(), |b| {
        std::sync::Arc::new(probe_of(b).reference().unwrap_or_else(|e| panic!("reference failed: {e}")))
    });

    let mut jobs = Vec::new();
    for (bi, b) in bases.iter().enumerate() {
        let base = probe_of(b);
        let rk4_dt = base.theoretical_dt();
        let mut dts: Vec<f32> = multipliers.iter().map(|m| m * rk4_dt).filter(|&dt| dt <= MAX_DT * 1.0001).collect();
        for f in FRAME_DTS {
            if dts.iter().all(|&d| (d / f - 1.0).abs() > 0.1) {
                dts.push(f);
            }
        }
        dts.sort_by(f32::total_cmp);
        for integrator in IntegratorKind::ALL {
            for &dt in &dts {
                jobs.push((bi, Probe { integrator, dt_s: dt, ..base }, rk4_dt));
            }
        }
    }
    eprintln!("stability: {} runs…", jobs.len());
    let rows: Vec<Row> = parallel(jobs, |(bi, probe, rk4_dt)| {
        let trace = probe.run().unwrap_or_else(|e| panic!("probe failed to build: {e}"));
        let reference = references[*bi].clone();
        Row {
            scene: probe.scene.kind,
            integrator: probe.integrator,
            particles: trace.final_x.len(),
            stretch: probe.material.stretch_n_per_m,
            dt: probe.dt_s,
            theory_dt: probe.theoretical_dt(),
            rk4_theory_dt: *rk4_dt,
            outcome: trace.classify(&reference.0),
            trace,
            reference,
        }
    });
    write_csv(&out.join("runs.csv"), &rows)?;
    let summary = boundaries(&rows);
    write_summary(&out.join("boundary.csv"), &summary)?;
    chart_map(&out.join("stability-map.svg"), &rows, &summary)?;
    chart_particles(&out.join("stability-particles.svg"), &rows)?;
    eprintln!("stability: {} runs in {:.0} s; wrote {}", rows.len(), started.elapsed().as_secs_f64(), out.display());
    for b in &summary {
        println!(
            "{:13} {:17} n={:5} E={:7.0} theory {:.2e} s, last stable {:.2e} s ({:.2}×), first blow-up {}, first over-damped {}",
            b.scene.name(),
            b.integrator.name(),
            b.particles,
            b.stretch,
            b.theory_dt,
            b.last_stable_dt,
            b.last_stable_dt / b.theory_dt.min(f32::MAX),
            b.first_blowup_dt.map_or("none".to_owned(), |d| format!("{d:.2e} s")),
            b.first_overdamped_dt.map_or("none".to_owned(), |d| format!("{d:.2e} s"))
        );
    }
    Ok(())
}

fn write_csv(path: &Path, rows: &[Row]) -> anyhow::Result<()> {
    let mut s = String::from(
        "scene,integrator,particles,stretch_n_per_m,dt_s,theory_dt_s,rk4_theory_dt_s,outcome,blew_up_at_s,\
         kinetic_integral_js,reference_kinetic_integral_js,reference_convergence,rms_to_reference_m,max_strain,steps,wall_s\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{:.6e},{:.6e},{:.6e},{},{},{:.6},{:.6},{:.4},{:.5},{:.4},{},{:.4}",
            r.scene.name(),
            r.integrator.name(),
            r.particles,
            r.stretch,
            r.dt,
            r.theory_dt,
            r.rk4_theory_dt,
            r.outcome.name(),
            r.trace.blew_up_at_s.map_or(String::new(), |t| format!("{t:.4}")),
            r.trace.kinetic_integral_js,
            r.reference.0.kinetic_integral_js,
            r.reference.1,
            r.trace.rms_distance_m(&r.reference.0),
            r.trace.max_strain,
            r.trace.steps,
            r.trace.wall_s
        );
    }
    std::fs::write(path, s).with_context(|| format!("writing {}", path.display()))
}

/// The measured boundary of one (scene, integrator, particles, stiffness) line.
struct Boundary {
    scene: SceneKind,
    integrator: IntegratorKind,
    particles: usize,
    stretch: f32,
    theory_dt: f32,
    last_stable_dt: f32,
    first_blowup_dt: Option<f32>,
    first_overdamped_dt: Option<f32>,
}

fn boundaries(rows: &[Row]) -> Vec<Boundary> {
    let mut out: Vec<Boundary> = Vec::new();
    for r in rows {
        let key = (r.scene, r.integrator, r.particles, r.stretch.to_bits());
        let b = match out.iter_mut().find(|b| (b.scene, b.integrator, b.particles, b.stretch.to_bits()) == key) {
            Some(b) => b,
            None => {
                out.push(Boundary {
                    scene: r.scene,
                    integrator: r.integrator,
                    particles: r.particles,
                    stretch: r.stretch,
                    theory_dt: r.theory_dt,
                    last_stable_dt: 0.0,
                    first_blowup_dt: None,
                    first_overdamped_dt: None,
                });
                out.last_mut().expect("just pushed")
            }
        };
        if r.outcome == Outcome::BlewUp {
            b.first_blowup_dt = Some(b.first_blowup_dt.map_or(r.dt, |d| d.min(r.dt)));
        }
        if r.outcome == Outcome::OverDamped {
            b.first_overdamped_dt = Some(b.first_overdamped_dt.map_or(r.dt, |d| d.min(r.dt)));
        }
    }
    for b in &mut out {
        b.last_stable_dt = rows
            .iter()
            .filter(|r| {
                (r.scene, r.integrator, r.particles, r.stretch) == (b.scene, b.integrator, b.particles, b.stretch)
            })
            .filter(|r| r.outcome != Outcome::BlewUp && b.first_blowup_dt.is_none_or(|d| r.dt < d))
            .map(|r| r.dt)
            .fold(0.0, f32::max);
    }
    out
}

fn write_summary(path: &Path, summary: &[Boundary]) -> anyhow::Result<()> {
    let mut s = String::from(
        "scene,integrator,particles,stretch_n_per_m,theory_dt_s,last_stable_dt_s,first_blowup_dt_s,first_overdamped_dt_s,last_stable_over_theory\n",
    );
    for b in summary {
        let ratio =
            if b.theory_dt.is_finite() { format!("{:.3}", b.last_stable_dt / b.theory_dt) } else { String::new() };
        let theory = if b.theory_dt.is_finite() { format!("{:.4e}", b.theory_dt) } else { "inf".into() };
        let _ = writeln!(
            s,
            "{},{},{},{},{theory},{:.4e},{},{},{ratio}",
            b.scene.name(),
            b.integrator.name(),
            b.particles,
            b.stretch,
            b.last_stable_dt,
            b.first_blowup_dt.map_or(String::new(), |d| format!("{d:.4e}")),
            b.first_overdamped_dt.map_or(String::new(), |d| format!("{d:.4e}"))
        );
    }
    std::fs::write(path, s).with_context(|| format!("writing {}", path.display()))
}

fn outcome_color(o: Outcome) -> RGBColor {
    match o {
        Outcome::Stable => RGBColor(40, 160, 60),
        Outcome::OverDamped => RGBColor(235, 150, 20),
        Outcome::BlewUp => RGBColor(210, 40, 40),
    }
}

/// `k`-range of the theoretical bound line: dt = limit / ω(E), ω ∝ sqrt(E) for the
/// stretch-dominated network; interpolated between the measured (E, theory) points.
fn bound_line(rows: &[Row], scene: SceneKind, integrator: IntegratorKind) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.scene == scene && r.particles == MAP_PARTICLES as usize && r.integrator == integrator)
        .map(|r| (f64::from(r.theory_dt), f64::from(r.stretch)))
        .filter(|p| p.0.is_finite())
        .collect();
    pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    pts.dedup();
    pts
}

fn chart_map(path: &Path, rows: &[Row], summary: &[Boundary]) -> anyhow::Result<()> {
    let (root, body) = crate::titled_svg(
        path,
        (1500, 900),
        "Stability map: outcome per run (green stable, orange over-damped, red blew up); black: theoretical bound of the panel's integrator, grey: RK4's, blue: measured boundary",
        15,
    )?;
    let panels = body.split_evenly((2, 3));
    let map_rows: Vec<&Row> = rows.iter().filter(|r| r.particles == MAP_PARTICLES as usize).collect();
    let (x_lo, x_hi) = (1e-5f64, 3e-2f64);
    let (y_lo, y_hi) = (20f64, 5e4f64);
    for (pi, panel) in panels.iter().enumerate() {
        let scene = SceneKind::ALL[pi / 3];
        let integrator = IntegratorKind::ALL[pi % 3];
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{} — {}", scene.name(), integrator.name()), ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), (y_lo..y_hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("substep dt (s)")
            .y_desc("stretch modulus E (N/m)")
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .max_light_lines(3)
            .draw()?;
        chart.draw_series(
            map_rows
                .iter()
                .filter(|r| r.scene == scene && r.integrator == integrator)
                .map(|r| Circle::new((f64::from(r.dt), f64::from(r.stretch)), 4, outcome_color(r.outcome).filled())),
        )?;
        chart.draw_series(LineSeries::new(
            bound_line(rows, scene, IntegratorKind::Rk4),
            RGBColor(150, 150, 150).stroke_width(2),
        ))?;
        chart.draw_series(LineSeries::new(bound_line(rows, scene, integrator), BLACK.stroke_width(2)))?;
        let mut measured: Vec<(f64, f64)> = summary
            .iter()
            .filter(|b| b.scene == scene && b.integrator == integrator && b.particles == MAP_PARTICLES as usize)
            .filter(|b| b.first_blowup_dt.is_some())
            .map(|b| (f64::from(b.last_stable_dt), f64::from(b.stretch)))
            .collect();
        measured.sort_by(|a, b| a.1.total_cmp(&b.1));
        chart.draw_series(LineSeries::new(measured, BLUE.stroke_width(2)))?;
    }
    root.present()?;
    Ok(())
}

fn chart_particles(path: &Path, rows: &[Row]) -> anyhow::Result<()> {
    let (root, body) = crate::titled_svg(
        path,
        (1500, 480),
        "Pinned swing, E = 600 N/m: outcome per run vs particle count (green stable, orange over-damped, red blew up); black: the integrator's theoretical bound, grey: RK4's",
        15,
    )?;
    let panels = body.split_evenly((1, 3));
    let sweep: Vec<&Row> = rows
        .iter()
        .filter(|r| r.scene == SceneKind::PinnedSwing && r.stretch == Material::default().stretch_n_per_m)
        .collect();
    for (pi, panel) in panels.iter().enumerate() {
        let integrator = IntegratorKind::ALL[pi];
        let mut chart = ChartBuilder::on(panel)
            .caption(integrator.name(), ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d((5e-5f64..3e-2f64).log_scale(), (60f64..5000f64).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("substep dt (s)")
            .y_desc("particles")
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .max_light_lines(3)
            .draw()?;
        chart.draw_series(
            sweep
                .iter()
                .filter(|r| r.integrator == integrator)
                .map(|r| Circle::new((f64::from(r.dt), r.particles as f64), 4, outcome_color(r.outcome).filled())),
        )?;
        for (k, color) in [(IntegratorKind::Rk4, RGBColor(150, 150, 150)), (integrator, RGBColor(0, 0, 0))] {
            let mut line: Vec<(f64, f64)> = sweep
                .iter()
                .filter(|r| r.integrator == k && r.theory_dt.is_finite())
                .map(|r| (f64::from(r.theory_dt), r.particles as f64))
                .collect();
            line.sort_by(|a, b| a.1.total_cmp(&b.1));
            line.dedup();
            chart.draw_series(LineSeries::new(line, color.stroke_width(2)))?;
        }
    }
    root.present()?;
    Ok(())
}
