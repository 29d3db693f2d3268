//! The force model and integrators on small analytic cases.

use approx::assert_relative_eq;
use nuno_coarse::obstacle::{Plane, Sphere};
use nuno_coarse::{
    Cloth, ClothModel, Contact, IntegratorKind, Material, NoHook, SimParams, SpringKind, State, StepHook, Substeps,
    System, Vec3,
};
use nuno_mesh::{Face, PolyMesh, Topology, shapes};

fn model_of(mesh: &PolyMesh, material: &Material) -> ClothModel {
    ClothModel::from_mesh(mesh, &Topology::new(mesh).expect("manifold"), material).expect("valid")
}

#[test]
fn spring_counts_and_mass_on_a_grid() {
    let g = shapes::grid(4, 3, 0.4, 0.3, 0.0);
    let m = model_of(&g, &Material::default());
    let count = |k| m.springs.iter().filter(|s| s.kind == k).count();
    assert_eq!(count(SpringKind::Structural), 4 * 4 + 5 * 3, "one per edge");
    assert_eq!(count(SpringKind::Shear), 2 * 12, "two per quad");
    // Skip-one springs along grid lines: (nx-1)(nz+1) along X plus (nx+1)(nz-1) along Z.
    assert_eq!(count(SpringKind::Bend), 3 * 4 + 5 * 2);
    let total: f32 = m.mass().iter().sum();
    assert_relative_eq!(total, 0.4 * 0.3 * 0.15, max_relative = 1e-5);
    // A regular grid of squares: every interior structural spring has k = E.
    let interior =
        m.springs.iter().find(|s| s.kind == SpringKind::Structural && s.area_m2 > 0.0099).expect("an interior spring");
    assert_relative_eq!(interior.k_stretch, Material::default().stretch_n_per_m, max_relative = 1e-4);
}

#[test]
fn two_stiffnesses_stretch_stiff_compress_soft() {
    // One square quad; pull or push the right edge by 10% and compare forces (M2).
    let quad = PolyMesh::new(
        vec![Vec3::new(0., 0., 0.), Vec3::new(0., 0., 1.), Vec3::new(1., 0., 1.), Vec3::new(1., 0., 0.)],
        vec![Face::Quad([0, 1, 2, 3])],
    );
    let material = Material {
        damping_ratio: 0.0,
        air_drag_kg_per_m2_s: 0.0,
        shear_n_per_m: 0.0,
        bend_n_per_m: 0.0,
        ..Default::default()
    };
    let m = model_of(&quad, &material);
    let sys = System { model: &m, gravity: Vec3::zeros(), wind: Vec3::zeros(), friction: 0.0, contacts: &[] };
    let v = vec![Vec3::zeros(); 4];
    let mut f = vec![Vec3::zeros(); 4];
    let force_x_at = |dx: f32, f: &mut Vec<Vec3>| {
        let mut x = quad.positions.clone();
        x[2].x += dx;
        x[3].x += dx;
        sys.forces(&x, &v, 1e-3, f);
        f[3].x
    };
    let stretched = force_x_at(0.1, &mut f);
    let compressed = force_x_at(-0.1, &mut f);
    assert!(stretched < 0.0 && compressed > 0.0, "both restore");
    let ratio = stretched.abs() / compressed.abs();
    let want = material.stretch_n_per_m / material.compress_n_per_m;
    assert!((ratio / want - 1.0).abs() < 0.05, "ratio {ratio} vs {want}");
}

