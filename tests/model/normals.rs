//! The normal term of VAE training (`normal_weight`, `data.normal_points`).

use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::dataset::TrainingSample;
use ggl_core::math::{Point3, Vector3};
use ggl_core::rng::seeded;
use ggl_core::shape::Normalization;
use ggl_core::synth::Category;
use ggl_model::train::data::{BatchConfig, draw_shape_batch};
use ggl_model::train::{StepReport, normal_term, train_vae};

use crate::common::{prepared_shapes, tiny_grid_vae, tiny_train};

#[test]
fn the_normal_term_is_the_mean_distance_of_the_gradient_from_the_normal() {
    let device = Device::flex();
    let t = |v: Vec<f32>| Tensor::<3>::from_data(TensorData::new(v, [1, 2, 3]), &device);
    let normals = vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0];
    let value = |g: Vec<f32>| normal_term(t(g), t(normals.clone())).into_scalar::<f32>();
    assert!(value(normals.clone()).abs() < 1e-5, "aligned: 0");
    assert!((value(vec![0.0; 6]) - 1.0).abs() < 1e-5, "flat: 1");
    let reversed: Vec<f32> = normals.iter().map(|x| -x).collect();
    assert!((value(reversed) - 2.0).abs() < 1e-5, "reversed: 2");
    // One point aligned, one with a gradient (0, 3, 4) against (1, 0, 0): |(-1, 3, 4)| / 2.
    let expected = 26f32.sqrt() / 2.0;
    assert!((value(vec![0.0, 0.0, 1.0, 0.0, 3.0, 4.0]) - expected).abs() < 1e-5);
}

#[test]
fn a_shape_batch_carries_the_normals_of_its_surface_points() {
    let surface: Vec<Point3> = (0..12).map(|i| Point3::new(i as f32, 0.0, 0.0)).collect();
    // Each normal names its point: the normal of point i is (0, i, 1) normalised.
    let normals: Vec<Vector3> = (0..12)
        .map(|i| Vector3::new(0.0, i as f32, 1.0).normalize())
        .collect();
    let sample = TrainingSample {
        surface_points: surface.clone(),
        surface_normals: normals,
        volume_points: vec![Point3::new(0.5, 0.5, 0.5); 10],
        volume_sdf: vec![0.5; 10],
        near_points: vec![Point3::new(0.1, 0.1, 0.1); 10],
        near_sdf: vec![0.1; 10],
        gap_points: vec![],
        gap_sdf: vec![],
        thin_points: vec![],
        thin_sdf: vec![],
        normalization: Normalization::default(),
    };
    let cfg = BatchConfig {
        input_points: 8,
        volume_points: 3,
        near_points: 2,
        surface_points: 5,
        ..Default::default()
    };
    let batch = draw_shape_batch(&sample, &cfg, 4, &mut seeded(3)).unwrap();
    assert_eq!(batch.normals.len(), 5 * 3);
    let first_surface = (3 + 2) * 3;
    for k in 0..5 {
        let i = batch.points[first_surface + 3 * k] as usize;
        let n = Vector3::new(0.0, i as f32, 1.0).normalize();
        assert_eq!(&batch.normals[3 * k..3 * k + 3], &[n.x, n.y, n.z]);
    }
}

const STEPS: usize = 200;

/// The normal term of each step of a tiny run on one chair with `weight`.
fn normal_curve(dir: &std::path::Path, weight: f32, normal_points: usize) -> Vec<f64> {
    let mut train = tiny_train(STEPS);
    train.lr = 3e-3;
    train.normal_weight = weight;
    train.data.normal_points = normal_points;
    let mut curve = Vec::new();
    let device = Device::flex().autodiff();
    train_vae(
        &dir.join("data"),
        &dir.join(format!("run-{weight}")),
        &tiny_grid_vae(),
        &train,
        false,
        &device,
        &mut |r: &StepReport| {
            let normal = r.parts.iter().find(|(name, _)| name == "normal");
            curve.push(normal.expect("a normal column").1);
        },
    )
    .unwrap();
    let header = std::fs::read_to_string(dir.join(format!("run-{weight}/loss.csv"))).unwrap();
    assert!(header.lines().next().unwrap().contains("normal"));
    curve
}

#[test]
fn training_with_the_normal_term_turns_the_field_to_the_normals() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    prepared_shapes(&dir.path().join("data"), Category::Chair, 1);
    let device = Device::flex().autodiff();

    // Without the weight the log keeps the columns it always had.
    train_vae(
        &dir.path().join("data"),
        &dir.path().join("plain"),
        &tiny_grid_vae(),
        &tiny_train(2),
        false,
        &device,
        &mut |r: &StepReport| assert!(r.parts.iter().all(|(name, _)| name != "normal")),
    )
    .unwrap();
    let plain = std::fs::read_to_string(dir.path().join("plain/loss.csv")).unwrap();
    assert!(!plain.lines().next().unwrap().contains("normal"), "{plain}");

    // A weight with no point to carry it is refused.
    let mut none = tiny_train(2);
    none.normal_weight = 1.0;
    let err = train_vae(
        &dir.path().join("data"),
        &dir.path().join("none"),
        &tiny_grid_vae(),
        &none,
        false,
        &device,
        &mut |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("normal_points"), "{err}");

    // Weighted, the term falls well below where a run that only logs it takes it.
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let weighted = normal_curve(dir.path(), 1.0, 64);
    let logged = normal_curve(dir.path(), 1e-6, 64);
    let (w_end, l_end) = (mean(&weighted[STEPS - 10..]), mean(&logged[STEPS - 10..]));
    assert!(
        w_end < 0.8 * l_end,
        "normal term at the end: weighted {w_end:.3}, only logged {l_end:.3} (start {:.3})",
        weighted[0]
    );
}
