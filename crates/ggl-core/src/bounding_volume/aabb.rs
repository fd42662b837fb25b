use crate::math::{Point3, Real, Vector3};

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The lowest corner.
    pub mins: Point3,
    /// The highest corner.
    pub maxs: Point3,
}

impl Aabb {
    /// The empty box (grows to anything it is merged with).
    pub fn empty() -> Self {
        Aabb {
            mins: Point3::new(Real::MAX, Real::MAX, Real::MAX),
            maxs: Point3::new(Real::MIN, Real::MIN, Real::MIN),
        }
    }

    /// A box from its corners.
    pub fn new(mins: Point3, maxs: Point3) -> Self {
        Aabb { mins, maxs }
    }

    /// The smallest box holding all `points`.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point3>) -> Self {
        let mut b = Aabb::empty();
        for p in points {
            b.grow(p);
        }
        b
    }

    /// Grow to hold `p`.
    pub fn grow(&mut self, p: &Point3) {
        self.mins = self.mins.inf(p);
        self.maxs = self.maxs.sup(p);
    }

    /// Grow to hold `other`.
    pub fn merge(&mut self, other: &Aabb) {
        self.mins = self.mins.inf(&other.mins);
        self.maxs = self.maxs.sup(&other.maxs);
    }

    /// Centre of the box.
    pub fn center(&self) -> Point3 {
        nalgebra::center(&self.mins, &self.maxs)
    }

    /// Edge lengths.
    pub fn extents(&self) -> Vector3 {
        self.maxs - self.mins
    }

    /// Half the surface area (what the surface-area heuristic compares).
    pub fn half_area(&self) -> Real {
        let e = self.extents();
        if e.x < 0.0 {
            return 0.0;
        }
        e.x * e.y + e.y * e.z + e.z * e.x
    }

    /// Squared distance from `p` to the box (zero inside).
    #[inline]
    pub fn squared_distance(&self, p: &Point3) -> Real {
        let mut d = 0.0;
        for k in 0..3 {
            let v = (self.mins[k] - p[k]).max(0.0).max(p[k] - self.maxs[k]);
            d += v * v;
        }
        d
    }

    /// Entry distance of the ray `origin + t * dir` (given `1/dir`) within `[0, t_max]`.
    #[inline]
    pub fn ray_entry(&self, origin: &Point3, inv_dir: &Vector3, t_max: Real) -> Option<Real> {
        let mut t0: Real = 0.0;
        let mut t1 = t_max;
        for k in 0..3 {
            let a = (self.mins[k] - origin[k]) * inv_dir[k];
            let b = (self.maxs[k] - origin[k]) * inv_dir[k];
            // NaN (0 * inf) compares false and leaves the bounds as they are.
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        (t0 <= t1).then_some(t0)
    }
}
