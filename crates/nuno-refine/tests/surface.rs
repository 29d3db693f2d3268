//! PN tessellation: watertight, interpolating, accurate on a sphere, the paper's sizes
//! on a real garment cage; detail penetration avoidance against an analytic body.

use std::collections::HashMap;

use nuno_mesh::cage::{CageParams, build_cage};
use nuno_mesh::obj::{ObjReadOptions, read_obj};
use nuno_mesh::{LengthUnit, PolyMesh, Vec3, shapes};
use nuno_refine::{
    BodyProbe, Penetration, PenetrationParams, PnSurface, ProbeAnswer, ProbeHint, QuadSplit, Tessellation,
    TessellationParams, pn_quad_control, pn_quad_point,
};
use nuno_testkit::{shared_data, testdata};

/// The one check of this crate: the tessellation of `mesh` is a watertight triangle
/// mesh with the expected counts, and its PN surface passes through the coarse
/// vertices. Returns the tessellation and the evaluated surface.
fn check(mesh: &PolyMesh, params: TessellationParams) -> (Tessellation, PnSurface) {
    let tess = Tessellation::new(mesh, params).expect("tessellates");
    let n = params.segments as usize;
    let (t, e, v) = (tess.triangles().len(), tess.edges().len(), mesh.n_vertices());
    assert_eq!(tess.n_detail(), v + e * (n - 1) + t * (n - 1) * (n.max(2) - 2) / 2, "detail vertex count");
    assert_eq!(tess.indices().len(), t * n * n, "detail triangle count");
    // Watertight: every detail edge has one or two triangles, and the one-sided ones lie
    // on coarse boundary edges (no cracks along shared coarse edges).
    let mut uses: HashMap<[u32; 2], u32> = HashMap::new();
    for tri in tess.indices() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            *uses.entry(if a < b { [a, b] } else { [b, a] }).or_default() += 1;
        }
    }
    let mut coarse_uses: HashMap<[u32; 2], u32> = HashMap::new();
    for t in tess.triangles() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *coarse_uses.entry(if a < b { [a, b] } else { [b, a] }).or_default() += 1;
        }
    }
    let open_coarse = coarse_uses.values().filter(|&&c| c == 1).count();
    assert!(uses.values().all(|&c| c == 1 || c == 2), "non-manifold detail edge");
    let open_detail = uses.values().filter(|&&c| c == 1).count();
    assert_eq!(open_detail, open_coarse * n, "open detail edges = segments x open coarse edges");
    // Each edge's chain lists its interior vertices, which know their edge; no other
    // vertex lies on one.
    let mut on_edge = vec![None; tess.n_detail()];
    let mut chain = Vec::new();
    for edge in 0..e {
        tess.edge_chain(edge, &mut chain);
        for &d in &chain[1..n] {
            on_edge[d as usize] = Some(edge);
        }
    }
    assert!((0..tess.n_detail()).all(|d| tess.edge_of(d) == on_edge[d]), "edge_of agrees with edge_chain");
    let mut normals = Vec::new();
    tess.coarse_normals(&mesh.positions, &mut normals);
    let mut surface = PnSurface::default();
    tess.evaluate(&mesh.positions, &normals, &mut surface).expect("evaluates");
    assert_eq!(&surface.positions[..v], &mesh.positions[..], "PN surface interpolates the coarse vertices");
    assert!(surface.positions.iter().chain(&surface.normals).all(|p| p.iter().all(|c| c.is_finite())));
    (tess, surface)
}

fn long_skirt_cage(target: usize) -> PolyMesh {
    let (mut g, _) =
        read_obj(&testdata("garments/long_skirt.obj"), ObjReadOptions { unit: LengthUnit::Metre }).expect("loads");
    g.orient_consistently().expect("orientable");
    let mut params = CageParams::for_area(1.0);
    params.target_vertices = target;
    build_cage(&g, &params).expect("cage").mesh
}

#[test]
fn flat_grid_stays_flat_and_counts_match() {
    let grid = shapes::grid(4, 3, 0.4, 0.3, 0.0);
    for n in [1, 2, 3, 6, 8] {
        let (_, s) = check(&grid, TessellationParams { segments: n, ..Default::default() });
        assert!(s.positions.iter().all(|p| p.y.abs() < 1e-6), "n = {n}: a planar mesh gives a planar surface");
        assert!(s.normals.iter().all(|m| (m.y.abs() - 1.0).abs() < 1e-5));
    }
}

#[test]
fn shared_edges_agree_between_neighbouring_patches() {
    // Evaluate the shared edge's cubic from both triangles' control points: same curve.
    let tube = shapes::tube(8, 4, 0.1, 0.4);
    let (tess, s) = check(&tube, TessellationParams::default());
    let mut normals = Vec::new();
    tess.coarse_normals(&tube.positions, &mut normals);
    let mut worst = 0.0f32;
    let mut owner_of_edge: HashMap<[u32; 2], usize> = HashMap::new();
    for (t, tri) in tess.triangles().iter().enumerate() {
        let (ctrl, _) =
            nuno_refine::pn_patch_point(tri.map(|i| tube.positions[i as usize]), tri.map(|i| normals[i as usize]));
        // Points on edge v0 -> v1 of this patch, at every segment.
        for i in 1..6u32 {
            let u = i as f32 / 6.0;
            let w = 1.0 - u;
            let p = ctrl[0] * w * w * w + ctrl[1] * u * u * u + ctrl[3] * 3.0 * w * w * u + ctrl[4] * 3.0 * w * u * u;
            let d = tess.grid_vertex(t, i, 0) as usize;
            worst = worst.max((p - s.positions[d]).norm());
        }
        owner_of_edge.insert([tri[0], tri[1]], t);
    }
    assert!(worst < 1e-6, "edge points differ by {worst} m between the patches beside them");
}

