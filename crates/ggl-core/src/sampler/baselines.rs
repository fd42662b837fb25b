//! The comparison samplers of the paper, on the same latent space and loss.

use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::math::Real;
use crate::rng::GglRng;
use crate::sampler::preset::PAPER_SPARSE;
use crate::sampler::unconditional::pf_ode;
use crate::sampler::{Adam, Guidance, NoisePredictor, OnStep, Progress, Sampled, karras};

fn noise(n: usize, rng: &mut GglRng) -> Vec<Real> {
    (0..n)
        .map(|_| <StandardNormal as Distribution<Real>>::sample(&StandardNormal, rng))
        .collect()
}

/// `z + sigma n`, `n ~ N(0, I)`: where DPS and DAPS start from the encoder's latent.
fn noised(z: &[Real], sigma: Real, rng: &mut GglRng) -> Vec<Real> {
    z.iter()
        .zip(noise(z.len(), rng))
        .map(|(a, e)| a + sigma * e)
        .collect()
}

/// MAP: Adam on `L(z) + xi |z|^2` from the encoder's latent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapConfig {
    /// Steps.
    pub steps: usize,
    /// Adam learning rate.
    pub lr: Real,
    /// Weight of the latent norm penalty.
    pub xi: Real,
}

/// Run MAP optimisation.
pub fn map(
    guidance: &dyn Guidance,
    z0: &[Real],
    cfg: &MapConfig,
    rng: &mut GglRng,
    on_step: OnStep<'_>,
) -> Sampled {
    let mut z = z0.to_vec();
    let mut adam = Adam::new(z.len());
    let mut progress = Progress::new(cfg.steps, on_step);
    for k in 0..cfg.steps {
        let l = guidance.evaluate(&z, rng);
        let g: Vec<Real> = l
            .gradient
            .iter()
            .zip(&z)
            .map(|(g, v)| g + 2.0 * cfg.xi * v)
            .collect();
        adam.step(&mut z, &g, cfg.lr);
        progress.record(k, 0.0, &l);
    }
    (z, progress.trace)
}

/// DPS: Heun steps of the probability-flow ODE on a Karras schedule from the encoder latent
/// plus `sigma_max` noise, each followed by a guidance step with the loss of the denoised
/// estimate, backpropagated through the denoiser.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DpsConfig {
    /// Steps (reference 500).
    pub steps: usize,
    /// Largest sigma (reference 10).
    pub sigma_max: Real,
    /// Smallest sigma (reference 0.02).
    pub sigma_min: Real,
    /// Karras exponent (reference 7).
    pub rho: Real,
    /// Guidance learning rate (reference 0.05).
    pub lr: Real,
    /// Use Adam (true) or the original normalised gradient step `lr * g / |g|`.
    pub adam: bool,
}

impl Default for DpsConfig {
    fn default() -> Self {
        DpsConfig {
            steps: PAPER_SPARSE.dps_steps,
            sigma_max: 10.0,
            sigma_min: 0.02,
            rho: 7.0,
            lr: PAPER_SPARSE.dps_lr,
            adam: true,
        }
    }
}

