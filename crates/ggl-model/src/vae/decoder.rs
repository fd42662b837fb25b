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

impl VecSetTokens {
    /// The keys and values `[B, H, M, d]`.
    pub(crate) fn keys_values(&self) -> &KeysValues {
        &self.kv
    }
}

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

    /// Signed distance and its exact gradient in `x`; both stay differentiable in the latent
    /// and the weights (for the eikonal term). The gradient is taken in reverse mode through
    /// the query path, written out as tensor operations (`to_sdf`, the layer norm, the
    /// attention's query side, the Fourier embedding, each transposed), so that one pass gives
    /// all three axes: a third of the attention work of carrying three tangents forward
    /// ([`Self::sdf_with_gradient_forward_mode`], the same values up to rounding).
    ///
    /// # Shapes
    /// - `x`: `[B, N, 3]`, output: `([B, N], [B, N, 3])`
    pub fn sdf_with_gradient(&self, tokens: &VecSetTokens, x: Tensor<3>) -> (Tensor<2>, Tensor<3>) {
        let (e, features) = self.embed.forward_keeping_features(x);
        let (h, weights) = self.query_attn.attend_keeping_weights(e, &tokens.kv);
        let w = h.dims()[2];
        let (normed, std) = normalise(h);
        let gamma = self.out_norm.gamma.val().reshape([1, 1, w]);
        let f = self
            .to_sdf
            .forward(self.scale_shift(normed.clone()))
            .squeeze_dim(2); // [B, N]
        // Backwards from f: df/dn = to_sdf's weight times gamma, the same for every point;
        // through the norm, dh = (c - mean c - n mean(n c)) / std.
        let c = self.to_sdf.weight.val().reshape([1, 1, w]) * gamma;
        let nc = (normed.clone() * c.clone()).mean_dim(2);
        let dh = (c.clone() - c.mean_dim(2) - normed * nc) / std;
        let de = self.query_attn.input_gradient(weights, &tokens.kv, dh);
        (f, self.embed.input_gradient(&features, de))
    }

    /// [`Self::sdf_with_gradient`] by forward-mode tangents (three per query) through the
    /// query path: the reference the reverse-mode gradient is tested against, slower.
    ///
    /// # Shapes
    /// - `x`: `[B, N, 3]`, output: `([B, N], [B, N, 3])`
    pub fn sdf_with_gradient_forward_mode(
        &self,
        tokens: &VecSetTokens,
        x: Tensor<3>,
    ) -> (Tensor<2>, Tensor<3>) {
        let [b, n, _] = x.dims();
        let (q, dq) = self.embed.forward_with_tangents(x);
        let (h, dh) = self.query_attn.attend_with_tangents(q, dq, &tokens.kv);
        // LayerNorm and its tangent: n = (h - mean) / std; dn = (dh - mean dh - n mean(n dh)) / std.
        let (normed, std) = normalise(h);
        let w = normed.dims()[2];
        // The three tangent axes broadcast against the primal's statistics.
        let dh = dh.reshape([b, 3, n, w]);
        let normed4 = normed.clone().unsqueeze_dim::<4>(1); // [B, 1, N, W]
        let dc = dh.clone() - dh.mean_dim(3);
        let dnormed = ((dc.clone() - normed4.clone() * (normed4 * dc).mean_dim(3))
            / std.unsqueeze_dim::<4>(1))
        .reshape([b, 3 * n, w]);
        let gamma = self.out_norm.gamma.val().reshape([1, 1, w]);
        let y = self.scale_shift(normed);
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

    /// The output norm's scale and shift of normalised features `[B, N, W]`.
    fn scale_shift(&self, normed: Tensor<3>) -> Tensor<3> {
        let w = normed.dims()[2];
        let y = normed * self.out_norm.gamma.val().reshape([1, 1, w]);
        match &self.out_norm.beta {
            Some(beta) => y + beta.val().reshape([1, 1, w]),
            None => y,
        }
    }
}

/// LayerNorm's normalisation over the last axis, as `out_norm` computes it:
/// `(h - mean) / std`, and `std` `[B, N, 1]`.
fn normalise(h: Tensor<3>) -> (Tensor<3>, Tensor<3>) {
    let mean = h.clone().mean_dim(2);
    let centred = h - mean;
    let std = (centred
        .clone()
        .powi_scalar(2)
        .mean_dim(2)
        .add_scalar(LN_EPS))
    .sqrt();
    (centred / std.clone(), std)
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, Tensor, TensorData};

    use crate::vae::Vae;
    use crate::vae::testing::{randomise_sdf_head, tiny_vecset};

    fn v(t: Tensor<1>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    /// The reverse-mode spatial gradient against the forward-mode one: the same field and
    /// gradient, and the same gradients of an eikonal term in the latent and in the weights
    /// that the reverse pass reads (the SDF head, the norm's scale, the query embedding).
    #[test]
    fn reverse_mode_gradient_matches_forward_mode() {
        let device = Device::flex().autodiff();
        let Vae::VecSet(vae) = randomise_sdf_head(Vae::new(&tiny_vecset(8), &device), 7) else {
            panic!("the default architecture is the VecSet");
        };
        let z: Vec<f32> = (0..32).map(|i| (i as f32 * 0.37).sin()).collect();
        let x: Vec<f32> = (0..60).map(|i| (i as f32 * 0.71).cos() * 0.8).collect();
        let run = |reverse: bool| {
            let z = Tensor::<3>::from_data(TensorData::new(z.clone(), [1, 8, 4]), &device)
                .require_grad();
            let x = Tensor::<3>::from_data(TensorData::new(x.clone(), [1, 20, 3]), &device);
            let tokens = vae.decode_tokens(z.clone());
            let (f, g) = if reverse {
                vae.sdf_with_gradient(&tokens, x)
            } else {
                vae.sdf_with_gradient_forward_mode(&tokens, x)
            };
            let eik = (g.clone().powi_scalar(2).sum_dim(2).sqrt().sub_scalar(1.0))
                .powi_scalar(2)
                .mean();
            let grads = eik.backward();
            let flat = |t: Tensor<2>| v(t.flatten(0, 1));
            vec![
                v(f.flatten(0, 1)),
                v(g.flatten(0, 2)),
                v(z.grad(&grads).unwrap().flatten(0, 2)),
                flat(vae.to_sdf.weight.val().grad(&grads).unwrap()),
                v(vae.out_norm.gamma.val().grad(&grads).unwrap()),
                flat(vae.embed.linear().weight.val().grad(&grads).unwrap()),
            ]
        };
        let (rev, fwd) = (run(true), run(false));
        let names = [
            "f",
            "df/dx",
            "d eik/dz",
            "d eik/d to_sdf",
            "d eik/d gamma",
            "d eik/d embed",
        ];
        for ((r, f), name) in rev.iter().zip(&fwd).zip(names) {
            let scale = f.iter().fold(0f32, |m, a| m.max(a.abs()));
            let worst = r.iter().zip(f).fold(0f32, |m, (a, b)| m.max((a - b).abs()));
            assert!(scale > 1e-4, "{name} is trivially small ({scale})");
            assert!(
                worst <= 1e-4 * scale,
                "{name}: {worst} apart at scale {scale}"
            );
        }
    }
}
