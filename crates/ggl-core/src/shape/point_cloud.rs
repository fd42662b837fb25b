use crate::error::{Error, Result};
use crate::math::{Point3, Vector3};
use crate::shape::Normalization;

/// A set of points with optional per-point normals.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointCloud {
    /// The positions.
    pub points: Vec<Point3>,
    /// One normal per point, when known.
    pub normals: Option<Vec<Vector3>>,
}

impl PointCloud {
    /// A cloud from positions and optional normals, checked: every coordinate finite and
    /// as many normals as points.
    pub fn new(points: Vec<Point3>, normals: Option<Vec<Vector3>>) -> Result<Self> {
        if let Some(i) = points
            .iter()
            .position(|p| !p.coords.iter().all(|c| c.is_finite()))
        {
            return Err(Error::InvalidGeometry(format!(
                "point {i} has a non-finite coordinate ({}, {}, {})",
                points[i].x, points[i].y, points[i].z
            )));
        }
        if let Some(n) = &normals {
            if n.len() != points.len() {
                return Err(Error::InvalidGeometry(format!(
                    "{} normals for {} points",
                    n.len(),
                    points.len()
                )));
            }
            if let Some(i) = n.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
                return Err(Error::InvalidGeometry(format!(
                    "normal {i} has a non-finite component"
                )));
            }
        }
        Ok(PointCloud { points, normals })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Fail unless the cloud has at least `n` points; `what` names the cloud in the message.
    pub fn require_points(&self, n: usize, what: &str) -> Result<()> {
        if self.points.len() < n {
            return Err(Error::InvalidGeometry(format!(
                "{what} has {} points, fewer than the {n} needed",
                self.points.len()
            )));
        }
        Ok(())
    }

    /// The cloud mapped through `t` (normals are unchanged by a similarity).
    pub fn transformed(&self, t: &Normalization) -> PointCloud {
        PointCloud {
            points: self.points.iter().map(|p| t.normalize_point(p)).collect(),
            normals: self.normals.clone(),
        }
    }

    /// The cloud normalised into the unit sphere, and the transform that did it.
    pub fn normalized(&self) -> Result<(PointCloud, Normalization)> {
        let t = Normalization::unit_sphere(&self.points).ok_or_else(|| {
            Error::InvalidGeometry("point cloud is empty or all its points coincide".into())
        })?;
        Ok((self.transformed(&t), t))
    }
}
