use burn::module::Module;
use burn::nn::Initializer;
use burn::nn::{LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::tensor::{Device, Tensor};

use crate::attention::Attention;
use crate::block::{CrossAttentionBlock, SelfAttentionBlock};
use crate::embed::PointEmbed;
use crate::vae::VaeConfig;

/// The rebalanced VecSet VAE: point clouds to latent token sets, latents to signed distance.
#[derive(Module, Debug)]
pub struct VecSetVae {
    pub(crate) embed: PointEmbed,
    pub(crate) encoder_cross: CrossAttentionBlock,
    pub(crate) encoder_blocks: Vec<SelfAttentionBlock>,
    pub(crate) to_mean: Linear,
    pub(crate) to_log_var: Linear,
    pub(crate) from_latent: Linear,
    pub(crate) decoder_blocks: Vec<SelfAttentionBlock>,
    pub(crate) context_norm: LayerNorm,
    pub(crate) query_attn: Attention,
    pub(crate) out_norm: LayerNorm,
    pub(crate) to_sdf: Linear,
}

/// The posterior of an encoding: per-token mean and log-variance.
#[derive(Clone, Debug)]
pub struct Posterior {
    /// `[B, M, C]`
    pub mean: Tensor<3>,
    /// `[B, M, C]`, clamped to `[-30, 20]`.
    pub log_var: Tensor<3>,
}

impl Posterior {
    /// A sample `mean + exp(log_var / 2) * noise` for given standard normal `noise` `[B, M, C]`.
    pub fn sample(&self, noise: Tensor<3>) -> Tensor<3> {
        self.mean.clone() + self.log_var.clone().mul_scalar(0.5).exp() * noise
    }

    /// `0.5 * mean(mu^2 + s^2 - 1 - log s^2)` over all elements.
    pub fn kl(&self) -> Tensor<1> {
        let v = self.log_var.clone();
        (self.mean.clone().powi_scalar(2) + v.clone().exp() - v)
            .sub_scalar(1.0)
            .mean()
            .mul_scalar(0.5)
    }
}

impl VecSetVae {
    /// A freshly initialised VAE (the SDF head starts at zero).
    pub fn new(config: &VaeConfig, device: &Device) -> Self {
        let (w, h, ff) = (config.width, config.heads, config.ff_mult);
        VecSetVae {
            embed: PointEmbed::new(config.frequencies, w, device),
            encoder_cross: CrossAttentionBlock::new(w, h, ff, device),
            encoder_blocks: (0..config.encoder_blocks)
                .map(|_| SelfAttentionBlock::new(w, h, ff, device))
                .collect(),
            to_mean: LinearConfig::new(w, config.channels).init(device),
            to_log_var: LinearConfig::new(w, config.channels).init(device),
            from_latent: LinearConfig::new(config.channels, w).init(device),
            decoder_blocks: (0..config.decoder_blocks)
                .map(|_| SelfAttentionBlock::new(w, h, ff, device))
                .collect(),
            context_norm: LayerNormConfig::new(w).init(device),
            query_attn: Attention::new(w, h, device),
            out_norm: LayerNormConfig::new(w).init(device),
            to_sdf: LinearConfig::new(w, 1)
                .with_initializer(Initializer::Zeros)
                .init(device),
        }
    }

    /// Encode point clouds, with query tokens at the given (farthest-point sampled) points.
    ///
    /// # Shapes
    /// - `points`: `[B, N, 3]`, `queries`: `[B, M, 3]`, output: `[B, M, C]` twice
    pub fn encode(&self, points: Tensor<3>, queries: Tensor<3>) -> Posterior {
        let context = self.embed.forward(points);
        let mut x = self
            .encoder_cross
            .forward(self.embed.forward(queries), context);
        for block in &self.encoder_blocks {
            x = block.forward(x);
        }
        Posterior {
            mean: self.to_mean.forward(x.clone()),
            log_var: self.to_log_var.forward(x).clamp(-30.0, 20.0),
        }
    }
}
