//! The sampler against closed forms: the paper's 1D example with the exact denoiser of a
//! two-component Gaussian mixture (the learned-MLP version is `cargo run --example toy_1d`).

use ggl_core::math::Real;
use ggl_core::rng::{GglRng, seeded};
use ggl_core::sampler::{
    GgLangevinConfig, Guidance, GuidanceStep, LossAndGradient, NoisePredictor, PriorSamplingConfig,
    SigmaSchedule, gg_langevin, sample_prior,
};
use rand_distr::{Distribution, StandardNormal};

/// Mixture weights, means and standard deviations.
pub const W: [f64; 2] = [0.35, 0.65];
pub const MU: [f64; 2] = [-0.8, 0.8];
pub const S: [f64; 2] = [0.4, 0.4];

pub fn density(z: f64) -> f64 {
    (0..2)
        .map(|k| {
            W[k] * (-(z - MU[k]).powi(2) / (2.0 * S[k] * S[k])).exp()
                / (S[k] * (2.0 * std::f64::consts::PI).sqrt())
        })
        .sum()
}

/// The optimal noise prediction E[eps | z + sigma eps] of the mixture, coordinate-wise.
/// The field is the latent length it reports.
struct ExactDenoiser(usize);

impl NoisePredictor for ExactDenoiser {
    fn latent_len(&self) -> usize {
        self.0
    }
    fn eps_hat(&self, z: &[Real], sigma: Real) -> Vec<Real> {
        let s2 = (sigma as f64).powi(2);
        z.iter()
            .map(|&x| {
                let x = x as f64;
                let mut num = 0.0;
                let mut den = 0.0;
                for k in 0..2 {
                    let v = S[k] * S[k] + s2;
                    let r = W[k] * (-(x - MU[k]).powi(2) / (2.0 * v)).exp() / v.sqrt();
                    let mean = MU[k] + S[k] * S[k] / v * (x - MU[k]);
                    num += r * mean;
                    den += r;
                }
                ((x - num / den) / sigma as f64) as Real
            })
            .collect()
    }
    fn eps_hat_vjp(&self, _: &[Real], _: Real, _: &[Real]) -> (Vec<Real>, Vec<Real>) {
        unimplemented!("not needed by GG-Langevin")
    }
}

/// `L(z) = sum (z_i - mu)^2`: each coordinate is an independent chain.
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

/// Total variation between the histogram of `samples` and the (normalised) density `p`.
pub fn total_variation(samples: &[Real], p: impl Fn(f64) -> f64) -> f64 {
    let (lo, hi, bins) = (-4.0, 4.0, 80);
    let w = (hi - lo) / bins as f64;
    let mut hist = vec![0.0; bins];
    for &s in samples {
        let b = ((s as f64 - lo) / w).floor();
        if b >= 0.0 && (b as usize) < bins {
            hist[b as usize] += 1.0 / samples.len() as f64;
        }
    }
    // The density integrated over each bin (midpoint rule on 20 sub-steps), normalised.
    let mass: Vec<f64> = (0..bins)
        .map(|b| {
            (0..20)
                .map(|j| p(lo + w * (b as f64 + (j as f64 + 0.5) / 20.0)) * w / 20.0)
                .sum()
        })
        .collect();
    let total: f64 = mass.iter().sum();
    0.5 * hist
        .iter()
        .zip(&mass)
        .map(|(h, m)| (h - m / total).abs())
        .sum::<f64>()
}

fn chains(n: usize, seed: u64) -> Vec<Real> {
    let mut rng = seeded(seed);
    (0..n)
        .map(|_| 1.5 * <StandardNormal as Distribution<Real>>::sample(&StandardNormal, &mut rng))
        .collect()
}

#[test]
fn half_denoising_langevin_samples_the_prior() {
    let config = GgLangevinConfig {
        steps: 3000,
        schedule: SigmaSchedule::Constant { sigma: 0.15 },
        lr: 0.0,
        guidance_step: GuidanceStep::Sgd,
        final_denoise: false,
    };
    let (z, _) = gg_langevin(
        &ExactDenoiser(0),
        &Quadratic(0.0),
        &chains(20_000, 1),
        &config,
        &mut seeded(2),
        &mut |_| {},
    );
    let tv = total_variation(&z, density);
    eprintln!("plain HDND: TV {tv:.4}");
    assert!(tv < 0.05, "TV {tv}");
}

