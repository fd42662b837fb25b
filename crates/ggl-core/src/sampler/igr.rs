use rand::Rng;
use rand::RngExt;
use rand::seq::index::sample as sample_indices;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::math::{Point3, Real, Vector3};
use crate::rng::GglRng;
use crate::sampler::preset::PAPER_SPARSE;
use crate::sampler::{Guidance, LatentSdf, LossAndGradient, LossWeights};

/// The geometric guidance of GG-Langevin (IGR): `mean|f(x_i)|` on picked scan points plus
/// `lambda` times the eikonal term on uniform points and jittered scan points, optionally plus
/// the Siren term `mu |Omega| alpha / 2 E exp(-alpha |f|)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IgrConfig {
    /// Scan points per step (reference 1024; drawn without replacement when there are enough).
    pub scan_points: usize,
    /// Uniform points in `[-1, 1]^3` of the eikonal term (reference 500).
    pub uniform_points: usize,
    /// Standard deviation of the jitter of the eikonal term's scan points (reference 0.01).
    pub jitter: Real,
    /// Weight of the eikonal term (sparse 0.1, incomplete 0.01).
    pub lambda: Real,
    /// Weight of the Siren term (0: off).
    pub mu: Real,
    /// Sharpness of the Siren term. Default 100.
    pub alpha: Real,
}

impl Default for IgrConfig {
    fn default() -> Self {
        IgrConfig {
            scan_points: 1024,
            uniform_points: 500,
            jitter: 0.01,
            lambda: PAPER_SPARSE.lambda,
            mu: 0.0,
            alpha: 100.0,
        }
    }
}

/// The geometric loss of the paper's Eqs. 5-6 (IGR) from the decoder's values at the points of
/// one step, with Siren's area term added when `w.mu > 0`:
///
/// - Eq. 6, surface term: `L_surf = 1/N sum_i |f(x_i)|` over the scan points `x_i`
///   (`surface_sdf`);
/// - Eq. 6, eikonal term: `L_eik = E (|grad_x f(x)| - 1)^2` over the eikonal points
///   (`eikonal_gradients`: uniform points in `[-1, 1]^3` and jittered scan points);
/// - Eq. 5: `L = L_surf + lambda L_eik`;
/// - Siren: `+ mu |Omega| alpha / 2 E exp(-alpha |f(x)|)` over uniform points (`uniform_sdf`).
///
/// Returns `(L, L_surf, L_eik)`. This is the definition that [`LatentSdf::igr_loss`]
/// implementations differentiate in the latent (ggl-model's on burn's autodiff; its tests hold
/// it to this function).
pub fn igr_loss_value(
    surface_sdf: &[Real],
    eikonal_gradients: &[Vector3],
    uniform_sdf: &[Real],
    w: &LossWeights,
) -> (Real, Real, Real) {
    let mean = |v: &mut dyn Iterator<Item = Real>, n: usize| v.sum::<Real>() / n.max(1) as Real;
    let surface = mean(&mut surface_sdf.iter().map(|f| f.abs()), surface_sdf.len());
    let eikonal = mean(
        &mut eikonal_gradients.iter().map(|g| (g.norm() - 1.0).powi(2)),
        eikonal_gradients.len(),
    );
    let mut loss = surface + w.lambda * eikonal;
    if w.mu > 0.0 && !uniform_sdf.is_empty() {
        let area = mean(
            &mut uniform_sdf.iter().map(|f| (-w.alpha * f.abs()).exp()),
            uniform_sdf.len(),
        );
        loss += w.siren_scale() * area;
    }
    (loss, surface, eikonal)
}

/// The points of one step: scan points, the eikonal term's points, the Siren term's.
#[derive(Clone, Debug, PartialEq)]
pub struct IgrPoints {
    /// Scan points, for the surface term.
    pub surface: Vec<Point3>,
    /// Uniform points of the box, then the scan points jittered, for the eikonal term.
    pub eikonal: Vec<Point3>,
    /// The uniform points again, for the Siren term (empty when it is off).
    pub uniform: Vec<Point3>,
}

/// Draw the points of one step (the paper's IGR sampling: scan points, uniform points in the
/// box and jittered scan points).
pub fn draw_igr_points<R: Rng + ?Sized>(
    scan: &[Point3],
    cfg: &IgrConfig,
    rng: &mut R,
) -> IgrPoints {
    let n = cfg.scan_points.min(scan.len()).max(1);
    let idx: Vec<usize> = if scan.len() >= cfg.scan_points {
        sample_indices(rng, scan.len(), n).into_vec()
    } else {
        (0..cfg.scan_points)
            .map(|_| rng.random_range(0..scan.len()))
            .collect()
    };
    let surface: Vec<Point3> = idx.iter().map(|&i| scan[i]).collect();
    let jitter = Normal::new(0.0, cfg.jitter.max(1e-12)).expect("finite");
    let mut eikonal: Vec<Point3> = (0..cfg.uniform_points)
        .map(|_| {
            Point3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
        })
        .collect();
    let uniform = if cfg.mu > 0.0 {
        eikonal.clone()
    } else {
        Vec::new()
    };
    eikonal.extend(
        surface
            .iter()
            .map(|p| p + Vector3::new(jitter.sample(rng), jitter.sample(rng), jitter.sample(rng))),
    );
    IgrPoints {
        surface,
        eikonal,
        uniform,
    }
}

/// The loss of Eqs. 5-6 at drawn points, with its gradient in `z`.
pub fn igr_loss_at(
    model: &dyn LatentSdf,
    z: &[Real],
    points: &IgrPoints,
    cfg: &IgrConfig,
) -> LossAndGradient {
    model.igr_loss(
        z,
        &points.surface,
        &points.eikonal,
        &points.uniform,
        &loss_weights(cfg),
    )
}

fn loss_weights(cfg: &IgrConfig) -> LossWeights {
    LossWeights {
        lambda: cfg.lambda,
        mu: cfg.mu,
        alpha: cfg.alpha,
    }
}

/// Draw the points of one step ([`draw_igr_points`]) and evaluate the loss at them.
pub fn igr_step<R: Rng + ?Sized>(
    model: &dyn LatentSdf,
    z: &[Real],
    scan: &[Point3],
    cfg: &IgrConfig,
    rng: &mut R,
) -> LossAndGradient {
    igr_loss_at(model, z, &draw_igr_points(scan, cfg, rng), cfg)
}

/// IGR guidance from a scan (unit-sphere frame) through a decoder.
pub struct IgrGuidance<'a> {
    /// The decoder.
    pub model: &'a dyn LatentSdf,
    /// The scan points.
    pub scan: &'a [Point3],
    /// The loss settings.
    pub config: IgrConfig,
}

impl Guidance for IgrGuidance<'_> {
    fn evaluate(&self, z: &[Real], rng: &mut GglRng) -> LossAndGradient {
        igr_step(self.model, z, self.scan, &self.config, rng)
    }

    /// The points drawn first, then the loss and `alongside` at the same time.
    fn evaluate_alongside(
        &self,
        z: &[Real],
        rng: &mut GglRng,
        alongside: &mut (dyn FnMut(&mut GglRng) + Send),
    ) -> LossAndGradient {
        let points = draw_igr_points(self.scan, &self.config, rng);
        self.model.igr_loss_alongside(
            z,
            &points.surface,
            &points.eikonal,
            &points.uniform,
            &loss_weights(&self.config),
            &mut || alongside(rng),
        )
    }
}
