//! The trained pair (VAE and denoiser) as the sampler sees it: a noise predictor and a
//! differentiable decoder over latents in the prior's normalised space `u = z / latent_scale`.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::math::{Point3, Real};
use ggl_core::sampler::{LatentSdf, LossAndGradient, LossWeights, NoisePredictor};
use rayon::prelude::*;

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
    /// Whether `denoiser` is a trained prior. A model folder with a VAE and no prior yet loads
    /// with an untrained placeholder that the samplers refuse to use ([`Self::require_prior`]),
    /// so that a VAE can be measured on its own with the `encoder` and `map` samplers.
    pub prior_trained: bool,
    /// Input points the encoder sees per cloud by default: the count its training drew
    /// (`data.input_points` of the VAE run's `train.json`), or the paper's 2048 where the run
    /// does not say. Set by the loaders.
    pub encoder_points: usize,
}

/// The paper's encoder input size, for models whose training count is not known.
pub const PAPER_ENCODER_POINTS: usize = 2048;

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
            prior_trained: true,
            encoder_points: PAPER_ENCODER_POINTS,
        }
    }

    /// A VAE without a prior (see [`Self::prior_trained`]).
    pub fn without_prior(vae_config: VaeConfig, vae: Vae, device: Device) -> Self {
        let dc = DenoiserConfig {
            tokens: vae_config.tokens,
            channels: vae_config.channels,
            width: 8,
            heads: 1,
            blocks: 1,
            noise_embedding: 8,
            ..Default::default()
        };
        let denoiser = Denoiser::new(&dc, &device);
        LatentModel {
            prior_trained: false,
            ..LatentModel::new(vae_config, vae, dc, denoiser, device)
        }
    }

    /// An error unless the model has a trained prior; `what` names the user of it.
    pub fn require_prior(&self, what: &str) -> crate::Result<()> {
        if self.prior_trained {
            Ok(())
        } else {
            Err(crate::ModelError::NoPrior(format!(
                "{what} needs the latent prior, and this model folder has no prior/ run; only the encoder and map samplers work without one"
            )))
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

/// The guidance's point sets are split into this many parts, each differentiated on its own
/// thread (the token part is recomputed per part: it is small next to the query path). A
/// constant rather than the machine's thread count, so that every machine sums the same
/// partial gradients in the same order and the same seed gives the same output everywhere.
pub const GUIDANCE_PARTS: usize = 2;

/// One part of each of the guidance's point sets.
struct PointsPart<'a> {
    surface: &'a [Point3],
    eikonal: &'a [Point3],
    uniform: &'a [Point3],
}

/// The `k`-th of `parts` contiguous chunks of `p` (empty when `p` is shorter).
fn chunk(p: &[Point3], k: usize, parts: usize) -> &[Point3] {
    let n = p.len();
    &p[n * k / parts..n * (k + 1) / parts]
}

impl LatentModel {
    /// One part of the IGR loss ([`ggl_core::sampler::igr_loss_value`], the paper's Eqs. 5-6),
    /// each term divided by the size of its whole point set (so the parts add up to the loss),
    /// with its gradient in `u`.
    fn igr_part(
        &self,
        u: &[Real],
        part: &PointsPart<'_>,
        totals: [usize; 3],
        w: &LossWeights,
    ) -> LossAndGradient {
        let x = self.latent(u).require_grad();
        let sets = [part.surface, part.eikonal, part.uniform].map(|p| points3(p, &self.device));
        let tokens = self.vae.decode_tokens_at(
            x.clone().mul_scalar(self.scale()),
            &sets.iter().collect::<Vec<_>>(),
        );
        let [surface, eikonal, uniform] = sets;
        let zero = || Tensor::<1>::zeros([1], &self.device);
        // Eq. 6, the surface term: mean |f(x_i)| over the scan points.
        let surf = if part.surface.is_empty() {
            zero()
        } else {
            self.vae
                .sdf(&tokens, surface)
                .abs()
                .sum()
                .div_scalar(totals[0].max(1) as Real)
        };
        // Eq. 6, the eikonal term: mean (|grad_x f| - 1)^2 over the eikonal points.
        let eik = if part.eikonal.is_empty() {
            zero()
        } else {
            let (_, g) = self.vae.sdf_with_gradient(&tokens, eikonal);
            g.powi_scalar(2)
                .sum_dim(2)
                .add_scalar(1e-12)
                .sqrt()
                .sub_scalar(1.0)
                .powi_scalar(2)
                .sum()
                .div_scalar(totals[1].max(1) as Real)
        };
        // Eq. 5: L = L_surf + lambda L_eik.
        let mut loss = surf.clone() + eik.clone().mul_scalar(w.lambda);
        if w.mu > 0.0 && !part.uniform.is_empty() {
            // Siren's area term: mu |Omega| alpha / 2 E exp(-alpha |f|).
            let f = self.vae.sdf(&tokens, uniform);
            let area = f
                .abs()
                .mul_scalar(-w.alpha)
                .exp()
                .sum()
                .div_scalar(totals[2].max(1) as Real);
            loss = loss + area.mul_scalar(w.siren_scale());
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

impl LatentSdf for LatentModel {
    fn latent_len(&self) -> usize {
        self.vae_config.latent_len()
    }

    /// The parts of [`GUIDANCE_PARTS`] run on rayon's threads and are summed in a fixed order.
    fn igr_loss(
        &self,
        u: &[Real],
        surface: &[Point3],
        eikonal: &[Point3],
        uniform: &[Point3],
        w: &LossWeights,
    ) -> LossAndGradient {
        let uniform = if w.mu > 0.0 { uniform } else { &[] };
        let totals = [surface.len(), eikonal.len(), uniform.len()];
        let parts: Vec<LossAndGradient> = (0..GUIDANCE_PARTS)
            .into_par_iter()
            .map(|k| {
                let part = PointsPart {
                    surface: chunk(surface, k, GUIDANCE_PARTS),
                    eikonal: chunk(eikonal, k, GUIDANCE_PARTS),
                    uniform: chunk(uniform, k, GUIDANCE_PARTS),
                };
                self.igr_part(u, &part, totals, w)
            })
            .collect();
        let mut total = LossAndGradient {
            loss: 0.0,
            surface: 0.0,
            eikonal: 0.0,
            gradient: vec![0.0; u.len()],
        };
        for p in parts {
            total.loss += p.loss;
            total.surface += p.surface;
            total.eikonal += p.eikonal;
            total
                .gradient
                .iter_mut()
                .zip(&p.gradient)
                .for_each(|(t, g)| *t += g);
        }
        total
    }
}