#[test]
fn sphere_is_reproduced_and_the_short_diagonal_is_closer() {
    // A twisted UV sphere: each latitude ring turned by most of a longitude step
    // against the one above, so every quad is skewed and its diagonals differ.
    let sphere = twisted_sphere();
    let mut report = Vec::new();
    for split in [QuadSplit::ShortDiagonal, QuadSplit::LongDiagonal] {
        let tess = Tessellation::new(&sphere, TessellationParams { segments: 6, quad_split: split }).expect("tess");
        // Exact sphere normals at the coarse vertices.
        let normals: Vec<Vec3> = sphere.positions.iter().map(|p| p.normalize()).collect();
        let mut s = PnSurface::default();
        tess.evaluate(&sphere.positions, &normals, &mut s).expect("evaluates");
        let dev: Vec<f32> = s.positions.iter().map(|p| (p.norm() - 1.0).abs()).collect();
        let mean = dev.iter().sum::<f32>() / dev.len() as f32;
        let max = dev.iter().cloned().fold(0.0, f32::max);
        // Flat-triangle baseline: the same sample points on the coarse chords.
        let mut flat = 0.0f32;
        for (t, tri) in tess.triangles().iter().enumerate() {
            for (l, _) in tess.local_ij().iter().enumerate() {
                let b = tess.barycentric(l);
                let p: Vec3 = (0..3).map(|k| b[k] * sphere.positions[tri[k] as usize]).sum();
                flat += (p.norm() - 1.0).abs();
                let _ = t;
            }
        }
        let flat = flat / (tess.triangles().len() * tess.local_ij().len()) as f32;
        report.push((split, mean, max, flat));
        println!("{split:?}: PN mean |r-1| {mean:.5}, max {max:.5}; flat chords mean {flat:.5}");
        assert!(mean < flat / 5.0, "{split:?}: PN must be far closer to the sphere than flat triangles");
    }
    assert!(report[0].1 <= report[1].1, "short diagonal {:?} vs long {:?}", report[0], report[1]);
}

/// The twisted sphere of the test above.
fn twisted_sphere() -> PolyMesh {
    let mut sphere = shapes::uv_sphere(Vec3::zeros(), 1.0, 12, 8);
    for p in &mut sphere.positions {
        let ring = p.y.clamp(-1.0, 1.0).acos() / (std::f32::consts::PI / 8.0);
        let turn = ring * 0.8 * std::f32::consts::TAU / 12.0;
        let (s, c) = turn.sin_cos();
        *p = Vec3::new(c * p.x + s * p.z, p.y, -s * p.x + c * p.z);
    }
    sphere
}

#[test]
fn pn_quads_side_by_side_with_the_short_diagonal_split() {
    // Inside every skewed quad of the twisted sphere, the PN triangles of the short-
    // diagonal split against one bicubic PN quad (the same edge curves, Coons interior),
    // at the same number of interior samples.
    let sphere = twisted_sphere();
    let n = 6usize;
    let tess =
        Tessellation::new(&sphere, TessellationParams { segments: n as u32, quad_split: QuadSplit::ShortDiagonal })
            .expect("tess");
    let normals: Vec<Vec3> = sphere.positions.iter().map(|p| p.normalize()).collect();
    let mut s = PnSurface::default();
    tess.evaluate(&sphere.positions, &normals, &mut s).expect("evaluates");
    let (mut split, mut quad, mut count_split, mut count_quad) = (0.0f32, 0.0f32, 0usize, 0usize);
    let (mut split_max, mut quad_max) = (0.0f32, 0.0f32);
    let mut chain = Vec::new();
    for (f, face) in sphere.faces.iter().enumerate() {
        let nuno_mesh::Face::Quad(q) = *face else { continue };
        for &d in tess.face_interior(f) {
            let e = (s.positions[d as usize].norm() - 1.0).abs();
            (split, split_max, count_split) = (split + e, split_max.max(e), count_split + 1);
        }
        let c = pn_quad_control(q.map(|v| sphere.positions[v as usize]), q.map(|v| normals[v as usize]));
        for i in 1..n {
            for j in 1..n {
                let e = (pn_quad_point(&c, i as f32 / n as f32, j as f32 / n as f32).norm() - 1.0).abs();
                (quad, quad_max, count_quad) = (quad + e, quad_max.max(e), count_quad + 1);
            }
        }
        // The quad's boundary is the PN edge curve the triangles use: no crack between
        // a PN quad and a PN triangle beside it.
        let e = (0..tess.edges().len()).find(|&e| tess.edges()[e] == [q[0].min(q[1]), q[0].max(q[1])]).expect("edge");
        tess.edge_chain(e, &mut chain);
        for (k, &dv) in chain.iter().enumerate() {
            let t = if tess.edges()[e][0] == q[0] { k } else { n - k } as f32 / n as f32;
            let gap = (pn_quad_point(&c, t, 0.0) - s.positions[dv as usize]).norm();
            assert!(gap < 1e-5, "face {f}: quad edge leaves the PN edge curve by {gap}");
        }
    }
    assert_eq!(count_split, count_quad, "same number of samples");
    let (split, quad) = (split / count_split as f32, quad / count_quad as f32);
    println!(
        "inside the skewed quads: short-diagonal PN triangles mean |r-1| {split:.5} (max {split_max:.5}); PN quad {quad:.5} (max {quad_max:.5})"
    );
    // Today 0.00117 against 0.00213 (docs/surface.md): the split is kept, and with it one
    // patch type, one index buffer and one GPU kernel.
    assert!(split < 0.01 && quad < 0.01, "both within 1% of the radius");
    assert!(split <= quad, "the short-diagonal split is at least as close as the PN quad");
}

#[test]
fn real_garment_cage_tessellates_at_the_papers_density() {
    let cage = long_skirt_cage(322);
    let (tess, s) = check(&cage, TessellationParams::default());
    let (quads, tris) = cage.face_counts();
    println!(
        "long skirt cage: {} vertices, {quads} quads + {tris} tris -> {} detail vertices, {} detail triangles",
        cage.n_vertices(),
        tess.n_detail(),
        tess.indices().len()
    );
    // The paper: 322 vertices, 267 quads + 63 tris -> 10,912 / 21,528.
    assert!((9_000..13_000).contains(&tess.n_detail()));
    // Detail triangles face the way the PN normals do (a few flip where the cage folds
    // sharply; at most 0.5%).
    let mut normals = Vec::new();
    tess.coarse_normals(&cage.positions, &mut normals);
    let flipped = tess
        .indices()
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|i| s.positions[i as usize]);
            let fnrm = (b - a).cross(&(c - a));
            fnrm.dot(&(s.normals[t[0] as usize] + s.normals[t[1] as usize] + s.normals[t[2] as usize])) < 0.0
        })
        .count();
    assert!(flipped * 200 < tess.indices().len(), "{flipped} detail triangles disagree with the PN normals");
}

