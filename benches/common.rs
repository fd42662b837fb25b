//! Shapes shared by the benches.

use ggl_core::TriMesh;
use ggl_core::marching_cubes::{GridSpec, extract_dense};
use ggl_core::math::{Point3, Real};

pub fn torus_sdf(p: &Point3) -> Real {
    let q = ((p.x * p.x + p.y * p.y).sqrt() - 0.55, p.z);
    (q.0 * q.0 + q.1 * q.1).sqrt() - 0.2
}

pub fn torus_oracle(points: &[Point3]) -> Vec<Real> {
    points.iter().map(torus_sdf).collect()
}

/// A torus mesh at the given grid resolution.
#[allow(dead_code)] // not every bench meshes
pub fn torus_mesh(resolution: usize) -> TriMesh {
    extract_dense(&GridSpec::cube(resolution), &torus_oracle)
        .unwrap()
        .0
}
