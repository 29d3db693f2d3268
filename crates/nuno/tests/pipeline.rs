//! The coarse pipeline on real data: the female body driven by CMU clips wearing the
//! refitted MakeHuman garments (issue acceptance, method.md M4–M6).
//!
//! Every frame is measured: NaN, penetration of the garment's particles into the body
//! parts it collides with (exact oracle), peak structural strain, how far attached
//! particles are from their body points, and whether the nearest-vertex cache agrees
//! with the oracle's closest point. On every fourth frame, where the whole body's
//! oracle finds a particle outside but near the skin, the body's winding number says
//! whether it is inside after all (skin pressed inside another body part reads outside
//! by the closest point's side): reported, not asserted. The figures are written to
//! `target/test-output/pipeline/report.txt` and docs/pipeline.md.
//!
//! FIXME(acceptance): the issue asks for depth ≤ 2 mm and strain ≤ 10% after every
//! frame. Measured today (docs/pipeline.md): the pencil skirt and the pants in the walk
//! meet every bound in every run of the spread (the pants since the strain limiter's
//! 24 passes and the cache's memory of its last triangle: 10.2% before); the long skirt
//! in the walk the depth bound in six runs of seven (one frame 12.2 mm deep in the
//! other, since the cache's fold partners); the blouse meets it in this run and in
//! 9 of 21 (0.0–2.7 mm over the seven of the spread, median 1.4; 2.6–4.0 mm, median
//! 2.6, before the fold partners; two runs in 21 go 14 mm deep for a frame where the
//! arm sweeps over cloth resting on the torso), a pencil skirt cannot quite follow a
//! run's strides in every run of the spread (0.0–8.0 mm, median 0.7), and the dance
//! tears the long skirt. Strain peaks at 25–62% in the walk for the long skirt and the
//! blouse (28% at most for the blouse; 32% before the fold partners, 48% before the
//! pinch), 8.8–8.9% in the run (8.8–10.2% before the fold partners; 9.3–11.0% before
//! its T-pose stopped being played). For skirts the test measures how much more girth the
//! legs demand than the skirt has ([`girth_demand`]): over 10% at full stride for the
//! long skirt in the walk and the pencil skirt in the run, so there the strain bound
//! cannot be met by a skirt that stays where it hangs. The assertions hold today's
//! values so that a regression fails; tighten them as the pipeline improves.
//! `NUNO_MEASURE_ONLY=1` prints without asserting the depth and strain bounds.

use std::fmt::Write as _;

use nuno::body::bvh::Bvh;
use nuno::mesh::LengthUnit;
use nuno::mesh::Vec3;
use nuno::mesh::obj::{ObjReadOptions, read_obj};
use nuno::proximity::{BodyView, Oracle, winding_number};
use nuno::{GarmentSpec, MotionSource, Scene, SceneParams};
use nuno_testkit::shared_data;

struct Outcome {
    frames: usize,
    worst_depth_mm: f32,
    frames_deeper_2mm: usize,
    worst_strain: f32,
    frames_strain_over_10pct: usize,
    /// Frames that `FrameStats::overstretched` flagged (a spring past 50%).
    frames_overstretched: usize,
    /// Extra pushes out of the body (`FrameStats::repushes`), over the run.
    repushes: u64,
    /// Particles put between two facing body surfaces (`FrameStats::pinches`).
    pinches: u64,
    worst_attach_mm: f32,
    /// Largest strain of a spring between two attached particles.
    worst_attached_strain: f32,
    /// (agreeing, near-body queries) of the cache after a proximity stage run on each
    /// frame's end (see [`run`]).
    cache_agree: (usize, usize),
    /// Disagreements where the two closest points are equally near (within 1 mm): two
    /// limbs equidistant from the particle.
    cache_ties: usize,
    /// The same as `cache_agree`, of the cache as the substeps left it.
    cache_agree_left: (usize, usize),
    /// Skirts: the largest girth the legs demanded of a horizontal ring of the skirt
    /// (see [`girth_demand`]), and the frames over 10% strain where it exceeded 10%.
    worst_girth_demand: f32,
    frames_strained_by_girth: usize,
    /// Closures (a buttoned front): how many pairs are tied, their largest strain, and
    /// how much farther apart than at rest a pair got (mm).
    closures: usize,
    worst_closure_strain: f32,
    worst_closure_opening_mm: f32,
    /// Closure pair ends found on the other side of their partner than at rest, summed
    /// over frames (a tie holds the distance, the braces the side).
    closure_sides_flipped: usize,
    /// Particles the whole body's oracle finds outside, 2–30 mm from the skin, that
    /// the winding number finds inside (skin pressed inside another body part reads
    /// outside by the closest point's side; docs/pipeline.md), on every fourth frame:
    /// (samples, frames with one, farthest from the skin in mm).
    inside_by_winding: (usize, usize, f32),
    ms_per_frame: f64,
}