/// Undamped, smooth spring system: RK4's energy error is small and falls with the
/// step at high order (RK4 is not symplectic: it loses energy as (ω·dt)⁶ per step, so
/// the drift over a fixed time falls ~32× per halving). (With the default two
/// stiffnesses the force has a kink at the rest length, where any integrator loses its
/// order; this test is about the integrator.)
#[test]
fn rk4_energy_error_is_small_and_high_order() {
    let g = shapes::grid(6, 6, 0.6, 0.6, 1.0);
    let material = Material {
        damping_ratio: 0.0,
        air_drag_kg_per_m2_s: 0.0,
        compress_n_per_m: Material::default().stretch_n_per_m,
        ..Default::default()
    };
    let drift = |safety: f32| {
        let m = model_of(&g, &material);
        let mut state = State::at_rest(g.positions.clone());
        // Kick: a wave of velocities in the plane and out of it.
        for (k, v) in state.v.iter_mut().enumerate() {
            *v = Vec3::new((k as f32 * 0.7).sin(), (k as f32 * 1.3).cos(), 0.0) * 0.3;
        }
        let params = SimParams {
            gravity_m_per_s2: Vec3::zeros(),
            strain_limit: None,
            substeps: Substeps::Auto { safety },
            ..Default::default()
        };
        let e0 = f64::from(m.energy(&state, Vec3::zeros()).total_j());
        let mut cloth = Cloth::new(m, state, params).expect("valid");
        for _ in 0..30 {
            cloth.step(1.0 / 60.0, &mut NoHook).expect("stable");
        }
        let e1 = f64::from(cloth.model().energy(cloth.state(), Vec3::zeros()).total_j());
        (e1 / e0 - 1.0).abs()
    };
    let coarse = drift(0.4);
    let fine = drift(0.2);
    assert!(coarse < 0.05, "drift {coarse} at 0.4 of the stable step");
    assert!(fine < coarse / 8.0, "halving the step cut the drift only from {coarse} to {fine}");
}

#[test]
fn implicit_is_stable_at_a_full_frame_and_dissipates() {
    let g = shapes::grid(6, 6, 0.6, 0.6, 1.0);
    let material =
        Material { damping_ratio: 0.0, air_drag_kg_per_m2_s: 0.0, stretch_n_per_m: 5000.0, ..Default::default() };
    let m = model_of(&g, &material);
    let mut state = State::at_rest(g.positions.clone());
    for (k, v) in state.v.iter_mut().enumerate() {
        *v = Vec3::new((k as f32 * 0.7).sin(), (k as f32 * 1.3).cos(), 0.0) * 0.3;
    }
    let e0 = m.energy(&state, Vec3::zeros()).total_j();
    let dt_rk4 = nuno_coarse::stable_dt(IntegratorKind::Rk4, m.max_angular_frequency(), 0.0);
    let params = SimParams {
        gravity_m_per_s2: Vec3::zeros(),
        strain_limit: None,
        integrator: IntegratorKind::ImplicitEuler,
        substeps: Substeps::Fixed(1),
        ..Default::default()
    };
    assert!(1.0 / 60.0 > 10.0 * dt_rk4, "the frame is far beyond RK4's step");
    let mut cloth = Cloth::new(m, state, params).expect("valid");
    for _ in 0..30 {
        cloth.step(1.0 / 60.0, &mut NoHook).expect("implicit never blows up here");
    }
    let e1 = cloth.model().energy(cloth.state(), Vec3::zeros()).total_j();
    assert!(e1 < e0, "implicit Euler dissipates: {e0} -> {e1}");
    assert!(e1.is_finite() && e1 >= 0.0);
}

#[test]
fn kinematic_particles_follow_their_velocity() {
    let g = shapes::grid(3, 3, 0.3, 0.3, 1.0);
    for integrator in IntegratorKind::ALL {
        let mut m = model_of(&g, &Material::default());
        m.set_kinematic(0, true).expect("exists");
        let mut state = State::at_rest(g.positions.clone());
        state.v[0] = Vec3::new(0.5, 0.0, 0.0);
        let start = state.x[0];
        let mut cloth = Cloth::new(m, state, SimParams { integrator, ..Default::default() }).expect("valid");
        cloth.step(0.1, &mut NoHook).expect("stable");
        assert_relative_eq!(cloth.state().x[0], start + Vec3::new(0.05, 0.0, 0.0), epsilon = 1e-5);
        assert!(cloth.state().x[5].y < 1.0, "{}: free particles fall", integrator.name());
    }
    let mut m = model_of(&g, &Material::default());
    assert!(m.set_kinematic(99, true).is_err(), "naming a particle that does not exist is an error");
}

