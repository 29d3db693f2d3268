use super::{Integrator, IntegratorKind, fit};
use crate::{State, System, Vec3};

/// Classic 4th-order Runge–Kutta on `(x, v)`, with running sums so only five scratch
/// arrays are needed.
#[derive(Debug, Default)]
pub struct Rk4 {
    xt: Vec<Vec3>,
    vt: Vec<Vec3>,
    a: Vec<Vec3>,
    sum_v: Vec<Vec3>,
    sum_a: Vec<Vec3>,
}

impl Rk4 {
    /// Scratch for `n` particles.
    pub fn new(n: usize) -> Self {
        let z = vec![Vec3::zeros(); n];
        Rk4 { xt: z.clone(), vt: z.clone(), a: z.clone(), sum_v: z.clone(), sum_a: z }
    }
}

impl Integrator for Rk4 {
    fn kind(&self) -> IntegratorKind {
        IntegratorKind::Rk4
    }

    fn step(&mut self, sys: &System<'_>, state: &mut State, h: f32) {
        let n = state.x.len();
        for b in [&mut self.xt, &mut self.vt, &mut self.a, &mut self.sum_v, &mut self.sum_a] {
            fit(b, n);
        }
        let (x, v) = (&mut state.x, &mut state.v);
        // Stage 1 at (x, v).
        sys.accelerations(x, v, h, &mut self.a);
        for k in 0..n {
            self.sum_v[k] = v[k];
            self.sum_a[k] = self.a[k];
            self.xt[k] = x[k] + 0.5 * h * v[k];
            self.vt[k] = v[k] + 0.5 * h * self.a[k];
        }
        // Stages 2 and 3 at the midpoint, each from the previous stage's slope.
        for scale in [0.5, 1.0] {
            sys.accelerations(&self.xt, &self.vt, h, &mut self.a);
            for k in 0..n {
                let vt = self.vt[k];
                self.sum_v[k] += 2.0 * vt;
                self.sum_a[k] += 2.0 * self.a[k];
                self.xt[k] = x[k] + scale * h * vt;
                self.vt[k] = v[k] + scale * h * self.a[k];
            }
        }
        // Stage 4 at the end point.
        sys.accelerations(&self.xt, &self.vt, h, &mut self.a);
        for k in 0..n {
            self.sum_v[k] += self.vt[k];
            self.sum_a[k] += self.a[k];
            x[k] += (h / 6.0) * self.sum_v[k];
            v[k] += (h / 6.0) * self.sum_a[k];
        }
    }
}