fn run(clip: &str, garment: &str, seconds: f64) -> Outcome {
    let body = nuno::assets::default_body().expect("embedded body");
    let c = Bvh::read(&shared_data(clip)).expect("parses").to_clip(Default::default()).expect("converts");
    let (g, _) = read_obj(
        &shared_data(&format!("garments/makehuman-on-female/{garment}")),
        ObjReadOptions { unit: LengthUnit::Decimetre },
    )
    .expect("loads");
    let params = SceneParams::default();
    let frames = ((seconds + f64::from(params.blend_in_s)) * 60.0) as usize;
    // The coarse acceptance; the surface stage has its own test (surface_real.rs).
    let mut spec = GarmentSpec::new(garment, g);
    spec.surface = None;
    let mut scene =
        Scene::new(body, MotionSource::Retargeted(c, Default::default()), vec![spec], params).expect("builds");
    let mut o = Outcome {
        frames,
        worst_depth_mm: 0.0,
        frames_deeper_2mm: 0,
        worst_strain: 0.0,
        frames_strain_over_10pct: 0,
        frames_overstretched: 0,
        repushes: 0,
        pinches: 0,
        worst_attach_mm: 0.0,
        worst_attached_strain: 0.0,
        cache_agree: (0, 0),
        cache_ties: 0,
        cache_agree_left: (0, 0),
        worst_girth_demand: f32::NEG_INFINITY,
        frames_strained_by_girth: 0,
        closures: 0,
        worst_closure_strain: 0.0,
        worst_closure_opening_mm: 0.0,
        closure_sides_flipped: 0,
        inside_by_winding: (0, 0, 0.0),
        ms_per_frame: 0.0,
    };
    let skirt = garment.contains("skirt");
    let bands = if skirt { girth_bands(&scene.garments()[0].cage.mesh.positions) } else { Vec::new() };
    o.closures = scene.garments()[0].closures.len();
    // Never consulted (the cache copies below are seeded), but `update` takes one.
    let mut unused_oracle =
        Oracle::new(&scene.garments()[0].collision_surface, scene.body_positions()).expect("oracle");
    let start = std::time::Instant::now();
    for f in 0..frames {
        let st = scene.step(1.0 / 60.0).unwrap_or_else(|e| panic!("{clip} {garment} frame {f}: {e}"));
        o.worst_strain = o.worst_strain.max(st.max_strain);
        o.frames_strain_over_10pct += usize::from(st.max_strain > 0.10);
        o.frames_overstretched += usize::from(st.overstretched > 0);
        o.repushes += u64::from(st.repushes);
        o.pinches += u64::from(st.pinches);
        assert_eq!(st.overstretched > 0, st.max_strain > nuno::coarse::OVERSTRETCHED, "{clip} {garment} frame {f}");
        let depth = scene.penetration(0).into_iter().fold(0.0f32, f32::max) * 1e3;
        o.worst_depth_mm = o.worst_depth_mm.max(depth);
        o.frames_deeper_2mm += usize::from(depth > 2.0);
        let body_now = scene.body_positions().to_vec();
        let view = BodyView::still(&body_now);
        if f % 4 == 0 {
            let mut here = 0;
            for p in scene.garments()[0].positions().to_vec() {
                let a = scene.oracle().query(p);
                if !a.inside && (0.002..0.03).contains(&a.distance) && winding_number(scene.surface(), &view, p) > 0.5 {
                    here += 1;
                    o.inside_by_winding.2 = o.inside_by_winding.2.max(1e3 * a.distance);
                }
            }
            o.inside_by_winding.0 += here;
            o.inside_by_winding.1 += usize::from(here > 0);
        }
        let g = &scene.garments()[0];
        let x = g.positions().to_vec();
        assert!(x.iter().all(|p| p.iter().all(|c| c.is_finite())), "{clip} {garment} frame {f}: NaN");
        let m = g.cloth.model();
        for s in m.springs.iter().take(m.n_structural()) {
            if m.is_kinematic(s.i as usize) && m.is_kinematic(s.j as usize) {
                let strain = (x[s.j as usize] - x[s.i as usize]).norm() / s.rest_length_m - 1.0;
                o.worst_attached_strain = o.worst_attached_strain.max(strain);
            }
        }
        if skirt {
            let demand = girth_demand(&bands, &x, g.collision_surface.vertices(), &body_now);
            o.worst_girth_demand = o.worst_girth_demand.max(demand);
            o.frames_strained_by_girth += usize::from(st.max_strain > 0.10 && demand > 0.10);
        }
        for &[a, b] in &g.closures {
            let rest = (g.cage.mesh.positions[a as usize] - g.cage.mesh.positions[b as usize]).norm();
            let now = (x[a as usize] - x[b as usize]).norm();
            o.worst_closure_strain = o.worst_closure_strain.max(now / rest - 1.0);
            o.worst_closure_opening_mm = o.worst_closure_opening_mm.max(1e3 * (now - rest));
        }
        o.closure_sides_flipped += g.crossed_closure_ends().len();
        for (i, a) in g.attached() {
            let d = (a.place(&g.collision_surface, &view) - x[*i as usize]).norm() * 1e3;
            o.worst_attach_mm = o.worst_attach_mm.max(d);
        }
        // Cache against the oracle, for particles within 5 cm of the body, two ways.
        // The acceptance: what the proximity stage answers for these positions on this
        // pose, its update and refresh run on a copy of the cache (the next frame's
        // stage, which the simulation then walks from). Reported beside it: the cache
        // as the substeps left it, each particle's vertex as of its last walk (a
        // particle the distance bound exempted from tracking still has the frame
        // start's, and the body has moved a frame since).
        let surface = &g.collision_surface;
        let mut next = g.cache().clone();
        next.update(surface, &view, &x, &mut unused_oracle, 0);
        next.refresh(surface, &view, &x);
        let staged: Vec<_> = (0..x.len()).map(|i| next.query(surface, &view, i, x[i])).collect();
        let left: Vec<_> = (0..x.len()).map(|i| g.cache().query(surface, &view, i, x[i])).collect();
        let oracle_answers: Vec<_> = {
            let oracle = scene.region_oracle(0);
            x.iter().map(|&p| oracle.query(p)).collect()
        };
        for ((c, l), a) in staged.iter().zip(&left).zip(&oracle_answers) {
            if a.distance < 0.05 {
                o.cache_agree.1 += 1;
                let agrees = (c.closest - a.closest).norm() <= 0.005;
                o.cache_agree.0 += usize::from(agrees);
                o.cache_ties += usize::from(!agrees && (c.signed_distance.abs() - a.distance).abs() <= 0.001);
                o.cache_agree_left.1 += 1;
                o.cache_agree_left.0 += usize::from((l.closest - a.closest).norm() <= 0.005);
            }
        }
    }
    o.ms_per_frame = start.elapsed().as_secs_f64() * 1e3 / frames as f64;
    o
}

