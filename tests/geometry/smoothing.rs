use ggl_core::TriMesh;
use ggl_core::marching_cubes::{GridSpec, extract_dense};
use ggl_core::math::{Point3, Real};
use ggl_core::rng::seeded;
use ggl_core::shape::TaubinConfig;
use rand::RngExt;

use crate::shapes::sphere_sdf;

/// A sphere of radius 0.6 from marching cubes, each vertex pushed along its radius by uniform
/// noise of +-0.02.
fn noisy_sphere() -> TriMesh {
    let (mut mesh, _) = extract_dense(&GridSpec::cube(48), &sphere_sdf(0.6)).unwrap();
    let mut rng = seeded(1);
    for v in &mut mesh.vertices {
        let r = v.coords.norm();
        *v = Point3::from(v.coords * ((r + rng.random_range(-0.02..0.02)) / r));
    }
    mesh
}

fn radius_mean_std(mesh: &TriMesh) -> (f64, f64) {
    let r: Vec<f64> = mesh
        .vertices
        .iter()
        .map(|v| v.coords.norm() as f64)
        .collect();
    let mean = r.iter().sum::<f64>() / r.len() as f64;
    let var = r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / r.len() as f64;
    (mean, var.sqrt())
}

#[test]
fn taubin_removes_noise_without_shrinking_and_plain_laplacian_shrinks() {
    let noisy = noisy_sphere();
    let (m0, s0) = radius_mean_std(&noisy);
    let smooth = noisy.taubin_smoothed(&TaubinConfig::default());
    assert_eq!(smooth.triangles, noisy.triangles);
    let (m1, s1) = radius_mean_std(&smooth);
    eprintln!("radius: noisy {m0:.4} +- {s0:.4}, Taubin {m1:.4} +- {s1:.4}");
    assert!(s1 < s0 / 2.0, "noise {s0} -> {s1}");
    assert!(
        (m1 - 0.6).abs() < 0.006,
        "Taubin moved the mean radius to {m1}"
    );
    // Without the inflating pass (mu = 0), the same shrinking passes shrink the sphere.
    let laplacian = noisy.taubin_smoothed(&TaubinConfig {
        mu: 0.0,
        ..TaubinConfig::default()
    });
    let (m2, _) = radius_mean_std(&laplacian);
    eprintln!("plain Laplacian: mean radius {m2:.4}");
    assert!(
        0.6 - m2 > 3.0 * (0.6 - m1).abs(),
        "{m2} against Taubin's {m1}"
    );
    // Nothing asked, nothing changed; the same input, the same bytes.
    let none = noisy.taubin_smoothed(&TaubinConfig {
        iterations: 0,
        ..TaubinConfig::default()
    });
    assert_eq!(none.vertices, noisy.vertices);
    assert_eq!(
        noisy.taubin_smoothed(&TaubinConfig::default()).vertices,
        smooth.vertices
    );
}

#[test]
fn taubin_keeps_open_borders_in_place() {
    // A 6x6 vertex grid in the plane z = 0 with one bumped interior vertex.
    let n = 6u32;
    let mut vertices: Vec<Point3> = (0..n * n)
        .map(|i| Point3::new((i % n) as Real * 0.1, (i / n) as Real * 0.1, 0.0))
        .collect();
    vertices[(2 * n + 2) as usize].z = 0.1;
    let mut triangles = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = j * n + i;
            triangles.push([a, a + 1, a + n + 1]);
            triangles.push([a, a + n + 1, a + n]);
        }
    }
    let mesh = TriMesh::new(vertices, triangles).unwrap();
    let smooth = mesh.taubin_smoothed(&TaubinConfig::default());
    for (k, (a, b)) in mesh.vertices.iter().zip(&smooth.vertices).enumerate() {
        let (i, j) = (k as u32 % n, k as u32 / n);
        if i == 0 || j == 0 || i == n - 1 || j == n - 1 {
            assert_eq!(a, b, "border vertex {k} moved");
        }
    }
    let bump = smooth.vertices[(2 * n + 2) as usize].z;
    assert!(bump < 0.05, "the bump stayed at {bump}");
}
