//! The surface stage on real data (issue 5, scene 4): the long skirt, the pants and the
//! blouse on the female body, driven by CMU 02_01 (walk) and 05_06 (dance).
//!
//! Every other frame the exact oracle measures how deep the *detail* vertices are
//! inside the body parts the garment collides with; every frame: no NaN, the largest
//! wrinkle height, the surface length along compressed coarse edges against the
//! cloth's rest length, and flicker (mean change of the shading normal, in degrees,
//! where the coarse cloth is still, and where it moves rigidly with that motion taken
//! out). Figures go to
//! `target/test-output/surface_real/report.txt` and docs/surface.md. The depth and
//! length assertions hold today's figures with slack (`NUNO_MEASURE_ONLY=1` prints
//! without asserting them); NaN and unbounded heights always fail.

use std::fmt::Write as _;

use nuno::body::bvh::Bvh;
use nuno::mesh::LengthUnit;
use nuno::mesh::Vec3;
use nuno::mesh::obj::{ObjReadOptions, read_obj};
use nuno::{GarmentSpec, MotionSource, Scene, SceneParams};
use nuno_testkit::shared_data;

#[derive(Debug, Default)]
struct Outcome {
    frames: usize,
    detail_vertices: usize,
    worst_depth_mm: f32,
    frames_deeper_2mm: usize,
    /// (detail vertices deeper than 2 mm, detail vertices checked), over checked frames.
    samples_deeper_2mm: (usize, usize),
    coarse_worst_depth_mm: f32,
    max_height_mm: f32,
    compressed_edges: usize,
    compressed_within_5pct: usize,
    flicker_deg: (f64, usize),
    /// The same where a coarse triangle moved rigidly with its corners' neighbours (each
    /// within 1 mm of its place under the triangle's rotation and translation), the
    /// rotation taken out of the normals: summed degrees, samples.
    rigid_flicker_deg: (f64, usize),
    tested_fraction: (usize, usize),
    /// Detail triangles folded over their PN base, summed over frames, and the most in
    /// one frame.
    folded: (usize, usize),
    /// Triangles the fold guard lowered, summed over frames.
    unfolded: usize,
    /// Detail vertices pushed out of the body by the final check, and pushes the
    /// probe's second opinion decided, summed over frames.
    pushes: (usize, usize),
}

