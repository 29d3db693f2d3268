//! Wrinkle deformation (method.md M9–M13): per detail vertex a height `h_i ≥ 0` along
//! the PN control direction, `P_i = P_smoothed,i + h_i n_i` (eq. 2), carried from frame
//! to frame and corrected (eq. 3): `h_i = h_last,i + Δh_penetration,i + Δh_deformation,i`.
//!
//! One [`Wrinkles::step`] per frame does, in order:
//!
//! 1. **Force interpolation (M9.1).** The coarse cloth's in-plane spring forces arrive
//!    as one *compression stress* per coarse vertex, `σ = Σ_springs c_s û_s û_sᵀ / A`
//!    (N/m; `c_s > 0` when the spring is shorter than rest, `A` the particle's area;
//!    `nuno_coarse::ClothModel::compression_tensors`). They are interpolated along each
//!    coarse edge, attenuated by the curvature transmission rate `c_k = cos θ_k`
//!    (eq. 4, clamped to `[0, 1]`) multiplied along the way from each end, and weighted
//!    linearly by the distance to that end; interior vertices average the three grid
//!    lines through them (a triangle has three directions; the paper's quads have two).
//! 2. **Vertical force (M9.2, eqs. 6–7).** `vf_i = Σ_j ef_j · d̂_ji` with
//!    `ef_j = ℓ_ij σ_j d̂_ji`, `d̂_ji = (p_i − p_j)/ℓ_ij`, `ℓ_ij = |p_i − p_j|`: the
//!    force (N) neighbour `j` pushes towards `i` with, through a cut as wide as the
//!    edge between them. **Sign convention (method.md's open point), settled by
//!    the strip scenes:** a strip compressed from both ends gets `vf > 0` everywhere
//!    along it, a stretched strip `vf < 0`. A per-particle *net* force cannot do this:
//!    uniform compression leaves every interior particle in equilibrium, net force 0,
//!    so nothing would wrinkle in the middle (a test shows it).
//! 3. **Length preservation (M10, eqs. 8–11)** on the displaced surface of the last
//!    frame, and the **deformation limit (M11, eq. 12)**; `Δh_deformation` takes the
//!    smaller magnitude, in the direction of `vf` (up when pushed, down when pulled).
//!    A pushed vertex rises by at most the length still missing around it and settles
//!    back by any excess, so a still garment comes to rest (settled by a held strip).
//!    Where eq. 10's sum disagrees with the missing length, the paper leaves the
//!    vertex where it is; a pushed one rises by eq. 12's step instead
//!    ([`WrinkleParams::pushed_rise_despite_sign`]: eq. 10's force differences froze
//!    the middle of a squeeze on real garments). The missing length of a detail
//!    vertex on a compressed coarse edge is that edge's own, and inside a coarse
//!    triangle a blend of its edges' ([`WrinkleParams::deficit_along_edges`]); the
//!    paper's per-vertex mean let a short edge sit beside one whose wrinkles overshoot.
//! 4. **Penetration (M8)**: the floors from `nuno-refine` (`h ≥ floor`).
//! 5. **Constraints (M12)** in the paper's order: `h ≥ 0`; no detail edge longer than
//!    the longer of its rest and base lengths plus [`WrinkleParams::stretch_allowance`]
//!    (the gap closes from both ends, a pushed lower end that still misses length
//!    taking more of it: [`WrinkleParams::pushed_lift_share`]); `h = 0` inside coarse
//!    faces whose edges are all stretched — judged on the PN base surface, not the
//!    wrinkled one, which would flicker — and on a stretched edge between two such
//!    faces. None lowers a vertex below its penetration floor. In that order a wrinkle
//!    beside a flattened face ends in a cliff over it;
//!    [`WrinkleParams::reconcile_flattened`] (off by default) meets the second
//!    constraint again around the flattened vertices, held. A vertex whose PN
//!    normal vanished (every coarse face around it collapsed) is held at its floor: no
//!    height moves it, so nothing else would bound its height.
//! 6. **The fold guard (ours, after M12).** Heights move vertices along the PN
//!    normals, and where those converge (inside a bend, at a crease of the coarse
//!    cloth) they fold the surface over itself. A detail triangle left with less than
//!    [`WrinkleParams::min_area_ratio`] of its base area (along the base normal) has its
//!    corners lowered towards their floors, by the largest common fraction that
//!    restores it; the neighbours of those lowered are looked at again. On CMU 02_01 it
//!    takes the pants from 31 folded triangles per frame to 1.3 (docs/surface.md).
//!    [`folded_triangles`] counts what is left.
//! 7. **Shading normals (M13, eqs. 13–14)**: the displaced mesh's normal blended with
//!    the PN normal by `α = min(h / h_normal, 1)`.
//!
//! Coarse vertices keep `h = 0` ([`WrinkleParams::pin_coarse`]): the surface passes
//! through the simulated particles (M7), which carry the body contact, and wrinkles
//! rise *between* them. Unpinned, a compressed strip floats off its particles by
//! centimetres (a test shows it).
//!
//! **This crate knows nothing of springs, bodies or GPUs**: it reads compression
//! tensors per coarse vertex, a PN surface and height floors, and writes heights,
//! positions and normals.
//!
//! # Example: a squeezed strip wrinkles back to its length
//!
//! With `nuno-refine` for the PN surface and any cloth model for the stress (here a
//! uniform squeeze along the strip, as `nuno_coarse::ClothModel::compression_tensors`
//! would report for it):
//!
//! ```
//! use nuno_mesh::{Vec3, shapes};
//! use nuno_refine::{PnSurface, Tessellation};
//! use nuno_wrinkle::{WrinkleParams, Wrinkles};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // A 0.4 × 0.1 m strip of 8 × 2 coarse quads; 6 segments per coarse edge.
//! let rest = shapes::grid(8, 2, 0.4, 0.1, 0.0);
//! let tess = Tessellation::new(&rest, Default::default())?;
//! let (mut normals, mut surface) = (Vec::new(), PnSurface::default());
//! tess.coarse_normals(&rest.positions, &mut normals);
//! tess.evaluate(&rest.positions, &normals, &mut surface)?;
//! // Rest lengths come from the rest surface.
//! let mut wrinkles = Wrinkles::new(&tess, &surface)?;
//!
//! // The coarse cloth squeezed to 80% of its length: the smooth surface is 20% short.
//! let squeezed: Vec<Vec3> = rest.positions.iter().map(|p| Vec3::new(0.8 * p.x, p.y, p.z)).collect();
//! tess.coarse_normals(&squeezed, &mut normals);
//! tess.evaluate(&squeezed, &normals, &mut surface)?;
//! // Compression stress per coarse vertex (N/m; xx, yy, zz, xy, xz, yz): along x.
//! let stress = vec![[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]; tess.n_coarse()];
//! let params = WrinkleParams::default();
//! for _ in 0..240 {
//!     // One frame of 1/60 s; no body, so no penetration floors.
//!     wrinkles.step(&tess, &surface, &stress, &[], 1.0 / 60.0, &params)?;
//! }
//! wrinkles.shade(&tess, &surface, &params);
//!
//! // Heights rose between the particles (which stay at h = 0) …
//! assert!(wrinkles.heights()[..tess.n_coarse()].iter().all(|&h| h == 0.0));
//! assert!(wrinkles.heights().iter().any(|&h| h > 0.005));
//! // … and gave back most of the length the squeeze took along the strip: the coarse
//! // edges along x are within 5% of their rest length (0.8% short here), from 20%.
//! let along_x = |e: usize| {
//!     let [a, b] = tess.edges()[e];
//!     (rest.positions[a as usize] - rest.positions[b as usize]).x.abs() > 0.01
//! };
//! let (missing, length): (f32, f32) = (0..tess.edges().len())
//!     .filter(|&e| along_x(e))
//!     .map(|e| (wrinkles.edge_deficits()[e], wrinkles.edge_rest_lengths()[e]))
//!     .fold((0.0, 0.0), |(m, l), (d, r)| (m + d, l + r));
//! assert!(missing < 0.05 * length, "{:.1}% short", 100.0 * missing / length);
//! // Positions and shading normals of the displaced surface, for the renderer.
//! assert_eq!(wrinkles.positions().len(), wrinkles.normals().len());
//! # Ok(())
//! # }
//! ```

mod wrinkle;

pub use wrinkle::{WrinkleParams, WrinkleStats, Wrinkles, folded_triangles, quadratic_form};

/// Errors of the wrinkle stage: the same kinds as refinement's (a parameter out of
/// range, a buffer that does not match the tessellation, a non-finite input), so one
/// type serves both stages.
pub type WrinkleError = nuno_refine::RefineError;
