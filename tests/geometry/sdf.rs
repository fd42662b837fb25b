use ggl_core::bounding_volume::Aabb;
use ggl_core::math::{Point3, Real, Vector3};
use ggl_core::query::{MeshSdf, SignMode};
use ggl_core::rng::seeded;
use ggl_core::sampling::sample_uniform_box;

use crate::shapes::{box_mesh, box_sdf, sphere_mesh, torus_mesh, torus_sdf};

fn random_points(n: usize, half: Real, seed: u64) -> Vec<Point3> {
    let b = Aabb::new(
        Point3::new(-half, -half, -half),
        Point3::new(half, half, half),
    );
    sample_uniform_box(&b, n, &mut seeded(seed))
}

#[test]
fn box_signed_distance_is_exact() {
    let half = Vector3::new(0.5, 0.3, 0.2);
    let mesh = box_mesh(half);
    let sdf = MeshSdf::new(&mesh).unwrap();
    assert!(sdf.is_closed());
    assert_eq!(sdf.effective_sign_mode(), SignMode::PseudoNormal);
    let truth = box_sdf(half);
    let pts = random_points(20_000, 1.0, 3);
    let got = sdf.signed_distances(&pts);
    for (p, d) in pts.iter().zip(&got) {
        assert!((d - truth(p)).abs() < 1e-5, "at {p}: {d} vs {}", truth(p));
    }
    // The winding number agrees on the sign away from the surface.
    let wn = MeshSdf::new(&mesh)
        .unwrap()
        .with_sign_mode(SignMode::WindingNumber);
    for p in pts.iter().take(5000) {
        if truth(p).abs() > 1e-3 {
            assert_eq!(wn.signed_distance(p) < 0.0, truth(p) < 0.0, "at {p}");
        }
    }
}

#[test]
fn sphere_and_torus_distances_match_the_analytic_ones() {
    let sphere = sphere_mesh(0.7, 96);
    let sdf = MeshSdf::new(&sphere).unwrap();
    let torus = torus_mesh(0.5, 0.2, 96);
    let tsdf = MeshSdf::new(&torus).unwrap();
    let truth = torus_sdf(0.5, 0.2);
    for p in random_points(20_000, 1.0, 4) {
        let s = sdf.signed_distance(&p);
        assert!(
            (s - (p.coords.norm() - 0.7)).abs() < 2e-3,
            "sphere at {p}: {s}"
        );
        let t = tsdf.signed_distance(&p);
        assert!(
            (t - truth(&p)).abs() < 2e-3,
            "torus at {p}: {t} vs {}",
            truth(&p)
        );
    }
}

#[test]
fn closest_point_lies_on_the_mesh_at_the_reported_distance() {
    let mesh = torus_mesh(0.5, 0.2, 48);
    let sdf = MeshSdf::new(&mesh).unwrap();
    for p in random_points(2000, 1.2, 5) {
        let c = sdf.closest_point(&p);
        assert!(((c.point - p).norm() - c.distance).abs() < 1e-5);
        // It lies on the triangle it names.
        let tri = mesh.triangle(c.triangle as usize);
        let on = ggl_core::query::point_triangle_squared_distance(&c.point, &tri);
        assert!(on < 1e-10);
        // No vertex is closer than the reported distance (brute force on vertices).
        let nearest_vertex = mesh
            .vertices
            .iter()
            .map(|v| (v - p).norm())
            .fold(f32::MAX, f32::min);
        assert!(c.distance <= nearest_vertex + 1e-6);
    }
}

#[test]
fn winding_number_sign_is_right_on_a_mesh_with_a_hole() {
    let mut mesh = sphere_mesh(0.6, 48);
    // Cut a hole: drop every triangle whose centroid has z > 0.45.
    mesh.triangles.retain(|t| {
        let z: f32 = t.iter().map(|&v| mesh.vertices[v as usize].z).sum::<f32>() / 3.0;
        z < 0.45
    });
    let sdf = MeshSdf::new(&mesh).unwrap();
    assert!(!sdf.is_closed());
    assert_eq!(sdf.effective_sign_mode(), SignMode::WindingNumber);
    let pts = random_points(20_000, 1.0, 6);
    let mut wrong = 0;
    for p in &pts {
        let r = p.coords.norm();
        // Points clearly inside or outside, away from the hole's rim.
        if (r - 0.6).abs() < 0.05 || (p.z > 0.3 && (r - 0.6).abs() < 0.2) {
            continue;
        }
        let w = sdf.winding_number(p);
        if (w > 0.5) != (r < 0.6) {
            wrong += 1;
        }
    }
    assert_eq!(wrong, 0);
    // The exact centre: the solid angle seen through the hole is missing, but most remains.
    let w = sdf.winding_number(&Point3::origin());
    assert!(w > 0.8 && w < 1.0, "winding number at the centre {w}");
}

