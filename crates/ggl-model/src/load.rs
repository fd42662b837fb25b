//! Loading a model: from a folder of run folders (`vae/`, `prior/`) or from the bytes of a
//! model embedded in a binary.

use std::path::Path;

use burn::tensor::Device;

use crate::denoiser::{Denoiser, DenoiserConfig};
use crate::latent::{LatentModel, PAPER_ENCODER_POINTS};
use crate::run::{Weights, load_run, read_config};
use crate::train::TrainVaeConfig;
use crate::vae::{Vae, VaeConfig};
use crate::{ModelError, Result};

/// Load the model folder layout `DIR/vae/` and `DIR/prior/` (run folders). Without `prior/`
/// the VAE loads alone ([`LatentModel::without_prior`]).
pub fn load_model(dir: &Path, device: &Device) -> Result<LatentModel> {
    let (vae_config, vae) = load_run(&dir.join("vae"), device, |c: &VaeConfig, d| {
        c.validate()?;
        Ok(Vae::new(c, d))
    })?;
    let encoder_points = trained_input_points(&dir.join("vae").join("train.json"))?;
    if !dir.join("prior").exists() {
        let mut model = LatentModel::without_prior(vae_config, vae, device.clone());
        model.encoder_points = encoder_points;
        return Ok(model);
    }
    let (denoiser_config, denoiser) =
        load_run(&dir.join("prior"), device, |c: &DenoiserConfig, d| {
            c.validate()?;
            Ok(Denoiser::new(c, d))
        })?;
    check_pair(&vae_config, &denoiser_config, &dir.display().to_string())?;
    let mut model = LatentModel::new(vae_config, vae, denoiser_config, denoiser, device.clone());
    model.encoder_points = encoder_points;
    Ok(model)
}

/// The encoder input count a VAE run trained with, from its `train.json`; the paper's 2048
/// when the run folder has none.
fn trained_input_points(path: &Path) -> Result<usize> {
    if !path.exists() {
        return Ok(PAPER_ENCODER_POINTS);
    }
    let tc: TrainVaeConfig = read_config(path)?;
    Ok(tc.data.input_points)
}

/// The encoder input count of a VAE's `train.json` text (for an embedded model).
pub fn input_points_of(train_json: &str) -> Result<usize> {
    let tc: TrainVaeConfig = serde_json::from_str(train_json)
        .map_err(|e| ModelError::Embedded(format!("embedded train.json: {e}")))?;
    Ok(tc.data.input_points)
}

/// Build the model from config JSON and weights bytes (for a model embedded in a binary).
pub fn model_from_bytes(
    vae_config: &str,
    vae_weights: &[u8],
    prior_config: &str,
    prior_weights: &[u8],
    device: &Device,
) -> Result<LatentModel> {
    let bad = |m: serde_json::Error| ModelError::Embedded(format!("embedded config: {m}"));
    let vc: VaeConfig = serde_json::from_str(vae_config).map_err(bad)?;
    let dc: DenoiserConfig = serde_json::from_str(prior_config).map_err(bad)?;
    vc.validate()?;
    dc.validate()?;
    check_pair(&vc, &dc, "embedded model")?;
    let vae = Vae::new(&vc, device).with_weights(vae_weights, "embedded VAE")?;
    let denoiser = Denoiser::new(&dc, device).with_weights(prior_weights, "embedded prior")?;
    Ok(LatentModel::new(vc, vae, dc, denoiser, device.clone()))
}

fn check_pair(vc: &VaeConfig, dc: &DenoiserConfig, what: &str) -> Result<()> {
    if vc.tokens != dc.tokens || vc.channels != dc.channels {
        return Err(ModelError::LatentMismatch(format!(
            "{what}: the prior's latents ({}x{}) do not match the VAE's ({}x{})",
            dc.tokens, dc.channels, vc.tokens, vc.channels
        )));
    }
    Ok(())
}
