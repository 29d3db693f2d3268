//! The cache, the side tests and anchors on surfaces with known answers.

use nuno_mesh::PolyMesh;
use nuno_mesh::shapes::uv_sphere;
use nuno_proximity::{
    Anchor, BodySurface, BodyView, CacheParams, FollowPolicy, InsideTest, NearestCache, Oracle, TRACKED_WALK_STEPS,
    Vec3, classify_nearer, locate, locate_tracked, triangle_normals,
};

#[test]
fn sphere_queries_are_exact_enough() {
    let sphere = uv_sphere(Vec3::zeros(), 0.3, 48, 24);
    let surface = BodySurface::new(&sphere).expect("closed");
    let view = BodyView::still(&sphere.positions);
    let mut oracle = Oracle::new(&surface, &sphere.positions).expect("oracle");
    let points: Vec<Vec3> = (0..500)
        .map(|k| {
            let a = k as f32 * 2.399_963; // golden angle
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / 500.0;
            let r = (1.0 - z * z).sqrt();
            let radius = 0.3 + 0.03 * ((k * 37 % 11) as f32 / 5.0 - 1.0);
            radius * Vec3::new(r * a.cos(), z, r * a.sin())
        })
        .collect();
    for test in [InsideTest::BehindAllFaces, InsideTest::PseudoNormal] {
        let mut cache = NearestCache::new(points.len(), CacheParams { inside_test: test, ..Default::default() });
        cache.update(&surface, &view, &points, &mut oracle, 0);
        for (i, &p) in points.iter().enumerate() {
            let c = cache.query(&surface, &view, i, p);
            let r = p.norm();
            if (r - 0.3).abs() > 0.002 {
                assert_eq!(c.inside, r < 0.3, "{test:?}: point at radius {r}");
            }
            // A faceted sphere: the surface is within ~0.4 mm of the true one.
            assert!((c.signed_distance - (r - 0.3)).abs() < 1.5e-3, "{test:?}: {} vs {}", c.signed_distance, r - 0.3);
            assert!(c.normal.dot(&p.normalize()) > 0.95);
        }
    }
}

#[test]
fn walks_follow_a_moving_body_without_reseeding() {
    let sphere = uv_sphere(Vec3::zeros(), 0.3, 32, 16);
    let surface = BodySurface::new(&sphere).expect("closed");
    let mut oracle = Oracle::new(&surface, &sphere.positions).expect("oracle");
    let p = [Vec3::new(0.0, 0.0, 0.32)];
    let mut cache = NearestCache::new(1, CacheParams::default());
    let mut moved = sphere.positions.clone();
    for step in 0..100 {
        // The sphere rolls under the point: rotate it about Y a little each step.
        let a = 0.02 * step as f32;
        for (m, r) in moved.iter_mut().zip(&sphere.positions) {
            *m = Vec3::new(r.x * a.cos() + r.z * a.sin(), r.y, -r.x * a.sin() + r.z * a.cos());
        }
        cache.update(&surface, &BodyView::still(&moved), &p, &mut oracle, step);
        let truth = (0..moved.len()).min_by(|&a, &b| (moved[a] - p[0]).norm().total_cmp(&(moved[b] - p[0]).norm()));
        assert_eq!(Some(cache.nearest()[0] as usize), truth, "step {step}");
    }
    assert_eq!(cache.stats().reseeds, 1, "only the first update seeds");
    // 0.02 rad a step against 0.196 rad between vertices: a new nearest vertex every ~10.
    assert!(cache.stats().walk_steps >= 9, "the walk did the work: {}", cache.stats().walk_steps);
}

