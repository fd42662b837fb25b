//! The trained pair (VAE and denoiser) as the sampler sees it: a noise predictor and a
//! differentiable decoder over latents in the prior's normalised space `u = z / latent_scale`.

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use ggl_core::math::{Point3, Real};
use ggl_core::sampler::{LatentSdf, LossAndGradient, LossWeights, NoisePredictor};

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

    /// On the device without autodiff: nothing is differentiated here, and there the
    /// attention's softmax is one fused pass instead of five recorded operations.
    fn eps_hat(&self, u: &[Real], sigma: Real) -> Vec<Real> {
        let device = self.device.clone().inner();
        let s = Tensor::<1>::from_data(TensorData::new(vec![sigma], [1]), &device);
        let x = Tensor::<3>::from_data(TensorData::new(u.to_vec(), self.shape()), &device);
        to_vec(self.denoiser.valid().eps_hat(x, s, None))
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

/// The guidance's point sets are split into two parts, each differentiated on its own thread
/// (the token part is recomputed per part): halves when nothing else runs in the step
/// ([`LatentSdf::igr_loss`]: the MAP, DPS and DAPS baselines).
pub const GUIDANCE_SHARES: [Real; 2] = [0.5, 0.5];

/// The shares of the two parts when the step's other work (GG-Langevin's half-denoising)
/// runs beside the first part ([`LatentSdf::igr_loss_alongside`]): the first gets the
/// smaller share so that both threads finish together. With the built-in model the denoiser
/// takes about half as long as a half of the guidance, and a part's time has a fixed share
/// (its latent part) besides the one that grows with its points; 30 % balances them
/// (BENCHMARKS.md, "The prior beside the smaller part"). Constants rather than the machine's
/// thread count or timings, so that every machine sums the same partial gradients in the
/// same order and the same seed gives the same output everywhere.
pub const GUIDANCE_SHARES_ALONGSIDE: [Real; 2] = [0.3, 0.7];

/// One part of each of the guidance's point sets.
struct PointsPart {
    surface: Vec<Point3>,
    eikonal: Vec<Point3>,
    uniform: Vec<Point3>,
}

impl PointsPart {
    fn is_empty(&self) -> bool {
        self.surface.is_empty() && self.eikonal.is_empty() && self.uniform.is_empty()
    }
}

/// The point sets cut into slabs across the axis along which they spread most, at the
/// quantiles of all their points together given by `shares` (fractions that add up to 1):
/// slab `k` holds about `shares[k]` of the points, and a grid decoder computes its latent
/// part only at the cells a slab's points read, a fraction of what each would read from
/// points spread over the whole shape. The loss and its gradient are sums over the points,
/// so any split gives the same sum up to rounding.
fn slabs(sets: [&[Point3]; 3], shares: &[Real]) -> Vec<PointsPart> {
    let parts = shares.len();
    let all = || sets.iter().flat_map(|s| s.iter());
    let extent = |a: usize| {
        let (lo, hi) = all().fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[a]), hi.max(p[a]))
        });
        hi - lo
    };
    let axis = (0..3)
        .max_by(|&a, &b| extent(a).total_cmp(&extent(b)))
        .unwrap_or(0);
    let mut values: Vec<Real> = all().map(|p| p[axis]).collect();
    values.sort_by(|a, b| a.total_cmp(b));
    let mut cumulative = 0.0;
    let cuts: Vec<Real> = shares[..parts - 1]
        .iter()
        .filter_map(|share| {
            cumulative += share;
            values
                .get((values.len() as Real * cumulative) as usize)
                .copied()
        })
        .collect();
    let part_of = |p: &Point3| cuts.iter().filter(|&&c| p[axis] >= c).count();
    let split = |set: &[Point3]| {
        let mut out = vec![Vec::new(); parts];
        for p in set {
            out[part_of(p)].push(*p);
        }
        out
    };
    let [mut s, mut e, mut u] = sets.map(split);
    (0..parts)
        .map(|k| PointsPart {
            surface: std::mem::take(&mut s[k]),
            eikonal: std::mem::take(&mut e[k]),
            uniform: std::mem::take(&mut u[k]),
        })
        .collect()
}