#[test]
fn shared_garments_tessellate() {
    for name in ["blouse_longsleeve_on_female.obj", "pants_on_female.obj", "skirt_pencil_on_female.obj"] {
        let (mut g, _) = read_obj(
            &shared_data(&format!("garments/makehuman-on-female/{name}")),
            ObjReadOptions { unit: LengthUnit::Decimetre },
        )
        .expect("loads");
        g.orient_consistently().expect("orientable");
        let area: f32 = (0..g.n_faces()).map(|f| g.face_area(f)).sum();
        let cage = build_cage(&g, &CageParams::for_area(area)).expect("cage").mesh;
        let (tess, _) = check(&cage, TessellationParams::default());
        println!("{name}: {} coarse -> {} detail vertices", cage.n_vertices(), tess.n_detail());
    }
}

#[test]
fn bad_input_is_reported() {
    let grid = shapes::grid(2, 2, 0.2, 0.2, 0.0);
    assert!(Tessellation::new(&grid, TessellationParams { segments: 0, ..Default::default() }).is_err());
    let tess = Tessellation::new(&grid, TessellationParams::default()).expect("tess");
    let mut s = PnSurface::default();
    let mut x = grid.positions.clone();
    let nrm = vec![Vec3::y(); x.len()];
    assert!(tess.evaluate(&x[1..], &nrm, &mut s).is_err(), "short buffer");
    x[4].x = f32::NAN;
    let err = tess.evaluate(&x, &nrm, &mut s).expect_err("NaN");
    assert!(err.to_string().contains("coarse positions[4]"), "{err}");
}

/// A sphere as the body.
struct Ball {
    center: Vec3,
    radius: f32,
    probes: usize,
    /// How far the ball moved since the last run (infinite: unknown).
    travel: f32,
    /// The ball's translation since the last run, where the probe is told it (a body
    /// that moved as one part).
    carried: Option<Vec3>,
    /// The body part the probe says its answers are on (every patch is seeded on
    /// part 0).
    part: u32,
}

impl Ball {
    /// A ball of `radius` at `center` that moved `travel` since the last run, its
    /// answers on the patches' part, its motion not told.
    fn new(center: Vec3, radius: f32, travel: f32) -> Ball {
        Ball { center, radius, probes: 0, travel, carried: None, part: 0 }
    }
}

impl BodyProbe for Ball {
    fn seed(&self, _: u32) -> u32 {
        0
    }
    fn probe(&mut self, p: Vec3, hint: &mut ProbeHint, _: u32) -> ProbeAnswer {
        self.probes += 1;
        *hint = ProbeHint::at(self.part);
        let d = p - self.center;
        ProbeAnswer { signed_distance: d.norm() - self.radius, normal: d.normalize() }
    }
    fn body_travel_m(&self) -> f32 {
        self.travel
    }
    fn moved_distance_bound(&self, then: Vec3, now: Vec3, distance_then: f32) -> f32 {
        // A translated ball is as far from a point translated with it.
        self.carried.map_or(f32::NEG_INFINITY, |shift| distance_then - (now - (then + shift)).norm())
    }
    fn one_part(&self, a: u32, b: u32) -> bool {
        a == b
    }
}

#[test]
fn penetration_is_found_hierarchically_and_cleared() {
    // A flat cloth, coarse spacing 0.1 m, over a ball whose top pokes 5 mm through the
    // middle of one coarse cell.
    let grid = shapes::grid(6, 6, 0.6, 0.6, 0.0);
    let (tess, s) = check(&grid, TessellationParams::default());
    let mut ball = Ball::new(Vec3::new(0.05, -0.095, 0.05), 0.1, f32::INFINITY);
    let dist: Vec<f32> = grid.positions.iter().map(|p| (p - ball.center).norm() - ball.radius).collect();
    let params = PenetrationParams::default();
    let mut pen = Penetration::new(&tess);
    let stats = pen.run(&tess, &s, &dist, &mut ball, &params).expect("runs");
    println!("{stats:?}");
    // Every detail vertex, at its floor, is out by the margin (exhaustive check).
    let mut worst = f32::INFINITY;
    for d in 0..tess.n_detail() {
        let p = s.positions[d] + pen.floor()[d] * s.normals[d];
        worst = worst.min((p - ball.center).norm() - ball.radius);
    }
    assert!(worst > params.margin_m - 1e-4, "a detail vertex stays {worst} m from the ball");
    assert!(stats.vertices_raised > 0 && stats.max_floor_m > 0.005);
    assert!(stats.triangles_touching < stats.triangles / 4, "{stats:?}");
    assert!(stats.vertices_tested * 5 < stats.vertices, "hierarchy must test few vertices: {stats:?}");
    assert_eq!(stats.vertices_tested, ball.probes.min(stats.vertices_tested));
    // Far away, nothing is tested at all.
    ball.center.y = -1.0;
    let dist: Vec<f32> = grid.positions.iter().map(|p| (p - ball.center).norm() - ball.radius).collect();
    let stats = pen.run(&tess, &s, &dist, &mut ball, &params).expect("runs");
    assert_eq!((stats.triangles_touching, stats.vertices_tested), (0, 0));
    assert!(pen.floor().iter().all(|&h| h == 0.0));
}

/// A flat cloth 0.6 m square whose coarse vertices touch a ball along one row (3 mm
/// over its top, so its faces are searched) while most detail vertices are centimetres
/// away; the ball's coarse distances; parameters that search the whole face.
fn cloth_over_ball() -> (Tessellation, PnSurface, Ball, Vec<f32>, PenetrationParams) {
    let grid = shapes::grid(6, 6, 0.6, 0.6, 0.0);
    let (tess, s) = check(&grid, TessellationParams::default());
    let ball = Ball::new(Vec3::new(0.0, -0.6, 0.0), 0.603, 0.0);
    let dist: Vec<f32> = grid.positions.iter().map(|p| (p - ball.center).norm() - ball.radius).collect();
    (tess, s, ball, dist, PenetrationParams { cell_slack: 1.0, ..Default::default() })
}

