//! The cache against the exact oracle on real poses of the real body.
//!
//! Query points ride with the body: each sits at a fixed offset (−3 to +3 cm along the
//! normal, up to 1 cm across) from every third body vertex, 1/60 s after 1/60 s of real
//! clips, so the cache follows them by walking as it would in the pipeline (which walks
//! every substep, so less far). Points within 1 mm of the surface are left out of the
//! side statistics: there the side is rounding, not a verdict.

use nuno_body::BodyPoser;
use nuno_body::motion::Playback;
use nuno_body::retarget::{RetargetOptions, Retargeter};
use nuno_proximity::{
    BodySurface, BodyView, CacheParams, InsideTest, NearestCache, Oracle, TRACKED_WALK_STEPS, Vec3, locate,
    locate_tracked, triangle_normals,
};

struct Rates {
    queries: usize,
    near: usize,
    wrong_side_paper: usize,
    wrong_side_pseudo: usize,
    wrong_side_paper_near: usize,
    wrong_side_pseudo_near: usize,
    closest_within_5mm: usize,
    worst_closest_m: f32,
    reseeds: u64,
    landmark_fixes: u64,
    /// (queries, closest within 5 mm, wrong side, distance within 1 mm) for: outside,
    /// ≤ 5 mm inside, deeper.
    bands: [(usize, usize, usize, usize); 3],
    /// `locate_tracked` (from last frame's triangle) against `locate` from the same
    /// start: (queries, same triangle as last frame, distance off by > 0.1 mm, by
    /// > 1 mm, other side, nearer than the full answer).
    tracked: (usize, usize, usize, usize, usize, usize),
}

