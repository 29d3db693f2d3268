use crate::{CoarseError, IntegratorKind, Vec3};

/// The heaviest cloth [`Material`] takes (kg/m²): ten times a heavy leather (about
/// 1 kg/m²), and far past any garment. A density of 1e30 (a unit mistake) used to be
/// taken, and the scene then reported a blow-up in its first substep with advice about
/// the stiffness.
pub const MAX_AREA_DENSITY_KG_PER_M2: f32 = 10.0;

/// The cloth material, as membrane properties independent of mesh resolution.
///
/// A spring standing for area `A` with rest length `L` gets `k = E · A / L²`, so on a
/// regular quad grid a structural spring has `k = E` at any resolution (see
/// [`crate::ClothModel::from_mesh`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Mass per area (kg/m²), at most [`MAX_AREA_DENSITY_KG_PER_M2`]. Default 0.15: a
    /// light dress cotton or a blouse poplin weighs 100–150 g/m².
    pub area_density_kg_per_m2: f32,
    /// Stretch modulus for springs *longer* than rest (N/m). Default 50. Real woven
    /// cloth is far stiffer (~10⁴ N/m), but the coarse model caps strain with
    /// [`StrainLimit`], so this only has to keep strain small between corrections, and
    /// the explicit step grows as 1/√E: at 50 N/m a 300-particle garment takes ~9 RK4
    /// substeps per 1/60 s frame, at 600 N/m ~31 (measured on the shared garments).
    /// A garment's own weight (~1 N over a 0.8 m waist) strains it ~2% at 50 N/m.
    pub stretch_n_per_m: f32,
    /// Modulus for springs *shorter* than rest (N/m). Default 0.5 (1% of stretch): the
    /// coarse cloth may shrink almost freely; the wrinkle stage turns the shrinkage back
    /// into surface length (M2).
    pub compress_n_per_m: f32,
    /// Modulus of the quad-diagonal shear springs (N/m), in both directions. Default 5
    /// (10% of stretch): woven cloth shears far more easily than it stretches.
    pub shear_n_per_m: f32,
    /// Modulus of the bending springs (N/m), in both directions. Default 1 (2% of
    /// stretch): enough to keep a coarse cage from crumpling, little enough to drape.
    pub bend_n_per_m: f32,
    /// Spring damping as a fraction of each spring's critical damping (dimensionless).
    /// Default 0.05: takes out particle-scale jitter, keeps the gross swing.
    pub damping_ratio: f32,
    /// Linear air drag per area (kg/(m²·s)); force `-c · A · (v - wind)`. Default 0.1:
    /// slows a falling sheet noticeably only at several m/s.
    pub air_drag_kg_per_m2_s: f32,
    /// Largest spring constant, as a multiple of its modulus (dimensionless). Default
    /// 1.5. `k = E·A/L²` gives a short spring between big elements several times `E`
    /// (6× in decimated garment cages, measured), and the stiffest spring sets the
    /// explicit step for the whole garment. Strain limiting keeps the cloth from
    /// stretching where a capped spring gives way.
    pub max_stiffness_ratio: f32,
    /// Smallest particle mass, as a fraction of the mean (dimensionless). Default 0.5.
    /// Boundary particles of irregular cages carry as little as 1% of the mean area,
    /// and the lightest particle sets the explicit step; lighter particles are raised
    /// to this floor and all masses rescaled so the garment's total mass is kept.
    pub min_mass_ratio: f32,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            area_density_kg_per_m2: 0.15,
            stretch_n_per_m: 50.0,
            compress_n_per_m: 0.5,
            shear_n_per_m: 5.0,
            bend_n_per_m: 1.0,
            damping_ratio: 0.05,
            air_drag_kg_per_m2_s: 0.1,
            max_stiffness_ratio: 1.5,
            min_mass_ratio: 0.5,
        }
    }
}

