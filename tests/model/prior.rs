//! The prior over grid latents: patches of cells as transformer tokens, and its loss per
//! noise level.

use std::path::{Path, PathBuf};

use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::synth::Category;
use ggl_model::denoiser::patches::{from_patches, to_patches};
use ggl_model::denoiser::{Denoiser, DenoiserConfig};
use ggl_model::run::save_run;
use ggl_model::train::{
    SigmaLossConfig, TrainPriorConfig, prior_sigma_losses, train_prior, train_vae,
};
use ggl_model::vae::{GridConfig, VaeConfig};

use crate::common::{prepared_shapes, tiny_denoiser, tiny_prior_train, tiny_train};

/// Cell `(i, j, k)` of an `n`-grid, channel `ch`, holds `1000 i + 100 j + 10 k + ch`.
fn labelled_grid(n: usize, c: usize) -> Tensor<3> {
    let mut v = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                for ch in 0..c {
                    v.push((1000 * i + 100 * j + 10 * k + ch) as f32);
                }
            }
        }
    }
    Tensor::<3>::from_data(TensorData::new(v, [1, n * n * n, c]), &Device::flex())
}

#[test]
fn a_patch_token_holds_its_block_of_cells_and_the_inverse_restores_the_grid() {
    let (n, p, c) = (4, 2, 3);
    let grid = labelled_grid(n, c);
    let patches = to_patches(grid.clone(), n, p);
    assert_eq!(patches.dims(), [1, 8, 24]);
    let v = patches.clone().into_data().try_to_vec::<f32>().unwrap();
    let q = n / p;
    for (big_i, big_j, big_k) in [(0, 0, 0), (1, 0, 1), (0, 1, 1), (1, 1, 0)] {
        let token = (big_i * q + big_j) * q + big_k;
        let row = &v[token * 24..(token + 1) * 24];
        let mut expected = Vec::new();
        for a in 0..p {
            for b in 0..p {
                for cc in 0..p {
                    let (i, j, k) = (big_i * p + a, big_j * p + b, big_k * p + cc);
                    for ch in 0..c {
                        expected.push((1000 * i + 100 * j + 10 * k + ch) as f32);
                    }
                }
            }
        }
        assert_eq!(row, &expected[..], "patch ({big_i}, {big_j}, {big_k})");
    }
    let back = from_patches(patches, n, p).into_data().try_to_vec::<f32>();
    assert_eq!(back.unwrap(), grid.into_data().try_to_vec::<f32>().unwrap());
    let same = to_patches(labelled_grid(n, c), n, 1);
    assert_eq!(
        same.dims(),
        [1, 64, 3],
        "patch 1 leaves the tokens as they are"
    );
}

#[test]
fn a_patched_prior_needs_a_cube_of_tokens_its_patch_divides() {
    let config = |tokens, patch| DenoiserConfig {
        tokens,
        patch,
        positions: true,
        ..tiny_denoiser()
    };
    config(64, 2).validate().unwrap();
    config(512, 4).validate().unwrap();
    for (tokens, patch) in [(64, 3), (50, 2), (64, 0)] {
        let err = config(tokens, patch).validate().unwrap_err();
        assert!(err.to_string().contains("patch"), "{tokens} {patch}: {err}");
    }
    let den = Denoiser::new(&config(64, 2), &Device::flex());
    let z = labelled_grid(4, 4).div_scalar(1000.0);
    let sigma = Tensor::<1>::from_data(TensorData::new(vec![0.5f32], [1]), &Device::flex());
    assert_eq!(den.eps_hat(z, sigma, None).dims(), [1, 64, 4]);
}

