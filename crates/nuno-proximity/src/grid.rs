//! A hashed uniform grid of body vertex positions, rebuilt once per frame, for finding
//! the nearest vertex to a point exactly where the walks of [`crate::NearestCache`]
//! end in the wrong basin.
//!
//! Why a grid and not the walks alone: a downhill walk over the vertex graph stops at
//! a local minimum of the vertex distance. Near the body those are the global one,
//! but a particle a few centimetres out (a skirt panel between the legs, a hem beside
//! a swinging thigh) has minima on several body parts, and the walk keeps whichever it
//! was in. Measured on the pipeline's six acceptance runs (`tests/pipeline.rs`, before
//! the grid): of the cached closest points more than 5 mm from the exact one (ties
//! aside), 48–96% lay on a triangle of the body's nearest vertex, which the cache did
//! not hold, and in 25–71% that vertex was more than five graph steps from the
//! cache's.
//!
//! Why hashed: the table has a fixed number of buckets chosen from the vertex count,
//! so a rebuild allocates nothing however the body's bounding box moves, and two cells
//! that share a bucket only cost a few extra distances in a query (every candidate's
//! distance is computed, so a shared bucket cannot give a wrong answer).

use crate::{BodyView, Vec3};

/// How far from a vertex another vertex must be to stand for another body part (m):
/// three body edges, beyond the one-ring and the second ring
/// ([`VertexGrid::nearest_part_away`]).
pub const OTHER_PART_APART_M: f32 = 0.03;

/// Cell edge (m): about two body edges, so a point within a centimetre of the body
/// searches a few cells of ~10 vertices each.
const CELL_M: f32 = 0.05;

/// A hashed grid of some body vertices' positions.
#[derive(Clone, Debug, Default)]
pub struct VertexGrid {
    /// Bucket `b` holds `items[start[b]..start[b + 1]]`.
    start: Vec<u32>,
    /// Vertex ids, grouped by bucket.
    items: Vec<u32>,
    /// Their positions, in the same order (a query reads them in sequence).
    item_positions: Vec<Vec3>,
    /// Per input vertex, its bucket and position (scratch for the counting sort, so
    /// each position is gathered from the view once; bucket `u32::MAX`: left out, its
    /// position not finite).
    bucket_of: Vec<(u32, Vec3)>,
}

impl VertexGrid {
    /// Refills the grid with `vertices` at their positions in `view`. Allocates only
    /// when the vertex count grows.
    pub fn rebuild(&mut self, vertices: &[u32], view: &BodyView<'_>) {
        // A cell holds ~5 vertices of a body surface (cells of two edges, crossed by a
        // sheet), so a bucket per four vertices keeps most cells alone in theirs.
        let n_buckets = (vertices.len() / 4).next_power_of_two().max(64);
        let mask = n_buckets as u32 - 1;
        self.start.clear();
        self.start.resize(n_buckets + 1, 0);
        self.bucket_of.clear();
        for &v in vertices {
            let p = view.position(v);
            let b = match cell_of(p) {
                Some(c) => hash(c) & mask,
                None => u32::MAX,
            };
            self.bucket_of.push((b, p));
            if b != u32::MAX {
                self.start[b as usize + 1] += 1;
            }
        }
        for b in 0..n_buckets {
            self.start[b + 1] += self.start[b];
        }
        let n_items = self.start[n_buckets] as usize;
        self.items.clear();
        self.items.resize(n_items, 0);
        self.item_positions.clear();
        self.item_positions.resize(n_items, Vec3::zeros());
        // Place each vertex at the end of its bucket's free range, counting down from
        // the next bucket's start: after the pass every start is back where it began.
        for (&v, &(b, p)) in vertices.iter().zip(&self.bucket_of).rev() {
            if b == u32::MAX {
                continue;
            }
            let slot = &mut self.start[b as usize + 1];
            *slot -= 1;
            self.items[*slot as usize] = v;
            self.item_positions[*slot as usize] = p;
        }
        // `start[b + 1]` now holds where bucket `b` begins: shift the starts down.
        self.start.rotate_left(1);
        self.start[n_buckets] = n_items as u32;
    }

    /// The vertex nearest to `p` among those strictly nearer than `sqrt(within2)`, with
    /// its squared distance; `None` if there is none (or the grid is empty).
    pub fn nearest_within(&self, p: Vec3, within2: f32) -> Option<(u32, f32)> {
        self.nearest_within_where(p, within2, |_, _| true)
    }

    /// [`VertexGrid::nearest_within`] among the vertices another body part away from
    /// `at`: more than [`OTHER_PART_APART_M`] from it.
    pub fn nearest_part_away(&self, p: Vec3, within2: f32, at: Vec3) -> Option<(u32, f32)> {
        self.nearest_part_away_or(p, within2, at, |_| false)
    }

    /// [`VertexGrid::nearest_part_away`], also counting as another part a vertex
    /// nearer to `at` that `other(vertex)` says is one (a vertex labelled another
    /// part, say).
    pub fn nearest_part_away_or(
        &self,
        p: Vec3,
        within2: f32,
        at: Vec3,
        mut other: impl FnMut(u32) -> bool,
    ) -> Option<(u32, f32)> {
        let apart2 = OTHER_PART_APART_M * OTHER_PART_APART_M;
        self.nearest_within_where(p, within2, |w, q| (q - at).norm_squared() > apart2 || other(w))
    }

