//! Coarse cloth dynamics: the first stage of the paper (method.md M1–M4).
//!
//! A garment is simulated with *few* particles (a few hundred) to get its gross motion;
//! the visible detail is made later, geometrically. So this crate optimises for small
//! systems stepped many times: plain slices, no allocation per step, and integrators
//! cheap enough that RK4's four force evaluations are affordable.
//!
//! # Model
//! [`ClothModel::from_mesh`] turns a polygon mesh into particles and springs:
//! - **structural** springs on mesh edges, **shear** springs on both diagonals of every
//!   quad, and **bending** springs that skip over a vertex across each interior edge
//!   (see [`SpringKind`]). Bending springs were chosen over a dihedral-angle model
//!   because they are as cheap as any other spring, have a simple Jacobian for the
//!   implicit integrator, and at coarse resolution the difference is invisible: the
//!   visible folds come from the surface stage, not from the coarse bending model.
//! - **two stiffnesses** (M2): a spring longer than its rest length uses the large
//!   stretch stiffness, a shorter one the small compression stiffness. The coarse cloth
//!   may therefore shrink, and that shrinkage is what the wrinkle stage turns back into
//!   length.
//! - stiffnesses are given as membrane moduli in N/m and turned into per-spring
//!   constants `k = E · A / L²` ([`Material`]), so a quad grid behaves alike at any
//!   resolution.
//!
//! # Forces besides springs
//! Spring damping (a ratio of critical, per spring), gravity, linear air drag relative
//! to a wind velocity, and Coulomb-like friction at contacts the caller reports
//! ([`Contact`]): the crate knows nothing of what the cloth touches.
//!
//! # Integrators
//! [`IntegratorKind::Rk4`] (the paper's), [`IntegratorKind::SymplecticEuler`] and
//! [`IntegratorKind::ImplicitEuler`] (Baraff–Witkin, one Newton step solved by
//! conjugate gradients) share the force model and the [`Integrator`] trait, so speed,
//! accuracy and stability can be compared on the same scene. [`stable_dt`] estimates
//! the largest stable step of each from stiffness and mass.
//!
//! # Safety net
//! [`Cloth::step`] checks every substep for non-finite values, runaway strain and
//! runaway speed ([`BlowUpLimits`]). On a blow-up it reverts to the state before the
//! substep and retries it with half the step, up to a limit; [`SimStats`] counts every
//! detection and recovery, and a blow-up that cannot be recovered is an error, never
//! a silent NaN.
//!
//! **This crate knows nothing of bodies, time-lines or surfaces**: a caller moves
//! kinematic particles and resolves collisions through [`StepHook`].
//!
//! # Example: a sheet draped over a ball, with this crate alone
//!
//! The caller owns the obstacle: its hook pushes particles out after each substep and
//! reports the contacts, at which the next substep applies friction.
//!
//! ```
//! use nuno_coarse::obstacle::Sphere;
//! use nuno_coarse::{Cloth, ClothModel, Contact, Material, SimParams, State, StepHook, Vec3};
//! use nuno_mesh::{Topology, shapes};
//!
//! struct Ball(Sphere);
//!
//! impl StepHook for Ball {
//!     fn after_substep(&mut self, _t_s: f64, state: &mut State, contacts: &mut Vec<Contact>) {
//!         // Keep 5 mm of air between cloth and ball.
//!         self.0.collide(&mut state.x, &mut state.v, 0.005, contacts);
//!     }
//! }
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // 17 × 17 particles (the paper's scale), a 1 m sheet 0.8 m up.
//! let sheet = shapes::grid(16, 16, 1.0, 1.0, 0.8);
//! let model = ClothModel::from_mesh(&sheet, &Topology::new(&sheet)?, &Material::default())?;
//! let mut cloth = Cloth::new(model, State::at_rest(sheet.positions.clone()), SimParams::default())?;
//! let ball = Sphere { center: Vec3::new(0.0, 0.4, 0.0), radius_m: 0.3, velocity: Vec3::zeros() };
//! let mut hook = Ball(ball);
//! for _ in 0..120 {
//!     // One 1/60 s frame: RK4 substeps as the stiffest spring needs, each limited
//!     // in strain and collided through the hook.
//!     let report = cloth.step(1.0 / 60.0, &mut hook)?;
//!     assert!(report.max_strain < 0.10);
//! }
//! // After 2 s the sheet has fallen onto the ball and hangs around it, none of it inside.
//! let x = &cloth.state().x;
//! assert!(x.iter().all(|p| (p - ball.center).norm() > ball.radius_m));
//! assert!(x.iter().any(|p| p.y < ball.center.y));
//! # Ok(())
//! # }
//! ```

mod cloth;
mod error;
mod forces;
pub mod integrate;
mod model;
pub mod obstacle;
mod params;
pub mod scenes;
pub mod stability;

pub use cloth::{Cloth, NoHook, OVERSTRETCHED, RESTART_LIMIT_PASSES, StepHook, StepReport};
pub use error::CoarseError;
pub use forces::System;
pub use integrate::{Integrator, IntegratorKind, stable_dt};
pub use model::{ClothModel, Energy, Spring, SpringKind};
pub use obstacle::Contact;
pub use params::{BlowUpLimits, MAX_AREA_DENSITY_KG_PER_M2, Material, SimParams, SimStats, StrainLimit, Substeps};

pub use nuno_mesh::Vec3;

/// Positions and velocities of all particles (struct of arrays).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// Positions (m).
    pub x: Vec<Vec3>,
    /// Velocities (m/s).
    pub v: Vec<Vec3>,
}

impl State {
    /// A state at rest at the given positions.
    pub fn at_rest(x: Vec<Vec3>) -> Self {
        let v = vec![Vec3::zeros(); x.len()];
        State { x, v }
    }

    /// Copies `other` into `self` without reallocating when sizes match.
    pub fn copy_from(&mut self, other: &State) {
        self.x.clone_from(&other.x);
        self.v.clone_from(&other.v);
    }
}
