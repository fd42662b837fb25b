//! Tiny configs and data shared by the model tests.

use std::sync::Mutex;

use std::path::Path;

use ggl_core::dataset::{PrepareConfig, prepare_mesh};
use ggl_core::synth::{Category, ShapeKey, Split, SynthConfig, synthesize};
use ggl_model::denoiser::DenoiserConfig;
use ggl_model::train::data::BatchConfig;
use ggl_model::train::{TrainPriorConfig, TrainVaeConfig};
use ggl_model::vae::VaeConfig;

pub fn tiny_vae() -> VaeConfig {
    VaeConfig {
        tokens: 16,
        channels: 4,
        width: 32,
        heads: 2,
        encoder_blocks: 1,
        decoder_blocks: 1,
        frequencies: 6,
        ff_mult: 2,
        ..Default::default()
    }
}

pub fn tiny_denoiser() -> DenoiserConfig {
    DenoiserConfig {
        tokens: 16,
        channels: 4,
        width: 32,
        heads: 2,
        blocks: 2,
        ff_mult: 2,
        noise_embedding: 32,
        ..Default::default()
    }
}

pub fn tiny_train(steps: usize) -> TrainVaeConfig {
    TrainVaeConfig {
        steps,
        batch: 2,
        lr: 1e-3,
        checkpoint_seconds: 1e9,
        data: BatchConfig {
            input_points: 256,
            volume_points: 256,
            near_points: 256,
            surface_points: 128,
            eikonal_points: 64,
            ..Default::default()
        },
        ..Default::default()
    }
}

pub fn tiny_prior_train(steps: usize) -> TrainPriorConfig {
    TrainPriorConfig {
        steps,
        batch: 4,
        checkpoint_seconds: 1e9,
        input_points: 256,
        ..Default::default()
    }
}

/// Prepared samples of `n` synthetic shapes under `dir/<category>/`.
pub fn prepared_shapes(dir: &Path, category: Category, n: usize) {
    let cfg = PrepareConfig {
        surface: 4096,
        volume: 4096,
        near: 4096,
        ..Default::default()
    };
    prepared_shapes_with(dir, category, n, &cfg);
}

/// `n` synthetic training shapes of `category` prepared by `cfg` into `dir/<category>/`.
pub fn prepared_shapes_with(dir: &Path, category: Category, n: usize, cfg: &PrepareConfig) {
    let out = dir.join(category.name());
    std::fs::create_dir_all(&out).unwrap();
    for index in 0..n {
        let key = ShapeKey {
            category,
            split: Split::Train,
            seed: 0,
            index,
        };
        let mesh = synthesize(&key, &SynthConfig { resolution: 64 })
            .unwrap()
            .mesh;
        prepare_mesh(&mesh, cfg, index as u64)
            .unwrap()
            .write_npz(&out.join(format!("{}.npz", key.id())))
            .unwrap();
    }
}

/// Tests that train take turns: ggl_model::seeding keeps their random draws apart, and two
/// trainings at once would only share the cores.
pub static TRAINING: Mutex<()> = Mutex::new(());

/// A grid VAE of 2^3 cells, as small as the tiny VecSet.
pub fn tiny_grid_vae() -> VaeConfig {
    let grid = ggl_model::vae::GridConfig {
        cells: 2,
        features: 8,
        hidden: 16,
        fine_features: 0,
        local_frequencies: 0,
        interpolation: Default::default(),
    };
    VaeConfig {
        frequencies: 4,
        ..VaeConfig::grid(grid, 4, 16)
    }
}

/// [`tiny_grid_vae`] with a second, finer feature grid (8^3 cells of 8 channels).
pub fn tiny_fine_grid_vae() -> VaeConfig {
    let mut config = tiny_grid_vae();
    config.grid.fine_features = 8;
    config
}

/// [`tiny_grid_vae`] reading its feature grid with the quadratic B-spline.
pub fn tiny_bspline_grid_vae() -> VaeConfig {
    let mut config = tiny_grid_vae();
    config.grid.interpolation = ggl_model::vae::Interpolation::Bspline;
    config
}