fn run(clip: &str, garment: &str, seconds: f64) -> Outcome {
    let body = nuno::assets::default_body().expect("embedded body");
    let c = Bvh::read(&shared_data(clip)).expect("parses").to_clip(Default::default()).expect("converts");
    let path = shared_data(&format!("garments/makehuman-on-female/{garment}"));
    let (g, _) = read_obj(&path, ObjReadOptions { unit: LengthUnit::Decimetre }).expect("loads");
    let params = SceneParams::default();
    let frames = ((seconds + f64::from(params.blend_in_s)) * 60.0) as usize;
    let mut scene =
        Scene::new(body, MotionSource::Retargeted(c, Default::default()), vec![GarmentSpec::new(garment, g)], params)
            .expect("builds");
    let mut o = Outcome { frames, ..Default::default() };
    let mut last_normals: Vec<Vec3> = Vec::new();
    let mut last_coarse: Vec<Vec3> = Vec::new();
    // The coarse vertices next to each coarse vertex: a patch's PN normals depend on
    // its corners' neighbours, so a region is rigid only with them.
    let mut coarse_ring: Vec<Vec<u32>> = Vec::new();
    for f in 0..frames {
        scene.step(1.0 / 60.0).unwrap_or_else(|e| panic!("{clip} {garment} frame {f}: {e}"));
        let gm = &scene.garments()[0];
        let ds = gm.detail_surface().expect("surface on by default");
        let tess = ds.tessellation();
        o.detail_vertices = tess.n_detail();
        if coarse_ring.is_empty() {
            coarse_ring = vec![Vec::new(); tess.n_coarse()];
            for &[a, b] in tess.edges() {
                coarse_ring[a as usize].push(b);
                coarse_ring[b as usize].push(a);
            }
        }
        assert!(
            ds.positions().iter().chain(ds.normals()).all(|p| p.iter().all(|c| c.is_finite())),
            "{clip} {garment} frame {f}: non-finite detail surface"
        );
        let r = gm.surface_report;
        o.max_height_mm = o.max_height_mm.max(1e3 * r.wrinkle.max_height_m);
        o.tested_fraction.0 += r.penetration.vertices_tested;
        o.tested_fraction.1 += r.penetration.vertices;
        let folded = nuno::wrinkle::folded_triangles(tess, ds.pn(), ds.positions());
        o.folded = (o.folded.0 + folded, o.folded.1.max(folded));
        o.unfolded += r.wrinkle.unfolded;
        o.pushes = (o.pushes.0 + r.clearance.pushed, o.pushes.1 + r.clearance.second_opinions);
        // Length along compressed coarse edges: those whose PN arc (the surface before
        // wrinkles) is 3% or more under the rest arc; the wrinkled surface should bring
        // it back within 5%.
        let x = gm.positions().to_vec();
        let (within, compressed) = ds.compressed_edge_lengths(0.03, 0.05);
        o.compressed_edges += compressed;
        o.compressed_within_5pct += within;
        // Flicker where the coarse cloth is still (corners moved < 1 mm this frame), and
        // where it moved rigidly (that rotation taken out of last frame's normals).
        if !last_normals.is_empty() {
            let angle = |n0: Vec3, n1: Vec3| f64::from(n0.dot(&n1).clamp(-1.0, 1.0).acos().to_degrees());
            for (t, tri) in tess.triangles().iter().enumerate() {
                let still = tri.iter().all(|&v| (x[v as usize] - last_coarse[v as usize]).norm() <= 1e-3);
                let [a, b, c] = tri.map(|v| v as usize);
                let ring = tri.iter().flat_map(|&v| &coarse_ring[v as usize]).map(|&v| v as usize);
                let rigid = rigid_motion([a, b, c], ring, &last_coarse, &x);
                for &d in tess.triangle_grid(t) {
                    let (n0, n1) = (last_normals[d as usize], ds.normals()[d as usize]);
                    if still {
                        o.flicker_deg.0 += angle(n0, n1);
                        o.flicker_deg.1 += 1;
                    }
                    if let Some(r) = &rigid {
                        o.rigid_flicker_deg.0 += angle(r.apply(n0), n1);
                        o.rigid_flicker_deg.1 += 1;
                    }
                }
            }
        }
        last_normals = ds.normals().to_vec();
        last_coarse = x;
        if f % 2 == 1 {
            let depths = scene.detail_penetration(0);
            let depth = depths.iter().copied().fold(0.0f32, f32::max);
            o.samples_deeper_2mm.0 += depths.iter().filter(|&&d| d > 0.002).count();
            o.samples_deeper_2mm.1 += depths.len();
            o.worst_depth_mm = o.worst_depth_mm.max(1e3 * depth);
            o.frames_deeper_2mm += usize::from(depth > 0.002);
            let coarse = scene.penetration(0).into_iter().fold(0.0f32, f32::max);
            o.coarse_worst_depth_mm = o.coarse_worst_depth_mm.max(1e3 * coarse);
        }
    }
    o
}

/// The rotation that carries coarse triangle `tri` from `before` to `now` with its
/// shape kept, and the vertices of `ring` with it (each within 1 mm of where that
/// rotation and the triangle centroids' translation put it), as the triangle's
/// orthonormal frames; `None` for a degenerate triangle or a region that deformed.
fn rigid_motion(tri: [usize; 3], ring: impl Iterator<Item = usize>, before: &[Vec3], now: &[Vec3]) -> Option<Rotation> {
    let frame = |p: &[Vec3]| {
        let [a, b, c] = tri.map(|v| p[v]);
        let e1 = (b - a).try_normalize(1e-9)?;
        let n = (b - a).cross(&(c - a)).try_normalize(1e-12)?;
        Some([e1, n.cross(&e1), n])
    };
    let r = Rotation { from: frame(before)?, to: frame(now)? };
    let centroid = |p: &[Vec3]| tri.iter().map(|&v| p[v]).sum::<Vec3>() / 3.0;
    let (c0, c1) = (centroid(before), centroid(now));
    tri.into_iter().chain(ring).all(|v| (r.apply(before[v] - c0) + c1 - now[v]).norm() < 1e-3).then_some(r)
}

/// A rotation given by an orthonormal frame and its image.
struct Rotation {
    from: [Vec3; 3],
    to: [Vec3; 3],
}

impl Rotation {
    fn apply(&self, v: Vec3) -> Vec3 {
        (0..3).map(|k| self.to[k] * self.from[k].dot(&v)).sum()
    }
}

/// Mean degrees over samples, or why there are none.
fn flicker_text((sum, n): (f64, usize), region: &str) -> String {
    if n == 0 {
        format!("n/a (no coarse triangle {region} for a frame)")
    } else {
        format!("{:.3} deg mean normal change over {n} samples", sum / n as f64)
    }
}