#[test]
fn a_teleport_is_reseeded() {
    let sphere = uv_sphere(Vec3::zeros(), 0.3, 32, 16);
    let surface = BodySurface::new(&sphere).expect("closed");
    let mut oracle = Oracle::new(&surface, &sphere.positions).expect("oracle");
    let mut cache = NearestCache::new(1, CacheParams::default());
    cache.update(&surface, &BodyView::still(&sphere.positions), &[Vec3::new(0.0, 0.31, 0.0)], &mut oracle, 0);
    // The body jumps 2 m away from the point: its walk ends far, after a jump, so it is
    // re-seeded (on a convex body the walk alone would have found the same vertex).
    let moved: Vec<Vec3> = sphere.positions.iter().map(|p| p + Vec3::new(2.0, 0.0, 0.0)).collect();
    let p = [Vec3::new(0.0, 0.31, 0.0)];
    cache.update(&surface, &BodyView::still(&moved), &p, &mut oracle, 1);
    assert_eq!(cache.stats().reseeds, 2);
    let c = cache.query(&surface, &BodyView::still(&moved), 0, p[0]);
    let want = (p[0] - Vec3::new(2.0, 0.0, 0.0)).norm() - 0.3;
    assert!((c.signed_distance - want).abs() < 2e-3, "{} vs {want}", c.signed_distance);
    // A point hanging far away but not jumping is left alone.
    cache.update(&surface, &BodyView::still(&moved), &p, &mut oracle, 2);
    assert_eq!(cache.stats().reseeds, 2);
}

#[test]
fn anchors_ride_a_rigidly_moving_surface_exactly() {
    let sphere = uv_sphere(Vec3::zeros(), 0.3, 16, 8);
    let surface = BodySurface::new(&sphere).expect("closed");
    let view = BodyView::still(&sphere.positions);
    let p = Vec3::new(0.05, 0.28, 0.2);
    let anchor = Anchor::record(&surface, &view, 20, [0.2, 0.3, 0.5], p);
    let rot = nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
    let shift = Vec3::new(0.4, -0.1, 2.0);
    let moved: Vec<Vec3> = sphere.positions.iter().map(|x| rot * x + shift).collect();
    let placed = anchor.place(&surface, &BodyView::still(&moved));
    assert!((placed - (rot * p + shift)).norm() < 1e-5, "{placed:?}");
    // The policies.
    let contact = FollowPolicy::CONTACT;
    assert_eq!(FollowPolicy::default(), FollowPolicy::None);
    assert_eq!(contact.weight(0.005), 1.0);
    assert_eq!(contact.weight(0.1), 0.0);
    assert!((contact.weight(0.025) - 0.5).abs() < 1e-6);
    assert_eq!(FollowPolicy::All.weight(1.0), 1.0);
    assert_eq!(FollowPolicy::None.weight(0.0), 0.0);
}

#[test]
fn a_body_with_a_hole_in_its_data_is_refused() {
    let mut sphere = uv_sphere(Vec3::zeros(), 0.3, 16, 8);
    sphere.positions[3].x = f32::NAN;
    let e = BodySurface::new(&sphere).expect_err("NaN vertex");
    assert!(e.to_string().contains("vertex 3"), "{e}");
}

