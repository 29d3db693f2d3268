use nalgebra::Matrix3;

use crate::{ClothModel, Contact, Vec3};

/// Everything the force model needs for one substep: the model, the environment and
/// the contacts found after the previous substep.
#[derive(Clone, Copy, Debug)]
pub struct System<'a> {
    /// Particles and springs.
    pub model: &'a ClothModel,
    /// Gravity (m/s²).
    pub gravity: Vec3,
    /// Air velocity (m/s).
    pub wind: Vec3,
    /// Coulomb friction coefficient.
    pub friction: f32,
    /// Contacts from the collision stage.
    pub contacts: &'a [Contact],
}

impl System<'_> {
    /// Net forces (N) on every particle at positions `x`, velocities `v`.
    ///
    /// `dt` is the step the forces will be integrated over; friction uses it so that it
    /// can stop a sliding particle but never push it backwards (a static-friction cap).
    pub fn forces(&self, x: &[Vec3], v: &[Vec3], dt: f32, f: &mut [Vec3]) {
        let m = self.model;
        let mass = m.mass();
        let drag = m.material().air_drag_kg_per_m2_s;
        for (k, fk) in f.iter_mut().enumerate() {
            *fk = mass[k] * self.gravity - drag * m.particle_area()[k] * (v[k] - self.wind);
        }
        for s in &m.springs {
            let (i, j) = (s.i as usize, s.j as usize);
            let d = x[j] - x[i];
            let l2 = d.norm_squared();
            if l2 <= 1e-24 {
                continue;
            }
            // One square root and one reciprocal; no vector divides.
            let inv_l = 1.0 / l2.sqrt();
            let stretch = l2 * inv_l - s.rest_length_m;
            let (k, c) = if stretch > 0.0 { (s.k_stretch, s.c_stretch) } else { (s.k_compress, s.c_compress) };
            // Eq. 1 plus damping along the spring: (k·stretch + c·(dv·d̂)) d̂.
            let mag = k * stretch + c * (v[j] - v[i]).dot(&d) * inv_l;
            let fs = (mag * inv_l) * d;
            f[i] += fs;
            f[j] -= fs;
        }
        if self.friction > 0.0 {
            for c in self.contacts {
                let p = c.particle as usize;
                if m.inv_mass()[p] == 0.0 {
                    continue;
                }
                // Normal force: how hard the rest of the forces press into the surface.
                let press = -f[p].dot(&c.normal);
                if press <= 0.0 {
                    continue;
                }
                let rel = v[p] - c.surface_velocity;
                let vt = rel - rel.dot(&c.normal) * c.normal;
                let speed = vt.norm();
                if speed <= 1e-9 {
                    continue;
                }
                let stop = mass[p] * speed / dt.max(1e-9);
                f[p] -= (self.friction * press).min(stop) * (vt / speed);
            }
        }
    }

    /// Accelerations (m/s²): forces times inverse mass (zero for kinematic particles).
    pub fn accelerations(&self, x: &[Vec3], v: &[Vec3], dt: f32, a: &mut [Vec3]) {
        self.forces(x, v, dt, a);
        for (ak, &im) in a.iter_mut().zip(self.model.inv_mass()) {
            *ak *= im;
        }
    }

    /// Per spring, the 3×3 block `h·∂f_i/∂v_j + h²·∂f_i/∂x_j` of the implicit system
    /// (Baraff & Witkin 1998), evaluated at `x`.
    ///
    /// The geometric part of the stiffness, `k (1 − L/l)(I − d̂d̂ᵀ)`, is dropped when the
    /// spring is compressed (it would make the matrix indefinite), the usual fix.
    pub fn spring_blocks(&self, x: &[Vec3], h: f32, blocks: &mut [Matrix3<f32>]) {
        for (s, b) in self.model.springs.iter().zip(blocks.iter_mut()) {
            let d = x[s.j as usize] - x[s.i as usize];
            let l = d.norm();
            if l <= 1e-12 {
                *b = Matrix3::zeros();
                continue;
            }
            let dir = d / l;
            let ddt = dir * dir.transpose();
            let stretch = l - s.rest_length_m;
            let (k, c) = if stretch > 0.0 { (s.k_stretch, s.c_stretch) } else { (s.k_compress, s.c_compress) };
            let geometric = (1.0 - s.rest_length_m / l).max(0.0);
            let kx = k * (ddt + geometric * (Matrix3::identity() - ddt));
            *b = h * c * ddt + h * h * kx;
        }
    }
}
