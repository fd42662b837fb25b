use serde::{Deserialize, Serialize};

/// The architecture of the rebalanced VecSet VAE. The paper's reference sizes are in the
/// field docs; the defaults are a small model that trains on a 2-core CPU.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VaeConfig {
    /// Latent tokens M (reference 512). Default 128.
    pub tokens: usize,
    /// Channels per latent token C (reference 8). Default 16.
    pub channels: usize,
    /// Transformer width (reference 512). Default 128.
    pub width: usize,
    /// Attention heads (reference 8 of 64). Default 4.
    pub heads: usize,
    /// Self-attention blocks of the encoder, before the bottleneck (reference 16). Default 4.
    pub encoder_blocks: usize,
    /// Self-attention blocks of the decoder, after the bottleneck (reference 8). Default 2.
    pub decoder_blocks: usize,
    /// Fourier frequencies per axis of the point embedding (reference 8). Default 8.
    pub frequencies: usize,
    /// Hidden width of the GEGLU feed-forward layers, in multiples of the width. Default 4.
    pub ff_mult: usize,
}

impl Default for VaeConfig {
    fn default() -> Self {
        VaeConfig {
            tokens: 128,
            channels: 16,
            width: 128,
            heads: 4,
            encoder_blocks: 4,
            decoder_blocks: 2,
            frequencies: 8,
            ff_mult: 4,
        }
    }
}

impl VaeConfig {
    /// The paper's reference architecture (METHOD.md).
    pub fn reference() -> Self {
        VaeConfig {
            tokens: 512,
            channels: 8,
            width: 512,
            heads: 8,
            encoder_blocks: 16,
            decoder_blocks: 8,
            frequencies: 8,
            ff_mult: 4,
        }
    }

    /// Check the sizes fit together.
    pub fn validate(&self) -> crate::Result<()> {
        let bad = |m: String| Err(crate::ModelError::Invalid(m));
        if self.tokens == 0
            || self.channels == 0
            || self.width == 0
            || self.heads == 0
            || self.frequencies == 0
            || self.ff_mult == 0
        {
            return bad("VAE sizes must all be positive".into());
        }
        if !self.width.is_multiple_of(self.heads) {
            return bad(format!(
                "width {} is not a multiple of heads {}",
                self.width, self.heads
            ));
        }
        if self.frequencies > 16 {
            return bad(format!("frequencies {} is above 16", self.frequencies));
        }
        Ok(())
    }

    /// Elements of one latent (`tokens * channels`).
    pub fn latent_len(&self) -> usize {
        self.tokens * self.channels
    }
}
