use ggl_core::math::{Point3, Vector3};
use ggl_core::query::MeshSdf;
use ggl_core::rng::seeded;
use ggl_core::sampling::{
    SurfaceSampler, farthest_point_sampling, sample_near_surface, sample_surface,
};

use crate::shapes::box_mesh;

#[test]
fn surface_samples_are_area_weighted_with_face_normals() {
    // A 2 x 1 x 1 box: the four long faces hold 2/10 of the area each, the ends 1/10.
    let mesh = box_mesh(Vector3::new(1.0, 0.5, 0.5));
    let cloud = sample_surface(&mesh, 100_000, &mut seeded(2)).unwrap();
    let normals = cloud.normals.as_ref().unwrap();
    let mut x_ends = 0;
    for (p, n) in cloud.points.iter().zip(normals) {
        // On the surface, with the normal of the face it is on.
        let on_face = (0..3).any(|k| {
            (p[k].abs() - [1.0, 0.5, 0.5][k]).abs() < 1e-5 && (n[k].abs() - 1.0).abs() < 1e-6
        });
        assert!(on_face, "{p} {n}");
        x_ends += (n.x.abs() > 0.5) as usize;
    }
    let frac = x_ends as f64 / 100_000.0;
    assert!((frac - 0.2).abs() < 0.01, "end-face fraction {frac}");
    // Same seed, same samples.
    assert_eq!(
        cloud,
        sample_surface(&mesh, 100_000, &mut seeded(2)).unwrap()
    );
}

#[test]
fn near_surface_offsets_have_the_asked_spread() {
    let mesh = box_mesh(Vector3::new(0.5, 0.5, 0.5));
    let sampler = SurfaceSampler::new(&mesh).unwrap();
    let pts = sample_near_surface(&sampler, 20_000, 0.01, &mut seeded(3)).unwrap();
    let sdf = MeshSdf::new(&mesh).unwrap();
    // Distance to the surface along each axis-aligned face is |N(0, 0.01)|: mean 0.01*sqrt(2/pi).
    let mean: f32 = pts.iter().map(|p| sdf.distance(p)).sum::<f32>() / pts.len() as f32;
    assert!(mean > 0.006 && mean < 0.01, "mean distance {mean}");
    assert!(sample_near_surface(&sampler, 10, -1.0, &mut seeded(3)).is_err());
}

#[test]
fn farthest_point_sampling_spreads_points() {
    let mesh = box_mesh(Vector3::new(0.5, 0.5, 0.5));
    let cloud = sample_surface(&mesh, 4000, &mut seeded(4)).unwrap();
    let idx = farthest_point_sampling(&cloud.points, 64, 0).unwrap();
    let chosen: Vec<Point3> = idx.iter().map(|&i| cloud.points[i]).collect();
    let mut min_gap = f32::MAX;
    for a in 0..chosen.len() {
        for b in a + 1..chosen.len() {
            min_gap = min_gap.min((chosen[a] - chosen[b]).norm());
        }
    }
    // 64 well-spread points on a unit cube's surface (area 6) are ~0.3 apart; random ones
    // come much closer.
    assert!(min_gap > 0.15, "closest pair {min_gap}");
    assert!(farthest_point_sampling(&cloud.points, 5000, 0).is_err());
}
