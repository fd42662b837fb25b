use crate::math::{Point3, Real, Vector3};
use serde::{Deserialize, Serialize};

/// A similarity transform into the unit-sphere frame: `normalised = (p - center) / scale`.
///
/// ggl works on shapes that fit the unit sphere inside the box `[-1, 1]^3`; every
/// normalisation remembers its transform so results map back to the input's frame
/// with [`Normalization::denormalize_point`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normalization {
    /// The point that becomes the origin.
    pub center: Vector3,
    /// The length that becomes 1 (the radius of the bounding sphere about `center`).
    pub scale: Real,
}

impl Default for Normalization {
    fn default() -> Self {
        Self::identity()
    }
}

impl Normalization {
    /// The transform that changes nothing.
    pub fn identity() -> Self {
        Normalization {
            center: Vector3::zeros(),
            scale: 1.0,
        }
    }

    /// Centre on the bounding-box centre of `points`, scale so the farthest point has norm 1.
    ///
    /// Returns `None` for an empty slice or when all points coincide.
    pub fn unit_sphere(points: &[Point3]) -> Option<Self> {
        let first = points.first()?;
        let (mut lo, mut hi) = (first.coords, first.coords);
        for p in points {
            lo = lo.inf(&p.coords);
            hi = hi.sup(&p.coords);
        }
        let center = (lo + hi) * 0.5;
        let radius = points
            .iter()
            .map(|p| (p.coords - center).norm())
            .fold(0.0, Real::max);
        (radius > 0.0 && radius.is_finite()).then_some(Normalization {
            center,
            scale: radius,
        })
    }

    /// Scale only, about the origin, so that the farthest point has norm 1.
    ///
    /// This is how GG-Langevin treats scans (the scan is scaled by its largest point norm).
    pub fn max_norm(points: &[Point3]) -> Option<Self> {
        let radius = points.iter().map(|p| p.coords.norm()).fold(0.0, Real::max);
        (radius > 0.0 && radius.is_finite()).then_some(Normalization {
            center: Vector3::zeros(),
            scale: radius,
        })
    }

    /// Map a point into the normalised frame.
    pub fn normalize_point(&self, p: &Point3) -> Point3 {
        Point3::from((p.coords - self.center) / self.scale)
    }

    /// Map a point from the normalised frame back to the original one.
    pub fn denormalize_point(&self, p: &Point3) -> Point3 {
        Point3::from(p.coords * self.scale + self.center)
    }

    /// Map a distance (or signed distance) from the normalised frame back to the original one.
    pub fn denormalize_distance(&self, d: Real) -> Real {
        d * self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_sphere_round_trip() {
        let pts = vec![
            Point3::new(1.0, 2.0, 3.0),
            Point3::new(5.0, 2.0, 3.0),
            Point3::new(3.0, 4.0, 3.0),
        ];
        let n = Normalization::unit_sphere(&pts).unwrap();
        let max = pts
            .iter()
            .map(|p| n.normalize_point(p).coords.norm())
            .fold(0.0, f32::max);
        assert!((max - 1.0).abs() < 1e-6);
        for p in &pts {
            let back = n.denormalize_point(&n.normalize_point(p));
            assert!((back - p).norm() < 1e-5);
        }
        assert!(Normalization::unit_sphere(&[]).is_none());
        assert!(Normalization::unit_sphere(&[Point3::origin(); 3]).is_none());
    }
}
