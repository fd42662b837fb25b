//! Unconditional samples of the prior: the reverse diffusion from pure noise (Karras et al.'s
//! second-order sampler, deterministic or with "churn" noise), used by `ggl sample` to check
//! what the prior learned and by DAPS for its probability-flow ODE.

use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::math::Real;
use crate::rng::GglRng;
use crate::sampler::{NoisePredictor, karras};

/// How the reverse diffusion runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PriorSamplingConfig {
    /// Noise levels (each a Heun step, so about twice as many denoiser calls). Default 64.
    pub steps: usize,
    /// Starting sigma; the start is `sigma_max * N(0, I)`. Default 20.
    pub sigma_max: Real,
    /// Last nonzero sigma. Default 0.002.
    pub sigma_min: Real,
    /// Karras exponent. Default 7.
    pub rho: Real,
    /// Stochasticity (Karras's S_churn, spread over the steps); 0 gives the probability-flow
    /// ODE. Default 0.
    pub churn: Real,
}

impl Default for PriorSamplingConfig {
    fn default() -> Self {
        PriorSamplingConfig {
            steps: 64,
            sigma_max: 20.0,
            sigma_min: 0.002,
            rho: 7.0,
            churn: 0.0,
        }
    }
}

/// One Heun step of `dz/dsigma = eps_hat(z, sigma)` from `s` to `t`; an Euler step when
/// `t` is 0.
pub(crate) fn heun_step(prior: &dyn NoisePredictor, z: &[Real], s: Real, t: Real) -> Vec<Real> {
    let e1 = prior.eps_hat(z, s);
    let euler: Vec<Real> = z.iter().zip(&e1).map(|(a, e)| a + (t - s) * e).collect();
    if t <= 0.0 {
        return euler;
    }
    let e2 = prior.eps_hat(&euler, t);
    z.iter()
        .zip(e1.iter().zip(&e2))
        .map(|(a, (p, q))| a + (t - s) * 0.5 * (p + q))
        .collect()
}

/// The probability-flow ODE from `z` at `sigma` to (almost) 0 in `steps` Heun steps.
pub(crate) fn pf_ode(
    prior: &dyn NoisePredictor,
    z: &[Real],
    sigma: Real,
    steps: usize,
) -> Vec<Real> {
    let sig = karras(sigma, 1e-3_f32.min(sigma), steps.max(2), 7.0);
    let mut x = z.to_vec();
    for w in sig.windows(2) {
        x = heun_step(prior, &x, w[0], w[1]);
    }
    x
}

/// One latent drawn from the prior by the reverse diffusion. `on_step(done, total)` reports
/// progress.
pub fn sample_prior(
    prior: &dyn NoisePredictor,
    cfg: &PriorSamplingConfig,
    rng: &mut GglRng,
    on_step: &mut dyn FnMut(usize, usize),
) -> Vec<Real> {
    let n = prior.latent_len();
    let normal = |rng: &mut GglRng| -> Vec<Real> {
        (0..n)
            .map(|_| <StandardNormal as Distribution<Real>>::sample(&StandardNormal, rng))
            .collect()
    };
    let steps = cfg.steps.max(1);
    let mut sigmas = karras(cfg.sigma_max, cfg.sigma_min, steps, cfg.rho);
    sigmas.push(0.0);
    let mut z: Vec<Real> = normal(rng).iter().map(|e| e * cfg.sigma_max).collect();
    let gamma = (cfg.churn / steps as Real).min(std::f32::consts::SQRT_2 - 1.0);
    for k in 0..steps {
        let (mut s, t) = (sigmas[k], sigmas[k + 1]);
        if gamma > 0.0 {
            // Raise the noise level a little with fresh noise, then step down from there.
            let raised = s * (1.0 + gamma);
            let extra = (raised * raised - s * s).sqrt();
            let e = normal(rng);
            z.iter_mut().zip(&e).for_each(|(a, e)| *a += extra * e);
            s = raised;
        }
        z = heun_step(prior, &z, s, t);
        on_step(k + 1, steps);
    }
    z
}