/// A sheet sliding on a floor decelerates by friction: μ = 0.4 stops a 1 m/s slide in
/// about v / (μ g) = 0.25 s; without friction it keeps going.
#[test]
fn friction_stops_a_sliding_sheet() {
    struct Floor(Plane);
    impl StepHook for Floor {
        fn after_substep(&mut self, _t: f64, s: &mut State, c: &mut Vec<Contact>) {
            self.0.collide(&mut s.x, &mut s.v, c);
        }
    }
    let g = shapes::grid(4, 4, 0.4, 0.4, 0.0);
    let run = |friction: f32| {
        let m = model_of(&g, &Material { air_drag_kg_per_m2_s: 0.0, ..Default::default() });
        let mut state = State::at_rest(g.positions.clone());
        for v in &mut state.v {
            *v = Vec3::new(1.0, 0.0, 0.0);
        }
        let mut cloth = Cloth::new(m, state, SimParams { friction, ..Default::default() }).expect("valid");
        let mut floor = Floor(Plane { normal: Vec3::y(), offset_m: 0.0 });
        for _ in 0..30 {
            cloth.step(1.0 / 60.0, &mut floor).expect("stable");
        }
        cloth.state().v.iter().map(|v| v.x).sum::<f32>() / 25.0
    };
    let slid = run(0.0);
    let stopped = run(0.4);
    assert!(slid > 0.95, "no friction: still sliding at {slid} m/s");
    assert!(stopped.abs() < 0.05, "friction 0.4 stops it within 0.5 s: {stopped} m/s");
}

#[test]
fn air_drag_gives_a_terminal_velocity() {
    // Drag force c·A·v balances m·g at v = ρ g / c for area density ρ.
    let g = shapes::grid(2, 2, 0.2, 0.2, 10.0);
    let material = Material { air_drag_kg_per_m2_s: 1.5, ..Default::default() };
    let m = model_of(&g, &material);
    let mut cloth = Cloth::new(m, State::at_rest(g.positions.clone()), SimParams::default()).expect("valid");
    for _ in 0..120 {
        cloth.step(1.0 / 60.0, &mut NoHook).expect("stable");
    }
    let want = material.area_density_kg_per_m2 * 9.81 / material.air_drag_kg_per_m2_s;
    assert_relative_eq!(-cloth.state().v[4].y, want, max_relative = 0.01);
}

#[test]
fn strain_limit_caps_stretch_of_a_hanging_sheet() {
    let g = shapes::grid(8, 8, 0.8, 0.8, 1.0);
    let soft = Material { stretch_n_per_m: 20.0, ..Default::default() };
    for (limit, expect_capped) in [(Some(nuno_coarse::StrainLimit::default()), true), (None, false)] {
        let mut m = model_of(&g, &soft);
        for i in 0..9 {
            m.set_kinematic(i, true).expect("exists");
        }
        let mut cloth =
            Cloth::new(m, State::at_rest(g.positions.clone()), SimParams { strain_limit: limit, ..Default::default() })
                .expect("valid");
        let mut max = 0.0f32;
        for _ in 0..120 {
            max = max.max(cloth.step(1.0 / 60.0, &mut NoHook).expect("stable").max_strain);
        }
        if expect_capped {
            assert!(max <= 0.10, "capped strain {max}");
            assert!(cloth.stats().strain_corrections > 0);
        } else {
            assert!(max > 0.10, "a 20 N/m sheet stretches beyond 10% unlimited: {max}");
        }
    }
}

#[test]
fn bad_parameters_are_named() {
    let g = shapes::grid(2, 2, 0.2, 0.2, 0.0);
    let topo = Topology::new(&g).expect("manifold");
    let e = ClothModel::from_mesh(&g, &topo, &Material { stretch_n_per_m: -1.0, ..Default::default() })
        .expect_err("negative");
    assert!(e.to_string().contains("stretch_n_per_m"), "{e}");
    let e =
        ClothModel::from_mesh(&g, &topo, &Material { compress_n_per_m: 1e9, ..Default::default() }).expect_err("M2");
    assert!(e.to_string().contains("compress_n_per_m"), "{e}");
    let e = ClothModel::from_mesh(&g, &topo, &Material { area_density_kg_per_m2: 1e30, ..Default::default() })
        .expect_err("unit mistake");
    assert!(e.to_string().contains("area_density_kg_per_m2"), "{e}");
    // A vertex of no face has no mass: named as the vertex it is (it was reported as a
    // degenerate "face" of the vertex's index).
    let mut stray = g.clone();
    stray.positions.push(Vec3::new(0.0, 0.0, 1.0));
    let e = ClothModel::from_mesh(&stray, &Topology::new(&stray).expect("manifold"), &Material::default())
        .expect_err("stray vertex");
    assert!(e.to_string().contains(&format!("vertex {} belongs to no face", g.n_vertices())), "{e}");
    let m = model_of(&g, &Material::default());
    let params = SimParams { substeps: Substeps::Auto { safety: 3.0 }, ..Default::default() };
    let e = Cloth::new(m.clone(), State::at_rest(g.positions.clone()), params).expect_err("safety > 1");
    assert!(e.to_string().contains("safety"), "{e}");
    let mut bad = State::at_rest(g.positions.clone());
    bad.x[3].x = f32::NAN;
    let e = Cloth::new(m.clone(), bad, SimParams::default()).expect_err("NaN state");
    assert!(e.to_string().contains("state.x"), "{e}");
    let mut cloth = Cloth::new(m, State::at_rest(g.positions.clone()), SimParams::default()).expect("valid");
    assert!(cloth.step(f32::NAN, &mut NoHook).is_err());
    assert!(cloth.step(-1.0, &mut NoHook).is_err());
}

