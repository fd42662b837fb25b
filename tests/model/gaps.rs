//! Gap and thin-part points (`ggl data prepare --gap --thin`) in the VAE's batches and training.

use burn::tensor::Device;
use ggl_core::dataset::{PrepareConfig, TrainingSample};
use ggl_core::math::{Point3, Vector3};
use ggl_core::rng::seeded;
use ggl_core::shape::Normalization;
use ggl_core::synth::Category;
use ggl_model::train::data::{BatchConfig, draw_shape_batch};
use ggl_model::train::train_vae;

use crate::common::{prepared_shapes, prepared_shapes_with, tiny_grid_vae, tiny_train};

/// A sample whose kinds of points carry telltale distances: volume 5, near 1, gap 2, thin 3.
fn marked_sample(with_narrow: bool) -> TrainingSample {
    let grid = |n: usize, z: f32| -> Vec<Point3> {
        (0..n)
            .map(|i| Point3::new((i % 7) as f32 * 0.1, (i / 7) as f32 * 0.1, z))
            .collect()
    };
    let narrow = if with_narrow { 20 } else { 0 };
    TrainingSample {
        surface_points: grid(40, 0.0),
        surface_normals: vec![Vector3::z(); 40],
        volume_points: grid(30, 0.5),
        volume_sdf: vec![5.0; 30],
        near_points: grid(30, 0.1),
        near_sdf: vec![1.0; 30],
        gap_points: grid(narrow, 0.2),
        gap_sdf: vec![2.0; narrow],
        thin_points: grid(narrow, 0.3),
        thin_sdf: vec![3.0; narrow],
        normalization: Normalization::default(),
    }
}

#[test]
fn gap_and_thin_points_follow_the_near_surface_points_in_a_shape_batch() {
    let cfg = BatchConfig {
        input_points: 16,
        volume_points: 3,
        near_points: 4,
        gap_points: 5,
        thin_points: 2,
        surface_points: 2,
        ..Default::default()
    };
    let batch = draw_shape_batch(&marked_sample(true), &cfg, 4, &mut seeded(1)).unwrap();
    let expected = [
        vec![5.0; 3],
        vec![1.0; 4],
        vec![2.0; 5],
        vec![3.0; 2],
        vec![0.0; 2],
    ]
    .concat();
    assert_eq!(batch.sdf, expected);
    assert_eq!(batch.points.len(), 16 * 3);
    // A shape without such points fills their places with near-surface points.
    let batch = draw_shape_batch(&marked_sample(false), &cfg, 4, &mut seeded(1)).unwrap();
    let expected = [vec![5.0; 3], vec![1.0; 11], vec![0.0; 2]].concat();
    assert_eq!(batch.sdf, expected);
    // Without them asked for, the draw is the one made before they existed.
    let none = BatchConfig {
        gap_points: 0,
        thin_points: 0,
        ..cfg.clone()
    };
    let a = draw_shape_batch(&marked_sample(true), &none, 4, &mut seeded(1)).unwrap();
    let b = draw_shape_batch(&marked_sample(false), &none, 4, &mut seeded(1)).unwrap();
    assert_eq!((a.points, a.sdf), (b.points, b.sdf));
}

#[test]
fn training_with_gap_or_thin_points_needs_them_in_the_data() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain");
    prepared_shapes(&plain, Category::Chair, 1);
    let mut train = tiny_train(2);
    train.data.gap_points = 64;
    let device = Device::flex().autodiff();
    let err = train_vae(
        &plain,
        &dir.path().join("run"),
        &tiny_grid_vae(),
        &train,
        false,
        &device,
        &mut |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("gap_points") && err.contains("--gap"), "{err}");
    let mut thin_only = tiny_train(2);
    thin_only.data.thin_points = 32;
    let err = train_vae(
        &plain,
        &dir.path().join("run-thin"),
        &tiny_grid_vae(),
        &thin_only,
        false,
        &device,
        &mut |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("thin_points") && err.contains("--thin"),
        "{err}"
    );

    // The same shape prepared with both trains, the near-surface term over all three kinds.
    let gaps = dir.path().join("gaps");
    let cfg = PrepareConfig {
        surface: 4096,
        volume: 4096,
        near: 4096,
        gap: 1024,
        thin: 1024,
        ..Default::default()
    };
    prepared_shapes_with(&gaps, Category::Chair, 1, &cfg);
    let file = std::fs::read_dir(gaps.join("chair"))
        .unwrap()
        .next()
        .unwrap();
    let sample = TrainingSample::read_npz(&file.unwrap().path()).unwrap();
    assert!(!sample.gap_points.is_empty(), "a chair has narrow gaps");
    assert!(!sample.thin_points.is_empty(), "a chair has thin parts");
    train.data.thin_points = 32;
    let summary = train_vae(
        &gaps,
        &dir.path().join("run-gaps"),
        &tiny_grid_vae(),
        &train,
        false,
        &device,
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(summary.steps, 2);
    assert!(summary.final_loss.is_finite());
}
