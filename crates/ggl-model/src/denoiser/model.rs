use burn::module::{Module, Param};
use burn::nn::{
    Embedding, EmbeddingConfig, Initializer, LayerNorm, LayerNormConfig, Linear, LinearConfig,
};
use burn::tensor::activation::silu;
use burn::tensor::{Device, Int, Tensor, TensorData};

use crate::attention::Attention;
use crate::denoiser::DenoiserConfig;
use crate::denoiser::patches::{from_patches, to_patches};
use crate::feed_forward::GegluFeedForward;

/// `LayerNorm(x, no affine) * (1 + scale) + shift`, with `[scale, shift]` from the noise embedding.
#[derive(Module, Debug)]
struct AdaLayerNorm {
    norm: LayerNorm,
    modulation: Linear,
}

impl AdaLayerNorm {
    fn new(width: usize, device: &Device) -> Self {
        let mut norm = LayerNormConfig::new(width).with_bias(false).init(device);
        // No affine part: a constant gamma of one that is not trained.
        norm.gamma = norm.gamma.set_require_grad(false);
        AdaLayerNorm {
            norm,
            modulation: LinearConfig::new(width, 2 * width)
                .with_initializer(Initializer::Zeros)
                .init(device),
        }
    }

    /// `x`: `[B, M, W]`, `t`: `[B, W]`.
    fn forward(&self, x: Tensor<3>, t: Tensor<2>) -> Tensor<3> {
        let m = self.modulation.forward(t).unsqueeze_dim::<3>(1); // [B, 1, 2W]
        let [scale, shift]: [Tensor<3>; 2] = m.chunk(2, 2).try_into().expect("two halves");
        self.norm.forward(x) * scale.add_scalar(1.0) + shift
    }
}

#[derive(Module, Debug)]
struct DenoiserBlock {
    norm1: AdaLayerNorm,
    attn: Attention,
    norm2: AdaLayerNorm,
    ff: GegluFeedForward,
}

impl DenoiserBlock {
    fn forward(&self, x: Tensor<3>, t: Tensor<2>) -> Tensor<3> {
        let h = self.norm1.forward(x.clone(), t.clone());
        let x = x + self.attn.forward(h.clone(), h);
        x.clone() + self.ff.forward(self.norm2.forward(x, t))
    }
}

/// The latent diffusion prior's network with its sigma_data = 1 noise-prediction
/// preconditioning: `eps_hat(z, s) = s / (1 + s^2) z + 1 / sqrt(1 + s^2) F(z / sqrt(1 + s^2), ln(s) / 4)`.
#[derive(Module, Debug)]
pub struct Denoiser {
    input: Linear,
    noise_mlp1: Linear,
    noise_mlp2: Linear,
    class_embedding: Option<Embedding>,
    /// `[M, W]`, one row per token position.
    positions: Option<Param<Tensor<2>>>,
    blocks: Vec<DenoiserBlock>,
    out_norm: LayerNorm,
    output: Linear,
    noise_channels: usize,
    noise_scale: f32,
    /// Cells per side of the latent grid, and of one transformer token (1: no patches; see
    /// [`DenoiserConfig::patch`]).
    grid: usize,
    patch: usize,
}

impl Denoiser {
    /// A freshly initialised denoiser (output layer at zero).
    pub fn new(config: &DenoiserConfig, device: &Device) -> Self {
        let w = config.width;
        Denoiser {
            input: LinearConfig::new(config.patched_channels(), w).init(device),
            noise_mlp1: LinearConfig::new(config.noise_embedding, w).init(device),
            noise_mlp2: LinearConfig::new(w, w).init(device),
            class_embedding: (config.classes > 0)
                .then(|| EmbeddingConfig::new(config.classes, w).init(device)),
            positions: config.positions.then(|| {
                Initializer::Normal {
                    mean: 0.0,
                    std: 0.02,
                }
                .init([config.patched_tokens(), w], device)
            }),
            blocks: (0..config.blocks)
                .map(|_| DenoiserBlock {
                    norm1: AdaLayerNorm::new(w, device),
                    attn: Attention::new(w, config.heads, device),
                    norm2: AdaLayerNorm::new(w, device),
                    ff: GegluFeedForward::new(w, config.ff_mult, config.dropout, device),
                })
                .collect(),
            out_norm: LayerNormConfig::new(w).init(device),
            output: LinearConfig::new(w, config.patched_channels())
                .with_initializer(Initializer::Zeros)
                .init(device),
            noise_channels: config.noise_embedding,
            noise_scale: config.noise_scale,
            grid: if config.patch > 1 {
                crate::denoiser::config::grid_side(config.tokens).unwrap_or(1)
            } else {
                1
            },
            patch: config.patch,
        }
    }

    /// Sinusoidal embedding of `c_noise = ln(sigma) / 4` `[B]` into `[B, noise_channels]`
    /// (times the config's `noise_scale` first).
    pub fn noise_features(&self, c_noise: Tensor<1>) -> Tensor<2> {
        let half = self.noise_channels / 2;
        let device = c_noise.device();
        let freqs: Vec<f32> = (0..half)
            .map(|i| (-(10_000f32).ln() * i as f32 / half as f32).exp())
            .collect();
        let f = Tensor::<2>::from_data(TensorData::new(freqs, [1, half]), &device);
        let arg = c_noise.unsqueeze_dim::<2>(1).mul_scalar(self.noise_scale) * f;
        Tensor::cat(vec![arg.clone().cos(), arg.sin()], 1)
    }

    /// The raw network `F(x, c_noise)`.
    ///
    /// # Shapes
    /// - `x`: `[B, M, C]`, `c_noise`: `[B]`, `class`: `[B]`, output: `[B, M, C]`
    pub fn network(
        &self,
        x: Tensor<3>,
        c_noise: Tensor<1>,
        class: Option<Tensor<1, Int>>,
    ) -> Tensor<3> {
        let mut t = silu(
            self.noise_mlp2
                .forward(silu(self.noise_mlp1.forward(self.noise_features(c_noise)))),
        );
        if let (Some(emb), Some(c)) = (&self.class_embedding, class) {
            t = t + emb.forward(c.unsqueeze_dim::<2>(1)).squeeze_dim(1);
        }
        let mut h = self.input.forward(to_patches(x, self.grid, self.patch));
        if let Some(p) = &self.positions {
            h = h + p.val().unsqueeze_dim::<3>(0);
        }
        for block in &self.blocks {
            h = block.forward(h, t.clone());
        }
        from_patches(
            self.output.forward(self.out_norm.forward(h)),
            self.grid,
            self.patch,
        )
    }

    /// The preconditioned noise prediction at noise levels `sigma` `[B]`.
    ///
    /// # Shapes
    /// - `z`: `[B, M, C]` (in the prior's normalised latent space), output: `[B, M, C]`
    pub fn eps_hat(
        &self,
        z: Tensor<3>,
        sigma: Tensor<1>,
        class: Option<Tensor<1, Int>>,
    ) -> Tensor<3> {
        let s2 = sigma.clone().powi_scalar(2).add_scalar(1.0); // 1 + s^2
        let c_in = s2.clone().sqrt().recip();
        let c_skip = sigma.clone() / s2;
        let c_noise = sigma.log().div_scalar(4.0);
        let col = |t: Tensor<1>| t.unsqueeze_dim::<2>(1).unsqueeze_dim::<3>(2);
        col(c_skip) * z.clone() + col(c_in.clone()) * self.network(z * col(c_in), c_noise, class)
    }
}

impl crate::run::Weights for Denoiser {}