/// Cloth lying on a surface that drags it 5% apart (a body pushing particles away
/// from each other) in every collision pass: every particle touches, so the strain
/// limiter's pass after the collision may not push anything into the surface. Both ends
/// of every spring are held; they slide along it and the stretch is taken out (holding
/// them left 13.4%).
#[test]
fn strain_limit_slides_cloth_held_on_a_surface() {
    struct Spreading;
    impl StepHook for Spreading {
        fn after_substep(&mut self, _t: f64, s: &mut State, c: &mut Vec<Contact>) {
            for (i, x) in s.x.iter_mut().enumerate() {
                *x = Vec3::new(1.05 * x.x, 0.0, x.z);
                c.push(Contact { particle: i as u32, normal: Vec3::y(), surface_velocity: Vec3::zeros() });
            }
        }
    }
    let g = shapes::grid(6, 6, 0.5, 0.5, 0.0);
    let m = model_of(&g, &Material::default());
    let mut cloth = Cloth::new(m, State::at_rest(g.positions.clone()), SimParams::default()).expect("valid");
    let report = cloth.step(1.0 / 60.0, &mut Spreading).expect("stable");
    assert!(report.max_strain <= 0.10, "held cloth slides back within the limit: {}", report.max_strain);
    assert!(cloth.state().x.iter().all(|p| p.y == 0.0), "nothing moved off the surface");
}

/// Two 0.2 m panels side by side, 1 cm apart, the left one pinned along its far edge;
/// `tie` joins them along the gap or not.
fn two_panels(tie: bool) -> (Cloth, usize) {
    let (n, size) = (4u32, 0.2f32);
    let panel = |dx: f32| {
        let mut m = shapes::grid(n, n, size, size, 0.0);
        m.positions.iter_mut().for_each(|p| p.x += dx);
        m
    };
    let (left, right) = (panel(-0.105), panel(0.105));
    let per = left.positions.len() as u32;
    let mesh = PolyMesh::joined(&[left, right]);
    let mut m = model_of(&mesh, &Material::default());
    let idx = |i: u32, k: u32| k * (n + 1) + i;
    if tie {
        let pairs: Vec<[u32; 2]> = (0..=n).map(|k| [idx(n, k), per + idx(0, k)]).collect();
        let structural = m.n_structural();
        assert_eq!(m.tie(&mesh.positions, &pairs).expect("valid"), 5);
        assert_eq!(m.n_structural(), structural + 5, "ties are structural springs");
        assert_eq!(m.tie(&mesh.positions, &pairs).expect("valid"), 0, "tying twice adds nothing");
    }
    for k in 0..=n {
        m.set_kinematic(idx(0, k) as usize, true).expect("exists");
    }
    let state = State::at_rest(mesh.positions.clone());
    let right_far = (per + idx(n, n / 2)) as usize;
    (Cloth::new(m, state, SimParams::default()).expect("valid"), right_far)
}

#[test]
fn tied_panels_hang_together() {
    for tie in [false, true] {
        let (mut cloth, far) = two_panels(tie);
        for _ in 0..60 {
            cloth.step(1.0 / 60.0, &mut NoHook).expect("stable");
        }
        let y = cloth.state().x[far].y;
        let strain = cloth.model().strain_stats(&cloth.state().x).0;
        if tie {
            // Hanging from the left panel: the whole 0.41 m width below the pin line at
            // most, every spring (the ties too) within the 10% bound.
            assert!(y > -0.41 * 1.1, "tied: the right panel hangs ({y} m)");
            assert!(strain < 0.10, "tied: strain {strain}");
        } else {
            assert!(y < -2.0, "untied: the right panel falls away (4.9 m in 1 s without drag; {y} m)");
        }
    }
}