#[test]
fn gg_langevin_samples_the_product_with_the_guidance() {
    // With a plain gradient step lr, the target is p(z) exp(-2 lr (z - mu)^2 / sigma^2).
    let (sigma, lr, mu) = (0.15f32, 0.003f32, 0.9f32);
    let config = GgLangevinConfig {
        steps: 3000,
        schedule: SigmaSchedule::Constant { sigma },
        lr,
        guidance_step: GuidanceStep::Sgd,
        final_denoise: false,
    };
    let (z, _) = gg_langevin(
        &ExactDenoiser(0),
        &Quadratic(mu),
        &chains(20_000, 3),
        &config,
        &mut seeded(4),
        &mut |_| {},
    );
    let k = 2.0 * lr as f64 / (sigma as f64).powi(2);
    let target = |x: f64| density(x) * (-k * (x - mu as f64).powi(2)).exp();
    let tv = total_variation(&z, target);
    eprintln!(
        "guided: TV {tv:.4} against the product density; {:.4} against the prior",
        total_variation(&z, density)
    );
    assert!(tv < 0.05, "TV {tv}");
    assert!(
        total_variation(&z, density) > 0.1,
        "the guidance must move the samples"
    );
}

#[test]
fn final_denoise_moves_the_last_latent_to_the_posterior_mean() {
    let sigma = 0.15f32;
    let config = |final_denoise| GgLangevinConfig {
        steps: 200,
        schedule: SigmaSchedule::Constant { sigma },
        lr: 0.0,
        guidance_step: GuidanceStep::Sgd,
        final_denoise,
    };
    let run = |final_denoise| {
        gg_langevin(
            &ExactDenoiser(0),
            &Quadratic(0.0),
            &chains(5_000, 5),
            &config(final_denoise),
            &mut seeded(6),
            &mut |_| {},
        )
        .0
    };
    let (raw, denoised) = (run(false), run(true));
    // The same chain, then one Tweedie step: z - sigma eps_hat(z, sigma) = E[z0 | z].
    let eps = ExactDenoiser(0).eps_hat(&raw, sigma);
    for ((r, d), e) in raw.iter().zip(&denoised).zip(&eps) {
        assert!((r - sigma * e - d).abs() < 1e-5, "{r} {d} {e}");
    }
    // Within a mode the posterior mean shrinks the offset by S^2 / (S^2 + sigma^2) = 0.88.
    let spread = |z: &[Real]| {
        z.iter()
            .map(|&x| {
                let x = x as f64;
                (x - MU[0]).abs().min((x - MU[1]).abs())
            })
            .sum::<f64>()
            / z.len() as f64
    };
    let ratio = spread(&denoised) / spread(&raw);
    eprintln!("distance to the nearest mode: denoised / raw = {ratio:.3}");
    assert!(ratio > 0.8 && ratio < 0.95, "ratio {ratio}");
}

#[test]
fn reverse_diffusion_from_noise_samples_the_prior() {
    // Each coordinate of the latent is an independent draw of the 1D mixture.
    for churn in [0.0, 10.0] {
        let cfg = PriorSamplingConfig {
            steps: 40,
            churn,
            ..Default::default()
        };
        let mut calls = 0;
        let z = sample_prior(&ExactDenoiser(20_000), &cfg, &mut seeded(5), &mut |_, _| {
            calls += 1
        });
        assert_eq!(calls, 40);
        let tv = total_variation(&z, density);
        eprintln!("reverse diffusion, churn {churn}: TV {tv:.4}");
        assert!(tv < 0.05, "churn {churn}: TV {tv}");
        // A unimodal fit of the same mean and spread is much farther away: the sampler
        // found both modes.
        let unimodal = |x: f64| (-(x - 0.24).powi(2) / (2.0 * 0.86f64.powi(2))).exp();
        assert!(total_variation(&z, unimodal) > 0.1);
    }
}
