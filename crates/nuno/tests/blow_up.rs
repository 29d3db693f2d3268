//! A garment whose coarse step blows up beyond recovery is put back on the body in its
//! rest shape and the scene goes on (`BlowUpFallback::Restart`, the default); with
//! `BlowUpFallback::Error` the scene ends the frame with the failure, as before.
//!
//! The failure is forced on real data: the shared pants in the CMU 02_01 walk with a
//! safety net set tight, no halving of the substep allowed and a speed limit of 4 m/s,
//! under the 4.1–4.3 m/s their fastest particles reach in the walk. (The real case is
//! rare and chaotic: the tights shredded by the CMU 05_06 cartwheel, 3 runs of 40 in
//! the twelfth session; `cargo xtask survey` counts restarts, and had three before
//! the cache's fold partners moved those runs' trajectories, none after.)

use nuno::body::bvh::Bvh;
use nuno::coarse::{BlowUpLimits, CoarseError};
use nuno::mesh::LengthUnit;
use nuno::mesh::obj::{ObjReadOptions, read_obj};
use nuno::proximity::BodyView;
use nuno::{BlowUpFallback, FrameStats, GarmentSpec, MotionSource, Scene, SceneError, SceneParams};
use nuno_testkit::shared_data;

/// Seconds of the walk after the blend-in.
const SECONDS: f64 = 2.5;

fn scene(blow_up: BlowUpFallback) -> Scene {
    let (mesh, _) = read_obj(
        &shared_data("garments/makehuman-on-female/pants_on_female.obj"),
        ObjReadOptions { unit: LengthUnit::Decimetre },
    )
    .expect("loads");
    let mut spec = GarmentSpec::new("pants", mesh);
    spec.sim.blowup = BlowUpLimits { max_speed_m_per_s: 4.0, max_halvings: 0, ..Default::default() };
    let clip = Bvh::read(&shared_data("mocap/cmu-mb/02_01.bvh")).expect("parses").to_clip(Default::default());
    let motion = MotionSource::Retargeted(clip.expect("converts"), Default::default());
    let body = nuno::assets::default_body().expect("embedded body");
    Scene::new(body, motion, vec![spec], SceneParams { blow_up, ..Default::default() }).expect("builds")
}

fn frames() -> usize {
    ((SECONDS + f64::from(SceneParams::default().blend_in_s)) * 60.0) as usize
}

/// Whether every coarse position and every detail position and normal is finite.
fn finite(scene: &Scene) -> bool {
    let g = &scene.garments()[0];
    let ds = g.detail_surface().expect("the surface is on");
    let ok = |p: &nuno::mesh::Vec3| p.iter().all(|c| c.is_finite());
    g.positions().iter().chain(ds.positions()).chain(ds.normals()).all(ok)
}

#[test]
fn a_garment_that_blows_up_beyond_recovery_is_put_back_on_the_body() {
    // As before: the scene reports the failure, naming the garment.
    let mut failing = scene(BlowUpFallback::Error);
    let mut before = Vec::new();
    let (failed_at, error) = (0..frames())
        .find_map(|f| match failing.step(1.0 / 60.0) {
            Ok(_) => {
                before = failing.garments()[0].positions().to_vec();
                None
            }
            Err(e) => Some((f, e)),
        })
        .expect("the tight safety net trips in the walk");
    let message = error.to_string();
    assert!(
        matches!(&error, SceneError::Coarse { garment, source: CoarseError::Unrecoverable { .. } } if garment == "pants"),
        "{message}"
    );

    // The default goes on: the same frames to the bit up to the failure, then the
    // pants back on the body in their rest shape, and the walk goes on.
    let mut scene = scene(BlowUpFallback::default());
    let mut restarted_at = Vec::new();
    let (mut deepest_after, mut strain_after, mut off_anchor, mut detail_after) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
    for f in 0..frames() {
        let st: FrameStats = scene.step(1.0 / 60.0).unwrap_or_else(|e| panic!("frame {f}: {e}"));
        assert!(finite(&scene), "frame {f}: a position or normal is not finite");
        if f + 1 == failed_at {
            assert_eq!(scene.garments()[0].positions(), &before[..], "frame {f}: the runs part before the failure");
        }
        if st.restarts > 0 {
            restarted_at.push(f);
            let g = &scene.garments()[0];
            let view = BodyView::still(scene.body_positions());
            // Each particle where its rest anchor puts it, but for what the strain
            // limiter took back where the body parts under it moved apart.
            let moved: Vec<f32> = g
                .rest_anchors()
                .iter()
                .zip(g.positions())
                .map(|(a, p)| (a.place(&g.collision_surface, &view) - p).norm())
                .collect();
            let mut sorted = moved.clone();
            sorted.sort_by(f32::total_cmp);
            let (median, farthest) = (sorted[sorted.len() / 2], sorted[sorted.len() - 1]);
            let depth = scene.penetration(0).into_iter().fold(0.0f32, f32::max);
            eprintln!(
                "frame {f}: particles {:.1} mm from their rest anchors (median), the farthest {:.1} mm; deepest {:.1} mm",
                median * 1e3,
                farthest * 1e3,
                depth * 1e3
            );
            assert!(median < 0.01, "frame {f}: particles {:.1} mm from their rest anchors", median * 1e3);
            assert!(depth < 0.002, "frame {f}: {:.1} mm deep right after the restart", depth * 1e3);
            // Stepped through the frame from its start, the strain is the limiter's;
            // where that step failed too (this net trips at the body's own speed), the
            // pushes out of the body stretch what the limiter took back, for a frame.
            let bound = if st.substeps > 0 { 0.15 } else { 0.5 };
            assert!(st.max_strain < bound, "frame {f}: the restart left {:.1}% strain", 100.0 * st.max_strain);
            eprintln!("  stepped: {}, peak strain {:.1}%", st.substeps > 0, 100.0 * st.max_strain);
        } else if let Some(&r) = restarted_at.last() {
            // Out of the body again within a frame (the limiter, taking back what the
            // body parts pulled apart, leaves particles inside), then on it, attached,
            // not torn.
            let depth = scene.penetration(0).into_iter().fold(0.0f32, f32::max);
            if f <= r + 3 {
                assert!(depth < 0.002, "frame {f}, {} after a restart: {:.1} mm deep", f - r, depth * 1e3);
            }
            deepest_after = deepest_after.max(depth);
            let detail = scene.detail_penetration(0).into_iter().fold(0.0f32, f32::max);
            detail_after = detail_after.max(detail);
            strain_after = strain_after.max(st.max_strain);
            let g = &scene.garments()[0];
            let view = BodyView::still(scene.body_positions());
            for &(i, a) in g.attached() {
                off_anchor = off_anchor.max((a.place(&g.collision_surface, &view) - g.positions()[i as usize]).norm());
            }
        }
    }
    eprintln!(
        "failed at frame {failed_at} ({message}); restarted at frames {restarted_at:?}; after the first restart: \
         deepest particle {:.1} mm, detail vertex {:.1} mm, peak strain {:.1}%, attached within {:.2} mm",
        deepest_after * 1e3,
        detail_after * 1e3,
        100.0 * strain_after,
        off_anchor * 1e3
    );
    assert_eq!(restarted_at.first(), Some(&failed_at), "the restart comes where the error came");
    assert!(restarted_at.len() <= 5, "a restart per blow-up, not a loop: {restarted_at:?}");
    assert!(strain_after < 0.10, "{:.1}% strain after a restart", 100.0 * strain_after);
    assert!(off_anchor < 0.005, "attached particles {:.2} mm off their anchors", off_anchor * 1e3);
}