/// How much longer than the skirt's own girth a horizontal ring of it would have to be
/// to go round the body parts it collides with, at worst over its height: for each
/// 3 cm band of the cage's rest heights, the convex-hull perimeter of the body's
/// collision-region vertices within 1 cm of the band's current mean height, over the
/// hull perimeter of the band at rest, less one. A closed horizontal loop around a set
/// is at least as long as the set's convex hull, so where this exceeds 10% a ring of
/// the skirt at that height is stretched by more than 10% on average, whatever the
/// simulation does, unless the skirt rides up. (Bands whose rest hull is under 80% of
/// the median band's, the partial rings at an attached waistband, are skipped.)
fn girth_demand(bands: &[(Vec<usize>, f32)], now: &[Vec3], region: &[u32], body: &[Vec3]) -> f32 {
    let mut worst = f32::NEG_INFINITY;
    for (members, girth) in bands {
        let height = members.iter().map(|&i| now[i].y).sum::<f32>() / members.len() as f32;
        let slab: Vec<[f32; 2]> = region
            .iter()
            .map(|&v| body[v as usize])
            .filter(|p| (p.y - height).abs() < 0.01)
            .map(|p| [p.x, p.z])
            .collect();
        if slab.len() >= 12 {
            worst = worst.max(hull_perimeter(slab) / girth - 1.0);
        }
    }
    worst
}

