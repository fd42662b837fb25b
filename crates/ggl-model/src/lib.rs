//! # ggl-model
//!
//! The Burn half of ggl: the rebalanced VecSet VAE and the latent denoiser (coming with the
//! model issue). It depends on `ggl-core` for geometry and sampling.
#![deny(missing_docs)]
