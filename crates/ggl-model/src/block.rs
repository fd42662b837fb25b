//! Pre-LayerNorm transformer blocks.

use burn::module::Module;
use burn::nn::{LayerNorm, LayerNormConfig};
use burn::tensor::{Device, Tensor};

use crate::attention::Attention;
use crate::feed_forward::GegluFeedForward;

/// `x + SelfAttn(LN x)`, then `x + FF(LN x)`.
#[derive(Module, Debug)]
pub struct SelfAttentionBlock {
    norm1: LayerNorm,
    attn: Attention,
    norm2: LayerNorm,
    ff: GegluFeedForward,
}

impl SelfAttentionBlock {
    /// A block of `width` channels.
    pub fn new(width: usize, heads: usize, ff_mult: usize, device: &Device) -> Self {
        SelfAttentionBlock {
            norm1: LayerNormConfig::new(width).init(device),
            attn: Attention::new(width, heads, device),
            norm2: LayerNormConfig::new(width).init(device),
            ff: GegluFeedForward::new(width, ff_mult, 0.0, device),
        }
    }

    /// # Shapes
    /// - `x`: `[B, M, W]`, output: `[B, M, W]`
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        let h = self.norm1.forward(x.clone());
        let x = x + self.attn.forward(h.clone(), h);
        x.clone() + self.ff.forward(self.norm2.forward(x))
    }
}

/// `q + CrossAttn(LN q, context)`, then `q + FF(LN q)` (the context is not normalised).
#[derive(Module, Debug)]
pub struct CrossAttentionBlock {
    norm_q: LayerNorm,
    attn: Attention,
    norm2: LayerNorm,
    ff: GegluFeedForward,
}

impl CrossAttentionBlock {
    /// A block of `width` channels.
    pub fn new(width: usize, heads: usize, ff_mult: usize, device: &Device) -> Self {
        CrossAttentionBlock {
            norm_q: LayerNormConfig::new(width).init(device),
            attn: Attention::new(width, heads, device),
            norm2: LayerNormConfig::new(width).init(device),
            ff: GegluFeedForward::new(width, ff_mult, 0.0, device),
        }
    }

    /// # Shapes
    /// - `q`: `[B, M, W]`, `context`: `[B, N, W]`, output: `[B, M, W]`
    pub fn forward(&self, q: Tensor<3>, context: Tensor<3>) -> Tensor<3> {
        let q = q.clone() + self.attn.forward(self.norm_q.forward(q), context);
        q.clone() + self.ff.forward(self.norm2.forward(q))
    }
}
