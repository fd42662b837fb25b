//! The trained pair (VAE and denoiser) as the sampler sees it: a noise predictor and a
//! differentiable decoder over latents in the prior's normalised space `u = z / latent_scale`.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::math::{Point3, Real};
use ggl_core::sampler::{LatentSdf, LossAndGradient, LossWeights, NoisePredictor};

use crate::denoiser::{Denoiser, DenoiserConfig};
use crate::vae::{Vae, VaeConfig};

/// A VAE and its latent prior on one (autodiff) device.
pub struct LatentModel {
    /// The VAE's architecture.
    pub vae_config: VaeConfig,
    /// The VAE.
    pub vae: Vae,
    /// The denoiser's architecture (with the latent scale).
    pub denoiser_config: DenoiserConfig,
    /// The denoiser.
    pub denoiser: Denoiser,
    /// The device (with autodiff, for gradients in the latent).
    pub device: Device,
}

fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<Real> {
    t.into_data().try_to_vec::<f32>().expect("f32 tensor")
}

fn points3(p: &[Point3], device: &Device) -> Tensor<3> {
    let flat: Vec<f32> = p.iter().flat_map(|q| [q.x, q.y, q.z]).collect();
    Tensor::<3>::from_data(TensorData::new(flat, [1, p.len(), 3]), device)
}

impl LatentModel {
    /// The pair for sampling, frozen: no parameter gradients (only the latent is
    /// differentiated, and inference builds no autodiff graph over the weights) and no
    /// dropout (the prior is deterministic, so the same seed gives the same samples).
    pub fn new(
        vae_config: VaeConfig,
        vae: Vae,
        denoiser_config: DenoiserConfig,
        denoiser: Denoiser,
        device: Device,
    ) -> Self {
        LatentModel {
            vae_config,
            vae: vae.freeze(),
            denoiser_config,
            denoiser: denoiser.freeze(),
            device,
        }
    }

    /// Latent shape `[1, M, C]`.
    pub fn shape(&self) -> [usize; 3] {
        [1, self.vae_config.tokens, self.vae_config.channels]
    }

    /// The latent scale of the prior.
    pub fn scale(&self) -> Real {
        self.denoiser_config.latent_scale
    }

    fn latent(&self, u: &[Real]) -> Tensor<3> {
        Tensor::<3>::from_data(TensorData::new(u.to_vec(), self.shape()), &self.device)
    }

    /// The VAE latent `z = scale * u` as a tensor (no gradient).
    pub fn vae_latent(&self, u: &[Real]) -> Tensor<3> {
        self.latent(u).mul_scalar(self.scale()).detach()
    }
}

impl NoisePredictor for LatentModel {
    fn latent_len(&self) -> usize {
        self.vae_config.latent_len()
    }

    fn eps_hat(&self, u: &[Real], sigma: Real) -> Vec<Real> {
        let s = Tensor::<1>::from_data(TensorData::new(vec![sigma], [1]), &self.device);
        to_vec(self.denoiser.eps_hat(self.latent(u), s, None))
    }

    fn eps_hat_vjp(&self, u: &[Real], sigma: Real, v: &[Real]) -> (Vec<Real>, Vec<Real>) {
        let x = self.latent(u).require_grad();
        let s = Tensor::<1>::from_data(TensorData::new(vec![sigma], [1]), &self.device);
        let eps = self.denoiser.eps_hat(x.clone(), s, None);
        let out = to_vec(eps.clone());
        let grads = (eps * self.latent(v)).sum().backward();
        let vjp = x
            .grad(&grads)
            .map(to_vec)
            .unwrap_or_else(|| vec![0.0; u.len()]);
        (out, vjp)
    }
}

impl LatentSdf for LatentModel {
    fn latent_len(&self) -> usize {
        self.vae_config.latent_len()
    }

    fn igr_loss(
        &self,
        u: &[Real],
        surface: &[Point3],
        eikonal: &[Point3],
        uniform: &[Point3],
        w: &LossWeights,
    ) -> LossAndGradient {
        let x = self.latent(u).require_grad();
        let tokens = self.vae.decode_tokens(x.clone().mul_scalar(self.scale()));
        let surf = self
            .vae
            .sdf(&tokens, points3(surface, &self.device))
            .abs()
            .mean();
        let (_, g) = self
            .vae
            .sdf_with_gradient(&tokens, points3(eikonal, &self.device));
        let eik = g
            .powi_scalar(2)
            .sum_dim(2)
            .add_scalar(1e-12)
            .sqrt()
            .sub_scalar(1.0)
            .powi_scalar(2)
            .mean();
        let mut loss = surf.clone() + eik.clone().mul_scalar(w.lambda);
        if w.mu > 0.0 && !uniform.is_empty() {
            // Siren's area term: mu |Omega| alpha / 2 E exp(-alpha |f|), |Omega| = 8 for [-1, 1]^3.
            let f = self.vae.sdf(&tokens, points3(uniform, &self.device));
            let area = f.abs().mul_scalar(-w.alpha).exp().mean();
            loss = loss + area.mul_scalar(w.mu * 8.0 * w.alpha / 2.0);
        }
        let grads = loss.backward();
        let gradient = x
            .grad(&grads)
            .map(to_vec)
            .unwrap_or_else(|| vec![0.0; u.len()]);
        LossAndGradient {
            loss: to_vec(loss)[0],
            surface: to_vec(surf)[0],
            eikonal: to_vec(eik)[0],
            gradient,
        }
    }
}