#[test]
fn ray_cast_hits_the_box_where_expected() {
    let mesh = box_mesh(Vector3::new(0.5, 0.5, 0.5));
    let sdf = MeshSdf::new(&mesh).unwrap();
    let hit = sdf
        .ray_cast(
            &Point3::new(-2.0, 0.1, 0.2),
            &Vector3::new(1.0, 0.0, 0.0),
            10.0,
        )
        .unwrap();
    assert!((hit.t - 1.5).abs() < 1e-6);
    assert!((hit.point - Point3::new(-0.5, 0.1, 0.2)).norm() < 1e-6);
    assert!((hit.normal - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-6);
    assert!(
        sdf.ray_cast(
            &Point3::new(-2.0, 0.1, 0.2),
            &Vector3::new(1.0, 0.0, 0.0),
            1.0
        )
        .is_none()
    );
    assert!(
        sdf.ray_cast(
            &Point3::new(-2.0, 2.0, 0.0),
            &Vector3::new(1.0, 0.0, 0.0),
            10.0
        )
        .is_none()
    );
    // From inside, the ray meets the far wall.
    let hit = sdf
        .ray_cast(&Point3::origin(), &Vector3::new(0.0, 0.0, -1.0), 10.0)
        .unwrap();
    assert!((hit.t - 0.5).abs() < 1e-6);
}

#[test]
fn zero_area_meshes_are_rejected() {
    let v = vec![
        Point3::origin(),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(2.0, 0.0, 0.0),
    ];
    let mesh = ggl_core::TriMesh::new(v, vec![[0, 1, 2]]).unwrap();
    let err = MeshSdf::new(&mesh).unwrap_err();
    assert!(err.to_string().contains("zero surface area"), "{err}");
}

#[test]
fn triangles_of_geometrically_growing_size_are_all_found() {
    // Triangles whose sizes and places grow geometrically over five orders of magnitude: the
    // tree stays within its depth bound and every query finds its own triangle.
    let n = 120;
    let x = |i: usize| 1e-2 * (1.1f32).powi(i as i32);
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for i in 0..n {
        let s = 0.1 * x(i);
        vertices.extend([
            Point3::new(x(i), 0.0, 0.0),
            Point3::new(x(i), s, 0.0),
            Point3::new(x(i), 0.0, s),
        ]);
        let v = 3 * i as u32;
        triangles.push([v, v + 1, v + 2]);
    }
    let mesh = ggl_core::TriMesh::new(vertices, triangles).unwrap();
    let boxes: Vec<Aabb> = (0..n)
        .map(|t| {
            let [a, b, c] = mesh.triangle(t);
            let mut bb = Aabb::new(a, a);
            bb.grow(&b);
            bb.grow(&c);
            bb
        })
        .collect();
    let depth = ggl_core::partitioning::Bvh::build(&boxes).depth();
    assert!(depth <= ggl_core::partitioning::MAX_DEPTH, "depth {depth}");
    let sdf = MeshSdf::new(&mesh).unwrap();
    for i in 0..n {
        // Just off triangle i, far closer to it than to any other.
        let p = Point3::new(1.01 * x(i), 0.02 * x(i), 0.02 * x(i));
        let c = sdf.closest_point(&p);
        assert_eq!(c.triangle as usize, i, "closest to triangle {i}");
        assert!((c.distance / (0.01 * x(i)) - 1.0).abs() < 1e-3);
        let o = Point3::new(1.05 * x(i), 0.02 * x(i), 0.02 * x(i));
        let hit = sdf.ray_cast(&o, &Vector3::new(-1.0, 0.0, 0.0), Real::MAX);
        assert_eq!(
            hit.map(|h| h.triangle as usize),
            Some(i),
            "ray to triangle {i}"
        );
    }
}
