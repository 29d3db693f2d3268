//! How the body moved in one frame, part by part: a rigid motion per part and how far
//! its vertices strayed from it, so that a distance to the body measured last frame
//! still bounds the distance now for a point that moved with the body.

use nalgebra::Matrix3;

use crate::{BodySurface, Vec3};

/// The body's motion over one frame as a rigid motion per part (the vertices whose
/// label is the same: the bone that moves them most, say) plus each part's largest
/// departure from it, fitted to the part's vertex positions at the frame's start and
/// end (Kabsch). It turns a distance to the body measured last frame into a lower
/// bound on the distance now ([`BodyMotion::lower_bound`]).
///
/// A point that moved with a limb keeps nearly its distance to it: what a bound built
/// from the farthest any body vertex moved (a hand or a foot, 4–6 cm a frame in a
/// walk) takes off, this takes off only the part's departure from its rigid motion and
/// the point's departure from that motion. Where the rigid fit is poor (a part whose
/// skin stretches, a jump in the clip) the departure is large and the bound is merely
/// weak: it is computed from every vertex, so it never claims too much.
///
/// Built once for a [`BodySurface`] (its triangles make the parts); [`BodyMotion::update`]
/// once per frame, from the positions the last bound was measured on to this frame's.
#[derive(Clone, Debug)]
pub struct BodyMotion {
    /// Per part, the range of its vertices in `vertices`.
    ranges: Vec<std::ops::Range<usize>>,
    /// The vertices of each part's triangles (body vertex indices; a vertex where
    /// parts meet is in each of them).
    vertices: Vec<u32>,
    /// Per part, the limb it belongs to (see [`BodyMotion::new`]).
    limbs: Vec<u16>,
    /// Per part, its motion over the last frame.
    steps: Vec<PartStep>,
    /// Which parts come near each cell of a grid over the body (see [`PartGrid`]).
    grid: PartGrid,
    updated: bool,
    /// How many positions an update needs: one past the largest vertex of a part.
    n_positions: usize,
}

/// A coarse grid over the body's box, each cell with a mask of the parts whose box
/// comes within [`PART_REACH_M`] of it, so that a bound looks at the two or three
/// parts near its point and not at every part (the blouse's region has 25).
#[derive(Clone, Debug, Default)]
struct PartGrid {
    origin: Vec3,
    cell: Vec3,
    dims: [usize; 3],
    /// Per cell (x fastest), bit `k` set where part `k` comes near; parts from the
    /// 64th on are always looked at.
    masks: Vec<u64>,
}

/// The cell size of [`PartGrid`] (m): a few times the reach, so a limb's box covers a
/// few cells across.
const PART_CELL_M: f32 = 0.08;

/// How near a part's box must come to a cell for the cell to list it (m). A part not
/// listed at a point's cell is at least this far from the point, so bounds are capped
/// here: beyond the 2–3 cm the surface stage needs.
pub const PART_REACH_M: f32 = 0.05;

impl PartGrid {
    /// The grid for parts `steps` (their boxes).
    fn build(&mut self, steps: &[PartStep]) {
        let finite = |s: &&PartStep| s.min.iter().chain(s.max.iter()).all(|c| c.is_finite());
        let (mut lo, mut hi) = (Vec3::repeat(f32::INFINITY), Vec3::repeat(f32::NEG_INFINITY));
        for s in steps.iter().filter(finite) {
            lo = lo.inf(&s.min);
            hi = hi.sup(&s.max);
        }
        self.masks.clear();
        if !(lo.x <= hi.x) {
            self.dims = [0; 3];
            return;
        }
        self.origin = lo - Vec3::repeat(PART_REACH_M);
        let extent = hi - lo + Vec3::repeat(2.0 * PART_REACH_M);
        // (A body is a few metres at most; a huge box gets a coarse grid, not a huge one.)
        self.dims = [0, 1, 2].map(|k| ((extent[k] / PART_CELL_M).ceil() as usize).clamp(1, 64));
        self.cell = Vec3::from_fn(|k, _| extent[k] / self.dims[k] as f32);
        let cell = |k: usize| self.cell[k];
        self.masks.resize(self.dims.iter().product(), 0);
        for (p, s) in steps.iter().enumerate().take(64) {
            if !finite(&s) {
                continue;
            }
            let range = |k: usize| {
                let a = ((s.min[k] - PART_REACH_M - self.origin[k]) / cell(k)).floor().max(0.0) as usize;
                let b = ((s.max[k] + PART_REACH_M - self.origin[k]) / cell(k)).floor().max(0.0) as usize;
                a.min(self.dims[k] - 1)..=b.min(self.dims[k] - 1)
            };
            for z in range(2) {
                for y in range(1) {
                    for x in range(0) {
                        self.masks[x + self.dims[0] * (y + self.dims[1] * z)] |= 1 << p;
                    }
                }
            }
        }
    }