impl Material {
    /// Checks every field is finite and in its physical range.
    pub fn validate(&self) -> Result<(), CoarseError> {
        positive("area_density_kg_per_m2", self.area_density_kg_per_m2)?;
        if self.area_density_kg_per_m2 > MAX_AREA_DENSITY_KG_PER_M2 {
            return Err(bad("area_density_kg_per_m2", self.area_density_kg_per_m2, "at most 10 kg/m²"));
        }
        positive("stretch_n_per_m", self.stretch_n_per_m)?;
        non_negative("compress_n_per_m", self.compress_n_per_m)?;
        non_negative("shear_n_per_m", self.shear_n_per_m)?;
        non_negative("bend_n_per_m", self.bend_n_per_m)?;
        non_negative("damping_ratio", self.damping_ratio)?;
        if self.damping_ratio > 2.0 {
            return Err(bad("damping_ratio", self.damping_ratio, "at most 2 (heavily over-damped)"));
        }
        non_negative("air_drag_kg_per_m2_s", self.air_drag_kg_per_m2_s)?;
        positive("max_stiffness_ratio", self.max_stiffness_ratio)?;
        non_negative("min_mass_ratio", self.min_mass_ratio)?;
        if self.min_mass_ratio > 1.0 {
            return Err(bad("min_mass_ratio", self.min_mass_ratio, "at most 1 (the mean)"));
        }
        if self.compress_n_per_m > self.stretch_n_per_m {
            return Err(bad("compress_n_per_m", self.compress_n_per_m, "at most stretch_n_per_m (M2)"));
        }
        Ok(())
    }
}

/// How many substeps a call to [`crate::Cloth::step`] takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Substeps {
    /// Enough that each substep is at most `safety` × the integrator's stable step
    /// estimate ([`crate::stable_dt`]); at least one.
    Auto {
        /// Fraction of the estimated stable step to use (0 < safety ≤ 1).
        safety: f32,
    },
    /// Exactly this many (at least one).
    Fixed(u32),
}

/// Post-step strain limiting (Provot 1995): structural springs stretched beyond
/// `max_strain` are shortened back by moving both ends, a few passes per substep.
///
/// This is a hard position correction of the kind the paper relies on (M1): cloth
/// barely stretches, and softer springs plus a strain cap give that at a step size
/// real time can afford.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrainLimit {
    /// Largest allowed stretch `(l - L) / L` (dimensionless). Default 0.08: the
    /// acceptance bound is 10%, and a pass does not reach the cap exactly.
    pub max_strain: f32,
    /// Most Gauss–Seidel passes each time the limiter runs (twice a substep: before
    /// and after collision). It stops early when a pass moves nothing, and after the
    /// first pass it looks only at springs with an end that moved. Default 24. A
    /// particle touching the body slides at most 1 mm per correction, so cloth wrapped
    /// round a limb needs passes to give: with 8, the pants in CMU 02_01 kept a crotch
    /// spring at 10.2% in every run and the pencil skirt in the 09_11 run reached 24%;
    /// with 24, 8.5–8.6% and 9.3–11.0% (docs/pipeline.md). 4 passes left a
    /// full-resolution pair of pants (886 particles) at 11.5%.
    pub iterations: u32,
}

impl Default for StrainLimit {
    fn default() -> Self {
        StrainLimit { max_strain: 0.08, iterations: 24 }
    }
}

/// When a substep counts as blown up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlowUpLimits {
    /// A spring stretched beyond this strain (dimensionless) is a blow-up. Default 2.0
    /// (three times its rest length): no cloth survives that; a stable run with strain
    /// limiting stays near 0.1.
    pub max_strain: f32,
    /// …and grew by more than this (in rest lengths) in one substep's integration.
    /// Default 0.05. Unstable modes grow every substep; a stretch the body imposes is
    /// pulled back by the springs during integration (and re-imposed by the collision
    /// after it), so it does not grow there. 0.5 let unstable modes run too long
    /// before tripping for recovery to work (measured in the recovery test).
    pub max_strain_growth: f32,
    /// A particle faster than this (m/s) is a blow-up. Default 40: a sprinter's hand
    /// peaks near 15 m/s; unstable modes grow exponentially past any such bound.
    pub max_speed_m_per_s: f32,
    /// How often the substep may be halved before giving up. Default 6 (down to 1/64
    /// of the planned substep); 0 turns recovery off, so a blow-up is an error at once.
    pub max_halvings: u32,
}

