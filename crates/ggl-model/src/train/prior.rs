//! Training the latent denoiser: `ggl train prior`.

use std::path::Path;

use burn::optim::AdamWConfig;
use burn::tensor::{Device, Int, Tensor, TensorData};
use ggl_core::rng::{derive_seed, seeded};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::denoiser::{Denoiser, DenoiserConfig};
use crate::run::{load_run, write_config};
use crate::train::data::ShapeSet;
use crate::train::latent_cache::LatentCache;
use crate::train::session::{LoopSettings, open_run, run_steps, single_graph};
use crate::train::{StepReport, TrainSummary};
use crate::vae::{Vae, VaeArchitecture, VaeConfig};
use crate::{ModelError, Result};

/// How the denoiser is trained: `ln sigma ~ N(mean, std^2)`, loss
/// `mean (1 + sigma^2) (eps_hat - eps)^2` on encoder posterior samples (or means) of fresh
/// surface samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainPriorConfig {
    /// Optimiser steps. Default 4000.
    pub steps: usize,
    /// Latents per step. Default 32.
    pub batch: usize,
    /// AdamW learning rate (reference 1e-4). Default 3e-4.
    pub lr: f64,
    /// AdamW weight decay. Default 1e-4.
    pub weight_decay: f32,
    /// Mean of ln sigma (reference -1.2).
    pub log_sigma_mean: f32,
    /// Standard deviation of ln sigma (reference 1.2).
    pub log_sigma_std: f32,
    /// Measure the latents' scale before training and store it in the denoiser's config.
    /// Default true.
    pub measure_latent_scale: bool,
    /// Seed of initialisation, batches, noise and dropout.
    pub seed: u64,
    /// Seconds between checkpoints. Default 120.
    pub checkpoint_seconds: f64,
    /// Input points of each encoding (noise and outliers are off).
    pub input_points: usize,
    /// Encodings of each training shape, each from its own draw of input points, computed
    /// once before the first step; every batch draws posterior samples (or, with
    /// `posterior_means`, the means) of them. Default 4.
    pub encodings_per_shape: usize,
    /// Train on the encodings' posterior means instead of posterior samples (and measure the
    /// latent scale on them). A posterior sample carries the posterior's own noise, which no
    /// denoiser can tell from the noise it is trained to predict when sigma is below the
    /// posterior's standard deviation; the means leave the small sigma learnable. Default
    /// false.
    pub posterior_means: bool,
}

impl Default for TrainPriorConfig {
    fn default() -> Self {
        TrainPriorConfig {
            steps: 4000,
            batch: 32,
            lr: 3e-4,
            weight_decay: 1e-4,
            log_sigma_mean: -1.2,
            log_sigma_std: 1.2,
            measure_latent_scale: true,
            seed: 0,
            checkpoint_seconds: 120.0,
            input_points: 2048,
            encodings_per_shape: 4,
            posterior_means: false,
        }
    }
}

const COLUMNS: [&str; 2] = ["loss", "seconds"];