#[test]
fn distance_bounds_skip_vertices_that_cannot_have_come_close() {
    // With the ball's motion known, the second run re-uses last frame's distances as
    // bounds.
    let (tess, s, mut ball, dist, params) = cloth_over_ball();
    let mut pen = Penetration::new(&tess);
    let first = pen.run(&tess, &s, &dist, &mut ball, &params).expect("runs");
    let floors = pen.floor().to_vec();
    ball.travel = 0.001;
    let second = pen.run(&tess, &s, &dist, &mut ball, &params).expect("runs");
    println!("first {first:?}\nsecond {second:?}");
    assert_eq!(first.skipped_by_bound, 0);
    assert!(second.skipped_by_bound > 0 && second.vertices_tested < first.vertices_tested, "{second:?}");
    assert_eq!(pen.floor(), &floors[..], "skipping changes no floor");
    // Unknown motion: nothing is skipped.
    ball.travel = f32::INFINITY;
    let third = pen.run(&tess, &s, &dist, &mut ball, &params).expect("runs");
    assert_eq!((third.skipped_by_bound, third.vertices_tested), (0, first.vertices_tested));
}

#[test]
fn the_final_check_skips_wrinkles_that_cannot_have_come_close() {
    // The cloth over the ball, with wrinkles 3 mm high rising away from it: near the top their base points are too close for the ball
    // test, so the first check probes them, and finds them out by more than the margin.
    // With the ball's motion known, the next check re-uses those distances as bounds.
    let (tess, s, mut ball, dist, params) = cloth_over_ball();
    let heights = vec![0.003f32; tess.n_detail()];
    let mut pen = Penetration::new(&tess);
    let frame = |ball: &mut Ball, pen: &mut Penetration, params: &PenetrationParams| {
        pen.run(&tess, &s, &dist, ball, params).expect("runs");
        let stats = pen.clear(&tess, &s, &heights, ball, params).expect("clears");
        (stats, cleared(pen, &heights))
    };
    let (first, first_cleared) = frame(&mut ball, &mut pen, &params);
    ball.travel = 0.001;
    let (second, second_cleared) = frame(&mut ball, &mut pen, &params);
    println!("first {first:?}\nsecond {second:?}");
    assert!(first.probed > 0 && first.skipped_by_bound == 0, "{first:?}");
    assert!(second.skipped_by_bound > 0 && second.probed < first.probed, "{second:?}");
    assert_eq!(first_cleared, second_cleared, "skipping changes no height or offset");
    // Unknown motion, or the bounds off: every such vertex is probed.
    ball.travel = f32::INFINITY;
    let (third, _) = frame(&mut ball, &mut pen, &params);
    assert_eq!((third.skipped_by_bound, third.probed), (0, first.probed));
    ball.travel = 0.001;
    let off = PenetrationParams { final_bounds: false, ..params };
    let (fourth, _) = frame(&mut ball, &mut pen, &off);
    assert_eq!((fourth.skipped_by_bound, fourth.probed), (0, first.probed));
}

#[test]
fn bounds_follow_a_body_that_carries_the_cloth() {
    // The cloth over the ball, both moving 5 cm a frame: the travel proves nothing, the
    // ball's motion (told by `moved_distance_bound`) as much as a still ball would.
    // Both ways the floors, heights and offsets are the same, frame by frame.
    let (tess, s, ball, dist, params) = cloth_over_ball();
    let heights = vec![0.003f32; tess.n_detail()];
    let shift = Vec3::new(0.05, 0.0, 0.0);
    let frames = |told: bool, part: u32| {
        let (mut ball, mut pen, mut out) = (Ball { part, ..ball }, Penetration::new(&tess), Vec::new());
        for k in 0..4 {
            let mut at = s.clone();
            at.positions.iter_mut().for_each(|p| *p += k as f32 * shift);
            ball.center = Vec3::new(0.0, -0.6, 0.0) + k as f32 * shift;
            (ball.travel, ball.carried) = if k == 0 { (f32::INFINITY, None) } else { (0.05, told.then_some(shift)) };
            let run = pen.run(&tess, &at, &dist, &mut ball, &params).expect("runs");
            let clear = pen.clear(&tess, &at, &heights, &mut ball, &params).expect("clears");
            out.push((run, clear, pen.floor().to_vec(), cleared(&pen, &heights)));
        }
        out
    };
    let (told, untold) = (frames(true, 0), frames(false, 0));
    for (k, (a, b)) in told.iter().zip(&untold).enumerate() {
        println!("frame {k}: told {:?} {:?}\n untold {:?} {:?}", a.0, a.1, b.0, b.1);
        assert_eq!((&a.2, &a.3), (&b.2, &b.3), "frame {k}: skipping changes no floor, height or offset");
        assert_eq!(b.0.skipped_by_bound + b.1.skipped_by_bound, 0, "frame {k}: the travel proves nothing");
        if k > 0 {
            assert!(a.0.skipped_by_bound > 0 && a.0.vertices_tested < b.0.vertices_tested, "frame {k}: {:?}", a.0);
            assert!(a.1.skipped_by_bound > 0 && a.1.probed < b.1.probed, "frame {k}: {:?}", a.1);
        }
    }
    // Answers found on another body part than the patches rest on (where skins can
    // overlap) are not carried by the part's motion: as if untold.
    for (k, (a, b)) in frames(true, 1).iter().zip(&untold).enumerate() {
        assert_eq!((a.0.skipped_by_bound, a.1.skipped_by_bound), (0, 0), "frame {k}: {:?} {:?}", a.0, a.1);
        assert_eq!((&a.2, &a.3), (&b.2, &b.3), "frame {k}");
    }
}

