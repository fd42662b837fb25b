//! The sampler against closed forms: the paper's 1D example with the exact denoiser of a
//! two-component Gaussian mixture (the learned-MLP version is `cargo run --example toy_1d`).

use ggl_core::math::Real;
use ggl_core::rng::seeded;
use ggl_core::sampler::toy::{ExactDenoiser, Mixture, Quadratic, samples_tv, starting_points};
use ggl_core::sampler::{
    GgLangevinConfig, GuidanceStep, NoisePredictor, PriorSamplingConfig, SigmaSchedule,
    gg_langevin, sample_prior,
};

const MIX: Mixture = Mixture {
    w: [0.35, 0.65],
    mu: [-0.8, 0.8],
    s: [0.4, 0.4],
};

fn density(z: f64) -> f64 {
    MIX.density(z)
}

/// The exact denoiser of the mixture, reporting latent length `n`.
fn exact(n: usize) -> ExactDenoiser {
    ExactDenoiser(MIX, n)
}

fn total_variation(samples: &[Real], p: impl Fn(f64) -> f64) -> f64 {
    samples_tv(samples, &p)
}

fn chains(n: usize, seed: u64) -> Vec<Real> {
    starting_points(n, &mut seeded(seed))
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
        &exact(0),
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
        &exact(0),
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
            &exact(0),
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
    let eps = exact(0).eps_hat(&raw, sigma);
    for ((r, d), e) in raw.iter().zip(&denoised).zip(&eps) {
        assert!((r - sigma * e - d).abs() < 1e-5, "{r} {d} {e}");
    }
    // Within a mode the posterior mean shrinks the offset by S^2 / (S^2 + sigma^2) = 0.88.
    let spread = |z: &[Real]| {
        z.iter()
            .map(|&x| {
                let x = x as f64;
                (x - MIX.mu[0]).abs().min((x - MIX.mu[1]).abs())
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
        let z = sample_prior(&exact(20_000), &cfg, &mut seeded(5), &mut |_, _| calls += 1);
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

/// A sphere of radius `z[0]`, its IGR loss in closed form: `f(x) = |x| - r`, so the surface
/// term is the mean `||x| - r|`, with gradient the mean of `-sign(|x| - r)`.
struct Sphere;

impl ggl_core::sampler::LatentSdf for Sphere {
    fn latent_len(&self) -> usize {
        1
    }

    fn igr_loss(
        &self,
        z: &[Real],
        surface: &[ggl_core::math::Point3],
        eikonal: &[ggl_core::math::Point3],
        _uniform: &[ggl_core::math::Point3],
        _w: &ggl_core::sampler::LossWeights,
    ) -> ggl_core::sampler::LossAndGradient {
        let n = surface.len() as Real;
        let d: Vec<Real> = surface.iter().map(|p| p.coords.norm() - z[0]).collect();
        let loss = d.iter().map(|v| v.abs()).sum::<Real>() / n;
        // The points reach the loss: their count and mean, so that a change in what was
        // drawn changes it.
        let mean_eik = eikonal.iter().map(|p| p.x).sum::<Real>() / eikonal.len() as Real;
        ggl_core::sampler::LossAndGradient {
            loss: loss + mean_eik,
            surface: loss,
            eikonal: mean_eik,
            gradient: vec![-d.iter().map(|v| v.signum()).sum::<Real>() / n],
        }
    }
}

/// The IGR guidance's loss drawn first and the prior's part at the same time give what the
/// one after the other gives: the same loss, and the same numbers drawn after it.
#[test]
fn guidance_alongside_the_prior_draws_as_one_after_the_other() {
    use ggl_core::sampler::{Guidance, IgrConfig, IgrGuidance};
    use rand_distr::{Distribution, StandardNormal};

    let scan: Vec<ggl_core::math::Point3> = (0..300)
        .map(|i| {
            let t = i as Real * 0.37;
            ggl_core::math::Point3::new(t.cos() * 0.5, t.sin() * 0.5, (t * 0.3).sin() * 0.1)
        })
        .collect();
    let guidance = IgrGuidance {
        model: &Sphere,
        scan: &scan,
        config: IgrConfig {
            scan_points: 64,
            uniform_points: 16,
            ..Default::default()
        },
    };
    let draws = |rng: &mut ggl_core::rng::GglRng| -> Vec<Real> {
        (0..8).map(|_| StandardNormal.sample(rng)).collect()
    };
    let z = [0.4];
    let mut rng = seeded(11);
    let l = guidance.evaluate(&z, &mut rng);
    let after = draws(&mut rng);
    let mut rng2 = seeded(11);
    let mut after2 = Vec::new();
    let l2 = guidance.evaluate_alongside(&z, &mut rng2, &mut |r| after2 = draws(r));
    assert_eq!(l, l2);
    assert_eq!(after, after2);
    assert_eq!(draws(&mut rng), draws(&mut rng2));
    assert!(l.gradient[0] < 0.0, "the points are outside radius 0.4");
}
