//! The default model, compiled into the library: the grid VAE and its patched transformer
//! denoiser, trained by ggl on its four synthetic categories (`MODELS.md` says how and how
//! good they are). No file or download is needed.

use burn::tensor::Device;

use crate::Result;
use crate::latent::LatentModel;
use crate::load::{input_points_of, model_from_bytes};

const VAE_CONFIG: &str = include_str!("../models/default/vae/config.json");
const VAE_WEIGHTS: &[u8] = include_bytes!("../models/default/vae/model.bpk");
const VAE_TRAIN: &str = include_str!("../models/default/vae/train.json");
const PRIOR_CONFIG: &str = include_str!("../models/default/prior/config.json");
const PRIOR_WEIGHTS: &[u8] = include_bytes!("../models/default/prior/model.bpk");

/// The embedded default model on `device`.
pub fn default_model(device: &Device) -> Result<LatentModel> {
    let mut model = model_from_bytes(VAE_CONFIG, VAE_WEIGHTS, PRIOR_CONFIG, PRIOR_WEIGHTS, device)?;
    model.encoder_points = input_points_of(VAE_TRAIN)?;
    Ok(model)
}
