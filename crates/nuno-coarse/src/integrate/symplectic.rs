use super::{Integrator, IntegratorKind, fit};
use crate::{State, System, Vec3};

/// Semi-implicit Euler: `v += h·a(x, v)`, then `x += h·v`. One force evaluation.
#[derive(Debug, Default)]
pub struct SymplecticEuler {
    a: Vec<Vec3>,
}

impl SymplecticEuler {
    /// Scratch for `n` particles.
    pub fn new(n: usize) -> Self {
        SymplecticEuler { a: vec![Vec3::zeros(); n] }
    }
}

impl Integrator for SymplecticEuler {
    fn kind(&self) -> IntegratorKind {
        IntegratorKind::SymplecticEuler
    }

    fn step(&mut self, sys: &System<'_>, state: &mut State, h: f32) {
        fit(&mut self.a, state.x.len());
        sys.accelerations(&state.x, &state.v, h, &mut self.a);
        for ((x, v), a) in state.x.iter_mut().zip(state.v.iter_mut()).zip(&self.a) {
            *v += h * a;
            *x += h * *v;
        }
    }
}