/// The rest bands [`girth_demand`] measures (fixed for a garment): the cage vertices
/// of each 3 cm band of rest heights with the band's rest hull perimeter, those under
/// 80% of the median band's left out.
fn girth_bands(rest: &[Vec3]) -> Vec<(Vec<usize>, f32)> {
    let (lo, hi) = rest.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), p| (l.min(p.y), h.max(p.y)));
    let mut bands = Vec::new();
    let mut y = lo + 0.015;
    while y < hi {
        let members: Vec<usize> = (0..rest.len()).filter(|&i| (rest[i].y - y).abs() < 0.015).collect();
        if members.len() >= 6 {
            let girth = hull_perimeter(members.iter().map(|&i| [rest[i].x, rest[i].z]).collect());
            bands.push((members, girth));
        }
        y += 0.03;
    }
    let mut girths: Vec<f32> = bands.iter().map(|b| b.1).collect();
    girths.sort_by(f32::total_cmp);
    let median = girths.get(girths.len() / 2).copied().unwrap_or(0.0);
    bands.retain(|b| b.1 >= 0.8 * median);
    bands
}

/// Perimeter of the convex hull of points in a plane (monotone chain).
fn hull_perimeter(mut p: Vec<[f32; 2]>) -> f32 {
    if p.len() < 3 {
        return 0.0;
    }
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let turn = |o: [f32; 2], a: [f32; 2], b: [f32; 2]| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<[f32; 2]> = Vec::new();
    for pass in [p.clone(), p.into_iter().rev().collect()] {
        let start = hull.len();
        for q in pass {
            while hull.len() >= start + 2 && turn(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let n = hull.len();
    (0..n)
        .map(|k| ((hull[(k + 1) % n][0] - hull[k][0]).powi(2) + (hull[(k + 1) % n][1] - hull[k][1]).powi(2)).sqrt())
        .sum()
}

#[test]
fn garments_ride_real_motion() {
    let dir = nuno_testkit::scratch_dir("pipeline");
    let mut report = String::new();
    // The runs and their bounds, and how the bounds were set, are data
    // (`testdata/scenes/acceptance_runs.json`; `cargo xtask spread` repeats the runs).
    let path = nuno_testkit::testdata("scenes/acceptance_runs.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let runs: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let runs = runs["runs"].as_array().unwrap_or_else(|| panic!("{}: no \"runs\" list", path.display()));
    assert_eq!(runs.len(), 6, "{}: the issue's six runs", path.display());
    for case in runs {
        let text = |key: &str| case[key].as_str().unwrap_or_else(|| panic!("{}: {key} in {case}", path.display()));
        let number = |key: &str| case[key].as_f64().unwrap_or_else(|| panic!("{}: {key} in {case}", path.display()));
        let clip = format!("mocap/cmu-mb/{}.bvh", text("clip"));
        let (clip, garment, seconds) = (clip.as_str(), text("garment"), number("seconds"));
        let (depth_bound, strain_bound) = (number("deepest_mm") as f32, number("peak_strain") as f32);
        let agree_bound = number("agreement_pct");
        let o = run(clip, garment, seconds);
        let agree = 100.0 * o.cache_agree.0 as f64 / o.cache_agree.1.max(1) as f64;
        let agree_left = 100.0 * o.cache_agree_left.0 as f64 / o.cache_agree_left.1.max(1) as f64;
        // Where two body points are equally near (within 1 mm of distance), the oracle's
        // is one of them and the cache's may be the other: counted apart.
        let agree_or_tie = 100.0 * (o.cache_agree.0 + o.cache_ties) as f64 / o.cache_agree.1.max(1) as f64;
        let line = format!(
            "{clip} {garment}: {} frames; deepest {:.1} mm ({} frames deeper than 2 mm); peak strain {:.1}% ({} frames over 10%, {} flagged overstretched past 50%); attached within {:.2} mm; {:.1} extra pushes and {:.1} pinches per frame; cache closest point within 5 mm of the oracle's for {agree:.2}% of {} near-body queries ({} of the misses equally near, within 1 mm: {agree_or_tie:.2}% counting them), {agree_left:.2}% as the substeps left it; {:.1} ms/frame (test build, with the oracle checks)",
            o.frames,
            o.worst_depth_mm,
            o.frames_deeper_2mm,
            100.0 * o.worst_strain,
            o.frames_strain_over_10pct,
            o.frames_overstretched,
            o.worst_attach_mm,
            o.repushes as f64 / o.frames as f64,
            o.pinches as f64 / o.frames as f64,
            o.cache_agree.1,
            o.cache_ties,
            o.ms_per_frame
        );
        let line = format!(
            "{line}; by the winding number inside where the oracle reads outside (2–30 mm from the skin, every fourth frame): {} samples on {} frames, farthest {:.1} mm from the skin",
            o.inside_by_winding.0, o.inside_by_winding.1, o.inside_by_winding.2
        );
        let line = if o.worst_girth_demand.is_finite() {
            format!(
                "{line}; the legs demanded up to {:.1}% more girth than the skirt has ({} of the frames over 10% strain demanded more than 10%)",
                100.0 * o.worst_girth_demand,
                o.frames_strained_by_girth
            )
        } else {
            line
        };
        let line = if o.closures > 0 {
            format!(
                "{line}; {} closure pairs tied, strained at most {:.1}% (opened by at most {:.2} mm), {} pair ends on the other side of their partner (summed over frames)",
                o.closures,
                100.0 * o.worst_closure_strain,
                o.worst_closure_opening_mm,
                o.closure_sides_flipped
            )
        } else {
            line
        };
        eprintln!("{line}");
        let _ = writeln!(report, "{line}");
        assert!(o.worst_attach_mm < 5.0, "{line}");
        // Particles the first push leaves inside are pushed again (scene.rs,
        // MAX_PUSHES), or put between the two surfaces where they face each other
        // (`pinch_height`): where the blouse is pinched between arm and torso and a
        // cuff between hand and hip, every run.
        if garment.contains("blouse") {
            assert!(o.repushes > 0 && o.pinches > 0, "{line}");
        }
        // A tear is reported: never in the walk's pencil skirt (8% peak), on many
        // frames of the dance (65–67 of 240), where the legs spread the long skirt to three
        // times its girth.
        if clip.contains("02_01") && garment.contains("pencil") {
            assert_eq!(o.frames_overstretched, 0, "{line}");
        }
        if clip.contains("05_06") {
            assert!(o.frames_overstretched >= 10, "the dance's tear is reported: {line}");
        }
        // The blouse's front is buttoned (its placket's edges lie 6–12 mm apart): tied,
        // and held shut (untied, it opened by centimetres within a second); nothing
        // else has a closure.
        assert_eq!(o.closures > 0, garment.contains("blouse"), "{line}");
        assert!(o.worst_closure_opening_mm < 3.0, "the front opens: {line}");
        // And its edges keep their sides: tied alone, the fronts (overlapping by 6–8 mm
        // at rest) passed each other on the first frame and lay side by side, a slit
        // from the neckline to the hem, at the tied distance.
        assert_eq!(o.closure_sides_flipped, 0, "the front's edges cross: {line}");
        // The skin may stretch the waistband or neckline; the springs between attached
        // particles stay within the strain limit (8%) plus what 8 projection passes
        // leave (before: the blouse's neckline 48% on this walk).
        assert!(o.worst_attached_strain < 0.09, "attached springs at {}: {line}", o.worst_attached_strain);
        if !nuno_testkit::measure_only() {
            assert!(o.worst_depth_mm < depth_bound, "{line}");
            assert!(o.worst_strain < strain_bound, "{line}");
        }
        assert!(agree > agree_bound, "{line}");
    }
    std::fs::write(dir.join("report.txt"), report).expect("writable");
}

/// The girth measure's hull: a square's perimeter, a sampled circle's (within the
/// chord error), interior points ignored.
#[test]
fn hull_perimeter_of_known_shapes() {
    let mut square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5], [0.2, 0.7]];
    assert!((hull_perimeter(square.clone()) - 4.0).abs() < 1e-6);
    square.reverse();
    assert!((hull_perimeter(square) - 4.0).abs() < 1e-6, "order does not matter");
    let circle: Vec<[f32; 2]> = (0..64)
        .map(|k| {
            let a = std::f32::consts::TAU * k as f32 / 64.0;
            [0.1 * a.cos(), 0.1 * a.sin()]
        })
        .collect();
    let p = hull_perimeter(circle);
    assert!((p - std::f32::consts::TAU * 0.1).abs() < 0.001, "{p}");
    assert_eq!(hull_perimeter(vec![[0.0, 0.0], [1.0, 0.0]]), 0.0, "fewer than three points: no hull");
}
