//! Scalar, point and vector aliases used throughout ggl.

/// The scalar type of all geometry in ggl.
pub type Real = f32;
/// A point in 3D.
pub type Point3 = nalgebra::Point3<Real>;
/// A vector in 3D.
pub type Vector3 = nalgebra::Vector3<Real>;
