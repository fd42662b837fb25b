use ggl_core::dataset::{PrepareConfig, TrainingSample, prepare_mesh};

use crate::shapes::two_boxes;

#[test]
fn gap_and_thin_points_are_drawn_after_the_others_and_survive_the_npz() {
    let mesh = two_boxes(0.04);
    let plain = PrepareConfig {
        surface: 2000,
        volume: 2000,
        near: 2000,
        ..Default::default()
    };
    let with_gaps = PrepareConfig {
        gap: 500,
        thin: 400,
        ..plain
    };
    let a = prepare_mesh(&mesh, &plain, 7).unwrap();
    let b = prepare_mesh(&mesh, &with_gaps, 7).unwrap();
    assert!(a.gap_points.is_empty() && a.gap_sdf.is_empty());
    assert!(a.thin_points.is_empty() && a.thin_sdf.is_empty());
    assert_eq!((b.gap_points.len(), b.gap_sdf.len()), (500, 500));
    assert_eq!((b.thin_points.len(), b.thin_sdf.len()), (400, 400));
    // Every other array is what the same seed makes without them.
    assert_eq!(
        TrainingSample {
            gap_points: Vec::new(),
            gap_sdf: Vec::new(),
            thin_points: Vec::new(),
            thin_sdf: Vec::new(),
            ..b.clone()
        },
        a
    );
    // The gap between the boxes stays under twice the radius after the normalisation to the
    // unit sphere: its points are outside the boxes. The boxes are not thin at that radius,
    // but their edges are: the thin-part points are near the edges, mostly inside (an offset
    // along the face can cross the other face of the edge).
    let outside = b.gap_sdf.iter().filter(|&&d| d > 0.0).count();
    assert!(outside >= 490, "{outside} of 500 outside");
    let inside = b.thin_sdf.iter().filter(|&&d| d < 0.0).count();
    assert!(inside >= 300, "{inside} of 400 inside");

    let dir = tempfile::tempdir().unwrap();
    for (s, name) in [(&a, "plain.npz"), (&b, "gaps.npz")] {
        let path = dir.path().join(name);
        s.write_npz(&path).unwrap();
        assert_eq!(&TrainingSample::read_npz(&path).unwrap(), s);
    }
}