fn measure(clip_file: &str, frames: std::ops::Range<usize>, step: usize, period: u32) -> Rates {
    let body = nuno_body::format::read(&nuno_testkit::testdata("body/female.nbody")).expect("default body");
    let clip = nuno_body::bvh::Bvh::read(&nuno_testkit::shared_data(clip_file))
        .expect("parses")
        .to_clip(Default::default())
        .expect("converts");
    let mut r = Retargeter::new(&body, &clip, RetargetOptions::default()).expect("maps");
    let surface = BodySurface::new(&body.skin.rest).expect("closed body");
    let mut poser = BodyPoser::default();
    let mut pose = body.skeleton.rest_pose();
    // Deterministic pseudo-random offsets per body vertex (every 3rd vertex).
    let samples: Vec<(u32, f32, f32, f32)> = (0..body.skin.rest.n_vertices() as u32)
        .step_by(3)
        .map(|v| {
            let h = |k: u32| {
                ((v.wrapping_mul(2_654_435_761).wrapping_add(k.wrapping_mul(40_503))) % 10_000) as f32 / 10_000.0
            };
            (v, 0.06 * h(1) - 0.03, 0.02 * h(2) - 0.01, 0.02 * h(3) - 0.01)
        })
        .collect();
    let mut points = vec![Vec3::zeros(); samples.len()];
    let mut paper =
        NearestCache::new(points.len(), CacheParams { inside_test: InsideTest::BehindAllFaces, ..Default::default() });
    // The cache as the pipeline runs it: with the body's rest positions, for its fold
    // partners (`CacheParams::fold_ratio`).
    let mut pseudo = NearestCache::new(points.len(), CacheParams { refresh_period: period, ..Default::default() });
    pseudo.set_rest_positions(body.skin.rest.positions.clone().into());
    let mut oracle: Option<Oracle> = None;
    let mut rates = Rates {
        queries: 0,
        near: 0,
        wrong_side_paper: 0,
        wrong_side_pseudo: 0,
        wrong_side_paper_near: 0,
        wrong_side_pseudo_near: 0,
        closest_within_5mm: 0,
        worst_closest_m: 0.0,
        reseeds: 0,
        landmark_fixes: 0,
        bands: [(0, 0, 0, 0); 3],
        tracked: (0, 0, 0, 0, 0, 0),
    };
    let mut last_triangle = vec![u32::MAX; points.len()];
    let mut normals = Vec::new();
    for (epoch, f) in frames.step_by(step).enumerate() {
        r.pose_at(&clip, f as f64 * clip.frame_time_s(), Playback::Clamp, &mut pose);
        poser.pose(&body, &pose);
        let pos = poser.positions();
        let nrm = poser.normals();
        for (p, &(v, dn, dt1, dt2)) in points.iter_mut().zip(&samples) {
            let n = nrm[v as usize];
            let t1 = n.cross(&Vec3::y()).try_normalize(1e-6).unwrap_or_else(Vec3::x);
            let t2 = n.cross(&t1);
            *p = pos[v as usize] + dn * n + dt1 * t1 + dt2 * t2;
        }
        let o = match oracle.as_mut() {
            Some(o) => o,
            None => oracle.insert(Oracle::new(&surface, pos).expect("oracle")),
        };
        o.refit(pos);
        let view = BodyView::still(pos);
        triangle_normals(&surface, &view, &mut normals);
        paper.update(&surface, &view, &points, o, epoch as u64 + 1_000_000);
        pseudo.update(&surface, &view, &points, o, epoch as u64 + 1_000_000);
        paper.refresh(&surface, &view, &points);
        pseudo.refresh(&surface, &view, &points);
        for (i, &p) in points.iter().enumerate() {
            let start = pseudo.nearest()[i];
            let full = locate(&surface, &view, p, [start; 2], TRACKED_WALK_STEPS, InsideTest::PseudoNormal);
            let tracked =
                locate_tracked(&surface, &view, &normals, p, [start; 2], last_triangle[i], InsideTest::PseudoNormal);
            let t = &mut rates.tracked;
            t.0 += 1;
            t.1 += usize::from(tracked.triangle == last_triangle[i]);
            let off = (tracked.signed_distance - full.signed_distance).abs();
            t.2 += usize::from(off > 1e-4);
            t.3 += usize::from(off > 1e-3);
            t.4 += usize::from(tracked.inside != full.inside);
            t.5 += usize::from(tracked.signed_distance.abs() < full.signed_distance.abs() - 1e-6);
            last_triangle[i] = tracked.triangle;
            let truth = o.query(p);
            if tracked.inside != full.inside {
                eprintln!(
                    "SIDE truth {} {:.4} tracked {:.4} full {:.4}",
                    truth.inside, truth.distance, tracked.signed_distance, full.signed_distance
                );
            }
            let a = paper.query(&surface, &view, i, p);
            let b = pseudo.query(&surface, &view, i, p);
            // Within 1 mm of the surface the side is a matter of rounding, not a verdict.
            if truth.distance < 0.001 {
                continue;
            }
            let near = truth.distance < 0.01;
            rates.queries += 1;
            rates.near += usize::from(near);
            rates.wrong_side_paper += usize::from(a.inside != truth.inside);
            rates.wrong_side_pseudo += usize::from(b.inside != truth.inside);
            rates.wrong_side_paper_near += usize::from(near && a.inside != truth.inside);
            rates.wrong_side_pseudo_near += usize::from(near && b.inside != truth.inside);
            let dc = (b.closest - truth.closest).norm();
            let band = if !truth.inside {
                0
            } else if truth.distance <= 0.005 {
                1
            } else {
                2
            };
            rates.bands[band].0 += 1;
            rates.bands[band].1 += usize::from(dc <= 0.005);
            rates.bands[band].2 += usize::from(b.inside != truth.inside);
            rates.bands[band].3 += usize::from((b.signed_distance.abs() - truth.distance).abs() <= 0.001);
            rates.closest_within_5mm += usize::from(dc <= 0.005);
            rates.worst_closest_m = rates.worst_closest_m.max(dc);
        }
    }
    rates.reseeds = pseudo.stats().reseeds;
    rates.landmark_fixes = pseudo.stats().landmark_fixes;
    rates
}

