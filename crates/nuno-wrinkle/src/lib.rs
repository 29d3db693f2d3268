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
//! 4. **Penetration (M8)**: the floors from `nuno-refine` (`h ≥ floor`).
//! 5. **Constraints (M12)** in the paper's order: `h ≥ 0`; no detail edge longer than
//!    its rest length plus [`WrinkleParams::stretch_allowance`] (the gap closes from
//!    both ends); `h = 0` inside coarse faces whose edges are all stretched — judged
//!    on the PN base surface, not the wrinkled one, which would flicker — and on a
//!    stretched edge between two such faces. None lowers a vertex below its
//!    penetration floor.
//! 6. **Shading normals (M13, eqs. 13–14)**: the displaced mesh's normal blended with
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

mod wrinkle;

pub use wrinkle::{WrinkleParams, WrinkleStats, Wrinkles, quadratic_form};

/// Errors of the wrinkle stage: the same kinds as refinement's (a parameter out of
/// range, a buffer that does not match the tessellation, a non-finite input), so one
/// type serves both stages.
pub type WrinkleError = nuno_refine::RefineError;
