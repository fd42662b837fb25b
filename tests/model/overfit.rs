use burn::tensor::Device;
use ggl_core::dataset::TrainingSample;
use ggl_core::io::Shape;
use ggl_core::marching_cubes::{GridSpec, HierarchicalConfig, extract_hierarchical};
use ggl_core::math::Point3;
use ggl_core::metrics::{MetricsConfig, evaluate_shapes};
use ggl_core::synth::Category;
use ggl_core::{PointCloud, TriMesh};
use ggl_model::run::load_run;
use ggl_model::train::data::BatchConfig;
use ggl_model::train::{TrainVaeConfig, train_vae};
use ggl_model::vae::{GridConfig, LatentOracle, Vae, VaeConfig};

use crate::common::prepared_shapes;

#[test]
fn the_vae_overfits_a_few_shapes_far_better_than_a_sphere() {
    let vae_cfg = VaeConfig {
        tokens: 32,
        channels: 8,
        width: 64,
        heads: 4,
        encoder_blocks: 1,
        decoder_blocks: 1,
        frequencies: 6,
        ff_mult: 2,
        ..Default::default()
    };
    overfits(&vae_cfg, 700, 0.5);
}

/// The grid model, held to the same bar in fewer steps (its 4^3 cells are coarse for a car:
/// this checks that it learns, not how well it can).
#[test]
fn the_grid_vae_overfits_a_few_shapes_far_better_than_a_sphere() {
    let grid = GridConfig {
        cells: 4,
        features: 16,
        hidden: 32,
        fine_features: 0,
        local_frequencies: 0,
        interpolation: Default::default(),
    };
    overfits(&VaeConfig::grid(grid, 8, 32), 300, 0.5);
}

/// Train `vae_cfg` for `steps` on two cars and require the decoded first car's CD to be below
/// `fraction` of the best sphere's.
fn overfits(vae_cfg: &VaeConfig, steps: usize, fraction: f64) {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    prepared_shapes(&data, Category::Car, 2);
    let train = TrainVaeConfig {
        steps,
        batch: 4,
        lr: 1e-3,
        checkpoint_seconds: 1e9,
        data: BatchConfig {
            input_points: 512,
            volume_points: 512,
            near_points: 512,
            surface_points: 256,
            eikonal_points: 128,
            ..Default::default()
        },
        ..Default::default()
    };
    let run = dir.path().join("run");
    train_vae(
        &data,
        &run,
        vae_cfg,
        &train,
        false,
        &Device::flex().autodiff(),
        &mut |_| {},
    )
    .unwrap();
    let device = Device::flex();
    let (cfg, vae) = load_run(&run, &device, |c: &VaeConfig, d| Ok(Vae::new(c, d))).unwrap();
    let npz = std::fs::read_dir(data.join("car"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let sample = TrainingSample::read_npz(&npz).unwrap();
    let input: Vec<Point3> = sample.surface_points[..512].to_vec();
    let z = vae.encode_cloud(&cfg, &input, &device).unwrap().mean;
    let oracle = LatentOracle::new(&vae, z);
    let (mesh, _) = extract_hierarchical(
        &GridSpec::cube(64),
        &oracle,
        &HierarchicalConfig {
            band: 2.0,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        !mesh.triangles.is_empty(),
        "the decoded field has no surface"
    );
    let gt = Shape::Points(
        PointCloud::new(
            sample.surface_points.clone(),
            Some(sample.surface_normals.clone()),
        )
        .unwrap(),
    );
    let metrics = MetricsConfig {
        samples: 4000,
        ..Default::default()
    };
    let cd = evaluate_shapes(&Shape::Mesh(mesh), &gt, &metrics)
        .unwrap()
        .cd_x100;
    // The best sphere about the centre, for comparison.
    let r = sample
        .surface_points
        .iter()
        .map(|p| p.coords.norm())
        .sum::<f32>()
        / sample.surface_points.len() as f32;
    let sphere = |p: &[Point3]| -> Vec<f32> { p.iter().map(|q| q.coords.norm() - r).collect() };
    let (sm, _) = ggl_core::marching_cubes::extract_dense(&GridSpec::cube(64), &sphere).unwrap();
    let cd_sphere = evaluate_shapes(&Shape::Mesh(sm), &gt, &metrics)
        .unwrap()
        .cd_x100;
    eprintln!("decoded car: CD x100 {cd:.3}; sphere: {cd_sphere:.3}");
    assert!(
        cd < fraction * cd_sphere,
        "decoded CD {cd} not well below the sphere's {cd_sphere}"
    );
    let _ = TriMesh::default();
}
