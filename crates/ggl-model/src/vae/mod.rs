//! The VAE: the rebalanced VecSet of the paper, or a latent grid with a local decoder.

mod config;
mod decoder;
mod dispatch;
mod freeze;
mod grid;
mod model;
mod oracle;
mod queries;
mod query_pass;
mod sparse_conv;
mod weighted_gather;
mod widen;

pub use config::{GridConfig, Interpolation, VaeArchitecture, VaeConfig};
pub use decoder::VecSetTokens;
pub use dispatch::{DecoderTokens, Vae};
pub use grid::{FeatureGrid, GridVae};
pub use model::{Posterior, VecSetVae};
pub use oracle::LatentOracle;
pub use queries::fps_queries;
pub use query_pass::VecSetQueryPass;
pub use widen::check_widening;

/// Helpers for tests and benches.
pub mod testing {
    use burn::module::Param;
    use burn::tensor::{Tensor, TensorData};

    use burn::nn::Linear;

    use super::{Vae, VaeConfig};

    /// The VecSet at test size: `tokens` tokens of 4 channels, width 32 in 2 heads, one
    /// encoder and one decoder block, 4 frequencies.
    pub fn tiny_vecset(tokens: usize) -> VaeConfig {
        VaeConfig {
            tokens,
            channels: 4,
            width: 32,
            heads: 2,
            encoder_blocks: 1,
            decoder_blocks: 1,
            frequencies: 4,
            ff_mult: 2,
            ..Default::default()
        }
    }

    fn sdf_head(vae: &mut Vae) -> &mut Linear {
        match vae {
            Vae::VecSet(v) => &mut v.to_sdf,
            Vae::Grid(v) => &mut v.to_sdf,
        }
    }

    /// `[d, o]` weights `sin((i + seed) * step) * scale`, deterministic and non-zero.
    fn deterministic(w: &Param<Tensor<2>>, seed: u64, step: f32, scale: f32) -> Param<Tensor<2>> {
        let w = w.val();
        let [d, o] = w.dims();
        let vals: Vec<f32> = (0..d * o)
            .map(|i| (((i as u64 + seed) as f32) * step).sin() * scale)
            .collect();
        Param::from_tensor(Tensor::<2>::from_data(
            TensorData::new(vals, [d, o]),
            &w.device(),
        ))
    }

    /// Give the SDF head (zero-initialised in the VecSet) deterministic non-zero weights, so
    /// that gradient checks do not compare zeros.
    pub fn randomise_sdf_head(mut vae: Vae, seed: u64) -> Vae {
        let head = sdf_head(&mut vae);
        head.weight = deterministic(&head.weight, seed, 1.618, 0.3);
        vae
    }

    /// Multiply the weights of the grid decoder's convolutions by `factor` (none for the
    /// VecSet): freshly initialised, they shrink the latent's features at each layer, and a
    /// gradient check in the latent then compares numbers too small to resolve.
    pub fn amplify_grid_decoder(mut vae: Vae, factor: f32) -> Vae {
        if let Vae::Grid(g) = &mut vae {
            // Through plain data, so the result is a fresh parameter on an autodiff device too.
            let scale = |w: &mut Param<Tensor<5>>| {
                let device = w.val().device();
                let data = w.val().mul_scalar(factor).into_data();
                *w = Param::from_tensor(Tensor::from_data(data, &device));
            };
            scale(&mut g.from_latent.weight);
            scale(&mut g.upsample.weight);
            scale(&mut g.feature_conv.weight);
            if let Some(c) = &mut g.fine_upsample {
                scale(&mut c.weight);
            }
            if let Some(c) = &mut g.fine_conv {
                scale(&mut c.weight);
            }
        }
        vae
    }

    /// Give the finer grid's projection (zero-initialised) deterministic non-zero weights, so
    /// that gradient checks reach the finer grid (none without one).
    pub fn randomise_fine_projection(mut vae: Vae, seed: u64) -> Vae {
        if let Vae::Grid(g) = &mut vae
            && let Some(proj) = &mut g.fine_proj
        {
            proj.weight = deterministic(&proj.weight, seed, 2.5, 0.5);
        }
        vae
    }

    /// Give the encoder's in-cell embedding (zero-initialised) deterministic non-zero
    /// weights, so that tests see it (none without one).
    pub fn randomise_local_embed(mut vae: Vae, seed: u64) -> Vae {
        if let Vae::Grid(g) = &mut vae
            && let Some(local) = g.local_embed.take()
        {
            let mut linear = local.linear().clone();
            linear.weight = deterministic(&linear.weight, seed, 0.77, 0.5);
            g.local_embed = Some(local.with_linear(linear));
        }
        vae
    }

    /// Add `delta` to the SDF head's bias (moves the zero level set of an untrained model).
    pub fn shift_sdf_bias(mut vae: Vae, delta: f32) -> Vae {
        let head = sdf_head(&mut vae);
        if let Some(b) = &head.bias {
            let shifted = b.val().add_scalar(delta);
            head.bias = Some(Param::from_tensor(shifted));
        }
        vae
    }

    /// Turn off the posterior noise of an (untrained) encoder: samples equal the mean.
    pub fn deterministic_encoder(mut vae: Vae) -> Vae {
        match &mut vae {
            Vae::VecSet(v) => {
                let l = &mut v.to_log_var;
                l.weight = Param::from_tensor(l.weight.val().zeros_like());
                if let Some(b) = &l.bias {
                    l.bias = Some(Param::from_tensor(b.val().zeros_like().sub_scalar(30.0)));
                }
            }
            Vae::Grid(v) => {
                let c = &mut v.to_log_var;
                c.weight = Param::from_tensor(c.weight.val().zeros_like());
                if let Some(b) = &c.bias {
                    c.bias = Some(Param::from_tensor(b.val().zeros_like().sub_scalar(30.0)));
                }
            }
        }
        vae
    }

    /// The median of the decoded field of `z` over a grid of the box (to centre a fixture's
    /// field with [`shift_sdf_bias`]).
    pub fn field_median(vae: &Vae, z: Tensor<3>) -> f32 {
        let n = 1000;
        let grid: Vec<f32> = (0..n)
            .flat_map(|i| {
                [
                    (i % 10) as f32 / 5.0 - 0.9,
                    ((i / 10) % 10) as f32 / 5.0 - 0.9,
                    (i / 100) as f32 / 5.0 - 0.9,
                ]
            })
            .collect();
        let x = Tensor::<3>::from_data(TensorData::new(grid, [1, n, 3]), &z.device());
        let mut f = vae
            .sdf(&vae.decode_tokens(z), x)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap_or_default();
        f.sort_by(|a, b| a.total_cmp(b));
        f.get(n / 2).copied().unwrap_or(0.0)
    }
}