#[test]
fn the_nearer_triangle_decides_not_the_nearer_vertex() {
    // A coarse part (faces ~9 cm across, vertices far) and a dense sphere beside
    // it. The point is 1 cm inside one coarse face and 1.5 cm outside the sphere:
    // its nearest vertex is the sphere's, its nearest triangle the coarse part's (as in a
    // skinned armpit: a torso vertex nearer than any arm vertex to a point inside the
    // arm).
    let a = uv_sphere(Vec3::zeros(), 0.1, 6, 3);
    let top = [a.positions[0], a.positions[1], a.positions[2]];
    let centroid = (top[0] + top[1] + top[2]) / 3.0;
    let out = (top[1] - top[0]).cross(&(top[2] - top[0])).normalize();
    let out = if out.dot(&centroid) > 0.0 { out } else { -out };
    let p = centroid - 0.01 * out;
    let b = uv_sphere(p + (0.015 + 0.05) * out, 0.05, 48, 24);
    let na = a.positions.len() as u32;
    let both = PolyMesh::joined(&[a, b]);
    let surface = BodySurface::new(&both).expect("two closed parts");
    let view = BodyView::still(&both.positions);
    let nearest = |range: std::ops::Range<u32>| {
        range.min_by(|&i, &j| {
            (both.positions[i as usize] - p).norm().total_cmp(&(both.positions[j as usize] - p).norm())
        })
    };
    let (va, vb) = (nearest(0..na).expect("a"), nearest(na..both.positions.len() as u32).expect("b"));
    assert!((both.positions[vb as usize] - p).norm() < (both.positions[va as usize] - p).norm());
    for test in [InsideTest::PseudoNormal, InsideTest::BehindAllFaces] {
        let only_b = classify_nearer(&surface, &view, p, vb, vb, test);
        assert!(!only_b.inside && (only_b.signed_distance - 0.015).abs() < 1e-3, "{test:?}: {only_b:?}");
        for (first, second) in [(vb, va), (va, vb)] {
            let c = classify_nearer(&surface, &view, p, first, second, test);
            assert!(c.inside && (c.signed_distance + 0.01).abs() < 1e-4, "{test:?}: {c:?}");
            assert!(c.normal.dot(&out) > 0.99);
        }
    }
    let truth = Oracle::new(&surface, &both.positions).expect("oracle").query(p);
    assert!(truth.inside && (truth.distance - 0.01).abs() < 1e-4, "{truth:?}");
}

#[test]
fn neighbour_lists_that_do_not_fit_the_points_are_refused() {
    let mut cache = NearestCache::new(3, CacheParams::default());
    let short = nuno_mesh::Adjacency::from_lists(&[vec![1], vec![0]]);
    let err = cache.set_point_neighbors(short).expect_err("two lists for three points");
    assert!(err.to_string().contains("lists for 2 points, the cache has 3"), "{err}");
    let beyond = nuno_mesh::Adjacency::from_lists(&[vec![1], vec![0, 7], vec![]]);
    let err = cache.set_point_neighbors(beyond).expect_err("a point beyond the cache");
    assert!(err.to_string().contains("point 1 names a point beyond 3"), "{err}");
    let fine = nuno_mesh::Adjacency::from_lists(&[vec![1], vec![0, 2], vec![1]]);
    cache.set_point_neighbors(fine).expect("fits");
}

#[test]
fn a_tracked_triangle_gives_the_full_answer_where_the_point_is_in_front_of_its_fan() {
    // Points drifting over a sphere, 3 cm inside to 3 cm outside; each call starts
    // from the last call's answer, as a detail vertex's probe does frame to frame.
    let sphere = uv_sphere(Vec3::zeros(), 0.3, 48, 24);
    let surface = BodySurface::new(&sphere).expect("closed");
    let view = BodyView::still(&sphere.positions);
    let mut normals = Vec::new();
    triangle_normals(&surface, &view, &mut normals);
    let at = |k: usize, step: usize| {
        let a = k as f32 * 2.399_963 + 0.004 * step as f32;
        let z = 1.0 - 2.0 * (k as f32 + 0.5) / 200.0;
        let r = (1.0 - z * z).sqrt();
        (0.3 + 0.03 * ((k * 37 % 11) as f32 / 5.0 - 1.0)) * Vec3::new(r * a.cos(), z, r * a.sin())
    };
    let test = InsideTest::PseudoNormal;
    let mut last: Vec<(u32, u32)> =
        (0..200).map(|k| (locate(&surface, &view, at(k, 0), [0, 0], 256, test).vertex, u32::MAX)).collect();
    let (mut calls, mut kept) = (0, 0);
    for step in 1..20 {
        for (k, (v, t)) in last.iter_mut().enumerate() {
            let p = at(k, step);
            let full = locate(&surface, &view, p, [*v; 2], TRACKED_WALK_STEPS, test);
            let tracked = locate_tracked(&surface, &view, &normals, p, [*v; 2], *t, test);
            // A convex body: the shortcut, where taken, is exact.
            assert_eq!(tracked.inside, full.inside, "point {k} step {step}");
            assert!((tracked.signed_distance - full.signed_distance).abs() < 1e-6, "point {k} step {step}");
            // (Within rounding of an edge either triangle names the closest point: 16 µm
            // apart at equal distances, measured.)
            assert!((tracked.closest - full.closest).norm() < 1e-4, "point {k} step {step}: {tracked:?} {full:?}");
            calls += 1;
            kept += usize::from(tracked.triangle == *t);
            (*v, *t) = (tracked.vertex, tracked.triangle);
        }
    }
    // The points drift slowly: most stay on last call's triangle.
    assert!(kept * 2 > calls, "{kept} of {calls}");
    // No normals (or the paper's test): the full classification.
    let p = at(0, 0);
    let c = locate_tracked(&surface, &view, &[], p, [last[0].0; 2], last[0].1, test);
    assert_eq!(c, locate(&surface, &view, p, [last[0].0; 2], TRACKED_WALK_STEPS, test));
}