/// Train a denoiser on latents of the VAE in `vae_run`, encoding the shapes under `data`,
/// into the run folder `out`. `device` must have autodiff (the VAE runs without it).
#[allow(clippy::too_many_arguments)]
pub fn train_prior(
    vae_run: &Path,
    data: &Path,
    out: &Path,
    denoiser_config: &DenoiserConfig,
    train: &TrainPriorConfig,
    resume: bool,
    device: &Device,
    on_step: &mut dyn FnMut(&StepReport),
) -> Result<TrainSummary> {
    let plain = device.clone().without_autodiff();
    let (vc, vae) = load_run(vae_run, &plain, |c: &VaeConfig, d| {
        c.validate()?;
        Ok(Vae::new(c, d))
    })?;
    let set = ShapeSet::load(data)?;
    let (mut dc, tc, ckpt) = open_run(out, resume, denoiser_config, train, |t, new| {
        t.steps = new.steps
    })?;
    if dc.tokens != vc.tokens || dc.channels != vc.channels {
        return Err(ModelError::LatentMismatch(format!(
            "the denoiser's latent shape {}x{} differs from the VAE's {}x{}",
            dc.tokens, dc.channels, vc.tokens, vc.channels
        )));
    }
    if vc.architecture == VaeArchitecture::Grid && !dc.positions {
        return Err(ModelError::InvalidSetting(
            "the grid VAE's latent tokens have fixed places: set \"positions\": true in the prior's model config".into(),
        ));
    }
    if dc.classes > 0 && dc.classes < set.classes.len() {
        return Err(ModelError::InvalidSetting(format!(
            "{} classes configured for {} in the data",
            dc.classes,
            set.classes.len()
        )));
    }
    let cache = LatentCache::encode(
        &vae,
        &vc,
        &set,
        tc.encodings_per_shape,
        tc.input_points,
        tc.seed,
        &plain,
    )?;
    if ckpt.is_none() && tc.measure_latent_scale {
        let mut rng = seeded(derive_seed(tc.seed, "latent-scale"));
        let z: Vec<f32> = (0..cache.entries())
            .flat_map(|e| cache.draw(e, tc.posterior_means, &mut rng).0)
            .collect();
        let mean = z.iter().map(|&v| v as f64).sum::<f64>() / z.len() as f64;
        let var = z.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / z.len() as f64;
        dc.latent_scale = (var.sqrt() as f32).max(1e-4);
    }
    dc.validate()?;
    std::fs::create_dir_all(out).map_err(|e| ModelError::Io {
        path: out.into(),
        source: e,
    })?;
    write_config(&out.join("config.json"), &dc)?;
    write_config(&out.join("train.json"), &tc)?;

    let model = crate::seeding::build_seeded(device, tc.seed, || Denoiser::new(&dc, device));
    let optim = AdamWConfig::new().with_weight_decay(tc.weight_decay).init();
    let settings = LoopSettings {
        out,
        config: &dc,
        title: "denoiser training loss",
        columns: &COLUMNS,
        steps: tc.steps,
        lr: crate::train::LrSchedule::constant(tc.lr),
        max_seconds: None,
        checkpoint_seconds: tc.checkpoint_seconds,
    };
    let (b, m, c) = (tc.batch, dc.tokens, dc.channels);
    run_steps(
        &settings,
        model,
        optim,
        ckpt,
        |model, step| {
            let mut rng = seeded(derive_seed(tc.seed, &format!("prior-step-{step}")));
            // Held through the forward pass, whose dropout draws from the device's stream.
            let _dropout = crate::seeding::seeded_stream(
                device,
                derive_seed(tc.seed, &format!("prior-dropout-{step}")),
            );
            let (mut z, mut classes) = (Vec::with_capacity(b * m * c), Vec::with_capacity(b));
            for _ in 0..b {
                let e = rng.random_range(0..cache.entries());
                let (zi, ci) = cache.draw(e, tc.posterior_means, &mut rng);
                z.extend(zi.iter().map(|v| v / dc.latent_scale));
                classes.push(ci);
            }
            let eps: Vec<f32> = (0..b * m * c)
                .map(|_| StandardNormal.sample(&mut rng))
                .collect();
            let sigma: Vec<f32> = (0..b)
                .map(|_| {
                    let n: f32 = StandardNormal.sample(&mut rng);
                    (tc.log_sigma_mean + tc.log_sigma_std * n).exp()
                })
                .collect();
            let z = Tensor::<3>::from_data(TensorData::new(z, [b, m, c]), device);
            let eps = Tensor::<3>::from_data(TensorData::new(eps, [b, m, c]), device);
            let sig = Tensor::<1>::from_data(TensorData::new(sigma, [b]), device);
            let col = |t: Tensor<1>| t.unsqueeze_dim::<2>(1).unsqueeze_dim::<3>(2);
            let noisy = z + eps.clone() * col(sig.clone());
            let class = (dc.classes > 0)
                .then(|| Tensor::<1, Int>::from_data(TensorData::new(classes, [b]), device));
            let eps_hat = model.eps_hat(noisy, sig.clone(), class);
            let weight = col(sig.powi_scalar(2).add_scalar(1.0));
            let loss = ((eps_hat - eps).powi_scalar(2) * weight).mean();
            // One graph: the denoiser's dropout draws from the device's random stream, which
            // shards on several threads would share in no fixed order.
            Ok(single_graph(model, loss, Vec::new()))
        },
        on_step,
    )
}
