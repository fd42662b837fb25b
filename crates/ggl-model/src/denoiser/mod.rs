//! The latent diffusion prior.

mod config;
mod model;

pub use config::DenoiserConfig;
pub use model::Denoiser;