/// Two separate balls, like two thighs: a point beside one keeps its nearest vertex
/// there as the other swings nearer, since no walk crosses from one ball to the other.
/// The refresh's grid moves it to the nearer ball at once, keeps the ball it came from
/// as the alternate, and the closest point is then the exact one; without the grid
/// (and with the landmark restarts not due) it stays on the far ball.
#[test]
fn the_refresh_finds_the_nearer_of_two_limbs_no_walk_reaches() {
    let a = uv_sphere(Vec3::new(-0.1, 0.0, 0.0), 0.08, 24, 12);
    let b = uv_sphere(Vec3::new(0.1, 0.0, 0.0), 0.08, 24, 12);
    let offset = a.positions.len() as u32;
    let legs = PolyMesh::joined(&[a, b]);
    let surface = BodySurface::new(&legs).expect("two closed balls");
    let mut oracle = Oracle::new(&surface, &legs.positions).expect("oracle");
    // Point 2 (the landmark restarts visit it on the third refresh only, phase 2 of
    // 1000): 15 mm off ball A, 25 mm off ball B.
    let points = [Vec3::new(0.0, 0.5, 0.0), Vec3::new(0.0, -0.5, 0.0), Vec3::new(-0.005, 0.0, 0.0)];
    let swung: Vec<Vec3> = legs
        .positions
        .iter()
        .enumerate()
        .map(|(v, &q)| if v < offset as usize { q } else { q - Vec3::new(0.02, 0.0, 0.0) })
        .collect();
    let nearest_ball = |cache: &NearestCache| if cache.nearest()[2] < offset { 'A' } else { 'B' };
    for exact_within_m in [0.0, CacheParams::default().exact_within_m] {
        let params = CacheParams { refresh_period: 1000, exact_within_m, ..Default::default() };
        let mut cache = NearestCache::new(points.len(), params);
        let still = BodyView::still(&legs.positions);
        cache.update(&surface, &still, &points, &mut oracle, 0);
        cache.refresh(&surface, &still, &points);
        assert_eq!(nearest_ball(&cache), 'A', "at rest ball A is nearer");
        // Ball B swings 2 cm towards the point: 5 mm away now.
        let view = BodyView::still(&swung);
        cache.update(&surface, &view, &points, &mut oracle, 1);
        cache.refresh(&surface, &view, &points);
        let c = cache.query(&surface, &view, 2, points[2]);
        if exact_within_m == 0.0 {
            assert_eq!(nearest_ball(&cache), 'A', "no walk crosses between the balls");
            assert_eq!(cache.stats().exact_fixes, 0);
        } else {
            assert_eq!(nearest_ball(&cache), 'B', "the grid finds the nearer ball");
            assert_eq!(cache.stats().exact_fixes, 1);
            oracle.refit(&swung);
            let truth = oracle.query(points[2]);
            assert!((c.closest - truth.closest).norm() < 1e-4, "{:?} vs {:?}", c.closest, truth.closest);
            // The ball it came from is kept as the alternate: moved back, A wins again.
            cache.update(&surface, &still, &points, &mut oracle, 2);
            assert_eq!(nearest_ball(&cache), 'A', "the alternate walks on ball A");
        }
    }
}

