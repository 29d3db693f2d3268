//! The canonical wrinkle scenes of `testdata/scenes/wrinkle_canonical.json`: a strip
//! compressed and stretched, a tube bent like an elbow, and the paper's eq. 11 failure.
//! They settle method.md's open sign convention (M9) and the pinning of coarse
//! vertices by measurement.

use nuno::coarse::{ClothModel, Material, System};
use nuno::mesh::{PolyMesh, Topology, Vec3, shapes};
use nuno::wrinkle::WrinkleParams;
use nuno::{FrameStats, GarmentSurface, SurfaceParams};
use nuno_testkit::testdata;
use serde_json::Value;

fn scenes() -> Value {
    let path = testdata("scenes/wrinkle_canonical.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("scene field {key} missing"))
}

/// The one check of these scenes: run the surface stage `frames` times over a fixed
/// coarse state and return the surface, asserting nothing is ever non-finite.
fn check(mesh: &PolyMesh, material: &Material, x: &[Vec3], frames: usize, wrinkle: WrinkleParams) -> GarmentSurface {
    let topo = Topology::new(mesh).expect("topology");
    let model = ClothModel::from_mesh(mesh, &topo, material).expect("model");
    let params = SurfaceParams { wrinkle, ..Default::default() };
    let mut s = GarmentSurface::new(mesh, params).expect("surface");
    let dt = num(&scenes(), "frame_s") as f32;
    let mut stats = FrameStats::default();
    for f in 0..frames {
        s.update(&model, x, None, dt, &mut stats).expect("update");
        assert!(
            s.positions().iter().chain(s.normals()).all(|p| p.iter().all(|c| c.is_finite())),
            "non-finite surface at frame {f}"
        );
    }
    s
}

fn strip() -> (PolyMesh, Value) {
    let sc = scenes();
    let st = sc["strip"].clone();
    let mesh = shapes::grid(
        num(&st, "quads_along") as u32,
        num(&st, "quads_across") as u32,
        num(&st, "length_m") as f32,
        num(&st, "width_m") as f32,
        0.0,
    );
    (mesh, st)
}

/// The strip, its scene entry, its compressed coarse state and its cloth model.
fn compressed_strip_model() -> (PolyMesh, Value, Vec<Vec3>, ClothModel) {
    let (mesh, st) = strip();
    let x = scaled(&mesh, num(&st, "compressed_scale") as f32);
    let topo = Topology::new(&mesh).expect("topology");
    let model = ClothModel::from_mesh(&mesh, &topo, &Material::default()).expect("model");
    (mesh, st, x, model)
}

/// Scale the strip along X about its centre.
fn scaled(mesh: &PolyMesh, s: f32) -> Vec<Vec3> {
    mesh.positions.iter().map(|p| Vec3::new(p.x * s, p.y, p.z)).collect()
}

/// Detail arc length along the strip's centre line (the coarse row at z = 0).
fn centre_arc(mesh: &PolyMesh, surface: &GarmentSurface, positions: &[Vec3]) -> f32 {
    let tess = surface.tessellation();
    let mut chain = Vec::new();
    let mut total = 0.0;
    for (e, &[a, b]) in tess.edges().iter().enumerate() {
        let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
        if pa.z.abs() < 1e-6 && pb.z.abs() < 1e-6 && !tess.is_diagonal(e) {
            tess.edge_chain(e, &mut chain);
            total +=
                chain.windows(2).map(|w| (positions[w[1] as usize] - positions[w[0] as usize]).norm()).sum::<f32>();
        }
    }
    total
}

#[test]
fn compressed_strip_wrinkles_in_the_middle_and_keeps_its_length() {
    let (mesh, st) = strip();
    let rest = num(&st, "length_m") as f32;
    let x = scaled(&mesh, num(&st, "compressed_scale") as f32);
    let s = check(&mesh, &Material::default(), &x, num(&st, "frames") as usize, WrinkleParams::default());
    let coarse_arc = centre_arc(&mesh, &s, &x_on_detail(&s));
    let detail_arc = centre_arc(&mesh, &s, s.positions());
    let w = s.wrinkles();
    let tess = s.tessellation();
    println!(
        "compressed strip: coarse centre line {coarse_arc:.4} m, detail {detail_arc:.4} m, rest {rest} m; max h {:.2} mm",
        1e3 * s.heights().iter().cloned().fold(0.0, f32::max)
    );
    // The sign convention: pushed everywhere in the middle half of the strip.
    for d in 0..tess.n_detail() {
        let p = s.pn().positions[d];
        if p.x.abs() < 0.25 * rest && p.z.abs() < 0.01 {
            assert!(w.vertical_forces()[d] > 0.0, "vf {} <= 0 at {p:?}", w.vertical_forces()[d]);
        }
    }
    assert!((coarse_arc - 0.8 * rest).abs() < 1e-3, "the coarse strip is 20% short");
    let tol = num(&st, "arc_length_tolerance") as f32;
    assert!((detail_arc - rest).abs() < tol * rest, "detail arc {detail_arc} vs rest {rest}");
    // Wrinkles rise between the coarse particles, which stay on the cloth.
    assert!(s.heights()[..tess.n_coarse()].iter().all(|&h| h == 0.0));
    let middle_max = (0..tess.n_detail())
        .filter(|&d| s.pn().positions[d].x.abs() < 0.1 * rest)
        .map(|d| s.heights()[d])
        .fold(0.0f32, f32::max);
    assert!(middle_max > 0.005, "wrinkles in the middle: max h {middle_max}");
    // A fold is never taller than half the cloth between the particles holding it.
    let cell = rest / num(&st, "quads_along") as f32;
    assert!(s.heights().iter().all(|&h| h < 0.5 * cell), "heights bounded by half a coarse edge");
}

/// The PN base points (no wrinkles), for the coarse arc.
fn x_on_detail(s: &GarmentSurface) -> Vec<Vec3> {
    s.pn().positions.clone()
}

#[test]
fn stretched_strip_stays_flat() {
    let (mesh, st) = strip();
    let x = scaled(&mesh, num(&st, "stretched_scale") as f32);
    let s = check(&mesh, &Material::default(), &x, 60, WrinkleParams::default());
    assert!(s.heights().iter().all(|&h| h == 0.0), "h must be 0 everywhere on a stretched strip");
    let vf = s.wrinkles().vertical_forces();
    assert!(vf.iter().all(|&f| f <= 0.0), "pulled everywhere: max vf {}", vf.iter().cloned().fold(f32::MIN, f32::max));
}

#[test]
fn net_particle_forces_cannot_carry_uniform_compression() {
    // Why the compression tensor and not each particle's net elastic force: under
    // uniform compression, interior particles are in equilibrium.
    let (_, st, x, model) = compressed_strip_model();
    let sys = System { model: &model, gravity: Vec3::zeros(), wind: Vec3::zeros(), friction: 0.0, contacts: &[] };
    let v = vec![Vec3::zeros(); x.len()];
    let mut f = vec![Vec3::zeros(); x.len()];
    sys.forces(&x, &v, 1e-3, &mut f);
    let mut stress = Vec::new();
    model.compression_tensors(&x, 1.0, &mut stress);
    // Two particles in from each end: the bending springs (which skip a particle) are
    // then balanced too.
    let spacing = num(&st, "length_m") as f32 * 0.8 / num(&st, "quads_along") as f32;
    let half = num(&st, "length_m") as f32 * 0.8 / 2.0;
    for (i, p) in x.iter().enumerate() {
        if p.x.abs() < half - 1.5 * spacing && p.z.abs() < 1e-6 {
            let push = stress[i][0];
            assert!(push > 0.0, "the tensor sees the push along X");
            assert!(f[i].norm() < 1e-3 * push, "interior particle {i}: net force {} vs push {push}", f[i].norm());
        }
    }
}

#[test]
fn unpinned_coarse_vertices_leave_the_particles() {
    // Both variants recover the strip's length, but unpinned the surface lifts off the
    // simulated particles, which carry the body contact (M7: the surface passes
    // through the coarse vertices "so their contact with the body is preserved").
    let (mesh, st) = strip();
    let rest = num(&st, "length_m") as f32;
    let x = scaled(&mesh, num(&st, "compressed_scale") as f32);
    let frames = num(&st, "frames") as usize;
    let pinned = check(&mesh, &Material::default(), &x, frames, WrinkleParams::default());
    let free =
        check(&mesh, &Material::default(), &x, frames, WrinkleParams { pin_coarse: false, ..Default::default() });
    let (a, b) = (centre_arc(&mesh, &pinned, pinned.positions()), centre_arc(&mesh, &free, free.positions()));
    let n = mesh.n_vertices();
    let lift = |s: &GarmentSurface| s.heights()[..n].iter().cloned().fold(0.0f32, f32::max);
    println!(
        "pinned: arc {a:.4} m, particles lifted {:.1} mm; unpinned: arc {b:.4} m, particles lifted {:.1} mm (rest {rest})",
        1e3 * lift(&pinned),
        1e3 * lift(&free)
    );
    let tol = num(&st, "arc_length_tolerance") as f32 * rest;
    assert!((rest - a).abs() < tol, "pinned {a} must reach rest {rest}");
    assert_eq!(lift(&pinned), 0.0);
    assert!(lift(&free) > 0.005, "unpinned, the surface leaves the particles");
}

#[test]
fn elbow_wrinkles_on_the_inner_side_only() {
    let sc = scenes();
    let el = &sc["elbow"];
    let (r, len) = (num(el, "radius_m") as f32, num(el, "length_m") as f32);
    let mesh = shapes::tube(num(el, "quads_around") as u32, num(el, "quads_along") as u32, r, len);
    // Bend the tube (axis along +X) in the X-Y plane about a centre at y = +R: the
    // side towards +Y (inner) shortens, the side towards -Y (outer) lengthens.
    let angle = (num(el, "bend_deg") as f32).to_radians();
    let big_r = len / angle;
    let x: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|p| {
            let rr = big_r - p.y;
            let phi = p.x / big_r;
            Vec3::new(rr * phi.sin(), big_r - rr * phi.cos(), p.z)
        })
        .collect();
    let s = check(&mesh, &Material::default(), &x, num(el, "frames") as usize, WrinkleParams::default());
    let tess = s.tessellation();
    // Which side a detail vertex is on: its rest position's y (the tube is centred on y = 0).
    let rest_surface = GarmentSurface::new(&mesh, SurfaceParams::default()).expect("rest");
    let side_y = &rest_surface.pn().positions;
    let (mut inner_raised, mut inner, mut outer_max, mut inner_max) = (0usize, 0usize, 0.0f32, 0.0f32);
    for d in 0..tess.n_detail() {
        let h = s.heights()[d];
        if side_y[d].y > 0.3 * r {
            inner += 1;
            inner_max = inner_max.max(h);
            if h > 5e-4 {
                inner_raised += 1;
            }
        } else if side_y[d].y < -0.5 * r {
            outer_max = outer_max.max(h);
        }
    }
    println!("elbow: {inner_raised} of {inner} inner vertices raised (max h {inner_max}); outer max h {outer_max}");
    // An outer-side vertex with an edge whose cloth is not stretched reads that edge's
    // (near zero) deficit alone (`WrinkleParams::deficit_from_compressed`): a fraction
    // of a millimetre against the inner side's centimetre.
    assert!(
        outer_max < 3e-4 && outer_max < 0.05 * inner_max,
        "no wrinkles on the stretched outer side: {outer_max} m (inner {inner_max} m)"
    );
    assert!(inner_raised * 2 > inner, "most of the inner side wrinkles: {inner_raised}/{inner}");
}