#[test]
fn a_checked_distance_needs_no_slack() {
    // Wrinkles 6 mm high over the ball: above 4 mm the final check probes from the
    // patch's corners too and asks the second opinion, and a distance found so is
    // bounded next frame without the 1 cm a single walk's answer needs. Without the
    // second opinion on tall wrinkles, those distances are not checked and are probed
    // again; the heights and offsets come out the same.
    let (tess, s, ball, dist, params) = cloth_over_ball();
    let heights = vec![0.006f32; tess.n_detail()];
    let second_frame = |params: &PenetrationParams| {
        let (mut ball, mut pen) = (Ball { ..ball }, Penetration::new(&tess));
        pen.run(&tess, &s, &dist, &mut ball, params).expect("runs");
        let first = pen.clear(&tess, &s, &heights, &mut ball, params).expect("clears");
        ball.travel = 0.001;
        pen.run(&tess, &s, &dist, &mut ball, params).expect("runs");
        let second = pen.clear(&tess, &s, &heights, &mut ball, params).expect("clears");
        (first, second, cleared(&pen, &heights))
    };
    let checked = second_frame(&params);
    let unchecked = second_frame(&PenetrationParams { second_opinion_on_tall_wrinkles: false, ..params });
    println!("checked {:?} {:?}\nunchecked {:?} {:?}", checked.0, checked.1, unchecked.0, unchecked.1);
    assert_eq!(checked.0.probed, unchecked.0.probed);
    assert!(checked.1.skipped_by_bound > unchecked.1.skipped_by_bound, "{:?}", checked.1);
    assert!(checked.1.probed < unchecked.1.probed / 2, "{:?} {:?}", checked.1, unchecked.1);
    assert_eq!(checked.2, unchecked.2, "skipping changes no height or offset");
}

#[test]
fn wrinkle_heights_are_cleared_where_the_normal_faces_the_body() {
    // A flat cloth with 3 cm wrinkles everywhere, under a ball on the side its normals
    // face: first 1 cm above it (the heights would carry vertices into the ball), then
    // pressed 5 mm through it (no height along n_i can clear that; raising only goes
    // deeper).
    let (grid, tess, s, mid, up) = flat_cloth();
    let params = PenetrationParams::default();
    for gap in [0.01f32, -0.005] {
        let mut ball = Ball::new(mid + (0.1 + gap) * up, 0.1, f32::INFINITY);
        let dist: Vec<f32> = grid.positions.iter().map(|p| (p - ball.center).norm() - ball.radius).collect();
        let mut pen = Penetration::new(&tess);
        let run = pen.run(&tess, &s, &dist, &mut ball, &params).expect("runs");
        assert_eq!(run.max_floor_m, 0.0, "a raise along a normal facing the ball never helps: {run:?}");
        let heights = vec![0.03f32; tess.n_detail()];
        let stats = pen.clear(&tess, &s, &heights, &mut ball, &params).expect("clears");
        println!("gap {gap}: {run:?}\n{stats:?}");
        let (h, offset) = cleared(&pen, &heights);
        let mut worst = f32::INFINITY;
        for d in 0..tess.n_detail() {
            let p = s.positions[d] + h[d] * s.normals[d] + offset[d];
            worst = worst.min((p - ball.center).norm() - ball.radius);
            assert!(h[d] >= 0.0 && h[d] <= 0.03);
        }
        assert!(worst > params.margin_m - 2e-4, "gap {gap}: a detail vertex ends {worst} m from the ball");
        assert!(stats.lowered > 0, "{stats:?}");
        // Far from the ball the wrinkles are kept, and proved clear without a probe.
        let kept = h.iter().filter(|&&x| x == 0.03).count();
        assert!(kept > tess.n_detail() / 2, "{kept} of {} heights kept", tess.n_detail());
        assert!(stats.probed < tess.n_detail() / 4, "{stats:?}");
        if gap < 0.0 {
            assert!(stats.pushed > 0 && stats.max_push_m < 0.01, "{stats:?}");
        } else {
            assert_eq!(stats.pushed, 0, "lowering clears a gap of 1 cm: {stats:?}");
        }
    }
}

/// A ball seen through a walk that ends on a far sheet: [`BodyProbe::probe`] reads
/// every point inside a sheet 4 mm farther than the ball's surface; the second opinion,
/// when given, reads the ball.
struct FarSheet {
    ball: Ball,
    opinion: bool,
}

impl BodyProbe for FarSheet {
    fn seed(&self, _: u32) -> u32 {
        0
    }
    fn probe(&mut self, p: Vec3, hint: &mut ProbeHint, fresh: u32) -> ProbeAnswer {
        let a = self.ball.probe(p, hint, fresh);
        ProbeAnswer { signed_distance: -(a.signed_distance.abs() + 0.004), ..a }
    }
    fn second_opinion(&mut self, p: Vec3) -> Option<ProbeAnswer> {
        let mut hint = ProbeHint::NONE;
        self.opinion.then(|| self.ball.probe(p, &mut hint, 0))
    }
}

#[test]
fn a_push_out_of_the_body_waits_for_a_second_opinion() {
    // The cloth 3 mm from a ball on the side its normals face, flat (no wrinkles): out
    // by more than the 2 mm margin. A probe that reads it inside a sheet 4 mm farther
    // (the walk ended on a far sheet, as on CMU 02_01's skinned ankle) pushes it,
    // unless the second opinion, nearer, says it is out.
    let (grid, tess, s, mid, up) = flat_cloth();
    let params = PenetrationParams::default();
    let mut pushed = Vec::new();
    for opinion in [false, true] {
        let ball = Ball::new(mid + (0.1 + 0.003) * up, 0.1, f32::INFINITY);
        let dist: Vec<f32> = grid.positions.iter().map(|p| -((p - ball.center).norm() - ball.radius + 0.004)).collect();
        let mut probe = FarSheet { ball, opinion };
        let mut pen = Penetration::new(&tess);
        pen.run(&tess, &s, &dist, &mut probe, &params).expect("runs");
        let stats = pen.clear(&tess, &s, &vec![0.0; tess.n_detail()], &mut probe, &params).expect("clears");
        println!("second opinion {opinion}: {stats:?}");
        pushed.push((stats.pushed, stats.second_opinions));
    }
    assert!(pushed[0].0 > 0 && pushed[0].1 == 0, "without it, the far sheet pushes: {pushed:?}");
    assert_eq!(pushed[1].0, 0, "with it, nothing is pushed: {pushed:?}");
    assert_eq!(pushed[1].1, pushed[0].0, "each push was reconsidered: {pushed:?}");
}