#[test]
fn a_part_that_sweeps_over_the_point_within_a_frame_is_tracked() {
    // Two balls, like thighs: the point rests 5 mm off ball A; ball B is 3 cm away at
    // the frame's refresh, then sweeps in over the substeps until the point is 3 mm
    // inside it (B's surface nearer than A's). Walks from A's vertices cannot reach B.
    let (start, n_a) = two_balls(0.095);
    let surface = BodySurface::new(&start).expect("two closed balls");
    let points = [Vec3::new(-0.015, 0.0, 0.0)];
    for other_part_within_m in [0.0, CacheParams::default().other_part_within_m] {
        let params = CacheParams { refresh_period: 1, other_part_within_m, ..Default::default() };
        let mut cache = NearestCache::new(points.len(), params);
        let mut oracle = Oracle::new(&surface, &start.positions).expect("oracle");
        let view = BodyView::still(&start.positions);
        cache.update(&surface, &view, &points, &mut oracle, 0);
        cache.refresh(&surface, &view, &points);
        assert!((cache.nearest()[0] as usize) < n_a, "ball A is nearer at the refresh");
        // Eight substeps: B's centre 0.095 → 0.062 m (its surface from 3 cm beyond the
        // point to 3 mm past it).
        let (c, truth) = close_in(&mut cache, &surface, &mut oracle, [0.095, 0.062], points[0]);
        if other_part_within_m == 0.0 {
            assert!(!c.inside, "without the third hypothesis the walks stay on ball A: {c:?}");
        } else {
            assert!(c.inside, "{c:?}");
            assert!((-c.signed_distance - truth.distance).abs() < 1e-4, "{c:?} vs {truth:?}");
        }
    }
}

#[test]
fn a_point_keeps_the_part_its_walks_lost() {
    // Ball A is coarse: a point 5 mm over it, near a vertex but 2.6 cm from it, is over
    // a face of that vertex and farther from every vertex of A than from the vertices
    // of two small fine balls, B and then C, that come within 1.5 and 1.2 cm of it. At
    // each refresh the exact nearest vertex is theirs, so the point's two hypotheses
    // move onto B, then onto C and B, and no walk leads back to A. (On the pants in
    // CMU 02_01 three parts meet at the crotch the same way.) Then A swells until the
    // point is 3 mm inside it: only the triangle of the point's last answer, on A,
    // says so.
    let a = uv_sphere(Vec3::zeros(), 0.3, 16, 8);
    let n_a = a.positions.len();
    let (p, n) = {
        let surface = BodySurface::new(&a).expect("closed");
        let on_sphere = 0.3 * Vec3::new(1.0, 0.07, 0.05).normalize();
        let c = Oracle::new(&surface, &a.positions).expect("oracle").query(on_sphere).closest;
        let n = (on_sphere - c).normalize();
        (c + 0.005 * n, n)
    };
    let t = n.cross(&Vec3::y()).normalize();
    let small = |at: Vec3| uv_sphere(at, 0.02, 32, 16);
    let far = Vec3::new(1.0, 0.0, 0.0);
    let (b_at, c_at) = (p + 0.035 * (n + t).normalize(), p + 0.032 * (n - t).normalize());
    let body_at = |a_scale: f32, b: Vec3, c: Vec3| {
        let mut swollen = a.clone();
        swollen.positions.iter_mut().for_each(|q| *q *= a_scale);
        PolyMesh::joined(&[swollen, small(b), small(c)])
    };
    let depth_in_a = 0.003;
    let plane = (p - 0.005 * n).dot(&n);
    let stages = [
        body_at(1.0, b_at + far, c_at + 2.0 * far),
        body_at(1.0, b_at, c_at + 2.0 * far),
        body_at(1.0, b_at, c_at),
        body_at((plane + 0.005 + depth_in_a) / plane, b_at, c_at),
    ];
    let surface = BodySurface::new(&stages[0]).expect("three closed balls");
    let mut cache = NearestCache::new(1, CacheParams { refresh_period: 1, ..Default::default() });
    let mut oracle = Oracle::new(&surface, &stages[0].positions).expect("oracle");
    for (k, stage) in stages.iter().enumerate() {
        let view = BodyView::still(&stage.positions);
        if k == 0 {
            cache.update(&surface, &view, &[p], &mut oracle, 0);
        } else if k < 3 {
            cache.refresh(&surface, &view, &[p]);
            assert!(cache.nearest()[0] as usize >= n_a, "stage {k}: the nearest vertex is on B or C");
        }
        let c = cache.track(&surface, &view, 0, p);
        oracle.refit(&stage.positions);
        let truth = oracle.query(p);
        let expected = if truth.inside { -truth.distance } else { truth.distance };
        assert!((c.vertex as usize) < n_a, "stage {k}: the answer is on ball A: {c:?}");
        assert!((c.signed_distance - expected).abs() < 1e-4, "stage {k}: {c:?} vs {truth:?}");
    }
    let truth = oracle.query(p);
    assert!(truth.inside && (truth.distance - depth_in_a).abs() < 5e-4, "the point ends 3 mm inside A: {truth:?}");
}

