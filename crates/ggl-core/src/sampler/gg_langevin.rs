use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::math::Real;
use crate::rng::GglRng;
use crate::sampler::preset::{PAPER_INCOMPLETE, PAPER_SPARSE, SamplerDefaults};
use crate::sampler::{Adam, Guidance, NoisePredictor, OnStep, Progress, Sampled, SigmaSchedule};

/// How the guidance gradient moves the latent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GuidanceStep {
    /// Adam, with its state kept across steps (the paper's choice).
    Adam,
    /// A plain gradient step `z -= lr * g` (for which the stationary density is known in
    /// closed form: `p(z) exp(-2 lr L(z) / sigma^2)`).
    Sgd,
}

/// GG-Langevin with half-denoising (HDND) and Adam guidance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GgLangevinConfig {
    /// Steps (sparse 2000, incomplete 5000).
    pub steps: usize,
    /// Sigma per step (sparse: constant 0.05; incomplete: cosine 0.2 -> 0.02 over 4000).
    pub schedule: SigmaSchedule,
    /// Learning rate beta of the guidance step (sparse 0.03, incomplete 0.05).
    pub lr: Real,
    /// Adam or plain gradient.
    pub guidance_step: GuidanceStep,
    /// After the last step, replace the latent by the prior's estimate of its clean version,
    /// `z - sigma eps_hat(z, sigma)` at the last sigma (Tweedie). Not in the paper, which
    /// decodes the last latent as is; off by default.
    #[serde(default)]
    pub final_denoise: bool,
}

impl GgLangevinConfig {
    /// The paper's settings for sparse scans ([`PAPER_SPARSE`]).
    pub fn sparse() -> Self {
        Self::from_defaults(&PAPER_SPARSE)
    }

    /// The paper's settings for incomplete scans ([`PAPER_INCOMPLETE`]).
    pub fn incomplete() -> Self {
        Self::from_defaults(&PAPER_INCOMPLETE)
    }

    /// The steps, schedule and step size of a row of the preset table, with Adam guidance and
    /// no final denoising.
    pub fn from_defaults(d: &SamplerDefaults) -> Self {
        GgLangevinConfig {
            steps: d.steps,
            schedule: d.schedule(),
            lr: d.lr,
            guidance_step: GuidanceStep::Adam,
            final_denoise: false,
        }
    }
}

/// Run GG-Langevin from `z0`: the paper's Algorithm 1, the HDND update of its Eq. 4
/// (`z~_t = z_t + sigma n`, `z_{t+1} = z~_t + sigma^2/2 s_sigma(z~_t) - eta grad_z L(z_t, P)`)
/// with the guidance step taken by Adam. The prior's score is `s_sigma(z) = -eps_hat(z,
/// sigma) / sigma`, so half-denoising subtracts half of the predicted noise. The last latent is
/// returned as is, or denoised once when [`GgLangevinConfig::final_denoise`] asks for it.
pub fn gg_langevin(
    prior: &dyn NoisePredictor,
    guidance: &dyn Guidance,
    z0: &[Real],
    config: &GgLangevinConfig,
    rng: &mut GglRng,
    on_step: OnStep<'_>,
) -> Sampled {
    let mut z = z0.to_vec();
    let mut adam = Adam::new(z.len());
    let mut progress = Progress::new(config.steps, on_step);
    for k in 0..config.steps {
        let sigma = config.schedule.sigma(k);
        let mut denoised = None;
        // Algorithm 1, geometric guidance: g_t = grad_z L(z_t, P), the loss of Eqs. 5-6 at
        // the latent before noise (no-denoising), and at the same time the prior's part,
        // which needs only z_t and noise drawn after the guidance's points.
        let l = guidance.evaluate_alongside(&z, rng, &mut |rng| {
            // Eq. 4, add noise: z~_t = z_t + sigma_t n, n ~ N(0, I).
            let noisy: Vec<Real> = z
                .iter()
                .map(|&v| {
                    v + sigma * <StandardNormal as Distribution<Real>>::sample(&StandardNormal, rng)
                })
                .collect();
            // Eq. 4, half-denoising: z^_t = z~_t + sigma_t^2 / 2 s_sigma(z~_t)
            // = z~_t - sigma_t / 2 eps_hat(z~_t, sigma_t).
            let eps = prior.eps_hat(&noisy, sigma);
            denoised = Some((noisy, eps));
        });
        let (noisy, eps) = denoised.expect("the guidance ran the prior's part");
        let mut half: Vec<Real> = noisy
            .iter()
            .zip(&eps)
            .map(|(&x, &e)| x - 0.5 * sigma * e)
            .collect();
        // Algorithm 1, Adam update: z_{t+1} = O_adam(z^_t, g_t); with a plain step, Eq. 4's
        // z^_t - eta g_t.
        match config.guidance_step {
            GuidanceStep::Adam => adam.step(&mut half, &l.gradient, config.lr),
            GuidanceStep::Sgd => half
                .iter_mut()
                .zip(&l.gradient)
                .for_each(|(x, g)| *x -= config.lr * g),
        }
        z = half;
        progress.record(k, sigma, &l);
    }
    if config.final_denoise && config.steps > 0 {
        let sigma = config.schedule.sigma(config.steps - 1);
        let eps = prior.eps_hat(&z, sigma);
        z.iter_mut().zip(&eps).for_each(|(x, e)| *x -= sigma * e);
    }
    (z, progress.trace)
}
