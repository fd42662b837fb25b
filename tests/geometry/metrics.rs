use ggl_core::PointCloud;
use ggl_core::io::Shape;
use ggl_core::math::{Point3, Vector3};
use ggl_core::metrics::{MetricsConfig, chamfer, evaluate_shapes};

use crate::shapes::box_mesh;

fn plane(offset: f32, normal: Vector3) -> PointCloud {
    let mut p = Vec::new();
    for i in 0..50 {
        for j in 0..50 {
            p.push(Point3::new(i as f32 * 0.01, j as f32 * 0.01, offset));
        }
    }
    let n = vec![normal; p.len()];
    PointCloud::new(p, Some(n)).unwrap()
}

#[test]
fn chamfer_of_a_shifted_plane_is_the_shift() {
    let up = Vector3::z();
    let a = plane(0.0, up);
    let b = plane(0.01, up);
    let m = chamfer(&a, &b, 0.02).unwrap();
    assert!((m.cd_x100 - 1.0).abs() < 1e-4, "{}", m.cd_x100);
    assert!((m.cd_squared - 1e-4).abs() < 1e-8);
    assert!((m.hausdorff - 0.01).abs() < 1e-6);
    assert_eq!(m.ca_deg, Some(0.0));
    assert_eq!((m.precision, m.recall, m.fscore), (1.0, 1.0, 1.0));
    let far = chamfer(&a, &plane(0.03, up), 0.02).unwrap();
    assert_eq!(far.fscore, 0.0);
    assert!((far.cd_x100 - 3.0).abs() < 1e-3);
}

#[test]
fn chamfer_angle_is_unoriented_and_in_degrees() {
    let a = plane(0.0, Vector3::z());
    let flipped = plane(0.0, -Vector3::z());
    assert!(chamfer(&a, &flipped, 0.02).unwrap().ca_deg.unwrap() < 1e-3);
    let tilt = 30f32.to_radians();
    let tilted = plane(0.0, Vector3::new(tilt.sin(), 0.0, tilt.cos()));
    let ca = chamfer(&a, &tilted, 0.02).unwrap().ca_deg.unwrap();
    assert!((ca - 30.0).abs() < 1e-3, "{ca}");
    let no_normals = PointCloud::new(a.points.clone(), None).unwrap();
    assert_eq!(chamfer(&no_normals, &a, 0.02).unwrap().ca_deg, None);
}

#[test]
fn asymmetric_cases_average_both_directions() {
    // pred: one point at the origin; gt: the origin and a point at distance 1.
    let pred = PointCloud::new(vec![Point3::origin()], None).unwrap();
    let gt = PointCloud::new(vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)], None).unwrap();
    let m = chamfer(&pred, &gt, 0.02).unwrap();
    // pred->gt: 0; gt->pred: (0 + 1) / 2; symmetric mean 0.25, ×100.
    assert!((m.cd_x100 - 25.0).abs() < 1e-4);
    assert_eq!((m.precision, m.recall), (1.0, 0.5));
    assert!((m.fscore - 2.0 / 3.0).abs() < 1e-9);
}

#[test]
fn a_mesh_compared_with_itself_is_close_to_zero_and_seeded() {
    let mesh = Shape::Mesh(box_mesh(Vector3::new(0.5, 0.4, 0.3)));
    let cfg = MetricsConfig::default();
    let m = evaluate_shapes(&mesh, &mesh, &cfg).unwrap();
    // Two independent 30k samplings of the same surface (area 3.76, spacing about 0.011):
    // the sampling floor, well under 1, and not zero.
    assert!(m.cd_x100 > 0.1 && m.cd_x100 < 1.0, "{}", m.cd_x100);
    // Points near an edge may find their neighbour on the adjacent face (90 degrees).
    assert!(m.ca_deg.unwrap() < 5.0, "{:?}", m.ca_deg);
    assert_eq!(m, evaluate_shapes(&mesh, &mesh, &cfg).unwrap());
    let other = evaluate_shapes(&mesh, &mesh, &MetricsConfig { seed: 9, ..cfg }).unwrap();
    assert_ne!(m.cd_x100, other.cd_x100);
}

#[test]
fn too_few_points_is_an_error() {
    let cloud = Shape::Points(plane(0.0, Vector3::z()));
    let err = evaluate_shapes(&cloud, &cloud, &MetricsConfig::default()).unwrap_err();
    assert!(
        err.to_string().contains("fewer than the 30000 samples"),
        "{err}"
    );
}
