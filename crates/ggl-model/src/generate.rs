//! Unconditional shapes from the prior: reverse diffusion from noise in the latent space,
//! decoded and meshed (`ggl sample`).

use std::time::Instant;

use ggl_core::TriMesh;
use ggl_core::rng::{derive_seed, seeded};
use ggl_core::sampler::{PriorSamplingConfig, sample_prior};
use serde::{Deserialize, Serialize};

use crate::latent::LatentModel;
use crate::reconstruct::mesh_latent;
use crate::{ModelError, Result};

/// How unconditional shapes are drawn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerateConfig {
    /// The reverse diffusion.
    pub diffusion: PriorSamplingConfig,
    /// Marching-cubes resolution over `[-1, 1]^3`.
    pub resolution: usize,
    /// Seed; shape `k` uses a stream derived from it and `k`.
    pub seed: u64,
}

/// One generated shape.
pub struct Generated {
    /// The mesh in the unit-sphere frame.
    pub mesh: TriMesh,
    /// Seconds of diffusion.
    pub diffusion_s: f64,
    /// Seconds of meshing.
    pub mesh_s: f64,
}

/// Draw shape `k`. `on_step(done, total)` reports the diffusion's progress.
pub fn generate(
    model: &LatentModel,
    config: &GenerateConfig,
    k: usize,
    on_step: &mut dyn FnMut(usize, usize),
) -> Result<Generated> {
    if !(16..=1024).contains(&config.resolution) {
        return Err(ModelError::InvalidSetting(format!(
            "resolution {} is outside 16..=1024",
            config.resolution
        )));
    }
    model.require_prior("sampling from the prior")?;
    let t = Instant::now();
    let mut rng = seeded(derive_seed(config.seed, &format!("generate-{k}")));
    let u = sample_prior(model, &config.diffusion, &mut rng, on_step);
    let diffusion_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let (mesh, _) = mesh_latent(model, &u, config.resolution)?;
    Ok(Generated {
        mesh,
        diffusion_s,
        mesh_s: t.elapsed().as_secs_f64(),
    })
}
