//! Signed distance primitives and their combinations (constructive solid geometry).
//!
//! Every primitive's distance is exact (or, for the ellipsoid, a bound), and combinations keep
//! the field a distance bound, so hierarchical meshing finds every part. Rotations are built
//! from rational half-angle tangents, so shapes use no trigonometry and come out bit-identical
//! on every machine.

use crate::bounding_volume::Aabb;
use crate::math::{Point3, Real, Vector3};

/// A rotation matrix from an axis (`0` = x, `1` = y, `2` = z) and the tangent of half the
/// angle: `cos = (1 - t^2) / (1 + t^2)`, `sin = 2t / (1 + t^2)`.
pub fn rotation(axis: usize, tan_half: Real) -> nalgebra::Matrix3<Real> {
    let t2 = tan_half * tan_half;
    let c = (1.0 - t2) / (1.0 + t2);
    let s = 2.0 * tan_half / (1.0 + t2);
    match axis {
        0 => nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        1 => nalgebra::Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        _ => nalgebra::Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

/// One solid.
#[derive(Clone, Debug)]
pub enum Primitive {
    /// A box with rounded edges: centre, half extents (rounding included), rounding radius,
    /// and an optional rotation about the centre.
    RoundBox {
        /// Centre.
        center: Point3,
        /// Half extents, including the rounding.
        half: Vector3,
        /// Edge rounding radius.
        radius: Real,
        /// Rotation applied to the box (world = R * local).
        rotation: Option<nalgebra::Matrix3<Real>>,
    },
    /// A segment from `a` to `b` swept by a sphere of radius `r`.
    Capsule {
        /// One end.
        a: Point3,
        /// The other end.
        b: Point3,
        /// Radius.
        r: Real,
    },
    /// A flat-capped cylinder from `a` to `b`, radius `r`.
    Cylinder {
        /// Centre of one cap.
        a: Point3,
        /// Centre of the other cap.
        b: Point3,
        /// Radius.
        r: Real,
    },
    /// An axis-aligned ellipsoid.
    Ellipsoid {
        /// Centre.
        center: Point3,
        /// Semi-axes.
        radii: Vector3,
    },
    /// A torus.
    Torus(Torus),
    /// A convex polygon extruded on both sides of its plane, with rounded rims.
    Slab(Slab),
}

/// A torus around the axis `axis` (0, 1 or 2) through `center`.
#[derive(Clone, Debug)]
pub struct Torus {
    /// Centre.
    pub center: Point3,
    /// The axis it turns around.
    pub axis: usize,
    /// Distance from the centre to the tube's centre line.
    pub major: Real,
    /// Tube radius.
    pub minor: Real,
}

/// A convex polygon extruded to `half_thickness` on both sides of its plane, with rounded
/// rims: wings (polygon in x-z, extruded along y) and fins (polygon in x-y, along z).
#[derive(Clone, Debug)]
pub struct Slab {
    /// Polygon corners: `(x, z)` when extruded along y, `(x, y)` when along z.
    pub polygon: Vec<[Real; 2]>,
    /// The extrusion axis: 1 (y) or 2 (z).
    pub axis: usize,
    /// Coordinate of the mid-plane along the extrusion axis.
    pub offset: Real,
    /// Half the thickness.
    pub half_thickness: Real,
}

impl Torus {
    /// Signed distance at `p`.
    pub fn sdf(&self, p: &Point3) -> Real {
        let q = p - self.center;
        let (u, v, w) = match self.axis {
            0 => (q.y, q.z, q.x),
            1 => (q.x, q.z, q.y),
            _ => (q.x, q.y, q.z),
        };
        length2(length2(u, v) - self.major, w) - self.minor
    }

    /// A box around it.
    pub fn aabb(&self) -> Aabb {
        let mut e = Vector3::repeat(self.major + self.minor);
        e[self.axis] = self.minor;
        Aabb::new(self.center - e, self.center + e)
    }
}

impl Slab {
    /// Signed distance at `p`.
    pub fn sdf(&self, p: &Point3) -> Real {
        let (a, b, h) = if self.axis == 2 {
            (p.x, p.y, p.z - self.offset)
        } else {
            (p.x, p.z, p.y - self.offset)
        };
        // Rounded rim: shrink the extrusion by the half thickness, then inflate.
        let half = self.half_thickness * 0.5;
        let d2 = convex_polygon_2d(&self.polygon, a, b) + half;
        let dy = h.abs() - half;
        let outside = length2(d2.max(0.0), dy.max(0.0));
        outside + d2.max(dy).min(0.0) - half
    }

    /// A box around it.
    pub fn aabb(&self) -> Aabb {
        let mut b = Aabb::empty();
        for c in &self.polygon {
            let p = if self.axis == 2 {
                Point3::new(c[0], c[1], self.offset)
            } else {
                Point3::new(c[0], self.offset, c[1])
            };
            b.grow(&p);
        }
        let mut e = Vector3::zeros();
        e[self.axis] = self.half_thickness;
        Aabb::new(b.mins - e, b.maxs + e)
    }
}

fn length2(x: Real, y: Real) -> Real {
    (x * x + y * y).sqrt()
}

/// Signed distance to a convex polygon in 2D (corners in either winding).
fn convex_polygon_2d(poly: &[[Real; 2]], x: Real, z: Real) -> Real {
    let mut d2 = Real::MAX;
    let (mut left, mut right) = (false, false);
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        let (ex, ez) = (b[0] - a[0], b[1] - a[1]);
        let (wx, wz) = (x - a[0], z - a[1]);
        let h = ((wx * ex + wz * ez) / (ex * ex + ez * ez)).clamp(0.0, 1.0);
        let (dx, dz) = (wx - ex * h, wz - ez * h);
        d2 = d2.min(dx * dx + dz * dz);
        // Inside a convex polygon, the point is on the same side of every edge.
        let side = ex * wz - ez * wx;
        left |= side > 0.0;
        right |= side < 0.0;
    }
    if left && right { d2.sqrt() } else { -d2.sqrt() }
}

impl Primitive {
    /// Signed distance at `p`.
    pub fn distance(&self, p: &Point3) -> Real {
        match self {
            Primitive::RoundBox {
                center,
                half,
                radius,
                rotation,
            } => {
                let mut q = p - center;
                if let Some(r) = rotation {
                    q = r.transpose() * q;
                }
                let q = q.abs() - (half - Vector3::repeat(*radius));
                q.sup(&Vector3::zeros()).norm() + q.max().min(0.0) - radius
            }
            Primitive::Capsule { a, b, r } => {
                let pa = p - a;
                let ba = b - a;
                let h = (pa.dot(&ba) / ba.norm_squared()).clamp(0.0, 1.0);
                (pa - ba * h).norm() - r
            }
            Primitive::Cylinder { a, b, r } => {
                let ba = b - a;
                let pa = p - a;
                let baba = ba.norm_squared();
                let paba = pa.dot(&ba);
                let x = (pa * baba - ba * paba).norm() - r * baba;
                let y = (paba - baba * 0.5).abs() - baba * 0.5;
                let x2 = x * x;
                let y2 = y * y * baba;
                let d = if x.max(y) < 0.0 {
                    -x2.min(y2)
                } else {
                    (if x > 0.0 { x2 } else { 0.0 }) + (if y > 0.0 { y2 } else { 0.0 })
                };
                d.signum() * d.abs().sqrt() / baba
            }
            Primitive::Ellipsoid { center, radii } => {
                let q = p - center;
                let k0 = q.component_div(radii).norm();
                let k1 = q.component_div(&radii.component_mul(radii)).norm();
                if k1 == 0.0 {
                    -radii.min()
                } else {
                    k0 * (k0 - 1.0) / k1
                }
            }
            Primitive::Torus(t) => t.sdf(p),
            Primitive::Slab(s) => s.sdf(p),
        }
    }

    /// A box around the primitive.
    pub fn aabb(&self) -> Aabb {
        match self {
            Primitive::RoundBox {
                center,
                half,
                rotation,
                ..
            } => {
                let ext = match rotation {
                    Some(r) => r.abs() * half,
                    None => *half,
                };
                Aabb::new(center - ext, center + ext)
            }
            Primitive::Capsule { a, b, r } | Primitive::Cylinder { a, b, r } => {
                let e = Vector3::repeat(*r);
                Aabb::new(a.inf(b) - e, a.sup(b) + e)
            }
            Primitive::Ellipsoid { center, radii } => Aabb::new(center - radii, center + radii),
            Primitive::Torus(t) => t.aabb(),
            Primitive::Slab(s) => s.aabb(),
        }
    }
}

/// A solid built from primitives.
#[derive(Clone, Debug)]
pub enum Csg {
    /// One primitive.
    Part(Primitive),
    /// Everything in any of the parts (smoothly blended over `k` when `k > 0`).
    Union {
        /// Blend width (0 for a sharp union).
        k: Real,
        /// The parts.
        parts: Vec<Csg>,
    },
    /// The first solid with the second cut away.
    Subtract(Box<Csg>, Box<Csg>),
}

/// Polynomial smooth minimum of width `k`.
fn smooth_min(a: Real, b: Real, k: Real) -> Real {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

impl Csg {
    /// Signed distance (a bound) at `p`.
    pub fn distance(&self, p: &Point3) -> Real {
        match self {
            Csg::Part(prim) => prim.distance(p),
            Csg::Union { k, parts } => {
                let mut d = Real::MAX;
                for part in parts {
                    let e = part.distance(p);
                    d = if *k > 0.0 && d < Real::MAX {
                        smooth_min(d, e, *k)
                    } else {
                        d.min(e)
                    };
                }
                d
            }
            Csg::Subtract(a, b) => a.distance(p).max(-b.distance(p)),
        }
    }

    /// A box around the solid.
    pub fn aabb(&self) -> Aabb {
        match self {
            Csg::Part(prim) => prim.aabb(),
            Csg::Union { parts, .. } => {
                let mut b = Aabb::empty();
                for part in parts {
                    b.merge(&part.aabb());
                }
                b
            }
            Csg::Subtract(a, _) => a.aabb(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitive_distances() {
        let c = Primitive::Cylinder {
            a: Point3::new(0.0, 0.0, 0.0),
            b: Point3::new(0.0, 1.0, 0.0),
            r: 0.5,
        };
        assert!((c.distance(&Point3::new(1.0, 0.5, 0.0)) - 0.5).abs() < 1e-6);
        assert!((c.distance(&Point3::new(0.0, 1.5, 0.0)) - 0.5).abs() < 1e-6);
        assert!((c.distance(&Point3::new(0.0, 0.5, 0.0)) + 0.5).abs() < 1e-6);
        let s = Primitive::Slab(Slab {
            polygon: vec![[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]],
            axis: 1,
            offset: 0.0,
            half_thickness: 0.1,
        });
        assert!((s.distance(&Point3::new(0.5, 1.0, 0.5)) - 0.9).abs() < 1e-6);
        assert!(s.distance(&Point3::new(0.5, 0.0, 0.5)) < 0.0);
        assert!((s.distance(&Point3::new(-1.0, 0.0, 0.5)) - 1.0).abs() < 1e-6);
        let r = rotation(2, 1.0); // 90 degrees about z
        let v = r * Vector3::x();
        assert!((v - Vector3::y()).norm() < 1e-6);
    }
}