/// A 4^3-cell grid VAE, so that patches of 2^3 cells give 8 transformer tokens.
fn small_grid_vae() -> VaeConfig {
    let grid = GridConfig {
        cells: 4,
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

/// Two prepared chairs in `dir/data`, the small grid VAE trained `steps` steps on them in
/// `dir/vae`, and a patched prior's config for its latent.
fn trained_grid_vae(dir: &Path, steps: usize) -> (PathBuf, PathBuf, VaeConfig, DenoiserConfig) {
    let data = dir.join("data");
    prepared_shapes(&data, Category::Chair, 2);
    let vae = dir.join("vae");
    let vc = small_grid_vae();
    let ad = Device::flex().autodiff();
    train_vae(
        &data,
        &vae,
        &vc,
        &tiny_train(steps),
        false,
        &ad,
        &mut |_| {},
    )
    .unwrap();
    let dc = DenoiserConfig {
        tokens: vc.tokens,
        channels: vc.channels,
        positions: true,
        patch: 2,
        ..tiny_denoiser()
    };
    (data, vae, vc, dc)
}

/// An untrained denoiser (its output layer starts at zero) predicts the noise by its
/// preconditioning alone, which the measurement reports as the untrained error.
#[test]
fn the_loss_per_sigma_of_an_untrained_prior_is_the_preconditioning_alone() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let (data, vae, _, dc) = trained_grid_vae(dir.path(), 2);
    let ad = Device::flex().autodiff();
    let config = SigmaLossConfig {
        sigmas: vec![0.05, 1.0],
        draws: 2,
        input_points: 256,
        ..Default::default()
    };
    let untrained = dir.path().join("untrained");
    save_run(&untrained, &dc, &Denoiser::new(&dc, &Device::flex())).unwrap();
    let before = prior_sigma_losses(&vae, &untrained, &data, &config, &ad).unwrap();
    assert_eq!(before.len(), 2);
    for l in &before {
        assert!(
            (l.eps_mse - l.untrained_eps_mse).abs() <= 1e-6 * l.untrained_eps_mse,
            "{l:?}"
        );
        assert!((l.weighted - (1.0 + (l.sigma as f64).powi(2)) * l.eps_mse).abs() < 1e-9);
    }

    // A trained prior measures its latents' scale, so that they reach it with unit variance:
    // the preconditioning's error at sigma = 1 is then (E z^2 + 1) / 4, about one half (the
    // untrained config above has scale 1 instead).
    let prior = dir.path().join("prior");
    train_prior(
        &vae,
        &data,
        &prior,
        &dc,
        &tiny_prior_train(3),
        false,
        &ad,
        &mut |_| {},
    )
    .unwrap();
    let after = prior_sigma_losses(&vae, &prior, &data, &config, &ad).unwrap();
    let at_one = after.iter().find(|l| l.sigma == 1.0).unwrap();
    assert!((0.4..0.6).contains(&at_one.untrained_eps_mse), "{at_one:?}");
    assert!(at_one.eps_mse.is_finite() && at_one.eps_mse > 0.0);
    let again = prior_sigma_losses(&vae, &prior, &data, &config, &ad).unwrap();
    assert_eq!(after, again, "same seed, same measurement");
}

/// The grid VAE takes no query tokens, so its prior encodes shapes from fewer input points
/// than the grid has cells (as a 16^3 grid's 4096 cells from 1024 points).
#[test]
fn a_grid_prior_encodes_from_fewer_points_than_the_grid_has_cells() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let (data, vae, vc, dc) = trained_grid_vae(dir.path(), 1);
    let ad = Device::flex().autodiff();
    let points = vc.tokens / 2;
    let train = TrainPriorConfig {
        input_points: points,
        ..tiny_prior_train(1)
    };
    let prior = dir.path().join("prior");
    train_prior(&vae, &data, &prior, &dc, &train, false, &ad, &mut |_| {}).unwrap();
    let config = SigmaLossConfig {
        sigmas: vec![1.0],
        draws: 1,
        input_points: points,
        ..Default::default()
    };
    let losses = prior_sigma_losses(&vae, &prior, &data, &config, &ad).unwrap();
    assert!(
        losses[0].eps_mse.is_finite() && losses[0].eps_mse > 0.0,
        "{losses:?}"
    );
}

/// A prior trained on the posterior means measures the means' scale, which lacks the
/// posterior's own variance that the samples carry: a VAE trained two steps still has a
/// posterior of about unit variance, so the samples' scale is well above the means'.
#[test]
fn a_prior_on_posterior_means_measures_the_means_scale_not_the_samples() {
    let _turn = crate::common::TRAINING
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let (data, vae, _, dc) = trained_grid_vae(dir.path(), 2);
    let ad = Device::flex().autodiff();
    let scale = |name: &str, posterior_means: bool| {
        let prior = dir.path().join(name);
        let train = TrainPriorConfig {
            posterior_means,
            ..tiny_prior_train(1)
        };
        train_prior(&vae, &data, &prior, &dc, &train, false, &ad, &mut |_| {}).unwrap();
        let text = std::fs::read_to_string(prior.join("config.json")).unwrap();
        let config: DenoiserConfig = serde_json::from_str(&text).unwrap();
        config.latent_scale
    };
    let (samples, means) = (scale("samples", false), scale("means", true));
    assert!(
        means > 0.0 && samples > 1.2 * means,
        "samples {samples}, means {means}"
    );

    // The loss per sigma on the means is the same from one call to the next: the means draw
    // nothing from the random stream that the noise draws from.
    let prior = dir.path().join("means");
    let config = SigmaLossConfig {
        sigmas: vec![0.05, 1.0],
        draws: 1,
        input_points: 256,
        posterior_means: true,
        ..Default::default()
    };
    let first = prior_sigma_losses(&vae, &prior, &data, &config, &ad).unwrap();
    assert_eq!(
        first,
        prior_sigma_losses(&vae, &prior, &data, &config, &ad).unwrap()
    );
    let on_samples = SigmaLossConfig {
        posterior_means: false,
        ..config.clone()
    };
    let other = prior_sigma_losses(&vae, &prior, &data, &on_samples, &ad).unwrap();
    assert_ne!(first, other, "means and samples are different latents");
}
