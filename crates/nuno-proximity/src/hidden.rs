//! Skin that lies inside another body part.
//!
//! Where two body parts meet (the arm and the torso at the armpit, the thighs and the
//! hips), skinning pushes one part's skin through the other's: each lies partly inside
//! the other's volume. A point in that overlap is inside the body, yet its nearest skin
//! can be the hidden sheet, whose normal faces out of its own part and into the other,
//! so the closest point's side (the pseudo-normal test, and the exact oracle's) reads
//! "outside". On the walking blouse (CMU 02_01) every detail vertex the oracle found
//! more than 2 mm deep was inside by the body's winding number, 135 of 135, and so were
//! their base points; the walks had read 119 of those outside (docs/surface.md).
//!
//! The body is the union of its parts, and a union's signed distance is the smallest of
//! the parts' own. [`HiddenSkin`] finds, per frame and on demand, the body vertices that
//! lie inside a part they are not labelled with, and [`union_answer`] measures a point
//! whose answer lies on such skin against the covering part too, keeping the one
//! further in.
//!
//! Only skin the pose has pressed together counts: where two parts meet at a seam (the
//! neck on the shoulders), a vertex near the seam can lie a millimetre or two behind
//! the other part's triangles there at rest already, where the seam is concave. Such a
//! vertex is no more hidden than any skin is; the other part's vertex must have come
//! nearer than [`HIDDEN_FOLD_RATIO`] of their distance at rest (the coarse cache's
//! fold partners, `CacheParams::fold_ratio`, use the same test).

use crate::cache::{DEFAULT_FOLD_RATIO, classify, pressed_together, walk_where};
use crate::{BodySurface, BodyView, Contact, InsideTest, Vec3, VertexGrid};

/// How far from a body vertex the skin of another part is looked for (m): deeper
/// overlaps than this are not seen.
pub const HIDDEN_REACH_M: f32 = 0.02;

/// How deep inside another part a vertex must lie to count as hidden (m): a vertex on
/// the seam between two labels lies on both parts' skin, at about zero.
pub const HIDDEN_DEPTH_M: f32 = 0.001;

/// How much nearer than at rest the pose must have brought another part's vertex for
/// it to cover a vertex: the coarse cache's default `CacheParams::fold_ratio`. On the
/// blouse at rest (`crates/nuno/tests/tops.rs`, the turned-down collar) without this
/// rule the seam of the neck and the shoulders read as hidden skin, and the collar's
/// rim rose: 75 → 234 detail vertices of its top 6 cm 3 mm or more high.
pub const HIDDEN_FOLD_RATIO: f32 = DEFAULT_FOLD_RATIO;

/// Steps of the walk over the covering part's vertices towards the point.
const COVER_WALK_STEPS: u32 = 16;

/// Per body vertex, whether another body part presses against it this frame and
/// whether it lies inside that part, found when first asked and remembered until
/// [`HiddenSkin::begin`] starts the next frame (no allocation after the first frame).
#[derive(Clone, Debug, Default)]
pub struct HiddenSkin {
    /// Per body vertex, the frame it was last looked at (0: never).
    seen: Vec<u32>,
    /// Per body vertex, a vertex of the part it lies inside, or `u32::MAX`.
    cover: Vec<u32>,
    /// Per body vertex, whether another part presses against it ([`HiddenSkin::pressed`]).
    pressed: Vec<bool>,
    frame: u32,
    /// Vertices looked at and found hidden since [`HiddenSkin::begin`].
    looked: u32,
    hidden: u32,
}

/// What [`HiddenSkin`] reads of the body besides its surface: per body vertex its part
/// and its rest position, and this frame's vertices hashed. Without labels or rest
/// positions (empty slices) no skin is hidden.
#[derive(Clone, Copy, Debug)]
pub struct PartLabels<'a> {
    /// Per body vertex, the label of the body part it is on.
    pub parts: &'a [u16],
    /// Per body vertex, its position at rest.
    pub rest: &'a [Vec3],
    /// The body's vertices this frame, hashed.
    pub grid: &'a VertexGrid,
}

impl HiddenSkin {
    /// Starts a frame for a body of `n_vertices`: what was found before is forgotten.
    pub fn begin(&mut self, n_vertices: usize) {
        if self.seen.len() != n_vertices || self.frame == u32::MAX {
            self.seen.clear();
            self.seen.resize(n_vertices, 0);
            self.cover.resize(n_vertices, u32::MAX);
            self.pressed.resize(n_vertices, false);
            self.frame = 0;
        }
        self.frame += 1;
        (self.looked, self.hidden) = (0, 0);
    }

    /// Vertices looked at and found hidden this frame.
    pub fn counts(&self) -> (u32, u32) {
        (self.looked, self.hidden)
    }

