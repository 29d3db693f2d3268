//! Orthographic views for `draw.wgsl` and its twin: the image size that frames some
//! points and the [`DrawParams`] that place them in it.

use crate::layout::DrawParams;

type V3 = [f32; 3];

fn dot(a: V3, b: V3) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// An orthographic view framing some points: the image's size, and `draw.wgsl`'s
/// parameters for a mesh in it ([`View::params`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The view's rotation, row by row (x right, y up, z towards the viewer).
    rows: [V3; 3],
    /// The framed points' centre in the view (m).
    centre: V3,
    /// Pixels a metre.
    scale: f32,
    /// The nearest point's view depth (m) and the depth range (m).
    near: f32,
    range: f32,
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
}

impl View {
    /// The view from `azimuth_deg` (degrees about +Y, 0 looking along −Z; NaN: from
    /// the top, looking down −Y) that frames `points` `height` pixels high with a 5%
    /// border, as wide as they are (16 px to four times the height).
    pub fn fit(points: impl IntoIterator<Item = V3>, azimuth_deg: f32, height: u32) -> View {
        let (s, c) = azimuth_deg.to_radians().sin_cos();
        let rows = if azimuth_deg.is_nan() {
            [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]
        } else {
            [[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]]
        };
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in points {
            for k in 0..3 {
                let q = dot(rows[k], p);
                lo[k] = lo[k].min(q);
                hi[k] = hi[k].max(q);
            }
        }
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-6) * 1.05;
        let width =
            ((hi[0] - lo[0]) / (hi[1] - lo[1]).max(1e-6) * height as f32).clamp(16.0, 4.0 * height as f32) as u32;
        let range = (hi[2] - lo[2]).max(1e-6) * 1.02;
        let centre = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        View { rows, centre, scale: height as f32 / span, near: hi[2], range, width, height }
    }

    /// `draw.wgsl`'s parameters for a mesh of `colour`: world to normalised device
    /// coordinates (x and y at the view's scale, the depth from just before the
    /// nearest point, 0, to just past the farthest, 1), the light fixed in the view (up,
    /// right and towards the viewer), ambient 0.25 and diffuse 0.75.
    pub fn params(&self, colour: V3) -> DrawParams {
        let r = self.rows;
        let (sx, sy) = (2.0 * self.scale / self.width as f32, 2.0 * self.scale / self.height as f32);
        let row = |r: V3, k: f32, offset: f32| [k * r[0], k * r[1], k * r[2], offset];
        // In the world: the rotation's transpose of the view's light.
        let l = [0.3f32, 0.5, 1.0];
        let n = dot(l, l).sqrt();
        let light = [0, 1, 2].map(|a| (r[0][a] * l[0] + r[1][a] * l[1] + r[2][a] * l[2]) / n);
        DrawParams {
            row_x: row(r[0], sx, -sx * self.centre[0]),
            row_y: row(r[1], sy, -sy * self.centre[1]),
            row_z: row(r[2], -1.0 / self.range, (self.near + 0.01 * self.range) / self.range),
            light: [light[0], light[1], light[2], 0.0],
            colour: [colour[0], colour[1], colour[2], 1.0],
            shading: [0.25, 0.75, 0.0, 0.0],
        }
    }
}
