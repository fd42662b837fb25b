//! The rebalanced VecSet VAE.

mod config;
mod decoder;
mod model;
mod oracle;

pub use config::VaeConfig;
pub use decoder::DecoderTokens;
pub use model::{Posterior, Vae};
pub use oracle::LatentSdf;

/// Helpers for tests and benches.
pub mod testing {
    use burn::module::Param;
    use burn::tensor::{Tensor, TensorData};

    use super::Vae;

    /// Give the (zero-initialised) SDF head deterministic non-zero weights, so that gradient
    /// checks do not compare zeros.
    pub fn randomise_sdf_head(mut vae: Vae, seed: u64) -> Vae {
        let w = vae.to_sdf.weight.val();
        let [d, o] = w.dims();
        let vals: Vec<f32> = (0..d * o)
            .map(|i| (((i as u64 + seed) as f32) * 1.618).sin() * 0.3)
            .collect();
        vae.to_sdf.weight = Param::from_tensor(Tensor::<2>::from_data(
            TensorData::new(vals, [d, o]),
            &w.device(),
        ));
        vae
    }
}