/// A ball seen through walks that end on a farther sheet that faces away from it: every
/// point reads outside, 3 mm farther than the ball's skin (a point 5 mm inside reads
/// 8 mm outside, as where the arm presses on the torso). Where the probe calls the
/// answer's skin pressed, its second opinion reads the ball.
struct PressedSheet {
    ball: Ball,
    pressed: bool,
    asked: usize,
}

impl BodyProbe for PressedSheet {
    fn seed(&self, _: u32) -> u32 {
        0
    }
    fn probe(&mut self, p: Vec3, hint: &mut ProbeHint, fresh: u32) -> ProbeAnswer {
        let a = self.ball.probe(p, hint, fresh);
        ProbeAnswer { signed_distance: a.signed_distance.abs() + 0.003, ..a }
    }
    fn second_opinion(&mut self, p: Vec3) -> Option<ProbeAnswer> {
        let mut hint = ProbeHint::NONE;
        Some(self.ball.probe(p, &mut hint, 0))
    }
    fn second_opinion_where_pressed(&mut self, p: Vec3, _: ProbeHint) -> Option<ProbeAnswer> {
        self.asked += 1;
        if self.pressed { self.second_opinion(p) } else { None }
    }
}

#[test]
fn a_walk_on_pressed_skin_that_reads_a_point_outside_defers_to_the_second_opinion() {
    // The ball's top pokes 5 mm through a flat cloth; the walks read the cloth 8 mm
    // over it. Asked where the probe calls the skin pressed (and within
    // `pressed_doubt_m`), the second opinion finds the cloth inside and it is raised
    // out; not pressed, or not asked, it stays inside.
    let grid = shapes::grid(6, 6, 0.6, 0.6, 0.0);
    let (tess, s) = check(&grid, TessellationParams::default());
    let center = Vec3::new(0.05, -0.095, 0.05);
    let dist: Vec<f32> = grid.positions.iter().map(|p| (p - center).norm() - 0.1).collect();
    let mut deepest = Vec::new();
    for (pressed, doubt) in [(true, 0.02), (false, 0.02), (true, 0.0)] {
        let params = PenetrationParams { pressed_doubt_m: doubt, cell_slack: 1.0, ..Default::default() };
        let mut probe = PressedSheet { ball: Ball::new(center, 0.1, f32::INFINITY), pressed, asked: 0 };
        let mut pen = Penetration::new(&tess);
        pen.run(&tess, &s, &dist, &mut probe, &params).expect("runs");
        let heights = pen.floor().to_vec();
        pen.clear(&tess, &s, &heights, &mut probe, &params).expect("clears");
        let (h, offset) = cleared(&pen, &heights);
        let worst = (0..tess.n_detail())
            .map(|d| (s.positions[d] + h[d] * s.normals[d] + offset[d] - center).norm() - 0.1)
            .fold(f32::INFINITY, f32::min);
        println!("pressed {pressed}, doubt {doubt} m: asked {} times, nearest {:.1} mm", probe.asked, worst * 1e3);
        assert_eq!(probe.asked > 0, doubt > 0.0, "asked only within the doubt");
        deepest.push(worst);
    }
    assert!(deepest[0] > 0.002 - 1e-4, "cleared by the second opinion: {deepest:?}");
    assert!(deepest[1] < -0.004 && deepest[2] < -0.004, "left 5 mm inside otherwise: {deepest:?}");
}

/// Two body parts that overlap, each a half-space beside the cloth (their normals in
/// its plane, so no height clears them): a walk reads a point on the part it is inside
/// of first, the way a walk ends on the part it started on.
struct Overlap {
    mid: Vec3,
    /// Outward normals of the two parts; a point is inside part k where
    /// `(p - mid) · axes[k] < edges[k]`.
    axes: [Vec3; 2],
    edges: [f32; 2],
}

impl Overlap {
    fn signed(&self, p: Vec3) -> [f32; 2] {
        [0, 1].map(|k| (p - self.mid).dot(&self.axes[k]) - self.edges[k])
    }
}

impl BodyProbe for Overlap {
    fn seed(&self, _: u32) -> u32 {
        0
    }
    fn probe(&mut self, p: Vec3, _: &mut ProbeHint, _: u32) -> ProbeAnswer {
        let d = self.signed(p);
        let k = if d[0] < 0.0 || (d[1] >= 0.0 && d[0] < d[1]) { 0 } else { 1 };
        ProbeAnswer { signed_distance: d[k], normal: self.axes[k] }
    }
}

#[test]
fn a_push_into_an_overlapping_part_is_pushed_on() {
    // A corner of the cloth lies inside two parts: pushed out of the first it lands
    // inside the second; checked, it is pushed on out of both.
    let (_, tess, s, mid, up) = flat_cloth();
    let a = up.cross(&Vec3::x()).try_normalize(1e-6).unwrap_or_else(|| up.cross(&Vec3::z()).normalize());
    let b = up.cross(&a);
    // Each part covers a 1 cm strip along one edge of the 0.6 m cloth.
    let strip =
        |axis: Vec3| (0..tess.n_detail()).map(|d| (s.positions[d] - mid).dot(&axis)).fold(f32::MAX, f32::min) + 0.01;
    let axes = [-a, -b];
    let mut probe = Overlap { mid, axes, edges: axes.map(strip) };
    let heights = vec![0.0f32; tess.n_detail()];
    let mut outcome = Vec::new();
    for checks in [0, 1] {
        let params = PenetrationParams { push_checks: checks, cell_slack: 1.0, ..Default::default() };
        let dist: Vec<f32> = (0..tess.n_coarse())
            .map(|c| probe.probe(s.positions[c], &mut ProbeHint::at(0), 0).signed_distance)
            .collect();
        let mut pen = Penetration::new(&tess);
        pen.run(&tess, &s, &dist, &mut probe, &params).expect("runs");
        let stats = pen.clear(&tess, &s, &heights, &mut probe, &params).expect("clears");
        let (h, offset) = cleared(&pen, &heights);
        let worst = (0..tess.n_detail())
            .map(|d| {
                probe.signed(s.positions[d] + h[d] * s.normals[d] + offset[d]).into_iter().fold(f32::MAX, f32::min)
            })
            .fold(f32::MAX, f32::min);
        println!("{checks} push checks: {stats:?}; nearest part {:.1} mm", worst * 1e3);
        outcome.push((worst, stats.pushed_again));
    }
    assert!(
        outcome[0].0 < -0.005 && outcome[0].1 == 0,
        "pushed once, the corner stays in the second part: {outcome:?}"
    );
    assert!(outcome[1].0 > 0.002 - 1e-3 && outcome[1].1 > 0, "checked, out of both: {outcome:?}");
}