    /// A vertex of the body part that vertex `v` lies inside (more than
    /// [`HIDDEN_DEPTH_M`] in), if it lies inside one it is not labelled with: of that
    /// part's vertices within [`HIDDEN_REACH_M`] that the pose brought nearer than
    /// [`HIDDEN_FOLD_RATIO`] of their distance at rest, the nearest, with `v`
    /// classified on its triangles.
    pub fn cover(&mut self, surface: &BodySurface, view: &BodyView<'_>, labels: PartLabels<'_>, v: u32) -> Option<u32> {
        self.look(surface, view, labels, v)?;
        Some(self.cover[v as usize]).filter(|&w| w != u32::MAX)
    }

    /// Whether another body part presses against vertex `v`: has a vertex within
    /// [`HIDDEN_REACH_M`] that the pose brought nearer than [`HIDDEN_FOLD_RATIO`] of
    /// their distance at rest (the armpit, the inner thighs, a bent knee's hollow),
    /// whether or not it holds `v` inside ([`HiddenSkin::cover`]). There walks over
    /// the body end in the wrong basin most often.
    pub fn pressed(&mut self, surface: &BodySurface, view: &BodyView<'_>, labels: PartLabels<'_>, v: u32) -> bool {
        self.look(surface, view, labels, v).is_some() && self.pressed[v as usize]
    }

    /// Looks at vertex `v` once per frame; `None` where the labels or the memo do not
    /// fit the surface, or `v` is not one of its vertices.
    fn look(&mut self, surface: &BodySurface, view: &BodyView<'_>, labels: PartLabels<'_>, v: u32) -> Option<()> {
        let (i, n) = (v as usize, surface.n_vertices());
        if labels.parts.len() != n || labels.rest.len() != n || self.seen.len() != n || i >= n {
            return None;
        }
        if self.seen[i] != self.frame {
            self.seen[i] = self.frame;
            self.looked += 1;
            self.cover[i] = u32::MAX;
            let (x, part, rest) = (view.position(v), labels.parts[i], labels.rest[i]);
            let reach2 = HIDDEN_REACH_M * HIDDEN_REACH_M;
            let ratio2 = HIDDEN_FOLD_RATIO * HIDDEN_FOLD_RATIO;
            let pressed = |w: u32, q: Vec3| {
                let w = w as usize;
                labels.parts[w] != part && pressed_together((q - x).norm_squared(), labels.rest[w], rest, ratio2)
            };
            let partner = labels.grid.nearest_within_where(x, reach2, pressed);
            self.pressed[i] = partner.is_some();
            if let Some((w, _)) = partner
                && classify(surface, view, x, w, u32::MAX, InsideTest::PseudoNormal).signed_distance < -HIDDEN_DEPTH_M
            {
                self.cover[i] = w;
                self.hidden += 1;
            }
        }
        Some(())
    }
}

/// `c` (an answer for `p` found on the body), or `p` measured against the part that
/// covers `c`'s skin where that skin is hidden and the part holds `p` further in.
///
/// Only an answer outside (and within [`HIDDEN_REACH_M`]) is looked at: an answer
/// inside is kept as it is. The covering part is reached by a walk over its own
/// vertices only (a walk over the whole body would come back to the hidden sheet,
/// which is nearer), and measured around the walk's end.
pub fn union_answer(
    surface: &BodySurface,
    view: &BodyView<'_>,
    labels: PartLabels<'_>,
    hidden: &mut HiddenSkin,
    p: Vec3,
    c: Contact,
    test: InsideTest,
) -> Contact {
    if !(c.signed_distance > 0.0 && c.signed_distance < HIDDEN_REACH_M) {
        return c;
    }
    // Any corner: the one nearest the closest point alone found the walking blouse's
    // deep vertices three times as often (0.002 → 0.006% of checked vertices).
    let Some(&corners) = surface.triangles().get(c.triangle as usize) else { return c };
    let Some(w) = corners.into_iter().find_map(|v| hidden.cover(surface, view, labels, v)) else { return c };
    // Over the covering part's vertices only.
    let part = labels.parts[w as usize];
    let (end, _, _) = walk_where(surface, view, p, w, COVER_WALK_STEPS, |n| labels.parts[n as usize] == part);
    let other = classify(surface, view, p, end, u32::MAX, test);
    if other.signed_distance < c.signed_distance { other } else { c }
}

/// The generalized winding number of the body's surface at `p` (Jacobson et al. 2013):
/// the solid angle its triangles subtend, over 4π. About 1 inside, 0 outside, 2 where
/// two parts overlap, however the skin passes through itself, so it settles what the
/// closest point's side cannot where one part's skin lies inside another.
///
/// It reads every triangle (26,756 on the default body): for checks, not for each
/// step. `crates/nuno/tests/pipeline.rs` asks it where the exact oracle finds a
/// particle outside but near the skin.
pub fn winding_number(surface: &BodySurface, view: &BodyView<'_>, p: Vec3) -> f64 {
    let mut sum = 0.0f64;
    for t in 0..surface.triangles().len() as u32 {
        let [a, b, c] = view.triangle(surface, t).map(|x| (x - p).cast::<f64>());
        let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
        // Van Oosterom and Strackee's solid angle of a triangle seen from the origin.
        let det = a.dot(&b.cross(&c));
        let den = la * lb * lc + a.dot(&b) * lc + b.dot(&c) * la + c.dot(&a) * lb;
        sum += 2.0 * det.atan2(den);
    }
    sum / (4.0 * std::f64::consts::PI)
}

