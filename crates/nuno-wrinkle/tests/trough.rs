//! A strip squeezed inside a tight trough, as `nuno_coarse::ClothModel::compression_tensors`
//! would report it: the fold guard on its own (with penetration floors under some
//! vertices it must leave no folded triangle and never take a height below its floor),
//! and M12's later passes, which the trough keeps busy.

use nuno_mesh::{Vec3, shapes};
use nuno_refine::{PnSurface, Tessellation};
use nuno_wrinkle::{WrinkleParams, Wrinkles, folded_triangles};

/// The scene: the tessellation, flat heights on the rest strip, the squeezed surface and
/// its compression stress per coarse vertex.
fn scene() -> (Tessellation, Wrinkles, PnSurface, Vec<[f32; 6]>) {
    let rest = shapes::grid(8, 2, 0.4, 0.1, 0.0);
    let tess = Tessellation::new(&rest, Default::default()).expect("tess");
    let (mut normals, mut surface) = (Vec::new(), PnSurface::default());
    tess.coarse_normals(&rest.positions, &mut normals);
    tess.evaluate(&rest.positions, &normals, &mut surface).expect("rest surface");
    let wrinkles = Wrinkles::new(&tess, &surface).expect("wrinkles");
    // Squeezed to 80% along X and curled across Z into a trough 2 cm in radius, the
    // strip's up side (+Y, its normals) towards the axis.
    let r = 0.02f32;
    let x: Vec<Vec3> =
        rest.positions.iter().map(|p| Vec3::new(0.8 * p.x, r * (1.0 - (p.z / r).cos()), r * (p.z / r).sin())).collect();
    tess.coarse_normals(&x, &mut normals);
    tess.evaluate(&x, &normals, &mut surface).expect("surface");
    let stress = vec![[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]; tess.n_coarse()];
    (tess, wrinkles, surface, stress)
}

/// Heights after 240 frames and the folds left, with `params`.
fn trough(params: &WrinkleParams) -> (Vec<f32>, Vec<f32>, usize) {
    let (tess, mut wrinkles, surface, stress) = scene();
    // A floor of 1 mm under every third detail vertex.
    let floor: Vec<f32> = (0..tess.n_detail()).map(|d| if d % 3 == 0 { 0.001 } else { 0.0 }).collect();
    for _ in 0..240 {
        wrinkles.step(&tess, &surface, &stress, &floor, 1.0 / 60.0, params).expect("step");
    }
    let folds = folded_triangles(&tess, &surface, wrinkles.positions());
    (wrinkles.heights().to_vec(), floor, folds)
}

#[test]
fn the_guard_unfolds_a_tight_trough_above_its_floors() {
    let (h_off, _, folds_off) = trough(&WrinkleParams { min_area_ratio: None, ..Default::default() });
    let (h_on, floor, folds_on) = trough(&WrinkleParams::default());
    let max = |h: &[f32]| h.iter().copied().fold(0.0f32, f32::max);
    println!("trough with floors: {folds_off} folded without the guard, {folds_on} with it");
    assert!(folds_off >= 10, "the scene must fold without the guard: {folds_off}");
    assert_eq!(folds_on, 0, "no folded triangle with the guard");
    let below = h_on.iter().zip(&floor).position(|(h, f)| h < f);
    assert!(below.is_none(), "detail vertex {below:?} below its floor");
    let mean = |h: &[f32]| h.iter().sum::<f32>() / h.len() as f32;
    println!(
        "max height {:.1} / {:.1} mm, mean {:.2} / {:.2} mm (without / with)",
        1e3 * max(&h_off),
        1e3 * max(&h_on),
        1e3 * mean(&h_off),
        1e3 * mean(&h_on)
    );
    // The trough's radius (2 cm) is about the wrinkles' height, so much of them must
    // come down for nothing to fold; measured: the highest keeps 85% (19.8 → 16.9 mm),
    // the mean 59% (9.58 → 5.68 mm). The bounds leave a margin under those.
    assert!(max(&h_on) > 0.75 * max(&h_off), "the highest wrinkle kept: {} against {}", max(&h_on), max(&h_off));
    assert!(mean(&h_on) > 0.45 * mean(&h_off), "most wrinkles kept: {} against {}", mean(&h_on), mean(&h_off));
}

/// M12's later passes skip only edges that would come out the same
/// (`WrinkleParams::skip_settled_edges`): where the passes correct many edges, the
/// heights match the full passes' to the bit, frame after frame, with fewer edges
/// looked at.
#[test]
fn later_length_passes_skip_only_edges_that_cannot_change() {
    let (tess, mut skipping, surface, stress) = scene();
    let mut full = skipping.clone();
    let params = WrinkleParams { length_passes: 4, ..Default::default() };
    let every_edge = WrinkleParams { skip_settled_edges: false, ..params };
    let n_edges = tess.detail_edges().len();
    let (mut checked, mut corrected_frames) = (0, 0);
    for frame in 0..120 {
        let a = skipping.step(&tess, &surface, &stress, &[], 1.0 / 60.0, &params).expect("step");
        let b = full.step(&tess, &surface, &stress, &[], 1.0 / 60.0, &every_edge).expect("step");
        assert_eq!(b.length_checks, 4 * n_edges);
        let same = skipping.heights().iter().zip(full.heights()).all(|(p, q)| p.to_bits() == q.to_bits());
        assert!(same, "frame {frame}: heights differ");
        checked += a.length_checks;
        corrected_frames += usize::from(a.length_checks > n_edges);
    }
    let all = 120 * 4 * n_edges;
    println!("{checked} of {all} edge checks; frames with a later pass at work: {corrected_frames}");
    assert!(corrected_frames > 10, "the scene must keep the later passes busy");
    // Measured: 71% of the full passes' checks.
    assert!(10 * checked < 8 * all, "later passes skip what cannot change");
}
