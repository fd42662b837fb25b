use crate::math::{Point3, Real};

/// Which part of a triangle a closest point lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TriangleFeature {
    /// Corner `k` (0, 1 or 2).
    Vertex(u8),
    /// Edge `k`, from corner `k` to corner `(k + 1) % 3`.
    Edge(u8),
    /// The interior.
    Face,
}

/// The point of triangle `abc` closest to `p`, and the feature it lies on
/// (Ericson, *Real-Time Collision Detection*, 5.1.5, with the Voronoi regions named).
#[inline]
pub fn closest_point_on_triangle(p: &Point3, [a, b, c]: &[Point3; 3]) -> (Point3, TriangleFeature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (*a, TriangleFeature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (*b, TriangleFeature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, TriangleFeature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (*c, TriangleFeature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, TriangleFeature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, TriangleFeature::Edge(1));
    }
    let sum = va + vb + vc;
    if sum > 0.0 && sum.is_finite() {
        let v = vb / sum;
        let w = vc / sum;
        return (a + ab * v + ac * w, TriangleFeature::Face);
    }
    // Degenerate (collinear) triangle: the nearest of its three edges.
    let mut best = (*a, TriangleFeature::Vertex(0), Real::MAX);
    for k in 0..3u8 {
        let (s, e) = match k {
            0 => (a, b),
            1 => (b, c),
            _ => (c, a),
        };
        let q = closest_point_on_segment(p, s, e);
        let d = (q - p).norm_squared();
        if d < best.2 {
            best = (q, TriangleFeature::Edge(k), d);
        }
    }
    (best.0, best.1)
}

/// The point of segment `se` closest to `p`.
#[inline]
pub fn closest_point_on_segment(p: &Point3, s: &Point3, e: &Point3) -> Point3 {
    let d = e - s;
    let len2 = d.norm_squared();
    if len2 <= 0.0 {
        return *s;
    }
    let t = ((p - s).dot(&d) / len2).clamp(0.0, 1.0);
    s + d * t
}

/// Squared distance from `p` to triangle `abc`.
#[inline]
pub fn point_triangle_squared_distance(p: &Point3, tri: &[Point3; 3]) -> Real {
    (closest_point_on_triangle(p, tri).0 - p).norm_squared()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions() {
        let t = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        let (q, f) = closest_point_on_triangle(&Point3::new(0.2, 0.2, 1.0), &t);
        assert_eq!(f, TriangleFeature::Face);
        assert!((q - Point3::new(0.2, 0.2, 0.0)).norm() < 1e-6);
        let (_, f) = closest_point_on_triangle(&Point3::new(-1.0, -1.0, 0.0), &t);
        assert_eq!(f, TriangleFeature::Vertex(0));
        let (q, f) = closest_point_on_triangle(&Point3::new(0.5, -1.0, 0.3), &t);
        assert_eq!(f, TriangleFeature::Edge(0));
        assert!((q - Point3::new(0.5, 0.0, 0.0)).norm() < 1e-6);
        let (_, f) = closest_point_on_triangle(&Point3::new(1.0, 1.0, 0.0), &t);
        assert_eq!(f, TriangleFeature::Edge(1));
        let (_, f) = closest_point_on_triangle(&Point3::new(-1.0, 0.5, 0.0), &t);
        assert_eq!(f, TriangleFeature::Edge(2));
        let d = point_triangle_squared_distance(&Point3::new(2.0, 0.0, 0.0), &t);
        assert!((d - 1.0).abs() < 1e-6);
        // A collinear triangle falls back to its edges.
        let flat = [t[0], t[1], Point3::new(2.0, 0.0, 0.0)];
        let (q, _) = closest_point_on_triangle(&Point3::new(1.5, 1.0, 0.0), &flat);
        assert!((q - Point3::new(1.5, 0.0, 0.0)).norm() < 1e-6);
    }
}