#[test]
fn cache_agrees_with_the_oracle_on_real_poses() {
    for (clip, frames) in
        [("mocap/cmu-mb/02_01.bvh", 0..343), ("mocap/cmu-mb/05_06.bvh", 0..885), ("mocap/cmu-mb/09_11.bvh", 0..166)]
    {
        // One update per 1/60 s frame (every second capture frame); the pipeline updates
        // every substep, so it moves the body far less between walks.
        let r = measure(clip, frames, 2, CacheParams::default().refresh_period);
        let pct = |x: usize, n: usize| 100.0 * x as f64 / n.max(1) as f64;
        eprintln!(
            "{clip}: {} queries ({} within 1 cm); wrong side: paper {:.3}% (near {:.3}%), pseudo-normal {:.3}% (near {:.3}%); closest point within 5 mm: {:.3}% (worst {:.1} mm); re-seeds {}, landmark fixes {}",
            r.queries,
            r.near,
            pct(r.wrong_side_paper, r.queries),
            pct(r.wrong_side_paper_near, r.near),
            pct(r.wrong_side_pseudo, r.queries),
            pct(r.wrong_side_pseudo_near, r.near),
            pct(r.closest_within_5mm, r.queries),
            1e3 * r.worst_closest_m,
            r.reseeds,
            r.landmark_fixes
        );
        for (name, (n, ok, wrong, dist_ok)) in ["outside", "≤5 mm inside", ">5 mm inside"].iter().zip(r.bands) {
            eprintln!(
                "    {name:>13}: {n} queries, closest point within 5 mm {:.3}%, distance within 1 mm {:.3}%, wrong side {:.3}%",
                pct(ok, n),
                pct(dist_ok, n),
                pct(wrong, n)
            );
        }
        // Measured (docs/proximity.md): the pseudo-normal test has 2.0–3.8% of the
        // paper's wrong-side rate with the fold partners (5–15% without them); the
        // closest point is within 5 mm of the oracle's for 99.82–99.88% of this
        // adversarial set (points 0–3 cm off every body vertex, many between body
        // parts; 99.74–99.80% without the fold partners, 95.4–97.6% with walks and
        // landmark restarts alone), and the distance within 1 mm for 99.96–99.98% of
        // the points outside (99.80–99.96%; 96.2–97.9%). Without the fold partners the
        // walk (02_01) fails each of the three bounds below.
        assert!(
            10 * r.wrong_side_pseudo <= r.wrong_side_paper,
            "pseudo-normal test: {} vs paper {}",
            r.wrong_side_pseudo,
            r.wrong_side_paper
        );
        let (n, same, off_01, off_1, side, nearer) = r.tracked;
        eprintln!(
            "    tracked triangle: {n} queries, on last frame's triangle {:.1}%; off the full answer by > 0.1 mm {:.3}%, by > 1 mm {:.3}%; other side {side}, nearer {nearer}",
            pct(same, n),
            pct(off_01, n),
            pct(off_1, n)
        );
        // Taken only where the point is in front of every plane around the vertex, the
        // tracked triangle's answer has the full one's side; it is one of the fan's, so
        // never nearer; it is longer where the fan is not convex (measured: 0.4–0.7%
        // by over 0.1 mm, 0.01–0.04% by over 1 mm).
        assert_eq!((side, nearer), (0, 0), "{clip}: tracked answers of the other side or nearer (of {n})");
        assert!(off_01 * 100 <= n && off_1 * 2000 <= n, "{clip}: tracked answers off the full one: {:?}", r.tracked);
        let (n, _, _, dist_ok) = r.bands[0];
        assert!(dist_ok as f64 >= 0.999 * n as f64, "{clip}: outside distance within 1 mm for only {dist_ok} of {n}");
        assert!(
            r.closest_within_5mm as f64 >= 0.9975 * r.queries as f64,
            "{clip}: closest point within 5 mm for only {} of {}",
            r.closest_within_5mm,
            r.queries
        );
    }
}
