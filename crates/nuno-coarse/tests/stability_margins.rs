//! The safety margins the stability sweep (docs/stability.md) justifies.
//!
//! Measured there: RK4 and symplectic Euler stay stable at their documented fraction
//! of the estimated step (`IntegratorKind::safety`: 0.9 and 0.75) on both scenes at
//! every stiffness and size, and blow up beyond it. Here: stable at the documented
//! step, the detector trips at 2.5×, and recovery by halving brings such a run through.

use nuno_coarse::scenes::{self, SceneConfig, SceneKind};
use nuno_coarse::stability::{Outcome, Probe};
use nuno_coarse::{
    BlowUpLimits, CoarseError, Contact, IntegratorKind, Material, SimParams, State, StepHook, Substeps, Vec3,
};

fn probe(kind: SceneKind, e: f32, integrator: IntegratorKind) -> Probe {
    Probe {
        scene: SceneConfig::with_particles(kind, 121),
        material: Material { stretch_n_per_m: e, ..Default::default() },
        integrator,
        dt_s: 1e-3,
        duration_s: 1.0,
        strain_limit: None,
    }
}

#[test]
fn explicit_integrators_are_stable_at_the_documented_step_and_blow_up_beyond() {
    for kind in SceneKind::ALL {
        for e in [100.0, Material::default().stretch_n_per_m, 10_000.0] {
            let (reference, convergence) = probe(kind, e, IntegratorKind::Rk4).reference().expect("builds");
            assert!(convergence < 0.02, "reference converged to {convergence}");
            for integrator in [IntegratorKind::Rk4, IntegratorKind::SymplecticEuler] {
                let p = probe(kind, e, integrator);
                let dt = p.theoretical_dt();
                let ok = Probe { dt_s: integrator.safety() * dt, ..p }.run().expect("builds");
                assert_eq!(
                    ok.classify(&reference),
                    Outcome::Stable,
                    "{} {} E={e}: at the documented safety × the estimate ({:.2e} s)",
                    kind.name(),
                    integrator.name(),
                    dt
                );
                let bad = Probe { dt_s: 2.5 * dt, ..p }.run().expect("builds");
                assert_eq!(
                    bad.classify(&reference),
                    Outcome::BlewUp,
                    "{} {} E={e}: at 2.5×",
                    kind.name(),
                    integrator.name()
                );
            }
        }
    }
}

#[test]
fn implicit_euler_never_blows_up_but_over_damps_the_swing_at_frame_steps() {
    let p = probe(SceneKind::PinnedSwing, 10_000.0, IntegratorKind::ImplicitEuler);
    let (reference, _) = p.reference().expect("builds");
    let frame = Probe { dt_s: 1.0 / 60.0, ..p }.run().expect("builds");
    assert_eq!(frame.classify(&reference), Outcome::OverDamped);
    let fine = Probe { dt_s: 1.0 / 1000.0, ..p }.run().expect("builds");
    assert_eq!(fine.classify(&reference), Outcome::Stable);
}

