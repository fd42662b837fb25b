//! Shorthands for the primitives the categories are made of.

use crate::math::{Point3, Real, Vector3};
use crate::synth::csg::{Csg, Primitive, Slab};

pub fn round_box(center: Point3, half: Vector3, radius: Real) -> Csg {
    Csg::Part(Primitive::RoundBox {
        center,
        half,
        radius: radius.min(half.min() * 0.9),
        rotation: None,
    })
}

/// A rounded box rotated by `r` about `pivot`.
pub fn rotated_box(
    center: Point3,
    half: Vector3,
    radius: Real,
    r: nalgebra::Matrix3<Real>,
    pivot: Point3,
) -> Csg {
    Csg::Part(Primitive::RoundBox {
        center: pivot + r * (center - pivot),
        half,
        radius: radius.min(half.min() * 0.9),
        rotation: Some(r),
    })
}

pub fn capsule(a: Point3, b: Point3, r: Real) -> Csg {
    Csg::Part(Primitive::Capsule { a, b, r })
}

pub fn cylinder(a: Point3, b: Point3, r: Real) -> Csg {
    Csg::Part(Primitive::Cylinder { a, b, r })
}

pub fn ellipsoid(center: Point3, radii: Vector3) -> Csg {
    Csg::Part(Primitive::Ellipsoid { center, radii })
}

/// A slab whose polygon lies in x-z (extruded along y) at height `y`.
pub fn horizontal_slab(polygon: Vec<[Real; 2]>, y: Real, half_thickness: Real) -> Csg {
    Csg::Part(Primitive::Slab(Slab {
        polygon,
        axis: 1,
        offset: y,
        half_thickness,
    }))
}

/// A slab whose polygon lies in x-y (extruded along z) at depth `z`.
pub fn vertical_slab(polygon: Vec<[Real; 2]>, z: Real, half_thickness: Real) -> Csg {
    Csg::Part(Primitive::Slab(Slab {
        polygon,
        axis: 2,
        offset: z,
        half_thickness,
    }))
}
