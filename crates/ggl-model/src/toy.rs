//! The paper's 1D example: a small MLP denoiser learns a two-Gaussian mixture; half-denoising
//! Langevin with it must sample the mixture, and GG-Langevin with a quadratic guidance must
//! sample the product of the mixture with the guidance's Gaussian, known in closed form.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::optim::{AdamWConfig, GradientsParams};
use burn::tensor::activation::silu;
use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::math::Real;
use ggl_core::rng::{GglRng, seeded};
use ggl_core::sampler::{
    GgLangevinConfig, Guidance, GuidanceStep, LossAndGradient, NoisePredictor, SigmaSchedule,
    gg_langevin,
};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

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
}

/// `eps_hat(z, s) = MLP(z / sqrt(1 + s^2), ln(s) / 4)`.
#[derive(Module, Debug)]
pub struct Mlp {
    l1: Linear,
    l2: Linear,
    l3: Linear,
}

impl Mlp {
    /// Width-`w` hidden layers.
    pub fn new(w: usize, device: &Device) -> Self {
        Mlp {
            l1: LinearConfig::new(2, w).init(device),
            l2: LinearConfig::new(w, w).init(device),
            l3: LinearConfig::new(w, 1).init(device),
        }
    }

    /// `z`, `sigma`: `[N]`; output `[N]`.
    pub fn forward(&self, z: Tensor<1>, sigma: Tensor<1>) -> Tensor<1> {
        let n = z.dims()[0];
        let c_in = sigma.clone().powi_scalar(2).add_scalar(1.0).sqrt().recip();
        let x = Tensor::stack::<2>(vec![z * c_in, sigma.log().div_scalar(4.0)], 1); // [N, 2]
        let h = silu(self.l2.forward(silu(self.l1.forward(x))));
        self.l3.forward(h).reshape([n])
    }
}

/// Train the MLP on the mixture: noise prediction at sigma log-uniform in `[sigma_lo, sigma_hi]`
/// (the levels the sampler will use), `(1 + sigma^2)`-weighted, with `width` hidden units.
pub fn train(
    mix: &Mixture,
    steps: usize,
    batch: usize,
    width: usize,
    (sigma_lo, sigma_hi): (f32, f32),
    seed: u64,
) -> Mlp {
    let device = Device::flex().autodiff();
    device.seed(seed);
    let mut model = Mlp::new(width, &device);
    let mut optim = AdamWConfig::new().with_weight_decay(0.0).init();
    let mut rng = seeded(seed);
    for step in 0..steps {
        let z0: Vec<f32> = (0..batch).map(|_| mix.sample(&mut rng)).collect();
        let eps: Vec<f32> = (0..batch)
            .map(|_| StandardNormal.sample(&mut rng))
            .collect();
        let (a, b) = (sigma_lo.ln(), sigma_hi.ln());
        let sig: Vec<f32> = (0..batch)
            .map(|_| (a + (b - a) * rng.random::<f32>()).exp())
            .collect();
        let noisy: Vec<f32> = (0..batch).map(|i| z0[i] + sig[i] * eps[i]).collect();
        let t = |v: Vec<f32>| Tensor::<1>::from_data(TensorData::new(v, [batch]), &device);
        let s = t(sig);
        let weight = s.clone().powi_scalar(2).add_scalar(1.0);
        let loss = ((model.forward(t(noisy), s) - t(eps)).powi_scalar(2) * weight).mean();
        // Cosine decay from 2e-3 to 2e-5: the targets are noisy, the fit must settle.
        let lr = 2e-5
            + (2e-3 - 2e-5)
                * 0.5
                * (1.0 + (std::f64::consts::PI * step as f64 / steps as f64).cos());
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optim.step(lr, model, grads);
    }
    model.valid()
}

/// The trained MLP as the sampler's noise predictor: a latent of `N` coordinates is `N`
/// independent 1D chains.
pub struct MlpPrior {
    /// The network (on a plain device).
    pub mlp: Mlp,
}

impl NoisePredictor for MlpPrior {
    fn latent_len(&self) -> usize {
        0
    }

    fn eps_hat(&self, z: &[Real], sigma: Real) -> Vec<Real> {
        let device = Device::flex();
        let n = z.len();
        let zt = Tensor::<1>::from_data(TensorData::new(z.to_vec(), [n]), &device);
        let st = Tensor::<1>::from_data(TensorData::new(vec![sigma; n], [n]), &device);
        self.mlp
            .forward(zt, st)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap_or_default()
    }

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

/// Histogram bins of the comparisons.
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

/// The mass of the (unnormalised) density `p` in each bin, normalised.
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
    let z0: Vec<Real> = (0..chains)
        .map(|_| 1.5 * <StandardNormal as Distribution<Real>>::sample(&StandardNormal, &mut rng))
        .collect();
    let config = |lr| GgLangevinConfig {
        steps,
        schedule: SigmaSchedule::Constant { sigma },
        lr,
        guidance_step: GuidanceStep::Sgd,
        final_denoise: false,
    };
    let (plain, _) = gg_langevin(
        prior,
        &Quadratic(mu),
        &z0,
        &config(0.0),
        &mut rng,
        &mut |_| {},
    );
    let (guided, _) = gg_langevin(
        prior,
        &Quadratic(mu),
        &z0,
        &config(lr),
        &mut rng,
        &mut |_| {},
    );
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