#[test]
fn equation_12_keeps_small_forces_bounded() {
    let sc = scenes();
    let (mesh, st) = strip();
    let weak = &sc["weak_strip"];
    let material = Material {
        compress_n_per_m: num(weak, "compress_n_per_m") as f32,
        shear_n_per_m: num(weak, "shear_n_per_m") as f32,
        ..Default::default()
    };
    let x = scaled(&mesh, num(&st, "compressed_scale") as f32);
    let frames = num(weak, "frames") as usize;
    let mut worst = [0.0f32; 2];
    for (k, limit) in [false, true].into_iter().enumerate() {
        let params = WrinkleParams { limit_by_force: limit, ..Default::default() };
        let topo = Topology::new(&mesh).expect("topology");
        let model = ClothModel::from_mesh(&mesh, &topo, &material).expect("model");
        let mut s = GarmentSurface::new(&mesh, SurfaceParams { wrinkle: params, ..Default::default() }).expect("s");
        let mut stats = FrameStats::default();
        for _ in 0..frames {
            let r = s.update(&model, &x, None, 1.0 / 60.0, &mut stats).expect("update");
            worst[k] = worst[k].max(r.wrinkle.max_step_m);
        }
    }
    println!("largest height step per frame: eq. 11 alone {:.3} m, with eq. 12 {:.6} m", worst[0], worst[1]);
    assert!(worst[0] > 0.05, "eq. 11 alone proposes steps of many centimetres: {}", worst[0]);
    assert!(worst[1] < 1e-4, "eq. 12 keeps each step tiny: {}", worst[1]);
}

