use crate::{BodySurface, BodyView, Vec3};

/// A point recorded relative to a body triangle, to be re-placed on a later pose (M6).
///
/// Stores the barycentric coordinates of the point's closest point on the triangle and
/// the point's offset from it in the triangle's own frame (edge direction, in-plane
/// perpendicular, normal), so a point on a rigidly moving triangle follows it exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    /// The triangle.
    pub triangle: u32,
    /// Barycentric coordinates of the base point.
    pub bary: [f32; 3],
    /// Offset from the base point along (edge, in-plane perpendicular, normal) (m).
    pub offset: [f32; 3],
}

fn frame(c: [Vec3; 3]) -> Option<[Vec3; 3]> {
    let e1 = (c[1] - c[0]).try_normalize(1e-12)?;
    let n = (c[1] - c[0]).cross(&(c[2] - c[0])).try_normalize(1e-12)?;
    Some([e1, n.cross(&e1), n])
}

impl Anchor {
    /// Records `point` against triangle `triangle` whose closest point has `bary`.
    pub fn record(surface: &BodySurface, view: &BodyView<'_>, triangle: u32, bary: [f32; 3], point: Vec3) -> Anchor {
        let c = view.triangle(surface, triangle);
        let base = bary[0] * c[0] + bary[1] * c[1] + bary[2] * c[2];
        let d = point - base;
        let offset = frame(c).map_or([0.0, 0.0, d.norm()], |f| [d.dot(&f[0]), d.dot(&f[1]), d.dot(&f[2])]);
        Anchor { triangle, bary, offset }
    }

    /// Where the anchored point is on the body as `view` shows it.
    pub fn place(&self, surface: &BodySurface, view: &BodyView<'_>) -> Vec3 {
        let c = view.triangle(surface, self.triangle);
        let base = self.bary[0] * c[0] + self.bary[1] * c[1] + self.bary[2] * c[2];
        match frame(c) {
            Some(f) => base + self.offset[0] * f[0] + self.offset[1] * f[1] + self.offset[2] * f[2],
            None => base,
        }
    }

    /// Distance from the body recorded in the anchor (m).
    pub fn distance(&self) -> f32 {
        let [a, b, c] = self.offset;
        (a * a + b * b + c * c).sqrt()
    }
}

/// How strongly particles are carried along with the body (M6).
///
/// Open question of method.md M6, settled by scenes (docs/pipeline.md): carrying
/// *every* particle glues a skirt hem to the legs (mean hem radius 0.20 m against
/// 0.34 m uncarried in the 05_06 twirl), as the paper feared. The paper carries
/// particles because with one large step per frame the body passes through the cloth;
/// nuno instead moves the body continuously through the frame's substeps, so a limb
/// advances ~1–2 cm at a time and pushes cloth ahead of it. Measured that way,
/// carrying particles adds no protection and costs strain and penetration wherever the
/// skin under them stretches (a 02_01 walk: long skirt 14.6 mm deep carried in contact,
/// 0.9 mm uncarried; pants 98% peak strain against 16%). The default is therefore
/// [`FollowPolicy::None`]; the others stay for comparison and for callers who step the
/// cloth once per frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FollowPolicy {
    /// Never carry particles (collision alone keeps them out).
    None,
    /// Carry every particle fully (the paper read literally).
    All,
    /// Full weight within `full_within_m` of the body, none beyond `none_beyond_m`,
    /// linear in between.
    Contact {
        /// Distance up to which a particle follows fully (m).
        full_within_m: f32,
        /// Distance from which a particle does not follow (m).
        none_beyond_m: f32,
    },
}

impl Default for FollowPolicy {
    /// [`FollowPolicy::None`]; see the type's docs for the measurements behind it.
    fn default() -> Self {
        FollowPolicy::None
    }
}

impl FollowPolicy {
    /// `Contact { full_within_m: 0.01, none_beyond_m: 0.04 }`: the coarse collision
    /// margin is a few mm, so particles resting on the body are within 1 cm; 4 cm is
    /// about one coarse edge.
    pub const CONTACT: FollowPolicy = FollowPolicy::Contact { full_within_m: 0.01, none_beyond_m: 0.04 };
}

impl FollowPolicy {
    /// Weight in [0, 1] for a particle `distance_m` from the body.
    pub fn weight(&self, distance_m: f32) -> f32 {
        match *self {
            FollowPolicy::None => 0.0,
            FollowPolicy::All => 1.0,
            FollowPolicy::Contact { full_within_m, none_beyond_m } => {
                if distance_m <= full_within_m {
                    1.0
                } else if distance_m >= none_beyond_m {
                    0.0
                } else {
                    1.0 - (distance_m - full_within_m) / (none_beyond_m - full_within_m).max(1e-9)
                }
            }
        }
    }
}
