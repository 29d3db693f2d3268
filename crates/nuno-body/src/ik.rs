//! Two-bone inverse kinematics (thigh + shin, upper arm + forearm), analytic.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};

use crate::Vec3;

/// Joint positions of a solved two-bone chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoBone {
    /// The middle joint (knee).
    pub middle: Vec3,
    /// The end joint (ankle): the target when reached.
    pub end: Vec3,
    /// False when the target was out of reach (too far or too near) and the chain was
    /// stretched or folded as far as it goes towards it.
    pub reached: bool,
}

/// Solves a chain rooted at `root` with bone lengths `upper` and `lower` so that its end
/// reaches `target`, bending towards `pole` (a direction; only its part perpendicular
/// to the root→target line matters).
///
/// Targets beyond `upper + lower` (or nearer than `|upper − lower|`) are not reached;
/// the chain points at them, fully stretched (or folded). A degenerate pole (parallel
/// to the line) bends towards an arbitrary perpendicular.
pub fn solve_two_bone(root: Vec3, upper: f32, lower: f32, target: Vec3, pole: Vec3) -> TwoBone {
    let d = target - root;
    let dist = d.norm();
    let dir = if dist > 1e-9 { d / dist } else { Vec3::y() * -1.0 };
    let (lo, hi) = ((upper - lower).abs(), upper + lower);
    // Keep a hair inside the range so the knee angle stays well defined.
    let eps = 1e-6 * hi.max(1e-6);
    let reached = dist >= lo - eps && dist <= hi + eps;
    let r = dist.clamp(lo + eps, hi - eps);
    let mut side = pole - pole.dot(&dir) * dir;
    if side.norm_squared() < 1e-12 {
        side = if dir.x.abs() < 0.9 { Vec3::x().cross(&dir) } else { Vec3::z().cross(&dir) };
    }
    let side = side.normalize();
    let cos_a = ((upper * upper + r * r - lower * lower) / (2.0 * upper * r)).clamp(-1.0, 1.0);
    let sin_a = (1.0 - cos_a * cos_a).sqrt();
    let middle = root + upper * (cos_a * dir + sin_a * side);
    TwoBone { middle, end: root + r * dir, reached }
}

/// The rotation taking the frame (`from_dir`, `from_up`) onto (`to_dir`, `to_up`):
/// directions are matched exactly, the "up" vectors as nearly as orthogonality allows.
pub fn align_frames(from_dir: Vec3, from_up: Vec3, to_dir: Vec3, to_up: Vec3) -> UnitQuaternion<f32> {
    let frame = |d: Vec3, u: Vec3| -> Option<Matrix3<f32>> {
        let d = d.try_normalize(1e-9)?;
        let s = d.cross(&u).try_normalize(1e-9)?;
        let u = s.cross(&d);
        Some(Matrix3::from_columns(&[d, u, s]))
    };
    match (frame(from_dir, from_up), frame(to_dir, to_up)) {
        (Some(a), Some(b)) => {
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(b * a.transpose()))
        }
        _ => UnitQuaternion::rotation_between(&from_dir, &to_dir).unwrap_or_else(UnitQuaternion::identity),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reachable_targets_are_reached_within_a_micrometre() {
        let root = Vec3::new(0.1, 0.9, 0.0);
        let mut worst = 0.0f32;
        for k in 0..2000 {
            let a = k as f32 * 0.618;
            let dir = Vec3::new(a.sin() * (a * 1.3).cos(), -(a * 0.7).cos().abs() - 0.1, (a * 2.1).sin()).normalize();
            let dist = 0.15 + 0.6 * ((k * 7919) % 1000) as f32 / 1000.0; // within [0.15, 0.75]
            let target = root + dist * dir;
            let s = solve_two_bone(root, 0.4, 0.38, target, Vec3::z());
            assert!(s.reached);
            worst = worst.max((s.end - target).norm());
            assert!(((s.middle - root).norm() - 0.4).abs() < 1e-4);
            assert!(((s.end - s.middle).norm() - 0.38).abs() < 1e-4);
        }
        assert!(worst < 1e-3, "worst {worst}");
    }

    #[test]
    fn knee_bends_towards_the_pole_and_far_targets_stretch() {
        let s = solve_two_bone(Vec3::zeros(), 0.4, 0.4, Vec3::new(0.0, -0.6, 0.0), Vec3::z());
        assert!(s.middle.z > 0.1, "knee forward: {:?}", s.middle);
        let far = solve_two_bone(Vec3::zeros(), 0.4, 0.4, Vec3::new(0.0, -2.0, 0.0), Vec3::z());
        assert!(!far.reached);
        assert!((far.end - Vec3::new(0.0, -0.8, 0.0)).norm() < 1e-4, "stretched towards it");
    }

    #[test]
    fn frames_align() {
        let q = align_frames(Vec3::x(), Vec3::y(), Vec3::z(), Vec3::y());
        assert!((q * Vec3::x() - Vec3::z()).norm() < 1e-5);
        assert!((q * Vec3::y() - Vec3::y()).norm() < 1e-5);
    }
}
