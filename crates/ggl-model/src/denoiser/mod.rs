//! The latent diffusion prior.

mod config;
mod model;
pub mod patches;

pub use config::DenoiserConfig;
pub use model::Denoiser;