impl Default for BlowUpLimits {
    fn default() -> Self {
        BlowUpLimits { max_strain: 2.0, max_strain_growth: 0.05, max_speed_m_per_s: 40.0, max_halvings: 6 }
    }
}

/// Simulation settings for one garment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimParams {
    /// Gravity (m/s²). Default (0, −9.81, 0): nuno is Y-up.
    pub gravity_m_per_s2: Vec3,
    /// Air velocity for drag (m/s). Default still air.
    pub wind_m_per_s: Vec3,
    /// Coulomb friction coefficient at contacts (dimensionless). Default 0.4:
    /// cotton on skin is 0.3–0.6.
    pub friction: f32,
    /// Which integrator. Default RK4, the paper's.
    pub integrator: IntegratorKind,
    /// Substep policy. Default `Auto { safety: 0.9 }`, RK4's documented safety; use
    /// [`SimParams::for_integrator`] to get another integrator's.
    pub substeps: Substeps,
    /// Largest substep the implicit integrator takes (s); it has no stability limit,
    /// so this bounds its error instead. Default 1/60 s.
    pub implicit_max_dt_s: f32,
    /// Strain limiting; `None` turns it off. Default on.
    pub strain_limit: Option<StrainLimit>,
    /// Blow-up detection and recovery.
    pub blowup: BlowUpLimits,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            gravity_m_per_s2: Vec3::new(0.0, -9.81, 0.0),
            wind_m_per_s: Vec3::zeros(),
            friction: 0.4,
            integrator: IntegratorKind::Rk4,
            substeps: Substeps::Auto { safety: 0.9 },
            implicit_max_dt_s: 1.0 / 60.0,
            strain_limit: Some(StrainLimit::default()),
            blowup: BlowUpLimits::default(),
        }
    }
}

impl SimParams {
    /// The defaults with `integrator` and its documented safety
    /// ([`IntegratorKind::safety`]).
    pub fn for_integrator(integrator: IntegratorKind) -> Self {
        SimParams { integrator, substeps: Substeps::Auto { safety: integrator.safety() }, ..SimParams::default() }
    }

    /// Checks every field is finite and in range.
    pub fn validate(&self) -> Result<(), CoarseError> {
        for (name, v) in [("gravity_m_per_s2", self.gravity_m_per_s2), ("wind_m_per_s", self.wind_m_per_s)] {
            if !v.iter().all(|c| c.is_finite()) {
                return Err(bad(name, f32::NAN, "finite"));
            }
        }
        non_negative("friction", self.friction)?;
        positive("implicit_max_dt_s", self.implicit_max_dt_s)?;
        if let Substeps::Auto { safety } = self.substeps
            && !(safety > 0.0 && safety <= 1.0)
        {
            return Err(bad("substeps.safety", safety, "in (0, 1]"));
        }
        if let Some(s) = self.strain_limit {
            positive("strain_limit.max_strain", s.max_strain)?;
        }
        positive("blowup.max_strain", self.blowup.max_strain)?;
        non_negative("blowup.max_strain_growth", self.blowup.max_strain_growth)?;
        positive("blowup.max_speed_m_per_s", self.blowup.max_speed_m_per_s)?;
        Ok(())
    }
}

/// Counters a caller can read at any time ([`crate::Cloth::stats`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SimStats {
    /// Calls to `step`.
    pub steps: u64,
    /// Substeps taken, including retried ones.
    pub substeps: u64,
    /// Substeps that tripped the blow-up detector.
    pub blowups_detected: u64,
    /// Steps that finished after at least one blown-up substep was halved.
    pub recoveries: u64,
    /// Strain-limit corrections applied (spring visits that moved particles).
    pub strain_corrections: u64,
    /// Fresh starts after unrecoverable steps ([`crate::Cloth::restart`]).
    pub restarts: u64,
}

fn bad(name: &'static str, value: f32, expected: &'static str) -> CoarseError {
    CoarseError::BadParameter { name, value, expected }
}

fn positive(name: &'static str, v: f32) -> Result<(), CoarseError> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(bad(name, v, "finite and > 0")) }
}

fn non_negative(name: &'static str, v: f32) -> Result<(), CoarseError> {
    if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(bad(name, v, "finite and >= 0")) }
}
