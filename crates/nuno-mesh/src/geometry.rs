//! Small geometric queries shared by the crates above (closest points).

use crate::Vec3;

/// Which feature of a triangle a closest point lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    /// Interior of the face.
    Face,
    /// Edge `k` (joining corners `k` and `k+1`).
    Edge(u8),
    /// Corner `k`.
    Vertex(u8),
}

/// The closest point of a triangle to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// The point.
    pub point: Vec3,
    /// Its barycentric coordinates (sum 1).
    pub bary: [f32; 3],
    /// The feature it lies on.
    pub feature: Feature,
    /// Squared distance from the query.
    pub dist2: f32,
}

/// Closest point on triangle `abc` to `p` (Ericson, *Real-Time Collision Detection*,
/// 5.1.5), with its barycentric coordinates and feature.
#[inline]
pub fn closest_point_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> ClosestPoint {
    let done = |bary: [f32; 3], feature| {
        let point = bary[0] * a + bary[1] * b + bary[2] * c;
        ClosestPoint { point, bary, feature, dist2: (p - point).norm_squared() }
    };
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return done([1.0, 0.0, 0.0], Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return done([0.0, 1.0, 0.0], Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return done([1.0 - v, v, 0.0], Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return done([0.0, 0.0, 1.0], Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return done([1.0 - w, 0.0, w], Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return done([0.0, 1.0 - w, w], Feature::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    if !(v.is_finite() && w.is_finite()) {
        // Degenerate triangle: fall back to its nearest corner.
        let (da, db, dc) = ((p - a).norm_squared(), (p - b).norm_squared(), (p - c).norm_squared());
        return if da <= db && da <= dc {
            done([1.0, 0.0, 0.0], Feature::Vertex(0))
        } else if db <= dc {
            done([0.0, 1.0, 0.0], Feature::Vertex(1))
        } else {
            done([0.0, 0.0, 1.0], Feature::Vertex(2))
        };
    }
    done([1.0 - v - w, v, w], Feature::Face)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn features_and_barycentrics() {
        let (a, b, c) = (Vec3::zeros(), Vec3::x(), Vec3::y());
        let inside = closest_point_on_triangle(Vec3::new(0.2, 0.2, 1.0), a, b, c);
        assert_eq!(inside.feature, Feature::Face);
        assert!((inside.point - Vec3::new(0.2, 0.2, 0.0)).norm() < 1e-6);
        assert!((inside.dist2 - 1.0).abs() < 1e-6);
        let edge = closest_point_on_triangle(Vec3::new(0.5, -1.0, 0.0), a, b, c);
        assert_eq!(edge.feature, Feature::Edge(0));
        assert!((edge.bary[1] - 0.5).abs() < 1e-6);
        let hyp = closest_point_on_triangle(Vec3::new(1.0, 1.0, 0.0), a, b, c);
        assert_eq!(hyp.feature, Feature::Edge(1));
        let corner = closest_point_on_triangle(Vec3::new(-1.0, -1.0, 0.0), a, b, c);
        assert_eq!(corner.feature, Feature::Vertex(0));
        let degenerate = closest_point_on_triangle(Vec3::new(2.0, 0.0, 0.0), a, b, b);
        assert!(degenerate.dist2.is_finite());
    }
}
