use nalgebra::Matrix3;

use super::{Integrator, IntegratorKind, fit};
use crate::{State, System, Vec3};

/// Linearised implicit Euler after Baraff & Witkin (1998): one Newton step of
/// `(M − h ∂f/∂v − h² ∂f/∂x) Δv = h (f₀ + h ∂f/∂x v₀)`, solved matrix-free by
/// Jacobi-preconditioned conjugate gradients; kinematic particles are held by
/// filtering their components out of the solve. Then `v += Δv`, `x += h·v`.
#[derive(Debug)]
pub struct ImplicitEuler {
    /// Relative residual at which CG stops. Default 1e-4.
    pub tolerance: f32,
    /// Most CG iterations per step. Default 200.
    pub max_iterations: u32,
    blocks: Vec<Matrix3<f32>>,
    f0: Vec<Vec3>,
    rhs: Vec<Vec3>,
    diag: Vec<Vec3>,
    dv: Vec<Vec3>,
    r: Vec<Vec3>,
    z: Vec<Vec3>,
    p: Vec<Vec3>,
    ap: Vec<Vec3>,
    last_iterations: u32,
}

impl ImplicitEuler {
    /// Scratch for `n` particles and `n_springs` springs.
    pub fn new(n: usize, n_springs: usize) -> Self {
        let z = vec![Vec3::zeros(); n];
        ImplicitEuler {
            tolerance: 1e-4,
            max_iterations: 200,
            blocks: vec![Matrix3::zeros(); n_springs],
            f0: z.clone(),
            rhs: z.clone(),
            diag: z.clone(),
            dv: z.clone(),
            r: z.clone(),
            z: z.clone(),
            p: z.clone(),
            ap: z,
            last_iterations: 0,
        }
    }

    /// `out = A·y` for the system matrix, with kinematic rows/columns filtered out.
    fn apply(&self, sys: &System<'_>, h: f32, y: &[Vec3], out: &mut [Vec3]) {
        let m = sys.model;
        let drag = m.material().air_drag_kg_per_m2_s;
        for (k, o) in out.iter_mut().enumerate() {
            *o = (m.mass()[k] + h * drag * m.particle_area()[k]) * y[k];
        }
        for (s, b) in m.springs.iter().zip(&self.blocks) {
            let (i, j) = (s.i as usize, s.j as usize);
            let t = b * (y[i] - y[j]);
            out[i] += t;
            out[j] -= t;
        }
        filter(sys, out);
    }
}

/// Zeroes the components of kinematic particles (Baraff–Witkin's S filter).
fn filter(sys: &System<'_>, y: &mut [Vec3]) {
    for (yk, &im) in y.iter_mut().zip(sys.model.inv_mass()) {
        if im == 0.0 {
            *yk = Vec3::zeros();
        }
    }
}

fn dot(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x.dot(y)).sum()
}

impl Integrator for ImplicitEuler {
    fn kind(&self) -> IntegratorKind {
        IntegratorKind::ImplicitEuler
    }

    fn last_solver_iterations(&self) -> u32 {
        self.last_iterations
    }

    fn step(&mut self, sys: &System<'_>, state: &mut State, h: f32) {
        let n = state.x.len();
        for b in [
            &mut self.f0,
            &mut self.rhs,
            &mut self.diag,
            &mut self.dv,
            &mut self.r,
            &mut self.z,
            &mut self.p,
            &mut self.ap,
        ] {
            fit(b, n);
        }
        fit(&mut self.blocks, sys.model.springs.len());
        let (x, v) = (&state.x, &state.v);
        sys.forces(x, v, h, &mut self.f0);
        sys.spring_blocks(x, h, &mut self.blocks);

        // rhs = h f0 + h² (∂f/∂x) v0. The stiffness part of each block is needed alone
        // here; recompute it from the block minus its damping part would cost as much,
        // so evaluate h²K·(v_j − v_i) directly.
        let m = sys.model;
        for k in 0..n {
            self.rhs[k] = h * self.f0[k];
        }
        for s in &m.springs {
            let (i, j) = (s.i as usize, s.j as usize);
            let d = x[j] - x[i];
            let l = d.norm();
            if l <= 1e-12 {
                continue;
            }
            let dir = d / l;
            let stretch = l - s.rest_length_m;
            let k = if stretch > 0.0 { s.k_stretch } else { s.k_compress };
            let geometric = (1.0 - s.rest_length_m / l).max(0.0);
            let dvji = v[j] - v[i];
            let along = dir * dir.dot(&dvji);
            let kv = k * (along + geometric * (dvji - along));
            self.rhs[i] += h * h * kv;
            self.rhs[j] -= h * h * kv;
        }
        filter(sys, &mut self.rhs);

        // Jacobi preconditioner: the diagonal of A.
        let drag = m.material().air_drag_kg_per_m2_s;
        for k in 0..n {
            let d = m.mass()[k] + h * drag * m.particle_area()[k];
            self.diag[k] = Vec3::new(d, d, d);
        }
        for (s, b) in m.springs.iter().zip(&self.blocks) {
            let bd = Vec3::new(b[(0, 0)], b[(1, 1)], b[(2, 2)]);
            self.diag[s.i as usize] += bd;
            self.diag[s.j as usize] += bd;
        }

        // PCG from Δv = 0.
        for k in 0..n {
            self.dv[k] = Vec3::zeros();
            self.r[k] = self.rhs[k];
            self.z[k] = self.r[k].component_div(&self.diag[k]);
            self.p[k] = self.z[k];
        }
        filter(sys, &mut self.z);
        filter(sys, &mut self.p);
        let rhs_norm2 = dot(&self.rhs, &self.rhs).max(1e-30);
        let tol2 = self.tolerance * self.tolerance * rhs_norm2;
        let mut rz = dot(&self.r, &self.z);
        let mut it = 0;
        while it < self.max_iterations && dot(&self.r, &self.r) > tol2 {
            let mut ap = std::mem::take(&mut self.ap);
            self.apply(sys, h, &self.p, &mut ap);
            self.ap = ap;
            let pap = dot(&self.p, &self.ap);
            if pap.abs() <= 1e-30 {
                break;
            }
            let alpha = rz / pap;
            for k in 0..n {
                self.dv[k] += alpha * self.p[k];
                self.r[k] -= alpha * self.ap[k];
                self.z[k] = self.r[k].component_div(&self.diag[k]);
            }
            filter(sys, &mut self.z);
            let rz_new = dot(&self.r, &self.z);
            let beta = rz_new / rz.max(1e-30);
            rz = rz_new;
            for k in 0..n {
                self.p[k] = self.z[k] + beta * self.p[k];
            }
            it += 1;
        }
        self.last_iterations = it;
        for k in 0..n {
            state.v[k] += self.dv[k];
            state.x[k] += h * state.v[k];
        }
    }
}