/// Two body parts: the one the cloth rests on (a plane `gap` beneath it, all the walks
/// find) and a ball on the other side (a thigh facing the other), which only the second opinion,
/// when given, sees.
struct TwoParts {
    own_point: Vec3,
    up: Vec3,
    other: Ball,
    opinion: bool,
}

impl BodyProbe for TwoParts {
    fn seed(&self, _: u32) -> u32 {
        0
    }
    fn probe(&mut self, p: Vec3, _: &mut ProbeHint, _: u32) -> ProbeAnswer {
        ProbeAnswer { signed_distance: (p - self.own_point).dot(&self.up), normal: self.up }
    }
    fn second_opinion(&mut self, p: Vec3) -> Option<ProbeAnswer> {
        let mut hint = ProbeHint::NONE;
        let own = self.probe(p, &mut hint, 0);
        let other = self.other.probe(p, &mut hint, 0);
        let nearer = if other.signed_distance.abs() < own.signed_distance.abs() { other } else { own };
        self.opinion.then_some(nearer)
    }
}

#[test]
fn a_tall_wrinkle_into_another_body_part_is_cleared_by_the_second_opinion() {
    // The cloth rests 3 mm over one body part; another (a ball) lies 1 cm off its other
    // side, where its normals face, as one thigh faces the other through the pants.
    // Wrinkles 3 cm high would carry vertices into the ball, and every walk, begun on
    // the part the cloth rests on, reads them outside.
    let (_, tess, s, mid, up) = flat_cloth();
    let heights = vec![0.03f32; tess.n_detail()];
    let mut worst = Vec::new();
    // (the probe gives a second opinion, the clearance asks for it on tall wrinkles)
    for (opinion, ask) in [(false, true), (true, true), (true, false)] {
        let params = PenetrationParams { second_opinion_on_tall_wrinkles: ask, ..Default::default() };
        let other = Ball::new(mid + (0.1 + 0.01) * up, 0.1, f32::INFINITY);
        let mut probe = TwoParts { own_point: mid - 0.003 * up, up, other, opinion };
        let dist = vec![0.003f32; tess.n_coarse()];
        let mut pen = Penetration::new(&tess);
        pen.run(&tess, &s, &dist, &mut probe, &params).expect("runs");
        let stats = pen.clear(&tess, &s, &heights, &mut probe, &params).expect("clears");
        println!("second opinion {opinion}, asked {ask}: {stats:?}");
        let (h, offset) = cleared(&pen, &heights);
        let ball = &probe.other;
        let deepest = (0..tess.n_detail())
            .map(|d| (s.positions[d] + h[d] * s.normals[d] + offset[d] - ball.center).norm() - ball.radius)
            .fold(f32::INFINITY, f32::min);
        worst.push(deepest);
        if opinion && ask {
            assert!(stats.second_opinions_outside > 0 && stats.lowered > 0, "{stats:?}");
            // Away from the ball the wrinkles stay.
            let kept = h.iter().filter(|&&x| x == 0.03).count();
            assert!(kept > tess.n_detail() / 2, "{kept} of {} heights kept", tess.n_detail());
        } else {
            assert_eq!(stats.second_opinions_outside, 0, "{stats:?}");
        }
    }
    println!(
        "deepest into the other part: {:.1} mm without the second opinion, {:.1} mm with it, {:.1} mm not asked",
        -1e3 * worst[0],
        -1e3 * worst[1],
        -1e3 * worst[2]
    );
    assert!(worst[0] < -0.01, "without it the wrinkles stand in the other part: {worst:?}");
    let margin = PenetrationParams::default().margin_m;
    assert!(worst[1] > margin - 2e-4, "with it they are lowered out of it: {worst:?}");
    assert_eq!(worst[2], worst[0], "turned off, the clearance is the one without: {worst:?}");
}

/// A flat 0.6 × 0.6 m cloth of 6 × 6 quads, tessellated, with its middle coarse vertex's
/// position and normal.
fn flat_cloth() -> (PolyMesh, Tessellation, PnSurface, Vec3, Vec3) {
    let grid = shapes::grid(6, 6, 0.6, 0.6, 0.0);
    let (tess, s) = check(&grid, TessellationParams::default());
    let (mid, up) = (s.positions[tess.n_coarse() / 2], s.normals[tess.n_coarse() / 2]);
    (grid, tess, s, mid, up)
}

/// Heights and offsets after [`Penetration::clear`]'s clearances.
fn cleared(pen: &Penetration, heights: &[f32]) -> (Vec<f32>, Vec<Vec3>) {
    let mut h = heights.to_vec();
    let mut offset = vec![Vec3::zeros(); heights.len()];
    for c in pen.clearances() {
        h[c.vertex as usize] = c.height_m;
        offset[c.vertex as usize] = c.offset;
    }
    (h, offset)
}

/// Two body parts under a flat cloth, each seen only by walks that start on it: a plane
/// 1 cm beneath the cloth (part 0) and a ball poking 5 mm through it (part 1, a limb
/// pressed into the cloth). Coarse vertices left of `x = 0` seed part 0, the others part
/// 1; `knows_parts` says whether [`BodyProbe::one_part`] tells them apart.
struct SeededParts {
    plane_point: Vec3,
    up: Vec3,
    ball: Ball,
    seeds: Vec<u32>,
    knows_parts: bool,
}

