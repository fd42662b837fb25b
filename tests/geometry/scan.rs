use ggl_core::TriMesh;
use ggl_core::query::MeshSdf;
use ggl_core::scan::{ScanConfig, ScanMode, scan_mesh};
use ggl_core::synth::{Category, ShapeKey, Split, SynthConfig, synthesize};

fn table() -> TriMesh {
    let key = ShapeKey {
        category: Category::Table,
        split: Split::Test,
        seed: 0,
        index: 1,
    };
    let mut mesh = synthesize(&key, &SynthConfig { resolution: 96 })
        .unwrap()
        .mesh;
    // Scans work in the mesh's own frame and scale: move it away from the unit sphere.
    for v in &mut mesh.vertices {
        *v = *v * 3.0 + nalgebra::Vector3::new(10.0, -2.0, 5.0);
    }
    mesh
}

#[test]
fn sparse_scan_points_lie_within_a_few_noise_stds_of_the_surface() {
    let mesh = table();
    let (cloud, rec) = scan_mesh(&mesh, &ScanConfig::default(), 4).unwrap();
    assert_eq!(rec.viewpoints.len(), 5);
    assert_eq!(cloud.len(), rec.points);
    assert!(cloud.len() > 5_000, "{} points", cloud.len());
    assert!(
        (rec.radius - 3.0).abs() < 1e-3,
        "scale kept: radius {}",
        rec.radius
    );
    let sdf = MeshSdf::new(&mesh).unwrap();
    let d = sdf.distances(&cloud.points);
    let std = rec.noise_std;
    assert!((std - 0.06).abs() < 1e-4, "1% of the size 6: {std}");
    let far = d.iter().filter(|&&x| x > 4.0 * std).count();
    assert!(
        far as f64 / d.len() as f64 <= 1e-3,
        "{far} points beyond 4 std"
    );
    let rms = (d.iter().map(|x| (x * x) as f64).sum::<f64>() / d.len() as f64).sqrt();
    // Noise along the ray, seen as distance to the surface: at most the ray noise.
    assert!(
        rms < std as f64 * 1.05 && rms > std as f64 * 0.3,
        "rms {rms} vs std {std}"
    );
    // Same seed, same points; another seed, other viewpoints.
    assert_eq!(
        cloud,
        scan_mesh(&mesh, &ScanConfig::default(), 4).unwrap().0
    );
    assert_ne!(
        rec.viewpoints[0].eye,
        scan_mesh(&mesh, &ScanConfig::default(), 5)
            .unwrap()
            .1
            .viewpoints[0]
            .eye
    );
}

#[test]
fn incomplete_scan_leaves_the_far_side_of_the_plane_empty() {
    let mesh = table();
    let config = ScanConfig {
        mode: ScanMode::Incomplete,
        ..Default::default()
    };
    for seed in 0..5 {
        let (cloud, rec) = scan_mesh(&mesh, &config, seed).unwrap();
        let plane = rec.plane.unwrap();
        assert!((0.2..=0.5).contains(&plane.surface_fraction_beyond));
        assert!(cloud.len() < rec.points_before_cut);
        // Beyond five decay lengths nothing is left (e^-5 survival would leave a few of
        // thousands; ten lengths leave none).
        let beyond = |k: f32| {
            cloud
                .points
                .iter()
                .filter(|p| plane.normal.dot(&p.coords) - plane.offset > k * plane.tau)
                .count()
        };
        assert_eq!(beyond(10.0), 0, "seed {seed}");
        assert!(beyond(5.0) < 20, "seed {seed}: {}", beyond(5.0));
        // The surface beyond the plane is large: a sizeable part of the object has no points.
        let removed = rec.points_before_cut - cloud.len();
        assert!(
            removed as f64 > 0.1 * rec.points_before_cut as f64,
            "seed {seed}: only {removed} removed"
        );
    }
}