#[test]
fn absurd_surface_parameters_are_refused() {
    let (mesh, _) = strip();
    let d = SurfaceParams::default();
    for (what, p) in [
        ("stretch_weight", SurfaceParams { stretch_weight: 2.0, ..d }),
        ("stretch_weight", SurfaceParams { stretch_weight: f32::NAN, ..d }),
        (
            "margin_m",
            SurfaceParams { penetration: nuno::refine::PenetrationParams { margin_m: -1.0, ..d.penetration }, ..d },
        ),
        ("k_outplane", SurfaceParams { wrinkle: WrinkleParams { k_outplane: 0.0, ..d.wrinkle }, ..d }),
        ("pushed_lift_share", SurfaceParams { wrinkle: WrinkleParams { pushed_lift_share: 0.3, ..d.wrinkle }, ..d }),
        (
            "pushed_lift_share",
            SurfaceParams { wrinkle: WrinkleParams { pushed_lift_share: f32::NAN, ..d.wrinkle }, ..d },
        ),
        ("min_area_ratio", SurfaceParams { wrinkle: WrinkleParams { min_area_ratio: Some(1.5), ..d.wrinkle }, ..d }),
        (
            "min_area_ratio",
            SurfaceParams { wrinkle: WrinkleParams { min_area_ratio: Some(f32::NAN), ..d.wrinkle }, ..d },
        ),
        (
            "segments",
            SurfaceParams { tessellation: nuno::refine::TessellationParams { segments: 99, ..d.tessellation }, ..d },
        ),
    ] {
        let err = GarmentSurface::new(&mesh, p).expect_err(what);
        assert!(err.to_string().contains(what), "{what}: {err}");
    }
}

