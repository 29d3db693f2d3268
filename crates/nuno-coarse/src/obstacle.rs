//! Contacts reported by the caller, and two analytic obstacles (sphere, plane) for
//! generated scenes and tests.
//!
//! The cloth does not know what it touches: whoever resolves collisions (an analytic
//! obstacle here, the body-proximity cache in the `nuno` pipeline) projects particles
//! out and reports a [`Contact`] per touching particle, which the next substep turns
//! into friction.

use crate::Vec3;

/// A particle touching an obstacle, as the collision code found it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Index of the particle.
    pub particle: u32,
    /// Unit normal of the obstacle surface, pointing out of the obstacle.
    pub normal: Vec3,
    /// Velocity of the obstacle surface at the contact (m/s).
    pub surface_velocity: Vec3,
}

/// Projects a particle out of an obstacle along `normal` to `surface_point`, removes its
/// velocity into the obstacle (relative to the surface), and returns the contact.
///
/// Shared by every collider so that all of them treat velocity the same way: the normal
/// component of the relative velocity is clamped to ≥ 0 (an inelastic contact); the
/// tangential part is left to friction.
pub fn resolve_contact(
    particle: u32,
    x: &mut Vec3,
    v: &mut Vec3,
    surface_point: Vec3,
    normal: Vec3,
    surface_velocity: Vec3,
) -> Contact {
    *x = surface_point;
    let rel = *v - surface_velocity;
    let vn = rel.dot(&normal);
    if vn < 0.0 {
        *v -= vn * normal;
    }
    Contact { particle, normal, surface_velocity }
}

/// A static or moving sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre (m).
    pub center: Vec3,
    /// Radius (m).
    pub radius_m: f32,
    /// Velocity of the centre (m/s).
    pub velocity: Vec3,
}

impl Sphere {
    /// Pushes particles inside (or within `margin_m` of) the sphere onto its surface
    /// plus margin, appending a contact for each.
    pub fn collide(&self, x: &mut [Vec3], v: &mut [Vec3], margin_m: f32, contacts: &mut Vec<Contact>) {
        let r = self.radius_m + margin_m;
        for (i, (xi, vi)) in x.iter_mut().zip(v.iter_mut()).enumerate() {
            let d = *xi - self.center;
            let dist = d.norm();
            if dist < r {
                let n = if dist > 1e-9 { d / dist } else { Vec3::y() };
                contacts.push(resolve_contact(i as u32, xi, vi, self.center + n * r, n, self.velocity));
            }
        }
    }
}

/// A static plane `n · x = offset` (the floor by default).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Unit normal, pointing to the free side.
    pub normal: Vec3,
    /// Signed offset along the normal (m).
    pub offset_m: f32,
}

impl Plane {
    /// Pushes particles below the plane onto it, appending a contact for each.
    pub fn collide(&self, x: &mut [Vec3], v: &mut [Vec3], contacts: &mut Vec<Contact>) {
        for (i, (xi, vi)) in x.iter_mut().zip(v.iter_mut()).enumerate() {
            let depth = self.offset_m - self.normal.dot(xi);
            if depth > 0.0 {
                let p = *xi + depth * self.normal;
                contacts.push(resolve_contact(i as u32, xi, vi, p, self.normal, Vec3::zeros()));
            }
        }
    }
}