#[test]
fn bad_ties_are_errors_naming_the_particles() {
    let g = shapes::grid(2, 2, 0.2, 0.2, 0.0);
    let mut m = model_of(&g, &Material::default());
    assert!(m.tie(&g.positions, &[[0, 99]]).is_err(), "no particle 99");
    let same = m.tie(&g.positions, &[[3, 3]]).expect_err("a particle tied to itself");
    assert!(same.to_string().contains("particles 3 and 3"), "{same}");
    let mut coincident = g.positions.clone();
    coincident[4] = coincident[0];
    assert!(m.tie(&coincident, &[[0, 4]]).is_err(), "coincident at rest");
    let mut nan = g.positions.clone();
    nan[4].x = f32::NAN;
    let e = m.tie(&nan, &[[0, 4]]).expect_err("a NaN rest position");
    assert!(e.to_string().contains("not finite"), "{e}");
    let short = m.tie(&g.positions[..3], &[[0, 4]]).expect_err("rest shape of the wrong size");
    assert!(short.to_string().contains("3 entries for 9 particles"), "{short}");
}

/// A sheet whose two pinned edges are pulled apart (kinematic particles at 1 m/s each
/// way): the strain limiter cannot hold it, the step succeeds, and the report counts
/// the overstretched springs; a hanging sheet reports none.
#[test]
fn a_sheet_torn_apart_is_reported_not_hidden() {
    let g = shapes::grid(4, 2, 0.4, 0.2, 1.0);
    let mut m = model_of(&g, &Material::default());
    let mut state = State::at_rest(g.positions.clone());
    for k in 0..=2u32 {
        for (i, vx) in [(0u32, -1.0f32), (4, 1.0)] {
            let p = (k * 5 + i) as usize;
            m.set_kinematic(p, true).expect("exists");
            state.v[p] = Vec3::new(vx, 0.0, 0.0);
        }
    }
    let mut cloth = Cloth::new(m, state, SimParams::default()).expect("valid");
    let mut last = None;
    for _ in 0..12 {
        last = Some(cloth.step(1.0 / 60.0, &mut NoHook).expect("a tear is not a blow-up"));
    }
    let report = last.expect("stepped");
    assert!(report.max_strain > nuno_coarse::OVERSTRETCHED, "pulled 0.4 m apart: {}", report.max_strain);
    assert!(report.overstretched > 0, "{report:?}");
    assert_eq!(report.overstretched, cloth.model().springs_over(&cloth.state().x, nuno_coarse::OVERSTRETCHED));
    // The same sheet pinned at one edge and left to hang reports nothing.
    let mut hanging = model_of(&g, &Material::default());
    for k in 0..=2u32 {
        hanging.set_kinematic((k * 5) as usize, true).expect("exists");
    }
    let mut cloth = Cloth::new(hanging, State::at_rest(g.positions.clone()), SimParams::default()).expect("valid");
    for _ in 0..30 {
        let r = cloth.step(1.0 / 60.0, &mut NoHook).expect("stable");
        assert_eq!(r.overstretched, 0, "{r:?}");
    }
}

/// A strip stretched 5% per collision pass, its left half touching a surface and its
/// right half another. Facing each other (normals +x on the left, −x on the right: a
/// crease the strip bridges), every correction lifts a held end off its surface, so
/// the limiter takes the stretch out. Back to back (−x and +x: the strip wrapped round
/// something between its halves), every correction would push the ends in, so none is
/// made and the strip stays as stretched as it was put. Either way nothing moves into
/// its surface.
#[test]
fn held_ends_lift_off_a_crease_but_never_go_in() {
    struct Pull {
        facing: bool,
        put: Vec<Vec3>,
    }
    impl StepHook for Pull {
        fn after_substep(&mut self, _t: f64, s: &mut State, c: &mut Vec<Contact>) {
            let mid = 0.0;
            for (i, x) in s.x.iter_mut().enumerate() {
                *x = Vec3::new(1.05 * x.x, 0.0, x.z);
                let left = x.x < mid;
                let outward = if left == self.facing { Vec3::x() } else { -Vec3::x() };
                c.push(Contact { particle: i as u32, normal: outward, surface_velocity: Vec3::zeros() });
            }
            self.put.clone_from(&s.x);
        }
    }
    let g = shapes::grid(6, 1, 0.6, 0.1, 0.0);
    for facing in [true, false] {
        let m = model_of(&g, &Material::default());
        let mut cloth = Cloth::new(m, State::at_rest(g.positions.clone()), SimParams::default()).expect("valid");
        let mut hook = Pull { facing, put: Vec::new() };
        let report = cloth.step(1.0 / 60.0, &mut hook).expect("stable");
        for (i, (now, put)) in cloth.state().x.iter().zip(&hook.put).enumerate() {
            // Into the surface: against the outward normal the hook reported.
            let outward = if (put.x < 0.0) == facing { 1.0 } else { -1.0 };
            assert!(outward * (now.x - put.x) >= -1e-6, "facing {facing}: particle {i} pushed in");
        }
        if facing {
            assert!(report.max_strain <= 0.10, "a bridged crease straightens: {}", report.max_strain);
        } else {
            assert!(report.max_strain > 0.10, "wrapped cloth is not pulled through: {}", report.max_strain);
        }
    }
}

