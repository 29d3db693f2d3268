//! The default scene's motion, **keyframed by us** (not captured): a four-second sway
//! on the body's own rig, so the demo needs no motion file.
//!
//! Hips turn ±35° about the vertical and bob 2 cm with a slight knee bend; the arms
//! lift from the A-pose and settle; the chest turns a little against the hips. Smooth
//! (sums of sines) and looping, so a skirt swings without the body jerking.

use std::f32::consts::TAU;

use nalgebra::{Unit, UnitQuaternion};
use nuno_body::motion::Clip;
use nuno_body::{Body, BodyError, Vec3};

/// Frames per second of the keyframed clip.
const FPS: f32 = 30.0;
/// Length of one loop (s).
const LOOP_S: f32 = 4.0;

/// The sway clip on `body`'s skeleton (which must have the CMU-named joints `Hips`,
/// `Spine1`, `LeftArm`, `RightArm`, `LeftUpLeg`, `RightUpLeg`, `LeftLeg`, `RightLeg`).
pub fn sway(body: &Body) -> Result<Clip, BodyError> {
    let sk = &body.skeleton;
    let find = |n: &str| sk.find(n).ok_or_else(|| BodyError::Retarget(format!("the sway needs joint {n:?}")));
    let hips = find("Hips")?;
    let chest = find("Spine1")?;
    let (larm, rarm) = (find("LeftArm")?, find("RightArm")?);
    let (lthigh, rthigh) = (find("LeftUpLeg")?, find("RightUpLeg")?);
    let (lknee, rknee) = (find("LeftLeg")?, find("RightLeg")?);
    let n = (FPS * LOOP_S) as usize + 1;
    let nj = sk.len();
    let mut rotations = Vec::with_capacity(n * nj);
    let mut translations = Vec::with_capacity(n * nj);
    // A rotation about a body-frame axis, expressed in joint j's rest frame.
    let about = |j: usize, axis: Vec3, deg: f32| {
        let local = sk.rest_global()[j].rotation.inverse() * axis;
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(local), deg.to_radians())
    };
    for f in 0..n {
        let t = f as f32 / FPS;
        let ph = TAU * t / LOOP_S;
        let turn = 35.0 * ph.sin();
        let bob = 0.5 - 0.5 * (2.0 * ph).cos();
        let lift = 15.0 * (0.5 - 0.5 * ph.cos());
        for j in 0..nj {
            let rest = sk.rest_local()[j];
            let mut r = rest.rotation;
            let mut tr = rest.translation.vector;
            if j == hips {
                r = rest.rotation * about(j, Vec3::y(), turn);
                tr.y -= 0.02 * bob;
            } else if j == chest {
                r = rest.rotation * about(j, Vec3::y(), -0.3 * turn);
            } else if j == larm {
                r = rest.rotation * about(j, Vec3::z(), lift);
            } else if j == rarm {
                r = rest.rotation * about(j, Vec3::z(), -lift);
            } else if j == lthigh || j == rthigh {
                r = rest.rotation * about(j, Vec3::x(), -8.0 * bob);
            } else if j == lknee || j == rknee {
                r = rest.rotation * about(j, Vec3::x(), 16.0 * bob);
            }
            rotations.push(r);
            translations.push(tr);
        }
    }
    Clip::new(sk.clone(), f64::from(1.0 / FPS), rotations, translations, "sway (keyframed by nuno)".into())
}
