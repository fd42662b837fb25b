use ggl_core::PointCloud;
use ggl_core::marching_cubes::{
    GridSpec, HierarchicalConfig, extract_dense, extract_hierarchical, polygonize_grid,
};
use ggl_core::math::{Point3, Real};
use ggl_core::metrics::{NearestNeighbors, chamfer};
use ggl_core::query::MeshSdf;
use ggl_core::rng::seeded;
use ggl_core::sampling::sample_surface;

use crate::shapes::{sphere_sdf, torus_sdf};

#[test]
fn sphere_at_128_is_within_1e_3_chamfer_of_the_true_sphere() {
    let r = 0.6;
    let (mesh, stats) = extract_dense(&GridSpec::cube(128), &sphere_sdf(r)).unwrap();
    assert_eq!(stats.evaluated_points, 129 * 129 * 129);
    // Every vertex lies on the sphere up to interpolation error.
    let worst = mesh
        .vertices
        .iter()
        .map(|v| (v.coords.norm() - r).abs())
        .fold(0.0, f32::max);
    assert!(worst < 2e-4, "vertex off the sphere by {worst}");
    // Chamfer between the surfaces themselves (unsquared, symmetric mean): mesh samples to
    // the exact sphere, and exact sphere samples to the mesh.
    let mut rng = seeded(1);
    let pred = sample_surface(&mesh, 30_000, &mut rng).unwrap();
    let to_sphere: f64 = pred
        .points
        .iter()
        .map(|p| (p.coords.norm() - r).abs() as f64)
        .sum::<f64>()
        / 30_000.0;
    let sdf = MeshSdf::new(&mesh).unwrap();
    let exact: Vec<Point3> = (0..30_000)
        .map(|i| {
            // Fibonacci sphere: evenly spread exact points.
            let z = 1.0 - 2.0 * (i as f32 + 0.5) / 30_000.0;
            let phi = i as f32 * 2.399_963;
            let s = (1.0 - z * z).sqrt();
            Point3::new(r * s * phi.cos(), r * s * phi.sin(), r * z)
        })
        .collect();
    let to_mesh: f64 = sdf.distances(&exact).iter().map(|&d| d as f64).sum::<f64>() / 30_000.0;
    let cd = 0.5 * (to_sphere + to_mesh);
    assert!(cd < 1e-3, "surface chamfer {cd}");
    // Normals: the sampled face normals against the exact radial ones.
    let normals = exact.iter().map(|p| p.coords.normalize()).collect();
    let truth = PointCloud::new(exact, Some(normals)).unwrap();
    let m = chamfer(&pred, &truth, 0.02).unwrap();
    assert!(m.ca_deg.unwrap() < 3.0, "chamfer angle {:?}", m.ca_deg);
}

#[test]
fn extracted_surfaces_are_closed_and_face_outwards() {
    let torus = torus_sdf(0.5, 0.2);
    let oracle = move |p: &[Point3]| -> Vec<Real> { p.iter().map(&torus).collect() };
    for res in [17, 32, 64] {
        let (mesh, _) = extract_dense(&GridSpec::cube(res), &oracle).unwrap();
        let r = mesh.edge_report();
        assert!(r.is_closed(), "res {res}: {r:?}");
        // Outward: each face normal points along the field's gradient (towards positive).
        let mut agree = 0;
        for t in 0..mesh.triangles.len() {
            let [a, b, c] = mesh.triangle(t);
            let centroid = Point3::from((a.coords + b.coords + c.coords) / 3.0);
            let n = mesh.triangle_normal(t);
            let f = |p: Point3| oracle(&[p])[0];
            agree += (f(centroid + n * 0.01) > f(centroid - n * 0.01)) as usize;
        }
        assert_eq!(agree, mesh.triangles.len(), "res {res}");
    }
}

/// The mesh of a 10-cell grid whose inner points take values from `draw` and whose border
/// points are positive, so that the surface is closed.
fn random_grid_mesh(mut draw: impl FnMut() -> Real) -> ggl_core::TriMesh {
    let grid = GridSpec::cube(10);
    let n = grid.points_per_axis();
    let mut values = vec![1.0; n * n * n];
    for k in 1..n - 1 {
        for j in 1..n - 1 {
            for i in 1..n - 1 {
                values[grid.index(i, j, k)] = draw();
            }
        }
    }
    polygonize_grid(&grid, &values)
}

#[test]
fn ambiguous_faces_stay_watertight() {
    // Random values on a small grid give every ambiguous case; the result must still have
    // every edge shared by exactly two triangles (the grid border is kept positive).
    use rand::RngExt;
    let mut rng = seeded(7);
    for _ in 0..20 {
        let mesh = random_grid_mesh(|| rng.random_range(-1.0..1.0));
        let r = mesh.edge_report();
        assert!(
            r.edges > 0 && r.boundary == 0 && r.non_manifold == 0,
            "{r:?}"
        );
    }
}