#[test]
fn a_still_compressed_strip_settles() {
    // Heights carry over frames (eq. 3); on a still coarse state they must come to rest,
    // or the surface flickers. A literal reading cycled by 19 mm per frame (docs/surface.md).
    let (mesh, st, x, model) = compressed_strip_model();
    let mut s = GarmentSurface::new(&mesh, SurfaceParams::default()).expect("surface");
    let mut stats = FrameStats::default();
    let frames = num(&st, "frames") as usize;
    let mut last = Vec::new();
    for _ in 0..frames {
        last = s.heights().to_vec();
        s.update(&model, &x, None, 1.0 / 60.0, &mut stats).expect("update");
    }
    let change: Vec<f32> = s.heights().iter().zip(&last).map(|(a, b)| (a - b).abs()).collect();
    let max = change.iter().cloned().fold(0.0f32, f32::max);
    let mean = change.iter().sum::<f32>() / change.len() as f32;
    let moving = change.iter().filter(|&&c| c > 1e-4).count();
    println!(
        "last frame: height change max {max:.2e} m, mean {mean:.2e} m; {moving} of {} vertices moved > 0.1 mm",
        change.len()
    );
    assert!(max < 1e-3 && mean < 1e-5, "heights still move: max {max} m, mean {mean} m");
    // Today none of 637 moves over 0.1 mm (8 kept a 0.6 mm two-frame cycle before the
    // deficits along edges, docs/surface.md).
    assert!(moving * 50 < change.len(), "{moving} vertices still moving");
}