    /// The mask of the cell holding `p`; `None` outside the grid (no part near).
    fn mask(&self, p: Vec3) -> Option<u64> {
        let mut index = 0;
        for k in (0..3).rev() {
            let cell = (p[k] - self.origin[k]) / self.cell[k];
            if !(cell >= 0.0 && cell < self.dims[k] as f32) {
                return None;
            }
            index = index * self.dims[k] + cell as usize;
        }
        self.masks.get(index).copied()
    }
}

/// One part's motion over a frame: `x ↦ to + rotation (x − from)`, with how far its
/// vertices (and its triangles, their convex hulls) stray from it, and a box holding
/// the part all through the frame.
#[derive(Clone, Copy, Debug)]
struct PartStep {
    rotation: Matrix3<f32>,
    from: Vec3,
    to: Vec3,
    /// The largest departure of a vertex of the part from the rigid motion, plus the
    /// most its chord from start to end strays from the rigid path (m).
    slack: f32,
    /// `1 − cos(θ/2)` for the rotation's angle `θ`: a point at distance `r` from the
    /// centre strays at most `r` times this between its chord and its arc.
    sagitta: f32,
    /// A box holding the part at the frame's start and end, and so in between.
    min: Vec3,
    max: Vec3,
}

impl BodyMotion {
    /// The parts of `surface`: each triangle joins the part of its first corner, by
    /// `labels` (one per body vertex; empty, or too short, for a single part). `limbs`
    /// (per body vertex, the same way) groups the parts into limbs, each part taking
    /// its first vertex's: where parts of two limbs come near a point, no bound is
    /// given (see [`BodyMotion::lower_bound`]).
    pub fn new(surface: &BodySurface, labels: &[u16], limbs: &[u16]) -> BodyMotion {
        let label = |v: u32| labels.get(v as usize).copied().unwrap_or(0);
        let mut parts: Vec<u16> = surface.triangles().iter().map(|t| label(t[0])).collect();
        parts.sort_unstable();
        parts.dedup();
        let index = |l: u16| parts.binary_search(&l).unwrap_or(0);
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); parts.len()];
        for t in surface.triangles() {
            members[index(label(t[0]))].extend_from_slice(t);
        }
        let (mut ranges, mut vertices) = (Vec::with_capacity(parts.len()), Vec::new());
        let mut part_limbs = Vec::with_capacity(parts.len());
        for mut m in members {
            m.sort_unstable();
            m.dedup();
            part_limbs.push(m.first().and_then(|&v| limbs.get(v as usize)).copied().unwrap_or(0));
            let start = vertices.len();
            vertices.extend(m);
            ranges.push(start..vertices.len());
        }
        let n_positions = vertices.iter().max().map_or(0, |&v| v as usize + 1);
        BodyMotion {
            n_positions,
            steps: Vec::with_capacity(ranges.len()),
            ranges,
            vertices,
            limbs: part_limbs,
            grid: PartGrid::default(),
            updated: false,
        }
    }

    /// Fits each part's motion from `previous` to `current` (positions per body vertex,
    /// m): the frame since the distances to be bounded were measured.
    pub fn update(&mut self, previous: &[Vec3], current: &[Vec3]) {
        self.steps.clear();
        self.updated = false;
        if previous.len().min(current.len()) < self.n_positions {
            return;
        }
        for range in &self.ranges {
            let members = &self.vertices[range.clone()];
            self.steps.push(fit_part(members, previous, current));
        }
        self.grid.build(&self.steps);
        // Positions that are not finite bound nothing.
        self.updated =
            self.steps.iter().all(|s| s.slack.is_finite() && s.min.iter().chain(s.max.iter()).all(|c| c.is_finite()));
    }

    /// A lower bound on the distance to the body now (m) of a point now at `now` that
    /// was at `then` at the frame's start, `distance_then` from the body there (the
    /// distance to the surface's triangles, positive outside); `f32::NEG_INFINITY`
    /// where it bounds nothing: the point was inside, no update was made, or boxes of
    /// parts of two limbs come within `distance_then` and 3 cm of its path (there the
    /// skin folds through itself, and the sign of a nearest-feature distance can
    /// change with no surface crossed).
    ///
    /// Per part it is the larger of the distance to the part's box and
    /// `distance_then` less the point's departure from the part's rigid motion and the
    /// part's own, and the bound is the smallest over the parts, and at most
    /// [`PART_REACH_M`] less how far the point moved. It holds all along the frame
    /// (vertices and point moving on straight lines), so a positive bound also says the
    /// point stayed outside.
    pub fn lower_bound(&self, then: Vec3, now: Vec3, distance_then: f32) -> f32 {
        if !self.updated || !(distance_then > 0.0) {
            return f32::NEG_INFINITY;
        }
        // Parts not listed at the point's cell are PART_REACH_M from it or farther.
        let moved = (now - then).norm();
        let mut best = PART_REACH_M - moved;
        let Some(mask) = self.grid.mask(now) else { return best };
        let (lo, hi) = (then.inf(&now), then.sup(&now));
        let listed = (0..self.steps.len().min(64)).filter(|&k| mask & (1 << k) != 0);
        let mut limb = None;
        for k in listed.chain(64..self.steps.len()) {
            let s = &self.steps[k];
            // The gap between the point's path and the part's box, axis by axis.
            let gap = (s.min - hi).sup(&(lo - s.max)).sup(&Vec3::zeros()).norm();
            // Two limbs near: where they meet, skinning folds the skin through itself,
            // and a point's nearest sheet can change sides without the point crossing
            // any (the walking blouse's side, 19 mm outside one frame, 23.5 mm inside
            // the next, the distance never under 19 mm in between).
            if gap < distance_then + LIMB_REACH_M && *limb.get_or_insert(self.limbs[k]) != self.limbs[k] {
                return f32::NEG_INFINITY;
            }
            if gap >= best {
                continue;
            }
            let carried = s.to + s.rotation * (then - s.from);
            let rigid = distance_then - (now - carried).norm() - s.slack - s.sagitta * (then - s.from).norm();
            best = best.min(gap.max(rigid));
        }
        best
    }
}

