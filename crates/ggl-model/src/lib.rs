//! # ggl-model
//!
//! The Burn half of ggl: the rebalanced VecSet VAE whose decoder GG-Langevin differentiates,
//! and the latent denoiser that supplies the prior's score. Every size is a config field; the
//! defaults are small models that train on a 2-core CPU.
#![deny(missing_docs)]

mod attention;
mod block;
mod default_model;
pub mod denoiser;
pub mod device;
mod digest;
mod embed;
mod error;
mod feed_forward;
pub mod fit;
mod frame;
mod geglu;
pub mod generate;
#[cfg(test)]
mod kernel_testing;
pub mod latent;
mod load;
pub mod reconstruct;
mod recorded;
pub mod run;
pub mod seeding;
mod softmax;
mod spread;
pub mod toy;
pub mod train;
pub mod vae;
mod vector_math;

pub use default_model::default_model;
pub use error::{ModelError, Result};