#[test]
fn a_strip_squeezed_one_way_and_pulled_the_other_still_wrinkles() {
    // A hanging skirt's state: squeezed around (here along the strip, to 90%) and pulled
    // down (across it, to 105%). The paper's per-vertex mean of the edge deficits
    // (M10.2) cancels the squeeze against the pull; the mean over the squeezed edges
    // (the default, `WrinkleParams::deficit_from_compressed`) brings the length back.
    let (mesh, st) = strip();
    let rest = num(&st, "length_m") as f32;
    let x: Vec<Vec3> = mesh.positions.iter().map(|p| Vec3::new(0.9 * p.x, p.y, 1.05 * p.z)).collect();
    let frames = num(&st, "frames") as usize;
    let arc = |wrinkle: WrinkleParams| {
        let s = check(&mesh, &Material::default(), &x, frames, wrinkle);
        centre_arc(&mesh, &s, s.positions())
    };
    let paper = arc(WrinkleParams { deficit_from_compressed: false, deficit_along_edges: false, ..Default::default() });
    let vertex_means = arc(WrinkleParams { deficit_along_edges: false, ..Default::default() });
    let base_limit = arc(WrinkleParams { allowance_over_base: false, ..Default::default() });
    let squeezed = arc(WrinkleParams::default());
    println!(
        "squeezed and pulled strip: centre arc {paper:.4} m (plain mean), {vertex_means:.4} m (squeezed edges' mean per vertex), {base_limit:.4} m (along edges, M12 capped at the pulled base), {squeezed:.4} m (the defaults), rest {rest} m, coarse {:.4} m",
        0.9 * rest
    );
    let tol = num(&st, "arc_length_tolerance") as f32;
    assert!((squeezed - rest).abs() < tol * rest, "squeezed-edge mean: arc {squeezed} vs rest {rest}");
    assert!(squeezed - paper > 0.01 * rest, "the plain mean restores less: {paper} vs {squeezed}");
    // Measured: 0.3667 (plain mean), 0.3881 (squeezed edges' mean per vertex), 0.3923
    // (along edges, M12 capped at the pulled base), 0.4000 m (the defaults).
    assert!(
        squeezed - vertex_means > 0.01 * rest,
        "the deficits along edges restore more: {vertex_means} vs {squeezed}"
    );
    assert!(
        squeezed - base_limit > 0.01 * rest,
        "M12's allowance over the base restores more: {base_limit} vs {squeezed}"
    );
}

#[test]
fn pushed_vertices_rise_where_equation_10_disagrees() {
    // Eq. 11 to the letter leaves a vertex where it is when eq. 10's sum of force
    // differences disagrees with the length missing; on the compressed strip that
    // freezes part of the middle, which stays shorter. A pushed vertex rising by eq.
    // 12's step there (`WrinkleParams::pushed_rise_despite_sign`, the default) brings
    // the strip nearer its rest length, and M12 still bounds every detail edge. Both
    // with M12 splitting every gap evenly: where it lifts a pushed lower end by more
    // (`WrinkleParams::pushed_lift_share`, default 0.65), the strip reaches 0.3986 m
    // even with eq. 11's sign rule (0.4000 m with both rules).
    let (mesh, st) = strip();
    let rest = num(&st, "length_m") as f32;
    let x = scaled(&mesh, num(&st, "compressed_scale") as f32);
    let frames = num(&st, "frames") as usize;
    let run = |wrinkle: WrinkleParams| check(&mesh, &Material::default(), &x, frames, wrinkle);
    let even = WrinkleParams { pushed_lift_share: 0.5, ..Default::default() };
    let paper = run(WrinkleParams { pushed_rise_despite_sign: false, ..even });
    let ours = run(even);
    let (arc_paper, arc_ours) =
        (centre_arc(&mesh, &paper, paper.positions()), centre_arc(&mesh, &ours, ours.positions()));
    println!(
        "compressed strip: centre arc {arc_paper:.4} m (eq. 11's sign rule), {arc_ours:.4} m (pushed vertices rise), rest {rest} m"
    );
    assert!(
        arc_ours - arc_paper > 0.01 * rest,
        "rising where eq. 10 disagrees restores more: {arc_paper} vs {arc_ours}"
    );
    assert!(arc_ours < rest, "and never more than the rest length: {arc_ours}");
    let (tess, w) = (ours.tessellation(), ours.wrinkles());
    let allowance = 1.0 + WrinkleParams::default().stretch_allowance;
    for (e, &[a, b]) in tess.detail_edges().iter().enumerate() {
        let (pa, pb) = (ours.positions()[a as usize], ours.positions()[b as usize]);
        let base = (ours.pn().positions[a as usize] - ours.pn().positions[b as usize]).norm();
        let limit = w.detail_rest_lengths()[e].max(base) * allowance;
        assert!((pa - pb).norm() <= limit * 1.001, "detail edge {e} over M12's limit: {} > {limit}", (pa - pb).norm());
    }
}

