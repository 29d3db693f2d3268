//! Stability probes: run one scene with one integrator at one fixed step, and classify
//! the run against a converged reference. `cargo xtask stability` sweeps these over
//! integrator × step × stiffness × particle count; the tests assert the margins the
//! sweep justifies, with the same code.
//!
//! A probe runs with recovery **off** (a blow-up ends it) and, by default, strain
//! limiting off too, so what is measured is the integrator on the spring network, not
//! the safety net.

use std::time::Instant;

use crate::scenes::{self, SceneConfig};
use crate::{BlowUpLimits, IntegratorKind, Material, SimParams, StrainLimit, Substeps, Vec3, stable_dt};

/// One run to make.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probe {
    /// Scene and size.
    pub scene: SceneConfig,
    /// Material (the sweep varies its stretch modulus).
    pub material: Material,
    /// Integrator.
    pub integrator: IntegratorKind,
    /// Fixed step (s).
    pub dt_s: f32,
    /// Simulated time (s).
    pub duration_s: f32,
    /// Strain limiting during the probe; `None` by default.
    pub strain_limit: Option<StrainLimit>,
}

/// What a run measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// When the detector tripped (s), if it did.
    pub blew_up_at_s: Option<f64>,
    /// ∫ kinetic energy dt over the run (J·s): how much motion there was.
    pub kinetic_integral_js: f64,
    /// Positions at the end (or at the blow-up).
    pub final_x: Vec<Vec3>,
    /// Largest structural strain seen.
    pub max_strain: f32,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock time of the run (s).
    pub wall_s: f64,
}

/// How a run ended, compared with the reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// Finished, with at least [`OVERDAMPED_BELOW`] of the reference's motion.
    Stable,
    /// Finished, but with less motion than that: numerical damping ate the swing.
    OverDamped,
    /// The blow-up detector tripped.
    BlewUp,
}

impl Outcome {
    /// `stable`, `over-damped` or `blew-up`.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Stable => "stable",
            Outcome::OverDamped => "over-damped",
            Outcome::BlewUp => "blew-up",
        }
    }
}

/// A run whose ∫KE dt is below this fraction of the reference's is over-damped.
pub const OVERDAMPED_BELOW: f64 = 0.7;

impl Probe {
    /// The theoretical largest stable step of this probe's integrator ([`stable_dt`]).
    pub fn theoretical_dt(&self) -> f32 {
        match scenes::build(&self.scene, &self.material, &SimParams::default()) {
            Ok(s) => stable_dt(self.integrator, s.cloth.model().max_angular_frequency(), self.material.damping_ratio),
            Err(_) => 0.0,
        }
    }

    /// Runs the probe.
    pub fn run(&self) -> Result<Trace, crate::CoarseError> {
        let params = SimParams {
            integrator: self.integrator,
            substeps: Substeps::Fixed(1),
            strain_limit: self.strain_limit,
            blowup: BlowUpLimits { max_halvings: 0, ..BlowUpLimits::default() },
            ..SimParams::default()
        };
        let mut scene = scenes::build(&self.scene, &self.material, &params)?;
        let steps = (f64::from(self.duration_s) / f64::from(self.dt_s)).ceil().max(1.0) as u64;
        let g = params.gravity_m_per_s2;
        let mut trace = Trace {
            blew_up_at_s: None,
            kinetic_integral_js: 0.0,
            final_x: Vec::new(),
            max_strain: 0.0,
            steps: 0,
            wall_s: 0.0,
        };
        let start = Instant::now();
        for _ in 0..steps {
            match scene.cloth.step(self.dt_s, &mut scene.hook) {
                Ok(r) => trace.max_strain = trace.max_strain.max(r.max_strain),
                Err(_) => {
                    trace.blew_up_at_s = Some(scene.cloth.time_s());
                    break;
                }
            }
            trace.steps += 1;
            let e = scene.cloth.model().energy(scene.cloth.state(), g);
            trace.kinetic_integral_js += f64::from(e.kinetic_j) * f64::from(self.dt_s);
        }
        trace.wall_s = start.elapsed().as_secs_f64();
        trace.final_x = scene.cloth.state().x.clone();
        Ok(trace)
    }

    /// The converged reference for this probe's scene and material: RK4 at a tenth of
    /// its theoretical step, checked against a run at half that step.
    ///
    /// Returns the reference and the relative difference of ∫KE dt between the two
    /// (the convergence error).
    pub fn reference(&self) -> Result<(Trace, f64), crate::CoarseError> {
        let rk4 = Probe { integrator: IntegratorKind::Rk4, strain_limit: self.strain_limit, ..*self };
        let dt = (0.1 * rk4.theoretical_dt()).min(1e-3);
        let a = Probe { dt_s: dt, ..rk4 }.run()?;
        let b = Probe { dt_s: 0.5 * dt, ..rk4 }.run()?;
        let err = (a.kinetic_integral_js - b.kinetic_integral_js).abs() / b.kinetic_integral_js.max(1e-12);
        Ok((b, err))
    }
}

impl Trace {
    /// Classifies this run against a reference.
    pub fn classify(&self, reference: &Trace) -> Outcome {
        if self.blew_up_at_s.is_some() {
            Outcome::BlewUp
        } else if self.kinetic_integral_js < OVERDAMPED_BELOW * reference.kinetic_integral_js {
            Outcome::OverDamped
        } else {
            Outcome::Stable
        }
    }

    /// RMS distance (m) between this run's final positions and another's.
    pub fn rms_distance_m(&self, other: &Trace) -> f32 {
        if self.final_x.len() != other.final_x.len() || self.final_x.is_empty() {
            return f32::INFINITY;
        }
        let s: f32 = self.final_x.iter().zip(&other.final_x).map(|(a, b)| (a - b).norm_squared()).sum();
        (s / self.final_x.len() as f32).sqrt()
    }
}
