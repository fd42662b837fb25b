//! The VecSet decoder: a token part that depends on the latent only (computed once per latent) and
//! a query part evaluated for any number of point batches, with the exact spatial gradient.

use burn::tensor::Tensor;

use crate::attention::KeysValues;
use crate::vae::VecSetVae;

/// The VecSet decoder's latent-only part: keys and values of the final cross-attention.
#[derive(Clone, Debug)]
pub struct VecSetTokens {
    kv: KeysValues,
}

const LN_EPS: f32 = 1e-5;

impl VecSetVae {
    /// Run the token part of the decoder on latents.
    ///
    /// # Shapes
    /// - `z`: `[B, M, C]`
    pub fn decode_tokens(&self, z: Tensor<3>) -> VecSetTokens {
        let mut x = self.from_latent.forward(z);
        for block in &self.decoder_blocks {
            x = block.forward(x);
        }
        VecSetTokens {
            kv: self.query_attn.keys_values(self.context_norm.forward(x)),
        }
    }

    /// Signed distance at query points (raw, untruncated).
    ///
    /// # Shapes
    /// - `x`: `[B, N, 3]`, output: `[B, N]`
    pub fn sdf(&self, tokens: &VecSetTokens, x: Tensor<3>) -> Tensor<2> {
        let q = self.embed.forward(x);
        let h = self.query_attn.attend(q, &tokens.kv);
        self.to_sdf.forward(self.out_norm.forward(h)).squeeze_dim(2)
    }

    /// Signed distance and its exact gradient in `x`, by forward-mode tangents through the
    /// query path; both stay differentiable in the latent (for the eikonal term).
    ///
    /// # Shapes
    /// - `x`: `[B, N, 3]`, output: `([B, N], [B, N, 3])`
    pub fn sdf_with_gradient(&self, tokens: &VecSetTokens, x: Tensor<3>) -> (Tensor<2>, Tensor<3>) {
        let [b, n, _] = x.dims();
        let (q, dq) = self.embed.forward_with_tangents(x);
        let (h, dh) = self.query_attn.attend_with_tangents(q, dq, &tokens.kv);
        // LayerNorm and its tangent: n = (h - mean) / std; dn = (dh - mean dh - n mean(n dh)) / std.
        let mean = h.clone().mean_dim(2);
        let centred = h - mean;
        let std = (centred
            .clone()
            .powi_scalar(2)
            .mean_dim(2)
            .add_scalar(LN_EPS))
        .sqrt();
        let normed = centred / std.clone();
        let w = normed.dims()[2];
        // The three tangent axes broadcast against the primal's statistics.
        let dh = dh.reshape([b, 3, n, w]);
        let normed4 = normed.clone().unsqueeze_dim::<4>(1); // [B, 1, N, W]
        let dc = dh.clone() - dh.mean_dim(3);
        let dnormed = ((dc.clone() - normed4.clone() * (normed4 * dc).mean_dim(3))
            / std.unsqueeze_dim::<4>(1))
        .reshape([b, 3 * n, w]);
        let gamma = self
            .out_norm
            .gamma
            .val()
            .unsqueeze_dim::<2>(0)
            .unsqueeze_dim::<3>(0);
        let mut y = normed * gamma.clone();
        if let Some(beta) = &self.out_norm.beta {
            y = y + beta.val().unsqueeze_dim::<2>(0).unsqueeze_dim::<3>(0);
        }
        let dy = dnormed * gamma;
        let f = self.to_sdf.forward(y).squeeze_dim(2); // [B, N]
        let w = self
            .to_sdf
            .weight
            .val()
            .unsqueeze_dim::<3>(0)
            .repeat_dim(0, b); // [B, W, 1]
        let df = dy.matmul(w).reshape([b, 3, n]).swap_dims(1, 2); // [B, N, 3]
        (f, df)
    }
}