impl SeededParts {
    fn part(&self, part: u32, p: Vec3) -> ProbeAnswer {
        match part {
            0 => ProbeAnswer { signed_distance: (p - self.plane_point).dot(&self.up), normal: self.up },
            _ => {
                let d = p - self.ball.center;
                ProbeAnswer { signed_distance: d.norm() - self.ball.radius, normal: d.normalize() }
            }
        }
    }
}

impl BodyProbe for SeededParts {
    fn seed(&self, coarse_vertex: u32) -> u32 {
        self.seeds[coarse_vertex as usize]
    }
    fn probe(&mut self, p: Vec3, hint: &mut ProbeHint, fresh: u32) -> ProbeAnswer {
        // Walks from the hint's part and the seed's; the nearer answer, as the pipeline's
        // probe classifies both ends.
        let starts = [hint.vertex, fresh].into_iter().filter(|&v| v != u32::MAX);
        let (part, answer) = starts
            .map(|v| (v, self.part(v, p)))
            .min_by(|a, b| a.1.signed_distance.abs().total_cmp(&b.1.signed_distance.abs()))
            .expect("a start");
        *hint = ProbeHint::at(part);
        answer
    }
    fn one_part(&self, a: u32, b: u32) -> bool {
        !self.knows_parts || a == b
    }
}

#[test]
fn a_patch_across_two_body_parts_is_probed_from_each_corner() {
    // The ball pokes through the middle of a coarse quad whose corners are seeded half
    // on each part: a point seeded on the plane reads 1 cm outside though it is inside
    // the ball.
    let (grid, tess, s, mid, up) = flat_cloth();
    let seeds: Vec<u32> = grid.positions.iter().map(|p| u32::from(p.x >= -1e-6)).collect();
    let ball = Ball::new(mid + Vec3::new(-0.05, 0.0, 0.05) - 0.095 * up, 0.1, 0.0);
    let mut deepest = Vec::new();
    for (knows_parts, across) in [(false, true), (true, false), (true, true)] {
        let params = PenetrationParams { probe_corners_across_parts: across, ..Default::default() };
        let mut probe =
            SeededParts { plane_point: mid - 0.01 * up, up, ball: Ball { ..ball }, seeds: seeds.clone(), knows_parts };
        let dist: Vec<f32> = grid
            .positions
            .iter()
            .map(|&p| probe.part(0, p).signed_distance.min(probe.part(1, p).signed_distance))
            .collect();
        let mut pen = Penetration::new(&tess);
        let stats = pen.run(&tess, &s, &dist, &mut probe, &params).expect("runs");
        println!("parts known {knows_parts}, probed across {across}: {stats:?}");
        if knows_parts && across {
            assert!(stats.triangles_across_parts > 0 && stats.corner_probes > 0, "{stats:?}");
        } else {
            assert_eq!((stats.triangles_across_parts, stats.corner_probes), (0, 0), "{stats:?}");
        }
        let worst = (0..tess.n_detail())
            .map(|d| probe.part(1, s.positions[d] + pen.floor()[d] * s.normals[d]).signed_distance)
            .fold(f32::INFINITY, f32::min);
        deepest.push(worst);
    }
    println!("nearest to the ball at the floors (mm): {:?}", deepest.iter().map(|d| 1e3 * d).collect::<Vec<_>>());
    assert!(deepest[0] < -1e-3, "seeded on the plane, points stay inside the ball: {deepest:?}");
    assert_eq!(deepest[1], deepest[0], "turned off, as without parts: {deepest:?}");
    let margin = PenetrationParams::default().margin_m;
    assert!(deepest[2] > margin - 1e-4, "probed from each corner, every point clears the ball: {deepest:?}");
}

#[test]
fn a_low_wrinkle_across_two_body_parts_is_checked_from_each_corner() {
    // The plane (part 0) 2.5 mm under the cloth, a ball (part 1) 3 mm over it above
    // the patch seeded on both; wrinkles 3.9 mm high, under the 4 mm from which the
    // final check tries every corner anyway. A point seeded on the plane reads it
    // nearest, and its wrinkle, 0.9 mm inside the ball, reads 6.4 mm outside the plane.
    let (grid, tess, s, mid, up) = flat_cloth();
    let seeds: Vec<u32> = grid.positions.iter().map(|p| u32::from(p.x >= -1e-6)).collect();
    // A ball of 1 m: the wrinkles enter it within 3 cm of the patch's middle.
    let center = mid + Vec3::new(-0.05, 0.0, 0.05) + (1.0 + 0.003) * up;
    let heights = vec![0.0039f32; tess.n_detail()];
    let mut deepest = Vec::new();
    for across in [false, true] {
        let params = PenetrationParams { probe_corners_across_parts: across, ..Default::default() };
        let ball = Ball::new(center, 1.0, 0.0);
        let mut probe =
            SeededParts { plane_point: mid - 0.0025 * up, up, ball, seeds: seeds.clone(), knows_parts: true };
        let dist: Vec<f32> = grid.positions.iter().map(|&p| probe.part(0, p).signed_distance).collect();
        let mut pen = Penetration::new(&tess);
        pen.run(&tess, &s, &dist, &mut probe, &params).expect("runs");
        let stats = pen.clear(&tess, &s, &heights, &mut probe, &params).expect("clears");
        println!("probed across {across}: {stats:?}");
        let (h, offset) = cleared(&pen, &heights);
        let worst = (0..tess.n_detail())
            .map(|d| probe.part(1, s.positions[d] + h[d] * s.normals[d] + offset[d]).signed_distance)
            .fold(f32::INFINITY, f32::min);
        deepest.push(worst);
    }
    println!(
        "nearest to the ball after the final check (mm): {:?}",
        deepest.iter().map(|d| 1e3 * d).collect::<Vec<_>>()
    );
    assert!(deepest[0] < -5e-4, "from the plane's seed alone, a wrinkle stays in the ball: {deepest:?}");
    // (Wrinkles off that patch, never inside, may stay closer to the ball than the margin
    // a lowered one ends at.)
    assert!(deepest[1] > 0.0, "from each corner, every wrinkle is lowered out of it: {deepest:?}");
}
