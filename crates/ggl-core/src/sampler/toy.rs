//! The paper's 1D example (its Fig. 2): a two-Gaussian mixture p(z) as the prior, whose exact
//! noise prediction is known in closed form. Half-denoising Langevin with a denoiser of p must
//! sample p; GG-Langevin with the guidance L(z) = (z - mu)^2 and a plain gradient step lr must
//! sample the product p(z) exp(-2 lr (z - mu)^2 / sigma^2). A latent of N coordinates is N
//! independent 1D chains. `ggl_model::toy` trains a small MLP denoiser of the same mixture.

use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

use crate::math::Real;
use crate::rng::{GglRng, seeded};
use crate::sampler::{
    GgLangevinConfig, Guidance, GuidanceStep, LossAndGradient, NoisePredictor, SigmaSchedule,
    gg_langevin,
};

/// A mixture of two Gaussians.
#[derive(Clone, Copy, Debug)]
pub struct Mixture {
    /// Weights.
    pub w: [f64; 2],
    /// Means.
    pub mu: [f64; 2],
    /// Standard deviations.
    pub s: [f64; 2],
}

impl Default for Mixture {
    fn default() -> Self {
        Mixture {
            w: [0.35, 0.65],
            mu: [-0.8, 0.8],
            s: [0.4, 0.4],
        }
    }
}

impl Mixture {
    /// The density.
    pub fn density(&self, z: f64) -> f64 {
        (0..2)
            .map(|k| {
                self.w[k] * (-(z - self.mu[k]).powi(2) / (2.0 * self.s[k].powi(2))).exp()
                    / (self.s[k] * (2.0 * std::f64::consts::PI).sqrt())
            })
            .sum()
    }

    /// A sample.
    pub fn sample(&self, rng: &mut GglRng) -> f32 {
        let k = if rng.random::<f64>() < self.w[0] {
            0
        } else {
            1
        };
        let n: f64 = StandardNormal.sample(rng);
        (self.mu[k] + self.s[k] * n) as f32
    }

    /// The optimal noise prediction E[eps | x = z0 + sigma eps] of one coordinate.
    pub fn exact_eps(&self, x: f64, sigma: f64) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for k in 0..2 {
            let v = self.s[k].powi(2) + sigma * sigma;
            let r = self.w[k] * (-(x - self.mu[k]).powi(2) / (2.0 * v)).exp() / v.sqrt();
            num += r * (self.mu[k] + self.s[k].powi(2) / v * (x - self.mu[k]));
            den += r;
        }
        (x - num / den) / sigma
    }
}

/// The mixture's exact denoiser as the sampler's noise predictor; the second field is the
/// latent length it reports (what unconditional sampling draws).
pub struct ExactDenoiser(pub Mixture, pub usize);

impl NoisePredictor for ExactDenoiser {
    fn latent_len(&self) -> usize {
        self.1
    }

    fn eps_hat(&self, z: &[Real], sigma: Real) -> Vec<Real> {
        z.iter()
            .map(|&x| self.0.exact_eps(x as f64, sigma as f64) as Real)
            .collect()
    }

    /// The sampler of the example never asks for it: zero.
    fn eps_hat_vjp(&self, z: &[Real], sigma: Real, _v: &[Real]) -> (Vec<Real>, Vec<Real>) {
        (self.eps_hat(z, sigma), vec![0.0; z.len()])
    }
}

/// `L(z) = sum (z_i - mu)^2`.
pub struct Quadratic(pub Real);

impl Guidance for Quadratic {
    fn evaluate(&self, z: &[Real], _: &mut GglRng) -> LossAndGradient {
        LossAndGradient {
            loss: z.iter().map(|v| (v - self.0).powi(2)).sum(),
            surface: 0.0,
            eikonal: 0.0,
            gradient: z.iter().map(|v| 2.0 * (v - self.0)).collect(),
        }
    }
}

/// Histogram bins of the comparisons: from, to, count.
pub const RANGE: (f64, f64, usize) = (-4.0, 4.0, 80);

/// Histogram fractions of `samples` over [`RANGE`].
pub fn histogram(samples: &[Real]) -> Vec<f64> {
    let (lo, hi, bins) = RANGE;
    let w = (hi - lo) / bins as f64;
    let mut h = vec![0.0; bins];
    for &s in samples {
        let b = ((s as f64 - lo) / w).floor();
        if b >= 0.0 && (b as usize) < bins {
            h[b as usize] += 1.0 / samples.len() as f64;
        }
    }
    h
}

