//! Time integrators behind one interface, over one force model ([`System`]).
//!
//! | kind | stages | stability limit for an undamped mode of frequency ω |
//! |---|---|---|
//! | [`IntegratorKind::Rk4`] (the paper's) | 4 force evaluations | ω·dt ≤ 2√2 ≈ 2.83 (RK4's reach on the imaginary axis) |
//! | [`IntegratorKind::SymplecticEuler`] | 1 | ω·dt ≤ 2 |
//! | [`IntegratorKind::ImplicitEuler`] | 1 + a CG solve | none (but it damps: the error is dissipation) |

mod implicit;
mod rk4;
mod symplectic;

pub use implicit::ImplicitEuler;
pub use rk4::Rk4;
pub use symplectic::SymplecticEuler;

use crate::{State, System};

/// Which integrator to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum IntegratorKind {
    /// Explicit 4th-order Runge–Kutta (M1, the paper's choice).
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler: velocity first, then position.
    SymplecticEuler,
    /// Linearised implicit Euler (Baraff & Witkin 1998): one Newton step, solved by
    /// Jacobi-preconditioned conjugate gradients.
    ImplicitEuler,
}

impl IntegratorKind {
    /// Every kind, in a fixed order.
    pub const ALL: [IntegratorKind; 3] =
        [IntegratorKind::Rk4, IntegratorKind::SymplecticEuler, IntegratorKind::ImplicitEuler];

    /// A short name: `rk4`, `symplectic-euler`, `implicit-euler`.
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::Rk4 => "rk4",
            IntegratorKind::SymplecticEuler => "symplectic-euler",
            IntegratorKind::ImplicitEuler => "implicit-euler",
        }
    }

    /// Parses a [`IntegratorKind::name`].
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// A fresh integrator of this kind with scratch space for `n_particles`.
    pub fn build(self, n_particles: usize, n_springs: usize) -> Box<dyn Integrator> {
        match self {
            IntegratorKind::Rk4 => Box::new(Rk4::new(n_particles)),
            IntegratorKind::SymplecticEuler => Box::new(SymplecticEuler::new(n_particles)),
            IntegratorKind::ImplicitEuler => Box::new(ImplicitEuler::new(n_particles, n_springs)),
        }
    }

    /// The fraction of [`stable_dt`] that `Substeps::Auto` should use, from the
    /// stability sweep (docs/stability.md): RK4 0.9 (it held at 0.9× on every sheet up
    /// to 3,025 particles and blew up at 1.0× on the largest), symplectic Euler 0.75
    /// (held at 0.75×, blew up at 0.8× on the largest), implicit Euler 1.0 (no limit).
    pub fn safety(self) -> f32 {
        match self {
            IntegratorKind::Rk4 => 0.9,
            IntegratorKind::SymplecticEuler => 0.75,
            IntegratorKind::ImplicitEuler => 1.0,
        }
    }

    /// The stability limit `ω·dt` for an undamped oscillation; infinite for implicit.
    pub fn stability_limit(self) -> f32 {
        match self {
            IntegratorKind::Rk4 => 2.0 * std::f32::consts::SQRT_2,
            IntegratorKind::SymplecticEuler => 2.0,
            IntegratorKind::ImplicitEuler => f32::INFINITY,
        }
    }
}

/// The largest stable step (s) of an integrator for a spring network whose highest
/// angular frequency is `omega_max` (see [`crate::ClothModel::max_angular_frequency`])
/// and whose springs are damped at `damping_ratio` of critical.
///
/// `limit / ω_max`, infinite for the implicit integrator. For symplectic Euler the
/// damping is explicit and narrows the limit from 2 to `2(√(1+ζ²) − ζ)` (1.90 at the
/// default ζ = 0.05; from the characteristic polynomial of a damped oscillator under
/// the scheme); RK4's region reaches past the imaginary axis, so damping does not
/// shrink its limit and it is left out there.
pub fn stable_dt(kind: IntegratorKind, omega_max: f32, damping_ratio: f32) -> f32 {
    if omega_max <= 0.0 {
        return f32::INFINITY;
    }
    let zeta = damping_ratio.max(0.0);
    let limit = match kind {
        IntegratorKind::SymplecticEuler => 2.0 * ((1.0 + zeta * zeta).sqrt() - zeta),
        k => k.stability_limit(),
    };
    limit / omega_max
}

/// One integration scheme. Implementations own their scratch buffers, so a step
/// allocates nothing once sized.
pub trait Integrator: Send + std::fmt::Debug {
    /// Which scheme this is.
    fn kind(&self) -> IntegratorKind;

    /// Advances `state` by `h` seconds under the forces of `sys`. Kinematic particles
    /// (inverse mass 0) keep their velocity and move along it.
    fn step(&mut self, sys: &System<'_>, state: &mut State, h: f32);

    /// Work done in the last step beyond force evaluations (CG iterations for the
    /// implicit integrator; 0 otherwise).
    fn last_solver_iterations(&self) -> u32 {
        0
    }
}

/// Resizes a scratch buffer (a no-op once sized).
pub(crate) fn fit<T: Clone + Default>(buf: &mut Vec<T>, n: usize) {
    if buf.len() != n {
        buf.resize(n, T::default());
    }
}