#[cfg(test)]
mod tests {
    use nuno_mesh::PolyMesh;
    use nuno_mesh::shapes::uv_sphere;

    use super::*;

    /// Two balls of radius 10 cm, 18 cm apart (they overlap by 2 cm), labelled 0 and
    /// 1: the skin of each inside the other is hidden, and a point in the overlap just
    /// outside ball 0's hidden skin, which reads outside on it, is inside ball 1.
    #[test]
    fn skin_inside_another_part_is_hidden_and_the_union_holds_the_point() {
        let (a, b) = (uv_sphere(Vec3::zeros(), 0.1, 64, 32), uv_sphere(Vec3::new(0.18, 0.0, 0.0), 0.1, 64, 32));
        let n_a = a.positions.len() as u32;
        let body = PolyMesh::joined(&[a, b]);
        let surface = BodySurface::new(&body).expect("two closed balls");
        let view = BodyView::still(&body.positions);
        let parts: Vec<u16> = (0..body.positions.len() as u32).map(|v| u16::from(v >= n_a)).collect();
        // At rest ball 1 stood 10 cm further off: the pose pressed the balls together.
        let shift = |v: u32| if v >= n_a { Vec3::new(0.1, 0.0, 0.0) } else { Vec3::zeros() };
        let rest: Vec<Vec3> = (0..body.positions.len() as u32).map(|v| body.positions[v as usize] + shift(v)).collect();
        let mut grid = VertexGrid::default();
        grid.rebuild(surface.vertices(), &view);
        let labels = PartLabels { parts: &parts, rest: &rest, grid: &grid };
        let mut hidden = HiddenSkin::default();
        hidden.begin(body.positions.len());
        let x = |v: u32| body.positions[v as usize].x;
        // Ball 0's vertex nearest ball 1 lies 2 cm inside it: hidden, covered by ball 1.
        let deep = (0..n_a).max_by(|&u, &v| x(u).total_cmp(&x(v))).expect("vertices");
        let cover = hidden.cover(&surface, &view, labels, deep).expect("ball 0's skin inside ball 1");
        assert_eq!(parts[cover as usize], 1);
        // Its far side is not.
        let far = (0..n_a).min_by(|&u, &v| x(u).total_cmp(&x(v))).expect("vertices");
        assert_eq!(hidden.cover(&surface, &view, labels, far), None);
        // Pressed where the other ball's skin came nearer than at rest, inside it or not.
        assert!(hidden.pressed(&surface, &view, labels, deep) && !hidden.pressed(&surface, &view, labels, far));
        // 5 mm outside ball 0, 2.5 cm inside ball 1.
        let p = Vec3::new(0.105, 0.0, 0.0);
        let on_a = classify(&surface, &view, p, deep, u32::MAX, InsideTest::PseudoNormal);
        assert!((on_a.signed_distance - 0.005).abs() < 0.001, "{on_a:?}");
        let u = union_answer(&surface, &view, labels, &mut hidden, p, on_a, InsideTest::PseudoNormal);
        assert!((u.signed_distance + 0.025).abs() < 0.001, "inside ball 1 by 2.5 cm: {u:?}");
        assert_eq!(parts[surface.triangles()[u.triangle as usize][0] as usize], 1);
        // An answer inside is kept, and without labels nothing is hidden.
        let inside = Contact { signed_distance: -0.001, ..on_a };
        assert_eq!(union_answer(&surface, &view, labels, &mut hidden, p, inside, InsideTest::PseudoNormal), inside);
        let none = PartLabels { parts: &[], rest: &rest, grid: &grid };
        assert_eq!(union_answer(&surface, &view, none, &mut hidden, p, on_a, InsideTest::PseudoNormal), on_a);
        let (looked, found) = hidden.counts();
        assert!(looked >= 2 && found >= 1, "{looked} {found}");
        // Had the balls overlapped at rest too, nothing would be hidden (a seam).
        hidden.begin(body.positions.len());
        assert_eq!(hidden.counts(), (0, 0));
        let as_at_rest = PartLabels { rest: &body.positions, ..labels };
        assert_eq!(hidden.cover(&surface, &view, as_at_rest, deep), None);
        assert_eq!(union_answer(&surface, &view, as_at_rest, &mut hidden, p, on_a, InsideTest::PseudoNormal), on_a);
        // The winding number says what the closest point's side could not.
        let w = |q: Vec3| winding_number(&surface, &view, q);
        assert!((w(p) - 1.0).abs() < 1e-6, "inside ball 1: {}", w(p));
        assert!((w(Vec3::new(0.09, 0.0, 0.0)) - 2.0).abs() < 1e-6, "inside both");
        assert!(w(Vec3::new(-0.15, 0.0, 0.0)).abs() < 1e-6, "outside both");
    }
}
