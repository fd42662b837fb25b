//! Analytic shapes shared by the tests.

use ggl_core::TriMesh;
use ggl_core::marching_cubes::{GridSpec, extract_dense};
use ggl_core::math::{Point3, Real, Vector3};

pub fn sphere_sdf(r: Real) -> impl Fn(&[Point3]) -> Vec<Real> + Sync {
    move |p: &[Point3]| p.iter().map(|q| q.coords.norm() - r).collect()
}

pub fn box_sdf(half: Vector3) -> impl Fn(&Point3) -> Real + Sync {
    move |p: &Point3| {
        let q = p.coords.abs() - half;
        q.sup(&Vector3::zeros()).norm() + q.max().min(0.0)
    }
}

pub fn torus_sdf(major: Real, minor: Real) -> impl Fn(&Point3) -> Real + Sync {
    move |p: &Point3| {
        let q = ((p.x * p.x + p.y * p.y).sqrt() - major, p.z);
        (q.0 * q.0 + q.1 * q.1).sqrt() - minor
    }
}

/// A closed, outward-oriented triangle mesh of a box (12 triangles).
pub fn box_mesh(half: Vector3) -> TriMesh {
    let mut v = Vec::new();
    for c in 0..8 {
        v.push(Point3::new(
            if c & 1 == 1 { half.x } else { -half.x },
            if c & 2 == 2 { half.y } else { -half.y },
            if c & 4 == 4 { half.z } else { -half.z },
        ));
    }
    let quads = [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ];
    let mut t = Vec::new();
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    TriMesh::new(v, t).unwrap()
}

/// Two boxes 0.4 × 0.6 × 0.6 side by side along x, `gap` apart (one mesh).
pub fn two_boxes(gap: Real) -> TriMesh {
    let one = box_mesh(Vector3::new(0.2, 0.3, 0.3));
    let shift = 0.2 + gap / 2.0;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for side in [-1.0, 1.0] {
        let base = vertices.len() as u32;
        vertices.extend(
            one.vertices
                .iter()
                .map(|v| Point3::new(v.x + side * shift, v.y, v.z)),
        );
        triangles.extend(
            one.triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }
    TriMesh::new(vertices, triangles).unwrap()
}

/// A fine sphere mesh made by marching cubes.
pub fn sphere_mesh(r: Real, res: usize) -> TriMesh {
    extract_dense(&GridSpec::cube(res), &sphere_sdf(r))
        .unwrap()
        .0
}

/// A torus mesh made by marching cubes.
pub fn torus_mesh(major: Real, minor: Real, res: usize) -> TriMesh {
    let f = torus_sdf(major, minor);
    let oracle = move |p: &[Point3]| -> Vec<Real> { p.iter().map(&f).collect() };
    extract_dense(&GridSpec::cube(res), &oracle).unwrap().0
}
