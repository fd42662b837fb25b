//! Decoder-only training: the encoder's parameters taken out of the gradient.
//!
//! A prior is trained on the latents `E(P)` of the training shapes. Fine-tuning the decoder
//! alone (for instance to read the feature grid with another
//! [`crate::vae::Interpolation`]) leaves every latent as it was, so that prior stays the
//! prior of the fine-tuned VAE.

use burn::module::Module;

use crate::vae::{GridVae, Vae, VecSetVae};

impl GridVae {
    fn with_encoder_frozen(self) -> Self {
        GridVae {
            point_embed: self.point_embed.no_grad(),
            local_embed: self.local_embed.map(|m| m.no_grad()),
            point_mlp: self.point_mlp.map(|m| m.no_grad()),
            encoder_convs: self.encoder_convs.map(|m| m.no_grad()),
            to_mean: self.to_mean.no_grad(),
            to_log_var: self.to_log_var.no_grad(),
            ..self
        }
    }
}

impl VecSetVae {
    /// The Fourier embedding embeds the decoder's queries as well as the encoder's points: it
    /// is frozen with the encoder, since the latents depend on it.
    fn with_encoder_frozen(self) -> Self {
        VecSetVae {
            embed: self.embed.no_grad(),
            encoder_cross: self.encoder_cross.no_grad(),
            encoder_blocks: self
                .encoder_blocks
                .into_iter()
                .map(|b| b.no_grad())
                .collect(),
            to_mean: self.to_mean.no_grad(),
            to_log_var: self.to_log_var.no_grad(),
            ..self
        }
    }
}

impl Vae {
    /// This model with every parameter the encoder reads marked as not requiring a gradient:
    /// a backward pass through it gives gradients in the decoder's parameters alone, so an
    /// optimiser step leaves the encoder, and so every latent, unchanged.
    pub fn with_encoder_frozen(self) -> Self {
        match self {
            Vae::VecSet(v) => Vae::VecSet(v.with_encoder_frozen()),
            Vae::Grid(v) => Vae::Grid(v.with_encoder_frozen()),
        }
    }
}