#[test]
fn a_facing_part_nearer_than_three_centimetres_is_another_part_where_parts_are_labelled() {
    // A cuff between a forearm and the hip it lies against: the point rests 5 mm off
    // ball A, ball B faces it 1.5 cm away (its nearest vertex 2 cm from A's, too near
    // to count as another part by distance), then closes in over the substeps until
    // the point is 3 mm inside it.
    let (start, n_a) = two_balls(0.08);
    let surface = BodySurface::new(&start).expect("two closed balls");
    let labels: Vec<u16> = (0..start.positions.len()).map(|v| u16::from(v >= n_a)).collect();
    let points = [Vec3::new(-0.015, 0.0, 0.0)];
    for labelled in [false, true] {
        // (A reach of 2 cm: by distance alone, B's vertices within it are all within
        // 3 cm of A's nearest vertex.)
        let params = CacheParams { refresh_period: 1, other_part_within_m: 0.02, ..Default::default() };
        let mut cache = NearestCache::new(points.len(), params);
        if labelled {
            cache.set_body_parts(labels.clone().into());
        }
        let mut oracle = Oracle::new(&surface, &start.positions).expect("oracle");
        let view = BodyView::still(&start.positions);
        cache.update(&surface, &view, &points, &mut oracle, 0);
        cache.refresh(&surface, &view, &points);
        assert!((cache.nearest()[0] as usize) < n_a, "ball A is nearer at the refresh");
        let other = cache.other_parts()[0];
        if labelled {
            assert!(other != u32::MAX && other as usize >= n_a, "ball B is the other part: {other}");
        } else {
            assert_eq!(other, u32::MAX, "B is within 3 cm: no other part without labels");
        }
        let (c, _) = close_in(&mut cache, &surface, &mut oracle, [0.08, 0.062], points[0]);
        assert_eq!(c.inside, labelled, "labelled {labelled}: {c:?}");
    }
}