impl LatentModel {
    /// One part of the IGR loss ([`ggl_core::sampler::igr_loss_value`], the paper's Eqs. 5-6),
    /// each term divided by the size of its whole point set (so the parts add up to the loss),
    /// with its gradient in `u`.
    fn igr_part(
        &self,
        u: &[Real],
        part: &PointsPart,
        totals: [usize; 3],
        w: &LossWeights,
    ) -> LossAndGradient {
        let x = self.latent(u).require_grad();
        let sets = [&part.surface, &part.eikonal, &part.uniform].map(|p| points3(p, &self.device));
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

    /// The parts of [`GUIDANCE_SHARES`] on two of rayon's threads, summed in a fixed order.
    fn igr_loss(
        &self,
        u: &[Real],
        surface: &[Point3],
        eikonal: &[Point3],
        uniform: &[Point3],
        w: &LossWeights,
    ) -> LossAndGradient {
        self.igr_loss_in_parts(
            u,
            [surface, eikonal, uniform],
            w,
            &GUIDANCE_SHARES,
            &mut || {},
        )
    }

    /// The parts of [`GUIDANCE_SHARES_ALONGSIDE`]: the first part and then `alongside` on one
    /// thread, the second part on another.
    fn igr_loss_alongside(
        &self,
        u: &[Real],
        surface: &[Point3],
        eikonal: &[Point3],
        uniform: &[Point3],
        w: &LossWeights,
        alongside: &mut (dyn FnMut() + Send),
    ) -> LossAndGradient {
        self.igr_loss_in_parts(
            u,
            [surface, eikonal, uniform],
            w,
            &GUIDANCE_SHARES_ALONGSIDE,
            alongside,
        )
    }
}

impl LatentModel {
    /// The IGR loss as the sum of two parts of `shares` of the points, the first and then
    /// `alongside` on the calling thread, the second on another.
    fn igr_loss_in_parts(
        &self,
        u: &[Real],
        [surface, eikonal, uniform]: [&[Point3]; 3],
        w: &LossWeights,
        shares: &[Real; 2],
        alongside: &mut (dyn FnMut() + Send),
    ) -> LossAndGradient {
        let uniform = if w.mu > 0.0 { uniform } else { &[] };
        let totals = [surface.len(), eikonal.len(), uniform.len()];
        let part = |p: &PointsPart| (!p.is_empty()).then(|| self.igr_part(u, p, totals, w));
        let [first, second]: [PointsPart; 2] = slabs([surface, eikonal, uniform], shares)
            .try_into()
            .unwrap_or_else(|_| unreachable!("two shares give two slabs"));
        let (a, b) = rayon::join(
            || {
                let a = part(&first);
                alongside();
                a
            },
            || part(&second),
        );
        let mut total = LossAndGradient {
            loss: 0.0,
            surface: 0.0,
            eikonal: 0.0,
            gradient: vec![0.0; u.len()],
        };
        for p in [a, b].into_iter().flatten() {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The slabs hold every point once, in its set and in order, cut across the axis of
    /// largest extent with about as many points on each side; degenerate sets still split.
    #[test]
    fn slabs_split_the_points_across_their_longest_axis() {
        let p = |x: f32, y: f32, z: f32| Point3::new(x, y, z);
        // Spread most along y.
        let surface: Vec<Point3> = (0..7).map(|i| p(0.1, i as f32 * 0.3 - 1.0, 0.0)).collect();
        let eikonal: Vec<Point3> = (0..5).map(|i| p(0.2, 0.8 - i as f32 * 0.4, 0.1)).collect();
        let uniform = vec![p(0.0, 0.0, 0.0)];
        let parts = slabs([&surface, &eikonal, &uniform], &[0.5, 0.5]);
        assert_eq!(parts.len(), 2);
        let count = |k: usize| {
            let q = &parts[k];
            q.surface.len() + q.eikonal.len() + q.uniform.len()
        };
        assert_eq!(count(0) + count(1), 13);
        assert!(
            count(0).abs_diff(count(1)) <= 1,
            "{} and {}",
            count(0),
            count(1)
        );
        let ys = |q: &PointsPart| -> Vec<f32> {
            [&q.surface, &q.eikonal, &q.uniform]
                .into_iter()
                .flatten()
                .map(|p| p.y)
                .collect()
        };
        let top = ys(&parts[0]).into_iter().fold(f32::NEG_INFINITY, f32::max);
        let bottom = ys(&parts[1]).into_iter().fold(f32::INFINITY, f32::min);
        assert!(top < bottom, "the slabs overlap in y: {top} >= {bottom}");
        let mut back: Vec<Point3> = parts[0].surface.clone();
        back.extend(&parts[1].surface);
        back.sort_by(|a, b| a.y.total_cmp(&b.y));
        assert_eq!(back, surface, "the surface points, each once");
        // The shares of GG-Langevin's steps: the first slab about 30 % of the points.
        let parts = slabs([&surface, &eikonal, &uniform], &GUIDANCE_SHARES_ALONGSIDE);
        let first = parts[0].surface.len() + parts[0].eikonal.len() + parts[0].uniform.len();
        let expected = (13.0 * GUIDANCE_SHARES_ALONGSIDE[0]) as usize;
        assert_eq!(first, expected, "{first} of 13 points");
        // All points at one place: one part takes them all, the other is empty.
        let same = vec![p(0.5, 0.5, 0.5); 4];
        let parts = slabs([&same, &[], &[]], &[0.5, 0.5]);
        assert_eq!(parts.iter().filter(|q| q.is_empty()).count(), 1);
        assert_eq!(parts.iter().map(|q| q.surface.len()).sum::<usize>(), 4);
    }
}