/// Run DPS.
pub fn dps(
    prior: &dyn NoisePredictor,
    guidance: &dyn Guidance,
    z_enc: &[Real],
    cfg: &DpsConfig,
    rng: &mut GglRng,
    on_step: OnStep<'_>,
) -> Sampled {
    let sigmas = karras(cfg.sigma_max, cfg.sigma_min, cfg.steps, cfg.rho);
    let n = z_enc.len();
    let mut z = noised(z_enc, cfg.sigma_max, rng);
    let mut adam = Adam::new(n);
    let mut progress = Progress::new(cfg.steps, on_step);
    for (k, &s) in sigmas.iter().enumerate() {
        let s_next = sigmas.get(k + 1).copied().unwrap_or(0.0);
        // The denoised estimate and the guidance gradient through it:
        // d L(z - s eps(z)) / dz = g - s (d eps / dz)^T g.
        let eps = prior.eps_hat(&z, s);
        let z0: Vec<Real> = z.iter().zip(&eps).map(|(a, e)| a - s * e).collect();
        let l = guidance.evaluate(&z0, rng);
        let (_, vjp) = prior.eps_hat_vjp(&z, s, &l.gradient);
        let g: Vec<Real> = l
            .gradient
            .iter()
            .zip(&vjp)
            .map(|(g, v)| g - s * v)
            .collect();
        // Heun step of dz/dsigma = eps_hat.
        let dt = s_next - s;
        let euler: Vec<Real> = z.iter().zip(&eps).map(|(a, e)| a + dt * e).collect();
        if s_next > 0.0 {
            let eps2 = prior.eps_hat(&euler, s_next);
            z = z
                .iter()
                .zip(eps.iter().zip(&eps2))
                .map(|(a, (e1, e2))| a + dt * 0.5 * (e1 + e2))
                .collect();
        } else {
            z = euler;
        }
        if cfg.adam {
            adam.step(&mut z, &g, cfg.lr);
        } else {
            let norm = g.iter().map(|v| v * v).sum::<Real>().sqrt().max(1e-12);
            z.iter_mut()
                .zip(&g)
                .for_each(|(a, v)| *a -= cfg.lr * v / norm);
        }
        progress.record(k, s, &l);
    }
    (z, progress.trace)
}

/// DAPS: annealing over noise levels; at each, the denoised estimate by the probability-flow
/// ODE, then Langevin steps that stay near it while following the guidance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DapsConfig {
    /// Annealing levels (sparse 8, incomplete 20).
    pub levels: usize,
    /// Langevin steps per level (reference 250).
    pub inner_steps: usize,
    /// Heun steps of the ODE from each level to ~0 (reference 50).
    pub ode_steps: usize,
    /// Largest level (reference 1).
    pub sigma_max: Real,
    /// Smallest level (reference 0.02).
    pub sigma_min: Real,
    /// Langevin step eta (reference 1e-4).
    pub eta: Real,
    /// Guidance (Adam) learning rate.
    pub lr: Real,
}

impl Default for DapsConfig {
    fn default() -> Self {
        DapsConfig {
            levels: PAPER_SPARSE.daps_levels,
            inner_steps: 250,
            ode_steps: 50,
            sigma_max: 1.0,
            sigma_min: 0.02,
            eta: 1e-4,
            lr: PAPER_SPARSE.lr,
        }
    }
}

/// Run DAPS.
pub fn daps(
    prior: &dyn NoisePredictor,
    guidance: &dyn Guidance,
    z_enc: &[Real],
    cfg: &DapsConfig,
    rng: &mut GglRng,
    on_step: OnStep<'_>,
) -> Sampled {
    let levels = karras(cfg.sigma_max, cfg.sigma_min, cfg.levels, 7.0);
    let n = z_enc.len();
    let mut z = noised(z_enc, cfg.sigma_max, rng);
    let mut progress = Progress::new(cfg.levels * cfg.inner_steps, on_step);
    let mut step = 0;
    for (k, &s) in levels.iter().enumerate() {
        let z0_hat = pf_ode(prior, &z, s, cfg.ode_steps);
        z = z0_hat.clone();
        let mut adam = Adam::new(n);
        for _ in 0..cfg.inner_steps {
            let l = guidance.evaluate(&z, rng);
            let e = noise(n, rng);
            for i in 0..n {
                z[i] += -(cfg.eta / (s * s)) * (z[i] - z0_hat[i]) + (2.0 * cfg.eta).sqrt() * e[i];
            }
            adam.step(&mut z, &l.gradient, cfg.lr);
            progress.record(step, s, &l);
            step += 1;
        }
        if let Some(&next) = levels.get(k + 1) {
            for (a, e) in z.iter_mut().zip(noise(n, rng)) {
                *a += next * e;
            }
        }
    }
    (z, progress.trace)
}
