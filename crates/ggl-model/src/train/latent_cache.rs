//! Encodings of a set of shapes under a frozen VAE, for training and measuring the prior.

use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::rng::{derive_seed, seeded};
use rand_distr::{Distribution, StandardNormal};

use crate::train::data::{BatchConfig, ShapeSet, draw_input};
use crate::vae::{Vae, VaeConfig, fps_queries};
use crate::{ModelError, Result};

/// The posterior of every training shape under `encodings` different input draws, computed
/// once before training (the encoder is frozen, so re-encoding at every step would only
/// repeat the same work): means and standard deviations, flat `[entries * M * C]`.
pub(crate) struct LatentCache {
    mean: Vec<f32>,
    std: Vec<f32>,
    class: Vec<i64>,
    len: usize,
}

impl LatentCache {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn encode(
        vae: &Vae,
        vc: &VaeConfig,
        set: &ShapeSet,
        encodings: usize,
        input_points: usize,
        seed: u64,
        device: &Device,
    ) -> Result<Self> {
        let cfg = BatchConfig {
            input_points,
            ..Default::default()
        };
        let entries: Vec<(usize, usize)> = (0..set.samples.len())
            .flat_map(|i| (0..encodings.max(1)).map(move |j| (i, j)))
            .collect();
        // The VecSet's farthest-point query tokens; the grid VAE takes none.
        let tokens = vc.query_tokens();
        let (mut mean, mut std, mut class) = (Vec::new(), Vec::new(), Vec::new());
        for chunk in entries.chunks(16) {
            let (mut input, mut queries) = (Vec::new(), Vec::new());
            for &(i, j) in chunk {
                let mut rng = seeded(derive_seed(seed, &format!("prior-encoding-{i}-{j}")));
                let pts = draw_input(&set.samples[i], &cfg, false, &mut rng);
                queries.extend(fps_queries(&pts, tokens)?);
                input.extend(pts.iter().flat_map(|p| [p.x, p.y, p.z]));
                class.push(set.class_of[i] as i64);
            }
            let n = chunk.len();
            let t3 = |v: Vec<f32>, k: usize| {
                Tensor::<3>::from_data(TensorData::new(v, [n, k, 3]), device)
            };
            let post = vae.encode(t3(input, input_points), t3(queries, tokens));
            let vec = |t: Tensor<3>| {
                t.into_data()
                    .try_to_vec::<f32>()
                    .map_err(|e| ModelError::TensorData(format!("{e:?}")))
            };
            mean.extend(vec(post.mean)?);
            std.extend(vec(post.log_var.mul_scalar(0.5).exp())?);
        }
        Ok(LatentCache {
            mean,
            std,
            class,
            len: vc.latent_len(),
        })
    }

    pub(crate) fn entries(&self) -> usize {
        self.class.len()
    }

    /// Entry `e` with its class: the posterior mean when `means` is set, else a posterior
    /// sample (which draws from `rng`; the mean draws nothing).
    pub(crate) fn draw<R: rand::Rng + ?Sized>(
        &self,
        e: usize,
        means: bool,
        rng: &mut R,
    ) -> (Vec<f32>, i64) {
        if means {
            let r = e * self.len..(e + 1) * self.len;
            (self.mean[r].to_vec(), self.class[e])
        } else {
            self.sample(e, rng)
        }
    }

    /// A posterior sample of entry `e`, with its class.
    pub(crate) fn sample<R: rand::Rng + ?Sized>(&self, e: usize, rng: &mut R) -> (Vec<f32>, i64) {
        let r = e * self.len..(e + 1) * self.len;
        let z = self.mean[r.clone()]
            .iter()
            .zip(&self.std[r])
            .map(|(m, s)| {
                let n: f32 = StandardNormal.sample(rng);
                m + s * n
            })
            .collect();
        (z, self.class[e])
    }
}
