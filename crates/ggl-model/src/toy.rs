//! The paper's 1D example with a learned prior: a small MLP denoiser learns the two-Gaussian
//! mixture of [`ggl_core::sampler::toy`]; half-denoising Langevin with it must sample the
//! mixture, and GG-Langevin with a quadratic guidance the product of the mixture with the
//! guidance's Gaussian (`ggl_core::sampler::toy::compare` measures both).

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::optim::{AdamWConfig, GradientsParams};
use burn::tensor::activation::silu;
use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::math::Real;
use ggl_core::rng::seeded;
use ggl_core::sampler::NoisePredictor;
use ggl_core::sampler::toy::Mixture;
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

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
    let mut model = crate::seeding::build_seeded(&device, seed, || Mlp::new(width, &device));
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