/// How much nearer than the point's distance another limb's box must come for
/// [`BodyMotion::lower_bound`] to give no bound (m): a limb sweeps 3 cm past a point
/// in a frame of a walk.
const LIMB_REACH_M: f32 = 0.03;

/// The rigid motion of the vertices `members` from `previous` to `current`, with its
/// slack (see [`PartStep`]).
fn fit_part(members: &[u32], previous: &[Vec3], current: &[Vec3]) -> PartStep {
    let Some(&first) = members.first() else {
        return PartStep {
            rotation: Matrix3::identity(),
            from: Vec3::zeros(),
            to: Vec3::zeros(),
            slack: 0.0,
            sagitta: 0.0,
            min: Vec3::repeat(f32::INFINITY),
            max: Vec3::repeat(f32::NEG_INFINITY),
        };
    };
    // Centroids, then the cross-covariance about them, both relative to the first
    // vertex so that the sums keep their precision far from the origin.
    let (a0, b0) = (previous[first as usize], current[first as usize]);
    let (mut sa, mut sb) = (Vec3::zeros(), Vec3::zeros());
    let (mut min, mut max) = (a0.inf(&b0), a0.sup(&b0));
    for &v in members {
        let (a, b) = (previous[v as usize], current[v as usize]);
        sa += a - a0;
        sb += b - b0;
        min = min.inf(&a).inf(&b);
        max = max.sup(&a).sup(&b);
    }
    let count = members.len() as f32;
    let (ca, cb) = (sa / count, sb / count);
    let mut h = Matrix3::zeros();
    for &v in members {
        let (a, b) = (previous[v as usize] - a0 - ca, current[v as usize] - b0 - cb);
        h += a * b.transpose();
    }
    let rotation = kabsch_rotation(&h);
    let (from, to) = (a0 + ca, b0 + cb);
    let (mut departure, mut radius) = (0.0f32, 0.0f32);
    for &v in members {
        let a = previous[v as usize];
        let carried = to + rotation * (a - from);
        let off = (current[v as usize] - carried).norm();
        // (`max` would drop a NaN: a position that is not finite bounds nothing.)
        departure = if off.is_nan() { f32::INFINITY } else { departure.max(off) };
        radius = radius.max((a - from).norm());
    }
    let cos = ((rotation.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let sagitta = 1.0 - ((1.0 + cos) * 0.5).sqrt();
    PartStep { rotation, from, to, slack: departure + radius * sagitta, sagitta, min, max }
}

/// The proper rotation `R` that best maps the points whose cross-covariance (start
/// times end, transposed) is `h` onto each other (Kabsch); identity where the SVD fails
/// (the bound then stays sound, only weaker).
fn kabsch_rotation(h: &Matrix3<f32>) -> Matrix3<f32> {
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else { return Matrix3::identity() };
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v * Matrix3::from_diagonal(&Vec3::new(1.0, 1.0, d)) * u.transpose();
    if r.iter().all(|x| x.is_finite()) { r } else { Matrix3::identity() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closest_point_on_triangle;
    use nuno_mesh::shapes;

    /// Two balls of 10 cm, each with its own label, the second's centre 0.5 m along x.
    fn two_balls() -> (BodySurface, Vec<u16>, Vec<Vec3>) {
        balls_apart(0.5)
    }

    /// Two balls of 10 cm, each with its own label, centres `apart` (m) along x.
    fn balls_apart(apart: f32) -> (BodySurface, Vec<u16>, Vec<Vec3>) {
        let mut mesh = shapes::uv_sphere(Vec3::zeros(), 0.1, 24, 12);
        let other = shapes::uv_sphere(Vec3::new(apart, 0.0, 0.0), 0.1, 24, 12);
        let offset = mesh.n_vertices() as u32;
        let mut labels = vec![0u16; mesh.n_vertices()];
        labels.extend(std::iter::repeat_n(1u16, other.n_vertices()));
        mesh.positions.extend_from_slice(&other.positions);
        for mut f in other.faces {
            f.vertices_mut().iter_mut().for_each(|v| *v += offset);
            mesh.faces.push(f);
        }
        let positions = mesh.positions.clone();
        (BodySurface::new(&mesh).expect("two balls"), labels, positions)
    }

    /// The exact distance from `p` to `surface` at `positions`.
    fn distance(surface: &BodySurface, positions: &[Vec3], p: Vec3) -> f32 {
        let near = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|v| positions[v as usize]);
            closest_point_on_triangle(p, a, b, c).dist2.sqrt()
        };
        surface.triangles().iter().map(near).fold(f32::INFINITY, f32::min)
    }

    #[test]
    fn a_point_carried_with_a_rigid_part_keeps_its_distance() {
        let (surface, labels, before) = two_balls();
        let turn = nalgebra::Rotation3::from_axis_angle(&Vec3::z_axis(), 0.1);
        let shift = Vec3::new(0.0, 0.03, 0.0);
        let after: Vec<Vec3> =
            before.iter().zip(&labels).map(|(p, &l)| if l == 0 { turn * p + shift } else { *p }).collect();
        let mut motion = BodyMotion::new(&surface, &labels, &[]);
        motion.update(&before, &after);
        // 2 cm off the first ball, carried along with it: nearly 2 cm still, where the
        // farthest vertex moved 3 cm and more. What goes is the chord's departure from
        // the arc, for the ball and for the point (0.1 rad: 0.125 and 0.15 mm).
        let then = Vec3::new(-0.12, 0.0, 0.0);
        let now = turn * then + shift;
        let bound = motion.lower_bound(then, now, 0.02);
        assert!(bound > 0.0197 && bound <= 0.02 + 1e-6, "{bound}");
        let travel = before.iter().zip(&after).map(|(a, b)| (b - a).norm()).fold(0.0f32, f32::max);
        assert!(0.02 - (now - then).norm() - travel < 0.0, "the travel bound proves nothing here");
        // Left behind while the ball came 3 cm nearer: 4 cm then, 1 cm now.
        let above = Vec3::new(0.0, 0.14, 0.0);
        let (then_d, now_d) = (distance(&surface, &before, above), distance(&surface, &after, above));
        assert!((then_d - now_d - 0.03).abs() < 1e-3, "{then_d} {now_d}");
        let stayed = motion.lower_bound(above, above, then_d);
        assert!(stayed > 0.0 && stayed <= now_d + 1e-6, "{stayed} {now_d}");
    }

    #[test]
    fn the_bound_never_exceeds_the_true_distance() {
        let (surface, labels, before) = two_balls();
        // A non-rigid motion: the first ball squashed along y, the second moved.
        let after: Vec<Vec3> = before
            .iter()
            .zip(&labels)
            .map(|(p, &l)| if l == 0 { Vec3::new(p.x, 0.8 * p.y, p.z) } else { p + Vec3::new(-0.05, 0.0, 0.0) })
            .collect();
        let mut motion = BodyMotion::new(&surface, &labels, &[]);
        motion.update(&before, &after);
        let mut checked = 0;
        for k in 0..200 {
            let a = k as f32 * 0.731;
            let then = Vec3::new(0.25 + 0.3 * a.cos(), 0.2 * (1.7 * a).sin(), 0.15 * (0.3 * a).cos());
            let now = then + 0.01 * Vec3::new((2.1 * a).sin(), (1.3 * a).cos(), 0.5);
            let d_then = distance(&surface, &before, then);
            let bound = motion.lower_bound(then, now, d_then);
            assert!(bound <= distance(&surface, &after, now) + 1e-5, "point {k}: {bound}");
            checked += usize::from(bound > 0.0);
        }
        assert!(checked > 50, "only {checked} points bounded");
    }

    #[test]
    fn no_bound_where_two_limbs_come_near() {
        // Midway between balls 3 cm apart: as two parts of one limb they bound the
        // still point; as two limbs, not.
        let (surface, labels, before) = balls_apart(0.23);
        let mid = Vec3::new(0.115, 0.0, 0.0);
        let d = distance(&surface, &before, mid);
        for (limbs, bounded) in [(vec![], true), (labels.clone(), false)] {
            let mut motion = BodyMotion::new(&surface, &labels, &limbs);
            motion.update(&before, &before);
            let bound = motion.lower_bound(mid, mid, d);
            assert_eq!(bound > 0.0, bounded, "limbs {:?}: {bound}", limbs.first());
        }
        // Near one ball, the other limb far: bounded.
        let (surface, labels, before) = two_balls();
        let mut motion = BodyMotion::new(&surface, &labels, &labels);
        motion.update(&before, &before);
        let near = Vec3::new(-0.12, 0.0, 0.0);
        assert!(motion.lower_bound(near, near, distance(&surface, &before, near)) > 0.019);
    }

    #[test]
    fn no_bound_without_an_update_or_from_inside() {
        let (surface, labels, before) = two_balls();
        let mut motion = BodyMotion::new(&surface, &labels, &[]);
        assert_eq!(motion.lower_bound(Vec3::zeros(), Vec3::zeros(), 0.1), f32::NEG_INFINITY);
        motion.update(&before, &before);
        assert_eq!(motion.lower_bound(Vec3::zeros(), Vec3::zeros(), -0.01), f32::NEG_INFINITY);
        // A still body bounds what was measured (less the fit's rounding), up to the
        // reach of the part grid.
        let still = motion.lower_bound(Vec3::new(0.0, 0.13, 0.0), Vec3::new(0.0, 0.13, 0.0), 0.03);
        assert!((still - 0.03).abs() < 1e-4, "{still}");
        let far = motion.lower_bound(Vec3::new(0.0, 0.3, 0.0), Vec3::new(0.0, 0.3, 0.0), 0.2);
        assert!(far <= PART_REACH_M, "{far}");
        // A non-finite position: no bound.
        let mut broken = before.clone();
        broken[3].x = f32::NAN;
        motion.update(&before, &broken);
        assert_eq!(motion.lower_bound(Vec3::new(0.0, 0.13, 0.0), Vec3::new(0.0, 0.13, 0.0), 0.03), f32::NEG_INFINITY);
        // Positions for fewer vertices than the surface has: no update.
        motion.update(&before[..10], &before[..10]);
        assert_eq!(motion.lower_bound(Vec3::zeros(), Vec3::zeros(), 0.1), f32::NEG_INFINITY);
    }
}
