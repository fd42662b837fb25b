use ggl_core::math::{Point3, Vector3};
use ggl_core::query::MeshSdf;
use ggl_core::rng::seeded;
use ggl_core::sampling::{
    NarrowSampling, NarrowSide, SurfaceSampler, farthest_point_sampling, is_narrow_at,
    sample_narrow_near_surface, sample_near_surface, sample_surface,
};

use crate::shapes::{box_mesh, sphere_mesh, two_boxes};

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

#[test]
fn a_narrow_gap_is_found_from_its_walls_and_a_thin_part_from_inside() {
    let sdf = MeshSdf::new(&two_boxes(0.04)).unwrap();
    // The right box's face towards the gap, its outward normal pointing at the left box.
    let wall = Point3::new(0.02, 0.1, -0.05);
    let into_gap = Vector3::new(-1.0, 0.0, 0.0);
    assert!(is_narrow_at(&sdf, &wall, &into_gap, 0.04));
    // A ball narrower than the gap fits in it.
    assert!(!is_narrow_at(&sdf, &wall, &into_gap, 0.015));
    // The far face and the top face look onto open space.
    let far = Point3::new(0.42, 0.0, 0.1);
    assert!(!is_narrow_at(&sdf, &far, &Vector3::x(), 0.04));
    let top = Point3::new(0.2, 0.3, 0.0);
    assert!(!is_narrow_at(&sdf, &top, &Vector3::y(), 0.04));
    // Inside, each box is 0.4 thick across x: thin at radius 0.25, not at 0.15.
    let inward = Vector3::x();
    assert!(is_narrow_at(&sdf, &wall, &inward, 0.25));
    assert!(!is_narrow_at(&sdf, &wall, &inward, 0.15));
}

#[test]
fn narrow_samples_lie_between_the_walls_or_inside_the_thin_part() {
    let mesh = two_boxes(0.04);
    let sampler = SurfaceSampler::new(&mesh).unwrap();
    let sdf = MeshSdf::new(&mesh).unwrap();
    let gaps = NarrowSampling {
        side: NarrowSide::Outside,
        std: 0.01,
        radius: 0.04,
        tries_per_point: 16,
    };
    let pts = sample_narrow_near_surface(&sampler, &sdf, 2000, &gaps, &mut seeded(4)).unwrap();
    // The two walls hold 0.72 of the 2.88 of area: a quarter of the candidates are kept.
    assert_eq!(pts.len(), 2000);
    let in_gap = pts.iter().filter(|p| p.x.abs() <= 0.02 + 1e-5).count();
    assert!(in_gap >= 1990, "{in_gap} of 2000 between the walls");
    let outside = pts.iter().filter(|p| sdf.signed_distance(p) > 0.0).count();
    assert!(outside >= 1990, "{outside} of 2000 outside the boxes");
    assert_eq!(
        pts,
        sample_narrow_near_surface(&sampler, &sdf, 2000, &gaps, &mut seeded(4)).unwrap()
    );

    // A plate 1.0 × 1.0 × 0.04 is thin everywhere inside at radius 0.04 and has no gap.
    let plate = box_mesh(Vector3::new(0.5, 0.5, 0.02));
    let sampler = SurfaceSampler::new(&plate).unwrap();
    let sdf = MeshSdf::new(&plate).unwrap();
    let thin = NarrowSampling {
        side: NarrowSide::Inside,
        ..gaps
    };
    let inside = sample_narrow_near_surface(&sampler, &sdf, 1000, &thin, &mut seeded(6)).unwrap();
    assert_eq!(inside.len(), 1000);
    let within = inside.iter().filter(|p| p.z.abs() < 0.02).count();
    assert!(within >= 900, "{within} of 1000 within the plate");
    let none = sample_narrow_near_surface(&sampler, &sdf, 500, &gaps, &mut seeded(6)).unwrap();
    assert!(none.is_empty(), "{} gap points around a plate", none.len());

    // A sphere of radius 0.5 has neither at radius 0.04: the search ends with none.
    let sphere = sphere_mesh(0.5, 48);
    let sampler = SurfaceSampler::new(&sphere).unwrap();
    let sdf = MeshSdf::new(&sphere).unwrap();
    for config in [gaps, thin] {
        let none =
            sample_narrow_near_surface(&sampler, &sdf, 500, &config, &mut seeded(5)).unwrap();
        assert!(none.is_empty(), "{} points on a sphere", none.len());
    }

    let bad = NarrowSampling {
        radius: 0.0,
        ..gaps
    };
    assert!(sample_narrow_near_surface(&sampler, &sdf, 10, &bad, &mut seeded(5)).is_err());
}
