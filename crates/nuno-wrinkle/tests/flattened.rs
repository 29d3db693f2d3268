//! A strip squeezed until it wrinkles, then one face in its middle pulled open (as a
//! knee stretches a skirt that hung in folds): that face is flattened by M12's third
//! constraint (h = 0 inside faces whose edges are all stretched), beside the wrinkles
//! around it. With `WrinkleParams::reconcile_flattened` the second constraint (no
//! detail edge longer than its limit) holds again around it; in the paper's order to
//! the letter (the default) the wrinkles end in cliffs over the flat face.

use nuno_mesh::{Vec3, shapes};
use nuno_refine::{PnSurface, Tessellation};
use nuno_wrinkle::{WrinkleParams, Wrinkles};

/// The corners of the face pulled open: grid vertices `(i, k)` of the 8 × 4 strip.
const PULLED: [(usize, usize); 4] = [(4, 2), (5, 2), (4, 3), (5, 3)];

/// Detail edges longer than M12's limit in the frame the face is pulled open (after 120
/// frames squeezed), the longest of them over its rest length, and the faces flattened
/// then.
fn run(params: &WrinkleParams) -> (usize, f32, usize) {
    let rest = shapes::grid(8, 4, 0.4, 0.2, 0.0);
    let tess = Tessellation::new(&rest, Default::default()).expect("tess");
    let (mut normals, mut surface) = (Vec::new(), PnSurface::default());
    tess.coarse_normals(&rest.positions, &mut normals);
    tess.evaluate(&rest.positions, &normals, &mut surface).expect("rest surface");
    let mut wrinkles = Wrinkles::new(&tess, &surface).expect("wrinkles");
    // Squeezed to 80% along X; then the four corners of one face moved 35% further
    // from its centre, every edge of that face longer than rest.
    let squeezed: Vec<Vec3> = rest.positions.iter().map(|p| Vec3::new(0.8 * p.x, 0.0, p.z)).collect();
    let corner = |(i, k): (usize, usize)| k * 9 + i;
    let centre = PULLED.iter().map(|&c| squeezed[corner(c)]).sum::<Vec3>() / 4.0;
    let mut pulled = squeezed.clone();
    for c in PULLED {
        pulled[corner(c)] = centre + 1.35 * (squeezed[corner(c)] - centre);
    }
    let squeeze = vec![[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]; tess.n_coarse()];
    tess.coarse_normals(&squeezed, &mut normals);
    tess.evaluate(&squeezed, &normals, &mut surface).expect("surface");
    for _ in 0..120 {
        wrinkles.step(&tess, &surface, &squeeze, &[], 1.0 / 60.0, params).expect("step");
    }
    tess.coarse_normals(&pulled, &mut normals);
    tess.evaluate(&pulled, &normals, &mut surface).expect("surface");
    let flattened = wrinkles.step(&tess, &surface, &squeeze, &[], 1.0 / 60.0, params).expect("step").flattened_faces;
    let p = wrinkles.positions();
    let over = 1.0 + params.stretch_allowance;
    let (mut overlong, mut worst) = (0, 0.0f32);
    for (&[a, b], &r) in tess.detail_edges().iter().zip(wrinkles.detail_rest_lengths()) {
        let (a, b) = (a as usize, b as usize);
        let limit = r.max((surface.positions[a] - surface.positions[b]).norm()) * over;
        let len = (p[a] - p[b]).norm();
        if len > limit * 1.001 {
            overlong += 1;
            worst = worst.max(len / r - 1.0);
        }
    }
    (overlong, worst, flattened)
}

#[test]
fn wrinkles_beside_flattened_faces_keep_to_the_edge_limit() {
    let (cliffs, worst_cliff, flattened) = run(&WrinkleParams::default());
    let (left, worst_left, flattened_on) = run(&WrinkleParams { reconcile_flattened: true, ..Default::default() });
    println!(
        "{flattened} faces flattened; detail edges over M12's limit: {cliffs} in the paper's order (the longest \
         {:.0}% over rest), {left} with the flattened vertices held (the longest {:.0}%)",
        100.0 * worst_cliff,
        100.0 * worst_left
    );
    assert!(flattened == 1 && flattened_on == 1, "the pulled face flattens, alone: {flattened}, {flattened_on}");
    assert!(cliffs >= 10, "the scene must make cliffs in the paper's order: {cliffs}");
    // Measured: 68 edges (the longest 112% over rest) against none.
    assert!(left * 20 <= cliffs, "the held passes must take nearly all of them: {left} of {cliffs}");
}
