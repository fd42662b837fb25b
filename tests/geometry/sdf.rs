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

/// A box of half-sizes `half` centred at `center`, optionally with every triangle reversed.
fn moved_box(half: Vector3, center: Vector3, inverted: bool) -> ggl_core::TriMesh {
    let mut m = box_mesh(half);
    for v in &mut m.vertices {
        *v += center;
    }
    if inverted {
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
    }
    m
}

/// The parts of a mesh made of separate pieces, joined into one mesh.
fn joined(parts: &[ggl_core::TriMesh]) -> ggl_core::TriMesh {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for p in parts {
        let base = vertices.len() as u32;
        vertices.extend(&p.vertices);
        triangles.extend(p.triangles.iter().map(|t| t.map(|v| v + base)));
    }
    ggl_core::TriMesh::new(vertices, triangles).unwrap()
}

/// Points of `points` farther than 1e-3 from the surface whose sign disagrees with `inside`.
fn wrong_signs(
    sdf: &MeshSdf,
    points: &[Point3],
    inside: &dyn Fn(&Point3) -> Option<bool>,
) -> usize {
    points
        .iter()
        .filter(|p| sdf.distance(p) > 1e-3)
        .filter(|p| inside(p).is_some_and(|t| (sdf.signed_distance(p) < 0.0) != t))
        .count()
}

fn in_box(p: &Point3, half: Vector3, center: Vector3) -> bool {
    let d = p.coords - center;
    d.x.abs() < half.x && d.y.abs() < half.y && d.z.abs() < half.z
}

#[test]
fn overlapping_closed_parts_are_inside_where_either_is() {
    // Two closed boxes that pass through each other, as furniture parts do: every edge has two
    // triangles, but the surface of each part runs inside the other.
    let (ha, ca) = (Vector3::new(0.5, 0.2, 0.3), Vector3::new(-0.1, 0.0, 0.0));
    let (hb, cb) = (Vector3::new(0.15, 0.6, 0.15), Vector3::new(0.2, 0.1, 0.0));
    let mesh = joined(&[moved_box(ha, ca, false), moved_box(hb, cb, false)]);
    let sdf = MeshSdf::new(&mesh).unwrap();
    assert!(sdf.is_closed() && !sdf.is_clean_closed());
    assert_eq!(sdf.effective_sign_mode(), SignMode::WindingNumber);
    let pts = random_points(20_000, 1.0, 7);
    let union = |p: &Point3| Some(in_box(p, ha, ca) || in_box(p, hb, cb));
    assert_eq!(wrong_signs(&sdf, &pts, &union), 0);
    // Pseudo-normals, the old default for closed meshes, call the inner walls' sides outside.
    let pseudo = sdf.clone().with_sign_mode(SignMode::PseudoNormal);
    assert!(wrong_signs(&pseudo, &pts, &union) > 100);
}

#[test]
fn an_inverted_part_is_still_inside() {
    // The second box's triangles face inwards: its winding number is -1.
    let (ha, ca) = (Vector3::new(0.3, 0.3, 0.3), Vector3::new(-0.45, 0.0, 0.0));
    let (hb, cb) = (Vector3::new(0.25, 0.4, 0.2), Vector3::new(0.45, 0.0, 0.0));
    let mesh = joined(&[moved_box(ha, ca, false), moved_box(hb, cb, true)]);
    let sdf = MeshSdf::new(&mesh).unwrap();
    assert_eq!(sdf.effective_sign_mode(), SignMode::WindingNumber);
    let w = sdf.exact_winding_number(&Point3::from(cb));
    assert!(
        (w + 1.0).abs() < 1e-9,
        "winding number in the inverted part: {w}"
    );
    let pts = random_points(20_000, 1.0, 8);
    let union = |p: &Point3| Some(in_box(p, ha, ca) || in_box(p, hb, cb));
    assert_eq!(wrong_signs(&sdf, &pts, &union), 0);
    // One inverted box alone is clean in every other way: still not taken for a clean surface.
    let alone = MeshSdf::new(&moved_box(hb, cb, true)).unwrap();
    assert!(alone.is_closed() && !alone.is_clean_closed());
    assert_eq!(wrong_signs(&alone, &pts, &|p| Some(in_box(p, hb, cb))), 0);
}

#[test]
fn an_open_box_is_inside_away_from_its_opening() {
    let half = Vector3::new(0.5, 0.4, 0.3);
    let mut mesh = box_mesh(half);
    // Drop the +x face (quad [1, 3, 7, 5]: the second pair of triangles).
    mesh.triangles.drain(2..4);
    let sdf = MeshSdf::new(&mesh).unwrap();
    assert!(!sdf.is_closed());
    let pts = random_points(20_000, 1.0, 9);
    // Inside and well away from the opening, or outside and well away from it.
    let truth = |p: &Point3| {
        let near_opening = p.x > 0.1 && p.y.abs() < 0.6 && p.z.abs() < 0.5;
        (!near_opening).then(|| in_box(p, half, Vector3::zeros()))
    };
    assert_eq!(wrong_signs(&sdf, &pts, &truth), 0);
}

#[test]
fn a_duplicated_face_counts_once() {
    let half = Vector3::new(0.5, 0.4, 0.3);
    let mut mesh = box_mesh(half);
    let extra = mesh.triangles[..2].to_vec();
    mesh.triangles.extend(extra);
    let sdf = MeshSdf::new(&mesh).unwrap();
    assert!(!sdf.is_closed());
    assert_eq!(sdf.effective_sign_mode(), SignMode::WindingNumber);
    // Just outside the duplicated face (-x), the winding number is that of the plain box.
    let w = sdf.exact_winding_number(&Point3::new(-0.5 - 1e-3, 0.0, 0.0));
    assert!(
        w.abs() < 1e-6,
        "winding number outside the duplicated face: {w}"
    );
    let pts = random_points(20_000, 1.0, 10);
    assert_eq!(
        wrong_signs(&sdf, &pts, &|p| Some(in_box(p, half, Vector3::zeros()))),
        0
    );
}

#[test]
fn the_exact_winding_number_agrees_with_the_fast_one() {
    let mesh = torus_mesh(0.5, 0.2, 48);
    let sdf = MeshSdf::new(&mesh).unwrap();
    // The far-field dipoles of the fast sum are first-order: up to about 0.05 off, far from
    // the 1/2 that decides the sign.
    for p in random_points(500, 1.0, 11) {
        let (fast, exact) = (sdf.winding_number(&p) as f64, sdf.exact_winding_number(&p));
        assert!((fast - exact).abs() < 0.1, "at {p}: {fast} vs {exact}");
        assert_eq!(
            fast.abs() >= 0.5,
            exact.abs() >= 0.5,
            "at {p}: {fast} vs {exact}"
        );
    }
}

#[test]
fn sign_check_reports_full_agreement_on_overlapping_boxes() {
    let mesh = joined(&[
        moved_box(Vector3::new(0.5, 0.2, 0.3), Vector3::zeros(), false),
        moved_box(
            Vector3::new(0.15, 0.6, 0.15),
            Vector3::new(0.2, 0.1, 0.0),
            false,
        ),
    ]);
    let config = ggl_core::dataset::SignCheckConfig {
        volume: 2000,
        near: 2000,
        ..Default::default()
    };
    let check = ggl_core::dataset::check_signs(&mesh, &config).unwrap();
    assert_eq!(check.default_rule, "winding-number");
    assert_eq!(check.components, 2);
    assert!(
        check.default.volume > 0.999 && check.default.near > 0.995,
        "{check:?}"
    );
    assert!(check.pseudo_normal.volume < 0.99, "{check:?}");
}