/// The mass of the (unnormalised) density `p` in each bin of [`RANGE`] (midpoint rule on 20
/// sub-steps), normalised.
pub fn bin_masses(p: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let (lo, hi, bins) = RANGE;
    let w = (hi - lo) / bins as f64;
    let m: Vec<f64> = (0..bins)
        .map(|b| {
            (0..20)
                .map(|j| p(lo + w * (b as f64 + (j as f64 + 0.5) / 20.0)) * w / 20.0)
                .sum()
        })
        .collect();
    let t: f64 = m.iter().sum();
    m.into_iter().map(|v| v / t).collect()
}

/// Total variation between a histogram and bin masses.
pub fn total_variation(hist: &[f64], mass: &[f64]) -> f64 {
    0.5 * hist
        .iter()
        .zip(mass)
        .map(|(a, b)| (a - b).abs())
        .sum::<f64>()
}

/// Total variation between the histogram of `samples` and the density `p`.
pub fn samples_tv(samples: &[Real], p: &dyn Fn(f64) -> f64) -> f64 {
    total_variation(&histogram(samples), &bin_masses(p))
}

/// The outcome of [`compare`]: histograms, target bin masses and their total variations.
pub struct Comparison {
    /// Histogram of plain half-denoising Langevin.
    pub plain: Vec<f64>,
    /// Histogram of GG-Langevin with the quadratic guidance.
    pub guided: Vec<f64>,
    /// Bin masses of p(z).
    pub prior_mass: Vec<f64>,
    /// Bin masses of p(z) exp(-2 lr (z - mu)^2 / sigma^2).
    pub product_mass: Vec<f64>,
    /// TV(plain, p).
    pub tv_plain: f64,
    /// TV(guided, product).
    pub tv_guided: f64,
}

/// The sampling runs of the example.
#[derive(Clone, Copy, Debug)]
pub struct ToyRun {
    /// Independent chains (one coordinate of the latent each).
    pub chains: usize,
    /// Steps per chain.
    pub steps: usize,
    /// The constant noise level.
    pub sigma: Real,
    /// The plain gradient step of the guidance.
    pub lr: Real,
    /// The guidance's centre: `L(z) = (z - mu)^2`.
    pub mu: Real,
    /// Seed of the starting points and the noise.
    pub seed: u64,
}

/// `n` starting points drawn from `1.5 N(0, 1)`.
pub fn starting_points(n: usize, rng: &mut GglRng) -> Vec<Real> {
    (0..n)
        .map(|_| 1.5 * <StandardNormal as Distribution<Real>>::sample(&StandardNormal, rng))
        .collect()
}

/// Run the chains from `1.5 N(0, 1)` without guidance and with the guidance under a plain
/// gradient step, and compare the histograms with the closed-form targets.
pub fn compare(prior: &dyn NoisePredictor, mix: &Mixture, run: &ToyRun) -> Comparison {
    let ToyRun {
        chains,
        steps,
        sigma,
        lr,
        mu,
        seed,
    } = *run;
    let mut rng = seeded(seed);
    let z0 = starting_points(chains, &mut rng);
    let config = |lr| GgLangevinConfig {
        steps,
        schedule: SigmaSchedule::Constant { sigma },
        lr,
        guidance_step: GuidanceStep::Sgd,
        final_denoise: false,
    };
    let mut chain = |lr| {
        gg_langevin(
            prior,
            &Quadratic(mu),
            &z0,
            &config(lr),
            &mut rng,
            &mut |_| {},
        )
        .0
    };
    let (plain, guided) = (chain(0.0), chain(lr));
    let k = 2.0 * lr as f64 / (sigma as f64).powi(2);
    let prior_mass = bin_masses(&|x| mix.density(x));
    let product_mass = bin_masses(&|x| mix.density(x) * (-k * (x - mu as f64).powi(2)).exp());
    let (plain, guided) = (histogram(&plain), histogram(&guided));
    Comparison {
        tv_plain: total_variation(&plain, &prior_mass),
        tv_guided: total_variation(&guided, &product_mass),
        plain,
        guided,
        prior_mass,
        product_mass,
    }
}