#[test]
fn detail_surfaces_on_real_motion() {
    let dir = nuno_testkit::scratch_dir("surface_real");
    let mut report = String::new();
    // (clip, garment, seconds, depth bound mm, bound on the share of checked detail
    // vertices deeper than 2 mm (%), least fraction of compressed-edge samples within 5%
    // of rest, most detail triangles folded per frame on average) — today's figures
    // with 25–30% slack (docs/surface.md; the walking skirt and pants at the issue's
    // 2 mm), so that a regression fails. Without the fold guard
    // (`WrinkleParams::min_area_ratio`) the folds are 4.5 / 31.0 / 108 / 151 / 229 /
    // 180 per frame, over every bound. FIXME(acceptance): the issue asks for 2 mm
    // everywhere and all samples.
    let cases: &[(&str, &str, f64, f32, f64, f64, f64)] = &[
        // Length within 5%: 87.2% today, 86.7% before M12 lifted a pushed lower end by
        // more than half the gap (`WrinkleParams::pushed_lift_share`; the pants 87.2 →
        // 89.3%, the blouse 77.4 → 80.2%, the dance 68.0 / 64.9 / 61.4 → 68.0 / 66.0 /
        // 63.9%; the pants', the blouse's and the dance's bounds were raised with it,
        // from 0.75 / 0.67 / 0.55 / 0.52 / 0.50, keeping about 14% slack); 75.6% before
        // the deficits along edges and M12's
        // allowance over the base (`WrinkleParams::deficit_along_edges`,
        // `allowance_over_base`), and the six bounds were raised with them (0.60 / 0.57 /
        // 0.50 / 0.40 / 0.39 / 0.39 before, for 75.6 / 71.3 / 64.0 / 54.2 / 48.5 /
        // 47.9%); 65.4% before pushed vertices rose where eq. 10 disagrees
        // (`WrinkleParams::pushed_rise_despite_sign`). Folds per
        // frame over five runs with the clip started 0.25 ms apart: 1.1–2.4 before the
        // cache's fold partners (this run 1.3), 0.9–2.6 with them (this run 2.3); the
        // bound is the largest × 1.2 (it was this run's 1.3 with slack, 1.5).
        ("mocap/cmu-mb/02_01.bvh", "helper-skirt_on_female.obj", 2.0, 2.0, 0.001, 0.75, 3.2),
        // The pants at the 2 mm since the probes' second opinion before a push:
        // a cuff vertex at the ankle was pushed 3.6 mm into the body in the blend-in,
        // its walk having ended on a second sheet of the skinned ankle
        // (docs/surface.md). With pushed vertices rising where eq. 10 disagrees, a
        // wrinkle 9 mm high on a leg rose across a 1 cm gap 2.8 mm into the body part facing it until
        // the final check asked the second opinion for tall wrinkles found outside.
        ("mocap/cmu-mb/02_01.bvh", "pants_on_female.obj", 2.0, 2.0, 0.001, 0.77, 2.0),
        // The share of deep vertices (0.0001% today: 1 sample, 3.7 mm, in the overlap of
        // the arm and the torso; 4.1 mm and 2 frames before a pushed vertex was checked
        // again, `PenetrationParams::push_checks`; 0.0017%, 10.4 mm and 11 frames before
        // a probe that ends on skin
        // another body part presses against asked the second opinion,
        // `PenetrationParams::pressed_doubt_m`, when the bounds were 14 mm and 0.0025%;
        // 0.013%, 15.7 mm and 48 frames before the probes measured a point whose
        // nearest skin lies inside another body part against that part too,
        // `SurfaceParams::hidden_skin`, which raised the folds per frame 25.9 → 39.8 and
        // took the length within 5% 80.2 → 79.1%; the bounds were 20 mm, 0.034% and 40
        // folds). Before: 0.021%, deepest 17.5 mm; 0.029% before the
        // probes looked at the particle's hint, on the same coarse run; 0.026% and 15.9 mm,
        // one point at an armpit, before the coarse cache's fold partners; 0.028% and
        // 11.4 mm before the coarse cache counted a facing body part as
        // another part however near, docs/pipeline.md; 0.064% and 18.3 mm
        // before patches across two body parts were probed from each corner
        // (`PenetrationParams::probe_corners_across_parts`), 0.085% before pinched coarse
        // cloth went halfway between the surfaces pinching it, 0.097% before the collar
        // hung by its fold; 0.054% before the front was braced shut and the torso passed
        // the forearms, docs/pipeline.md: the armpits and cuffs squeezed harder) was
        // 0.127% without the probes' third start on the particle's other body part.
        ("mocap/cmu-mb/02_01.bvh", "blouse_longsleeve_on_female.obj", 2.0, 4.5, 0.0003, 0.69, 50.0),
        // The dance tears the long skirt (`FrameStats::overstretched`); its coarse
        // particles reach 47–74 mm deep over seven runs a fraction of a millisecond
        // apart (docs/pipeline.md), and this one run's detail surface follows them.
        // Since the strain limiter's 24 passes (8 before), over four such runs: shares
        // 0.074–0.129% (0.064–0.072%), folds 49–63 per frame (32–36), length 45.5–52.0%
        // (52.8–53.5%), deepest 51–98 mm (94–156 mm). Pushed vertices rising where
        // eq. 10 disagrees: folds 63 → 71 per frame in this run, length 45.5 → 49.9%.
        ("mocap/cmu-mb/05_06.bvh", "helper-skirt_on_female.obj", 2.0, 225.0, 0.16, 0.58, 95.0),
        // The coarse pants tear in this dance (strain 100–200% from frame 125 on), and
        // torn particles land anywhere.
        ("mocap/cmu-mb/05_06.bvh", "pants_on_female.obj", 2.0, 71.0, 0.20, 0.56, 110.0),
        // Folds per frame over four runs 54–86 since the strain limiter's 24 passes
        // (47–62 before).
        ("mocap/cmu-mb/05_06.bvh", "blouse_longsleeve_on_female.obj", 2.0, 77.0, 0.19, 0.55, 90.0),
    ];
    for &(clip, garment, seconds, depth_bound, share_bound, length_bound, fold_bound) in cases {
        let o = run(clip, garment, seconds);
        let line = format!(
            "{clip} {garment}: {} frames, {} detail vertices; deepest detail vertex {:.1} mm ({} checked frames deeper than 2 mm, {:.3}% of checked vertices; coarse particles {:.1} mm); max height {:.1} mm; {:.1}% of {} compressed coarse-edge samples (PN arc ≥ 3% short) within 5% of rest length; flicker {} in still regions, {} where the coarse cloth moves rigidly; {:.1}% of detail vertices probed per frame; {:.1} detail triangles folded per frame (at most {}; the fold guard lowered {:.1} per frame); {:.1} detail vertices pushed out per frame ({:.1} pushes decided by the second opinion)",
            o.frames,
            o.detail_vertices,
            o.worst_depth_mm,
            o.frames_deeper_2mm,
            100.0 * o.samples_deeper_2mm.0 as f64 / o.samples_deeper_2mm.1.max(1) as f64,
            o.coarse_worst_depth_mm,
            o.max_height_mm,
            100.0 * o.compressed_within_5pct as f64 / o.compressed_edges.max(1) as f64,
            o.compressed_edges,
            flicker_text(o.flicker_deg, "still"),
            flicker_text(o.rigid_flicker_deg, "moving rigidly"),
            100.0 * o.tested_fraction.0 as f64 / o.tested_fraction.1.max(1) as f64,
            o.folded.0 as f64 / o.frames as f64,
            o.folded.1,
            o.unfolded as f64 / o.frames as f64,
            o.pushes.0 as f64 / o.frames as f64,
            o.pushes.1 as f64 / o.frames as f64,
        );
        eprintln!("{line}");
        let _ = writeln!(report, "{line}");
        // Raises are capped at 30 mm; wrinkles add at most a coarse edge's worth.
        assert!(o.max_height_mm < 60.0, "heights bounded: {line}");
        let within = o.compressed_within_5pct as f64 / o.compressed_edges.max(1) as f64;
        if !nuno_testkit::measure_only() {
            assert!(o.worst_depth_mm < depth_bound, "depth regressed: {line}");
            let share = 100.0 * o.samples_deeper_2mm.0 as f64 / o.samples_deeper_2mm.1.max(1) as f64;
            assert!(share <= share_bound, "more detail vertices inside: {line}");
            assert!(within > length_bound, "length preservation regressed: {line}");
            assert!(o.folded.0 as f64 / o.frames as f64 <= fold_bound, "more folded triangles: {line}");
            // 0.25–0.77° today (the walking skirt, the dancing blouse).
            let flicker = o.rigid_flicker_deg.0 / o.rigid_flicker_deg.1.max(1) as f64;
            assert!(flicker <= 1.0, "more flicker where the cloth moves rigidly: {line}");
        }
    }
    std::fs::write(dir.join("report.txt"), report).expect("writable");
}