#[test]
fn hierarchical_matches_dense_with_far_fewer_points() {
    let torus = torus_sdf(0.55, 0.15);
    let oracle = move |p: &[Point3]| -> Vec<Real> { p.iter().map(&torus).collect() };
    let grid = GridSpec::cube(128);
    let (dense, ds) = extract_dense(&grid, &oracle).unwrap();
    let (hier, hs) = extract_hierarchical(&grid, &oracle, &HierarchicalConfig::default()).unwrap();
    assert_eq!(hs.levels, 3);
    assert_eq!(hs.dense_points, ds.evaluated_points);
    assert!(
        hs.evaluated_fraction() < 0.2,
        "evaluated {:.3}",
        hs.evaluated_fraction()
    );
    // Same cells crossed: same counts, and vertices at the same places.
    assert_eq!(dense.vertices.len(), hier.vertices.len());
    assert_eq!(dense.triangles.len(), hier.triangles.len());
    let index = NearestNeighbors::new(&dense.vertices).unwrap();
    let worst = index
        .nearest(&hier.vertices)
        .iter()
        .map(|&(_, d)| d)
        .fold(0.0, f32::max);
    assert!(
        worst < 1e-5,
        "hierarchical vertex {worst} away from the dense one"
    );
    assert!(hier.edge_report().is_closed());
}

#[test]
fn bad_oracle_values_are_errors() {
    let nan = |p: &[Point3]| -> Vec<Real> { p.iter().map(|_| f32::NAN).collect() };
    let err = extract_dense(&GridSpec::cube(8), &nan).unwrap_err();
    assert!(err.to_string().contains("signed distance is NaN"), "{err}");
    let short = |p: &[Point3]| -> Vec<Real> { vec![0.0; p.len() / 2] };
    assert!(extract_dense(&GridSpec::cube(8), &short).is_err());
    assert!(extract_dense(&GridSpec::cube(1), &sphere_sdf(0.5)).is_err());
}

#[test]
fn one_vertex_per_crossed_edge_on_smooth_fields() {
    // Count crossed grid edges by brute force; smooth fields need no cell-centre vertices.
    let torus = torus_sdf(0.5, 0.2);
    let oracle = move |p: &[Point3]| -> Vec<Real> { p.iter().map(&torus).collect() };
    for res in [16, 33, 64] {
        let grid = GridSpec::cube(res);
        let n = grid.points_per_axis();
        let v = |i, j, k| oracle(&[grid.point(i, j, k)])[0];
        let mut crossed = 0;
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let a = v(i, j, k) < 0.0;
                    crossed += (i + 1 < n && a != (v(i + 1, j, k) < 0.0)) as usize;
                    crossed += (j + 1 < n && a != (v(i, j + 1, k) < 0.0)) as usize;
                    crossed += (k + 1 < n && a != (v(i, j, k + 1) < 0.0)) as usize;
                }
            }
        }
        let (mesh, _) = extract_dense(&grid, &oracle).unwrap();
        assert_eq!(mesh.vertices.len(), crossed, "res {res}");
    }
}

/// Every edge of the mesh welded by position is shared by exactly two triangles, and welding
/// merged nothing.
fn assert_watertight_when_welded(mesh: &ggl_core::TriMesh, what: &str) {
    let welded = mesh.welded();
    assert_eq!(
        welded.vertices.len(),
        mesh.vertices.len(),
        "{what}: vertices at one position"
    );
    let r = welded.edge_report();
    assert!(r.is_closed(), "{what}: {r:?}");
}

#[test]
fn fields_that_are_zero_on_grid_points_stay_watertight_when_welded() {
    // An octahedron whose faces pass through grid points (a 16-cell cube has its points at
    // multiples of 1/8, exact in floats): the field is exactly zero at points that have up to
    // three neighbours inside, each crossing ending on the point.
    let octahedron = |p: &Point3| p.x.abs() + p.y.abs() + p.z.abs() - 0.75;
    let oracle = move |p: &[Point3]| -> Vec<Real> { p.iter().map(octahedron).collect() };
    let grid = GridSpec::cube(16);
    assert_eq!(octahedron(&grid.point(8, 10, 12)), 0.0);
    let (dense, _) = extract_dense(&grid, &oracle).unwrap();
    assert_watertight_when_welded(&dense, "octahedron, dense");
    let (hier, _) =
        extract_hierarchical(&GridSpec::cube(64), &oracle, &HierarchicalConfig::default()).unwrap();
    assert_watertight_when_welded(&hier, "octahedron, hierarchical");

    // Values drawn from {-1, 0, 1} and from tiny magnitudes that round onto the grid point.
    use rand::RngExt;
    let mut rng = seeded(3);
    for round in 0..20 {
        let mesh = random_grid_mesh(|| match rng.random_range(0..4) {
            0 => -1.0,
            1 => 0.0,
            2 => 1e-12,
            _ => 1.0,
        });
        assert_watertight_when_welded(&mesh, &format!("random values, round {round}"));
    }
}

#[test]
fn a_surface_that_leaves_the_box_is_capped_on_its_faces() {
    // A sphere larger than the box and a slab through it: both are inside at the box's faces.
    let big = |p: &Point3| p.coords.norm() - 1.3;
    let slab = |p: &Point3| p.y.abs() - 0.3;
    for (name, f) in [
        ("sphere", &big as &(dyn Fn(&Point3) -> Real + Sync)),
        ("slab", &slab),
    ] {
        let oracle = |p: &[Point3]| -> Vec<Real> { p.iter().map(f).collect() };
        let (dense, _) = extract_dense(&GridSpec::cube(32), &oracle).unwrap();
        assert_watertight_when_welded(&dense, &format!("{name}, dense"));
        let (hier, _) =
            extract_hierarchical(&GridSpec::cube(64), &oracle, &HierarchicalConfig::default())
                .unwrap();
        assert_watertight_when_welded(&hier, &format!("{name}, hierarchical"));
        // The cap lies on the box: some vertices are on its faces.
        assert!(hier.vertices.iter().any(|v| v.x.abs() > 0.999), "{name}");
    }
}