/// Two balls side by side, 4 mm apart, rising at 1 m/s through a sheet pinned at its
/// corners. Collision lifts the cloth over them and stretches it; the strain limiter
/// then slides cloth held on one ball along its surface, which near the gap is into the
/// other, and that cloth ends the substep inside unless the hook collides what the
/// limiter moved (`StepHook::after_limit`, given exactly those particles and where
/// collision had left them). Cloth pinched between two body parts (the crotch, a hem
/// between hand and hip) is the case on real garments.
#[test]
fn what_the_limiter_moves_after_collision_is_collided_again() {
    const MARGIN: f32 = 0.005;
    const RADIUS: f32 = 0.08;
    struct Balls {
        again: bool,
        moved_seen: usize,
    }
    fn balls(t: f64) -> [Sphere; 2] {
        let y = -RADIUS - 0.01 + 1.0 * t as f32;
        [-1.0, 1.0].map(|side| Sphere {
            center: Vec3::new(side * (RADIUS + 0.002), y, 0.0),
            radius_m: RADIUS,
            velocity: Vec3::y(),
        })
    }
    fn collide(t: f64, s: &mut State, c: &mut Vec<Contact>) {
        // One contact per particle: the later ball's replaces the earlier's.
        for ball in balls(t) {
            ball.collide(&mut s.x, &mut s.v, MARGIN, c);
        }
        c.sort_by_key(|c| c.particle);
        c.reverse();
        c.dedup_by_key(|c| c.particle);
        c.reverse();
    }
    impl StepHook for Balls {
        fn after_substep(&mut self, t: f64, s: &mut State, c: &mut Vec<Contact>) {
            collide(t, s, c);
        }
        fn after_limit(&mut self, t: f64, s: &mut State, before: &[Vec3], moved: &[u32], c: &mut Vec<Contact>) {
            assert!(moved.windows(2).all(|w| w[0] < w[1]), "ascending, no repeats");
            for i in 0..s.x.len() {
                let listed = moved.binary_search(&(i as u32)).is_ok();
                assert_eq!(listed, s.x[i] != before[i], "particle {i}: moved exactly when listed");
            }
            self.moved_seen += moved.len();
            if self.again {
                c.clear();
                collide(t, s, c);
            }
        }
    }
    let run = |again: bool| {
        let mut g = shapes::grid(16, 16, 0.6, 0.6, 0.0);
        for p in &mut g.positions {
            *p -= Vec3::new(0.3, 0.0, 0.3);
        }
        let mut m = model_of(&g, &Material::default());
        for corner in [0, 16, 17 * 16, 17 * 17 - 1] {
            m.set_kinematic(corner, true).expect("exists");
        }
        let mut cloth = Cloth::new(m, State::at_rest(g.positions.clone()), SimParams::default()).expect("valid");
        let mut hook = Balls { again, moved_seen: 0 };
        let mut deepest = f32::INFINITY;
        for f in 0..30 {
            cloth.step(1.0 / 60.0, &mut hook).expect("stable");
            let t = f64::from(f + 1) / 60.0;
            for ball in balls(t) {
                let d = cloth.state().x.iter().map(|p| (p - ball.center).norm() - RADIUS);
                deepest = d.fold(deepest, f32::min);
            }
        }
        assert!(hook.moved_seen > 0, "the limiter moved cloth after collision");
        deepest
    };
    let (with, without) = (run(true), run(false));
    assert!(with >= -1e-5, "collided again: every step ends outside both balls ({with} m)");
    // Measured: 4.8 mm outside with, 6.6 mm inside without.
    assert!(without < 0.0, "without it the limiter leaves cloth inside a ball ({without} m)");
}