/// Beyond the bound, with recovery on, a run finishes: the detector trips, the step is
/// halved, and the state stays finite and unstretched.
#[test]
fn recovery_brings_an_unstable_step_through() {
    let config = SceneConfig::with_particles(SceneKind::SphereDrape, 121);
    let material = Material { stretch_n_per_m: 3000.0, ..Default::default() };
    let built = scenes::build(&config, &material, &SimParams::default()).expect("builds");
    let dt = nuno_coarse::stable_dt(
        IntegratorKind::Rk4,
        built.cloth.model().max_angular_frequency(),
        material.damping_ratio,
    );
    let frame = 1.0 / 60.0;
    let n = (frame / (2.5 * dt)).floor().max(1.0) as u32;
    let params = SimParams { substeps: Substeps::Fixed(n), strain_limit: None, ..Default::default() };
    let mut scene = scenes::build(&config, &material, &params).expect("builds");
    for _ in 0..60 {
        scene.cloth.step(frame, &mut scene.hook).expect("recovered");
    }
    let stats = scene.cloth.stats();
    assert!(stats.blowups_detected > 0, "the detector tripped");
    assert!(stats.recoveries > 0 && scene.cloth.dt_scale() < 1.0, "{stats:?}");
    assert!(scene.cloth.state().x.iter().all(|p| p.iter().all(|c| c.is_finite())));
    let (max_strain, _) = scene.cloth.model().strain_stats(&scene.cloth.state().x);
    assert!(max_strain < 0.5, "no runaway strain after recovery: {max_strain}");

    // With too few halvings allowed, the same run is reported, not hidden.
    let params = SimParams { blowup: BlowUpLimits { max_halvings: 1, ..Default::default() }, ..params };
    let mut scene =
        scenes::build(&config, &material, &SimParams { substeps: Substeps::Fixed(1), ..params }).expect("builds");
    let err = (0..60).find_map(|_| scene.cloth.step(frame, &mut scene.hook).err()).expect("unrecoverable");
    assert!(matches!(err, CoarseError::Unrecoverable { .. }), "{err}");
    assert!(err.to_string().contains("halving the step 1 times"), "{err}");
    assert!(scene.cloth.state().x.iter().all(|p| p.iter().all(|c| c.is_finite())), "state at the step's start kept");

    // The caller's last resort: a fresh start. A bad state is refused and changes
    // nothing; a good one is taken, the clock moves on by the failed step, and the
    // substep is the planned one again.
    let (t_failed, scale) = (scene.cloth.time_s(), scene.cloth.dt_scale());
    assert!(scale < 1.0, "the failed step halved the substep: {scale}");
    let n = scene.cloth.model().n_particles();
    let mut bad = State::at_rest(vec![Vec3::zeros(); n]);
    bad.v[n - 1].y = f32::NAN;
    assert!(matches!(scene.cloth.restart(bad, frame), Err(CoarseError::BadParameter { name: "state.v", .. })));
    let short = State::at_rest(vec![Vec3::zeros(); n - 1]);
    assert!(matches!(scene.cloth.restart(short, frame), Err(CoarseError::NoSuchParticle { .. })));
    assert_eq!(scene.cloth.stats().restarts, 0);
    let rest = State::at_rest(scenes::build(&config, &material, &params).expect("builds").cloth.state().x.clone());
    scene.cloth.restart(rest.clone(), frame).expect("a finite state of the right size");
    assert_eq!(scene.cloth.state().x, rest.x);
    assert!((scene.cloth.time_s() - (t_failed + f64::from(frame))).abs() < 1e-9);
    assert_eq!((scene.cloth.dt_scale(), scene.cloth.stats().restarts), (1.0, 1));
    assert!(scene.cloth.contacts().is_empty());
}

/// A NaN written by a faulty collision hook is caught the same substep, undone, and the
/// retried substep runs clean: never a silent NaN.
#[test]
fn a_nan_from_a_hook_is_detected_and_undone() {
    struct Faulty {
        inner: scenes::SceneHook,
        armed: bool,
    }
    impl StepHook for Faulty {
        fn before_substep(&mut self, t: f64, h: f32, s: &mut State) {
            self.inner.before_substep(t, h, s);
        }
        fn after_substep(&mut self, t: f64, s: &mut State, c: &mut Vec<Contact>) {
            self.inner.after_substep(t, s, c);
            if self.armed && t > 0.1 {
                s.x[7].y = f32::NAN;
                self.armed = false;
            }
        }
    }
    let config = SceneConfig::with_particles(SceneKind::SphereDrape, 121);
    let mut scene = scenes::build(&config, &Material::default(), &SimParams::default()).expect("builds");
    let mut hook = Faulty { inner: scene.hook.clone(), armed: true };
    for _ in 0..30 {
        scene.cloth.step(1.0 / 60.0, &mut hook).expect("recovers");
    }
    assert!(!hook.armed, "the fault fired");
    assert_eq!(scene.cloth.stats().blowups_detected, 1);
    assert_eq!(scene.cloth.stats().recoveries, 1);
    assert!(scene.cloth.state().x.iter().all(|p| p.iter().all(|c| c.is_finite())));
}

/// The sweep's thinnest margins are on the largest sheet (3,025 particles): RK4 blew
/// up there at 1.0× the estimate, symplectic Euler at 0.8×. At their documented
/// safeties (0.9, 0.75) both run clean there.
#[test]
fn largest_sheet_is_stable_at_the_documented_step() {
    let scene = SceneConfig::with_particles(SceneKind::PinnedSwing, 3025);
    let base = Probe {
        scene,
        material: Material::default(),
        integrator: IntegratorKind::Rk4,
        dt_s: 1e-3,
        duration_s: 0.5,
        strain_limit: None,
    };
    for integrator in [IntegratorKind::Rk4, IntegratorKind::SymplecticEuler] {
        let p = Probe { integrator, ..base };
        let t = Probe { dt_s: integrator.safety() * p.theoretical_dt(), ..p }.run().expect("builds");
        assert!(t.blew_up_at_s.is_none(), "{} blew up at {:?}", integrator.name(), t.blew_up_at_s);
    }
}