    /// [`VertexGrid::nearest_within`] among the vertices `keep(vertex, position)`
    /// accepts.
    pub fn nearest_within_where(
        &self,
        p: Vec3,
        within2: f32,
        mut keep: impl FnMut(u32, Vec3) -> bool,
    ) -> Option<(u32, f32)> {
        let n_buckets = self.start.len().checked_sub(1)?;
        if n_buckets == 0 || self.items.is_empty() || !(within2 > 0.0) || !within2.is_finite() {
            return None;
        }
        let mask = n_buckets as u32 - 1;
        let r = within2.sqrt();
        let lo = cell_of(p - Vec3::repeat(r))?;
        let hi = cell_of(p + Vec3::repeat(r))?;
        // Squared gap from `p` to each cell slab along each axis: a cell farther than
        // the best found so far is skipped without touching its bucket.
        let gap = |axis: usize, c: i32| {
            let (a, b) = (c as f32 * CELL_M, (c + 1) as f32 * CELL_M);
            let d = (a - p[axis]).max(p[axis] - b).max(0.0);
            d * d
        };
        let mut best: Option<(u32, f32)> = None;
        let mut best2 = within2;
        let mut search = |cell: [i32; 3], best2: &mut f32| {
            let b = (hash(cell) & mask) as usize;
            let (s, e) = (self.start[b] as usize, self.start[b + 1] as usize);
            for (k, q) in self.item_positions[s..e].iter().enumerate() {
                let d2 = (q - p).norm_squared();
                if d2 < *best2 && keep(self.items[s + k], *q) {
                    *best2 = d2;
                    best = Some((self.items[s + k], d2));
                }
            }
        };
        // The cell holding `p` first: what it finds prunes most of the others (the
        // try-on of pants and blouse on CMU 02_01, its detail collision: 23.1–24.5 →
        // 22.5–23.3 ms per frame, three runs alternately; the same OBJ frames).
        let own = cell_of(p)?;
        search(own, &mut best2);
        for z in lo[2]..=hi[2] {
            let gz = gap(2, z);
            for y in lo[1]..=hi[1] {
                let gyz = gz + gap(1, y);
                if gyz >= best2 {
                    continue;
                }
                for x in lo[0]..=hi[0] {
                    if gyz + gap(0, x) >= best2 || [x, y, z] == own {
                        continue;
                    }
                    search([x, y, z], &mut best2);
                }
            }
        }
        best
    }
}

/// The cell holding `p`; `None` for a position that is not finite or beyond ±40 km
/// (outside `i32` cells).
fn cell_of(p: Vec3) -> Option<[i32; 3]> {
    const LIMIT: f32 = 2.0e9 * CELL_M / 1000.0;
    if !p.iter().all(|c| c.is_finite() && c.abs() < LIMIT) {
        return None;
    }
    Some([0, 1, 2].map(|k| floor_i32(p[k] / CELL_M)))
}

/// `x.floor() as i32` for |x| < 2³¹, without the libm call `floor` is on targets
/// without SSE4.1 (measured: a third of a rebuild).
fn floor_i32(x: f32) -> i32 {
    let t = x as i32;
    if (t as f32) > x { t - 1 } else { t }
}

/// Spatial hash of a cell (Teschner et al. 2003).
fn hash(c: [i32; 3]) -> u32 {
    (c[0] as u32).wrapping_mul(73_856_093)
        ^ (c[1] as u32).wrapping_mul(19_349_663)
        ^ (c[2] as u32).wrapping_mul(83_492_791)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over the same vertices.
    fn brute(pos: &[Vec3], p: Vec3, within2: f32) -> Option<(u32, f32)> {
        pos.iter()
            .enumerate()
            .map(|(i, q)| (i as u32, (q - p).norm_squared()))
            .filter(|&(_, d2)| d2 < within2)
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    #[test]
    fn nearest_within_matches_brute_force() {
        // A deterministic cloud around the origin, some of it on far cells that share
        // buckets with near ones.
        let mut seed = 12345u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        let mut pos: Vec<Vec3> = (0..2000).map(|_| Vec3::new(rnd(), rnd(), rnd()) * 0.6).collect();
        pos.push(Vec3::new(f32::NAN, 0.0, 0.0));
        pos.push(Vec3::new(100.0, -50.0, 3.0));
        let ids: Vec<u32> = (0..pos.len() as u32).collect();
        let mut grid = VertexGrid::default();
        grid.rebuild(&ids, &BodyView::still(&pos));
        let finite: Vec<Vec3> = pos.iter().map(|p| if p.x.is_finite() { *p } else { Vec3::repeat(1e9) }).collect();
        for k in 0..500 {
            let p = Vec3::new(rnd(), rnd(), rnd()) * 0.8;
            let within2 = [1e-4, 1e-3, 4e-3, 0.04][k % 4];
            assert_eq!(grid.nearest_within(p, within2), brute(&finite, p, within2), "query {k} at {p:?}");
        }
        assert_eq!(grid.nearest_within(Vec3::new(100.0, -50.0, 3.001), 1e-4).map(|x| x.0), Some(2001));
        assert_eq!(grid.nearest_within(Vec3::new(f32::NAN, 0.0, 0.0), 1.0), None);
        assert_eq!(grid.nearest_within(Vec3::zeros(), f32::INFINITY), None);
    }

    #[test]
    fn a_rebuild_forgets_the_last_positions() {
        let a = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.1, 0.0, 0.0)];
        let b = [Vec3::new(0.5, 0.5, 0.5), Vec3::new(0.0, 0.0, 0.001)];
        let mut grid = VertexGrid::default();
        grid.rebuild(&[0, 1], &BodyView::still(&a));
        assert_eq!(grid.nearest_within(Vec3::zeros(), 1.0), Some((0, 0.0)));
        grid.rebuild(&[0, 1], &BodyView::still(&b));
        assert_eq!(grid.nearest_within(Vec3::zeros(), 1.0).map(|x| x.0), Some(1));
        grid.rebuild(&[], &BodyView::still(&b));
        assert_eq!(grid.nearest_within(Vec3::zeros(), 1.0), None);
    }
}
