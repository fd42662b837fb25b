//! The prior's loss per noise level: how well the denoiser predicts the noise at each sigma,
//! on encodings of training or held-out shapes (`ggl train prior --held-out`).

use std::path::Path;

use burn::tensor::{Device, Int, Tensor, TensorData};
use ggl_core::rng::{derive_seed, seeded};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::denoiser::{Denoiser, DenoiserConfig};
use crate::run::load_run;
use crate::train::data::ShapeSet;
use crate::train::latent_cache::LatentCache;
use crate::vae::{Vae, VaeConfig};
use crate::{ModelError, Result};

/// What [`prior_sigma_losses`] measures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SigmaLossConfig {
    /// The noise levels, in the prior's normalised latent units. Default 0.02, 0.05, 0.2, 1, 10.
    pub sigmas: Vec<f32>,
    /// Noise draws per latent and sigma. Default 4.
    pub draws: usize,
    /// Input points of each encoding. Default 1024.
    pub input_points: usize,
    /// Latents per forward pass. Default 16.
    pub batch: usize,
    /// Seed of the encodings' input points, the posterior samples and the noise.
    pub seed: u64,
    /// Measure on the posterior means instead of posterior samples (as a prior trained with
    /// `posterior_means` sees them). Default false.
    pub posterior_means: bool,
}

impl Default for SigmaLossConfig {
    fn default() -> Self {
        SigmaLossConfig {
            sigmas: vec![0.02, 0.05, 0.2, 1.0, 10.0],
            draws: 4,
            input_points: 1024,
            batch: 16,
            seed: 0,
            posterior_means: false,
        }
    }
}

/// The loss at one noise level.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SigmaLoss {
    /// The noise level.
    pub sigma: f32,
    /// Mean squared error of the noise prediction, `mean (eps_hat - eps)^2`.
    pub eps_mse: f64,
    /// The training loss at this sigma, `(1 + sigma^2) eps_mse`.
    pub weighted: f64,
    /// `eps_mse` of the preconditioning alone (the network's output at zero), the value an
    /// untrained denoiser has: the share of it that is left says what the network learned.
    pub untrained_eps_mse: f64,
}

/// The loss of the denoiser in `prior_run` at each of `config.sigmas`, on one posterior sample
/// (or the posterior mean) of one encoding of each shape under `data`, encoded by the VAE in
/// `vae_run`.
pub fn prior_sigma_losses(
    vae_run: &Path,
    prior_run: &Path,
    data: &Path,
    config: &SigmaLossConfig,
    device: &Device,
) -> Result<Vec<SigmaLoss>> {
    if config.draws == 0 || config.batch == 0 || config.input_points == 0 {
        return Err(ModelError::InvalidSetting(
            "draws, batch and input points must be at least 1".into(),
        ));
    }
    if let Some(s) = config.sigmas.iter().find(|s| !(**s > 0.0 && s.is_finite())) {
        return Err(ModelError::InvalidSetting(format!(
            "sigma {s} is not positive"
        )));
    }
    let device = device.clone().without_autodiff();
    let (vc, vae) = load_run(vae_run, &device, |c: &VaeConfig, d| {
        c.validate()?;
        Ok(Vae::new(c, d))
    })?;
    let (dc, denoiser) = load_run(prior_run, &device, |c: &DenoiserConfig, d| {
        c.validate()?;
        Ok(Denoiser::new(c, d))
    })?;
    if dc.tokens != vc.tokens || dc.channels != vc.channels {
        return Err(ModelError::LatentMismatch(format!(
            "{}: the prior's latent shape {}x{} differs from the VAE's {}x{}",
            prior_run.display(),
            dc.tokens,
            dc.channels,
            vc.tokens,
            vc.channels
        )));
    }
    let set = ShapeSet::load(data)?;
    let cache = LatentCache::encode(
        &vae,
        &vc,
        &set,
        1,
        config.input_points,
        derive_seed(config.seed, "sigma-loss-encodings"),
        &device,
    )?;
    let mut rng = seeded(derive_seed(config.seed, "sigma-loss"));
    let latents: Vec<(Vec<f32>, i64)> = (0..cache.entries())
        .map(|e| {
            let (z, class) = cache.draw(e, config.posterior_means, &mut rng);
            (z.into_iter().map(|v| v / dc.latent_scale).collect(), class)
        })
        .collect();
    let (m, c) = (dc.tokens, dc.channels);
    let mut out = Vec::with_capacity(config.sigmas.len());
    for &sigma in &config.sigmas {
        let (mut err, mut untrained, mut count) = (0f64, 0f64, 0usize);
        for _ in 0..config.draws {
            for chunk in latents.chunks(config.batch) {
                let b = chunk.len();
                let z: Vec<f32> = chunk.iter().flat_map(|(z, _)| z).copied().collect();
                let class = (dc.classes > 0).then(|| {
                    let c: Vec<i64> = chunk.iter().map(|(_, c)| *c).collect();
                    Tensor::<1, Int>::from_data(TensorData::new(c, [b]), &device)
                });
                let eps: Vec<f32> = (0..b * m * c)
                    .map(|_| StandardNormal.sample(&mut rng))
                    .collect();
                let noisy: Vec<f32> = z.iter().zip(&eps).map(|(z, e)| z + sigma * e).collect();
                let t = Tensor::<3>::from_data(TensorData::new(noisy.clone(), [b, m, c]), &device);
                let s = Tensor::<1>::from_data(TensorData::new(vec![sigma; b], [b]), &device);
                let eps_hat = denoiser
                    .eps_hat(t, s, class)
                    .into_data()
                    .try_to_vec::<f32>()
                    .map_err(|e| ModelError::TensorData(format!("{e:?}")))?;
                let c_skip = sigma / (1.0 + sigma * sigma);
                for ((h, e), x) in eps_hat.iter().zip(&eps).zip(&noisy) {
                    err += ((h - e) as f64).powi(2);
                    untrained += ((c_skip * x - e) as f64).powi(2);
                }
                count += b * m * c;
            }
        }
        let eps_mse = err / count as f64;
        out.push(SigmaLoss {
            sigma,
            eps_mse,
            weighted: (1.0 + (sigma as f64).powi(2)) * eps_mse,
            untrained_eps_mse: untrained / count as f64,
        });
    }
    Ok(out)
}
