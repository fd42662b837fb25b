use crate::math::{Point3, Real};

/// The prior: the noise prediction of a latent diffusion model, whose score is
/// `s_sigma(z) = -eps_hat(z, sigma) / sigma`. `Sync`, so that a sampler can run it on one
/// thread while the guidance runs on others.
pub trait NoisePredictor: Sync {
    /// Length of a latent vector.
    fn latent_len(&self) -> usize;

    /// `eps_hat(z, sigma)`.
    fn eps_hat(&self, z: &[Real], sigma: Real) -> Vec<Real>;

    /// `eps_hat(z, sigma)` and the vector-Jacobian product `v^T d eps_hat / dz` (for DPS,
    /// which backpropagates the guidance through the denoiser).
    fn eps_hat_vjp(&self, z: &[Real], sigma: Real, v: &[Real]) -> (Vec<Real>, Vec<Real>);
}

/// Weights of the geometric loss terms ([`crate::sampler::igr_loss_value`] defines the loss).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LossWeights {
    /// Weight of the eikonal term (lambda).
    pub lambda: Real,
    /// Weight of the Siren surface-area term (mu; 0 turns it off).
    pub mu: Real,
    /// Sharpness of the Siren term (alpha).
    pub alpha: Real,
}

impl LossWeights {
    /// The volume |Omega| of the box `[-1, 1]^3` the Siren term integrates over.
    pub const DOMAIN_VOLUME: Real = 8.0;

    /// The factor of the Siren term's mean `E exp(-alpha |f|)`: `mu |Omega| alpha / 2`.
    pub fn siren_scale(&self) -> Real {
        self.mu * Self::DOMAIN_VOLUME * self.alpha / 2.0
    }
}

/// The geometric loss at a latent, with its gradient in the latent.
#[derive(Clone, Debug, PartialEq)]
pub struct LossAndGradient {
    /// `mean|f(x_i)| + lambda * eikonal + mu * siren`.
    pub loss: Real,
    /// The surface term `mean|f(x_i)|`.
    pub surface: Real,
    /// The eikonal term `mean (|grad f| - 1)^2`.
    pub eikonal: Real,
    /// `d loss / d z`.
    pub gradient: Vec<Real>,
}

/// A decoder that can evaluate the IGR loss ([`crate::sampler::igr_loss_value`]) and its
/// gradient in the latent.
pub trait LatentSdf: Sync {
    /// Length of a latent vector.
    fn latent_len(&self) -> usize;

    /// The loss at `z`: `surface` are scan points, `eikonal` the points of the eikonal term,
    /// `uniform` the points of the Siren term (used only when `weights.mu > 0`).
    fn igr_loss(
        &self,
        z: &[Real],
        surface: &[Point3],
        eikonal: &[Point3],
        uniform: &[Point3],
        weights: &LossWeights,
    ) -> LossAndGradient;

    /// [`Self::igr_loss`] with `alongside` (the rest of the caller's step, such as the
    /// prior's half-denoising) run at the same time on rayon's threads. By default the two
    /// run under one `rayon::join`; a decoder that splits its loss into parts can run
    /// `alongside` beside its lighter part. The loss does not depend on where anything ran.
    fn igr_loss_alongside(
        &self,
        z: &[Real],
        surface: &[Point3],
        eikonal: &[Point3],
        uniform: &[Point3],
        weights: &LossWeights,
        alongside: &mut (dyn FnMut() + Send),
    ) -> LossAndGradient {
        let (l, ()) = rayon::join(
            || self.igr_loss(z, surface, eikonal, uniform, weights),
            alongside,
        );
        l
    }
}

/// Any guidance: a loss on the latent with its gradient (IGR for shapes; a quadratic in the
/// paper's 1D example).
pub trait Guidance {
    /// The loss and its gradient at `z`; `rng` draws whatever the loss samples (scan points).
    fn evaluate(&self, z: &[Real], rng: &mut crate::rng::GglRng) -> LossAndGradient;

    /// [`Self::evaluate`], with `alongside` run as well, given `rng` after the loss has drawn
    /// from it, exactly as if it ran after `evaluate`; a guidance whose loss can be computed
    /// once its points are drawn runs the two at the same time on rayon's threads (the
    /// result does not depend on which runs where). By default, one after the other.
    fn evaluate_alongside(
        &self,
        z: &[Real],
        rng: &mut crate::rng::GglRng,
        alongside: &mut (dyn FnMut(&mut crate::rng::GglRng) + Send),
    ) -> LossAndGradient {
        let l = self.evaluate(z, rng);
        alongside(rng);
        l
    }
}
