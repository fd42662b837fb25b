use serde::{Deserialize, Serialize};

/// The architecture of the latent denoiser (an adaLN transformer over the latent tokens).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DenoiserConfig {
    /// Latent tokens M; must match the VAE. Default 128.
    pub tokens: usize,
    /// Channels per token C; must match the VAE. Default 16.
    pub channels: usize,
    /// Transformer width (reference 512). Default 128.
    pub width: usize,
    /// Attention heads (reference 8). Default 4.
    pub heads: usize,
    /// Transformer blocks D (reference 12). Default 4.
    pub blocks: usize,
    /// Hidden width of the GEGLU feed-forward layers, in multiples of the width. Default 4.
    pub ff_mult: usize,
    /// Dropout in the feed-forward layers while training (reference 0.1). Default 0.1.
    pub dropout: f64,
    /// Channels of the sinusoidal noise embedding (reference 256). Default 256.
    pub noise_embedding: usize,
    /// Factor on `c_noise = ln(sigma) / 4` before the sinusoids. Default 1: `c_noise` itself,
    /// as EDM and VecSet embed it, so that the embedding varies smoothly over the trained
    /// range of sigma. A config file that does not name it gets 1000, the factor of models made
    /// before the field existed (with it most channels wrap around many times over that range).
    #[serde(default = "legacy_noise_scale")]
    pub noise_scale: f32,
    /// Number of shape classes for class conditioning; 0 turns it off. Default 0.
    pub classes: usize,
    /// A learned embedding per token position, added to the tokens: needed where tokens have
    /// fixed places (the grid VAE's cells), not for the VecSet's token set. Default false.
    pub positions: bool,
    /// For a latent of `n^3` tokens on a grid (the grid VAE's cells, token `(i * n + j) * n + k`
    /// at cell `(i, j, k)`): the transformer's tokens are blocks of `patch^3` neighbouring cells,
    /// each read in and written out by one linear layer over their `patch^3 * channels` values,
    /// as a vision transformer reads image patches. Attention then costs `patch^6` times less,
    /// which is what makes a prior over the 512 cells of an 8-cell grid trainable on a CPU.
    /// `n` must be a multiple of `patch`. Default 1 (one transformer token per latent token).
    pub patch: usize,
    /// Latents are divided by this before the prior sees them, so that they have about unit
    /// variance (sigma_data = 1); measured on the training latents. Default 1.
    pub latent_scale: f32,
}

impl Default for DenoiserConfig {
    fn default() -> Self {
        DenoiserConfig {
            tokens: 128,
            channels: 16,
            width: 128,
            heads: 4,
            blocks: 4,
            ff_mult: 4,
            dropout: 0.1,
            noise_embedding: 256,
            noise_scale: 1.0,
            classes: 0,
            positions: false,
            patch: 1,
            latent_scale: 1.0,
        }
    }
}

fn legacy_noise_scale() -> f32 {
    1000.0
}

impl DenoiserConfig {
    /// Check the sizes fit together.
    pub fn validate(&self) -> crate::Result<()> {
        let bad = |m: String| Err(crate::ModelError::InvalidSetting(m));
        crate::error::require_positive(
            "denoiser sizes",
            &[
                self.tokens,
                self.channels,
                self.width,
                self.heads,
                self.blocks,
            ],
        )?;
        if !self.width.is_multiple_of(self.heads) || !self.noise_embedding.is_multiple_of(2) {
            return bad("width must be a multiple of heads and the noise embedding even".into());
        }
        if self.patch == 0 {
            return bad("patch must be at least 1".into());
        }
        if self.patch > 1 {
            let n = grid_side(self.tokens);
            if n.is_none_or(|n| !n.is_multiple_of(self.patch)) {
                return bad(format!(
                    "patch {} needs a latent of n^3 tokens with n a multiple of {}, got {} tokens",
                    self.patch, self.patch, self.tokens
                ));
            }
        }
        if !(self.latent_scale > 0.0 && self.latent_scale.is_finite()) {
            return bad(format!(
                "latent_scale must be positive, got {}",
                self.latent_scale
            ));
        }
        Ok(())
    }

    /// The transformer's token count: `tokens / patch^3`.
    pub fn patched_tokens(&self) -> usize {
        self.tokens / self.patch.pow(3)
    }

    /// Values per transformer token: `channels * patch^3`.
    pub fn patched_channels(&self) -> usize {
        self.channels * self.patch.pow(3)
    }
}

/// `n` with `n^3 = tokens`, if there is one.
pub(crate) fn grid_side(tokens: usize) -> Option<usize> {
    let n = (tokens as f64).cbrt().round() as usize;
    (n * n * n == tokens).then_some(n)
}