#[test]
fn a_strip_squeezed_in_a_tight_trough_wrinkles_without_folding() {
    let (mesh, st) = strip();
    let sc = scenes();
    let tr = &sc["trough"];
    let (radius, frames) = (num(tr, "radius_m") as f32, num(tr, "frames") as usize);
    let scale = num(&st, "compressed_scale") as f32;
    // Squeezed along X, then curled across Z about an axis along X at y = radius: the
    // strip's up side (its normals) faces the axis.
    let x: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|p| {
            let theta = p.z / radius;
            Vec3::new(scale * p.x, radius * (1.0 - theta.cos()), radius * theta.sin())
        })
        .collect();
    let folds = |s: &GarmentSurface| nuno::wrinkle::folded_triangles(s.tessellation(), s.pn(), s.positions());
    let off =
        check(&mesh, &Material::default(), &x, frames, WrinkleParams { min_area_ratio: None, ..Default::default() });
    let on = check(&mesh, &Material::default(), &x, frames, WrinkleParams::default());
    let max_h = |s: &GarmentSurface| s.heights().iter().copied().fold(0.0f32, f32::max);
    println!(
        "trough r = {radius} m: {} of {} detail triangles folded without the guard (max h {:.1} mm), {} with it (max h {:.1} mm, {} lowered in the last frame)",
        folds(&off),
        off.indices().len(),
        1e3 * max_h(&off),
        folds(&on),
        1e3 * max_h(&on),
        on.last_report().wrinkle.unfolded
    );
    // The scene must show the failure, or it proves nothing.
    assert!(folds(&off) >= 10, "without the guard the trough folds: {}", folds(&off));
    assert_eq!(folds(&on), 0, "the guard leaves no folded triangle");
    // The guard lowers only what folds: the wrinkles still rise (to 25 mm either way).
    assert!(max_h(&on) > 0.9 * max_h(&off), "wrinkles kept: {} against {}", max_h(&on), max_h(&off));
}

#[test]
fn a_strip_collapsed_to_a_line_does_not_come_back_metres_high() {
    // The compressed strip's coarse state with its width collapsed: every coarse face
    // has no area, so no PN normal. Before heights were held there, 4 s of this raised
    // them to 6.6 m, and one frame after the strip reopened a detail vertex was 4.4 m
    // away.
    let (mesh, st) = strip();
    let scale = num(&st, "compressed_scale") as f32;
    let line: Vec<Vec3> = mesh.positions.iter().map(|p| Vec3::new(scale * p.x, 0.0, 0.0)).collect();
    let mut s = check(&mesh, &Material::default(), &line, num(&st, "frames") as usize, WrinkleParams::default());
    let report = s.last_report().wrinkle;
    assert_eq!(report.without_normal, s.positions().len(), "every detail vertex lost its normal");
    assert_eq!(report.max_height_m, 0.0, "no height without a normal");
    // Reopened: the strip as the compressed scene has it.
    let topo = Topology::new(&mesh).expect("topology");
    let model = ClothModel::from_mesh(&mesh, &topo, &Material::default()).expect("model");
    let mut stats = FrameStats::default();
    s.update(&model, &scaled(&mesh, scale), None, num(&scenes(), "frame_s") as f32, &mut stats).expect("update");
    let farthest = s.positions().iter().map(|p| p.norm()).fold(0.0f32, f32::max);
    let half_length = 0.5 * scale * num(&st, "length_m") as f32;
    println!("reopened: farthest detail vertex {farthest:.3} m from the centre (half length {half_length:.3} m)");
    assert!(farthest < half_length + 0.025, "no detail vertex flung off: {farthest} m");
}