#[test]
fn a_sheet_folded_onto_the_nearest_vertex_is_found_by_its_rest_distance() {
    // Skinning folds one sheet of skin onto another (a buttock over the thigh, the hip
    // crease, an arm pressed to the torso): ball B, coarse, a metre away at rest, then
    // over fine ball A, its facets passing a few millimetres outside A's surface. A
    // point resting 4 mm off A is inside B, nearer B's facet than A's surface, yet its
    // nearest vertex is A's (B's are centimetres apart) and B's triangles are around
    // none of A's. Other body parts are off, to leave the fold partners alone.
    let a = uv_sphere(Vec3::zeros(), 0.08, 96, 48);
    let n_a = a.positions.len();
    let b = |at: Vec3| uv_sphere(at, 0.0905, 12, 6);
    let rest = PolyMesh::joined(&[a.clone(), b(Vec3::new(1.0, 0.0, 0.0))]);
    let folded = PolyMesh::joined(&[a, b(Vec3::zeros())]);
    let surface = BodySurface::new(&rest).expect("two closed balls");
    let p = [0.084 * Vec3::new(1.0, 0.2, 0.1).normalize()];
    let truth_oracle = Oracle::new(&surface, &folded.positions).expect("oracle");
    let truth = truth_oracle.query(p[0]);
    assert!(truth.inside && truth.distance < 0.004, "the point is inside B, nearer its facet than A: {truth:?}");
    for folds in [false, true] {
        let mut cache = NearestCache::new(1, CacheParams { other_part_within_m: 0.0, ..Default::default() });
        if folds {
            cache.set_rest_positions(rest.positions.clone().into());
        }
        let mut oracle = Oracle::new(&surface, &rest.positions).expect("oracle");
        let (at_rest, now) = (BodyView::still(&rest.positions), BodyView::still(&folded.positions));
        cache.update(&surface, &at_rest, &p, &mut oracle, 0);
        cache.refresh(&surface, &at_rest, &p);
        // B folds over A; the second refresh is off the rotating share (one point in
        // four), so only a point resting on the skin looks for fold partners there.
        cache.update(&surface, &now, &p, &mut oracle, 1);
        cache.refresh(&surface, &now, &p);
        assert!((cache.nearest()[0] as usize) < n_a, "the nearest vertex is A's");
        let c = cache.track(&surface, &now, 0, p[0]);
        assert_eq!(c.inside, folds, "with rest positions {folds}: {c:?}");
        if folds {
            assert!((c.signed_distance + truth.distance).abs() < 1e-4, "the exact answer: {c:?} vs {truth:?}");
        }
    }
}

/// Two balls of 8 cm, like two thighs or a forearm and a hip: A centred at x = −0.1 m,
/// B at `bx`; the joined mesh and A's vertex count (B's vertices follow A's).
fn two_balls(bx: f32) -> (PolyMesh, usize) {
    let ball = |x: f32| uv_sphere(Vec3::new(x, 0.0, 0.0), 0.08, 48, 24);
    let a = ball(-0.1);
    let n_a = a.positions.len();
    (PolyMesh::joined(&[a, ball(bx)]), n_a)
}

/// Point 0 of `cache` at `p`, tracked over eight substeps while ball B of [`two_balls`]
/// moves from `bx[0]` to `bx[1]` (the first track at the start), until it is 3 mm inside
/// B: the last contact, and the exact answer there.
fn close_in(
    cache: &mut NearestCache,
    surface: &BodySurface,
    oracle: &mut Oracle,
    bx: [f32; 2],
    p: Vec3,
) -> (nuno_proximity::Contact, nuno_proximity::OracleAnswer) {
    let mut end = two_balls(bx[0]).0.positions;
    let mut c = cache.track(surface, &BodyView::still(&end), 0, p);
    for k in 1..=8 {
        end = two_balls(bx[0] + (bx[1] - bx[0]) * k as f32 / 8.0).0.positions;
        c = cache.track(surface, &BodyView::still(&end), 0, p);
    }
    oracle.refit(&end);
    let truth = oracle.query(p);
    assert!(truth.inside && (truth.distance - 0.003).abs() < 1e-3, "3 mm inside B: {truth:?}");
    (c, truth)
}
