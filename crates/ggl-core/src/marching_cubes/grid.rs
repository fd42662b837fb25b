use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::math::{Point3, Real};

/// A regular grid of `resolution` cells per axis (so `resolution + 1` sample points per
/// axis) over the box from `min` to `max`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// Cells per axis.
    pub resolution: usize,
    /// The lowest corner of the box.
    pub min: Point3,
    /// The highest corner of the box.
    pub max: Point3,
}

impl GridSpec {
    /// `resolution` cells per axis over `[-1, 1]^3`, ggl's working box.
    pub fn cube(resolution: usize) -> Self {
        GridSpec {
            resolution,
            min: Point3::new(-1.0, -1.0, -1.0),
            max: Point3::new(1.0, 1.0, 1.0),
        }
    }

    /// Check the resolution and the box.
    pub fn validate(&self) -> Result<()> {
        if self.resolution < 2 || self.resolution > 2048 {
            return Err(Error::InvalidArgument(format!(
                "grid resolution must be between 2 and 2048, got {}",
                self.resolution
            )));
        }
        if !(0..3).all(|k| self.max[k] > self.min[k]) {
            return Err(Error::InvalidArgument("grid box is empty".into()));
        }
        Ok(())
    }

    /// Sample points per axis.
    pub fn points_per_axis(&self) -> usize {
        self.resolution + 1
    }

    /// Total number of sample points.
    pub fn point_count(&self) -> usize {
        self.points_per_axis().pow(3)
    }

    /// Flat index of sample point `(i, j, k)` (x fastest).
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        let n = self.points_per_axis();
        (k * n + j) * n + i
    }

    /// Position of sample point `(i, j, k)`.
    #[inline]
    pub fn point(&self, i: usize, j: usize, k: usize) -> Point3 {
        let r = self.resolution as Real;
        let t = |v: usize, a: usize| self.min[a] + (self.max[a] - self.min[a]) * (v as Real / r);
        Point3::new(t(i, 0), t(j, 1), t(k, 2))
    }

    /// Edge length of a cell along each axis.
    pub fn cell_size(&self) -> [Real; 3] {
        let r = self.resolution as Real;
        [0, 1, 2].map(|a| (self.max[a] - self.min[a]) / r)
    }

    /// The same box at another resolution.
    pub fn with_resolution(&self, resolution: usize) -> Self {
        GridSpec {
            resolution,
            ..*self
        }
    }
}
